"""Gust and excitation signals for the wing models (paper Section IV.A).

* :func:`gaussian` - the paper's case: independent, zero-mean Gaussian forces and
  moments per input channel, held over each sample (seeded, stated intensity).
* :func:`dryden_filter` / :func:`dryden` - vertical Dryden turbulence
  (MIL-F-8785C, Sec. 3.7.2; MIL-HDBK-1797) as the shaping filter
  ``H(s) = sigma sqrt(L/V) (1 + sqrt(3) (L/V) s) / (1 + (L/V) s)^2`` driven by unit
  white noise, sampled *exactly* (Van Loan's discretisation of the filter's
  stochastic differential equation, started from its stationary distribution), so
  the sampled sequence has variance ``sigma^2`` and the Dryden spectrum at any rate.
  :func:`dryden_parameters` gives the specification's low-altitude scale length and
  intensity.
* :func:`shaped` - a model driven through a shaping filter, so its input is white
  noise (the process-noise model of a Kalman filter under Dryden turbulence).
* :func:`one_minus_cosine` - the discrete gust of CS-25.341(a):
  ``U = (U_ds / 2)(1 - cos(pi s / H))`` for ``0 <= s <= 2H`` with the design velocity
  ``U_ds = U_ref F_g (H / 106.68 m)^(1/6)`` (:func:`design_gust_velocity`), ``U_ref``
  halved from the design cruise speed to the design dive speed
  (:func:`design_speed_factor`).

Times are in seconds, lengths in metres, velocities in m/s. Every sampled signal is
returned as ``(t, u)`` with ``u`` of shape ``(N, channels)``, ready for
:func:`wingrom.simulate`.

References
----------
MIL-F-8785C (1980) Military specification: flying qualities of piloted airplanes,
Sec. 3.7.2. MIL-HDBK-1797 (1997) Flying qualities of piloted aircraft, App. A.
EASA CS-25 Amendment 27, CS 25.341(a) Discrete gust design criteria.
Van Loan, C. F. (1978) Computing integrals involving the matrix exponential.
IEEE Trans. Automat. Control 23(3), 395-404.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.linalg as sla

from ..checks import integer, positive_float, real_matrix
from ..checks import ndim as _ndim
from ..errors import WingromError
from ..lti.system import StateSpace

FT = 0.3048
KNOT = 0.514444
W20 = {"light": 15 * KNOT, "moderate": 30 * KNOT, "severe": 45 * KNOT}


def _time(duration: float, rate: float) -> np.ndarray:
    duration = positive_float(duration, "duration")
    rate = positive_float(rate, "rate")
    N = round(duration * rate)
    if N < 2:
        raise WingromError(f"duration: {duration} s at {rate} Hz gives fewer than 2 samples")
    return np.arange(N) / rate


def gaussian(
    channels: int,
    duration: float = 100.0,
    rate: float = 100.0,
    sigma: Any = 1.0,
    seed: int | None = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Independent Gaussian inputs of standard deviation ``sigma`` (scalar or per channel).

    The paper's excitation: stochastic Gaussian forces and moments, sampled at
    ``rate`` Hz for ``duration`` s and held between samples.

    Parameters
    ----------
    channels : int
        Number of input channels, ``>= 1``.
    duration : float
        Record length (s).
    rate : float
        Sample rate (Hz); ``round(duration * rate)`` samples, at least 2.
    sigma : float or array_like
        Standard deviation, one value or one per channel (``>= 0``).
    seed : int or None
        Seed of ``numpy.random.default_rng`` (``None``: fresh entropy).

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times (s).
    u : ndarray, shape (N, channels)
        The inputs.

    Raises
    ------
    WingromError
        For a bad ``channels``, ``duration``, ``rate`` or ``sigma``.

    References
    ----------
    The paper's Section IV.A (100 s of Gaussian forces at 100 Hz).

    Examples
    --------
    >>> t, u = gaussian(3, duration=1.0, rate=10.0, sigma=[1.0, 2.0, 0.0], seed=1)
    >>> u.shape, float(t[-1]), bool(np.all(u[:, 2] == 0))
    ((10, 3), 0.9, True)
    """
    channels = integer(channels, "channels", low=1)
    t = _time(duration, rate)
    if _ndim(sigma) == 0:
        sig = np.full(channels, positive_float(sigma, "sigma"))
    else:
        try:
            sig = real_matrix(sigma, "sigma", ndim=1)
        except WingromError:
            sig = None
        if sig is None or sig.shape != (channels,):
            raise WingromError(
                f"sigma: expected a number or {channels} finite values >= 0 (one per channel), "
                f"got {sigma!r}"
            )
        if np.any(sig < 0):
            raise WingromError(f"sigma: standard deviations must be >= 0, got {sig.min():g}")
    rng = _rng(seed)
    return t, rng.standard_normal((t.size, channels)) * sig


