"""The flutter schedule's designs at 1.0-1.2 x under the CS-25 gusts at consistent velocities.

On the FULL-order plant (184 states) with one frame of delay and the 0.1 px pixel noise: for
each design at 1.0, 1.1 and 1.2 x the open-loop flutter speed, the margins at the flap input,
the closed-loop spectral radius and the peak flap deflection and rate over the six scaled
CS-25.341(a) 1-cos gusts, with the noise, without it, and the noise alone (no gust, the
longest gust's length, the noise sequence of ``gust_response`` with seed 0: each gust run's
noise is its prefix, so the loop being linear the run with noise is the sum of the two).
The gust velocity: the full-scale ``U_ds`` at a fixed velocity scale ``V_C / 130 m/s`` and
CS-25.341(a)(5)(ii)'s linear fall of ``U_ref`` to one half from ``V_C`` to ``V_D``, with
``V_D`` = 1.2 ``V_f`` (the envelope's top) and ``V_C`` = 0.8 ``V_D``.

Then the limits of the LQ family (no estimator: the full plant's state fed back one frame
late) and a bound no stabilising controller beats: the linear programme for the flap
command, acting from the frame after the gust starts and knowing the whole gust in advance,
that keeps the unstable mode bounded with the least peak rate. ``--youla`` adds the
noiseless linear-programme optimum of a time-invariant feedback (a full-order LQG/LTR plus
an FIR Youla parameter on its innovations). Last the retained interpolated schedule (the
``[suppression]`` defaults) over the sweep 0.9-1.5 x. ``--tune F`` re-tunes the design at
``F`` x by Nelder-Mead (flap weight, recovery, design noise, lead) on the full plant's loop.

Run: .venv/bin/python scripts/suppression_flutter_trials.py [--youla] [--tune 1.2]
"""

from __future__ import annotations

import argparse
import dataclasses
import functools

import numpy as np
import scipy.linalg as sla
import scipy.optimize as so
import scipy.signal as ss

from wingrom.aero import gust
from wingrom.aero.flutter import flutter
from wingrom.experiments import suppression as S
from wingrom.lti.simulate import discretize
from wingrom.study.config import SuppressionConfig
from wingrom.suppression.analysis import closed_loop, gust_response, margins, spectral_radius
from wingrom.suppression.analysis import discrete_frequency_response as _freq
from wingrom.suppression.design import Controller, lead, lqg
from wingrom.suppression.schedule import common_basis, project

FACTORS = (1.0, 1.1, 1.2)
SWEEP = (0.9, 0.95, 0.975, 1.0, 1.05, 1.1, 1.15, 1.2, 1.25, 1.3, 1.35, 1.4, 1.45, 1.5)
#: The schedule's settings before the designs were tuned against these gusts.
BEFORE = dict(
    schedule_recovery=(0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 3.0, 3.0, 0.3, 0.3, 0.3),
    schedule_effort_weight=(2e6, 2e6, 2e6, 2e6, 2e6, 2e6, 2e6, 1e7, 2e6, 2e6, 2e6),
    schedule_noise_px=(),
    schedule_lead_gain=(1.0,) * 7 + (1.73, 1.0, 1.0, 1.0),
    schedule_lead_zero=(0.0,) * 7 + (-0.094, 0.0, 0.0, 0.0),
    schedule_lead_pole=(0.0,) * 7 + (-0.55, 0.0, 0.0, 0.0),
)
#: Single-speed variants: (factor, name, recovery, flap weight, design noise px, lead or None).
VARIANTS = (
    (1.0, "flap weight 5e6 only", 0.3, 5e6, 0.1, None),
    (1.0, "design noise 0.35 px only", 0.3, 2e6, 0.35, None),
    (1.1, "design noise 0.3 px, before's weights", 3.0, 2e6, 0.3, None),
    (
        1.1,
        "recovery 0.14, flap weight 2.4e6, design noise 0.35 px (Nelder-Mead, rounded)",
        0.14,
        2.4e6,
        0.35,
        None,
    ),
    (1.1, "recovery 1, design noise 0.35 px", 1.0, 2e6, 0.35, None),
    (1.1, "recovery 0.14, flap weight 3e6, design noise 0.35 px", 0.14, 3e6, 0.35, None),
    (1.2, "design noise 0.2 px, before's lead", 3.0, 1e7, 0.2, (1.73, -0.094, -0.55)),
    (1.2, "design noise 0.3 px, recovery 1, before's lead", 1.0, 1e7, 0.3, (1.73, -0.094, -0.55)),
    (1.2, "design noise 0.5 px, recovery 10, before's lead", 10.0, 1e7, 0.5, (1.73, -0.094, -0.55)),
    (1.2, "design noise 1 px, recovery 1, before's lead", 1.0, 1e7, 1.0, (1.73, -0.094, -0.55)),
    (1.2, "design noise 0.33 px, no lead", 3.0, 1.4e7, 0.33, None),
)
LIMITS = (0.262, 6.98)


