"""Closed-loop analysis on the FULL-order plant: eigenvalues, margins, gust responses.

The loop is the one of :mod:`~wingrom.suppression.design`: the plant is sampled by
zero-order hold at the frame period (exact for the held flap command), the camera
reads ``y_k = H x_k + v_k`` and the controller's command of frame ``k`` is applied
over ``[k dt, (k + 1) dt)``::

    x_{k+1}  = Ad x_k + Bu Cc xc_k + Bw w_k,    xc_{k+1} = Ac xc_k + Bc (H x_k + v_k).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import EstimationError
from ..lti.simulate import discretize
from ..lti.system import StateSpace
from .design import Controller
from .ekf import PerspectiveController

#: ``measure(k, x, v, y_pred) -> y`` of :func:`gust_response`.
Measure = Callable[[int, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def closed_loop(plant: StateSpace, ctrl: Controller) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(A_cl, B_w, B_v)`` of the sampled loop (disturbance and pixel-noise inputs).

    Parameters
    ----------
    plant : StateSpace
        FULL-order continuous plant, commands first then disturbances; pixels first.
    ctrl : Controller
        The controller (its inputs are the plant's first outputs).

    Returns
    -------
    A_cl : ndarray
        Closed-loop transition matrix, states ``[x, xc]``.
    B_w : ndarray
        Disturbance input (held over the frame).
    B_v : ndarray
        Pixel-noise input.

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0, 1.0]], [[1.0]])
    >>> k = Controller(np.zeros((1, 1)), np.ones((1, 1)), -np.ones((1, 1)), np.zeros((1, 1)),
    ...                0.1, ("y0",), ("u0",), None)
    >>> closed_loop(g, k)[0].shape
    (2, 2)
    """
    nu, p = ctrl.C.shape[0], ctrl.B.shape[1]
    Ad, Bd = discretize(plant, ctrl.dt)
    Bu, Bw = Bd[:, :nu], Bd[:, nu:]
    H = plant.C[:p]
    n = Ad.shape[0]
    Acl = np.block([[Ad, ctrl.feedback_sign * Bu @ ctrl.C], [ctrl.B @ H, ctrl.A]])
    Bwc = np.vstack([Bw, ctrl.B @ plant.D[:p, nu:]])
    Bv = np.vstack([np.zeros((n, p)), ctrl.B])
    return Acl, Bwc, Bv


def spectral_radius(plant: StateSpace, ctrl: Controller) -> float:
    """Largest ``|z|`` of the sampled closed loop (stable iff ``< 1``).

    Parameters
    ----------
    plant : StateSpace
        FULL-order plant.
    ctrl : Controller
        The controller.

    Returns
    -------
    float
        The spectral radius.

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0, 1.0]], [[1.0]])
    >>> k = Controller(np.zeros((1, 1)), np.ones((1, 1)), -np.ones((1, 1)), np.zeros((1, 1)),
    ...                0.1, ("y0",), ("u0",), None)
    >>> bool(spectral_radius(g, k) < 1)
    True
    """
    return float(np.max(np.abs(np.linalg.eigvals(closed_loop(plant, ctrl)[0]))))


def instability_speed(
    radius: Callable[[float], float], speeds: Sequence[float], tol: float = 1e-3
) -> float | None:
    """First airspeed of ``speeds`` (refined by bisection) where ``radius(V) >= 1``.

    Parameters
    ----------
    radius : callable
        ``V -> spectral radius`` (or ``max Re`` + 1 for a continuous loop).
    speeds : sequence of float
        Increasing airspeeds to scan.
    tol : float
        Relative bisection tolerance.

    Returns
    -------
    float or None
        The speed, or ``None`` if stable over the whole scan.

    Examples
    --------
    >>> round(instability_speed(lambda V: V / 10, [5.0, 8.0, 12.0]), 2)
    10.0
    """
    prev = None
    for V in speeds:
        if radius(V) >= 1:
            if prev is None:
                return float(V)
            lo, hi = prev, V
            while hi - lo > tol * hi:
                mid = 0.5 * (lo + hi)
                lo, hi = (lo, mid) if radius(mid) >= 1 else (mid, hi)
            return float(hi)
        prev = V
    return None


