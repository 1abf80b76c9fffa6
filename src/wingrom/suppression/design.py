"""Discrete LQG controllers from reduced models, with one frame of computational delay.

Wiring and signs (the one convention every caller uses): the camera delivers the pixel
offsets ``y_k`` of frame ``k``; the controller is the steady-state Kalman *predictor*
plus LQR state feedback,

    xc_{k+1} = (Ad - Bd K - L H) xc_k + L y_k,      u_k = -K xc_k,

so the flap command applied during frame ``k`` uses the frames up to ``k - 1`` only
(one frame of computational delay, ``delay_frames = 1``) and the command is
``u = feedback_sign * (controller output)`` with ``feedback_sign = +1`` (the minus of
``-K`` is inside the controller). ``Ad, Bd`` are the zero-order-hold samples of the
reduced plant at the camera's frame period.

References
----------
Anderson, B. D. O. and Moore, J. B. (1990) Optimal Control: Linear Quadratic
Methods, Prentice Hall (Ch. 8, LQG with predictor estimators).
Franklin, G. F., Powell, J. D. and Workman, M. (1998) Digital Control of Dynamic
Systems, 3rd ed. (Sec. 8.3, computational delay).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import scipy.linalg as sla

from ..checks import positive_float
from ..errors import EstimationError, OrderError, WingromError
from ..estimation.kalman import discrete_model
from ..lti.simulate import discretize
from ..lti.system import StateSpace

#: ``u = FEEDBACK_SIGN * controller output``.
FEEDBACK_SIGN = 1
DELAY_FRAMES = 1


@dataclass(frozen=True, eq=False)
class Controller:
    """A discrete controller: inputs the measurements, outputs the flap commands.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``xc_{k+1} = A xc_k + B y_k``, ``u_k = C xc_k + D y_k`` (``D = 0``).
    dt : float
        Sample period (s), the camera's frame period.
    input_names, output_names : tuple of str
        Measurements read and flap commands written.
    plant : StateSpace
        The (reduced, continuous) plant it was designed for.
    meta : dict
        Design data (airspeed, weights; ``innovation_cov``, the covariance of the
        measurement about its one-frame prediction ``H xc_k``, px^2).

    Examples
    --------
    >>> c = Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
    ...                0.01, ("y",), ("u",), None)
    >>> c.n, c.feedback_sign, c.delay_frames
    (1, 1, 1)
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]
    plant: StateSpace | None
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of controller states.

        Returns
        -------
        int
            ``A.shape[0]``.

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None).n
        1
        """
        return self.A.shape[0]

    @property
    def feedback_sign(self) -> int:
        """``u = feedback_sign * controller output``.

        Returns
        -------
        int
            ``+1``.

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None).feedback_sign
        1
        """
        return FEEDBACK_SIGN

    @property
    def delay_frames(self) -> int:
        """Frames between the last measurement used and the command's application.

        Returns
        -------
        int
            ``1``.

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None).delay_frames
        1
        """
        return DELAY_FRAMES

    @property
    def n_measurements(self) -> int:
        """Number of measurements read (pixel offsets).

        Returns
        -------
        int
            ``B.shape[1]``.

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None).n_measurements
        1
        """
        return self.B.shape[1]

    def initial_state(self) -> np.ndarray:
        """The controller state at rest (zero).

        Returns
        -------
        ndarray, shape (n,)
            Zeros.

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None).initial_state().tolist()
        [0.0]
        """
        return np.zeros(self.n)

    def command(self, xc: np.ndarray) -> np.ndarray:
        """The flap command of the frame before ``feedback_sign``: ``C xc``.

        Parameters
        ----------
        xc : ndarray, shape (n,)
            Controller state.

        Returns
        -------
        ndarray
            The command (``D = 0``: the frame's own pixels are not used).

        Examples
        --------
        >>> Controller(np.zeros((1, 1)), np.ones((1, 1)), 2 * np.ones((1, 1)),
        ...            np.zeros((1, 1)), 0.01, ("y",), ("u",), None).command(np.ones(1)).tolist()
        [2.0]
        """
        return self.C @ xc

    def predicted_measurement(self, xc: np.ndarray) -> np.ndarray:
        """The measurement the controller expects in the frame it is about to read.

        The controller state is the Kalman predictor's ``x[k|k-1]``, so ``H xc_k`` (``H``
        the pixel rows of the reduced plant) is the prediction of frame ``k``'s pixel
        offsets; a measurement replaced by it carries no innovation, i.e. a lost marker
        is skipped (the gain columns of the markers seen are used, not re-optimised).

        Parameters
        ----------
        xc : ndarray, shape (n,)
            Controller state.

        Returns
        -------
        ndarray, shape (p,)
            Predicted measurement (pixel offsets).

        Raises
        ------
        WingromError
            If the controller does not carry the plant it was designed for.

        Examples
        --------
        >>> g = StateSpace([[0.5, 1.0], [0.0, -1.0]], [[0.0, 0.1], [1.0, 0.0]], [[1.0, 0.0]])
        >>> k = lqg(g, 0.01)
        >>> k.predicted_measurement(np.array([2.0, 3.0])).tolist()
        [2.0]
        """
        if self.plant is None:
            raise WingromError("ctrl: carries no design plant, so it cannot predict the pixels")
        return self.plant.C[: self.B.shape[1]] @ xc

    def step(self, xc: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Next controller state from this frame's measurement; NaN entries are missing.

        With every entry present this is ``A xc + B y``. With some missing (a lost or
        gated marker) the predictor's gain is re-solved for the rows present (steady
        state of the Riccati equation with those rows of ``H`` and of the noise, cached
        per pattern): ``xc+ = (Ad - Bu K) xc + L_S (y_S - H_S xc)``; none present gives
        the pure prediction. Zeroing the missing rows' innovations instead keeps gains
        tuned for all markers, and without the tip markers that estimator can diverge
        on an unstable plant.

        Parameters
        ----------
        xc : ndarray, shape (n,)
            Controller state.
        y : ndarray, shape (p,)
            Measurement (pixel offsets), NaN where missing.

        Returns
        -------
        ndarray, shape (n,)
            The next state.

        Raises
        ------
        WingromError
            If entries are missing and the controller carries no design noise model.

        Examples
        --------
        >>> g = StateSpace([[0.5, 1.0], [0.0, -1.0]], [[0.0, 0.1], [1.0, 0.0]],
        ...                [[1.0, 0.0], [0.0, 1.0]])
        >>> k = lqg(g, 0.01)
        >>> x1 = k.step(np.zeros(2), np.array([1.0, np.nan]))
        >>> bool(np.allclose(k.step(np.zeros(2), np.array([1.0, 0.0])), k.B[:, 0]))
        True
        """
        y = np.asarray(y, float)
        seen = np.isfinite(y)
        if seen.all():
            return self.A @ xc + self.B @ y
        if self.plant is None or "process_cov" not in self.meta:
            raise WingromError("ctrl: carries no design noise model to handle missing pixels")
        H = self.plant.C[: self.B.shape[1]]
        F = self.A + self.B @ H  # Ad - Bu K
        if not seen.any():
            return F @ xc
        key = seen.tobytes()
        gains = self.meta.setdefault("subset_gains", {})
        if key not in gains:
            Ad = discretize(self.plant, self.dt)[0]
            Hs, Rs = H[seen], self.meta["noise_cov"][np.ix_(seen, seen)]
            P = sla.solve_discrete_are(Ad.T, Hs.T, self.meta["process_cov"], Rs)
            gains[key] = Ad @ P @ Hs.T @ np.linalg.inv(Hs @ P @ Hs.T + Rs)
        return F @ xc + gains[key] @ (y[seen] - H[seen] @ xc)

    def arrays(self) -> dict[str, Any]:
        """``A, B, C, D, dt`` and the signal names, as saved to ``controller.npz``.

        Returns
        -------
        dict
            Numpy arrays only (names as string arrays).

        Examples
        --------
        >>> c = Controller(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
        ...                0.01, ("y",), ("u",), None)
        >>> sorted(c.arrays())
        ['A', 'B', 'C', 'D', 'delay_frames', 'dt', 'feedback_sign', 'input_names', 'output_names']
        """
        return dict(
            A=self.A,
            B=self.B,
            C=self.C,
            D=self.D,
            dt=np.array(self.dt),
            feedback_sign=np.array(FEEDBACK_SIGN),
            delay_frames=np.array(DELAY_FRAMES),
            input_names=np.array(self.input_names),
            output_names=np.array(self.output_names),
        )