class _Loop:
    """The plants, the flutter speed and the gusts of one configuration."""

    def __init__(self, cfg: SuppressionConfig) -> None:
        self.cfg = cfg
        self.plants = S._Plants(cfg)
        self.vf = flutter(self.plants.wing, speeds=np.linspace(20, 120, 21), zeta=cfg.zeta).speed
        self.dt = 1.0 / cfg.frame_rate
        ref = S._pixels(self.plants(cfg.schedule_reference * self.vf))
        self.W, self.T = common_basis(ref, cfg.schedule_order, cfg.band_rad())

    def V(self, f: float) -> float:
        """Airspeed of ``f`` x the flutter speed, as the schedule rounds it."""
        return round(f * self.vf, 6)

    @functools.cache  # noqa: B019 (one loop per run)
    def gusts(self, V: float) -> tuple[np.ndarray, ...]:
        """The six 1-cos gust records at ``V``."""
        out = []
        for H_full in S.CS25_GRADIENTS:
            H, U = self.cfg.cs25_gust(H_full, V, self.vf)
            _, w = gust.one_minus_cosine(V, H, 2 * H / V + 1.0, self.cfg.frame_rate, U_ds=U,
                                         start=0.05)  # fmt: skip
            out.append(w[:, 0])
        return tuple(out)

    def peaks(self, V: float, k: Controller) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Peak abs (deflection, rate): with noise, without, the noise alone."""
        g = self.plants(V)
        Acl, Bw, Bv = closed_loop(g, k)
        rows = [g.output_names.index(o) for o in ("flap_deflection", "flap_rate")]
        Cout = np.hstack([g.C[rows], g.D[rows, :1] @ k.C])
        Dw = g.D[rows, 1]
        ws = self.gusts(V)
        N, p = max(w.size for w in ws), k.B.shape[1]
        rng = np.random.default_rng(0)  # the sequence of gust_response(seed=0)
        v = self.cfg.noise_px * np.vstack([rng.standard_normal(p) for _ in range(N)])
        W = np.zeros((N, len(ws)))
        for j, w in enumerate(ws):
            W[: w.size, j] = w
        X = np.zeros((Acl.shape[0], len(ws) + 1))
        Y = np.zeros((N, 2, len(ws) + 1))
        for t in range(N):
            Y[t] = Cout @ X
            Y[t, :, :-1] += np.outer(Dw, W[t])
            X = Acl @ X + np.hstack([np.outer(Bw[:, 0], W[t]), (Bv @ v[t])[:, None]])
        with_n, without = np.zeros(2), np.zeros(2)
        for j, w in enumerate(ws):
            with_n = np.maximum(with_n, np.abs(Y[: w.size, :, j] + Y[: w.size, :, -1]).max(0))
            without = np.maximum(without, np.abs(Y[: w.size, :, j]).max(0))
        return with_n, without, np.abs(Y[:, :, -1]).max(0)

    def row(self, f: float, name: str, k: Controller) -> None:
        """Print one design's margins, radius, peaks and the fraction of the gust held."""
        V = self.V(f)
        g = self.plants(V)
        rho = spectral_radius(g, k)
        m = margins(g, k)
        if rho >= 1:
            print(f"| {f:g} | {name} | {m.gain_db:.2f} dB | {m.phase_deg:.1f} deg | {m.disk:.3f} "
                  f"| {rho:.6f} (unstable) | | | | |", flush=True)  # fmt: skip
            return
        wn, g0, na = self.peaks(V, k)
        held = min(LIMITS[0] / wn[0], LIMITS[1] / wn[1])
        print(
            f"| {f:g} | {name} | {m.gain_db:.2f} dB | {m.phase_deg:.1f} deg | {m.disk:.3f} "
            f"| {rho:.6f} | {wn[0]:.3f} / {wn[1]:.2f} | {g0[0]:.3f} / {g0[1]:.2f} "
            f"| {na[0]:.4f} / {na[1]:.2f} | {100 * held:.0f} % |",
            flush=True,
        )

    def design(self, f: float, recovery: float, effort: float, noise: float, filt) -> Controller:
        """The schedule's LQG/LTR at ``f`` x in the common basis, optionally with a lead."""
        g = self.plants(self.V(f))
        rom = project(S._pixels(g), self.W, self.T)
        k = lqg(rom, self.dt, effort_weight=effort, noise_px=noise, recovery=recovery,
                max_order=g.n)  # fmt: skip
        return k if filt is None else lead(k, *filt)