@dataclass(frozen=True)
class Margins:
    """Stability margins at the flap input (loop broken at the command).

    Attributes
    ----------
    gain_db : float
        Classical gain margin (dB) at the phase crossovers nearest 0 dB (``inf`` if none).
    phase_deg : float
        Classical phase margin (deg) at the gain crossovers.
    disk : float
        ``min |1 + L(e^{j w dt})|``: guarantees gains in ``[1/(1+s), 1/(1-s)]`` and
        phase ``2 arcsin(s/2)`` whatever the open loop's stability.
    w : ndarray
        Frequencies (rad/s) of the loop response.
    L : ndarray
        ``L(e^{j w dt})`` (complex).

    Examples
    --------
    >>> Margins(6.0, 45.0, 0.5).disk
    0.5
    """

    gain_db: float
    phase_deg: float
    disk: float
    w: np.ndarray | None = None
    L: np.ndarray | None = None


def margins(plant: StateSpace, ctrl: Controller, n_freq: int = 4000) -> Margins:
    """Gain, phase and disk-type margins of ``L = -K P`` at the flap input.

    Parameters
    ----------
    plant : StateSpace
        FULL-order plant.
    ctrl : Controller
        The controller (single flap command).
    n_freq : int
        Frequencies up to Nyquist, log-spaced.

    Returns
    -------
    Margins
        The margins.

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0, 1.0]], [[1.0]])
    >>> k = Controller(np.zeros((1, 1)), np.ones((1, 1)), -np.ones((1, 1)), np.zeros((1, 1)),
    ...                0.1, ("y0",), ("u0",), None)
    >>> bool(margins(g, k).disk > 0)
    True
    """
    dt, nu, p = ctrl.dt, ctrl.C.shape[0], ctrl.B.shape[1]
    Ad, Bd = discretize(plant, dt)
    Bu, H = Bd[:, :nu], plant.C[:p]
    w = np.logspace(-1, np.log10(np.pi / dt * 0.999), n_freq)
    z = np.exp(1j * w * dt)
    P = discrete_frequency_response(Ad, Bu, H, z)  # (N, p, nu)
    K = discrete_frequency_response(ctrl.A, ctrl.B, ctrl.C, z)  # (N, nu, p)
    Lw = -(ctrl.feedback_sign * np.einsum("kij,kjl->kil", K, P))[:, 0, 0]
    mag, ph = np.abs(Lw), np.unwrap(np.angle(Lw))
    disk = float(np.min(np.abs(1 + Lw)))
    cross = [i for i in np.nonzero(np.diff(np.sign(np.sin(ph))))[0] if np.cos(ph[i]) < 0]
    gm = min((abs(20 * np.log10(mag[i])) for i in cross), default=np.inf)  # -180 deg
    pm = np.inf
    for i in np.nonzero(np.diff(np.sign(mag - 1)))[0]:
        d = np.degrees(np.angle(-Lw[i]))
        pm = min(pm, abs(d))
    return Margins(float(gm), float(pm), disk, w, Lw)


