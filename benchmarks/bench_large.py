"""Large sparse models: wingrom's low-rank ``bt`` and ``mflmr``+SPA against pyMOR's BTReductor.

The Oberwolfach steel-profile (rail) models with 1357, 5177 and 20209 states (sparse
descriptor ``E x' = A x + B u``, 7 inputs, 6 outputs), reduced to order 30. Every
(model, tool) pair runs in its own subprocess, one after the other, with one BLAS
thread (threadpoolctl), so each peak RSS (``ru_maxrss``) is that tool's alone; the
times exclude imports and file loading (reported apart). pyMOR is a benchmark-only
extra (``pip install -e '.[bench]'``); without it its rows are ``null``.

For rail_5177 and rail_20209 it also checks that every order
1-50 of ``bt`` and ``mflmr`` (truncation and SPA) is stable, and the ``bt`` error at 200
frequencies (sparse solves of the full model) is below twice the sum of the neglected
HSVs (those the low-rank factors resolve). Writes benchmarks/results/large.json.

Run: ``python benchmarks/bench_large.py`` (about 15 minutes on this machine, most of it the
200 full-model solves of rail_20209 for the checks; ``--no-checks`` keeps the checks of the
last full run, ``--only-checks`` the timed rows of the last run; ``--repeat N`` runs every
tool N times, interleaved, and reports the fastest run of each, ``time_s``, beside all of
them, ``times_s``: this shared virtual machine's timings of one and the same run move by up
to 40 %).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("WINGROM_SHARED", ROOT.parent / "shared")) / "benchmarks"
OUT = ROOT / "benchmarks" / "results" / "large.json"


MODELS = {
    "rail_1357": SHARED / "rail_1357.mat",
    "rail_5177": SHARED / "rail_5177.mat",
    "rail_20209": SHARED / "oberwolfach_rail_20209",
}
ORDER = 30
BAND = (0.0, 1.0)  # rad/s: the rail's poles run from 1.8e-5 rad/s to ~1e3 rad/s
TOOLS = (
    "wingrom_bt",
    "wingrom_mflmr_spa",
    "wingrom_bt_tol10",
    "wingrom_mflmr_spa_tol10",
    "pymor_bt",
)
#: pyMOR's ADI stops at ``||W^T W||_2 <= adi_tol ||B^T B||_2`` with ``adi_tol = 1e-10``
#: (``pymor.solvers.matrix_equations.adi``), the same residual norm as ``lradi``'s; the
#: ``_tol10`` rows run wingrom's ADI to that tolerance, the others to its default 1e-12.
PYMOR_ADI_TOL = 1e-10
NHSV = 80  # leading HSVs kept in each row, to compare the tools' accuracy


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _sigma_max(G: np.ndarray) -> np.ndarray:
    return np.linalg.svd(np.moveaxis(G, 2, 0), compute_uv=False)[:, 0]


def _checks(sys, bals: dict) -> dict:
    """Stability of orders 1-50, and the bt error at 200 frequencies against 2 x the HSV tail."""
    w = np.logspace(-6, 4, 200)
    t = time.perf_counter()
    G = sys.freqresp(w)
    t_full = time.perf_counter() - t
    out: dict = {"freqresp_full_s": t_full}
    for method, bal in bals.items():
        top = min(50, bal.nmin)
        unstable = []
        worst = 0.0
        for elim in ("truncate", "spa"):
            for r in range(1, top + 1):
                rom = bal.reduce(r, elimination=elim)
                if not rom.is_stable():
                    unstable.append((elim, r))
                if method == "bt":
                    err = float(np.max(_sigma_max(G - rom.freqresp(w))))
                    bound = 2.0 * float(np.sum(bal.hsv[r:]))
                    worst = max(worst, err / bound)
        out[method] = {"orders": top, "unstable": unstable}
        if method == "bt":
            out[method]["max_error_over_2tail"] = worst
    return out


def run_one(model: str, tool: str) -> dict:
    """One (model, tool) pair, in this process (called in a subprocess by main)."""

    with threadpool_limits(limits=1):
        import wingrom as wr

        t = time.perf_counter()
        path = MODELS[model]
        sys_ = wr.load(path, sparse=True) if path.suffix == ".mat" else wr.load(path)
        t_load = time.perf_counter() - t
        row: dict = {"model": model, "n": sys_.n, "tool": tool, "load_s": t_load}
        if tool == "pymor_bt":
            try:
                from pymor.models.iosys import LTIModel
                from pymor.reductors.bt import BTReductor
            except ImportError:
                return {**row, "time_s": None, "note": "pyMOR not installed"}
            fom = LTIModel.from_matrices(sys_.A, np.array(sys_.B), np.array(sys_.C), E=sys_.E)
            t = time.perf_counter()
            red = BTReductor(fom)
            rom = red.reduce(ORDER)
            row["time_s"] = time.perf_counter() - t
            row["order"] = rom.order
            row["hsv"] = np.asarray(red._hankel_svd()[1])[:NHSV].tolist()
            row["adi_tol"] = PYMOR_ADI_TOL
        else:
            bt = tool.startswith("wingrom_bt")
            method, elim, band = ("bt", "truncate", None) if bt else ("mflmr", "spa", BAND)
            opts = {"tol": PYMOR_ADI_TOL} if tool.endswith("_tol10") else {}
            t = time.perf_counter()
            bal = wr.Balancer(sys_, method, band, solver="lowrank", solver_options=opts or None)
            rom = bal.reduce(ORDER, elimination=elim)
            row["time_s"] = time.perf_counter() - t
            info = bal.lowrank
            row.update(
                order=rom.n,
                stable=rom.is_stable(),
                band=band,
                adi_iterations=[info.controllability.iterations, info.observability.iterations],
                adi_residuals=[info.controllability.residual, info.observability.residual],
                factor_ranks=[bal.factors.Zc_dense.shape[1], bal.factors.Zo_dense.shape[1]],
                hsv_resolved=int(bal.hsv.size),
                hsv_reliable=info.nreliable,
                band_stats=info.band,
                rom_hinf_note="see checks",
                adi_tol=opts.get("tol", 1e-12),
                hsv=bal.hsv[:NHSV].tolist(),
            )
        row["peak_rss_mb"] = _rss_mb()
        return row


def run_checks(model: str) -> dict:
    """The stability and error-bound checks on one model (a subprocess of its own)."""

    with threadpool_limits(limits=1):
        import wingrom as wr

        path = MODELS[model]
        sys_ = wr.load(path, sparse=True) if path.suffix == ".mat" else wr.load(path)
        bals = {
            "bt": wr.Balancer(sys_, "bt", solver="lowrank"),
            "mflmr": wr.Balancer(sys_, "mflmr", BAND, solver="lowrank"),
        }
        return {"model": model, **_checks(sys_, bals), "peak_rss_mb": _rss_mb()}


def _hsv_agreement(mine: dict) -> dict:
    """Largest relative HSV difference (above 1e-6 sigma_1) against ``wingrom_bt``."""
    ref = np.asarray(mine["wingrom_bt"].get("hsv", []))
    if ref.size == 0:
        return {}
    k = int(np.sum(ref > 1e-6 * ref[0]))
    out = {"hsv_above_1e-6": k}
    for tool in ("wingrom_bt_tol10", "pymor_bt"):
        h = np.asarray(mine.get(tool, {}).get("hsv", []))
        if h.size >= k:
            out[tool] = float(np.max(np.abs(h[:k] - ref[:k]) / ref[:k]))
    return out


def _child(args: list[str]) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run(
        [sys.executable, __file__, *args], capture_output=True, text=True, env=env, check=False
    )
    if out.returncode != 0:
        return {"args": args, "error": out.stderr.strip().splitlines()[-1:]}
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    from wingrom.files import write_text

    rows, checks, summary = [], [], []
    repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 1
    only_checks = "--only-checks" in sys.argv  # keep the timed rows, redo the checks
    last = json.loads(OUT.read_text()) if OUT.is_file() else {}
    kept_rows = last.get("rows", [])
    if only_checks:
        summary = last.get("hsv_agreement", [])
        repeat = last.get("repeat", 1)
    for model, path in MODELS.items():
        if not path.exists():
            print(f"{model}: not found at {path}; skipped")
            continue
        runs: dict[str, list[dict]] = {tool: [] for tool in TOOLS}
        if only_checks:
            rows += [r for r in kept_rows if r.get("model") == model]
            chk = _child(["--checks", model]) if model != "rail_1357" else None
            if chk:
                checks.append(chk)
                print(f"{model:11s} checks: {json.dumps(chk)}")
            continue
        for rep in range(repeat):  # the tools interleaved, so slow spells hit them alike
            for tool in TOOLS:
                row = _child(["--one", model, tool])
                row["repeat"] = rep
                runs[tool].append(row)
                t = row.get("time_s")
                print(
                    f"{model:11s} {tool:24s} "
                    + (f"{t:8.2f} s" if t is not None else "     n/a  ")
                    + f"  peak RSS {row.get('peak_rss_mb', float('nan')):7.0f} MB"
                )
        for those in runs.values():
            times = [r["time_s"] for r in those if r.get("time_s") is not None]
            best = dict(those[0])
            if times:
                best["time_s"] = min(times)
                best["times_s"] = times
            rows.append(best)
        mine = {r["tool"]: r for r in rows if r.get("model") == model}
        if mine.get("pymor_bt", {}).get("time_s"):
            ref = mine["pymor_bt"]["time_s"]
            print(
                f"{model:11s} ratios to pyMOR: bt {mine['wingrom_bt']['time_s'] / ref:.2f}x "
                f"({mine['wingrom_bt_tol10']['time_s'] / ref:.2f}x at tol 1e-10), mflmr+SPA "
                f"{mine['wingrom_mflmr_spa']['time_s'] / ref:.2f}x "
                f"({mine['wingrom_mflmr_spa_tol10']['time_s'] / ref:.2f}x at tol 1e-10)"
            )
            accuracy = _hsv_agreement(mine)
            summary.append({"model": model, **accuracy})
            print(f"{model:11s} HSVs above 1e-6 sigma_1 against wingrom_bt (tol 1e-12): {accuracy}")
        if model != "rail_1357" and "--no-checks" not in sys.argv:
            chk = _child(["--checks", model])
            checks.append(chk)
            print(f"{model:11s} checks: {json.dumps(chk)}")
    if "--no-checks" in sys.argv and OUT.is_file():  # keep the checks of the last full run
        checks = json.loads(OUT.read_text()).get("checks", [])
    result = {
        **meta(__file__),
        "blas_threads": 1,
        "order": ORDER,
        "mflmr_band_rad_s": BAND,
        "pymor_adi_tol": PYMOR_ADI_TOL,
        "repeat": repeat,
        "rows": rows,
        "hsv_agreement": summary,
        "checks": checks,
    }
    write_text(OUT, json.dumps(result, indent=2, default=float) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    if len(sys.argv) >= 4 and sys.argv[1] == "--one":
        print(json.dumps(run_one(sys.argv[2], sys.argv[3]), default=float))
    elif len(sys.argv) >= 3 and sys.argv[1] == "--checks":
        print(json.dumps(run_checks(sys.argv[2]), default=float))
    else:
        main()