def _stabilizable(A: np.ndarray, B: np.ndarray, what: str, tol: float = 1e-8) -> None:
    """Eigenvector (PBH) test on the modes with ``|z| >= 1``: ``|w^H B| > tol |w| |B|``.

    The left eigenvector's projection is used rather than the smallest singular value of
    ``[A - z I, B]``, which the stiff entries of a structural model swamp.
    """
    ev, W = np.linalg.eig(A.T)
    nb = np.linalg.norm(B)
    for z, w in zip(ev, W.T, strict=True):
        if abs(z) < 1 - 1e-12:
            continue
        if np.linalg.norm(w.conj() @ B) <= tol * np.linalg.norm(w) * nb:
            raise EstimationError(
                f"{what}: the plant is not stabilisable/detectable here (mode z = {z:.4g}, "
                f"|z| = {abs(z):.4g}, is uncontrollable or unobservable to {tol:g}); choose "
                "another airspeed or other flaps/markers"
            )


#: Largest weight ``lqg`` takes: the Riccati solvers' balancing overflows beyond.
MAX_WEIGHT = 1e100


def _weight(x: Any, name: str, *, zero: bool = False) -> float:
    """A finite weight ``> 0`` (or ``>= 0``) and at most :data:`MAX_WEIGHT`."""
    v = positive_float(x, name, allow_zero=zero)
    if v > MAX_WEIGHT:
        raise WingromError(f"{name}: {v:g} is beyond {MAX_WEIGHT:g}; rescale the weights")
    return v


