"""Aeroelastic models: Theodorsen typical section and a clamped 3D strip-theory wing (eqs 1-5).

Unsteady aerodynamics follow Theodorsen's thin-airfoil theory in the time domain:
non-circulatory (apparent-mass) terms plus a circulatory lift driven by the
three-quarter-chord downwash ``Q`` through R. T. Jones's approximation of Wagner's
function ``phi(s) = 1 - A1 exp(-b1 s) - A2 exp(-b2 s)`` (``A1 = 0.165, b1 = 0.0455,
A2 = 0.335, b2 = 0.3``; ``s = V t / b``). In state-space form (Leishman and Nguyen 1990;
De Breuker et al. 2018, the paper's eqs 3-4) two lag states per section obey
``z1' = z2``, ``z2' = -b1 b2 (V/b)^2 z1 - (b1 + b2)(V/b) z2 + Q`` and the effective
downwash is ``Q_eff = (1 - A1 - A2) Q + (A1 + A2) b1 b2 (V/b)^2 z1 + (A1 b1 + A2 b2)(V/b) z2``
(``0.5 Q`` direct feed-through for Jones's values; ``A1 = A2 = 0`` gives the
quasi-steady model ``Q_eff = Q``). The lag sub-block has eigenvalues ``-b1 V/b, -b2 V/b``.

Conventions. Typical section: Theodorsen's (``h`` positive down, ``alpha`` nose up,
``a`` elastic axis aft of mid-chord in semichords, ``x_alpha`` centre of gravity aft of
the elastic axis in semichords). Wing: ``x`` chordwise aft, ``y`` spanwise root to tip,
``z`` up; per node the DOFs are ordered ``(roll phi, pitch alpha, yaw psi, surge x,
sway y, heave h)`` as in eq 4, with ``h`` positive **up**, ``phi = dh/dy`` (flap slope),
``psi = -dx/dy`` (chord slope) and ``alpha`` the nose-up twist about the elastic axis.

References
----------
Theodorsen, T. (1935) NACA Report 496.
Jones, R. T. (1938) NACA Report 629 (the Wagner approximation).
Hodges, D. H. and Pierce, G. A. (2011) Introduction to Structural Dynamics and
Aeroelasticity, 2nd ed., Cambridge, Ch. 4-5 (typical-section flutter and divergence).
Leishman, J. G. and Nguyen, K. Q. (1990) AIAA J. 28(5), 836-844.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import scipy.io
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment

from ._checks import integer, positive_float, real_matrix
from .errors import FileFormatError, ModelError, WingromError
from .system import StateSpace

JONES = (0.165, 0.0455, 0.335, 0.3)  # A1, b1, A2, b2
DOF_NAMES = ("roll", "pitch", "yaw", "surge", "sway", "heave")


@dataclass(frozen=True)
class Wagner:
    """Two-pole exponential approximation of Wagner's function (Jones 1938 by default)."""

    A1: float = JONES[0]
    b1: float = JONES[1]
    A2: float = JONES[2]
    b2: float = JONES[3]

    @property
    def c0(self) -> float:
        """Direct feed-through ``phi(0) = 1 - A1 - A2``."""
        return 1.0 - self.A1 - self.A2

    def lag_matrices(self, V: float, b: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_z, b_z, k_z)``: ``z' = A_z z + b_z Q`` and ``Q_eff = c0 Q + k_z . z``."""
        r = V / b
        Az = np.array([[0.0, 1.0], [-self.b1 * self.b2 * r**2, -(self.b1 + self.b2) * r]])
        bz = np.array([0.0, 1.0])
        kz = np.array(
            [
                (self.A1 + self.A2) * self.b1 * self.b2 * r**2,
                (self.A1 * self.b1 + self.A2 * self.b2) * r,
            ]
        )
        return Az, bz, kz


QUASI_STEADY = Wagner(0.0, JONES[1], 0.0, JONES[3])


