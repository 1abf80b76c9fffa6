"""The study's execution engine: serial, a local Dask cluster and an existing one agree;
a killed worker loses no row; Ctrl-C / SIGTERM stop every process promptly and keep the
finished tasks, which ``--resume`` does not compute again.

The reference in every comparison is the serial, in-process run of the same settings.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import signal
import socket
import subprocess
import sys as _sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

import wingrom
from wingrom import cli, study
from wingrom.errors import ConfigError
from wingrom.experiments import comparison
from wingrom.study import config, executor, ledger, plan, tasks

# 2 models x 5 methods of a 56-state wing in 16 tasks (setups and the full series besides):
# a few seconds of work, enough tasks to interrupt between them
TINY_TOML = """
[wing]
n_sections = 4
[excitation]
duration = 10.0
extra_rates_hz = [400.0]
[reduction]
methods = ["bt", "mflmr", "modal", "pod", "irka"]
orders = [2, 4, 6, 8, 10, 12, 14, 16]
[report]
paper_orders = [2, 4]
"""
TIMING = ("seconds", "setup_seconds")
ENV = {
    **os.environ,
    "PYTHONPATH": os.pathsep.join(
        [str(Path(wingrom.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]
    ),
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
}
WORKER = ("--no-dashboard", "--no-nanny")
CLI = [_sys.executable, "-c", "import sys; from wingrom.cli import main; sys.exit(main())"]


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The settings file and the serial reference run's rows."""
    d = tmp_path_factory.mktemp("tiny")
    toml = d / "tiny.toml"
    toml.write_text(TINY_TOML)
    cfg = config.load(toml)
    res = comparison.run_study(
        dataclasses.replace(cfg, scheduler="none"), d / "ref", progress=False
    )
    assert not (d / "ref" / ledger.MARKER).exists()
    return toml, cfg, study.read_csv(d / "ref" / "study.csv"), res


def _keyed(rows):
    out = {}
    for r in rows:
        k = (r["model"], r["method"], r["elimination"], r["order"])
        assert k not in out, f"row {k} twice"
        out[k] = r
    return out


def _assert_same_rows(rows, ref):
    """Same set of rows, each value equal to round-off (timings excepted)."""
    a, b = _keyed(rows), _keyed(ref)
    assert a.keys() == b.keys()
    for k, r in b.items():
        for c, v in r.items():
            if c in TIMING:
                continue
            w = a[k][c]
            if isinstance(v, float) and not (isinstance(v, float) and math.isnan(v)):
                assert math.isclose(w, v, rel_tol=1e-9, abs_tol=1e-300), (k, c, w, v)
            elif isinstance(v, float):
                assert math.isnan(w), (k, c, w)
            else:
                assert w == v, (k, c, w, v)


def _start_study(out: Path, toml: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [*CLI, "study", "--config", str(toml), "--out", str(out), "--quiet", *extra],
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a shell job would have
    )


def _wait_for_parts(out: Path, p: subprocess.Popen, count: int = 1, timeout: float = 120):
    parts = out / ledger.RUN_DIR / "parts"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        done = [f for f in parts.glob("*.npz") if not f.stem.endswith(".full")]
        if len(done) >= count:
            return done
        assert p.poll() is None, p.communicate()
        time.sleep(0.02)
    raise AssertionError(f"no finished task within {timeout} s")


def _workers(pid: int) -> list[psutil.Process]:
    """The Dask worker processes of a study (spawned children, not the resource tracker)."""
    kids = psutil.Process(pid).children(recursive=True)
    return [k for k in kids if "spawn_main" in " ".join(k.cmdline())]


def _gone(procs: list[psutil.Process], timeout: float = 5.0) -> list[int]:
    _, alive = psutil.wait_procs(procs, timeout=timeout)
    return [p.pid for p in alive]


def test_the_scheduler_setting_is_checked():
    assert config.scheduler_problem("local") == ""
    for bad in ("threads", "tcp://host", "tcp://:8786", "tcp://h:99999", "http://h:1"):
        assert config.scheduler_problem(bad)
        with pytest.raises(ConfigError, match="scheduler"):
            config.validate(config.StudyConfig(scheduler=bad))
    assert cli.main(["study", "--scheduler", "threads", "--out", "/nonexistent/x"]) == 2


