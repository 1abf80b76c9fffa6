"""What a study produces: its rows and columns, per-model results, and ``study.csv``."""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..files import write_text
from .config import StudyConfig

COLUMNS = (
    "model",
    "method",
    "elimination",
    "order",
    "stable",
    "r2",
    "acf_within",
    "hinf_band",
    "hinf_out",
    "seconds",
    # further scores, beyond the paper's
    "r2_det",
    "acf_within_l",
    "ljung_q",
    "ljung_p",
    "hinf_band_rel",
    "hinf_out_rel",
    "error_bound",
    "setup_seconds",
    "note",
)

MODEL_LABEL = {"modal": "Model 1 (modal 2ζω damping)", "asjes": "Model 2 (Asjes damping, eq 21)"}


def rate_key(rate: float) -> str:
    """The key of a sample rate in series names and column suffixes.

    Parameters
    ----------
    rate : float
        Sample rate (Hz).

    Returns
    -------
    str
        E.g. ``"500hz"``.

    Examples
    --------
    >>> rate_key(500.0), rate_key(62.5)
    ('500hz', '62.5hz')
    """
    return f"{rate:g}hz"


def extra_columns(cfg: StudyConfig) -> tuple[str, ...]:
    """The ``study.csv`` columns of the extra sample rates.

    Parameters
    ----------
    cfg : StudyConfig
        The settings (``extra_rates_hz``).

    Returns
    -------
    tuple of str
        ``r2_<rate>`` and ``acf_within_<rate>`` per extra rate.

    Examples
    --------
    >>> extra_columns(StudyConfig())
    ('r2_500hz', 'acf_within_500hz')
    """
    return tuple(
        c for r in cfg.extra_rates_hz for c in (f"r2_{rate_key(r)}", f"acf_within_{rate_key(r)}")
    )


@dataclass
class ModelResult:
    """Everything the report needs from one study model.

    Attributes
    ----------
    damping : str
        The study model (``"modal"`` or ``"asjes"``).
    n : int
        Full order.
    rows : list of dict
        One row per method, elimination and order (keys :data:`COLUMNS`).
    series : dict of str to ndarray
        Simulated outputs: ``"t"``, ``"full/<rate>"`` and
        ``"<method>/<elimination>/<order>/<rate>"`` for the paper's orders.
    hsv : dict of str to ndarray
        Hankel singular values per Gramian method.
    poles : ndarray or None
        Poles of the full model.
    A : ndarray or None
        State matrix of the full model.
    nmin : dict of str to int
        Numerical rank of the Gramian product per method.

    Examples
    --------
    >>> ModelResult("modal", 182).rows
    []
    """

    damping: str
    n: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    series: dict[str, np.ndarray] = field(default_factory=dict)
    hsv: dict[str, np.ndarray] = field(default_factory=dict)
    poles: np.ndarray | None = None
    A: np.ndarray | None = None
    nmin: dict[str, int] = field(default_factory=dict)


def figure_series(models: list[ModelResult], cfg: StudyConfig) -> dict[str, np.ndarray]:
    """What ``series.npz`` keeps: the responses the figures draw.

    The time axis, the full model's responses at every rate, and those of the report's
    main method (``mflmr`` when it ran) at the figure orders, in full precision (the
    metrics of ``study.csv`` recompute from them exactly). Other methods' responses are
    recomputed exactly from ``config.toml`` (same seed): ``wingrom.simulate`` of the
    reduced model on :func:`wingrom.study.models.excitation`.

    Parameters
    ----------
    models : list of ModelResult
        The study's models.
    cfg : StudyConfig
        Its settings.

    Returns
    -------
    dict
        ``"{model}/{key}"`` to arrays.

    Examples
    --------
    >>> m = ModelResult("modal", 2, series={"t": np.arange(3.0), "bt/spa/2/100hz": np.ones(3)})
    >>> sorted(figure_series([m], StudyConfig(methods=("bt", "mflmr"))))
    ['modal/t']
    """
    main = "mflmr" if "mflmr" in cfg.methods else cfg.methods[0]
    out = {}
    for m in models:
        for k, v in m.series.items():
            if k == "t" or k.startswith("full/") or k.startswith(f"{main}/"):
                out[f"{m.damping}/{k}"] = np.asarray(v, dtype=float)
    return out


