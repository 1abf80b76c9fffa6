"""The filmed wing shared by the camera experiments: its camera model, filter model and records.

:func:`setup` builds the camera model of the configured wing at one airspeed (pixels of
its leading- and trailing-edge markers, then the tip heave), :func:`filter_model` the
discrete model a Kalman filter runs on, and :func:`record` one simulated run (forces,
true tip heave, camera frames). The estimation, tracking and suppression experiments
(:mod:`wingrom.experiments`) build on them.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import estimation as est
from ..aero import build_wing, gust
from ..errors import MethodError
from ..lti.simulate import simulate
from ..lti.system import StateSpace
from .config import StudyConfig


@dataclass
class CameraSetup:
    """The camera model of the wing at one airspeed, with what the filters need.

    Attributes
    ----------
    cam_sys : StateSpace
        Camera model: outputs ``u_1, v_1, ...`` (pixels), then ``tip_heave``.
    z0 : ndarray
        Pixels of the undeformed markers.
    base : ndarray, shape (n_markers, 3)
        Undeformed marker positions (m).
    marker_outputs : list of str
        Displacement outputs of the markers in ``truth``.
    camera : Camera
        The camera.
    sigma_u : ndarray
        Standard deviations of the force and moment inputs.
    truth : StateSpace
        Marker displacements and tip heave (the simulated truth).

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> cfg = StudyConfig(n_sections=2, camera_rate_hz=200.0, est_band_hz=(0.0, 100.0),
    ...                   est_duration=2.0, est_order=8, speeds=(30.0, 40.0, 50.0))
    >>> s = setup(cfg, 20.0)
    >>> s.cam_sys.n, s.cam_sys.output_names[-1], s.z0.shape
    (28, 'tip_heave', (8,))
    """

    cam_sys: StateSpace  #: outputs: pixels u_1, v_1, ..., then tip_heave
    z0: np.ndarray
    base: np.ndarray
    marker_outputs: list[str]
    camera: est.Camera
    sigma_u: np.ndarray
    truth: StateSpace  #: marker displacements + tip heave


#: The name of :class:`CameraSetup` in v0.2.0.
Setup = CameraSetup


def setup(cfg: StudyConfig, V: float, damping: str = "modal") -> CameraSetup:
    """The camera model of the configured wing at airspeed ``V``.

    Parameters
    ----------
    cfg : StudyConfig
        The settings (wing, density, damping ratio, camera rate, force intensities).
    V : float
        Airspeed (m/s).
    damping : {"modal", "asjes"}
        Structural damping model.

    Returns
    -------
    CameraSetup
        Camera model, marker positions, camera and input intensities.

    Raises
    ------
    WingromError
        For an invalid setting (e.g. an unknown wing).

    References
    ----------
    The paper's Sec. II.A (markers on the wing sections, filmed by one camera).

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> cfg = StudyConfig(n_sections=2, camera_rate_hz=200.0, est_band_hz=(0.0, 100.0),
    ...                   est_duration=2.0, est_order=8, speeds=(30.0, 40.0, 50.0))
    >>> setup(cfg, 20.0).camera.rate
    200.0
    """
    wing = build_wing(cfg.wing.wing, cfg.wing.n_sections)
    names, base = wing.markers()
    truth = wing.state_space(
        V, cfg.rho, damping=damping, zeta=cfg.zeta, inputs="forces", outputs=[*names, "tip_heave"]
    )
    cam = est.default_camera(wing, cfg.camera_rate_hz)
    cam_sys, z0 = est.camera_model(truth, cam, base, names, keep=("tip_heave",))
    sig = gust.wing_force_sigmas(wing.n_nodes, cfg.force_sigma, cfg.moment_sigma)
    return CameraSetup(cam_sys, z0, base, names, cam, sig, truth)


def filter_model(s: CameraSetup, sys: StateSpace, cfg: StudyConfig) -> est.DiscreteModel:
    """Filter model of ``sys`` (a camera model, full or reduced) at the frame rate.

    Parameters
    ----------
    s : CameraSetup
        The camera set-up (pixel offsets and input intensities).
    sys : StateSpace
        The camera model ``s.cam_sys`` or a reduction of it.
    cfg : StudyConfig
        The settings (frame rate, pixel noise).

    Returns
    -------
    DiscreteModel
        Measurement rows of the pixels; a residualised model's ``D`` enters as ``G``.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> cfg = StudyConfig(n_sections=2, camera_rate_hz=200.0, est_band_hz=(0.0, 100.0),
    ...                   est_duration=2.0, est_order=8, speeds=(30.0, 40.0, 50.0))
    >>> s = setup(cfg, 20.0)
    >>> filter_model(s, s.cam_sys, cfg).dt
    0.005
    """
    npx = s.z0.size
    return est.discrete_model(
        sys,
        1.0 / cfg.camera_rate_hz,
        sys.C[:npx],
        np.full(npx, cfg.noise_px**2),
        input_cov=s.sigma_u**2,
        G=sys.D[:npx],
        z0=s.z0,
    )


def _check_measure_options(given: dict[str, Any]) -> None:
    """Refuse, naming them, keywords ``record`` would pass to ``measure`` in vain."""
    takes = [
        k
        for k, p in inspect.signature(est.measure).parameters.items()
        if p.kind is inspect.Parameter.KEYWORD_ONLY and k not in ("noise_px", "seed")
    ]
    bad = sorted(k for k in given if k not in takes)
    if bad:
        raise MethodError(
            f"{', '.join(bad)}: not an option of record (its options: {', '.join(takes)}; "
            "noise_px comes from cfg.noise_px and the pixel-noise seed from seed)"
        )


def record(s: CameraSetup, cfg: StudyConfig, seed: int, **measure_kw: Any) -> dict[str, np.ndarray]:
    """Truth and camera frames of one run.

    Parameters
    ----------
    s : CameraSetup
        The camera set-up.
    cfg : StudyConfig
        The settings (record length, frame rate, pixel noise).
    seed : int
        Seed of the force record; the pixel noise uses ``seed + 1``.
    **measure_kw
        Passed to :func:`wingrom.estimation.measure`: its keyword options (``dropout``,
        ``occlusions``, ...) except ``noise_px`` and ``seed``, which come from ``cfg``
        and ``seed``.

    Returns
    -------
    dict
        ``"u"`` forces, ``"tip"`` true tip heave (m), ``"z"`` frames (NaN = missing).

    Raises
    ------
    MethodError
        For a keyword :func:`~wingrom.estimation.measure` does not take, or one that
        ``record`` sets itself.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> cfg = StudyConfig(n_sections=2, camera_rate_hz=200.0, est_band_hz=(0.0, 100.0),
    ...                   est_duration=2.0, est_order=8, speeds=(30.0, 40.0, 50.0))
    >>> d = record(setup(cfg, 20.0), cfg, seed=1, dropout=0.5)
    >>> d["z"].shape, bool(np.isnan(d["z"]).any())
    ((400, 8), True)
    """
    _check_measure_options(measure_kw)
    rate = cfg.camera_rate_hz
    _, u = gust.gaussian(s.truth.ninputs, cfg.est_duration, rate, s.sigma_u, seed=seed)
    y = simulate(s.truth, u, 1.0 / rate)
    nm = s.base.shape[0]
    z = est.measure(
        s.camera,
        s.base,
        y[:, : 3 * nm].reshape(-1, nm, 3),
        noise_px=cfg.noise_px,
        seed=seed + 1,
        **measure_kw,
    )
    return {"u": u, "tip": y[:, -1], "z": z}