def _state_feedback(loop: _Loop, f: float) -> None:
    """Peaks of the full plant's state fed back one frame late (no estimator, no noise)."""
    V = loop.V(f)
    g = loop.plants(V)
    Ad, Bd = discretize(g, loop.dt)
    n = g.n
    # the command of frame k is computed at frame k - 1: one more state
    A = np.block([[Ad, Bd[:, :1]], [np.zeros((1, n + 1))]])
    B = np.vstack([np.zeros((n, 1)), [[1.0]]])
    Bw = np.concatenate([Bd[:, 1], [0.0]])
    flap = [g.state_names.index("flap_beta"), g.state_names.index("flap_dbeta")]

    def peaks(K: np.ndarray) -> np.ndarray:
        Acl, pk = A - B @ K, np.zeros(2)
        for w in loop.gusts(V):
            x = np.zeros(n + 1)
            for wk in w:
                pk = np.maximum(pk, np.abs(x[flap]))
                x = Acl @ x + Bw * wk
        return pk

    def lqr(Q: np.ndarray, r: float, scale: float = 1.0) -> np.ndarray:
        X = sla.solve_discrete_are(A / scale, B / scale, Q, np.array([[r]]))
        return np.linalg.solve(r + B.T @ X @ B / scale**2, B.T @ X @ A / scale**2)

    tiny = 1e-12 * np.eye(n + 1)
    H = np.zeros((n + 1, n + 1))
    H[:n, :n] = g.C[: g.meta["n_pixels"]].T @ g.C[: g.meta["n_pixels"]]
    Qr = tiny.copy()
    Qr[flap[1], flap[1]] += 1.0
    rows = [
        ("minimum energy (flutter pole mirrored)", lqr(tiny, 1.0)),
        ("pixels weighted, flap weight 1e7", lqr(H + tiny, 1e7)),
        ("flap rate weighted, flap weight 100", lqr(Qr, 100.0)),
    ]
    z = np.max(np.abs(np.linalg.eigvals(Ad)))
    rows.append(("minimum energy, discounted: flutter pole at 0.1 x its growth rate, damped",
                 lqr(tiny, 1.0, z**0.45)))  # fmt: skip
    # the unstable pair placed at chosen closed-loop poles, nothing else moved
    lam, Y = np.linalg.eig(A.T)
    iu = int(np.argmax(np.abs(lam) * (lam.imag > 0)))
    y, zu = Y[:, iu], lam[iu]
    Yr = np.vstack([y.real, y.imag])
    M = np.array([[zu.real, -zu.imag], [zu.imag, zu.real]])
    su = np.log(zu) / loop.dt
    for sig, wf in ((-2.0, 1.0), (-21.0, 0.8)):
        zc = np.exp((sig + 1j * wf * su.imag) * loop.dt)
        k = ss.place_poles(M, Yr @ B, [zc, np.conj(zc)]).gain_matrix
        rows.append((f"flutter pair placed at {sig:g} +- {wf:g} x {su.imag:.1f}j rad/s", k @ Yr))
    for name, K in rows:
        d, r = peaks(np.real(K))
        print(f"| {f:g} | state feedback, {name} | | | | | | {d:.3f} / {r:.2f} | | "
              f"{100 * min(LIMITS[0] / d, LIMITS[1] / r):.0f} % |", flush=True)  # fmt: skip


