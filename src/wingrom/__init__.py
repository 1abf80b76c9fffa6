"""wingrom: aeroelastic wing models, frequency-limited balanced reduction, reduced-order estimation.

The public API is re-exported here; see the README for a tour.
"""

from . import errors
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
from .reduction import Balancer, modal_reduce, reduce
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
    "band_integral",
    "errors",
    "h2_norm",
    "hinf_norm",
    "load",
    "lyap_chol",
    "modal_reduce",
    "reduce",
]
__version__ = "0.1.0"
