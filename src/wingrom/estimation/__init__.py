"""State estimation from camera pixels and online identification (paper Secs. I-II).

* :mod:`~wingrom.estimation.camera`: the pinhole camera, the pixel model of a
  structure and simulated marker measurements;
* :mod:`~wingrom.estimation.kalman`: the filter model, time-varying and steady-state
  Kalman filters, RTS smoothing, NIS consistency;
* :mod:`~wingrom.estimation.identification`: RLS, modal parameters, flutter margin;
* :mod:`~wingrom.estimation.ssi`: output-only covariance-driven subspace identification.

Examples
--------
>>> from wingrom.estimation import flutter_margin
>>> flutter_margin(-0.5 + 2j * 3.1416 * 3, -1.0 + 2j * 3.1416 * 5) > 0  # two damped modes
True
"""

from .camera import (
    Camera,
    camera_model,
    check_image_size,
    default_camera,
    measure,
    pixel_names,
    pose_from_markers,
)
from .identification import (
    Modes,
    RLSResult,
    flutter_margin,
    flutter_speed_from_margin,
    identify,
    modal_parameters,
    rls,
)
from .kalman import (
    DiscreteModel,
    FilterResult,
    SteadyStateFilter,
    discrete_model,
    kalman_filter,
    nis_band,
    rts_smoother,
)
from .ssi import Covariances, Diagram, SSIMode, SSIResult, StabilityCriteria, ssi_cov

__all__ = [
    "Camera",
    "Covariances",
    "Diagram",
    "DiscreteModel",
    "FilterResult",
    "Modes",
    "RLSResult",
    "SSIMode",
    "SSIResult",
    "StabilityCriteria",
    "SteadyStateFilter",
    "camera_model",
    "check_image_size",
    "default_camera",
    "discrete_model",
    "flutter_margin",
    "flutter_speed_from_margin",
    "identify",
    "kalman_filter",
    "measure",
    "modal_parameters",
    "nis_band",
    "pixel_names",
    "pose_from_markers",
    "rls",
    "rts_smoother",
    "ssi_cov",
]
