"""The flap's deflection and rate under the CS-25 1-cos gusts, per design (docs/suppression.md, 7).

On the FULL-order plant with one frame of delay, for each design: margins at the flap input,
the closed-loop spectral radius and the peak flap deflection and rate over the scaled
CS-25.341(a) gusts of ``wingrom suppress`` (``cs25_gusts``): with the 0.1 px pixel noise,
without it, and the noise alone (no gust). Designs:

* the gust-alleviation LQG designed at 0.8 x, checked at 0.5 x, at the factors asked for
  below the switch and just below the switch (margins, closed-loop radius also at 0.9 x,
  peaks, root-bending RMS under the Dryden gust over the config's record and stationary):
  the retained frequency-shaped design (root bending weighted through a low-pass, the flap
  command through a high-pass), variants of its weights, and the unshaped LQG before it.
  Its gusts are the command's, ``SuppressionConfig.cs25_gust``: a fixed velocity scale
  V_C,model / 130 m/s and CS-25.341(a)(5)(ii)'s U_ref halved from V_C to V_D;
* the flutter LQG/LTR of the interpolated schedule's basis at 1.1 and 1.2 x: the retained
  weights with and without the lead, the LQR flap weight raised towards the minimum-energy
  limit, a slower Kalman predictor, first-order roll-offs on the command, the flap rate
  weighted in the LQR.

Run: .venv/bin/python scripts/suppression_gust_trials.py [--factors 0.8 1.1 1.2]
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np
import scipy.linalg as sla

from wingrom.aero import gust
from wingrom.aero.flutter import flutter
from wingrom.experiments import suppression as S
from wingrom.lti.simulate import discretize
from wingrom.lti.system import StateSpace
from wingrom.metrics import rms
from wingrom.reduction.api import reduce
from wingrom.study.config import SuppressionConfig
from wingrom.suppression.analysis import closed_loop, gust_response, margins, spectral_radius
from wingrom.suppression.design import (
    OutputWeight,
    frequency_weighted,
    lead,
    lqg,
    shaped_lqg,
)
from wingrom.suppression.schedule import common_basis, project

#: Unshaped: the root bending weighted as it is, no high-pass on the flap command.
_FLAT = dict(alleviation_corner_hz=0.0, alleviation_highpass_weight=0.0)
#: Gust-alleviation designs: name and the changes to the retained settings.
ALLEVIATION = (
    ("retained (root bending low-passed 0.2 Hz, command high-passed 1.5 Hz, 1e5)", {}),
    ("unshaped, flap weight 1e4, root bending 1.3 (before)", _FLAT),
    ("unshaped, flap weight 1e5", dict(_FLAT, alleviation_effort_weight=1e5)),
    ("unshaped, flap weight 2e5", dict(_FLAT, alleviation_effort_weight=2e5)),
    ("unshaped, root bending 0.1", dict(_FLAT, alleviation_weight=0.1)),
    ("root bending low-passed only", dict(alleviation_highpass_weight=0.0)),
    ("command high-passed only", dict(alleviation_corner_hz=0.0)),
    ("high-pass weight 6e4", dict(alleviation_highpass_weight=6e4)),
    ("high-pass weight 3e5", dict(alleviation_highpass_weight=3e5)),
    (
        "low-pass 0.3 Hz, high-pass 3 Hz, 3e5",
        dict(
            alleviation_corner_hz=0.3, alleviation_highpass_hz=3.0, alleviation_highpass_weight=3e5
        ),
    ),
    ("low-pass two sections", dict(alleviation_corner_order=2)),
    ("high-pass two sections", dict(alleviation_highpass_order=2)),
    ("recovery 0.3", dict(alleviation_recovery=0.3)),
    ("flap weight 1e3", dict(alleviation_effort_weight=1e3)),
    ("reduced order 8", dict(order=8)),
    ("reduced order 16", dict(order=16)),
    # the gust as the Dryden filter's state in the design model (LQR feedforward on it)
    ("Dryden gust model, high-pass 3 Hz, 3e6", dict(dryden=3e6)),
    ("Dryden gust model, high-pass 3 Hz, 4e6", dict(dryden=4e6)),
)


def _dryden_alleviation(cfg, plants, V: float, highpass: float):
    """The retained design with the Dryden filter between white noise and the ROM's gust."""
    g = plants(V)
    npx = g.meta["n_pixels"]
    rom = reduce(g.select(outputs=[*g.output_names[:npx], "root_bending"]), cfg.order, "mflmr",
                 band=cfg.band_rad())  # fmt: skip
    f = gust.dryden_filter(V, cfg.gust_sigma, cfg.gust_length)
    bw, dw = rom.B[:, 1:2], rom.D[:, 1:2]
    A = np.block([[rom.A, bw @ f.C], [np.zeros((f.n, rom.n)), f.A]])
    B = np.block([[rom.B[:, :1], bw @ f.D], [np.zeros((f.n, 1)), f.B]])
    C, D = np.hstack([rom.C, dw @ f.C]), np.hstack([rom.D[:, :1], dw @ f.D])
    aug = StateSpace(A, B, C, D, input_names=[rom.input_names[0], "white_noise"],
                     output_names=rom.output_names)  # fmt: skip
    w = OutputWeight("root_bending", cfg.alleviation_weight, corner_hz=cfg.alleviation_corner_hz)
    return shaped_lqg(frequency_weighted(aug, npx, [w]), 1.0 / cfg.frame_rate,
                      highpass_weight=highpass, highpass_hz=3.0, state_weight=0.0,
                      effort_weight=cfg.alleviation_effort_weight, performance_weight=1.0,
                      n_measured=npx, noise_px=cfg.noise_px,
                      recovery=cfg.alleviation_recovery)  # fmt: skip


