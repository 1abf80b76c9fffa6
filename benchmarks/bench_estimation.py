"""Filter steps per second on the paper wing's camera model, one BLAS thread.

Full-order (182 states) and reduced-order (MFLMR of the camera model, order from the
default config) models, each with the time-varying Kalman filter and the steady-state
filter, all fed the same 500 fps frames of 26 markers (52 pixel coordinates). Writes
benchmarks/results/estimation.json with full_kf_hz, reduced_kf_hz, full_ss_hz,
reduced_ss_hz and the ratios; the reference is the full-order time-varying filter
measured in the same run.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom import estimation
from wingrom.files import write_text
from wingrom.reduction import Balancer
from wingrom.study import config, scenario

OUT = Path(__file__).resolve().parent / "results" / "estimation.json"


def rate(fn, frames: np.ndarray, repeats: int = 3) -> float:
    best = np.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn(frames)
        best = min(best, time.perf_counter() - t)
    return frames.shape[0] / best


def main() -> None:
    cfg = config.StudyConfig()
    with threadpool_limits(limits=1):
        s = scenario.setup(cfg, cfg.airspeed)
        band = cfg.estimation.band_rad()
        rom = Balancer(s.cam_sys, "mflmr", band).reduce(cfg.est_order)
        z = scenario.record(s, cfg, cfg.seed)["z"]
        full_m, rom_m = scenario.filter_model(s, s.cam_sys, cfg), scenario.filter_model(s, rom, cfg)
        full_ss, rom_ss = estimation.SteadyStateFilter(full_m), estimation.SteadyStateFilter(rom_m)

        def ss_run(f):
            def go(frames):
                for k in range(frames.shape[0]):
                    f.step(frames[k])

            return go

        out = {
            "full_kf_hz": rate(lambda fr: estimation.kalman_filter(full_m, fr), z[:400], 2),
            "reduced_kf_hz": rate(lambda fr: estimation.kalman_filter(rom_m, fr), z[:5000]),
            "full_ss_hz": rate(ss_run(full_ss), z[:5000]),
            "reduced_ss_hz": rate(ss_run(rom_ss), z),
        }
    out["reduced_ss_over_full_kf"] = out["reduced_ss_hz"] / out["full_kf_hz"]
    out["reduced_kf_over_full_kf"] = out["reduced_kf_hz"] / out["full_kf_hz"]
    out["full_ss_over_full_kf"] = out["full_ss_hz"] / out["full_kf_hz"]
    out["states"] = {"full": s.cam_sys.n, "reduced": rom.n, "measurements": int(s.z0.size)}
    out["camera_fps"] = cfg.camera_rate_hz
    out.update(meta(__file__))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    write_text(OUT, json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