def lqg(
    plant: StateSpace,
    dt: float,
    *,
    n_commands: int = 1,
    state_weight: float = 1.0,
    effort_weight: float = 1.0,
    disturbance_cov: Any = 1.0,
    noise_px: float = 0.1,
    max_order: int | None = None,
    recovery: float = 0.0,
    n_measured: int | None = None,
    performance_weight: float = 0.0,
) -> Controller:
    """Discrete LQG from a reduced plant with flap commands first, disturbances after.

    Parameters
    ----------
    plant : StateSpace
        Continuous reduced model: inputs ``[commands..., disturbances...]``, outputs the
        pixel measurements (which are also the LQR's regulated outputs).
    dt : float
        Frame period (s).
    n_commands : int
        Number of leading inputs that are flap commands.
    state_weight : float
        LQR weight on the pixel outputs: ``J = sum(state_weight |y|^2 + effort_weight |u|^2)``.
    effort_weight : float
        LQR weight on the flap command (rad^2).
    disturbance_cov : float or array
        Covariance of the white, held disturbance inputs (Kalman process noise).
    noise_px : float
        Pixel-noise standard deviation (Kalman measurement noise).
    max_order : int, optional
        Refuse plants with more states (the order of the full model the ROM came from).
    recovery : float
        Loop-transfer recovery at the flap input (Doyle and Stein 1979): fictitious
        process noise ``recovery * Bu Bu^T`` (rad^2 per frame) added to the Kalman
        design, which moves the LQG margins at the plant input towards the LQR ones.
    n_measured : int, optional
        The first ``n_measured`` outputs are the measurements (default: all); the
        others are regulated only, e.g. the root bending moment for gust alleviation.
    performance_weight : float
        LQR weight on the outputs after the measured ones.

    Returns
    -------
    Controller
        Inputs the pixels, outputs the commands; ``u = +1 * output``, one frame delay.

    Raises
    ------
    OrderError
        If the plant has no states, or more than ``max_order``.
    WingromError
        For a weight or ``noise_px`` that is not a finite number > 0 (``state_weight``,
        ``recovery`` and ``performance_weight`` may be 0); the message names it.
    EstimationError
        If the sampled plant is not stabilisable or not detectable.

    References
    ----------
    Anderson and Moore (1990), Ch. 8; the paper's Fig. 1 (camera, model, controller).

    Examples
    --------
    >>> g = StateSpace([[0.5, 1.0], [0.0, -1.0]], [[0.0, 0.1], [1.0, 0.0]], [[1.0, 0.0]])
    >>> k = lqg(g, 0.01)
    >>> k.n, k.input_names, k.output_names
    (2, ('y0',), ('u0',))
    """
    dt = positive_float(dt, "dt")
    if plant.n == 0:
        raise OrderError("plant: has no states; a static plant needs no observer-based controller")
    state_weight = _weight(state_weight, "state_weight", zero=True)  # 0: regulate z only
    effort_weight = _weight(effort_weight, "effort_weight")
    recovery = _weight(recovery, "recovery", zero=True)
    performance_weight = _weight(performance_weight, "performance_weight", zero=True)
    noise_px = _weight(noise_px, "noise_px")
    if max_order is not None and plant.n > max_order:
        raise OrderError(
            f"plant: the controller's order {plant.n} exceeds the plant's {max_order}; "
            "reduce to a lower order"
        )
    m = plant.ninputs
    if not 1 <= n_commands <= m:
        raise OrderError(f"n_commands: must lie in 1..{m}, got {n_commands}")
    nd = m - n_commands
    cov = np.full(nd, float(disturbance_cov)) if np.ndim(disturbance_cov) == 0 else disturbance_cov
    Ad, Bd = discretize(plant, dt)
    Bu = Bd[:, :n_commands]
    p = plant.noutputs if n_measured is None else int(n_measured)
    if not 1 <= p <= plant.noutputs:
        raise OrderError(f"n_measured: must lie in 1..{plant.noutputs}, got {n_measured}")
    H, Cz = plant.C[:p], plant.C[p:]
    _stabilizable(Ad, Bu, "V")
    _stabilizable(Ad.T, H.T, "V")
    # LQR on the sampled plant (outputs weighted at the samples)
    Qx = state_weight * H.T @ H + performance_weight * Cz.T @ Cz
    Ru = effort_weight * np.eye(n_commands)
    for name, M in (("state_weight", Qx), ("effort_weight", Ru)):
        if not np.all(np.isfinite(M)):
            raise WingromError(f"{name}: overflows the LQR weights; choose a smaller value")
    X = sla.solve_discrete_are(Ad, Bu, Qx, Ru)
    K = np.linalg.solve(Ru + Bu.T @ X @ Bu, Bu.T @ X @ Ad)
    # Kalman predictor: process noise of the held disturbances (estimation machinery)
    dist = plant.select(inputs=list(plant.input_names[n_commands:])) if nd else None
    if dist is not None:
        dm = discrete_model(dist, dt, H, np.full(p, noise_px**2), input_cov=np.asarray(cov))
        Qw, Rv = dm.Q, dm.R
    else:
        Qw, Rv = 1e-8 * np.eye(plant.n), noise_px**2 * np.eye(p)
    Qw = Qw + float(recovery) * Bu @ Bu.T
    if not np.all(np.isfinite(Qw)):
        raise WingromError(
            "recovery: overflows the Kalman noise covariance; choose a smaller value"
        )
    Qw = Qw + 1e-12 * np.trace(Qw) / plant.n * np.eye(plant.n)  # detectability of weak modes
    P = sla.solve_discrete_are(Ad.T, H.T, Qw, Rv)
    S = H @ P @ H.T + Rv
    L = Ad @ P @ H.T @ np.linalg.inv(S)
    Ac = Ad - Bu @ K - L @ H
    return Controller(
        Ac,
        L,
        -K,
        np.zeros((n_commands, p)),
        dt,
        tuple(plant.output_names[:p]),
        tuple(plant.input_names[:n_commands]),
        plant,
        dict(
            state_weight=state_weight,
            effort_weight=effort_weight,
            noise_px=noise_px,
            V=plant.meta.get("V"),
            innovation_cov=S,
            prediction_cov=P,
            process_cov=Qw,
            noise_cov=Rv,
        ),
    )