# --------------------------------------------------------------------- results
@dataclass(frozen=True)
class FlutterResult:
    """Outcome of an airspeed sweep.

    ``speed`` (m/s, or ``U/(b omega_alpha)`` for a non-dimensional section) and
    ``frequency`` (rad/s) of the first instability, ``kind`` ``"flutter"`` or
    ``"divergence"`` (``None`` when the sweep stays stable), and the tracked V-g/V-f
    data: ``speeds``, ``damping`` (``zeta = -Re / |lambda|``) and ``freq`` (``|Im|``),
    each ``(len(speeds), n_modes)``.
    """

    speed: float | None
    frequency: float | None
    kind: str | None
    speeds: np.ndarray
    damping: np.ndarray
    freq: np.ndarray
    divergence_speed: float | None = None

    def plot(self, ax: Any = None, *, fmax: float | None = None) -> Any:
        """V-g and V-f plot (two stacked axes); returns the figure."""
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
        else:
            fig = ax[0].figure
        keep = np.nanmax(self.freq, axis=0) <= (fmax if fmax else np.inf)
        ax[0].plot(self.speeds, self.damping[:, keep])
        ax[0].axhline(0.0, color="k", lw=0.8)
        ax[0].set_ylabel("damping ratio")
        ax[1].plot(self.speeds, self.freq[:, keep] / (2 * np.pi))
        ax[1].set_ylabel("frequency [Hz]")
        ax[1].set_xlabel("airspeed")
        if self.speed is not None:
            for a in ax:
                a.axvline(self.speed, color="r", ls="--", lw=0.8)
        return fig


