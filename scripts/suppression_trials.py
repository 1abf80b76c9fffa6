"""The flutter-suppression designs compared at 1.2 x the flutter speed (docs/suppression.md, 7).

On the FULL-order plant with one frame of delay, margins at the flap input of:

* the scheduled LQG/LTR design point (``[suppression]`` defaults) without and with its lead;
* the lead re-tuned (``--tune``): Nelder-Mead on gain, zero and pole from four starts,
  maximising min(GM / 6 dB, PM / 45 deg, min abs(1+L) / 0.6) with the loop required stable;
* discrete H-infinity (SLICOT SB10DD) in a common basis of ``--orders``: input sensitivity
  at the flap, command penalty, small pixel weight, pixel noise; gamma by bisection with
  the closed loop checked stable; designed on the reduced model, checked on the full one.

Run: .venv/bin/python scripts/suppression_trials.py [--tune] [--orders 20 30 40]
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.optimize as so
import slycot

from wingrom.aero.flutter import flutter
from wingrom.estimation.camera import default_camera
from wingrom.lti.simulate import discretize
from wingrom.study.config import SuppressionConfig
from wingrom.suppression.analysis import margins, spectral_radius
from wingrom.suppression.design import Controller, lead, lqg
from wingrom.suppression.plant import camera_plant
from wingrom.suppression.schedule import common_basis, project

FACTOR = 1.2
#: H-infinity weights: input sensitivity, command, pixels, pixel noise (px).
HINF = (1.0, 1.0, 1e-3, 0.03)


def _hinf(rom, dt: float, ws: float, wu: float, wp: float, sn: float) -> Controller:
    """Sub-optimal discrete H-infinity controller with one frame of delay on the command."""
    Ad, Bd = discretize(rom, dt)
    Bu, H = Bd[:, :1], rom.C  # the pixels
    n, p = Ad.shape[0], H.shape[0]
    A = np.block([[Ad, Bu], [np.zeros((1, n + 1))]])  # the delayed command is a state
    B1 = np.block([[Bu, np.zeros((n, p))], [np.zeros((1, 1 + p))]])
    B2 = np.vstack([np.zeros((n, 1)), np.ones((1, 1))])
    C1 = np.vstack(
        [
            np.hstack([np.zeros((1, n)), [[ws]]]),
            np.zeros((1, n + 1)),
            np.hstack([wp * H, np.zeros((p, 1))]),
        ]
    )
    D11 = np.zeros((2 + p, 1 + p))
    D11[0, 0] = ws
    D12 = np.zeros((2 + p, 1))
    D12[1, 0] = wu
    C2 = np.hstack([H, np.zeros((p, 1))])
    D21 = np.hstack([np.zeros((p, 1)), sn * np.eye(p)])
    B, C = np.hstack([B1, B2]), np.vstack([C1, C2])
    D = np.block([[D11, D12], [D21, np.zeros((p, 1))]])
    lo, hi, best = 0.5, 100.0, None
    while hi / lo > 1.01:
        g = np.sqrt(lo * hi)
        try:
            _, Ak, Bk, Ck, Dk, *_ = slycot.sb10dd(A.shape[0], B.shape[1], C.shape[0], 1, p, g,
                                                  A, B, C, D)  # fmt: skip
            Acl = np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]])
            if np.max(np.abs(np.linalg.eigvals(Acl))) >= 1:
                raise ValueError("not stabilising")
            best, hi = (Ak, Bk, Ck, Dk), g
        except (ValueError, ArithmeticError):
            lo = g
    if best is None:
        raise SystemExit("no admissible gamma below 100")
    Ak, Bk, Ck, Dk = best
    nk = Ak.shape[0]
    # the command of frame k is the H-infinity output of frame k - 1: one more state
    Ac = np.block([[Ak, np.zeros((nk, 1))], [Ck, np.zeros((1, 1))]])
    Bc, Cc = np.vstack([Bk, Dk]), np.hstack([np.zeros((1, nk)), np.ones((1, 1))])
    names = tuple(rom.output_names[:p])
    return Controller(Ac, Bc, Cc, np.zeros((1, p)), dt, names, ("flap",), None)


def _tune(g_full, k: Controller) -> tuple[float, float, float]:
    """The lead maximising min(GM / 6, PM / 45, disk / 0.6) on the full plant, loop stable."""

    def unpack(q: np.ndarray) -> tuple[float, float, float]:
        return float(np.exp(q[0])), float(np.tanh(q[1])), float(np.tanh(q[2]))

    def cost(q: np.ndarray) -> float:
        kf = lead(k, *unpack(q))
        if spectral_radius(g_full, kf) >= 1:
            return 10.0
        m = margins(g_full, kf, n_freq=3000)
        return -min(m.gain_db / 6, m.phase_deg / 45, m.disk / 0.6, 1.3)

    rng = np.random.default_rng(0)
    starts = [np.zeros(3), *(np.concatenate([[0.0], rng.uniform(-1, 1, 2)]) for _ in range(3))]
    runs = [so.minimize(cost, q, method="Nelder-Mead", options=dict(maxiter=600)) for q in starts]
    return unpack(min(runs, key=lambda r: r.fun).x)


def _main() -> None:
    """Print the margins of each design on the full plant at 1.2 x."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tune", action="store_true", help="re-tune the lead (minutes)")
    ap.add_argument("--orders", type=int, nargs="*", default=[20, 30], help="H-infinity bases")
    args = ap.parse_args()
    cfg = SuppressionConfig()
    wing = cfg.flapped_wing()
    camera = default_camera(wing, rate=cfg.frame_rate)

    def plants(V: float):
        return camera_plant(wing, V, camera, cfg.marker_nodes, zeta=cfg.zeta)

    def _pixels(g):
        return g.select(outputs=list(g.output_names[: g.meta["n_pixels"]]))

    dt = 1.0 / cfg.frame_rate
    vf = flutter(wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
    V = round(FACTOR * vf, 6)
    full = plants(V)
    i = list(cfg.schedule_factors).index(FACTOR)
    W, T = common_basis(_pixels(plants(cfg.schedule_reference * vf)), cfg.schedule_order,
                        cfg.band_rad())  # fmt: skip
    rom = project(_pixels(full), W, T)
    noise = cfg.schedule_noise_px[i] if cfg.schedule_noise_px else cfg.noise_px
    k = lqg(rom, dt, effort_weight=cfg.schedule_effort_weight[i], noise_px=noise,
            recovery=cfg.schedule_recovery[i], max_order=full.n)  # fmt: skip
    filt = (cfg.schedule_lead_gain[i], cfg.schedule_lead_zero[i], cfg.schedule_lead_pole[i])
    rows = [("LQG/LTR", k), (f"LQG/LTR + lead {filt}", lead(k, *filt))]
    if args.tune:
        tuned = _tune(full, k)
        rows.append((f"LQG/LTR + tuned lead {tuple(round(v, 3) for v in tuned)}", lead(k, *tuned)))
    for order in args.orders:
        Wo, To = common_basis(_pixels(plants(cfg.schedule_reference * vf)), order, cfg.band_rad())
        rom_o = project(_pixels(full), Wo, To)
        rows.append((f"H-infinity {HINF}, {order}-state basis", _hinf(rom_o, dt, *HINF)))
    print(f"V = {V:.2f} m/s = {FACTOR} x the flutter speed; FULL-order plant, one frame delay")
    for name, kk in rows:
        m = margins(full, kk)
        rho = spectral_radius(full, kk)
        print(f"{name}: {kk.n} states, {m.gain_db:.2f} dB, {m.phase_deg:.1f} deg, "
              f"min |1+L| {m.disk:.3f}, |z| {rho:.6f}")  # fmt: skip


if __name__ == "__main__":
    _main()
