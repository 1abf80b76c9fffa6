"""Figures, tables and the HTML / Markdown reports of the study and the estimation run.

* :mod:`~wingrom.report.figures`: colours, pyplot-free figures, atomic PNG/SVG saving;
* :mod:`~wingrom.report.study_figures`: the paper's figure set;
* :mod:`~wingrom.report.paper`: the paper's claims as data and their verdict rules;
* :mod:`~wingrom.report.tables`: the report's tables and notes;
* :mod:`~wingrom.report.estimation`: figures and sentences of ``wingrom estimate``;
* :mod:`~wingrom.report.flutter`: the V-g / V-f figure;
* :mod:`~wingrom.report.render`: ``report.md`` and ``report.html``.

Examples
--------
>>> from wingrom.report import CLAIMS
>>> sorted({c.kind for c in CLAIMS})
['comparison', 'order', 'percentage']
"""

from .estimation import estimation_figures, summary_lines, write_estimation_report
from .flutter import vg_figure
from .paper import CLAIMS, Claim
from .render import write_report

__all__ = [
    "CLAIMS",
    "Claim",
    "estimation_figures",
    "summary_lines",
    "vg_figure",
    "write_estimation_report",
    "write_report",
]