def write_csv(path: Path, rows: list[dict[str, Any]], cfg: StudyConfig) -> None:
    """Write the rows as ``study.csv`` (10 significant digits; NaN as an empty cell).

    Parameters
    ----------
    path : pathlib.Path
        The file, written atomically.
    rows : list of dict
        Study rows.
    cfg : StudyConfig
        The settings (which extra-rate columns exist).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = Path(d) / "study.csv"
    ...     write_csv(f, [{"model": "modal", "order": 2, "r2": 0.5}], StudyConfig())
    ...     read_csv(f)[0]["r2"]
    0.5
    """
    cols = COLUMNS[:10] + extra_columns(cfg) + COLUMNS[10:]
    fh = io.StringIO(newline="")
    w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
    w.writeheader()
    for row in rows:
        out = {}
        for c in cols:
            v = row.get(c, "")
            if isinstance(v, float):
                out[c] = "" if math.isnan(v) else f"{v:.10g}"
            else:
                out[c] = v
        w.writerow(out)
    write_text(path, fh.getvalue())


def read_csv(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a ``study.csv`` with numbers parsed (empty cells become NaN).

    Parameters
    ----------
    path : str or pathlib.Path
        The file written by :func:`write_csv`.

    Returns
    -------
    list of dict
        One dict per row; ``stable`` is a bool (``None`` when the reduction failed).

    Raises
    ------
    OSError
        For an unreadable file.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as d:
    ...     f = Path(d) / "study.csv"
    ...     write_csv(f, [{"model": "modal", "order": 4, "stable": True}], StudyConfig())
    ...     row = read_csv(f)[0]
    >>> row["order"], row["stable"], row["r2"]
    (4, True, nan)
    """
    rows = []
    with open(path, newline="", encoding="utf-8") as fh:
        for raw in csv.DictReader(fh):
            row: dict[str, Any] = {}
            for k, v in raw.items():
                if k in ("model", "method", "elimination", "note"):
                    row[k] = v
                elif k == "stable":
                    row[k] = {"True": True, "False": False}.get(v)
                elif k == "order":
                    row[k] = int(v)
                else:
                    row[k] = float(v) if v != "" else math.nan
            rows.append(row)
    return rows


@dataclass
class StudyResult:
    """The outcome of :func:`~wingrom.experiments.comparison.run_study`.

    Attributes
    ----------
    config : StudyConfig
        The validated settings.
    models : list of ModelResult
        One per study model.
    out : pathlib.Path
        The output directory.
    seconds : float
        Wall time of the run.

    Examples
    --------
    >>> from wingrom.experiments.comparison import run_model
    >>> from wingrom.study import StudyConfig
    >>> cfg = StudyConfig(n_sections=2, models=("modal",), methods=("bt",), orders=(2,),
    ...                   duration=1.0, extra_rates_hz=(), jobs=1)
    >>> res = StudyResult(cfg, [run_model(cfg, "modal")], Path("out"), 0.0)
    >>> len(res.rows)
    2
    """

    config: StudyConfig
    models: list[ModelResult]
    out: Path
    seconds: float
    tasks_run: int = 0
    tasks_resumed: int = 0

    @property
    def rows(self) -> list[dict[str, Any]]:
        """Every row of every model, in model order.

        Returns
        -------
        list of dict
            The rows of ``study.csv``.

        Examples
        --------
        >>> StudyResult(StudyConfig(), [ModelResult("modal", 182)], Path("out"), 0.0).rows
        []
        """
        return [r for m in self.models for r in m.rows]