def _rng(seed: Any) -> np.random.Generator:
    """``numpy.random.default_rng(seed)`` for ``None`` or a non-negative integer, or raise."""
    if seed is not None:
        seed = integer(seed, "seed", low=0)
    return np.random.default_rng(seed)


def wing_force_sigmas(n_nodes: int, force: float = 1.0, moment: float = 0.1) -> np.ndarray:
    """Per-input standard deviations for a wing's ``inputs='forces'`` channels.

    The channel order per node is ``M_roll, M_pitch, M_yaw, F_x, F_y, F_z``
    (:meth:`wingrom.aero.Wing.state_space`).

    Parameters
    ----------
    n_nodes : int
        Number of wing nodes, ``>= 1``.
    force : float
        Standard deviation of the forces (N).
    moment : float
        Standard deviation of the moments (N m).

    Returns
    -------
    ndarray, shape (6 n_nodes,)
        The ``sigma`` argument of :func:`gaussian`.

    Raises
    ------
    WingromError
        For ``n_nodes < 1`` or a negative ``force`` or ``moment``.

    Examples
    --------
    >>> wing_force_sigmas(1, force=2.0, moment=0.5).tolist()
    [0.5, 0.5, 0.5, 2.0, 2.0, 2.0]
    """
    n_nodes = integer(n_nodes, "n_nodes", low=1)
    force = positive_float(force, "force", allow_zero=True)
    moment = positive_float(moment, "moment", allow_zero=True)
    return np.tile([moment, moment, moment, force, force, force], n_nodes)


def dryden_parameters(altitude: float, intensity: Any = "light") -> tuple[float, float]:
    """Low-altitude vertical Dryden ``(sigma_w, L_w)`` in m/s and m (MIL-F-8785C 3.7.2.3).

    Valid for ``altitude`` up to 1000 ft (304.8 m) above ground: ``L_w = h`` (at least
    10 ft) and ``sigma_w = 0.1 W20`` with ``W20`` the wind speed at 20 ft. Above that the
    specification's intensities come from exceedance-probability charts: pass ``sigma``
    and ``L = 1750 ft`` to :func:`dryden_filter` directly.

    Parameters
    ----------
    altitude : float
        Height above ground (m), ``0 < altitude <= 304.8``.
    intensity : {"light", "moderate", "severe"} or float
        ``W20`` as 15, 30 or 45 kt, or in m/s.

    Returns
    -------
    sigma_w : float
        Vertical turbulence intensity (m/s).
    L_w : float
        Scale length (m).

    Raises
    ------
    WingromError
        For an altitude above the low-altitude model or an unknown intensity.

    References
    ----------
    MIL-F-8785C (1980), Sec. 3.7.2.3.

    Examples
    --------
    >>> s, L = dryden_parameters(100.0, "light")
    >>> round(s, 4), L
    (0.7717, 100.0)
    """
    h = positive_float(altitude, "altitude")
    if h > 1000 * FT:
        raise WingromError(
            f"altitude: {h} m is above the 304.8 m low-altitude model; give sigma and "
            "L (1750 ft = 533.4 m above 2000 ft) to dryden_filter directly"
        )
    if isinstance(intensity, str):
        if intensity not in W20:
            raise WingromError(f"intensity: unknown {intensity!r}; use one of {sorted(W20)}")
        w20 = W20[intensity]
    else:
        w20 = positive_float(intensity, "intensity")
    return 0.1 * w20, max(h, 10 * FT)