def discrete_frequency_response(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, z: np.ndarray
) -> np.ndarray:
    """``C (z I - A)^{-1} B`` of a discrete system at each point ``z``.

    Through the eigenvectors of ``A`` when they are well conditioned (condition number
    below 1e8: O(n) per point), else one dense solve per point.

    Parameters
    ----------
    A, B, C : ndarray
        The discrete realisation, shapes ``(n, n)``, ``(n, m)``, ``(p, n)``.
    z : ndarray, shape (N,)
        Points of the complex plane (``exp(j w dt)`` on the unit circle).

    Returns
    -------
    ndarray, shape (N, p, m)
        The transfer matrix at each point.

    Examples
    --------
    A one-frame delay ``x+ = u, y = x`` is ``1 / z``:

    >>> G = discrete_frequency_response(np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)),
    ...                                 np.array([1j, 2.0]))
    >>> np.round(G[:, 0, 0], 12).tolist()
    [-1j, (0.5+0j)]
    """
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        CV, VB = C @ V, np.linalg.solve(V, B)
        return np.einsum("pi,ki,im->kpm", CV, 1.0 / (z[:, None] - lam[None, :]), VB)
    n = A.shape[0]
    return np.array([C @ np.linalg.solve(zi * np.eye(n) - A, B) for zi in z])


def gust_response(
    plant: StateSpace,
    ctrl: Controller | PerspectiveController | None,
    gust: np.ndarray,
    outputs: Sequence[str],
    *,
    noise_px: float = 0.1,
    seed: int = 0,
    measure: Measure | None = None,
) -> dict[str, np.ndarray]:
    """Time response of named plant outputs to a sampled gust, closed or open loop.

    Frame ``k``: the command ``u_k`` from the controller state (frames up to ``k - 1``),
    the outputs, the measurement ``y_k`` (ideal pixels plus Gaussian noise, or
    ``measure``), the controller update with ``y_k``, the plant's step over the frame.

    Parameters
    ----------
    plant : StateSpace
        FULL-order plant (one disturbance input after the commands).
    ctrl : Controller or PerspectiveController or None
        The controller; ``None`` runs the open loop (flap held at zero).
    gust : ndarray, shape (N,)
        Gust velocity per frame (m/s).
    outputs : sequence of str
        Plant output names to return.
    noise_px : float
        Pixel-noise standard deviation fed to the controller.
    seed : int
        Seed of the pixel noise.
    measure : callable, optional
        ``measure(k, x, v, y_pred) -> y``: the controller's measurement of frame ``k``
        from the plant state ``x``, its input ``v = [u_k; w_k]`` and the controller's
        prediction ``y_pred``
        (:meth:`~wingrom.suppression.Controller.predicted_measurement`; e.g. pixels
        tracked in a rendered frame); NaN entries (lost markers) are missing
        (:meth:`~wingrom.suppression.Controller.step`). Default: the plant's pixel
        outputs plus ``noise_px`` Gaussian noise.

    Returns
    -------
    dict
        ``name -> (N,)`` array, plus ``"command"`` (the flap command).

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0, 1.0]], [[1.0]])
    >>> r = gust_response(g, None, np.ones(5), ["y0"])
    >>> r["y0"].shape
    (5,)
    """
    nu = 1 if ctrl is None else ctrl.command(ctrl.initial_state()).size
    Ad, Bd = discretize(plant, plant_dt(ctrl, plant))
    idx = [plant.output_names.index(o) for o in outputs]
    N, n = gust.size, plant.n
    Bu, Bw = Bd[:, :nu], Bd[:, nu:]
    x = np.zeros(n)
    xc = None if ctrl is None else ctrl.initial_state()
    rng = np.random.default_rng(seed)
    p = 0 if ctrl is None else ctrl.n_measurements
    out = np.empty((N, len(idx)))
    cmd = np.zeros(N)
    C, Dw = plant.C[idx], plant.D[idx, nu:]
    Du = plant.D[idx, :nu]
    for k in range(N):
        u = np.zeros(nu) if ctrl is None else ctrl.feedback_sign * ctrl.command(xc)
        cmd[k] = u[0]
        out[k] = C @ x + Dw @ gust[k : k + 1] + Du @ u
        if ctrl is not None and measure is None:
            y = plant.C[:p] @ x + plant.D[:p, nu:] @ gust[k : k + 1]
            xc = ctrl.step(xc, y + noise_px * rng.standard_normal(p))
        elif ctrl is not None:
            y_pred = ctrl.predicted_measurement(xc)
            y = np.asarray(measure(k, x, np.concatenate([u, gust[k : k + 1]]), y_pred), float)
            xc = ctrl.step(xc, y)
        x = Ad @ x + Bu @ u + Bw @ gust[k : k + 1]
    res = {o: out[:, j] for j, o in enumerate(outputs)}
    res["command"] = cmd
    return res


