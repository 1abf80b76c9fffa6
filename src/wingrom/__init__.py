"""wingrom: aeroelastic wing models, frequency-limited balanced reduction, reduced-order estimation.

The layers, bottom to top (each imports only from those below it):

* :mod:`wingrom.errors` - the exception types (no imports);
* :mod:`wingrom.lti` - systems, files, Schur form, Lyapunov factors, bands, norms,
  simulation;
* :mod:`wingrom.reduction`, :mod:`wingrom.aero`, :mod:`wingrom.estimation`,
  :mod:`wingrom.metrics` - independent of each other;
* :mod:`wingrom.vision`, :mod:`wingrom.suppression` - rendered frames and trackers,
  flutter-suppression design and analysis;
* :mod:`wingrom.study` - what the experiments share (config, executor, results);
* :mod:`wingrom.experiments` - one module per command, each with ``run(config, out)``;
* :mod:`wingrom.report` - figures and documents;
* :mod:`wingrom.cli` - the ``wingrom`` command.

The most used names are re-exported here; see the README for a tour.

Examples
--------
>>> import numpy as np
>>> import wingrom as wr
>>> g = wr.StateSpace(np.diag([-1.0, -10.0]), [[1.0], [1.0]], [[1.0, 1.0]])
>>> wr.reduce(g, 1, "mflmr", band=(0.0, 2.0)).n
1
"""

from importlib import metadata as _metadata

from . import aero, errors, estimation, lti, metrics, reduction, study
from .aero import gust
from .errors import (
    BandError,
    BehindCameraError,
    ConfigError,
    ConvergenceError,
    ConvergenceWarning,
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
from .experiments.comparison import run_study
from .lti import (
    SchurForm,
    SparseStateSpace,
    StateSpace,
    as_sparse,
    as_statespace,
    band_integral,
    discretize,
    h2_norm,
    hinf_norm,
    load,
    lyap_chol,
    save,
    simulate,
)
from .reduction import Balancer, irka, modal_reduce, pod_reduce, reduce
from .study import StudyConfig

__all__ = [
    "Balancer",
    "BandError",
    "BehindCameraError",
    "ConfigError",
    "ConvergenceError",
    "ConvergenceWarning",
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
    "SparseStateSpace",
    "StateSpace",
    "StudyConfig",
    "UnstableSystemError",
    "WingromError",
    "aero",
    "as_sparse",
    "as_statespace",
    "band_integral",
    "discretize",
    "errors",
    "estimation",
    "experiments",
    "gust",
    "h2_norm",
    "hinf_norm",
    "irka",
    "load",
    "lti",
    "lyap_chol",
    "metrics",
    "modal_reduce",
    "pod_reduce",
    "reduce",
    "reduction",
    "report",
    "run_study",
    "save",
    "simulate",
    "study",
]
try:
    __version__ = _metadata.version("wingrom")
except _metadata.PackageNotFoundError:  # a source tree that was never installed
    __version__ = "unknown"


def __getattr__(name: str) -> object:
    # the report layer (matplotlib) and the experiments load on first use only
    if name in ("report", "experiments"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
