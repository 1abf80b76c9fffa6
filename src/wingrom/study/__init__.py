"""The experiments' infrastructure: configuration, models, plan, tasks, results.

* :mod:`~wingrom.study.config`: :class:`StudyConfig`, one source of every setting,
  its default, its documentation and its TOML form;
* :mod:`~wingrom.study.models`, :mod:`~wingrom.study.plan`, :mod:`~wingrom.study.tasks`:
  the comparison study's models, its tasks and one task's work; the study itself
  (paper Section IV, :func:`~wingrom.experiments.comparison.run_study`) is
  :mod:`wingrom.experiments.comparison`, in the layer above;
* :mod:`~wingrom.study.results`: rows, columns and ``study.csv``;
* :mod:`~wingrom.study.scenario`: the camera model, filter model and records of the filmed
  wing that the camera experiments share.

Figures and reports of both are in :mod:`wingrom.report`.

Examples
--------
>>> from wingrom.study import StudyConfig, quick
>>> quick(StudyConfig()).duration
30.0
"""

from .config import (
    EnvelopeSection,
    EstimationSection,
    ExcitationSection,
    ReductionSection,
    ReportSection,
    RunSection,
    StudyConfig,
    SuppressionConfig,
    VisionSection,
    WingSection,
    check_orders,
    from_dict,
    load,
    quick,
    to_toml,
    validate,
)
from .models import build_model, study_wing
from .results import COLUMNS, ModelResult, StudyResult, read_csv, write_csv

__all__ = [
    "COLUMNS",
    "EnvelopeSection",
    "EstimationSection",
    "ExcitationSection",
    "ModelResult",
    "ReductionSection",
    "ReportSection",
    "RunSection",
    "StudyConfig",
    "StudyResult",
    "SuppressionConfig",
    "VisionSection",
    "WingSection",
    "build_model",
    "check_orders",
    "from_dict",
    "load",
    "quick",
    "read_csv",
    "study_wing",
    "to_toml",
    "validate",
    "write_csv",
]