def test_serial_executor_runs_dependencies_once_and_reports_failures():
    calls = []

    def prep(x):
        calls.append(x)
        return x * 10

    def boom(_):
        raise RuntimeError("nope")

    with executor.open_executor("none") as ex:
        p = ex.submit(prep, 2, key="p")
        hs = [ex.submit(lambda a, k=k: a + k, p, key=f"t{k}") for k in range(3)]
        hs.append(ex.submit(boom, p, key="bad"))
        got = {o.key: (o.value, o.error) for o in ex.as_completed(hs)}
    assert calls == [2]
    assert [got[f"t{k}"][0] for k in range(3)] == [20, 21, 22]
    assert isinstance(got["bad"][1], RuntimeError)


def test_a_failed_task_keeps_every_row_with_its_reason(tiny):
    _toml, cfg, _ref, _res = tiny
    task = plan.plan(cfg, cfg.orders)[0]
    res = tasks.failed_result(cfg, task, MemoryError("worker ran out of memory"))
    assert len(res.rows) == task.size == 2 * len(task.orders)
    assert all(r["note"].startswith("task failed: MemoryError") for r in res.rows)


def test_local_cluster_matches_serial_and_survives_a_killed_worker(tiny, tmp_path):
    """A worker killed mid-study (local cluster): every row exactly once."""
    toml, cfg, ref, _res = tiny
    out = tmp_path / "o"
    code = (
        "from wingrom.experiments.comparison import run_study; from wingrom.study import load; "
        f"run_study(load({str(toml)!r}), {str(out)!r}, progress=False)"
    )
    p = subprocess.Popen(
        [_sys.executable, "-c", code], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    done = _wait_for_parts(out, p)
    workers = _workers(p.pid)
    assert len(workers) == 2, [w.cmdline() for w in workers]
    workers[0].kill()  # SIGKILL: no goodbye to the scheduler
    at_kill = len(list((out / ledger.RUN_DIR / "parts").glob("*.npz")))
    _stdout, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    total = len(plan.plan(cfg, cfg.orders)) + 2  # the parts and 2 full series
    assert len(done) <= at_kill < total  # it was killed in the middle
    _assert_same_rows(study.read_csv(out / "study.csv"), ref)
    assert not (out / ledger.MARKER).exists() and not (out / ledger.RUN_DIR).exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_existing_scheduler_with_two_workers_matches_serial(tiny, tmp_path):
    """An existing cluster: ``dask scheduler`` + two ``dask worker`` processes on 127.0.0.1."""
    _toml, cfg, ref, _res = tiny
    dask = str(Path(_sys.executable).parent / "dask")
    port = str(_free_port())
    addr = f"tcp://127.0.0.1:{port}"
    procs = []
    try:
        procs.append(
            subprocess.Popen(
                [dask, "scheduler", "--host", "127.0.0.1", "--port", port, "--no-dashboard"],
                env=ENV,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
        )
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [dask, "worker", addr, "--nthreads", "1", "--host", "127.0.0.1", *WORKER],
                    env=ENV,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        from dask.distributed import Client

        with Client(addr, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        res = comparison.run_study(
            dataclasses.replace(cfg, scheduler=addr), tmp_path / "o", progress=False
        )
        assert res.tasks_run == len(plan.plan(cfg, cfg.orders)) + 2  # + full series
        _assert_same_rows(study.read_csv(tmp_path / "o" / "study.csv"), ref)
    finally:  # the processes this test started, by their ids
        for q in procs:
            q.terminate()
        for q in procs:
            try:
                q.wait(timeout=5)
            except subprocess.TimeoutExpired:
                q.kill()
                q.wait()


def _interrupt(out: Path, toml: Path, how: str) -> tuple[subprocess.Popen, str, float, list[Path]]:
    # --force: the folder may hold a finished run written through the API (no ledger)
    p = _start_study(out, toml, "--scheduler", "local", "--force")
    _wait_for_parts(out, p)
    workers = _workers(p.pid)
    assert len(workers) == 2
    t0 = time.monotonic()
    if how == "ctrl-c":  # a terminal sends SIGINT to the whole foreground group
        os.killpg(p.pid, signal.SIGINT)
    else:  # plain `kill PID`
        p.send_signal(signal.SIGTERM)
    _stdout, err = p.communicate(timeout=60)
    took = time.monotonic() - t0
    assert _gone(workers) == [], "a worker process survived"
    return p, err, took, [Path(w) for w in out.iterdir()]


def _assert_nothing_looks_complete(out: Path, files: list[Path], earlier=frozenset()):
    names = {f.name for f in files}
    # no new result file: only the unfinished-run marker, the task parts and the ledger of
    # the files wingrom wrote into the folder (study/outdir.py)
    assert names - {".wingrom-files"} == {ledger.MARKER, ledger.RUN_DIR} | earlier, names
    for part in (out / ledger.RUN_DIR / "parts").glob("*.npz"):
        with np.load(part, allow_pickle=False) as z:  # every kept part is whole
            assert "__meta__" in z.files


def test_ctrl_c_then_resume_recomputes_no_finished_task(tiny, tmp_path, monkeypatch, capsys):
    """Ctrl-C (SIGINT) mid-study: the finished tasks are kept and the run resumes."""
    toml, cfg, ref, res = tiny
    out = tmp_path / "o"
    p, err, took, files = _interrupt(out, toml, "ctrl-c")
    assert p.returncode == 130, err
    assert took < 20, f"took {took:.1f} s to stop"
    assert "interrupted by SIGINT" in err and f"--resume {out}" in err
    assert "Traceback" not in err
    _assert_nothing_looks_complete(out, files)
    total = {t.key for t in plan.plan(cfg, cfg.orders)}
    parts = {f.stem for f in (out / ledger.RUN_DIR / "parts").glob("*.npz")}
    kept = parts & total
    assert 0 < len(kept) < len(total)
    assert parts <= total | {f"{d}.full" for d in cfg.models}  # + the full responses

    computed = []
    real = tasks.run_task

    def counting(cfg, task, *args):
        computed.append(task.key)
        return real(cfg, task, *args)

    monkeypatch.setattr(tasks, "run_task", counting)
    assert cli.main(["study", "--resume", str(out), "--scheduler", "none"]) == 0
    summary = capsys.readouterr().out
    assert sorted(computed) == sorted(total - kept)  # none of the kept ones again
    assert f"{len(total) + 2 - len(parts)} tasks run" in summary
    assert f"{len(parts)} tasks resumed" in summary
    assert f"{len(parts)} finished tasks are kept" in err
    _assert_same_rows(study.read_csv(out / "study.csv"), ref)
    assert not (out / ledger.MARKER).exists() and (out / "report.html").is_file()
    with np.load(out / "series.npz") as z, np.load(res.out / "series.npz") as r:
        assert sorted(z.files) == sorted(r.files)


def test_sigterm_stops_the_study_and_its_workers(tiny, tmp_path):
    """SIGTERM (`kill PID` of the main process) mid-study: as Ctrl-C."""
    toml, _cfg, _ref, res = tiny
    out = tmp_path / "o"  # a re-run into the folder of a finished run
    shutil.copytree(res.out, out)
    before = {f.name: f.read_bytes() for f in out.iterdir()}
    p, err, took, files = _interrupt(out, toml, "term")
    assert p.returncode == 143, err
    assert took < 20, f"took {took:.1f} s to stop"
    assert "interrupted by SIGTERM" in err and "Traceback" not in err
    # the earlier run's files are untouched, and INCOMPLETE says the folder is not a result
    _assert_nothing_looks_complete(out, files, frozenset(before))
    assert all((out / name).read_bytes() == data for name, data in before.items())


def test_kill_9_of_the_study_leaves_no_worker_behind(tiny, tmp_path):
    """SIGKILL of the main process cannot be handled: its workers still go within seconds
    (each watches the pipe to the process that started it) and the parts kept are whole."""
    toml, _cfg, _ref, _res = tiny
    out = tmp_path / "o"
    p = _start_study(out, toml, "--scheduler", "local")
    _wait_for_parts(out, p)
    workers = _workers(p.pid)
    assert len(workers) == 2
    p.kill()
    p.communicate(timeout=30)
    assert _gone(workers, timeout=10.0) == [], "a worker outlived the killed study"
    _assert_nothing_looks_complete(out, list(out.iterdir()))


def test_resume_refuses_other_settings_and_a_finished_folder(tiny, tmp_path):
    _toml, cfg, _ref, res = tiny
    out = tmp_path / "o"
    ledger.Ledger(out, comparison.settings_text(cfg))
    other = tmp_path / "other.toml"
    other.write_text(TINY_TOML.replace("duration = 10.0", "duration = 12.0"))
    assert cli.main(["study", "--resume", str(out), "--config", str(other)]) == 2
    assert cli.main(["study", "--resume", str(res.out), "--scheduler", "none"]) == 2
