"""The study's rows do not depend on where it runs: serial and a local cluster agree exactly."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from threadpoolctl import threadpool_info

from wingrom import study
from wingrom.experiments import comparison
from wingrom.study import config, executor

# a 56-state wing, every kind of method, IRKA included: a few seconds of work
SMALL_TOML = """
[wing]
n_sections = 4
[excitation]
duration = 5.0
extra_rates_hz = []
[reduction]
methods = ["bt", "mflmr", "modal", "pod", "irka"]
orders = [4, 10, 16]
[report]
paper_orders = [4]
"""
TIMING = ("seconds", "setup_seconds")


def _keyed(rows):
    return {(r["model"], r["method"], r["elimination"], r["order"]): r for r in rows}


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def test_serial_and_local_cluster_rows_are_identical(tmp_path):
    toml = tmp_path / "small.toml"
    toml.write_text(SMALL_TOML)
    cfg = config.load(toml)
    rows = {}
    for scheduler in ("none", "local"):
        out = tmp_path / scheduler
        comparison.run_study(dataclasses.replace(cfg, scheduler=scheduler), out, progress=False)
        rows[scheduler] = _keyed(study.read_csv(out / "study.csv"))
    serial, cluster = rows["none"], rows["local"]
    assert serial.keys() == cluster.keys() and len(serial) > 20
    diff = [
        (k, c, v, cluster[k][c])
        for k, r in serial.items()
        for c, v in r.items()
        if c not in TIMING and not _same(v, cluster[k][c])
    ]
    assert not diff, diff[:5]


def test_tasks_run_with_pinned_thread_pools():
    def threads():
        return {p["internal_api"]: p["num_threads"] for p in threadpool_info()}

    seen = executor.run_pinned(threads)
    assert all(n == executor.TASK_THREADS for n in seen.values()), seen
    assert np.isfinite(executor.run_pinned(np.linalg.norm, np.ones(3)))
