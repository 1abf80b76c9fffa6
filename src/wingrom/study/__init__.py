"""The experiments' infrastructure: configuration, models, plan, tasks, results.

* :mod:`~wingrom.study.config`: :class:`StudyConfig`, one source of every setting,
  its default, its documentation and its TOML form;
* :mod:`~wingrom.study.models`, :mod:`~wingrom.study.plan`, :mod:`~wingrom.study.tasks`:
  the comparison study's models, its tasks and one task's work; the study itself
  (paper Section IV) is :mod:`wingrom.experiments.comparison`, whose
  :func:`~wingrom.experiments.comparison.run_study` and ``run_model`` are also
  reachable from here;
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

import importlib
from typing import Any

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

#: Names kept here for their callers, defined by the experiment in the layer above.
_EXPERIMENT = {
    "run_study": "wingrom.experiments.comparison",
    "run_model": "wingrom.experiments.comparison",
}


def __getattr__(name: str) -> Any:
    """``run_study`` and ``run_model``, from :mod:`wingrom.experiments.comparison`.

    Parameters
    ----------
    name : str
        The attribute asked for.

    Returns
    -------
    object
        The experiment's function.

    Raises
    ------
    AttributeError
        For any other name.

    Examples
    --------
    >>> from wingrom.study import run_study
    >>> run_study.__module__
    'wingrom.experiments.comparison'
    """
    if name in _EXPERIMENT:
        # imported by name when asked for: the experiments sit above this package
        return getattr(importlib.import_module(_EXPERIMENT[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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
    "run_model",
    "run_study",
    "study_wing",
    "to_toml",
    "validate",
    "write_csv",
]