def _clairvoyant(loop: _Loop, f: float) -> None:
    """Least peak rate of any command, from the frame after the gust's start, knowing the gust.

    The unstable pair's modal coordinate ``q = y^T x`` stays bounded (the commands stop after
    the horizon) iff ``sum_k z^-(k+1) y^T (Bu u_k + Bw w_k) = 0``; minimise ``max |rate_k|``.
    """
    V = loop.V(f)
    g = loop.plants(V)
    Ad, Bd = discretize(g, loop.dt)
    Bu, Bw = Bd[:, 0], Bd[:, 1]
    lam, Y = np.linalg.eig(Ad.T)
    iu = int(np.argmax(np.abs(lam) * (lam.imag > 0)))
    y, z = Y[:, iu], lam[iu]
    rate = g.state_names.index("flap_dbeta")
    first = round(0.05 * loop.cfg.frame_rate) + 2
    out = []
    for H_full, w in zip(S.CS25_GRADIENTS, loop.gusts(V), strict=True):
        N = w.size + 150
        h, x = np.zeros(N), Bu.copy()
        for k in range(N):
            h[k], x = x[rate], Ad @ x
        R = np.zeros((N, N))
        for k in range(1, N):
            R[k, :k] = h[k - 1 :: -1][:k]
        zi = z ** (-(np.arange(N) + 1.0))
        wp = np.zeros(N)
        wp[: w.size] = w
        rhs = -((y @ Bw) * zi) @ wp
        eq = np.vstack([np.r_[((y @ Bu) * zi).real, 0], np.r_[((y @ Bu) * zi).imag, 0]])
        ub = np.vstack([np.hstack([R, -np.ones((N, 1))]), np.hstack([-R, -np.ones((N, 1))])])
        bounds = [(0, 0)] * first + [(None, None)] * (N - first) + [(0, None)]
        res = so.linprog(np.r_[np.zeros(N), 1.0], A_ub=ub, b_ub=np.zeros(2 * N), A_eq=eq,
                         b_eq=[rhs.real, rhs.imag], method="highs", bounds=bounds)  # fmt: skip
        out.append(f"{H_full:g} m: {res.fun:.2f}")
    print(f"{f:g} x: least peak rate of a clairvoyant stabilising command (rad/s): "
          + ", ".join(out), flush=True)  # fmt: skip


