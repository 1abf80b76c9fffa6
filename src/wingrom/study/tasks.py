"""One task of the comparison study: set a method up, reduce at its orders, score each model.

:func:`run_task` is a pure function of the settings, the task and its model's
:class:`~wingrom.study.models.ModelInputs`, so any scheduler may run it.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .. import metrics
from ..errors import OrderError, WingromError
from ..lti.simulate import simulate
from ..lti.system import StateSpace
from ..reduction import catalog
from ..reduction.catalog import Prepared
from .config import StudyConfig
from .models import ModelInputs
from .plan import Task
from .results import COLUMNS, extra_columns, rate_key


def _score(
    cfg: StudyConfig,
    error_sys: StateSpace,
    rom: StateSpace,
    inputs: dict[float, np.ndarray],
    y_full: dict[float, np.ndarray],
    band: tuple[float, float],
    reference: tuple[float, float],
) -> tuple[dict[str, Any], dict[float, np.ndarray]]:
    row: dict[str, Any] = {}
    ys = {}
    for rate, u in inputs.items():
        y = simulate(rom, u, 1.0 / rate)
        ys[rate] = y
        yt = y_full[rate]
        r2 = float(np.min(metrics.r_squared(yt, y)))
        acf = metrics.error_autocorrelation(yt, y)
        within = float(min(a.within for a in acf))
        if rate == cfg.rate_hz:
            row["r2"] = r2
            row["acf_within"] = within
            row["r2_det"] = float(np.min(metrics.r_squared(yt, y, kind="determination")))
            lag = min(cfg.acf_max_lag, yt.shape[0] - 1)
            row["acf_within_l"] = float(
                min(a.within for a in metrics.error_autocorrelation(yt, y, max_lag=lag))
            )
            lb = metrics.ljung_box(yt, y, lags=min(cfg.acf_max_lag, yt.shape[0] - 2))
            worst = min(lb, key=lambda t: t.p)  # the least white output decides
            row["ljung_q"], row["ljung_p"] = worst.q, worst.p
        else:
            row[f"r2_{rate_key(rate)}"] = r2
            row[f"acf_within_{rate_key(rate)}"] = within
    row.update(
        {
            k: v
            for k, v in metrics.band_errors(
                error_sys, rom, band, rtol=1e-6, reference=reference, h2=False
            ).items()
            if k in ("hinf_band", "hinf_out", "hinf_band_rel", "hinf_out_rel")
        }
    )
    return row, ys


@dataclass
class TaskResult:
    """The rows and archived responses of one :class:`Task`.

    Attributes
    ----------
    key : str
        The task's key.
    rows : list of dict
        One per elimination and order, in that order.
    series : dict
        Responses of the reduced models at the figures' orders, by archive key.
    hsv : ndarray or None
        The method's (frequency-limited) Hankel singular values, if it has any.
    nmin : int or None
        Its numerically minimal order, if it has one.

    Examples
    --------
    >>> TaskResult("modal.bt", [{"order": 2}]).rows[0]["order"]
    2
    """

    key: str
    rows: list[dict[str, Any]]
    series: dict[str, np.ndarray] = field(default_factory=dict)
    hsv: np.ndarray | None = None
    nmin: int | None = None

    def to_record(self) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
        """``(meta, arrays)`` for :meth:`wingrom.study.ledger.Ledger.record`.

        Returns
        -------
        meta : dict
            Rows and ``nmin``.
        arrays : dict
            Series and ``hsv``.

        Examples
        --------
        >>> TaskResult("m.bt", [{"order": 1}]).to_record()
        ({'key': 'm.bt', 'rows': [{'order': 1}], 'nmin': None}, {})
        """
        arrays = {f"series/{k}": v for k, v in self.series.items()}
        if self.hsv is not None:
            arrays["hsv"] = self.hsv
        return {"key": self.key, "rows": self.rows, "nmin": self.nmin}, arrays

    @classmethod
    def from_record(cls, meta: dict[str, Any], arrays: dict[str, np.ndarray]) -> TaskResult:
        """Inverse of :meth:`to_record`.

        Parameters
        ----------
        meta : dict
            As :meth:`to_record` returns it.
        arrays : dict
            As :meth:`to_record` returns them.

        Returns
        -------
        TaskResult
            Equal to the recorded one.

        Examples
        --------
        >>> TaskResult.from_record(*TaskResult("m.bt", [], nmin=3).to_record()).nmin
        3
        """
        series = {k[7:]: v for k, v in arrays.items() if k.startswith("series/")}
        return cls(meta["key"], meta["rows"], series, arrays.get("hsv"), meta["nmin"])


def _blank_row(cfg: StudyConfig, model: str, method: str, elim: str, r: int) -> dict[str, Any]:
    row: dict[str, Any] = {c: math.nan for c in COLUMNS + extra_columns(cfg)}
    row.update(model=model, method=method, elimination=elim, order=r, note="")
    return row


def failed_result(cfg: StudyConfig, task: Task, error: BaseException) -> TaskResult:
    """The rows of a task that could not run: every one present, the reason in ``note``.

    Parameters
    ----------
    cfg : StudyConfig
        The study's settings.
    task : Task
        The task.
    error : BaseException
        Why it failed.

    Returns
    -------
    TaskResult
        One row per elimination and order, ``stable`` empty.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> t = Task("modal", "irka", ("interpolation",), (1, 2))
    >>> failed_result(StudyConfig(), t, MemoryError("out of memory")).rows[1]["note"]
    'task failed: MemoryError: out of memory'
    """
    note = f"task failed: {type(error).__name__}: {error}".split("\n")[0]
    rows = []
    for elim in task.eliminations:
        for r in task.orders:
            row = _blank_row(cfg, task.model, task.method, elim, r)
            row.update(stable="", note=note)
            rows.append(row)
    return TaskResult(task.key, rows)


@dataclass(frozen=True)
class MethodSetup:
    """The work of one method on one model that every order shares, and its cost.

    Attributes
    ----------
    value : Prepared or None
        The method set up on the model (:meth:`~wingrom.reduction.catalog.Entry.prepare`:
        a Balancer's Gramians, POD's snapshot modes, or nothing shared).
    seconds : float
        Time it took.

    Examples
    --------
    >>> MethodSetup(None, 0.0).hsv is None
    True
    """

    value: Any
    seconds: float

    @property
    def hsv(self) -> np.ndarray | None:
        """The balancer's Hankel singular values, if it is one.

        Returns
        -------
        ndarray or None
            A copy.

        Examples
        --------
        >>> MethodSetup(None, 0.0).hsv is None
        True
        """
        return self.value.hsv if isinstance(self.value, Prepared) else None


def has_setup(method: str) -> bool:
    """Whether :func:`method_setup` of ``method`` does any work (a task of its own).

    Parameters
    ----------
    method : str
        The reduction method.

    Returns
    -------
    bool
        :attr:`~wingrom.reduction.catalog.Entry.has_setup` (the Gramian methods and POD).

    Examples
    --------
    >>> has_setup("bt"), has_setup("irka")
    (True, False)
    """
    return catalog.entry(method).has_setup


def method_setup(cfg: StudyConfig, method: str, prep: ModelInputs) -> MethodSetup:
    """What the orders of ``method`` on ``prep``'s model share, computed once.

    Parameters
    ----------
    cfg : StudyConfig
        The study's settings.
    method : str
        The reduction method.
    prep : ModelInputs
        `wingrom.study.models.prepare_model` of the model.

    Returns
    -------
    MethodSetup
        The Gramians and their balancing (a Balancer), POD's snapshot modes, or nothing.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> from wingrom.study.models import prepare_model
    >>> cfg = StudyConfig(n_sections=2, duration=1.0, orders=(2,))
    >>> method_setup(cfg, "bt", prepare_model(cfg, "modal")).hsv.size
    28
    """
    t0 = time.perf_counter()
    value = _setup(cfg, method, prep)
    return MethodSetup(value, time.perf_counter() - t0)


def run_task(
    cfg: StudyConfig,
    task: Task,
    prep: ModelInputs,
    blas_threads: int | None = None,
    setup: MethodSetup | None = None,
) -> TaskResult:
    """Reduce, check and score one method at its eliminations and orders: a pure function.

    Parameters
    ----------
    cfg : StudyConfig
        The study's settings.
    task : Task
        What to compute.
    prep : ModelInputs
        `wingrom.study.models.prepare_model` of ``task.model``.
    blas_threads : int or None
        Limit BLAS to this many threads (``None``: leave it).
    setup : MethodSetup, optional
        :func:`method_setup` of the task's method and model (computed here if missing).

    Returns
    -------
    TaskResult
        One row per elimination and order (failed reductions have their reason in
        ``note``), and the responses at ``cfg.paper_orders``.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> from wingrom.study.models import prepare_model
    >>> from wingrom.study.plan import plan
    >>> cfg = StudyConfig(n_sections=2, duration=1.0, orders=(2,), methods=("bt",))
    >>> prep = prepare_model(cfg, "modal")
    >>> res = run_task(cfg, plan(cfg, prep.orders)[0], prep)
    >>> [(r["elimination"], r["order"], r["stable"]) for r in res.rows]
    [('truncate', 2, True), ('spa', 2, True)]
    """
    if blas_threads is None:
        return _run_task(cfg, task, prep, setup)
    with threadpool_limits(blas_threads):
        return _run_task(cfg, task, prep, setup)


def _setup(cfg: StudyConfig, method: str, prep: ModelInputs) -> Prepared:
    """The per-method work shared by its orders (the catalog entry's set-up)."""
    entry = catalog.entry(method)
    sys = prep.sys
    options = {} if entry.study_options is None else entry.study_options(sys, cfg.band_hz)
    if entry.trains:  # on its own record, not the one it is scored on
        options.update(u=prep.train, dt=1.0 / cfg.rate_hz)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # flbt's indefiniteness goes into the note
        return entry.prepare(sys, prep.band if entry.info.banded else None, **options)


#: A reduced model is ``stable`` in a row when ``max Re l < -STABLE_RTOL max |l|``: far
#: above the rounding of its eigenvalues (``n eps`` of the scale), so an IRKA or ``flbt``
#: pole at the axis is "unstable" on every machine and BLAS, not stable on some.
STABLE_RTOL = 1e-9


def _instability(rom: Any) -> str:
    """The row's note for a model that is not stable: unstable, or on the axis."""
    ev = rom.poles()
    worst = float(np.max(ev.real))
    if worst < 0:
        return f"marginally stable (max Re = {worst:.3g}, within {STABLE_RTOL:g} of the scale)"
    return "unstable"


def _run_task(
    cfg: StudyConfig, task: Task, prep: ModelInputs, given: MethodSetup | None
) -> TaskResult:
    method = task.method
    done = given if given is not None else method_setup(cfg, method, prep)
    setup: Prepared = done.value
    out = TaskResult(task.key, [], hsv=setup.hsv, nmin=setup.nmin)
    for elim in task.eliminations:
        for r in task.orders:
            row = _blank_row(cfg, task.model, method, elim, r)
            row["setup_seconds"] = done.seconds
            t1 = time.perf_counter()
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    rom = setup.reduce(r, elimination=elim)
                if caught:
                    row["note"] = str(caught[-1].message).split(";")[0]
            except (OrderError, WingromError) as exc:
                row["seconds"] = time.perf_counter() - t1
                row["stable"] = ""
                row["note"] = str(exc).split(";")[0]
                out.rows.append(row)
                continue
            row["seconds"] = time.perf_counter() - t1
            eb = setup.error_bound(r)
            row["error_bound"] = math.nan if eb is None else eb
            stable = rom.is_stable(rtol=STABLE_RTOL)
            row["stable"] = stable
            if stable:
                scores, ys = _score(
                    cfg, prep.error_sys, rom, prep.inputs, prep.y_full, prep.band, prep.reference
                )
                row.update(scores)
                if r in cfg.paper_orders:
                    for rate, y in ys.items():
                        out.series[f"{method}/{elim}/{r}/{rate_key(rate)}"] = y
            else:
                row["note"] = (row["note"] + "; " if row["note"] else "") + _instability(rom)
            out.rows.append(row)
    return out


def full_series(cfg: StudyConfig, prep: ModelInputs) -> TaskResult:
    """The full model's responses: what the archive and the figures need of ``prep``.

    Parameters
    ----------
    cfg : StudyConfig
        The study's settings.
    prep : ModelInputs
        :func:`~wingrom.study.models.prepare_model` of the model.

    Returns
    -------
    TaskResult
        No rows; the series ``full/<rate>``.

    Examples
    --------
    >>> from wingrom.study import StudyConfig
    >>> from wingrom.study.models import prepare_model
    >>> cfg = StudyConfig(n_sections=2, duration=1.0, orders=(2,))
    >>> sorted(full_series(cfg, prepare_model(cfg, "modal")).series)
    ['full/100hz', 'full/500hz']
    """
    series = {f"full/{rate_key(rate)}": y for rate, y in prep.y_full.items()}
    return TaskResult(f"{prep.damping}.full", [], series)