#: Flutter designs: name and the changes to the retained one (``pole``: of its lead).
FLUTTER = (
    ("retained", None),
    ("no filter", dict(filt=None)),
    ("flap weight 1e8", dict(effort=1e8, filt=None)),
    ("flap weight 1e9, recovery 0.3", dict(effort=1e9, recovery=0.3, filt=None)),
    ("design noise 1 px", dict(noise=1.0, filt=None)),
    ("roll-off z / (z - 0.3)", dict(filt=(1.0, 0.0, 0.3))),
    ("lead + roll-off: lead gain, zero, pole -0.3", dict(pole=-0.3)),
    ("flap rate weight 1e3", dict(rate=1e3, filt=None)),
    ("flap rate weight 1e4", dict(rate=1e4, filt=None)),
)


def _peaks(cfg, plants, V, k, vf) -> tuple[float, float, float, float, float, float]:
    """Peak abs deflection and rate under the command's CS-25 gusts: with noise, without, alone."""
    names = ["flap_deflection", "flap_rate"]
    with_n, without, longest = [0.0, 0.0], [0.0, 0.0], 0
    for H_full in S.CS25_GRADIENTS:
        H, U = cfg.cs25_gust(H_full, V, vf)
        _, w = gust.one_minus_cosine(V, H, 2 * H / V + 1.0, cfg.frame_rate, U_ds=U, start=0.05)
        longest = max(longest, w.shape[0])
        for store, noise in ((with_n, cfg.noise_px), (without, 0.0)):
            r = gust_response(plants(V), k, w[:, 0], names, noise_px=noise)
            for i, n in enumerate(names):
                store[i] = max(store[i], float(np.max(np.abs(r[n]))))
    r = gust_response(plants(V), k, np.zeros(longest), names, noise_px=cfg.noise_px)
    alone = [float(np.max(np.abs(r[n]))) for n in names]
    return (*with_n, *without, *alone)


def _stationary_rms(cfg, plants, V: float, k) -> float:
    """RMS root bending under stationary Dryden turbulence (and the pixel noise with ``k``).

    The record-free value: the discrete Lyapunov covariance of the loop driven by the
    Dryden filter sampled exactly at the frame (Van Loan), as ``gust.dryden`` samples it.
    """
    g, dt = plants(V), 1.0 / cfg.frame_rate
    f = gust.dryden_filter(V, cfg.gust_sigma, cfg.gust_length)
    n = f.n
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n], M[:n, n:], M[n:, n:] = -f.A, f.B @ f.B.T, f.A.T
    E = sla.expm(M * dt)
    Af = E[n:, n:].T
    Qf = Af @ E[:n, n:]
    if k is None:
        Ad, Bd = discretize(g, dt)
        Acl, Bw, Bv = Ad, Bd[:, 1:], np.zeros((g.n, 0))
    else:
        Acl, Bw, Bv = closed_loop(g, k)
    N = Acl.shape[0]
    A = np.block([[Acl, Bw @ f.C], [np.zeros((n, N)), Af]])
    Q = np.zeros((N + n, N + n))
    Q[:N, :N] = cfg.noise_px**2 * Bv @ Bv.T
    Q[N:, N:] = 0.5 * (Qf + Qf.T)
    P = sla.solve_discrete_lyapunov(A, Q)
    i = g.output_names.index("root_bending")
    c = np.concatenate([g.C[i], np.zeros(N - g.n), g.D[i, 1] * f.C[0]])
    return float(np.sqrt(c @ P @ c))