def _youla(
    loop: _Loop, f: float, taps: int, noise_rate: float | None, s_max: float | str | None
) -> None:
    """Full-order LQG/LTR + an FIR Youla parameter on its innovations, by linear programme.

    The observer (on the full plant) sees the whole command, so its innovation ``e`` does not
    depend on the added command ``v_k = sum_t Q_t e_(k-t)`` (``t = 1..taps``: one frame of
    delay kept) and every closed-loop map is affine in ``Q``. Minimised: the peak flap rate
    (and deflection / 0.262 x 6.98) over the six gusts; with ``noise_rate`` the rate driven
    by 3000 frames of the 0.1 px noise (seed 1, not the evaluation's seed 0) is kept below
    it; ``s_max`` bounds the input sensitivity ``S_i = 1 / (1 + L)`` on 300 frequencies from
    2 Hz (a 16-gon): a number its modulus, ``"disk"`` within the disk that keeps 6 dB and
    45 deg. The controller is then realised and measured like every other row.
    """
    V = loop.V(f)
    g = loop.plants(V)
    gp = S._pixels(g)
    k0 = lqg(gp, loop.dt, effort_weight=1e7, noise_px=0.1, recovery=3.0)
    Ad, Bd = discretize(g, loop.dt)
    Bu, Bw = Bd[:, :1], Bd[:, 1:2]
    n, p = g.n, gp.noutputs
    H, Dy = g.C[:p], g.D[:p, 1:2]
    K, L = -k0.C, k0.B
    # [x, xh]: u = -K xh + v; the observer sees u, so its innovation does not depend on v
    Acl = np.block([[Ad, -Bu @ K], [L @ H, Ad - Bu @ K - L @ H]])
    Bv, Bwc = np.vstack([Bu, Bu]), np.vstack([Bw, L @ Dy])
    Ce = np.hstack([H, -H])
    Cr = np.zeros((2, 2 * n))
    Cr[0, g.state_names.index("flap_beta")] = 1.0
    Cr[1, g.state_names.index("flap_dbeta")] = 1.0

    def sim(B: np.ndarray, u: np.ndarray, C: np.ndarray) -> np.ndarray:
        x, out = np.zeros(2 * n), np.zeros((u.shape[0], C.shape[0]))
        for t in range(u.shape[0]):
            out[t], x = C @ x, Acl @ x + B @ u[t]
        return out

    def affine(B: np.ndarray, d: np.ndarray, D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(defl, rate) without Q and its coefficients in Q, for the input sequence d."""
        N = d.shape[0]
        hv = sim(Bv, np.r_[[[1.0]], np.zeros((N - 1, 1))], Cr)
        e = sim(B, d, Ce) + d @ D.T
        Gj = np.zeros((N, 2, taps * p))
        for i in range(p):
            c = np.array([np.convolve(e[:, i], hv[:, m])[:N] for m in range(2)]).T
            for tau in range(taps):  # v_k uses innovations up to frame k - 1
                Gj[tau + 1 :, :, tau * p + i] = c[: N - tau - 1]
        return sim(B, d, Cr), Gj

    nv = taps * p
    sc = np.array([LIMITS[0] / LIMITS[1], 1.0])
    rows, rhs = [], []
    for w in loop.gusts(V):
        b, G = affine(Bwc, w[:, None], Dy)
        for m in range(2):
            for sg in (1.0, -1.0):
                rows.append(np.hstack([sg * G[:, m], -sc[m] * np.ones((G.shape[0], 1))]))
                rhs.append(-sg * b[:, m])
    if noise_rate is not None:
        v = loop.cfg.noise_px * np.random.default_rng(1).standard_normal((3000, p))
        b, G = affine(np.vstack([np.zeros((n, p)), L]), v, np.eye(p))
        for sg in (1.0, -1.0):
            rows.append(np.hstack([sg * G[:, 1], np.zeros((G.shape[0], 1))]))
            rhs.append(noise_rate - sg * b[:, 1])
    if s_max is not None:
        # abs(S_i - c) <= r: the loop L stays outside the disk of centre -1.16, radius 0.84
        # (the smallest on the real axis that holds [-2, -0.5] and the unit arc within 45
        # deg of -1), so the gain margin is at least 6 dB and the phase margin 45 deg
        wg = np.linspace(2 * np.pi * 2, np.pi / loop.dt * 0.98, 300)
        zg = np.exp(1j * wg * loop.dt)
        Bd_, Cu = np.vstack([Bu, np.zeros((n, 1))]), np.hstack([np.zeros((1, n)), -K])
        S0 = 1 + _freq(Acl, Bd_, Cu, zg)[:, 0, 0]
        a, rad = 1.16, 0.84  # L outside D(-a, rad) <=> abs(S - c_s) <= r_s
        k2 = rad**2 - (a - 1) ** 2
        c_s, r_s = (a - 1) / k2, np.sqrt(1 / k2 + ((a - 1) / k2) ** 2)
        if s_max != "disk":
            c_s, r_s = 0.0, float(s_max)
        Tvu = _freq(Acl, Bv, Cu, zg)[:, 0, 0] + 1.0
        Tde = _freq(Acl, Bd_, Ce, zg)[:, :, 0]
        coef = np.hstack([(Tvu * zg ** -(t + 1))[:, None] * Tde for t in range(taps)])
        for th in np.arange(16) * np.pi / 8:
            rot = np.exp(-1j * th)
            rows.append(np.hstack([(rot * coef).real, np.zeros((zg.size, 1))]))
            rhs.append(r_s * np.cos(np.pi / 16) - (rot * (S0 - c_s)).real)
    res = so.linprog(np.r_[np.zeros(nv), 1.0], A_ub=np.vstack(rows), b_ub=np.concatenate(rhs),
                     bounds=[(-1e3, 1e3)] * nv + [(0, None)], method="highs")  # fmt: skip
    if res.status != 0:
        print(f"{f:g} x: FIR Youla, {taps} taps: the linear programme found no point "
              f"({res.message})", flush=True)  # fmt: skip
        return
    q = res.x[:nv].reshape(1, nv)
    # realised: [xh, the innovations of the last taps frames]; u = -K xh + Q d
    Ac = np.zeros((n + nv, n + nv))
    Bc = np.zeros((n + nv, p))
    Ac[:n, :n], Ac[:n, n:], Bc[:n] = Ad - Bu @ K - L @ H, Bu @ q, L
    Ac[n : n + p, :n], Bc[n : n + p] = -H, np.eye(p)
    for t in range(1, taps):
        Ac[n + p * t : n + p * (t + 1), n + p * (t - 1) : n + p * t] = np.eye(p)
    k = Controller(Ac, Bc, np.hstack([-K, q]), np.zeros((1, p)), loop.dt, k0.input_names,
                   k0.output_names, None)  # fmt: skip
    what = ", ".join(
        x
        for x in (
            f"{taps} taps",
            "noiseless" if noise_rate is None else f"noise rate <= {noise_rate:g} (seed 1)",
            {None: "", "disk": "S_i in the 6 dB / 45 deg disk"}.get(s_max, f"abs(S_i) <= {s_max}"),
        )
        if x
    )
    loop.row(f, f"full-order LQG/LTR + FIR Youla ({what}; LP optimum {res.fun:.2f}, "
             f"largest coefficient {np.abs(q).max():.0f})", k)  # fmt: skip


def _tune(loop: _Loop, f: float, cfg: SuppressionConfig) -> None:
    """Nelder-Mead on flap weight, recovery, design noise and lead at ``f`` x (full plant)."""
    i = list(cfg.schedule_factors).index(f)
    V = loop.V(f)
    g = loop.plants(V)

    def unpack(q: np.ndarray) -> tuple:
        filt = (float(np.exp(q[3])), float(np.tanh(q[4])), float(np.tanh(q[5])))
        return 10 ** q[1], 10 ** q[0], 10 ** q[2], filt

    def cost(q: np.ndarray) -> float:
        try:
            k = loop.design(f, *unpack(q))
        except Exception:  # a failed design is a bad point
            return 50.0
        if spectral_radius(g, k) >= 1:
            return 20.0
        m = margins(g, k, n_freq=2000)
        wn, g0, na = loop.peaks(V, k)
        held = max(wn[0] / LIMITS[0], wn[1] / LIMITS[1], (g0[1] + na[1]) / LIMITS[1])
        return held + 3 * (max(0, 6.3 - m.gain_db) + max(0, 46.0 - m.phase_deg) / 5)

    gain = cfg.schedule_lead_gain[i] if cfg.schedule_lead_gain else 1.0
    zero = cfg.schedule_lead_zero[i] if cfg.schedule_lead_zero else 0.0
    pole = cfg.schedule_lead_pole[i] if cfg.schedule_lead_pole else 0.0
    per = S._schedule_settings(cfg)
    q0 = np.array([np.log10(per["effort"][i]), np.log10(per["recovery"][i]),
                   np.log10(per["noise"][i]), np.log(gain), np.arctanh(zero),
                   np.arctanh(pole)])  # fmt: skip
    r = so.minimize(cost, q0, method="Nelder-Mead", options=dict(maxiter=400))
    recovery, effort, noise, filt = unpack(r.x)
    print(f"tuned at {f:g} x: recovery {recovery:.3g}, flap weight {effort:.3g}, design noise "
          f"{noise:.3g} px, lead {tuple(round(v, 3) for v in filt)}")  # fmt: skip
    loop.row(f, "tuned", loop.design(f, recovery, effort, noise, filt))


def _main() -> None:
    """Print the table of designs, the limits and the retained schedule's sweep."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--youla", action="store_true", help="the Youla linear programme (minutes)")
    ap.add_argument("--tune", type=float, nargs="*", default=[], help="re-tune at these factors")
    args = ap.parse_args()
    cfg = SuppressionConfig()
    loop = _Loop(cfg)
    print(f"V_f = {loop.vf:.3f} m/s; limits {LIMITS[0]} rad, {LIMITS[1]} rad/s")
    print("| V / V_f | design | gain margin | phase margin | min abs(1+L) | abs(z) "
          "| peak rad / rad/s | without noise | noise alone | held |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    retained = S._flutter_schedule(cfg, loop.plants, loop.vf)
    before = S._flutter_schedule(dataclasses.replace(cfg, **BEFORE), loop.plants, loop.vf)
    for f in FACTORS:
        loop.row(f, "before (the previous defaults)", before(loop.V(f)))
        loop.row(f, "**retained (the defaults)**", retained(loop.V(f)))
        for vf_, name, rec, eff, noise, filt in VARIANTS:
            if vf_ == f:
                loop.row(f, name, loop.design(f, rec, eff, noise, filt))
        _state_feedback(loop, f)
    for f in FACTORS[1:]:  # at 1.0 x the open loop is not unstable
        _clairvoyant(loop, f)
    if args.youla:
        for f in (1.1, 1.2):
            _youla(loop, f, 40, None, None)
            _youla(loop, f, 40, None, "disk")
            _youla(loop, f, 40, 1.0, None)
            _youla(loop, f, 40, 1.0, 1.6)
            _youla(loop, f, 40, 1.0, "disk")
    print("\nretained interpolated schedule over the sweep (FULL plant):")
    print("| V / V_f | abs(z) | gain margin | phase margin |")
    print("|---|---|---|---|")
    for f in SWEEP:
        V = loop.V(f)
        k = retained(V)
        m = margins(loop.plants(V), k)
        print(f"| {f:g} | {spectral_radius(loop.plants(V), k):.6f} | {m.gain_db:.2f} dB "
              f"| {m.phase_deg:.1f} deg |", flush=True)  # fmt: skip
    # the vectorised peaks are the library's simulation (one case, checked)
    V = loop.V(1.2)
    k = retained(V)
    w = loop.gusts(V)[2]
    r = gust_response(loop.plants(V), k, w, ["flap_rate"], noise_px=cfg.noise_px)
    loop.gusts = lambda V, w=w: (w,)  # the vectorised run of this one gust
    mine = loop.peaks(V, k)[0][1]
    print(f"check: gust_response at 1.2 x, H = 40 m, with noise: peak rate "
          f"{np.max(np.abs(r['flap_rate'])):.4f} rad/s, the vectorised run {mine:.4f}")  # fmt: skip
    for f in args.tune:
        _tune(loop, f, cfg)


if __name__ == "__main__":
    _main()