def effort_floor(
    plant: StateSpace, gust: np.ndarray, dt: float, outputs: Sequence[str]
) -> dict[str, float]:
    """The least peak of command-path outputs that any causal stabilising controller needs.

    Sampled plant ``x[k+1] = Ad x[k] + Bu u[k] + Bw w[k]`` (ZOH at ``dt``, the gust
    ``w`` held over each frame), at rest until the gust arrives in frame ``k0``, so a
    causal controller's command is zero before ``k0``. Each eigenvalue ``lam`` of
    ``Ad`` with ``|lam| > 1``, left eigenvector ``y``, gives the mode ``xi = y^H x`` with
    ``xi[k+1] = lam xi[k] + b_u u[k] + b_w w[k]``; it returns to rest only if
    ``b_u U(lam) = -b_w W(lam)`` (``U(lam) = sum_{k >= k0} u[k] lam^-(k - k0)``). An
    output ``z = G_zu u`` that depends on the command alone (the actuator's deflection
    and rate) then has ``Z(lam) = G_zu(lam) U(lam)``, and ``|Z(lam)| <= max_k |z[k]|
    |lam| / (|lam| - 1)`` bounds its peak from below::

        max_k |z[k]| >= (|lam| - 1) / |lam| |G_zu(lam) b_w W(lam) / b_u|

    whatever the controller (linear or not, with any delay or none), as long as it
    does not act before the gust: a floor set by the plant and the gust alone. With
    several unstable modes the largest floor is returned. It is not attained in general
    (it would need the gust known at its onset, and the command's phase matched to the
    mode for all time); a controller within a small factor of it is near what the flap
    can do.

    Parameters
    ----------
    plant : StateSpace
        Continuous plant, inputs ``[command, gust]`` (one command, then one gust).
    gust : ndarray, shape (N,)
        Gust per frame (held over the frame, as :func:`gust_response` holds it).
    dt : float
        Frame period (s).
    outputs : sequence of str
        Plant outputs driven by the command alone (e.g. ``"flap_deflection"``,
        ``"flap_rate"``).

    Returns
    -------
    dict
        ``name -> floor`` (same units as the output); 0 for a stable plant.

    Raises
    ------
    EstimationError
        ``outputs`` naming an output that sees the unstable mode or the gust (the floor
        holds for command-path outputs only), or ``plant`` whose unstable mode the
        command cannot move.

    Examples
    --------
    The unstable plant ``x' = x + u + w`` with ``u`` seen through a fast lag, under a
    gust that stays on: in the end any stabilising ``u`` must cancel it (``u = -1``),
    and the floor lies just below that:

    >>> g = StateSpace([[1.0, 0.0], [0.0, -50.0]], [[1.0, 1.0], [50.0, 0.0]],
    ...                [[1.0, 0.0], [0.0, 1.0]], output_names=["x", "u_lag"])
    >>> round(effort_floor(g, np.ones(2000), 0.01, ["u_lag"])["u_lag"], 3)
    0.975
    """
    return effort_floors(plant, [gust], dt, outputs)[0]


