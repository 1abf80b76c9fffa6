"""State estimation on a full or reduced model (the first step of the two-step method).

Process and measurement model (sample time ``dt``, zero-order-hold gust input ``u``):

    x[k+1] = Ad x[k] + Bd u[k],      z[k] = z0 + H x[k] + G u[k] + v[k],

with ``u ~ N(0, Su)`` white (the gust model's intensity) and ``v ~ N(0, R)``, so
``Q = Bd Su Bd^T``, the cross-covariance ``S = Bd Su G^T`` and the measurement noise
``R + G Su G^T`` (a singularly perturbed reduced model has ``G != 0``).
:func:`discrete_model` builds this from any :class:`~wingrom.lti.system.StateSpace`.

* :func:`kalman_filter` - the time-varying filter (Kalman 1960) in the one-step
  predictor form that carries ``S``; a frame updates with the rows it has (NaN rows
  are skipped; a frame with none is a pure prediction). Returns filtered states,
  covariances on request, innovations and the normalised innovation squared (NIS).
* :class:`SteadyStateFilter` - the gain of the discrete algebraic Riccati equation
  (SciPy ``solve_discrete_are``, with the cross term); ``step`` costs three small
  matrix-vector products. With missing rows it uses the gain columns of the rows it
  has: cheap, not optimal; use :func:`kalman_filter` when dropouts are frequent.
* :func:`rts_smoother` - Rauch-Tung-Striebel smoothing of a filter run.

Identification from the filtered states is in :mod:`wingrom.estimation.identification`.

References
----------
Kalman, R. E. (1960) J. Basic Eng. 82(1), 35-45. Rauch, H. E., Tung, F. and
Striebel, C. T. (1965) AIAA J. 3(8), 1445-1450. Bar-Shalom, Y., Li, X. R. and
Kirubarajan, T. (2001) Estimation with Applications to Tracking and Navigation, Wiley
(NIS consistency test).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla

from ..checks import ndim as _ndim
from ..checks import positive_float, real_matrix
from ..errors import EstimationError, NonFiniteError, ShapeError
from ..lti.simulate import discretize
from ..lti.system import StateSpace, as_statespace


def _psd(M: np.ndarray, name: str, *, strict: bool = False) -> np.ndarray:
    M = real_matrix(M, name)
    if M.shape[0] != M.shape[1]:
        raise ShapeError(f"{name}: must be square, got {M.shape}")
    if M.size == 0:
        return M
    if not np.allclose(M, M.T, rtol=1e-10, atol=1e-14 * max(1.0, np.abs(M).max())):
        raise EstimationError(f"{name}: must be symmetric")
    ev = np.linalg.eigvalsh(0.5 * (M + M.T)) if M.size else np.zeros(0)
    tol = 1e-12 * max(1.0, float(np.abs(ev).max())) if ev.size else 0.0
    if ev.size and (ev.min() < -tol or (strict and ev.min() <= 0)):
        kind = "positive definite" if strict else "positive semi-definite"
        raise EstimationError(f"{name}: must be {kind} (smallest eigenvalue {ev.min():.3g})")
    return 0.5 * (M + M.T)


@dataclass(frozen=True, eq=False)
class DiscreteModel:
    """Discrete process and measurement model of a filter (see the module docstring).

    Attributes
    ----------
    Ad, Bd : ndarray
        Zero-order-hold state transition and input matrices.
    H : ndarray, shape (p, n)
        Measurement matrix.
    z0 : ndarray, shape (p,)
        Measurement offset (pixels of the undeformed markers).
    Q : ndarray, shape (n, n)
        Process-noise covariance ``Bd Su Bd^T``.
    R : ndarray, shape (p, p)
        Measurement-noise covariance ``R + G Su G^T``.
    S : ndarray, shape (n, p)
        Process/measurement cross-covariance ``Bd Su G^T``.
    dt : float
        Sample time (s).

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> model.n, model.Q.shape, bool(model.S.any())
    (6, (6, 6), False)
    """

    Ad: np.ndarray
    Bd: np.ndarray
    H: np.ndarray
    z0: np.ndarray
    Q: np.ndarray
    R: np.ndarray
    S: np.ndarray
    dt: float

    @property
    def n(self) -> int:
        """Number of states.

        Returns
        -------
        int
            ``Ad.shape[0]``.

        Examples
        --------
        >>> import wingrom as wr
        >>> from wingrom.aero import TypicalSection
        >>> sys = TypicalSection().state_space(1.0)
        >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
        >>> model.n
        6
        """
        return self.Ad.shape[0]


def discrete_model(
    sys: StateSpace,
    dt: float,
    H: Any,
    R: Any,
    *,
    input_cov: Any,
    G: Any = None,
    z0: Any = None,
) -> DiscreteModel:
    """Filter model of ``sys`` sampled at ``dt`` with measurement ``z0 + H x + G u + v``.

    Parameters
    ----------
    sys : StateSpace or control.StateSpace
        Continuous-time model driven by a white, held input.
    dt : float
        Sample time (s).
    H : array_like, shape (p, n)
        Measurement matrix (e.g. ``sys.C`` of a camera model).
    R : array_like
        Measurement-noise covariance, ``(p, p)`` positive definite or ``p`` variances.
    input_cov : array_like
        Covariance of the white held input, ``(m, m)`` or ``m`` variances.
    G : array_like, optional
        Input feed-through of the measurement (``sys.D`` of a residualised model).
    z0 : array_like, optional
        Measurement offset (default zero).

    Returns
    -------
    DiscreteModel
        ``Q = Bd Su Bd^T``, ``S = Bd Su G^T``, ``R + G Su G^T``.

    Raises
    ------
    ShapeError
        For inconsistent shapes of ``H``, ``R``, ``input_cov``, ``G`` or ``z0``.
    EstimationError
        For ``R`` not positive definite or ``input_cov`` not positive semi-definite.

    References
    ----------
    Kalman (1960); the paper's Sec. II (the first step of the two-step method).

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> model.Ad.shape, model.dt
    ((6, 6), 0.1)
    """
    sys = as_statespace(sys)
    dt = positive_float(dt, "dt")
    H = real_matrix(H, "H")
    if H.shape[1] != sys.n:
        raise ShapeError(f"H: has {H.shape[1]} columns, the model has {sys.n} states")
    p = H.shape[0]
    if p == 0:
        raise ShapeError("H: has no rows; a filter needs at least one measurement")
    R = np.diag(real_matrix(R, "R", ndim=1)) if _ndim(R) == 1 else real_matrix(R, "R")
    R = _psd(R, "R", strict=True)
    if R.shape != (p, p):
        raise ShapeError(f"R: expected shape ({p}, {p}), got {R.shape}")
    m = sys.ninputs
    Su = (
        np.diag(real_matrix(input_cov, "input_cov", ndim=1))
        if _ndim(input_cov) == 1
        else real_matrix(input_cov, "input_cov")
    )
    Su = _psd(Su, "input_cov")
    if Su.shape != (m, m):
        raise ShapeError(f"input_cov: expected shape ({m}, {m}), got {Su.shape}")
    G = np.zeros((p, m)) if G is None else real_matrix(G, "G")
    if G.shape != (p, m):
        raise ShapeError(f"G: expected shape ({p}, {m}), got {G.shape}")
    z0 = np.zeros(p) if z0 is None else real_matrix(z0, "z0", ndim=1)
    if z0.shape != (p,):
        raise ShapeError(f"z0: expected length {p}, got {z0.shape}")
    Ad, Bd = discretize(sys, dt)
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
        Q = Bd @ Su @ Bd.T
        model = DiscreteModel(Ad, Bd, H, z0, 0.5 * (Q + Q.T), R + G @ Su @ G.T, Bd @ Su @ G.T, dt)
    if not all(np.all(np.isfinite(x)) for x in (model.Q, model.R, model.S)):
        raise NonFiniteError(
            "input_cov: the process-noise covariance overflows (too large a covariance, or an "
            "unstable model over too long a dt)"
        )
    return model


@dataclass(frozen=True)
class FilterResult:
    """Output of :func:`kalman_filter` (``N`` frames, ``n`` states).

    Attributes
    ----------
    x : ndarray, shape (N, n)
        Filtered states ``x[k|k]``.
    x_pred : ndarray, shape (N, n)
        Predicted states ``x[k|k-1]``.
    nis : ndarray, shape (N,)
        Normalised innovation squared per frame (NaN when nothing was seen).
    seen : ndarray of int, shape (N,)
        Measurement rows used per frame.
    P, P_pred : ndarray, shape (N, n, n), optional
        Filtered and predicted covariances, when requested.

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> rng = np.random.default_rng(0)
    >>> y = wr.simulate(sys, rng.standard_normal((200, 1)), dt=0.1)
    >>> z = y + 1e-2 * rng.standard_normal(y.shape)
    >>> res = kalman_filter(model, z)
    >>> res.x.shape, res.P is None
    ((200, 6), True)
    """

    x: np.ndarray  #: filtered states x[k|k], (N, n)
    x_pred: np.ndarray  #: predicted states x[k|k-1], (N, n)
    nis: np.ndarray  #: normalised innovation squared per frame (NaN when nothing seen)
    seen: np.ndarray  #: measurement rows used per frame
    P: np.ndarray | None = None  #: filtered covariances (N, n, n) if requested
    P_pred: np.ndarray | None = None  #: predicted covariances (N, n, n) if requested


def _as_frames(z: Any, name: str = "z") -> np.ndarray:
    """``z`` as a float array; NaN (a missing measurement) is allowed, text is not."""
    try:
        arr = np.asarray(z)
        if not np.iscomplexobj(arr):
            return np.asarray(arr, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(
            f"{name}: cannot be read as numbers ({exc}); pass a numeric array"
        ) from exc
    raise NonFiniteError(f"{name}: has complex entries; measurements are real")


def _check_z(model: DiscreteModel, z: Any) -> np.ndarray:
    z = _as_frames(z)
    if z.ndim != 2 or z.shape[1] != model.H.shape[0]:
        raise ShapeError(
            f"z: expected shape (N, {model.H.shape[0]}) (one row per frame), got {z.shape}"
        )
    if np.any(np.isinf(z)):
        raise EstimationError("z: contains Inf; mark missing measurements with NaN")
    return z


def kalman_filter(
    model: DiscreteModel,
    z: Any,
    *,
    x0: Any = None,
    P0: Any = None,
    store_covariance: bool = False,
) -> FilterResult:
    """Time-varying Kalman filter over the frames ``z`` (NaN = missing).

    Each frame updates with the rows it has; a frame with none is a pure prediction.

    Parameters
    ----------
    model : DiscreteModel
        Process and measurement model.
    z : array_like, shape (N, p)
        Measurements, one row per frame; NaN marks a missing entry.
    x0 : array_like, optional
        Prior mean of the first state (default zero).
    P0 : array_like, optional
        Prior covariance (default the stationary covariance of the process, from the
        discrete Lyapunov equation).
    store_covariance : bool
        Keep ``P`` and ``P_pred`` per frame (needed by :func:`rts_smoother`).

    Returns
    -------
    FilterResult
        Filtered and predicted states, NIS and rows seen per frame.

    Raises
    ------
    ShapeError
        For ``z``, ``x0`` or ``P0`` of the wrong shape.
    EstimationError
        For Inf in ``z`` or ``P0`` not positive semi-definite.

    References
    ----------
    Kalman (1960); Bar-Shalom, Li and Kirubarajan (2001) for the NIS.

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> rng = np.random.default_rng(0)
    >>> y = wr.simulate(sys, rng.standard_normal((200, 1)), dt=0.1)
    >>> z = y + 1e-2 * rng.standard_normal(y.shape)
    >>> z[::3, 0] = np.nan  # every third frame misses its first row
    >>> res = kalman_filter(model, z)
    >>> res.seen[:4].tolist()
    [1, 2, 2, 1]
    """
    z = _check_z(model, z)
    N, n = z.shape[0], model.n
    Ad, H, Q, R, S = model.Ad, model.H, model.Q, model.R, model.S
    x = np.zeros(n) if x0 is None else real_matrix(x0, "x0", ndim=1)
    if P0 is None:
        rho = float(np.max(np.abs(np.linalg.eigvals(Ad)))) if n else 0.0
        if rho >= 1.0:
            raise EstimationError(
                f"P0: the model is not stable (spectral radius of Ad {rho:.6g} >= 1), so it has "
                "no stationary covariance to start from; pass P0 (e.g. a large multiple of "
                "the identity)"
            )
        P = sla.solve_discrete_lyapunov(Ad, Q)
        P = 0.5 * (P + P.T)
    else:
        P = _psd(P0, "P0")
    if x.shape != (n,) or P.shape != (n, n):
        raise ShapeError(f"x0, P0: expected ({n},) and ({n}, {n})")
    xs, xp = np.empty((N, n)), np.empty((N, n))
    nis = np.full(N, np.nan)
    seen = np.zeros(N, dtype=int)
    Ps = np.empty((N, n, n)) if store_covariance else None
    Pp = np.empty((N, n, n)) if store_covariance else None
    zc = z - model.z0
    # LAPACK's Cholesky directly (one factorisation and one solve per frame, all right-hand
    # sides at once), and each pattern of rows seen sliced once: most frames share one
    potrf, potrs = sla.lapack.dpotrf, sla.lapack.dpotrs
    rows: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for k in range(N):
        xp[k] = x
        if store_covariance:
            Pp[k] = P
        ok = ~np.isnan(zc[k])
        seen[k] = int(ok.sum())
        if seen[k]:
            key = ok.tobytes()
            if key not in rows:
                if len(rows) > 512:
                    rows.clear()
                rows[key] = (H[ok], R[np.ix_(ok, ok)], np.ascontiguousarray(S[:, ok]))
            Hk, Rk, Sk = rows[key]
            e = zc[k, ok] - Hk @ x
            PHt = P @ Hk.T
            Sig = Hk @ PHt + Rk
            cf, info = potrf(Sig, lower=False, clean=False)
            if info != 0:
                raise EstimationError(
                    f"z: the innovation covariance of frame {k} is not positive definite "
                    "(R or Q not positive semi-definite, or the covariance lost symmetry)"
                )
            # Sig^-1 [e, P H^T^T, S^T]: K_f = P H^T Sig^-1, K = Ad K_f + S Sig^-1
            sol, _ = potrs(cf, np.column_stack([e, PHt.T, Sk.T]), lower=False)
            w, Kf, Ks = sol[:, 0], sol[:, 1 : n + 1].T, sol[:, n + 1 :].T
            nis[k] = float(e @ w)
            xf = x + PHt @ w
            Pf = P - Kf @ PHt.T
            x = Ad @ xf + Sk @ w
            AKfS = (Ad @ Kf) @ Sk.T
            P = Ad @ Pf @ Ad.T + Q - Ks @ Sk.T - AKfS - AKfS.T
        else:
            xf, Pf = x, P
            x = Ad @ xf
            P = Ad @ P @ Ad.T + Q
        P = 0.5 * (P + P.T)
        xs[k] = xf
        if store_covariance:
            Ps[k] = Pf
    return FilterResult(xs, xp, nis, seen, Ps, Pp)


class SteadyStateFilter:
    """Constant-gain Kalman filter from the discrete algebraic Riccati equation.

    ``step(z)`` takes one frame and returns the filtered state; ``run(z)`` a record. With
    missing rows it uses the gain columns of the rows it has: cheap, not optimal; use
    :func:`kalman_filter` when dropouts are frequent.

    Parameters
    ----------
    model : DiscreteModel
        Process and measurement model.

    Raises
    ------
    EstimationError
        When the Riccati equation has no stabilising solution.

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> rng = np.random.default_rng(0)
    >>> y = wr.simulate(sys, rng.standard_normal((200, 1)), dt=0.1)
    >>> z = y + 1e-2 * rng.standard_normal(y.shape)
    >>> kf = SteadyStateFilter(model)
    >>> x = kf.run(z)
    >>> x.shape, bool(np.all(np.linalg.eigvalsh(kf.P - kf.P_filtered) >= -1e-12))
    ((200, 6), True)
    """

    def __init__(self, model: DiscreteModel) -> None:
        self.model = model
        Ad, H, Q, R, S = model.Ad, model.H, model.Q, model.R, model.S
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # judged by the result below
                P = sla.solve_discrete_are(Ad.T, H.T, Q, R, s=S)
            if not np.all(np.isfinite(P)):
                raise ValueError("the solution is not finite")
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise EstimationError(
                f"model: the Riccati equation has no stabilising solution ({exc}); check "
                "that the markers observe the modes and that Q, R are consistent"
            ) from exc
        self.P = 0.5 * (P + P.T)  # predicted (a priori) covariance
        Sig = H @ self.P @ H.T + R
        cf = sla.cho_factor(Sig)
        self.Kf = sla.cho_solve(cf, H @ self.P).T  # filtered-state gain
        self.P_filtered = self.P - self.Kf @ (H @ self.P)  # a posteriori covariance
        self.Ks = sla.cho_solve(cf, S.T).T  # cross-covariance term of the predictor
        n = model.n
        # one product per frame: [x_f; x_next] = W [x_pred; z - z0]
        IKH = np.eye(n) - self.Kf @ H
        self.W = np.block([[IKH, self.Kf], [Ad @ IKH - self.Ks @ H, Ad @ self.Kf + self.Ks]])
        self._v = np.zeros(n + H.shape[0])
        self.x = np.zeros(n)

    def reset(self, x0: Any = None) -> None:
        """Restart the filter from the predicted state ``x0``.

        Parameters
        ----------
        x0 : array_like, optional
            Predicted state of the next frame (default zero).

        Raises
        ------
        WingromError
            For a non-finite ``x0``.

        Examples
        --------
        >>> import wingrom as wr
        >>> from wingrom.aero import TypicalSection
        >>> sys = TypicalSection().state_space(1.0)
        >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
        >>> kf = SteadyStateFilter(model)
        >>> kf.reset(np.ones(6))
        >>> kf.x.tolist()
        [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
        """
        self.x = np.zeros(self.model.n) if x0 is None else real_matrix(x0, "x0", ndim=1).copy()

    def step(self, z: np.ndarray) -> np.ndarray:
        """Filtered state of this frame; advances the prediction to the next frame.

        NaN rows (missing markers) are left out: their innovation is set to zero, so only
        the gain columns of the rows seen are used.

        Parameters
        ----------
        z : ndarray, shape (p,)
            One frame of measurements.

        Returns
        -------
        ndarray, shape (n,)
            The filtered state ``x[k|k]``.

        Examples
        --------
        >>> import wingrom as wr
        >>> from wingrom.aero import TypicalSection
        >>> sys = TypicalSection().state_space(1.0)
        >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
        >>> kf = SteadyStateFilter(model)
        >>> kf.step(np.array([np.nan, 0.0])).shape
        (6,)
        """
        z = _as_frames(z)
        p = self.model.H.shape[0]
        if z.shape != (p,):
            raise ShapeError(f"z: expected one frame of {p} measurements, got shape {z.shape}")
        if np.any(np.isinf(z)):
            raise EstimationError("z: contains Inf; mark missing measurements with NaN")
        return self._step(z)

    def _step(self, z: np.ndarray) -> np.ndarray:
        m, n, v = self.model, self.model.n, self._v
        v[:n] = self.x
        np.subtract(z, m.z0, out=v[n:])
        if np.isnan(v[n:].sum()):
            e = v[n:] - m.H @ self.x
            ok = ~np.isnan(e)
            v[n:][~ok] = (m.H @ self.x)[~ok]  # zero innovation on the missing rows
        out = self.W @ v
        self.x = out[n:]
        return out[:n]

    def run(self, z: Any) -> np.ndarray:
        """Filter a whole record from the current state.

        Parameters
        ----------
        z : array_like, shape (N, p)
            Measurements, one row per frame; NaN marks a missing entry.

        Returns
        -------
        ndarray, shape (N, n)
            Filtered states.

        Raises
        ------
        ShapeError
            For ``z`` of the wrong shape.
        EstimationError
            For Inf in ``z``.

        Examples
        --------
        >>> import wingrom as wr
        >>> from wingrom.aero import TypicalSection
        >>> sys = TypicalSection().state_space(1.0)
        >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
        >>> SteadyStateFilter(model).run(np.zeros((3, 2))).shape
        (3, 6)
        """
        z = _check_z(self.model, z)
        out = np.empty((z.shape[0], self.model.n))
        for k in range(z.shape[0]):
            out[k] = self._step(z[k])
        return out


def rts_smoother(model: DiscreteModel, res: FilterResult) -> np.ndarray:
    """Rauch-Tung-Striebel smoothed states from a filter run that stored its covariances.

    Exact when ``S = 0`` (no correlated process and measurement noise).

    Parameters
    ----------
    model : DiscreteModel
        The model the filter ran on.
    res : FilterResult
        Output of ``kalman_filter(..., store_covariance=True)``.

    Returns
    -------
    ndarray, shape (N, n)
        Smoothed states ``x[k|N]``.

    Raises
    ------
    EstimationError
        When ``res`` has no covariances or ``model`` has ``S != 0``.

    References
    ----------
    Rauch, Tung and Striebel (1965).

    Examples
    --------
    >>> import wingrom as wr
    >>> from wingrom.aero import TypicalSection
    >>> sys = TypicalSection().state_space(1.0)
    >>> model = discrete_model(sys, 0.1, sys.C, [1e-4, 1e-4], input_cov=[1.0])
    >>> rng = np.random.default_rng(0)
    >>> y = wr.simulate(sys, rng.standard_normal((200, 1)), dt=0.1)
    >>> z = y + 1e-2 * rng.standard_normal(y.shape)
    >>> xs = rts_smoother(model, kalman_filter(model, z, store_covariance=True))
    >>> xs.shape
    (200, 6)
    """
    if res.P is None or res.P_pred is None:
        raise EstimationError("res: run kalman_filter with store_covariance=True first")
    if np.any(model.S != 0):
        raise EstimationError(
            "model: has correlated process and measurement noise (a residualised model "
            "with G != 0); smooth with a truncated reduced model instead"
        )
    N = res.x.shape[0]
    xs = res.x.copy()
    Ad = model.Ad
    for k in range(N - 2, -1, -1):
        Pp = res.P_pred[k + 1]
        C = sla.solve(Pp.T, (res.P[k] @ Ad.T).T, assume_a="sym").T
        xs[k] = res.x[k] + C @ (xs[k + 1] - res.x_pred[k + 1])
    return xs


def nis_band(dof: int, level: float = 0.95) -> tuple[float, float]:
    """Two-sided chi-square band of the NIS for ``dof`` measurements.

    Parameters
    ----------
    dof : int
        Degrees of freedom (measurement rows per frame).
    level : float
        Probability inside the band.

    Returns
    -------
    lower, upper : float
        The ``(1 - level)/2`` and ``(1 + level)/2`` quantiles.

    References
    ----------
    Bar-Shalom, Li and Kirubarajan (2001), Sec. 5.4.

    Examples
    --------
    >>> lo, hi = nis_band(2)
    >>> round(lo, 4), round(hi, 3)
    (0.0506, 7.378)
    """
    from scipy.stats import chi2

    a = (1 - level) / 2
    return float(chi2.ppf(a, dof)), float(chi2.ppf(1 - a, dof))
