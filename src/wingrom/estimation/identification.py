"""Two-step online identification, step 2: modes and flutter margin from filtered states.

* :func:`rls` and :func:`identify` - recursive least squares with exponential
  forgetting on the reconstructed states, ``x[k+1] = Theta x[k]``;
* :func:`instrumental_modes` - the same model by instrumental variables (the earlier
  state as instrument), consistent where least squares on filtered states is not, with
  block-jackknife standard deviations;
* :func:`modal_parameters` - frequencies, damping ratios and their standard deviations
  (first-order perturbation of the eigenvalues);
* :func:`flutter_margin` - the Zimmerman-Weissenburger margin of two coupled modes,
  and :func:`flutter_speed_from_margin` - its quadratic fit in dynamic pressure.

References
----------
Ljung, L. and Soderstrom, T. (1983) Theory and Practice of Recursive Identification,
MIT Press. Zimmerman, N. H. and Weissenburger, J. T. (1964) Prediction of flutter onset
speed based on flight testing at subcritical speeds. J. Aircraft 1(4), 190-202.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checks import integer, positive_float, real_matrix
from ..errors import EstimationError, ShapeError


@dataclass(frozen=True)
class RLSResult:
    """Output of :func:`rls`.

    Attributes
    ----------
    theta : ndarray, shape (n_out, n_reg)
        Final estimate.
    P : ndarray, shape (n_reg, n_reg)
        Final scaled covariance of the regressors (``Cov(theta_j) = sigma2_j P``).
    sigma2 : ndarray, shape (n_out,)
        Residual variance per output (forgetting-weighted).
    history : ndarray, shape (K, n_out, n_reg)
        ``theta`` every ``every`` samples.
    times : ndarray, shape (K,)
        Sample indices of ``history``.

    Examples
    --------
    >>> res = rls(np.eye(2), np.eye(2))
    >>> res.theta.shape, res.history.shape
    ((2, 2), (2, 2, 2))
    """

    theta: np.ndarray  #: final estimate, (n_out, n_reg)
    P: np.ndarray  #: final scaled covariance of the regressors
    sigma2: np.ndarray  #: residual variance per output
    history: np.ndarray  #: theta every `every` samples, (K, n_out, n_reg)
    times: np.ndarray  #: sample indices of history


def rls(
    phi: Any, y: Any, *, forgetting: float = 1.0, delta: float = 1e3, every: int = 1
) -> RLSResult:
    """Recursive least squares ``y[k] ≈ theta phi[k]`` with exponential forgetting.

    Parameters
    ----------
    phi : array_like, shape (N, n_reg)
        Regressors.
    y : array_like, shape (N, n_out)
        Targets.
    forgetting : float
        Forgetting factor in (0, 1]; the memory is about ``1/(1 - forgetting)`` samples.
    delta : float
        Prior covariance ``P0 = delta I``, scaled by the regressors' mean square.
    every : int
        Keep ``theta`` in the history every ``every`` samples.

    Returns
    -------
    RLSResult
        Final estimate, covariance, residual variance and history.

    Raises
    ------
    ShapeError
        For ``phi`` and ``y`` with different numbers of rows.
    EstimationError
        For ``forgetting`` outside (0, 1].

    References
    ----------
    Ljung and Soderstrom (1983); the paper's Sec. II (two-step method, step 2).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> phi = rng.standard_normal((200, 2))
    >>> res = rls(phi, phi @ np.array([[2.0], [-1.0]]), every=50)
    >>> np.round(res.theta, 3).tolist(), res.times.tolist()
    ([[2.0, -1.0]], [49, 99, 149, 199])
    """
    phi = real_matrix(phi, "phi")
    y = real_matrix(y, "y")
    if phi.shape[0] != y.shape[0]:
        raise ShapeError(f"y: has {y.shape[0]} rows, phi has {phi.shape[0]}")
    lam = positive_float(forgetting, "forgetting")
    every = integer(every, "every", low=1)
    if lam > 1:
        raise EstimationError(f"forgetting: must lie in (0, 1], got {lam}")
    N, nr = phi.shape
    scale = max(float(np.mean(phi**2)), 1e-300)
    P = np.eye(nr) * positive_float(delta, "delta") / scale
    theta = np.zeros((y.shape[1], nr))
    s2 = np.zeros(y.shape[1])
    w = 0.0
    hist, times = [], []
    for k in range(N):
        f = phi[k]
        Pf = P @ f
        g = Pf / (lam + f @ Pf)
        e = y[k] - theta @ f
        theta = theta + np.outer(e, g)
        P = (P - np.outer(g, Pf)) / lam
        w = lam * w + 1.0
        s2 = lam * s2 + e**2
        if (k + 1) % every == 0:
            hist.append(theta.copy())
            times.append(k)
    return RLSResult(theta, 0.5 * (P + P.T), s2 / max(w, 1.0), np.array(hist), np.array(times))


@dataclass(frozen=True)
class Modes:
    """Modal parameters of an identified discrete ``Ad`` (oscillatory modes, ascending).

    Attributes
    ----------
    frequency : ndarray
        Frequencies (Hz).
    damping : ndarray
        Damping ratios.
    frequency_std, damping_std : ndarray
        Their standard deviations (NaN without a covariance).
    eigenvalues : ndarray
        Continuous-time eigenvalues (rad/s), upper half-plane.

    Examples
    --------
    >>> import scipy.linalg as sla
    >>> w = 2 * np.pi * 3.0  # a 3 Hz mode with 5 % damping, sampled at 100 Hz
    >>> Ad = sla.expm(np.array([[0.0, 1.0], [-w**2, -2 * 0.05 * w]]) * 0.01)
    >>> m = modal_parameters(Ad, 0.01)
    >>> np.round(m.frequency, 6).tolist(), np.round(m.damping, 6).tolist()
    ([3.0], [0.05])
    """

    frequency: np.ndarray  #: Hz
    damping: np.ndarray  #: damping ratio
    frequency_std: np.ndarray
    damping_std: np.ndarray
    eigenvalues: np.ndarray  #: continuous-time, rad/s


def modal_parameters(Ad: Any, dt: float, *, P: Any = None, sigma2: Any = None) -> Modes:
    """Frequencies and damping ratios of ``Ad`` (``lambda = log(mu) / dt``).

    With the RLS covariance (``P``, ``sigma2``; rows of ``Ad`` independent with
    ``Cov(row_j) = sigma2_j P``) the standard deviations follow from the first-order
    eigenvalue perturbation ``d mu = y^H dA x / (y^H x)``; they are accurate while the
    perturbation is small against the eigenvalue gaps.

    Parameters
    ----------
    Ad : array_like, shape (n, n)
        Discrete-time state matrix.
    dt : float
        Sample time (s).
    P : array_like, optional
        Scaled regressor covariance of the RLS estimate.
    sigma2 : array_like, optional
        Residual variance per row of ``Ad``.

    Returns
    -------
    Modes
        The oscillatory modes, by ascending frequency.

    Raises
    ------
    WingromError
        For a non-finite ``Ad``, ``P`` or ``sigma2``, or ``dt <= 0``.

    Examples
    --------
    >>> import scipy.linalg as sla
    >>> w = 2 * np.pi * 3.0  # a 3 Hz mode with 5 % damping, sampled at 100 Hz
    >>> Ad = sla.expm(np.array([[0.0, 1.0], [-w**2, -2 * 0.05 * w]]) * 0.01)
    >>> m = modal_parameters(Ad, 0.01, P=np.eye(2), sigma2=[1e-8, 1e-8])
    >>> bool(m.damping_std[0] > 0)
    True
    """
    Ad = real_matrix(Ad, "Ad")
    if Ad.shape[0] != Ad.shape[1]:
        raise ShapeError(f"Ad: must be square (a state-transition matrix), got shape {Ad.shape}")
    dt = positive_float(dt, "dt")
    mu, X = np.linalg.eig(Ad)
    Y = np.linalg.inv(X).conj().T
    keep = np.where((mu.imag > 1e-12) & (np.abs(mu) > 0))[0]
    lam = np.log(mu[keep]) / dt
    f = np.abs(lam) / (2 * np.pi)
    z = -lam.real / np.abs(lam)
    fs, zs = np.full(keep.size, np.nan), np.full(keep.size, np.nan)
    if P is not None and sigma2 is not None:
        P = real_matrix(P, "P")
        s2 = real_matrix(sigma2, "sigma2", ndim=1)
        for i, k in enumerate(keep):
            x, y = X[:, k], Y[:, k]
            den = y.conj() @ x
            # d mu / d A_jl = conj(y_j) x_l / den; row j has covariance s2_j P
            cov = np.zeros((2, 2))
            for j in range(Ad.shape[0]):
                g = np.conj(y[j]) * x / den  # gradient wrt row j
                G2 = np.vstack([g.real, g.imag])
                cov += s2[j] * G2 @ P @ G2.T
            # mu -> lambda = log(mu)/dt: d lambda = d mu / (mu dt)
            Jc = 1.0 / (mu[k] * dt)
            Jr = np.array([[Jc.real, -Jc.imag], [Jc.imag, Jc.real]])
            cl = Jr @ cov @ Jr.T
            a, b = lam[i].real, lam[i].imag
            r = np.hypot(a, b)
            gf = np.array([a, b]) / r / (2 * np.pi)
            gz = np.array([-(b**2) / r**3, a * b / r**3])
            fs[i] = float(np.sqrt(gf @ cl @ gf))
            zs[i] = float(np.sqrt(gz @ cl @ gz))
    order = np.argsort(f)
    return Modes(f[order], z[order], fs[order], zs[order], lam[order])


def identify(
    x: Any, dt: float, *, forgetting: float = 0.999, every: int = 50, u: Any = None
) -> tuple[RLSResult, list[Modes]]:
    """Two-step method, step 2: RLS of ``x[k+1] = Theta [x[k]; u[k]]`` on estimated states.

    Parameters
    ----------
    x : array_like, shape (N, n)
        Filtered (or smoothed) states from step 1.
    dt : float
        Sample time (s).
    forgetting : float
        RLS forgetting factor in (0, 1].
    every : int
        Modal parameters every ``every`` samples (for tracking changes such as falling
        damping).
    u : array_like, shape (N, m), optional
        Known inputs, appended to the regressors.

    Returns
    -------
    res : RLSResult
        The RLS estimate of ``Theta``.
    modes : list of Modes
        Modal parameters of the ``A`` part of ``Theta`` at each history point.

    Raises
    ------
    ShapeError
        For ``u`` with a different number of rows.
    EstimationError
        For ``forgetting`` outside (0, 1].

    References
    ----------
    The paper's Sec. II (the two-step method: Kalman filter, then recursive least squares).

    Examples
    --------
    >>> import scipy.linalg as sla
    >>> w = 2 * np.pi * 3.0  # a 3 Hz mode with 5 % damping, sampled at 100 Hz
    >>> Ad = sla.expm(np.array([[0.0, 1.0], [-w**2, -2 * 0.05 * w]]) * 0.01)
    >>> rng = np.random.default_rng(0)
    >>> x = np.zeros((2000, 2))
    >>> for k in range(1999):
    ...     x[k + 1] = Ad @ x[k] + 1e-3 * rng.standard_normal(2)
    >>> res, modes = identify(x, 0.01, every=500)
    >>> len(modes), abs(float(modes[-1].frequency[0]) - 3.0) < 0.1
    (3, True)
    """
    x = real_matrix(x, "x")
    every = integer(every, "every", low=1)
    n = x.shape[1]
    phi = x[:-1] if u is None else np.hstack([x[:-1], real_matrix(u, "u")[:-1]])
    res = rls(phi, x[1:], forgetting=forgetting, every=every)
    modes = []
    for th in res.history:
        modes.append(modal_parameters(th[:, :n], dt))
    return res, modes


def instrumental_modes(x: Any, dt: float, *, blocks: int = 12) -> Modes:
    """Modes of ``x[k+1] = Theta x[k]`` on filtered states by instrumental variables.

    Least squares on filtered states is inconsistent: the filter's state error enters
    the regressor ``x[k]`` and, through the gain-weighted innovations (not white when
    the filter's model differs from the wing), the residual as well; it biases the
    damping low (a 19 Hz mode at 8.3 % damping came out at 4.7 %). The earlier
    filtered state ``x[k-1]`` is the instrument: correlated with ``x[k]``, and not with
    the new information in ``x[k+1]``,
    ``Theta = (sum x[k+1] x[k-1]^T) (sum x[k] x[k-1]^T)^{-1}``. The standard deviations
    come from the delete-one-block jackknife over ``blocks`` contiguous time blocks (the
    residual is coloured, so the white-noise formula of least squares would be too
    narrow), each replicate's mode matched to the nearest eigenvalue.

    Parameters
    ----------
    x : array_like, shape (N, n)
        Filtered states.
    dt : float
        Sample time (s).
    blocks : int
        Jackknife blocks (at least 4).

    Returns
    -------
    Modes
        The oscillatory modes with jackknife standard deviations.

    Raises
    ------
    WingromError
        For a non-finite ``x``, ``dt <= 0`` or fewer than 4 blocks.
    ShapeError
        For a record too short for the blocks.
    EstimationError
        When the instrument's moment matrix is singular (states that never move).

    References
    ----------
    Ljung and Soderstrom (1983) (instrumental variables); Efron and Stein (1981) for the
    jackknife (see :mod:`wingrom.estimation.ssi`).

    Examples
    --------
    >>> import scipy.linalg as sla
    >>> w = 2 * np.pi * 3.0  # a 3 Hz mode with 5 % damping, sampled at 100 Hz
    >>> Ad = sla.expm(np.array([[0.0, 1.0], [-w**2, -2 * 0.05 * w]]) * 0.01)
    >>> rng = np.random.default_rng(0)
    >>> x = np.zeros((4000, 2))
    >>> for k in range(3999):
    ...     x[k + 1] = Ad @ x[k] + rng.standard_normal(2)
    >>> m = instrumental_modes(x, 0.01)
    >>> bool(abs(m.frequency[0] - 3.0) < 0.05), bool(abs(m.damping[0] - 0.05) < 0.01)
    (True, True)
    """
    x = real_matrix(x, "x")
    dt = positive_float(dt, "dt")
    blocks = integer(blocks, "blocks", low=4)
    N, n = x.shape
    if N < 2 + blocks * (n + 1):
        raise ShapeError(f"x: {N} samples are too few for {blocks} blocks of {n} states")
    Z, X, Y = x[:-2], x[1:-1], x[2:]
    edges = np.linspace(0, Z.shape[0], blocks + 1).astype(int)
    szx = np.stack([Z[a:b].T @ X[a:b] for a, b in itertools.pairwise(edges)])
    szy = np.stack([Z[a:b].T @ Y[a:b] for a, b in itertools.pairwise(edges)])

    def _theta(zx: np.ndarray, zy: np.ndarray) -> np.ndarray:
        try:
            return np.linalg.solve(zx, zy).T
        except np.linalg.LinAlgError:
            raise EstimationError(
                "x: the instrument's moment matrix is singular (states that never move); "
                "check the filter's states"
            ) from None

    full = modal_parameters(_theta(szx.sum(0), szy.sum(0)), dt)
    lam = full.eigenvalues
    reps = np.full((blocks, lam.size), np.nan + 0j)
    for b in range(blocks):
        rb = modal_parameters(_theta(szx.sum(0) - szx[b], szy.sum(0) - szy[b]), dt)
        if rb.eigenvalues.size:
            d = np.abs(lam[:, None] - rb.eigenvalues[None, :])
            reps[b] = rb.eigenvalues[np.argmin(d, axis=1)]
    f = np.abs(reps) / (2 * np.pi)
    z = -reps.real / np.abs(reps)

    def _jk(v: np.ndarray) -> np.ndarray:
        return np.sqrt((blocks - 1) / blocks * np.sum((v - v.mean(axis=0)) ** 2, axis=0))

    return Modes(full.frequency, full.damping, _jk(f), _jk(z), lam)


def flutter_margin(lam1: complex, lam2: complex) -> float:
    """Zimmerman-Weissenburger flutter margin of two coupled modes (rad^4/s^4).

    With the modes' characteristic polynomial ``s^4 + A3 s^3 + A2 s^2 + A1 s + A0``
    (the product of ``(s - lam)(s - conj(lam))`` for both), ``F = A2 (A1/A3) -
    (A1/A3)^2 - A0``: Routh's stability determinant over ``A3^2``. ``F > 0`` while
    both modes are damped, ``F = 0`` at flutter; ``F`` is close to quadratic in the
    dynamic pressure, which :func:`flutter_speed_from_margin` extrapolates.

    Parameters
    ----------
    lam1, lam2 : complex
        Continuous-time eigenvalues (rad/s) of the two modes.

    Returns
    -------
    float
        The margin ``F``.

    Raises
    ------
    EstimationError
        When the modes are not damped on the whole (``A3 <= 0``).

    References
    ----------
    Zimmerman and Weissenburger (1964).

    Examples
    --------
    >>> flutter_margin(-1 + 90j, -5 + 120j)
    5737680.0
    """
    for name, lam in (("lam1", lam1), ("lam2", lam2)):
        try:
            ok = bool(np.isfinite(complex(lam)))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise EstimationError(f"{name}: must be a finite complex eigenvalue, got {lam!r}")
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        c = np.real(np.poly([lam1, np.conj(lam1), lam2, np.conj(lam2)]))
        A3, A2, A1, A0 = c[1], c[2], c[3], c[4]
        if A3 <= 0:
            raise EstimationError("lam1, lam2: modes must be damped (Re < 0) for a margin")
        r = A1 / A3
        F = float(A2 * r - r**2 - A0)
    if not (np.all(np.isfinite(c)) and np.isfinite(F)):
        raise EstimationError(
            "lam1, lam2: the margin overflows double precision; the eigenvalues are too large "
            "(use rad/s of the physical modes)"
        )
    return F


def flutter_speed_from_margin(speeds: Any, margins: Any, rho: float = 1.225) -> float:
    """Speed where the quadratic fit of the flutter margin in dynamic pressure is zero.

    Parameters
    ----------
    speeds : array_like
        Airspeeds (m/s) of the margins, at least 3.
    margins : array_like
        Flutter margins :func:`flutter_margin` at those speeds.
    rho : float
        Air density (kg/m^3).

    Returns
    -------
    float
        The predicted flutter speed (m/s), above the data.

    Raises
    ------
    ShapeError
        For fewer than 3 pairs or unequal lengths.
    EstimationError
        When the fitted margin has no zero above the highest dynamic pressure.

    References
    ----------
    Zimmerman and Weissenburger (1964).

    Examples
    --------
    >>> V = np.array([40.0, 50.0, 60.0])
    >>> round(flutter_speed_from_margin(V, 1.0 - (V / 70.0) ** 2), 6)
    70.0
    """
    V = real_matrix(speeds, "speeds", ndim=1)
    F = real_matrix(margins, "margins", ndim=1)
    if V.size != F.size or V.size < 3:
        raise ShapeError("speeds, margins: need at least 3 pairs of equal length")
    q = 0.5 * positive_float(rho, "rho") * V**2
    c = np.polyfit(q, F, 2)
    roots = np.roots(c)
    real = roots[np.isreal(roots)].real
    ahead = real[real > q.max() * 0.999]
    if ahead.size == 0:
        raise EstimationError("margins: the fitted margin does not reach zero above the data")
    return float(np.sqrt(2 * ahead.min() / rho))