def _track(eigs: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Follow the oscillatory eigenvalues along the sweep (assignment on distance)."""
    first = eigs[0][eigs[0].imag > 0]
    out = np.full((len(eigs), first.size), np.nan, dtype=complex)
    out[0] = first[np.argsort(first.imag)]
    for i in range(1, len(eigs)):
        cand = eigs[i][eigs[i].imag > 0]
        prev = np.where(np.isfinite(out[i - 1]), out[i - 1], out[0])
        rows, cols = linear_sum_assignment(np.abs(prev[:, None] - cand[None, :]))
        out[i, rows] = cand[cols]
    return -out.real / np.abs(out), np.abs(out.imag)


def _first_crossing(speeds: np.ndarray, values: np.ndarray, fn) -> float | None:
    idx = np.nonzero((values[:-1] < 0) & (values[1:] >= 0))[0]
    if not idx.size:
        return None
    i = int(idx[0])
    return float(brentq(fn, speeds[i], speeds[i + 1], xtol=1e-12 * speeds[i + 1]))


NEUTRAL = 1e-7


def _growth(ev: np.ndarray) -> float:
    return float(np.max(ev.real / np.maximum(np.abs(ev), 1e-300))) - NEUTRAL


def _static_root(ev: np.ndarray) -> float:
    """The real eigenvalue closest to zero (static divergence: it passes through 0)."""
    re = ev.real[np.abs(ev.imag) <= 1e-9 * np.abs(ev).max()]
    return float(re[np.argmin(np.abs(re))]) if re.size else -np.inf


def _sweep(build, speeds: np.ndarray) -> FlutterResult:
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 2 or np.any(speeds <= 0) or np.any(np.diff(speeds) <= 0):
        raise WingromError("speeds: must be an increasing 1-D array of positive airspeeds")
    eigs = [np.linalg.eigvals(build(V)) for V in speeds]
    damping, freq = _track(eigs)
    # modes with no aerodynamic coupling (in-plane, axial) stay neutral without structural
    # damping; a crossing is counted once some mode's growth rate exceeds NEUTRAL * |lambda|
    ab = np.array([_growth(e) for e in eigs])
    speed = _first_crossing(speeds, ab, lambda V: _growth(np.linalg.eigvals(build(V))))
    freq_at = kind = None
    if speed is not None:
        ev = np.linalg.eigvals(build(speed * (1 + 1e-9)))
        crit = ev[np.argmax(ev.real)]
        freq_at = abs(crit.imag)
        kind = "flutter" if freq_at > 1e-6 * abs(crit) + 1e-9 else "divergence"
    # det(A) changes sign exactly when a real eigenvalue crosses zero
    sign = np.array(
        [np.prod(np.sign(e.real[np.abs(e.imag) <= 1e-9 * np.abs(e).max()])) for e in eigs]
    )
    div = None
    flips = np.nonzero(sign[:-1] != sign[1:])[0]
    if flips.size:
        i = int(flips[0])
        div = float(
            brentq(
                lambda V: _static_root(np.linalg.eigvals(build(V))),
                speeds[i],
                speeds[i + 1],
                xtol=1e-12 * speeds[i + 1],
            )
        )
    return FlutterResult(speed, freq_at, kind, speeds, damping, freq, div)


# ---------------------------------------------------------------- typical section
@dataclass(frozen=True)
class TypicalSection:
    """Pitch-plunge typical section with Wagner aerodynamics (paper eqs 1-3).

    Non-dimensional parameters in Theodorsen's notation: ``a`` elastic axis aft of
    mid-chord, ``x_alpha`` CG aft of the elastic axis (semichords), ``mu = m/(pi rho b^2)``,
    ``r2 = I_alpha/(m b^2)``, ``sigma = omega_h/omega_alpha``; ``b`` semichord and
    ``omega_alpha`` set the units (``rho = 1``), so ``V`` is ``U/(b omega_alpha)`` when
    ``b = omega_alpha = 1``. ``zeta_h, zeta_alpha`` add structural viscous damping.

    State ``[h, alpha, h', alpha', z1, z2]``; outputs ``h, alpha``; input a vertical gust
    velocity entering the downwash.
    """

    a: float = -0.2
    x_alpha: float = 0.1
    mu: float = 20.0
    r2: float = 0.24
    sigma: float = 0.4
    b: float = 1.0
    omega_alpha: float = 1.0
    zeta_h: float = 0.0
    zeta_alpha: float = 0.0
    wagner: Wagner = field(default_factory=Wagner)

    def __post_init__(self) -> None:
        for name in ("mu", "r2", "sigma", "b", "omega_alpha"):
            positive_float(getattr(self, name), name)
        if self.r2 <= self.x_alpha**2:
            raise ModelError("r2: must exceed x_alpha**2 for a positive-definite mass matrix")

    def matrices(self, V: float) -> dict[str, np.ndarray]:
        """Second-order aeroelastic matrices at airspeed ``V`` (Theodorsen, h down)."""
        a, b, rho = self.a, self.b, 1.0
        m = self.mu * np.pi * rho * b**2
        Ia = m * self.r2 * b**2
        wa, wh = self.omega_alpha, self.sigma * self.omega_alpha
        Ms = np.array([[m, m * b * self.x_alpha], [m * b * self.x_alpha, Ia]])
        Ks = np.diag([m * wh**2, Ia * wa**2])
        Cs = np.diag([2 * self.zeta_h * m * wh, 2 * self.zeta_alpha * Ia * wa])
        pr = np.pi * rho * b**2
        Ma = pr * np.array([[1.0, -b * a], [-b * a, b**2 * (1 / 8 + a**2)]])
        Ca = pr * V * np.array([[0.0, 1.0], [0.0, b * (0.5 - a)]])
        # generalised circulatory force [-L_c, M_c] = f * Q_eff, Q = e_d.q + e_v.q'
        f = 2 * np.pi * rho * V * b * np.array([-1.0, b * (a + 0.5)])
        e_d = np.array([0.0, V])
        e_v = np.array([1.0, b * (0.5 - a)])
        return dict(Ms=Ms, Ks=Ks, Cs=Cs, Ma=Ma, Ca=Ca, f=f, e_d=e_d, e_v=e_v)

    def state_space(self, V: float) -> StateSpace:
        """First-order model ``[h, alpha, h', alpha', z1, z2]`` at airspeed ``V``."""
        V = positive_float(V, "V", allow_zero=True)
        mats = self.matrices(V)
        A, B = _assemble(
            mats["Ms"] + mats["Ma"],
            mats["Cs"] + mats["Ca"],
            mats["Ks"],
            [mats["f"][:, None]],
            [mats["e_d"][None, :]],
            [mats["e_v"][None, :]],
            self.wagner,
            V,
            self.b,
            gust=True,
        )
        C = np.zeros((2, 6))
        C[0, 0] = C[1, 1] = 1.0
        return StateSpace(
            A,
            B,
            C,
            state_names=["h", "alpha", "h_dot", "alpha_dot", "z1", "z2"],
            input_names=["gust"],
            output_names=["h", "alpha"],
        )

    def flutter(self, speeds: np.ndarray | None = None) -> FlutterResult:
        """Flutter and divergence from an eigenvalue sweep (speeds in ``b omega_alpha``)."""
        if speeds is None:
            speeds = np.linspace(0.05, 4.0, 400) * self.b * self.omega_alpha
        return _sweep(lambda V: self.state_space(V).A, speeds)

    def divergence_speed(self) -> float:
        """Closed form ``U_D = b omega_alpha sqrt(mu r2 / (1 + 2 a))`` (Hodges and Pierce)."""
        if 1 + 2 * self.a <= 0:
            raise ModelError("a: elastic axis at or ahead of the quarter chord never diverges")
        return self.b * self.omega_alpha * np.sqrt(self.mu * self.r2 / (1 + 2 * self.a))


def _assemble(
    M: np.ndarray,
    Cd: np.ndarray,
    K: np.ndarray,
    f_list: list[np.ndarray],
    ed_list: list[np.ndarray],
    ev_list: list[np.ndarray],
    wagner: Wagner,
    V: float,
    b: float,
    gust: bool = False,
    forces: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """First-order ``[q, q', z]`` system with one lag pair per aerodynamic strip.

    Strip ``i`` has generalised force direction ``f_i`` (nq x 1), downwash rows
    ``Q_i = e_d,i q + e_v,i q' (+ gust_i)``.
    """
    nq = M.shape[0]
    ns = len(f_list)
    F = np.hstack(f_list) if ns else np.zeros((nq, 0))  # nq x ns
    Ed = np.vstack(ed_list) if ns else np.zeros((0, nq))  # ns x nq
    Ev = np.vstack(ev_list) if ns else np.zeros((0, nq))
    Az, bz, kz = wagner.lag_matrices(max(V, 0.0), b)
    c0 = wagner.c0
    # M q'' + Cd q' + K q = F (c0 Q + kz.z) + inputs
    Ceff = Cd - c0 * F @ Ev
    Keff = K - c0 * F @ Ed
    Kz = np.kron(F, kz[None, :])  # nq x 2ns
    lu = sla.lu_factor(M)
    n = 2 * nq + 2 * ns
    A = np.zeros((n, n))
    A[:nq, nq : 2 * nq] = np.eye(nq)
    A[nq : 2 * nq, :nq] = -sla.lu_solve(lu, Keff)
    A[nq : 2 * nq, nq : 2 * nq] = -sla.lu_solve(lu, Ceff)
    A[nq : 2 * nq, 2 * nq :] = sla.lu_solve(lu, Kz)
    A[2 * nq :, 2 * nq :] = np.kron(np.eye(ns), Az)
    bzs = np.kron(np.eye(ns), bz[:, None])  # 2ns x ns
    A[2 * nq :, :nq] = bzs @ Ed
    A[2 * nq :, nq : 2 * nq] = bzs @ Ev
    cols = []
    if gust:  # a vertical gust velocity w_g,i adds to the downwash Q_i of strip i
        Bg = np.zeros((n, ns))
        Bg[nq : 2 * nq] = sla.lu_solve(lu, c0 * F)
        Bg[2 * nq :] = bzs
        cols.append(Bg)
    if forces is not None:
        Bf = np.zeros((n, forces.shape[1]))
        Bf[nq : 2 * nq] = sla.lu_solve(lu, forces)
        cols.append(Bf)
    B = np.hstack(cols) if cols else np.zeros((n, 0))
    return A, B


# --------------------------------------------------------------------------- wing
def _beam_element(L: float, p: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """12x12 stiffness and consistent mass of a straight beam element along ``y``.

    Local DOF order per node: (phi, alpha, psi, x, y, h) as in eq 4. Flap bending
    ``h(y)`` with slope ``phi = h'`` (EI_flap), chord bending ``x(y)`` with
    ``psi = -x'`` (EI_chord), torsion ``alpha`` (GJ), extension ``y`` (EA). Consistent
    Hermite mass for bending; for the linear torsion and extension fields the mean of
    consistent and lumped mass (fourth-order accurate frequencies); ``mass`` and
    ``I_alpha`` per length, and the static
    unbalance ``S = mass * x_cg`` coupling heave and twist (``h_cg = h - x_cg alpha``).
    """
    K = np.zeros((12, 12))
    M = np.zeros((12, 12))
    kb = (
        np.array(
            [
                [12, 6 * L, -12, 6 * L],
                [6 * L, 4 * L**2, -6 * L, 2 * L**2],
                [-12, -6 * L, 12, -6 * L],
                [6 * L, 2 * L**2, -6 * L, 4 * L**2],
            ]
        )
        / L**3
    )
    mb = (
        np.array(
            [
                [156, 22 * L, 54, -13 * L],
                [22 * L, 4 * L**2, 13 * L, -3 * L**2],
                [54, 13 * L, 156, -22 * L],
                [-13 * L, -3 * L**2, -22 * L, 4 * L**2],
            ]
        )
        * L
        / 420
    )
    kl = np.array([[1.0, -1.0], [-1.0, 1.0]]) / L
    # mean of consistent and lumped mass for the linear (torsion, axial) fields: its
    # eigenvalue error is O(h^4) instead of O(h^2) (Hughes, The Finite Element Method, 9.2)
    ml = np.array([[5.0, 1.0], [1.0, 5.0]]) * L / 12
    PHI, ALPHA, PSI, X, Y, H = range(6)
    flap = [H, PHI, 6 + H, 6 + PHI]
    chord = [X, PSI, 6 + X, 6 + PSI]
    sgn_chord = np.array([1.0, -1.0, 1.0, -1.0])  # psi = -x'
    K[np.ix_(flap, flap)] += p["EI_flap"] * kb
    M[np.ix_(flap, flap)] += p["mass"] * mb
    Sc = sgn_chord[:, None] * sgn_chord[None, :]
    K[np.ix_(chord, chord)] += p["EI_chord"] * kb * Sc
    M[np.ix_(chord, chord)] += p["mass"] * mb * Sc
    tor = [ALPHA, 6 + ALPHA]
    K[np.ix_(tor, tor)] += p["GJ"] * kl
    M[np.ix_(tor, tor)] += p["I_alpha"] * ml
    ax = [Y, 6 + Y]
    K[np.ix_(ax, ax)] += p["EA"] * kl
    M[np.ix_(ax, ax)] += p["mass"] * ml
    # heave-twist coupling: -S int N_h^T N_alpha dy (Hermite x linear)
    xi, wq = np.polynomial.legendre.leggauss(6)
    s = 0.5 * (xi + 1)
    Nh = np.stack(
        [
            1 - 3 * s**2 + 2 * s**3,
            L * (s - 2 * s**2 + s**3),
            3 * s**2 - 2 * s**3,
            L * (-(s**2) + s**3),
        ]
    )
    Na = np.stack([1 - s, s])
    Cpl = -p["mass"] * p["x_cg"] * (Nh * (0.5 * L * wq)) @ Na.T  # 4 x 2
    M[np.ix_(flap, tor)] += Cpl
    M[np.ix_(tor, flap)] += Cpl.T
    return K, M


def _tributary(y: np.ndarray) -> np.ndarray:
    """Strip widths: from half-way to the inboard node to half-way to the outboard one.

    The inboard half of the root element belongs to the clamped root and is inert.
    """
    edges = np.concatenate([[0.5 * y[0]], 0.5 * (y[1:] + y[:-1]), [y[-1]]])
    return np.diff(edges)


@dataclass(frozen=True)
class Wing:
    """Clamped wing: structure (``M, K`` on the free nodes) plus strip aerodynamics.

    Build with :meth:`seed`, :meth:`uniform` or :meth:`from_matrices`. Node ``i`` sits
    at span station ``y[i]`` (root excluded, clamped) and carries an aerodynamic strip
    of width ``strip[i]`` (tributary length), its own two Wagner lag states and a
    vertical gust input.
    """

    M: np.ndarray
    K: np.ndarray
    y: np.ndarray
    strip: np.ndarray
    chord: float
    a: float = -0.5
    wagner: Wagner = field(default_factory=Wagner)
    name: str = "wing"
    info: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        M = real_matrix(self.M, "M")
        K = real_matrix(self.K, "K")
        nq = M.shape[0]
        if M.shape != (nq, nq) or K.shape != (nq, nq):
            raise ModelError(f"M, K: must be square and equal-sized, got {M.shape} and {K.shape}")
        if nq % 6:
            raise ModelError(f"M: size {nq} is not 6 DOF per node")
        for nm, X in (("M", M), ("K", K)):
            if not np.allclose(X, X.T, rtol=1e-10, atol=1e-12 * np.abs(X).max()):
                raise ModelError(f"{nm}: must be symmetric")
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ModelError("M: must be positive definite (check masses and inertias)") from None
        if np.min(np.linalg.eigvalsh(K)) < -1e-9 * np.abs(K).max():
            raise ModelError("K: must be positive semi-definite")
        positive_float(self.chord, "chord")
        y = real_matrix(self.y, "y", ndim=1)
        strip = real_matrix(self.strip, "strip", ndim=1)
        if y.size != nq // 6 or strip.size != y.size:
            raise ModelError(f"y, strip: need one entry per node ({nq // 6})")
        object.__setattr__(self, "M", M)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "strip", strip)

    # ------------------------------------------------------------ constructors
    @classmethod
    def uniform(
        cls,
        *,
        semispan: float,
        chord: float,
        n_sections: int,
        a: float = -0.5,
        x_alpha: float = 0.0,
        mass: float,
        I_alpha: float,
        EI_flap: float,
        EI_chord: float,
        GJ: float,
        EA: float,
        wagner: Wagner | None = None,
    ) -> Wing:
        """Uniform clamped wing of ``n_sections`` beam elements (SI units, per length).

        ``a`` elastic axis aft of mid-chord and ``x_alpha`` CG aft of the elastic axis,
        both in semichords; ``I_alpha`` is the pitch inertia per length about the
        elastic axis.
        """
        L = positive_float(semispan, "semispan")
        c = positive_float(chord, "chord")
        n = integer(n_sections, "n_sections", low=1)
        props = {
            "mass": positive_float(mass, "mass"),
            "I_alpha": positive_float(I_alpha, "I_alpha"),
            "EI_flap": positive_float(EI_flap, "EI_flap"),
            "EI_chord": positive_float(EI_chord, "EI_chord"),
            "GJ": positive_float(GJ, "GJ"),
            "EA": positive_float(EA, "EA"),
            "x_cg": float(x_alpha) * c / 2,
        }
        if props["I_alpha"] <= props["mass"] * props["x_cg"] ** 2:
            raise ModelError("I_alpha: must exceed mass * x_cg^2 (x_cg = x_alpha * chord / 2)")
        le = L / n
        Ke, Me = _beam_element(le, props)
        N = 6 * (n + 1)
        K = np.zeros((N, N))
        M = np.zeros((N, N))
        for e in range(n):
            idx = slice(6 * e, 6 * e + 12)
            K[idx, idx] += Ke
            M[idx, idx] += Me
        K, M = K[6:, 6:], M[6:, 6:]  # clamp the root node
        y = le * np.arange(1, n + 1)
        info = dict(props, semispan=L, n_sections=n, x_alpha=float(x_alpha))
        return cls(M, K, y, _tributary(y), c, float(a), wagner or Wagner(), "uniform", info)

    @classmethod
    def seed(cls, *, n_sections: int = 13) -> Wing:
        """The paper's wing (Section IV.A): 1.75 m semi-span, 0.25 m chord, NACA-0010.

        The paper's Proteus matrices are not published; the section properties below are
        a thin-walled aluminium (7075-T6, E = 71.7 GPa, G = 26.9 GPa) D-spar skin of a
        NACA-0010 section, chosen so that the first flap bending mode is ~4 Hz and the
        first torsion ~25 Hz (see docs/wing.md for the derivation):

        * mass 1.2 kg/m, pitch inertia about the shear centre 6.0e-3 kg m (radius of
          gyration 0.28 c, typical of a skinned wing with a heavy leading edge);
        * shear centre at the aerodynamic centre (quarter chord, ``a = -0.5``) as stated
          in the paper, CG at 37 % chord (``x_alpha = 0.24``);
        * EI_flap = 580 N m^2, EI_chord = 1.5e4 N m^2 (chord/thickness ratio 10 gives a
          ~25x stiffer in-plane section), GJ = 180 N m^2, EA = 7.0e6 N.
        """
        return cls.uniform(
            semispan=1.75,
            chord=0.25,
            n_sections=n_sections,
            a=-0.5,
            x_alpha=0.24,
            mass=1.2,
            I_alpha=6.0e-3,
            EI_flap=580.0,
            EI_chord=1.5e4,
            GJ=180.0,
            EA=7.0e6,
        )._renamed("seed")

    @classmethod
    def goland(cls, *, n_sections: int = 20) -> Wing:
        """The Goland (1945) wing in SI units, the classical strip-theory flutter benchmark.

        6.096 m semi-span, 1.8288 m chord, elastic axis at 33 % and CG at 43 % chord,
        35.71 kg/m, 8.64 kg m about the elastic axis, EI 9.77e6 N m^2, GJ 0.987e6 N m^2
        (Patil, Hodges and Cesnik 2001, J. Aircraft 38(1), Table 1); chord bending and
        extension are made rigid-like. Published flutter: 137.2 m/s at 70.7 rad/s.
        """
        return cls.uniform(
            semispan=6.096,
            chord=1.8288,
            n_sections=n_sections,
            a=-0.34,
            x_alpha=0.2,
            mass=35.71,
            I_alpha=8.64,
            EI_flap=9.77e6,
            EI_chord=9.77e8,
            GJ=0.987e6,
            EA=1e10,
        )._renamed("goland")

    def _renamed(self, name: str) -> Wing:
        return replace(self, name=name)

    @classmethod
    def from_matrices(
        cls,
        M: Any,
        K: Any,
        node_positions: Any,
        *,
        chord: float,
        a: float = -0.5,
        strip: Any = None,
        wagner: Wagner | None = None,
    ) -> Wing:
        """Wing from external structural matrices (free DOFs, 6 per node, eq-4 order).

        ``node_positions`` are the span stations (m) of the nodes; ``strip`` the
        aerodynamic strip widths (default: tributary lengths with the root clamped at 0).
        """
        y = real_matrix(node_positions, "node_positions", ndim=1)
        if y.size == 0 or np.any(np.diff(y) <= 0) or y[0] <= 0:
            raise ModelError("node_positions: must be increasing span stations > 0 (root at 0)")
        if strip is None:
            strip = _tributary(y)
        return cls(M, K, y, strip, chord, float(a), wagner or Wagner(), "external")

    @classmethod
    def load(cls, path: str | os.PathLike[str], *, chord: float, a: float = -0.5) -> Wing:
        """Wing from a ``.mat``/``.npz`` file with ``M``, ``K`` and ``y`` (node positions)."""
        path = Path(path)
        try:
            data = dict(np.load(path)) if path.suffix == ".npz" else scipy.io.loadmat(path)
        except Exception as exc:
            raise FileFormatError(f"path: {str(path)!r} could not be read ({exc})") from exc
        for k in ("M", "K", "y"):
            if k not in data:
                raise FileFormatError(f"path: {path.name} lacks variable {k!r} (need M, K, y)")
        M, K = (data[k].toarray() if hasattr(data[k], "toarray") else data[k] for k in ("M", "K"))
        return cls.from_matrices(M, K, np.ravel(data["y"]), chord=chord, a=a)

    # ------------------------------------------------------------------ model
    @property
    def n_nodes(self) -> int:
        return self.M.shape[0] // 6

    @property
    def b(self) -> float:
        return 0.5 * self.chord

    def dof(self, node: int, name: str) -> int:
        """Index of DOF ``name`` (see ``DOF_NAMES``) of node ``node`` (0-based, no root)."""
        return 6 * node + DOF_NAMES.index(name)

    def damping_matrix(self, damping: str = "modal", zeta: float = 0.02) -> np.ndarray:
        """Structural damping: ``"modal"`` (Model 1) or ``"asjes"`` (Model 2, eq 21).

        Model 1: ``C = M Phi diag(2 zeta omega_n) Phi^T M`` with mass-normalised modes.
        Model 2: eq 21 as printed, ``2 zeta sqrt(diag(K) / diag(M))``, has units of 1/s (a
        damping *rate*); it is used here as ``c_ii = 2 zeta sqrt(K_ii M_ii)``, i.e.
        pre-multiplied by ``M_ii``, which makes each DOF a ``zeta``-damped oscillator.
        """
        z = positive_float(zeta, "zeta", allow_zero=True)
        if damping == "modal":
            w2, Phi = self._modes
            wn = np.sqrt(np.maximum(w2, 0.0))
            MP = self.M @ Phi
            return MP @ np.diag(2 * z * wn) @ MP.T
        if damping == "asjes":
            return np.diag(2 * z * np.sqrt(np.diag(self.K) * np.diag(self.M)))
        raise WingromError(f"damping: unknown model {damping!r}; use 'modal' or 'asjes'")

    def natural_frequencies(self) -> np.ndarray:
        """Undamped structural natural frequencies (rad/s), ascending."""
        return np.sqrt(np.maximum(self._modes[0], 0.0))

    @cached_property
    def _modes(self) -> tuple[np.ndarray, np.ndarray]:
        """Mass-normalised structural modes ``(omega^2, Phi)``; solved once per wing."""
        return sla.eigh(self.K, self.M)

    def output_names(self) -> list[str]:
        """Every selectable output name."""
        names = [f"{d}_{i + 1}" for i in range(self.n_nodes) for d in DOF_NAMES]
        names += [f"pitch_angle_{i + 1}" for i in range(self.n_nodes)]
        names += [
            f"{e}_{c}_{i + 1}" for i in range(self.n_nodes) for e in ("le", "te") for c in "xyz"
        ]
        return [*names, "tip_heave", "tip_pitch"]

    def _output_rows(self, names: list[str], V: float, n: int) -> np.ndarray:
        nq = self.M.shape[0]
        rows = []
        xe = {"le": -self.b * (1 + self.a), "te": self.b * (1 - self.a)}  # from the elastic axis
        for nm in names:
            r = np.zeros(n)
            if nm in ("tip_heave", "tip_pitch"):
                nm = {"tip_heave": "heave", "tip_pitch": "pitch"}[nm] + f"_{self.n_nodes}"
            parts = nm.split("_")
            try:
                node = int(parts[-1]) - 1
            except ValueError:
                node = -1
            if not 0 <= node < self.n_nodes:
                raise WingromError(f"outputs: unknown output {nm!r}; see Wing.output_names()")
            key = "_".join(parts[:-1])
            if key in DOF_NAMES:
                r[self.dof(node, key)] = 1.0
            elif key == "pitch_angle":  # eq 5: theta = alpha - h'/V (h up)
                r[self.dof(node, "pitch")] = 1.0
                if V > 0:
                    r[nq + self.dof(node, "heave")] = -1.0 / V
            elif key in ("le_x", "le_y", "le_z", "te_x", "te_y", "te_z"):
                edge, comp = key.split("_")
                d = xe[edge]
                if comp == "x":  # chordwise displacement; yaw rotates the chord in-plane
                    r[self.dof(node, "surge")] = 1.0
                elif comp == "y":  # spanwise: sway plus yaw  (rotation about z moves +x to +y)
                    r[self.dof(node, "sway")] = 1.0
                    r[self.dof(node, "yaw")] = d
                else:  # vertical: heave minus nose-up twist times the offset aft
                    r[self.dof(node, "heave")] = 1.0
                    r[self.dof(node, "pitch")] = -d
            else:
                raise WingromError(f"outputs: unknown output {nm!r}; see Wing.output_names()")
            rows.append(r)
        return np.array(rows)

    def state_space(
        self,
        V: float = 20.0,
        rho: float = 1.225,
        damping: str = "modal",
        zeta: float = 0.02,
        inputs: str = "gust",
        outputs: Any = ("tip_heave",),
    ) -> StateSpace:
        """First-order aeroelastic model (eqs 2-5): states ``[q, q', z]``.

        ``inputs``: ``"gust"`` (vertical gust velocity per section, entering the
        downwash), ``"forces"`` (the six generalised forces per node of eq 4) or
        ``"both"``. ``outputs``: names from :meth:`output_names` or ``"all"``.
        """
        V = positive_float(V, "V", allow_zero=True)
        rho = positive_float(rho, "rho")
        if inputs not in ("gust", "forces", "both"):
            raise WingromError(f"inputs: unknown value {inputs!r}; use 'gust', 'forces' or 'both'")
        nq = self.M.shape[0]
        b, a = self.b, self.a
        Ma = np.zeros((nq, nq))
        Ca = np.zeros((nq, nq))
        fl, edl, evl = [], [], []
        for i in range(self.n_nodes):
            w = self.strip[i]
            ih, ia = self.dof(i, "heave"), self.dof(i, "pitch")
            pr = np.pi * rho * b**2 * w
            # h up: apparent mass and damping of Theodorsen's theory with h -> -h
            Ma[np.ix_([ih, ia], [ih, ia])] += pr * np.array(
                [[1.0, b * a], [b * a, b**2 * (1 / 8 + a**2)]]
            )
            Ca[ih, ia] += -pr * V
            Ca[ia, ia] += pr * V * b * (0.5 - a)
            f = np.zeros(nq)
            f[ih] = 2 * np.pi * rho * V * b * w  # lift up
            f[ia] = 2 * np.pi * rho * V * b**2 * (a + 0.5) * w
            ed = np.zeros(nq)
            ed[ia] = V
            ev = np.zeros(nq)
            ev[ih] = -1.0
            ev[ia] = b * (0.5 - a)
            fl.append(f[:, None])
            edl.append(ed[None, :])
            evl.append(ev[None, :])
        Cs = self.damping_matrix(damping, zeta)
        A, B = _assemble(
            self.M + Ma,
            Cs + Ca,
            self.K,
            fl,
            edl,
            evl,
            self.wagner,
            V,
            b,
            gust=inputs in ("gust", "both"),
            forces=np.eye(nq) if inputs in ("forces", "both") else None,
        )
        in_names = []
        if inputs in ("gust", "both"):
            in_names += [f"gust_{i + 1}" for i in range(self.n_nodes)]
        if inputs in ("forces", "both"):
            fn = ("M_roll", "M_pitch", "M_yaw", "F_x", "F_y", "F_z")
            in_names += [f"{f}_{i + 1}" for i in range(self.n_nodes) for f in fn]
        names = (
            self.output_names()
            if outputs == "all"
            else [outputs]
            if isinstance(outputs, str)
            else list(outputs)
        )
        C = self._output_rows(names, V, A.shape[0])
        states = [f"{d}_{i + 1}" for i in range(self.n_nodes) for d in DOF_NAMES]
        states += [f"d{s}" for s in states] + [
            f"z{k}_{i + 1}" for i in range(self.n_nodes) for k in (1, 2)
        ]
        sys = StateSpace(A, B, C, state_names=states, input_names=in_names, output_names=names)
        sys.meta.update(V=V, rho=rho, damping=damping, zeta=zeta, wing=self.name)
        return sys


def flutter(
    wing: Wing,
    rho: float = 1.225,
    speeds: Any = None,
    *,
    damping: str = "modal",
    zeta: float = 0.0,
) -> FlutterResult:
    """Flutter and divergence of ``wing`` from an eigenvalue sweep over ``speeds`` (m/s).

    Structural damping defaults to zero so the result is the classical (undamped)
    flutter speed; pass ``zeta`` for the damped one.
    """
    rho = positive_float(rho, "rho")
    if speeds is None:
        speeds = np.linspace(2.0, 200.0, 400)
    return _sweep(
        lambda V: wing.state_space(V, rho, damping=damping, zeta=zeta, outputs=["tip_heave"]).A,
        np.asarray(speeds, dtype=float),
    )
