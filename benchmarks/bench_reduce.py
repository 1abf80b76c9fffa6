"""Time wingrom's "bt" and "mflmr"+SPA against python-control's balred (SLICOT AB09AD).

Same systems, same run, one BLAS thread (threadpoolctl). Writes
benchmarks/results/reduce.json and prints the ratios. Run: ``make bench``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import control
import numpy as np
from provenance import meta
from threadpoolctl import threadpool_info, threadpool_limits

import wingrom as wr
from wingrom import study
from wingrom.files import write_text
from wingrom.study import StudyConfig

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("WINGROM_SHARED", ROOT.parent / "shared")) / "benchmarks"
OUT = ROOT / "benchmarks" / "results" / "reduce.json"


def synthetic(n: int, seed: int = 0) -> wr.StateSpace:
    """Lightly damped modal MIMO system (2 inputs, 2 outputs), modes over four decades."""
    rng = np.random.default_rng(seed)
    k = n // 2
    wn = 10.0 ** rng.uniform(0, 4, k)
    z = rng.uniform(0.005, 0.05, k)
    A = np.zeros((n, n))
    for i in range(k):
        sig, wd = -z[i] * wn[i], wn[i] * np.sqrt(1 - z[i] ** 2)
        A[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] = [[sig, wd], [-wd, sig]]
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    return wr.StateSpace(
        Q @ A @ Q.T, Q @ rng.standard_normal((n, 2)), rng.standard_normal((2, n)) @ Q.T
    )


def interleaved(fns: dict, rounds: int) -> tuple[dict, dict]:
    """Time each callable once per round, in turn, for ``rounds`` rounds.

    Returns the best time of each and, per callable, the median over rounds of its time
    divided by the first callable's time in the same round: on a shared machine whose
    speed drifts, a paired ratio is steadier than a ratio of two separate minima.
    """
    times: dict = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t)
    ref = np.array(times[next(iter(fns))])
    best = {k: min(v) for k, v in times.items()}
    paired = {k: float(np.median(np.array(v) / ref)) for k, v in times.items()}
    return best, paired


def main() -> None:
    cfg = StudyConfig()
    wing_band = cfg.band_rad()  # the paper's 0-150 Hz
    cases = [
        (f"paper wing, {m} damping (n=182)", study.build_model(cfg, m), wing_band)
        for m in ("modal", "asjes")
    ]
    for name in ("heat-cont", "random", "iss"):
        if (SHARED / f"{name}.mat").is_file():
            sys = wr.load(SHARED / f"{name}.mat")
            cases.append((f"{name} (n={sys.n})", sys, None))
    cases += [(f"synthetic n={n}", synthetic(n), None) for n in (182, 500, 1000)]
    order = 10
    rows = []
    with threadpool_limits(limits=1):
        blas = [(i["internal_api"], i["num_threads"]) for i in threadpool_info()]
        for name, sys, band in cases:
            if band is None:
                band = (0.0, 0.1 * float(np.max(np.abs(sys.poles()))))
            csys = sys.to_control()
            rounds = 15 if sys.n <= 300 else (5 if sys.n <= 500 else 2)
            # fresh StateSpace per run so no cached Schur form is reused across timings
            fresh = lambda: wr.StateSpace(sys.A, sys.B, sys.C, sys.D)  # noqa: E731
            best, paired = interleaved(
                {
                    "balred": lambda: control.balred(csys, order),
                    "bt": lambda: wr.Balancer(fresh(), "bt").reduce(order),
                    "mflmr": lambda: wr.Balancer(fresh(), "mflmr", band).reduce(
                        order, elimination="spa"
                    ),
                },
                rounds,
            )
            t_ref, t_bt, t_fl = best["balred"], best["bt"], best["mflmr"]
            row = {
                "system": name,
                "n": sys.n,
                "order": order,
                "rounds": rounds,
                "balred_s": t_ref,
                "wingrom_bt_s": t_bt,
                "wingrom_mflmr_spa_s": t_fl,
                "bt_over_balred": t_bt / t_ref,
                "mflmr_over_balred": t_fl / t_ref,
                "bt_over_balred_paired_median": paired["bt"],
                "mflmr_over_balred_paired_median": paired["mflmr"],
            }
            rows.append(row)
            print(
                f"{name:18s} balred {t_ref:7.3f}s  bt {t_bt:7.3f}s ({row['bt_over_balred']:.2f}x)"
                f"  mflmr+spa {t_fl:7.3f}s ({row['mflmr_over_balred']:.2f}x)"
                f"  paired medians bt {paired['bt']:.2f} mflmr {paired['mflmr']:.2f}"
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(
        OUT,
        json.dumps(
            {**meta(__file__), "blas_in_run": blas, "results": rows},
            indent=2,
        )
        + "\n",
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
