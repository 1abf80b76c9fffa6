"""Time wingrom's "bt" and "mflmr"+SPA against python-control's balred (SLICOT AB09AD).

Same systems, same run, one BLAS thread (threadpoolctl). Writes
benchmarks/results/reduce.json and prints the ratios. Run: ``make bench``.
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import control
import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

import wingrom as wr

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "benchmarks"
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


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main() -> None:
    cases = []
    if (SHARED / "iss.mat").is_file():
        cases.append(("iss (n=270)", wr.load(SHARED / "iss.mat")))
    cases += [
        ("synthetic n=182", synthetic(182)),
        ("synthetic n=500", synthetic(500)),
        ("synthetic n=1000", synthetic(1000)),
    ]
    order = 10
    rows = []
    with threadpool_limits(limits=1):
        blas = [(i["internal_api"], i["num_threads"]) for i in threadpool_info()]
        for name, sys in cases:
            band = (0.0, 0.1 * float(np.max(np.abs(sys.poles()))))
            csys = sys.to_control()
            repeat = 3 if sys.n <= 500 else 1
            # fresh StateSpace per run so no cached Schur form is reused across timings
            fresh = lambda: wr.StateSpace(sys.A, sys.B, sys.C, sys.D)  # noqa: E731
            t_ref = best_of(lambda: control.balred(csys, order), repeat)
            t_bt = best_of(lambda: wr.Balancer(fresh(), "bt").reduce(order), repeat)
            t_fl = best_of(
                lambda: wr.Balancer(fresh(), "mflmr", band).reduce(order, elimination="spa"), repeat
            )
            row = {
                "system": name,
                "n": sys.n,
                "order": order,
                "balred_s": t_ref,
                "wingrom_bt_s": t_bt,
                "wingrom_mflmr_spa_s": t_fl,
                "bt_over_balred": t_bt / t_ref,
                "mflmr_over_balred": t_fl / t_ref,
            }
            rows.append(row)
            print(
                f"{name:18s} balred {t_ref:7.3f}s  bt {t_bt:7.3f}s ({row['bt_over_balred']:.2f}x)"
                f"  mflmr+spa {t_fl:7.3f}s ({row['mflmr_over_balred']:.2f}x)"
            )
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(
        json.dumps(
            {"machine": platform.processor() or platform.machine(), "blas": blas, "results": rows},
            indent=2,
        )
    )
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