def effort_floors(
    plant: StateSpace, gusts: Sequence[np.ndarray], dt: float, outputs: Sequence[str]
) -> list[dict[str, float]]:
    """:func:`effort_floor` for several gusts on one plant, its eigenvectors found once.

    Parameters
    ----------
    plant : StateSpace
        Continuous plant, inputs ``[command, gust]``.
    gusts : sequence of ndarray
        Gust records, one per frame each (lengths may differ).
    dt : float
        Frame period (s).
    outputs : sequence of str
        Command-path plant outputs.

    Returns
    -------
    list of dict
        One ``name -> floor`` per gust, in order.

    Raises
    ------
    EstimationError
        As :func:`effort_floor`.

    Examples
    --------
    >>> g = StateSpace([[1.0, 0.0], [0.0, -50.0]], [[1.0, 1.0], [50.0, 0.0]],
    ...                [[1.0, 0.0], [0.0, 1.0]], output_names=["x", "u_lag"])
    >>> [round(f["u_lag"], 3) for f in effort_floors(g, [np.ones(2000), 2 * np.ones(2000)],
    ...                                              0.01, ["u_lag"])]
    [0.975, 1.95]
    """
    nu = 1
    if plant.B.shape[1] != 2:
        raise EstimationError(
            f"plant: the floor needs inputs [command, gust], got {plant.B.shape[1]} inputs"
        )
    Ad, Bd = discretize(plant, dt)
    idx = []
    for o in outputs:
        if o not in plant.output_names:
            raise EstimationError(f"outputs: {o!r} is not an output of the plant")
        idx.append(plant.output_names.index(o))
    C, Du, Dw = plant.C[idx], plant.D[idx, :nu], plant.D[idx, nu:]
    if np.any(Dw != 0):
        raise EstimationError("outputs: an output with a gust feed-through is not command-path")
    lam, Yl, Vr = sla.eig(Ad, left=True, right=True)
    # per unstable mode: lam, |G_zu(lam) b_w / b_u| (the gust enters only through W(lam))
    modes = []
    for j in np.flatnonzero((np.abs(lam) > 1.0) & (lam.imag >= 0)):
        l, y, v = lam[j], Yl[:, j].conj(), Vr[:, j]
        bu, bw = y @ Bd[:, 0], y @ Bd[:, 1]
        if abs(bu) <= 1e-12 * np.linalg.norm(y) * np.linalg.norm(Bd[:, 0]):
            raise EstimationError(
                f"plant: the command cannot move the unstable mode at |z| = {abs(l):.6g}"
            )
        if np.any(np.abs(C @ v) > 1e-8 * np.linalg.norm(C, axis=1) * np.linalg.norm(v)):
            raise EstimationError(
                "outputs: an output sees the unstable mode, so it is not command-path"
            )
        # G_zu(lam) on the complement of the mode (C v = 0 makes it well defined)
        rhs = Bd[:, 0] - v * (y @ Bd[:, 0]) / (y @ v)
        X = np.linalg.lstsq(l * np.eye(Ad.shape[0]) - Ad, rhs, rcond=None)[0]
        G = C @ X + Du[:, 0]
        modes.append((l, (abs(l) - 1) / abs(l) * np.abs(G * bw / bu)))
    result = []
    for gust in gusts:
        w = np.asarray(gust, float).ravel()
        floors = np.zeros(len(idx))
        on = np.flatnonzero(w)
        if on.size:
            w = w[on[0] :]  # the controller is at rest until the gust arrives
            k = np.arange(w.size, dtype=float)
            for l, scale in modes:
                floors = np.maximum(floors, scale * abs(np.sum(w * l ** (-k))))
        result.append({o: float(f) for o, f in zip(outputs, floors, strict=True)})
    return result


def plant_dt(ctrl: Controller | PerspectiveController | None, plant: StateSpace) -> float:
    """The frame period: the controller's, or ``plant.meta["dt"]`` for the open loop.

    Parameters
    ----------
    ctrl : Controller or None
        The controller.
    plant : StateSpace
        The plant.

    Returns
    -------
    float
        Seconds.

    Examples
    --------
    >>> g = StateSpace([[-1.0]], [[1.0]], [[1.0]])
    >>> g.meta["dt"] = 0.002
    >>> plant_dt(None, g)
    0.002
    """
    return float(plant.meta.get("dt", 0.002)) if ctrl is None else ctrl.dt