def _alleviation_rows(cfg, plants, vf: float, act, factors) -> None:
    """Rows per alleviation design: its peaks at each of ``factors``, at 0.5 x and just below
    the switch (``held``: the fraction of the gust within both limits there, with the noise)."""
    print(
        "\n| design | at | gain margin 0.5 x / here | phase margin 0.5 x / here "
        "| abs(z) 0.5 / here / 0.9 x | peak rad / rad/s | without noise | noise alone "
        "| held | Dryden root-bending RMS, 10 s record | stationary |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    V5, V9 = round(0.5 * vf, 6), round(0.9 * vf, 6)
    top = round((cfg.switch_factor - 1e-4) * vf, 6)  # the fastest airspeed it flies at
    for f in factors:
        V = round(f * vf, 6)
        _, w = gust.dryden(V, cfg.duration, cfg.frame_rate, sigma=cfg.gust_sigma,
                           L=cfg.gust_length)  # fmt: skip
        ol = rms(gust_response(plants(V), None, w[:, 0], ["root_bending"])["root_bending"])
        ol_inf = _stationary_rms(cfg, plants, V, None)
        for name, change in ALLEVIATION:
            Vd = round(cfg.alleviation_factor * vf, 6)
            if "dryden" in change:
                k = _dryden_alleviation(cfg, plants, Vd, change["dryden"])
            else:
                k = S._alleviation(dataclasses.replace(cfg, **change), plants, Vd)
            cl = gust_response(plants(V), k, w[:, 0], ["root_bending"], noise_px=cfg.noise_px)
            m5, m = margins(plants(V5), k), margins(plants(V), k)
            rho = [spectral_radius(plants(x), k) for x in (V5, V, V9)]
            inf = 100 * (_stationary_rms(cfg, plants, V, k) / ol_inf - 1)
            for x in dict.fromkeys((V, V5, top)):
                d, r, d0, r0, dn, rn = _peaks(cfg, plants, x, k, vf)
                held = min(act.max_deflection / d, act.max_rate / r)
                print(
                    f"| {name} | {x / vf:.4g} x | {m5.gain_db:.2f} / {m.gain_db:.2f} dB "
                    f"| {m5.phase_deg:.1f} / {m.phase_deg:.1f} deg "
                    f"| {rho[0]:.6f} / {rho[1]:.6f} / {rho[2]:.6f} "
                    f"| {d:.3f} / {r:.2f} | {d0:.3f} / {r0:.2f} | {dn:.3f} / {rn:.2f} "
                    f"| {100 * held:.0f} % | {100 * (rms(cl['root_bending']) / ol - 1):+.1f} % "
                    f"| {inf:+.1f} % |",
                    flush=True,
                )


def _row(cfg, plants, V, k, name: str, act, vf: float) -> None:
    """Print one design's margins, radius and peaks, and the fraction of the gust held."""
    m = margins(plants(V), k)
    rho = spectral_radius(plants(V), k)
    d, r, d0, r0, dn, rn = _peaks(cfg, plants, V, k, vf)
    held = min(act.max_deflection / d, act.max_rate / r)
    held0 = min(act.max_deflection / d0, act.max_rate / r0)
    print(
        f"| {V / vf:.2g} | {name} | {m.gain_db:.2f} dB | {m.phase_deg:.1f} deg | {rho:.6f} "
        f"| {d:.3f} / {r:.2f} | {d0:.3f} / {r0:.2f} | {dn:.3f} / {rn:.2f} "
        f"| {100 * held:.0f} % | {100 * held0:.0f} % |",
        flush=True,
    )


def _main() -> None:
    """Print a markdown table row per design."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--factors", type=float, nargs="*", default=[0.8, 1.1, 1.2])
    args = ap.parse_args()
    cfg = SuppressionConfig()
    plants = S._Plants(cfg)
    vf = flutter(plants.wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
    act = plants.wing.flaps[0].actuator
    dt = 1.0 / cfg.frame_rate
    print(
        "| V / V_f | design | gain margin | phase margin | abs(z) | peak rad / rad/s "
        "| without noise | noise alone | gust held | held without noise |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for f in args.factors:
        V = round(f * vf, 6)
        if f < cfg.switch_factor:
            continue  # the alleviation design: its own table below
        i = list(cfg.schedule_factors).index(f)
        W, T = common_basis(S._pixels(plants(cfg.schedule_reference * vf)), cfg.schedule_order,
                            cfg.band_rad())  # fmt: skip
        g = plants(V)
        npx = g.meta["n_pixels"]
        # the flap rate as a performance output after the pixels, in the same basis
        rom = project(g.select(outputs=[*g.output_names[:npx], "flap_rate"]), W, T)
        base = dict(
            recovery=cfg.schedule_recovery[i],
            effort=cfg.schedule_effort_weight[i],
            noise=cfg.schedule_noise_px[i] if cfg.schedule_noise_px else cfg.noise_px,
            filt=(cfg.schedule_lead_gain[i], cfg.schedule_lead_zero[i], cfg.schedule_lead_pole[i]),
            rate=0.0,
        )
        for name, change in FLUTTER:
            p = dict(base, **{k: v for k, v in (change or {}).items() if k != "pole"})
            if change and "pole" in change:
                if base["filt"][0] == 1.0:
                    continue  # no lead at this speed
                p["filt"] = (*base["filt"][:2], change["pole"])
            k = lqg(rom, dt, effort_weight=p["effort"], noise_px=p["noise"],
                    recovery=p["recovery"], max_order=g.n, n_measured=npx,
                    performance_weight=p["rate"])  # fmt: skip
            if p["filt"] is not None and p["filt"] != (1.0, 0.0, 0.0):
                k = lead(k, *p["filt"])
            _row(cfg, plants, V, k, f"flutter LQG/LTR, {name}", act, vf)
    below = [f for f in args.factors if f < cfg.switch_factor]
    if below:
        _alleviation_rows(cfg, plants, vf, act, below)


if __name__ == "__main__":
    _main()
