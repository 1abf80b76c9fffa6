"""Our covariance-driven SSI against pyOMA2's SSI-cov on the same tracks, one thread.

Pixel tracks of the synthetic campaign's wing (:mod:`wingrom.experiments.synthetic`)
at five airspeeds (0.45-0.87 of the flutter speed), 30 s at 200 frames/s: the true
pixels through a camera with lens distortion (k1 = -0.15) plus 0.05 px noise,
undistorted with the camera file, several excitation seeds each. Every mode below 30 Hz
with damping under 0.1 is compared with the truth (the model's eigenvalues):

* ``wingrom`` - :func:`wingrom.estimation.ssi.ssi_cov` as ``wingrom identify`` calls it
  (automatic selection of the stable poles, jackknife 95 % intervals);
* ``pyoma2`` - pyOMA2's ``SSI`` (method ``cov``, same block rows, orders 0-30), its
  modes picked by ``mpe`` at the *true* frequencies (``order_in="find_min"``, 5 %
  tolerance) - it is told where to look, ours is not.

Reported: found / total, frequency and damping errors, our interval coverage, and the
time ratio pyOMA2 / wingrom. Needs the ``bench`` extra (pyoma-2). Writes
benchmarks/results/identify.json.

    python benchmarks/bench_identify.py [--seeds 4]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
from provenance import meta
from threadpoolctl import threadpool_limits

from wingrom.aero import flutter
from wingrom.estimation.ssi import block_rows, ssi_cov
from wingrom.experiments import synthetic as syn
from wingrom.experiments.identify import DAMPING_MAX, ORDERS, model_modes
from wingrom.experiments.inputs import load_camera, load_wing, undistort
from wingrom.files import write_text

OUT = Path(__file__).resolve().parent / "results" / "identify.json"
DIST = np.array([-0.15, 0.02, 0.0, 0.0, 0.0])
RATE = 200.0


def _pyoma(z: np.ndarray, lags: int, freqs: list[float]) -> tuple[np.ndarray, np.ndarray]:
    from pyoma2.algorithms import SSI
    from pyoma2.setup import SingleSetup

    setup = SingleSetup(z, fs=RATE)
    alg = SSI(name="cov", method="cov", br=lags, ordmax=30)
    setup.add_algorithms(alg)
    setup.run_by_name("cov")
    f = np.full(len(freqs), np.nan)
    x = np.full(len(freqs), np.nan)
    for i, f0 in enumerate(freqs):  # one at a time: a mode it cannot find is a miss
        try:
            setup.mpe("cov", sel_freq=[f0], order_in="find_min")
            r = setup["cov"].result
            f[i], x[i] = float(np.ravel(r.Fn)[0]), float(np.ravel(r.Xi)[0])
        except Exception:  # pyOMA2 raises when no stable pole is near
            pass
    return f, x


def _main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--duration", type=float, default=30.0)
    a = ap.parse_args()
    warnings.filterwarnings("ignore")
    d = Path(tempfile.mkdtemp())
    wing, cam = syn.write_files(d, DIST, RATE)
    wf, cf = load_wing(wing), load_camera(cam)
    vf = flutter(wf.wing, speeds=np.linspace(2, 100, 300), zeta=wf.zeta).speed
    rows = []
    t_ours = t_pyoma = 0.0
    with threadpool_limits(1):
        for frac in (0.45, 0.555, 0.66, 0.765, 0.87):
            V = frac * vf
            mm = model_modes(wf, V, 1.225, 0.4 * RATE)
            light = [m for m in mm if m["frequency_hz"] < 30 and m["damping"] < 0.1]
            f1 = min(m["frequency_hz"] for m in mm if m["damping"] < DAMPING_MAX)
            for seed in range(a.seeds):
                disp = syn.simulate_markers(wf, V, 1.225, a.duration, RATE, seed=seed)
                px = syn.project(syn.camera(rate=RATE), DIST, wf.base()[None] + disp)
                rng = np.random.default_rng(1000 + seed)
                px = px + 0.05 * rng.standard_normal(px.shape)
                z = undistort(px, cf).reshape(px.shape[0], -1)
                refs = np.argsort(np.nanvar(z, axis=0))[::-1][:6]
                lags = block_rows(RATE, f1, refs.size, ORDERS[-1])
                t0 = time.perf_counter()
                ours = ssi_cov(z, 1 / RATE, lags=lags, orders=ORDERS, f_max=80.0, refs=refs)
                t_ours += time.perf_counter() - t0
                t0 = time.perf_counter()
                pf, px_ = _pyoma(z - z.mean(axis=0), lags, [m["frequency_hz"] for m in light])
                t_pyoma += time.perf_counter() - t0
                for i, m in enumerate(light):
                    row = {
                        "fraction": frac,
                        "seed": seed,
                        "true_f": m["frequency_hz"],
                        "true_z": m["damping"],
                    }
                    near = [
                        x for x in ours.modes if abs(x.frequency / m["frequency_hz"] - 1) < 0.05
                    ]
                    if near:
                        x = min(near, key=lambda x: abs(x.frequency - m["frequency_hz"]))
                        row["wingrom"] = {
                            "f_err_pct": 100 * (x.frequency / m["frequency_hz"] - 1),
                            "z_err": x.damping - m["damping"],
                            "inside": bool(
                                x.damping_interval[0] <= m["damping"] <= x.damping_interval[1]
                            ),
                        }
                    if np.isfinite(pf[i]):
                        row["pyoma2"] = {
                            "f_err_pct": 100 * (pf[i] / m["frequency_hz"] - 1),
                            "z_err": px_[i] - m["damping"],
                        }
                    rows.append(row)
                    print(json.dumps(row), flush=True)

    def summary(key: str) -> dict:
        got = [r[key] for r in rows if key in r]
        out = {"found": len(got), "total": len(rows)}
        if got:
            fe = np.array([g["f_err_pct"] for g in got])
            ze = np.array([g["z_err"] for g in got])
            zr = np.array(
                [
                    abs(g["z_err"]) / r["true_z"]
                    for g, r in zip(got, [r for r in rows if key in r], strict=True)
                ]
            )
            out.update(
                max_abs_f_err_pct=float(np.max(np.abs(fe))),
                rms_f_err_pct=float(np.sqrt(np.mean(fe**2))),
                rms_z_err=float(np.sqrt(np.mean(ze**2))),
                median_rel_z_err_pct=float(100 * np.median(zr)),
                within_2pct_and_0015=int(np.sum((np.abs(fe) < 2) & (np.abs(ze) <= 0.015))),
            )
            if key == "wingrom":
                out["inside_interval"] = int(sum(g["inside"] for g in got))
                out["all_three"] = int(
                    sum(
                        g["inside"] and abs(g["f_err_pct"]) < 2 and abs(g["z_err"]) <= 0.015
                        for g in got
                    )
                )
        return out

    res = {
        "wingrom": summary("wingrom"),
        "pyoma2": summary("pyoma2"),
        "seconds_wingrom": t_ours,
        "seconds_pyoma2": t_pyoma,
        "time_ratio_pyoma2_over_wingrom": t_pyoma / t_ours,
        "rows": rows,
        **meta(__file__),
        "threads": 1,
    }
    print(json.dumps({k: v for k, v in res.items() if k != "rows"}, indent=2))
    write_text(OUT, json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    _main()
