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

import math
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


@dataclass(frozen=True)
class OutputWeight:
    """An LQR weight on one plant output, taken through a first-order filter chain.

    ``order`` first-order sections of corner ``corner_hz``: the low-pass
    ``(w / (s + w))^order`` or, with ``highpass``, ``(s / (s + w))^order``
    (``w = 2 pi corner_hz``); ``corner_hz = 0`` weights the output itself.

    Attributes
    ----------
    output : str
        Name of the plant output weighted.
    weight : float
        LQR weight on the filtered output (its square is summed per frame).
    corner_hz : float
        Corner of each section (Hz); 0 for no filter.
    highpass : bool
        High-pass instead of low-pass sections.
    order : int
        Number of sections (>= 1).

    Examples
    --------
    >>> OutputWeight("root_bending", 1.3, corner_hz=0.3).highpass
    False
    """

    output: str
    weight: float
    corner_hz: float = 0.0
    highpass: bool = False
    order: int = 1


def _sections(order: Any, name: str) -> int:
    """The number of first-order filter sections, an integer >= 1, or raise naming ``name``."""
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise WingromError(f"{name}: the number of filter sections, >= 1, got {order!r}")
    return order


def _lowpass_chain(wc: float, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``k`` low-pass sections in series and the taps that make them a high-pass.

    ``l_1' = wc (v - l_1)``, ``l_i' = wc (l_{i-1} - l_i)``, so ``l_i = (wc / (s + wc))^i v``;
    returned as ``A_l`` (``k x k``) and ``b_l`` (``l' = A_l l + b_l v``), and the taps
    ``t_i = binom(k, i) (-1)^i`` with ``(s / (s + wc))^k v = (1 - wc / (s + wc))^k v = v +
    t @ l``.
    """
    A = np.zeros((k, k))
    for i in range(k):
        A[i, i] = -wc
        if i:
            A[i, i - 1] = wc
    b = np.zeros(k)
    if k:
        b[0] = wc
    taps = np.array([math.comb(k, i) * (-1) ** i for i in range(1, k + 1)], dtype=float)
    return A, b, taps


def frequency_weighted(plant: StateSpace, n_measured: int, weights: Any) -> StateSpace:
    """The plant with frequency-weighted regulated outputs, for :func:`lqg`.

    Each :class:`OutputWeight` appends its filter's states, driven by the plant output,
    and one output ``sqrt(weight)`` times the filtered signal. The result keeps the
    plant's inputs and its first ``n_measured`` outputs (the measurements) and puts the
    weighted outputs after them, so ``lqg(shaped, dt, state_weight=0,
    performance_weight=1, n_measured=n_measured)`` minimises ``sum_k (sum_i weight_i
    |F_i(z) y_i|^2 + effort_weight |u|^2)`` with the frequency weights ``F_i`` realised
    as states of the design model (frequency-shaped LQG): e.g. a low-passed root bending
    regulates the response to long gusts only, a high-passed flap deflection makes fast
    flap motion expensive and slow motion cheap. The filter states are known functions
    of the plant's, so the Kalman predictor of the shaped model estimates them too and
    the controller's state is still the predictor of its design model.

    Parameters
    ----------
    plant : StateSpace
        Continuous (reduced) plant, measurements first.
    n_measured : int
        Number of leading outputs that are measurements.
    weights : sequence of OutputWeight
        The weighted outputs (names of ``plant``'s outputs).

    Returns
    -------
    StateSpace
        States ``[plant states, filter states]``, the plant's inputs, outputs
        ``[measurements, weighted outputs]`` (named ``"<output>:weighted"``, numbered
        when one output is weighted twice).

    Raises
    ------
    WingromError
        For an unknown output name (``weights``), a weight that is not a finite
        number >= 0 or above :data:`MAX_WEIGHT` (``weight``), a corner that is not a
        finite number >= 0 (``corner_hz``), a high-pass without a corner, an order < 1
        (``order``) or an ``n_measured`` outside ``1..outputs``.

    References
    ----------
    Gupta, N. K. (1980) Frequency-shaped cost functionals: extension of
    linear-quadratic-Gaussian design methods. J. Guidance and Control 3(6), 529-535.
    Anderson and Moore (1990), Ch. 9 (frequency shaping).

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0]], [[1.0], [2.0]], output_names=["y", "z"])
    >>> s = frequency_weighted(g, 1, [OutputWeight("z", 4.0, corner_hz=1.0)])
    >>> s.n, s.output_names
    (2, ('y', 'z:weighted'))
    >>> float(s.dcgain()[1, 0])  # sqrt(4) x 2 x the low-pass's unit DC gain
    4.0
    """
    p = plant.noutputs
    if isinstance(n_measured, bool) or not isinstance(n_measured, int | np.integer):
        raise WingromError(f"n_measured: an integer in 1..{p}, got {n_measured!r}")
    if not 1 <= int(n_measured) <= p:
        raise WingromError(f"n_measured: must lie in 1..{p}, got {n_measured}")
    n_measured = int(n_measured)
    n, m = plant.n, plant.ninputs
    A_f, B_f, C_f, D_f, names, states = [], [], [], [], [], []
    nf = 0
    for i, w in enumerate(weights):
        if not isinstance(w, OutputWeight):
            raise WingromError(f"weights: entry {i} is not an OutputWeight, got {w!r}")
        if w.output not in plant.output_names:
            raise WingromError(
                f"weights: {w.output!r} is not an output of the plant; choose one of "
                f"{', '.join(plant.output_names[n_measured:]) or 'its outputs'}"
            )
        g = np.sqrt(_weight(w.weight, "weight", zero=True))
        wc = 2 * np.pi * positive_float(w.corner_hz, "corner_hz", allow_zero=True)
        order = _sections(w.order, "order")
        if w.highpass and wc == 0:
            raise WingromError("corner_hz: a high-pass needs a corner > 0 Hz")
        j = plant.output_names.index(w.output)
        c, d = plant.C[j], plant.D[j]
        k = 0 if wc == 0 else order
        # the sections filter y = c x + d u (_lowpass_chain)
        A_l, b_l, taps = _lowpass_chain(wc, k)
        a = np.zeros((k, n + nf + k))
        b = np.zeros((k, m))
        a[:, n + nf :] = A_l
        if k:
            a[0, :n] = b_l[0] * c
            b[0] = b_l[0] * d
        row = np.zeros(n + nf + k)
        if k and w.highpass:
            row[:n] = c
            row[n + nf :] = taps
            dr = d
        elif k:
            row[n + nf + k - 1] = 1.0
            dr = np.zeros(m)
        else:
            row[:n] = c
            dr = d
        A_f.append(a)
        B_f.append(b)
        C_f.append(g * row)
        D_f.append(g * dr)
        name = f"{w.output}:weighted"
        names.append(name if name not in names else f"{name}{i}")
        states += [f"{w.output}:filter{i}.{s}" for s in range(k)]
        nf += k
    A = np.zeros((n + nf, n + nf))
    A[:n, :n] = plant.A
    B = np.vstack([plant.B, np.zeros((nf, m))])
    r = n
    for a, b in zip(A_f, B_f, strict=True):
        A[r : r + a.shape[0], : a.shape[1]] = a
        B[r : r + a.shape[0]] = b
        r += a.shape[0]
    C = np.vstack(
        [np.hstack([plant.C[:n_measured], np.zeros((n_measured, nf))])]
        + [np.pad(row, (0, n + nf - row.size))[None, :] for row in C_f]
    )
    D = np.vstack([plant.D[:n_measured], *[d[None, :] for d in D_f]])
    shaped = StateSpace(
        A,
        B,
        C,
        D,
        state_names=[*plant.state_names, *states],
        input_names=plant.input_names,
        output_names=[*plant.output_names[:n_measured], *names],
    )
    shaped.meta.update(plant.meta)
    return shaped


def shaped_lqg(
    plant: StateSpace,
    dt: float,
    *,
    highpass_weight: float = 0.0,
    highpass_hz: float = 1.0,
    highpass_order: int = 1,
    state_weight: float = 1.0,
    effort_weight: float = 1.0,
    performance_weight: float = 0.0,
    n_measured: int | None = None,
    noise_px: float = 0.1,
    recovery: float = 0.0,
    disturbance_cov: Any = 1.0,
    max_order: int | None = None,
) -> Controller:
    """:func:`lqg` with the flap command also weighted through a high-pass.

    The LQR cost adds ``highpass_weight |F(z) u|^2`` to ``effort_weight |u|^2``,
    ``F = (s / (s + w))^highpass_order`` (``w = 2 pi highpass_hz``) sampled with the
    command held over the frame: a command slow against ``highpass_hz`` costs
    ``effort_weight``, a fast one ``effort_weight + highpass_weight``. With a large
    ``highpass_weight`` and a small ``effort_weight`` the controller moves the flap
    freely against slow disturbances and hardly against fast ones (frequency-shaped
    LQR). ``F``'s low-pass sections ``l_1' = w (u - l_1)``, ``l_i' = w (l_{i-1} - l_i)``
    are appended to the design model as states driven by the command, so the Kalman
    predictor and the controller's state are those of the augmented model (its
    :attr:`Controller.plant`) and ``F u = sum_i binom(k, i) (-1)^i l_i`` (``l_0 = u``)
    enters the cost with its cross term in ``u``. The predictor is :func:`lqg`'s for
    ``plant``; the sections follow the command exactly (no noise, no innovation gain).

    Parameters
    ----------
    plant : StateSpace
        Continuous reduced model, one flap command first, disturbances after.
    dt : float
        Frame period (s).
    highpass_weight : float
        LQR weight on the high-passed command (>= 0; 0 gives :func:`lqg`'s gains).
    highpass_hz : float
        Corner of each high-pass section (Hz, > 0).
    highpass_order : int
        Number of first-order sections (>= 1).
    state_weight, effort_weight, performance_weight, n_measured, noise_px, recovery, \
disturbance_cov, max_order
        As in :func:`lqg`.

    Returns
    -------
    Controller
        ``highpass_order`` states more than :func:`lqg`'s; ``plant`` the augmented
        design model; ``meta["highpass"] = (highpass_weight, highpass_hz,
        highpass_order)``.

    Raises
    ------
    WingromError
        For a weight that is not a finite number >= 0 (``highpass_weight``), a corner
        that is not > 0 (``highpass_hz``), an order < 1 (``highpass_order``), and
        everything :func:`lqg` refuses.
    OrderError
        For a plant whose first input is not its only command (``plant``).

    References
    ----------
    Gupta, N. K. (1980) Frequency-shaped cost functionals: extension of
    linear-quadratic-Gaussian design methods. J. Guidance and Control 3(6), 529-535.
    Anderson and Moore (1990), Ch. 9 (frequency shaping) and Ch. 8 (LQG).

    Examples
    --------
    >>> g = StateSpace([[0.5, 1.0], [0.0, -1.0]], [[0.0, 0.1], [1.0, 0.0]], [[1.0, 0.0]])
    >>> k = shaped_lqg(g, 0.01, highpass_weight=10.0, highpass_hz=2.0)
    >>> k.n, k.meta["highpass"], k.plant.state_names[-1]
    (3, (10.0, 2.0, 1), 'u0:highpass0')
    """
    q = _weight(highpass_weight, "highpass_weight", zero=True)
    wc = 2 * np.pi * positive_float(highpass_hz, "highpass_hz")
    k = _sections(highpass_order, "highpass_order")
    if plant.ninputs < 1:
        raise OrderError("plant: has no command input")
    n, m = plant.n, plant.ninputs
    A_l, b_l, taps = _lowpass_chain(wc, k)  # driven by the command
    A = np.zeros((n + k, n + k))
    A[:n, :n] = plant.A
    A[n:, n:] = A_l
    B = np.vstack([plant.B, np.zeros((k, m))])
    B[n:, 0] = b_l
    aug = StateSpace(
        A,
        B,
        np.hstack([plant.C, np.zeros((plant.noutputs, k))]),
        plant.D,
        state_names=[
            *plant.state_names,
            *(f"{plant.input_names[0]}:highpass{s}" for s in range(k)),
        ],
        input_names=plant.input_names,
        output_names=plant.output_names,
    )
    aug.meta.update(plant.meta)
    base = lqg(
        plant,
        dt,
        state_weight=state_weight,
        effort_weight=effort_weight,
        performance_weight=performance_weight,
        n_measured=n_measured,
        noise_px=noise_px,
        recovery=recovery,
        disturbance_cov=disturbance_cov,
        max_order=max_order,
    )
    p = base.B.shape[1]
    Ad, Bd = discretize(aug, base.dt)
    Bu = Bd[:, :1]
    H, Cz = aug.C[:p], aug.C[p:]
    Qx = base.meta["state_weight"] * H.T @ H + float(performance_weight) * Cz.T @ Cz
    e = np.zeros(n + k)  # F u = u + e @ [x, l]
    e[n:] = taps
    Q = Qx + q * np.outer(e, e)
    S = q * e[:, None]
    R = np.array([[base.meta["effort_weight"] + q]])
    X = sla.solve_discrete_are(Ad, Bu, Q, R, s=S)
    K = np.linalg.solve(R + Bu.T @ X @ Bu, Bu.T @ X @ Ad + S.T)
    # the sections follow the command exactly: no noise, no innovation gain, zero
    # covariance (they do not act on the plant, so the pixels do not see them)
    L = np.vstack([base.B, np.zeros((k, p))])
    meta = dict(base.meta)
    for key in ("prediction_cov", "process_cov"):
        meta[key] = sla.block_diag(base.meta[key], np.zeros((k, k)))
    meta["highpass"] = (q, float(highpass_hz), k)
    return Controller(
        Ad - Bu @ K - L @ H,
        L,
        -K,
        np.zeros((1, p)),
        base.dt,
        base.input_names,
        base.output_names,
        aug,
        meta,
    )
