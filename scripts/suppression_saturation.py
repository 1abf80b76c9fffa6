"""The scheduled loop under the CS-25 gusts with the flap actuator saturating.

From the files of a ``wingrom suppress --out DIR`` run alone (``plant_<V>.npz``,
``controller_<V>.npz``): the FULL plant sampled by ZOH over sub-steps of the frame, the
controller's map with its sign and one frame of delay, 0.1 px pixel noise (seed 0), and the
actuator's rate and deflection held at their limits whenever the linear step would carry them
past (after each sub-step the flap rate is clipped to the rate limit, the deflection to the
deflection limit with an outward rate set to zero: a rate- and position-limited servo). For
each gust: the linear loop's and the saturated loop's peak flap rate, the time the rate spends
on its limit, the peak root bending and tip heave, and whether the saturated loop comes back
(the RMS root bending over the record's last 0.5 s against the linear loop's).

Run: .venv/bin/python scripts/suppression_saturation.py DIR [--factors 1.1 1.2] [--substeps 10]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import scipy.linalg as sla

from wingrom.aero import gust
from wingrom.experiments import suppression as S
from wingrom.study.config import SuppressionConfig


def _names(a) -> list[str]:
    return [str(v) for v in np.asarray(a).ravel()]


def _run(plant, ctrl, w, ns, limits, noise_px, saturate):
    """Frame-by-frame loop; returns per-frame flap rate, deflection, root bending, tip heave."""
    outs, ins = _names(plant["output_names"]), _names(plant["input_names"])
    rows = [outs.index(n) for n in _names(ctrl["input_names"])]
    A, B, C, D = plant["A"], plant["B"], plant["C"], plant["D"]
    n = A.shape[0]
    dt = float(ctrl["dt"])
    iu, iw = ins.index("flap"), ins.index("gust")
    M = sla.expm(np.block([[A, B[:, [iu, iw]]], [np.zeros((2, n + 2))]]) * (dt / ns))
    Ad, Bu, Bw = M[:n, :n], M[:n, n], M[:n, n + 1]
    i_def = int(np.flatnonzero(C[outs.index("flap_deflection")])[0])
    i_rate = int(np.flatnonzero(C[outs.index("flap_rate")])[0])
    watch = [outs.index(k) for k in ("root_bending", "tip_heave")]
    Ac, Bc, Cc = ctrl["A"], ctrl["B"], ctrl["C"]
    s = int(ctrl["feedback_sign"])
    rng = np.random.default_rng(0)
    x, xc = np.zeros(n), np.zeros(Ac.shape[0])
    rec = np.zeros((w.size, 4))
    on_limit = 0
    for k in range(w.size):
        u = s * float(Cc[0] @ xc)
        y = C[rows] @ x + D[rows, iw] * w[k] + noise_px * rng.standard_normal(len(rows))
        rec[k] = (x[i_rate], x[i_def], *(C[watch] @ x + D[watch, iw] * w[k]))
        for _ in range(ns):
            x = Ad @ x + Bu * u + Bw * w[k]
            if saturate:
                if abs(x[i_rate]) > limits[1]:
                    x[i_rate] = np.sign(x[i_rate]) * limits[1]
                    on_limit += 1
                if abs(x[i_def]) > limits[0]:
                    x[i_def] = np.sign(x[i_def]) * limits[0]
                    if x[i_rate] * x[i_def] > 0:
                        x[i_rate] = 0.0
        xc = Ac @ xc + Bc @ y
    return rec, on_limit * dt / ns


def main() -> None:
    """Print one markdown row per airspeed and gust."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="output folder of wingrom suppress")
    ap.add_argument("--factors", type=float, nargs="*", default=[1.1, 1.2])
    ap.add_argument("--substeps", type=int, default=10)
    ap.add_argument("--tail", type=float, default=2.0, help="seconds after each gust")
    args = ap.parse_args()
    cfg = SuppressionConfig()
    s = json.loads((args.run / "suppression.json").read_text())
    vf = float(s["open_loop_flutter_speed"])
    speeds = s["speeds_analysed"]
    act = (s["limits"]["max_deflection"], s["limits"]["max_rate"])
    print(
        "| V / V_f | H (m) | linear: peak rate | saturated: peak rate, time on the rate limit "
        "| peak root bending linear / saturated (N m) | peak tip heave linear / saturated (m) "
        "| last 0.5 s RMS root bending linear / saturated (N m) |"
    )
    print("|---|---|---|---|---|---|---|")
    for f in args.factors:
        V = min(speeds, key=lambda v, f=f: abs(v - f * vf))
        plant = np.load(args.run / f"plant_{V:g}.npz")
        ctrl = np.load(args.run / f"controller_{V:g}.npz")
        for H_full in S.CS25_GRADIENTS:
            Vg = round(f * vf, 6)  # the run's airspeed (the file name rounds it further)
            H, U = cfg.cs25_gust(H_full, Vg, vf)
            _, w = gust.one_minus_cosine(
                Vg, H, 2 * H / Vg + args.tail, cfg.frame_rate, U_ds=U, start=0.05
            )
            lin, _ = _run(plant, ctrl, w[:, 0], args.substeps, act, cfg.noise_px, False)
            sat, t_on = _run(plant, ctrl, w[:, 0], args.substeps, act, cfg.noise_px, True)
            tail = int(0.5 * cfg.frame_rate)
            rms = [float(np.sqrt(np.mean(r[-tail:, 2] ** 2))) for r in (lin, sat)]
            print(
                f"| {V / vf:.2f} | {H_full:g} | {np.max(np.abs(lin[:, 0])):.2f} "
                f"| {np.max(np.abs(sat[:, 0])):.2f}, {1e3 * t_on:.1f} ms "
                f"| {np.max(np.abs(lin[:, 2])):.1f} / {np.max(np.abs(sat[:, 2])):.1f} "
                f"| {np.max(np.abs(lin[:, 3])):.4f} / {np.max(np.abs(sat[:, 3])):.4f} "
                f"| {rms[0]:.3f} / {rms[1]:.3f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
