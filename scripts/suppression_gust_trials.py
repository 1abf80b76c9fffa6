"""The flap's deflection and rate under the CS-25 1-cos gusts, per design (docs/suppression.md, 7).

On the FULL-order plant with one frame of delay, for each design: margins at the flap input,
the closed-loop spectral radius and the peak flap deflection and rate over the scaled
CS-25.341(a) gusts of ``wingrom suppress`` (``cs25_gusts``): with the 0.1 px pixel noise,
without it, and the noise alone (no gust). Designs:

* the gust-alleviation LQG at 0.8 x (its margins also at 0.5 x; root-bending RMS under the
  Dryden gust at 0.8 x) for several flap and root-bending weights;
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

from wingrom.aero import gust
from wingrom.aero.flutter import flutter
from wingrom.experiments import suppression as S
from wingrom.metrics import rms
from wingrom.study.config import SuppressionConfig
from wingrom.suppression.analysis import gust_response, margins, spectral_radius
from wingrom.suppression.design import lead, lqg
from wingrom.suppression.schedule import common_basis, project

#: Gust-alleviation (flap weight, root-bending weight); the first is the default.
ALLEVIATION = ((1e4, 1.3), (1e5, 1.3), (2e5, 1.3), (1e4, 0.1))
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


def _peaks(cfg, plants, V, k) -> tuple[float, float, float, float, float, float]:
    """Peak abs deflection and rate: with noise, without it, the noise alone."""
    names = ["flap_deflection", "flap_rate"]
    with_n, without, longest = [0.0, 0.0], [0.0, 0.0], 0
    for H_full in S.CS25_GRADIENTS:
        H = cfg.gust_scale * H_full
        U = gust.design_gust_velocity(H_full) * V / cfg.gust_reference_speed
        _, w = gust.one_minus_cosine(V, H, 2 * H / V + 1.0, cfg.frame_rate, U_ds=U, start=0.05)
        longest = max(longest, w.shape[0])
        for store, noise in ((with_n, cfg.noise_px), (without, 0.0)):
            r = gust_response(plants(V), k, w[:, 0], names, noise_px=noise)
            for i, n in enumerate(names):
                store[i] = max(store[i], float(np.max(np.abs(r[n]))))
    r = gust_response(plants(V), k, np.zeros(longest), names, noise_px=cfg.noise_px)
    alone = [float(np.max(np.abs(r[n]))) for n in names]
    return (*with_n, *without, *alone)


def _row(cfg, plants, V, k, name: str, act, vf: float) -> None:
    """Print one design's margins, radius and peaks, and the fraction of the gust held."""
    m = margins(plants(V), k)
    rho = spectral_radius(plants(V), k)
    d, r, d0, r0, dn, rn = _peaks(cfg, plants, V, k)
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
            _, w = gust.dryden(V, cfg.duration, cfg.frame_rate, sigma=cfg.gust_sigma,
                               L=cfg.gust_length)  # fmt: skip
            ol = rms(gust_response(plants(V), None, w[:, 0], ["root_bending"])["root_bending"])
            for ew, pw in ALLEVIATION:
                c = dataclasses.replace(cfg, alleviation_effort_weight=ew, alleviation_weight=pw)
                k = S._alleviation(c, plants, round(cfg.alleviation_factor * vf, 6))
                cl = gust_response(plants(V), k, w[:, 0], ["root_bending"], noise_px=cfg.noise_px)
                m5 = margins(plants(round(0.5 * vf, 6)), k)
                name = (
                    f"alleviation, flap weight {ew:g}, root bending {pw:g} (Dryden root bending "
                    f"{100 * (rms(cl['root_bending']) / ol - 1):+.1f} %; at 0.5 x "
                    f"{m5.gain_db:.1f} dB / {m5.phase_deg:.0f} deg)"
                )
                _row(cfg, plants, V, k, name, act, vf)
            continue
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


if __name__ == "__main__":
    _main()