def dryden_filter(V: float, sigma: float, L: float) -> StateSpace:
    """Shaping filter of vertical Dryden turbulence seen at airspeed ``V``.

    Driven by unit-intensity white noise, its output has the one-sided spectrum
    ``sigma^2 (L / (pi V)) (1 + 3 (L w / V)^2) / (1 + (L w / V)^2)^2`` and variance
    ``sigma^2`` (its H2 norm is ``sigma``).

    Parameters
    ----------
    V : float
        Airspeed (m/s).
    sigma : float
        Turbulence intensity (m/s).
    L : float
        Scale length (m).

    Returns
    -------
    StateSpace
        Two states, input ``white_noise``, output ``w_gust``.

    Raises
    ------
    WingromError
        For a non-positive ``V``, ``sigma`` or ``L``.

    References
    ----------
    MIL-F-8785C (1980), Sec. 3.7.2; MIL-HDBK-1797 (1997), App. A.

    Examples
    --------
    >>> import wingrom as wr
    >>> round(wr.h2_norm(dryden_filter(20.0, 1.5, 533.4)), 9)
    1.5
    """
    V = positive_float(V, "V")
    sigma = positive_float(sigma, "sigma")
    L = positive_float(L, "L")
    tau = L / V
    k = sigma * np.sqrt(L / V)
    # (1 + sqrt3 tau s)/(1 + tau s)^2 in controllable canonical form
    A = np.array([[0.0, 1.0], [-1.0 / tau**2, -2.0 / tau]])
    B = np.array([[0.0], [1.0]])
    C = k * np.array([[1.0 / tau**2, np.sqrt(3.0) / tau]])
    return StateSpace(A, B, C, output_names=["w_gust"], input_names=["white_noise"])


def _sample_stationary(filt: StateSpace, N: int, dt: float, rng: np.random.Generator) -> np.ndarray:
    """Exact samples of a linear filter driven by unit white noise (Van Loan 1978)."""
    n = filt.n
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -filt.A
    M[:n, n:] = filt.B @ filt.B.T
    M[n:, n:] = filt.A.T
    F = sla.expm(M * dt)
    Ad = F[n:, n:].T
    Qd = Ad @ F[:n, n:]
    Qd = 0.5 * (Qd + Qd.T)
    P = sla.solve_continuous_lyapunov(filt.A, -filt.B @ filt.B.T)  # stationary covariance
    Lq = np.linalg.cholesky(Qd + 1e-300 * np.eye(n))
    x = np.linalg.cholesky(P) @ rng.standard_normal(n)
    noise = rng.standard_normal((N, n)) @ Lq.T
    X = np.empty((N, n))
    for k in range(N):  # a 2-state recursion: the loop is over a scalar-sized system
        X[k] = x
        x = Ad @ x + noise[k]
    return X @ filt.C.T


