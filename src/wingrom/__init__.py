"""wingrom: aeroelastic wing models, frequency-limited balanced reduction, reduced-order estimation.

The public API is re-exported here; see the README for a tour.
"""

from . import aero, config, errors, estimate, gust, metrics, monitor, projection, study, tracking
from .errors import (
    BandError,
    ConfigError,
    EstimationError,
    FileFormatError,
    IndefiniteGramianWarning,
    MethodError,
    ModelError,
    NonFiniteError,
    OrderError,
    RankError,
    ShapeError,
    UnstableSystemError,
    WingromError,
)
from .lyapunov import SchurForm, band_integral, lyap_chol
from .norms import h2_norm, hinf_norm
from .projection import irka, pod_reduce
from .reduction import Balancer, modal_reduce, reduce
from .simulate import discretize, simulate
from .study import run_study
from .system import StateSpace, load

__all__ = [
    "Balancer",
    "BandError",
    "ConfigError",
    "EstimationError",
    "FileFormatError",
    "IndefiniteGramianWarning",
    "MethodError",
    "ModelError",
    "NonFiniteError",
    "OrderError",
    "RankError",
    "SchurForm",
    "ShapeError",
    "StateSpace",
    "UnstableSystemError",
    "WingromError",
    "aero",
    "band_integral",
    "config",
    "discretize",
    "errors",
    "estimate",
    "gust",
    "h2_norm",
    "hinf_norm",
    "irka",
    "load",
    "lyap_chol",
    "metrics",
    "modal_reduce",
    "monitor",
    "pod_reduce",
    "projection",
    "reduce",
    "run_study",
    "simulate",
    "study",
    "tracking",
]
__version__ = "0.1.0"
