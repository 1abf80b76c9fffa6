"""Time building the paper wing model and a 400-speed flutter sweep (one BLAS thread).

Writes benchmarks/results/wing.json. Reference in the same run: one dense eigenvalue
computation of the 182-state A (the unit of work of a sweep).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom import aero
from wingrom.files import write_text

OUT = Path(__file__).resolve().parent / "results" / "wing.json"


def main() -> None:
    with threadpool_limits(limits=1):
        t = time.perf_counter()
        wing = aero.Wing.paper()
        sys = wing.state_space(20.0)
        t_build = time.perf_counter() - t
        t = time.perf_counter()
        np.linalg.eigvals(sys.A)
        t_eig = time.perf_counter() - t
        t = time.perf_counter()
        res = aero.flutter(wing, speeds=np.linspace(5.0, 200.0, 400))
        t_sweep = time.perf_counter() - t
    out = {
        **meta(__file__),
        "build_s": t_build,
        "eig_182_s": t_eig,
        "flutter_sweep_400_s": t_sweep,
        "sweep_over_400_eigs": t_sweep / (400 * t_eig),
        "flutter_speed": res.speed,
        "flutter_frequency_hz": res.frequency / (2 * np.pi),
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(OUT, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