def dryden(
    V: float,
    duration: float = 100.0,
    rate: float = 100.0,
    *,
    sigma: float = 1.0,
    L: float = 533.4,
    channels: int = 1,
    seed: int | None = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Sampled vertical Dryden turbulence, the same on ``channels`` sections (frozen field).

    A straight, unswept wing meets a frozen vertical gust field at the same instant
    along its span, so every section sees the same signal. The samples are exact
    (Van Loan's discretisation, started from the stationary distribution), so their
    variance is ``sigma^2`` at any rate.

    Parameters
    ----------
    V : float
        Airspeed (m/s).
    duration : float
        Record length (s).
    rate : float
        Sample rate (Hz).
    sigma : float
        Turbulence intensity (m/s).
    L : float
        Scale length (m); 533.4 m (1750 ft) is the specification's value above 2000 ft.
    channels : int
        Number of identical columns (one per wing section).
    seed : int or None
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times (s).
    u : ndarray, shape (N, channels)
        Gust velocity (m/s).

    Raises
    ------
    WingromError
        For a bad ``V``, ``duration``, ``rate``, ``sigma``, ``L`` or ``channels``.

    References
    ----------
    MIL-F-8785C (1980), Sec. 3.7.2; Van Loan (1978).

    Examples
    --------
    >>> t, w = dryden(20.0, duration=1.0, rate=10.0, channels=2, seed=1)
    >>> w.shape, bool(np.all(w[:, 0] == w[:, 1]))
    ((10, 2), True)
    """
    t = _time(duration, rate)
    channels = integer(channels, "channels", low=1)
    w = _sample_stationary(dryden_filter(V, sigma, L), t.size, 1.0 / rate, _rng(seed))
    return t, np.repeat(w, channels, axis=1)


def design_gust_velocity(H: float, altitude: float = 0.0, Fg: float = 1.0) -> float:
    """CS-25.341(a)(5) design gust velocity ``U_ds`` (m/s EAS) for gradient ``H`` (m).

    ``U_ds = U_ref F_g (H / 106.68 m)^(1/6)``, with ``U_ref`` 17.07 m/s EAS at sea
    level, falling linearly to 13.41 m/s at 4572 m and to 6.36 m/s at 18288 m.

    Parameters
    ----------
    H : float
        Gust gradient (m), in 9.14-106.68 m (30-350 ft).
    altitude : float
        Altitude (m), 0-18288 m.
    Fg : float
        Flight profile alleviation factor (1 is the conservative value).

    Returns
    -------
    float
        ``U_ds`` (m/s EAS).

    Raises
    ------
    WingromError
        For ``H`` or ``altitude`` outside the specification's range, or ``Fg <= 0``.

    References
    ----------
    EASA CS-25 Amendment 27, CS 25.341(a).

    Examples
    --------
    >>> round(design_gust_velocity(106.68), 4), round(design_gust_velocity(30.0), 3)
    (17.0688, 13.816)
    """
    H = positive_float(H, "H")
    if not 30 * FT - 1e-9 <= H <= 350 * FT + 1e-9:
        raise WingromError(f"H: gust gradient {H} m is outside CS-25.341's 9.14-106.68 m")
    h = positive_float(altitude, "altitude", allow_zero=True)
    Fg = positive_float(Fg, "Fg")
    if h > 60000 * FT:
        raise WingromError(f"altitude: {h} m is above CS-25.341's 18288 m table")
    Uref = np.interp(h, [0.0, 15000 * FT, 60000 * FT], [56 * FT, 44 * FT, 20.86 * FT])
    return float(Uref * Fg * (H / (350 * FT)) ** (1 / 6))


def design_speed_factor(V: float, V_C: float, V_D: float) -> float:
    """Factor on CS-25.341(a)(5)'s reference gust velocity at airspeed ``V``.

    The rule gives ``U_ref`` at the design cruise speed ``V_C`` and half of it at the
    design dive speed ``V_D``; at and below ``V_C`` the factor is 1 and between the two
    speeds it is interpolated linearly (the interpolation CS-25 Appendix G states for
    continuous turbulence; the discrete-gust rule itself names only the two end values).

    Parameters
    ----------
    V : float
        Airspeed (any unit, the same as ``V_C`` and ``V_D``).
    V_C : float
        Design cruise speed.
    V_D : float
        Design dive speed, above ``V_C`` (CS-25.335(b): ``V_C <= 0.8 V_D`` unless an
        upset analysis shows a smaller margin).

    Returns
    -------
    float
        1 for ``V <= V_C``, 0.5 at ``V_D``.

    Raises
    ------
    WingromError
        For a non-positive speed, ``V_C >= V_D`` or ``V`` above ``V_D`` by more than
        1e-6 of it (the rule defines no gust there; closer is ``V_D``).

    References
    ----------
    EASA CS-25 Amendment 27, CS 25.341(a)(5) and CS 25.335(b); 14 CFR Part 25
    Appendix G (b)(3).

    Examples
    --------
    A gust met halfway between the cruise and the dive speed is three quarters of the
    cruise-speed gust:

    >>> design_speed_factor(0.9, 0.8, 1.0), design_speed_factor(0.5, 0.8, 1.0)
    (0.75, 1.0)
    """
    V = positive_float(V, "V")
    V_C = positive_float(V_C, "V_C")
    V_D = positive_float(V_D, "V_D")
    if not V_C < V_D:
        raise WingromError(
            f"V_C: the design cruise speed {V_C:g} must lie below the dive speed V_D {V_D:g}"
        )
    # an airspeed within 1e-6 of V_D (relative) is V_D: speeds written to a micro-m/s (the
    # commands round them so) must not fall outside the rule by their last digit
    if V > V_D * (1 + 1e-6):
        raise WingromError(
            f"V: {V:g} is above the design dive speed V_D = {V_D:g}, where CS-25.341 "
            "defines no gust; raise V_D or analyse lower speeds"
        )
    return float(np.interp(V, [V_C, V_D], [1.0, 0.5]))


def one_minus_cosine(
    V: float,
    H: float,
    duration: float = 2.0,
    rate: float = 100.0,
    *,
    U_ds: float | None = None,
    start: float = 0.0,
    channels: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete 1-cos gust of gradient ``H`` (m) met at airspeed ``V`` (m/s).

    ``U(t) = (U_ds/2)(1 - cos(pi V (t - start) / H))`` while ``0 <= V (t - start) <= 2H``,
    zero elsewhere.

    Parameters
    ----------
    V : float
        Airspeed (m/s).
    H : float
        Gust gradient (m).
    duration : float
        Record length (s).
    rate : float
        Sample rate (Hz).
    U_ds : float, optional
        Design gust velocity (default :func:`design_gust_velocity` at sea level).
    start : float
        Time (s) at which the gust begins.
    channels : int
        Number of identical columns (one per wing section).

    Returns
    -------
    t : ndarray, shape (N,)
        Sample times (s).
    u : ndarray, shape (N, channels)
        Gust velocity (m/s).

    Raises
    ------
    WingromError
        For a bad ``V``, ``H``, ``U_ds``, ``start``, ``duration``, ``rate`` or ``channels``.

    References
    ----------
    EASA CS-25 Amendment 27, CS 25.341(a).

    Examples
    --------
    >>> t, u = one_minus_cosine(20.0, 30.0, U_ds=10.0)
    >>> round(float(u.max()), 6), u.shape
    (10.0, (200, 1))
    """
    V = positive_float(V, "V")
    H = positive_float(H, "H")
    U = design_gust_velocity(H) if U_ds is None else positive_float(U_ds, "U_ds")
    start = positive_float(start, "start", allow_zero=True)
    channels = integer(channels, "channels", low=1)
    t = _time(duration, rate)
    s = V * (t - start)
    w = np.where((s >= 0) & (s <= 2 * H), 0.5 * U * (1 - np.cos(np.pi * s / H)), 0.0)
    return t, np.repeat(w[:, None], channels, axis=1)


def shaped(sys: StateSpace, filt: StateSpace) -> StateSpace:
    """``sys`` driven through the shaping filter ``filt`` (e.g. :func:`dryden_filter`).

    Every input of ``sys`` receives the filter's single output (a frozen gust field on an
    unswept wing), so the result's only input is the filter's white noise and a Kalman
    filter on it takes its process noise straight from the gust model.

    Parameters
    ----------
    sys : StateSpace
        The model whose inputs are gust velocities.
    filt : StateSpace
        A single-output shaping filter.

    Returns
    -------
    StateSpace
        States of ``sys`` followed by the filter's; inputs of ``filt``; outputs of ``sys``.

    Raises
    ------
    WingromError
        When ``filt`` has more than one output.

    Examples
    --------
    >>> from wingrom.aero import Wing
    >>> sys = Wing.paper(n_sections=2).state_space(20.0)
    >>> g = shaped(sys, dryden_filter(20.0, 1.0, 533.4))
    >>> g.n, g.input_names
    (30, ('white_noise',))
    """
    if filt.noutputs != 1:
        raise WingromError(f"filt: must have one output, has {filt.noutputs}")
    m = sys.ninputs
    Cf = np.ones((m, 1)) @ filt.C
    Df = np.ones((m, 1)) @ filt.D
    n, nf = sys.n, filt.n
    A = np.block([[sys.A, sys.B @ Cf], [np.zeros((nf, n)), filt.A]])
    B = np.vstack([sys.B @ Df, filt.B])
    C = np.hstack([sys.C, sys.D @ Cf])
    out = StateSpace(
        A,
        B,
        C,
        sys.D @ Df,
        state_names=[*sys.state_names, *(f"gust_filter_{k + 1}" for k in range(nf))],
        input_names=list(filt.input_names),
        output_names=list(sys.output_names),
    )
    out.meta.update(sys.meta)
    return out