def lead(ctrl: Controller, gain: float, zero: float, pole: float) -> Controller:
    """The controller followed by ``F(z) = gain (z - zero) / (z - pole)`` on its command.

    A first-order discrete lead (``zero > pole``: the zero nearer ``z = 1``) adds phase at
    the loop's gain crossover, which the LQG/LTR weights alone did not reach on the wing
    above flutter, without changing the LQG's estimator. Realised with one more state
    ``xf``::

        xc+ = A xc + B y,   xf+ = pole xf + C xc,   u = gain (C xc + (pole - zero) xf),

    so ``D = 0`` stays (the command of frame ``k`` still uses frames ``<= k - 1``).
    ``gain = 1, zero = pole = 0`` is the identity (``F = z / z``); designs of one
    schedule share this state layout, so their realisations interpolate.

    Parameters
    ----------
    ctrl : Controller
        A single-command controller with ``D = 0``.
    gain : float
        ``F``'s gain (> 0).
    zero, pole : float
        Real zero and pole of ``F``, inside the unit circle.

    Returns
    -------
    Controller
        One state more; ``plant`` is ``None`` (its state is no longer the predictor of
        the design model), ``meta["lead"] = (gain, zero, pole)``.

    Raises
    ------
    WingromError
        For a controller with several commands or ``D != 0`` (``ctrl``), a gain that
        is not a finite number > 0 (``gain``), a zero or pole outside ``(-1, 1)``.

    Examples
    --------
    >>> k = Controller(np.array([[0.5]]), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1)),
    ...                0.01, ("y",), ("u",), None)
    >>> same = lead(k, 1.0, 0.0, 0.0)
    >>> same.n, same.C.tolist()
    (2, [[1.0, 0.0]])
    """
    if ctrl.C.shape[0] != 1 or np.any(ctrl.D):
        raise WingromError("ctrl: the lead filter takes one command and D = 0")
    gain = positive_float(gain, "gain")
    for name, v in (("zero", zero), ("pole", pole)):
        if not (isinstance(v, int | float) and -1.0 < float(v) < 1.0):
            raise WingromError(f"{name}: must lie inside the unit circle (-1, 1), got {v!r}")
    n, p = ctrl.A.shape[0], ctrl.B.shape[1]
    A = np.block([[ctrl.A, np.zeros((n, 1))], [ctrl.C, np.array([[float(pole)]])]])
    B = np.vstack([ctrl.B, np.zeros((1, p))])
    C = gain * np.hstack([ctrl.C, np.array([[float(pole) - float(zero)]])])
    meta = dict(ctrl.meta)
    meta["lead"] = (gain, float(zero), float(pole))
    return Controller(
        A, B, C, np.zeros((1, p)), ctrl.dt, ctrl.input_names, ctrl.output_names, None, meta
    )
