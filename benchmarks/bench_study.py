"""Wall time of the comparison study: serial (``scheduler = "none"``) against a local Dask cluster.

Writes benchmarks/results/study.json. The reference, measured in the same run, is the
serial study of the same settings in this process with one BLAS thread; the ratio is
its time over the local cluster's (one single-threaded worker per core, cluster start-up
included). The report (figures) is timed once. With ``--repeat`` the two alternate and
the best of each is quoted; the serial runs' CPU time over their wall time shows how much
of a core the shared machine gave them.

By default the full default study (1680 reduced models); ``--orders-step K`` keeps every
K-th order (1, 1+K, ...) to make a stated subset (``--quick``: every 6th, 280 models),
``--models`` picks the damping models. The local cluster's start-up and shutdown are
timed on their own as well, so the speed-up of the parallel part (the local run without
them) is printed beside the plain ratio. The machine's load average is recorded with the
times: on a shared machine they are upper bounds.

    python benchmarks/bench_study.py [--quick | --orders-step 3] [--models modal asjes]
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import tempfile
import threading
import time
from pathlib import Path

import psutil
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom.experiments.comparison import run_study
from wingrom.files import write_text
from wingrom.report import write_report
from wingrom.study import StudyConfig, read_csv
from wingrom.study.executor import open_executor

OUT = Path(__file__).resolve().parent / "results" / "study.json"


class _ChildCpu:
    """CPU seconds used by this process's children (the local cluster's workers).

    Sampled every half second while a run lasts (a worker's time is lost when it exits,
    so the last sample of each stands for it); the machine is shared, so their CPU time
    beside the run's wall time says how many cores the run actually got.
    """

    def __init__(self) -> None:
        self.seen: dict[int, float] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def _loop(self) -> None:
        while not self._stop.wait(0.5):
            for kid in psutil.Process().children(recursive=True):
                with contextlib.suppress(psutil.Error):
                    t = kid.cpu_times()
                    self.seen[kid.pid] = t.user + t.system

    def __enter__(self) -> _ChildCpu:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()

    @property
    def total(self) -> float:
        return sum(self.seen.values())


def _timed(cfg: StudyConfig, out: Path) -> tuple[float, object]:
    t = time.perf_counter()
    res = run_study(cfg, out, progress=False)
    return time.perf_counter() - t, res


def _max_difference(rows_a: list[dict], rows_b: list[dict]) -> float:
    """Largest relative difference of any value of the same row (timings excepted)."""
    key = ("model", "method", "elimination", "order")
    b = {tuple(r[k] for k in key): r for r in rows_b}
    if len(b) != len(rows_a) or any(tuple(r[k] for k in key) not in b for r in rows_a):
        return math.inf
    worst = 0.0
    for r in rows_a:
        other = b[tuple(r[k] for k in key)]
        for c, v in r.items():
            w = other[c]
            if c in ("seconds", "setup_seconds"):
                continue
            if isinstance(v, float) and isinstance(w, float):
                if math.isnan(v) or math.isnan(w):
                    worst = worst if math.isnan(v) and math.isnan(w) else math.inf
                elif v != w:
                    worst = max(worst, abs(v - w) / max(abs(v), abs(w)))
            elif v != w:
                worst = math.inf
    return worst


def _main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders-step", type=int, default=1)
    ap.add_argument("--quick", action="store_true", help="every 6th order (--orders-step 6)")
    ap.add_argument("--models", nargs="+", default=list(StudyConfig().models))
    ap.add_argument("--jobs", type=int, default=0, help="local workers (0: one per core)")
    ap.add_argument(
        "--repeat", type=int, default=1, help="alternate serial and local runs this many times"
    )
    args = ap.parse_args()
    if args.quick:
        args.orders_step = 6
    base = StudyConfig()
    cfg = dataclasses.replace(
        base, orders=base.orders[:: args.orders_step], models=tuple(args.models), jobs=args.jobs
    )
    load = [os.getloadavg()]
    serial, local, cpu, local_cpu, client_cpu = [], [], [], [], []
    with tempfile.TemporaryDirectory() as d:
        for k in range(args.repeat):  # alternated, so drifting load hits both alike
            with threadpool_limits(limits=1):
                c0 = time.process_time()
                t, res = _timed(dataclasses.replace(cfg, scheduler="none"), Path(d) / f"s{k}")
                serial.append(t)
                cpu.append(time.process_time() - c0)
            load.append(os.getloadavg())
            with _ChildCpu() as kids:
                c0 = time.process_time()
                t, _ = _timed(dataclasses.replace(cfg, scheduler="local"), Path(d) / f"l{k}")
                local.append(t)
                client_cpu.append(time.process_time() - c0)
                local_cpu.append(kids.total + client_cpu[-1])
            load.append(os.getloadavg())
        t = time.perf_counter()
        write_report(res)
        t_report = time.perf_counter() - t
        t = time.perf_counter()
        with open_executor("local", cfg.jobs):
            pass
        t_cluster = time.perf_counter() - t
        rows_s = read_csv(Path(d) / "s0" / "study.csv")
        rows_l = read_csv(Path(d) / "l0" / "study.csv")
    t_serial, t_local = min(serial), min(local)
    reduce_s = sum(r["seconds"] for r in rows_s if r["seconds"] == r["seconds"])
    out = {
        **meta(__file__),
        "subset": {
            "models": list(cfg.models),
            "methods": list(cfg.methods),
            "orders": list(cfg.orders),
            "rows": len(rows_s),
            "full_default_study": args.orders_step == 1 and cfg.models == base.models,
        },
        "local_workers": cfg.jobs or os.cpu_count(),
        "serial_s": t_serial,
        "local_s": t_local,
        "serial_runs_s": serial,
        "local_runs_s": local,
        "serial_cpu_s": cpu,
        "serial_cpu_over_wall": [c / w for c, w in zip(cpu, serial, strict=True)],
        "speedup_local_over_serial": t_serial / t_local,
        "local_cpu_s_workers_and_client": local_cpu,
        "local_cpu_s_client": client_cpu,
        "local_cores_used": [c / w for c, w in zip(local_cpu, local, strict=True)],
        "local_cluster_start_and_close_s": t_cluster,
        "speedup_parallel_part": t_serial / (t_local - t_cluster),
        "report_s": t_report,
        "study_wall_local_with_report_s": t_local + t_report,
        "rows_equal": len(rows_s) == len(rows_l),
        "max_relative_difference_serial_vs_local": _max_difference(rows_s, rows_l),
        "serial_reduction_seconds_sum": reduce_s,
        "load_average_1_5_15_before_and_after_each_run": load,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(OUT, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    print(
        f"{len(rows_s)} reduced models: serial {t_serial:.1f} s ({cpu[0]:.1f} s CPU), local "
        f"{t_local:.1f} s with {out['local_workers']} workers: {t_serial / t_local:.2f}x "
        f"({out['speedup_parallel_part']:.2f}x without the cluster's start-up and close, "
        f"{t_cluster:.1f} s); load average {load[0][0]:.2f} before, {load[-1][0]:.2f} after"
    )
    print(
        f"local run: {local_cpu[0]:.1f} CPU s in its workers and client "
        f"({client_cpu[0]:.1f} s in this process: scheduler, client, ledger), i.e. "
        f"{local_cpu[0] / local[0]:.2f} cores on average (serial: {cpu[0] / serial[0]:.2f})"
    )


if __name__ == "__main__":
    _main()
