"""The paper's claims (Sec. III Figs 3-6, Sec. IV) as data, and one verdict rule per kind.

Every claim is one of three kinds, each judged by one rule (:data:`RULES` states them
for the reader):

* an **order** claim ("R² ≥ 0.995 down to 11 states") is :func:`order_verdict`;
* a **percentage** claim ("98.28 % of the lags inside the bound") is
  :func:`number_verdict`, and, for an autocorrelation share, separately
  :func:`whiteness` by the Ljung-Box test;
* a **comparison** claim ("SPA's error is whiter than truncation's") is
  :func:`comparison_verdict` (or :func:`range_verdict` over a range of orders).

:func:`paper_table` evaluates :data:`CLAIMS` on a study's rows; :func:`psd_table` gives
the in-band and above-band errors of the orders the paper's PSD figures name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..study.results import StudyResult, rate_key


def lowest_order(rows: list[dict[str, Any]], method: str, elim: str, key: str, thr: float) -> Any:
    """Lowest order from which every computed order up to the largest meets ``thr``.

    The paper's reading ("achieved up to 4 states remaining"): orders that were not
    computed (above the numerically minimal order) are skipped, an unstable or failing
    order breaks the run.

    Parameters
    ----------
    rows : list of dict
        Study rows (``study.csv``) of one model.
    method, elim : str
        Reduction method and elimination.
    key : str
        Column to test, e.g. ``"r2"``.
    thr : float
        Threshold the column must reach.

    Returns
    -------
    int or None
        The order, or ``None`` when the largest order already fails.

    Examples
    --------
    >>> rows = [dict(method="bt", elimination="spa", order=k, stable=True, r2=v)
    ...         for k, v in [(1, 0.9), (2, 0.996), (3, 0.999)]]
    >>> lowest_order(rows, "bt", "spa", "r2", 0.995)
    2
    """
    sel = sorted(
        (r for r in rows if r["method"] == method and r["elimination"] == elim),
        key=lambda r: -r["order"],
    )
    best = None
    for r in sel:
        if r["stable"] not in (True, False):
            continue
        if not (r["stable"] and r.get(key, math.nan) >= thr):
            break
        best = r["order"]
    return best


#: Significance level of the Ljung-Box test: the error counts as white when p >= this.
LJUNG_LEVEL = 0.05


def row_value(rows: list[dict[str, Any]], method: str, elim: str, order: int, key: str) -> float:
    """One column of the study row of ``method``, ``elim`` and ``order`` (NaN if absent).

    Parameters
    ----------
    rows : list of dict
        Study rows of one model.
    method, elim : str
        Reduction method and elimination.
    order : int
        Reduced order.
    key : str
        Column.

    Returns
    -------
    float
        The value, NaN when the row or the column is missing.

    Examples
    --------
    >>> row_value([dict(method="bt", elimination="spa", order=2, r2=0.99)], "bt", "spa", 2, "r2")
    0.99
    """
    for r in rows:
        if r["method"] == method and r["elimination"] == elim and r["order"] == order:
            return r.get(key, math.nan)
    return math.nan


#: The methods the paper's MFLMR claims are judged on: the source's MFLMR, then the
#: paper's literal reading of it.
PAPER_METHODS = ("mflmr", "mflmr-paper")

#: Placeholder method of a claim about MFLMR: one row per method of :data:`PAPER_METHODS`.
MAIN = "main"

#: Tolerance of an autocorrelation-share claim, percentage points.
ACF_POINTS = 3.0

#: Tolerance of an R² value claim, percentage points of R² (0.005).
R2_POINTS = 0.5

#: R² from which the paper's "perfect agreement" is counted (prints as 1.000).
PERFECT_R2 = 0.9995

#: Keys whose comparison is a factor (smaller is better), compared on a log scale.
_ERROR_KEYS = ("hinf_band_rel", "hinf_out_rel", "hsv_tail")


def order_verdict(ours: int | None, paper: int) -> str:
    """The order rule: reproduced within ±1 state, else easier or harder by a factor.

    Parameters
    ----------
    ours : int or None
        Our lowest order (``None``: the threshold is never met for good).
    paper : int
        The paper's order.

    Returns
    -------
    str
        ``"reproduced"``, ``"easier here (F× fewer)"``, ``"harder here (F× more)"`` or
        ``"not reached"`` (F: the factor between the orders).

    Examples
    --------
    >>> order_verdict(12, 11), order_verdict(5, 11), order_verdict(44, 11)
    ('reproduced', 'easier here (2.2× fewer)', 'harder here (4× more)')
    """
    if ours is None:
        return "not reached"
    if abs(ours - paper) <= 1:
        return "reproduced"
    if ours < paper:
        return f"easier here ({paper / ours:.2g}× fewer)"
    return f"harder here ({ours / paper:.2g}× more)"


def number_verdict(ours: float, paper: float, tolerance: float) -> str:
    """The percentage rule: the number matches when within ``tolerance`` points.

    Parameters
    ----------
    ours, paper : float
        Our and the paper's value, in per cent.
    tolerance : float
        Largest difference, percentage points, that still matches.

    Returns
    -------
    str
        ``"number matches"``, ``"number differs (+d points)"`` or ``"not computed"``.

    Examples
    --------
    >>> number_verdict(97.09, 98.28, 3.0), number_verdict(96.15, 58.16, 3.0)
    ('number matches', 'number differs (+38.0 points)')
    """
    if not np.isfinite(ours):
        return "not computed"
    d = ours - paper
    return "number matches" if abs(d) <= tolerance else f"number differs ({d:+.1f} points)"


def whiteness(p: float, level: float = LJUNG_LEVEL) -> str:
    """The whiteness rule: white when the Ljung-Box p-value is at least ``level``.

    Parameters
    ----------
    p : float
        Ljung-Box p-value of the error over the first lags.
    level : float, optional
        Significance level.

    Returns
    -------
    str
        ``"white (Ljung-Box p = …)"``, ``"not white (…)"`` or ``""`` when ``p`` is
        unknown.

    Examples
    --------
    >>> whiteness(0.0)
    'not white (Ljung-Box p = 0)'
    >>> whiteness(0.31)
    'white (Ljung-Box p = 0.31)'
    """
    if not np.isfinite(p):
        return ""
    return f"{'white' if p >= level else 'not white'} (Ljung-Box p = {p:.2g})"


def comparison_verdict(ours: float, paper: float | None) -> str:
    """The comparison rule: same direction with the size relative to the paper's, or reversed.

    Parameters
    ----------
    ours : float
        Our effect, positive in the claimed direction.
    paper : float or None
        The paper's effect in the same unit; ``None`` when the paper gives no size.

    Returns
    -------
    str
        ``"same direction, size x of the paper's"``, ``"same direction (the paper gives
        no size)"``, ``"reversed"``, ``"no difference here"`` or ``"not computed"``.

    Examples
    --------
    >>> comparison_verdict(20.0, 40.0)
    "same direction, size 0.5 of the paper's"
    >>> comparison_verdict(-1.0, 40.0)
    'reversed'
    >>> comparison_verdict(0.3, None)
    'same direction (the paper gives no size)'
    """
    if not np.isfinite(ours):
        return "not computed"
    if ours == 0:
        return "no difference here"
    if ours < 0:
        return "reversed"
    if paper is None or not np.isfinite(paper) or paper <= 0:
        return "same direction (the paper gives no size)"
    return f"same direction, size {ours / paper:.2g} of the paper's"


def range_verdict(effects: list[float], orders: tuple[int, ...]) -> str:
    """The comparison rule over a range of orders (the paper gives no size there).

    Parameters
    ----------
    effects : list of float
        Our effect at each order, positive in the claimed direction (NaN: not computed).
    orders : tuple of int
        The orders, in the same sequence.

    Returns
    -------
    str
        ``"same direction at all N orders"``, ``"reversed at all N orders"`` or
        ``"same direction at k of N orders"`` (naming the reversed ones when they are
        at most four).

    Examples
    --------
    >>> range_verdict([1.0, 2.0], (4, 5)), range_verdict([-1.0, 2.0, -3.0], (4, 5, 6))
    ('same direction at all 2 orders', 'same direction at 1 of 3 orders (reversed at 4, 6)')
    """
    ok = [(k, e) for k, e in zip(orders, effects, strict=True) if np.isfinite(e)]
    if not ok:
        return "not computed"
    good = [k for k, e in ok if e > 0]
    bad = [k for k, e in ok if e <= 0]
    if not bad:
        return f"same direction at all {len(ok)} orders"
    if not good:
        return f"reversed at all {len(ok)} orders"
    text = f"same direction at {len(good)} of {len(ok)} orders"
    return text + (f" (reversed at {', '.join(str(k) for k in bad)})" if len(bad) <= 4 else "")


def effect(key: str, better: float, worse: float, lowest: bool = False) -> float:
    """A comparison's effect, positive when ``better`` is better than ``worse``.

    Shares (R², acf) compare as a difference in percentage points, to 0.01 points (pass
    them in per cent); orders (``lowest``) and errors as the log of the factor between them; counts
    of orders as a difference.

    Parameters
    ----------
    key : str
        The metric (a study.csv column, ``"hsv_tail"`` or ``"missing"``).
    better, worse : float
        The values of the side claimed better and of the other side.
    lowest : bool, optional
        The values are lowest orders (fewer is better).

    Returns
    -------
    float
        The effect (NaN when a value is missing or not positive for a factor).

    Examples
    --------
    >>> effect("acf_within", 98.28, 58.16)
    40.12
    >>> round(effect("r2", 2, 11, lowest=True), 3) == round(math.log(5.5), 3)
    True
    """
    if not (np.isfinite(better) and np.isfinite(worse)):
        return math.nan
    if key == "missing":
        return worse - better
    if lowest or key in _ERROR_KEYS:
        return math.log(worse / better) if better > 0 and worse > 0 else math.nan
    # shares are shown to 0.01 points: a smaller difference is no difference
    return round(better - worse, 2)


@dataclass(frozen=True)
class Side:
    """What is measured for a claim: one method's metric at an order or its lowest order.

    Attributes
    ----------
    method : str
        Reduction method, or :data:`MAIN` for each MFLMR variant.
    elimination : str
        ``"truncate"`` or ``"spa"``.
    key : str
        ``"r2"`` or ``"acf_within"`` (time domain, per rate), ``"hinf_band_rel"`` or
        ``"hinf_out_rel"`` (in-band and above-band error), ``"hsv_gap"`` (order after
        the largest drop of the Hankel singular values among the first 40),
        ``"hsv_tail"`` (σ₁₁/σ₁) or ``"missing"`` (orders without a stable model).
    order : int or None
        The order; ``None`` with ``threshold``: the lowest order from which every larger
        computed order meets it.
    threshold : float or None
        Threshold of a lowest-order side.
    model : str or None
        Study model, when it differs from the claim's (cross-model comparisons).

    Examples
    --------
    >>> Side("bt", "truncate", "r2", threshold=0.995).lowest
    True
    """

    method: str
    elimination: str
    key: str
    order: int | None = None
    threshold: float | None = None
    model: str | None = None

    @property
    def lowest(self) -> bool:
        """Whether the side is a lowest order.

        Returns
        -------
        bool
            ``True`` when no order is given and a threshold is.

        Examples
        --------
        >>> Side("bt", "truncate", "r2", order=4).lowest
        False
        """
        return self.order is None and self.threshold is not None


@dataclass(frozen=True)
class Claim:
    """One statement of the paper and how ours is measured for it.

    Attributes
    ----------
    source : str
        Where the paper says it (section or figure).
    model : str or None
        ``"modal"`` (Model 1), ``"asjes"`` (Model 2), ``None`` (one row per study model)
        or ``"both"`` (one row, the sides name their models).
    text : str
        The claim, worded for the table.
    kind : {"order", "percentage", "comparison"}
        Which rule judges it.
    paper : tuple of float
        The paper's order or percentage; for a comparison its two values (the side
        claimed better first), or ``()`` when the paper gives no size.
    side : Side
        Ours (order, percentage) or the side claimed better (comparison).
    other : Side or None
        The side claimed worse (comparison).
    tolerance : float
        Percentage claims: points within which the number matches.
    orders : tuple of int
        A comparison over these orders (the sides' own orders are ignored).
    paper_text : str
        How the paper's value is shown (default: from ``paper``).

    References
    ----------
    The paper's Sec. III (Figs 3-6) and Sec. IV.B (Model 1, Model 2, conclusion).

    Examples
    --------
    >>> [c.paper for c in CLAIMS if c.model == "asjes" and c.kind == "order"]
    [(11,), (12,), (10,), (17,)]
    """

    source: str
    model: str | None
    text: str
    kind: str
    paper: tuple[float, ...]
    side: Side
    other: Side | None = None
    tolerance: float = 0.0
    orders: tuple[int, ...] = ()
    paper_text: str = ""


def _order(source: str, model: str | None, text: str, paper: int, side: Side) -> Claim:
    return Claim(source, model, text, "order", (paper,), side)


def _acf(model: str, elim: str, order: int, paper: float) -> Claim:
    name = "SPA" if elim == "spa" else "truncation"
    return Claim(
        "Sec. IV.B",
        model,
        f"acf within ±1.96/√N, {order} states, {name}",
        "percentage",
        (paper,),
        Side(MAIN, elim, "acf_within", order),
        tolerance=ACF_POINTS,
        paper_text=f"{paper:g} %",
    )


def _whiter(source: str, model: str, order: int, spa: float, trunc: float) -> Claim:
    return Claim(
        source,
        model,
        f"SPA's error whiter than truncation's at {order} states (acf share)",
        "comparison",
        (spa, trunc),
        Side(MAIN, "spa", "acf_within", order),
        Side(MAIN, "truncate", "acf_within", order),
        paper_text=f"{spa:g} vs {trunc:g} %",
    )


def _r2(elim: str, thr: float) -> Side:
    return Side(MAIN, elim, "r2", threshold=thr)


CLAIMS: tuple[Claim, ...] = (
    _order(
        "Fig. 3a",
        None,
        "Moore's BT reaches R² near 1 (≥ 0.995) only from 157 states",
        157,
        Side("bt", "truncate", "r2", threshold=0.995),
    ),
    _order(
        "Fig. 3b",
        None,
        "Gawronski-Juang reaches R² near 1 (≥ 0.995) only at 35 states",
        35,
        Side("flbt", "truncate", "r2", threshold=0.995),
    ),
    Claim(
        "Fig. 3b",
        None,
        "Gawronski-Juang's second best: 11 states with R² 0.965",
        "percentage",
        (96.5,),
        Side("flbt", "truncate", "r2", 11),
        tolerance=R2_POINTS,
        paper_text="R² 0.965",
    ),
    Claim(
        "Fig. 3",
        None,
        "Gawronski-Juang fails at most orders (none above 40), Moore's BT at none",
        "comparison",
        (),
        Side("bt", "truncate", "missing"),
        Side("flbt", "truncate", "missing"),
        paper_text="0 vs most",
    ),
    Claim(
        "Figs 4b, 5b",
        None,
        "MFLMR more accurate than Gawronski-Juang at 11 states (R²)",
        "comparison",
        (99.5, 96.5),
        Side(MAIN, "truncate", "r2", 11),
        Side("flbt", "truncate", "r2", 11),
        paper_text="≥ 0.995 vs 0.965",
    ),
    Claim(
        "Fig. 5a",
        None,
        "MFLMR needs fewer states than Moore's BT for R² ≥ 0.995 (truncation)",
        "comparison",
        (10, 157),
        _r2("truncate", 0.995),
        Side("bt", "truncate", "r2", threshold=0.995),
        paper_text="10 vs 157",
    ),
    Claim(
        "Fig. 5a",
        None,
        "MFLMR needs fewer states than Gawronski-Juang for R² ≥ 0.995 (truncation)",
        "comparison",
        (10, 35),
        _r2("truncate", 0.995),
        Side("flbt", "truncate", "r2", threshold=0.995),
        paper_text="10 vs 35",
    ),
    _order(
        "Fig. 6",
        None,
        "MFLMR's Hankel singular values drop after the first ten (largest σₖ/σₖ₊₁)",
        10,
        Side(MAIN, "truncate", "hsv_gap"),
    ),
    Claim(
        "Fig. 6",
        None,
        "MFLMR's Hankel singular values closer to zero than Moore's (σ₁₁/σ₁)",
        "comparison",
        (),
        Side(MAIN, "truncate", "hsv_tail"),
        Side("bt", "truncate", "hsv_tail"),
        paper_text="“closer to zero”",
    ),
    _order(
        "Sec. IV.B.1",
        "modal",
        "R² > 0.9995 down to 4 states, truncation",
        4,
        _r2("truncate", 0.9995),
    ),
    _order("Sec. IV.B.1", "modal", "R² > 0.9995 down to 4 states, SPA", 4, _r2("spa", 0.9995)),
    _order(
        "Sec. IV.B.1", "modal", "R² > 0.995 down to 2 states, truncation", 2, _r2("truncate", 0.995)
    ),
    _order("Sec. IV.B.1", "modal", "R² > 0.995 down to 2 states, SPA", 2, _r2("spa", 0.995)),
    _acf("modal", "truncate", 20, 58.16),
    _acf("modal", "truncate", 10, 57.93),
    _acf("modal", "spa", 20, 98.28),
    _acf("modal", "spa", 10, 98.55),
    _whiter("Fig. 9", "modal", 20, 98.28, 58.16),
    _whiter("Fig. 10", "modal", 10, 98.55, 57.93),
    Claim(
        "Sec. IV.B.1",
        "modal",
        "SPA's error whiter than truncation's down to 4 states (acf share, orders 4-20)",
        "comparison",
        (),
        Side(MAIN, "spa", "acf_within"),
        Side(MAIN, "truncate", "acf_within"),
        orders=tuple(range(4, 21)),
        paper_text="“similar results”",
    ),
    Claim(
        "Fig. 11",
        "modal",
        "SPA at 10 states degrades above the band where 20 states do not (above-band error)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_out_rel", 20),
        Side(MAIN, "spa", "hinf_out_rel", 10),
        paper_text="visible",
    ),
    Claim(
        "Fig. 12",
        "modal",
        "truncation at 10 states deviates in the band where SPA does not (in-band error)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_band_rel", 10),
        Side(MAIN, "truncate", "hinf_band_rel", 10),
        paper_text="visible",
    ),
    Claim(
        "Fig. 13",
        "modal",
        "SPA at 5 states does not follow above the band (above-band error, against 20)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_out_rel", 20),
        Side(MAIN, "spa", "hinf_out_rel", 5),
        paper_text="visible",
    ),
    Claim(
        "Fig. 13",
        "modal",
        "SPA at 2 states does not follow above the band (above-band error, against 20)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_out_rel", 20),
        Side(MAIN, "spa", "hinf_out_rel", 2),
        paper_text="visible",
    ),
    Claim(
        "Sec. IV.B.1",
        "modal",
        "SPA better than truncation in the frequency domain (in-band error, orders 2-20)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_band_rel"),
        Side(MAIN, "truncate", "hinf_band_rel"),
        orders=tuple(range(2, 21)),
        paper_text="“better”",
    ),
    Claim(
        "Sec. IV.B.1",
        "modal",
        "SPA better than truncation in the time domain (R², orders 2-20)",
        "comparison",
        (),
        Side(MAIN, "spa", "r2"),
        Side(MAIN, "truncate", "r2"),
        orders=tuple(range(2, 21)),
        paper_text="“better”",
    ),
    _order("Sec. IV.B.2", "asjes", "R² ≥ 0.995 down to 11 states, SPA", 11, _r2("spa", 0.995)),
    _order(
        "Sec. IV.B.2",
        "asjes",
        f"perfect R² (≥ {PERFECT_R2:g}) from 12 states, SPA",
        12,
        _r2("spa", PERFECT_R2),
    ),
    _order(
        "Sec. IV.B.2",
        "asjes",
        "R² ≥ 0.995 down to 10 states, truncation",
        10,
        _r2("truncate", 0.995),
    ),
    _order(
        "Sec. IV.B.2",
        "asjes",
        f"perfect R² (≥ {PERFECT_R2:g}) from 17 states, truncation",
        17,
        _r2("truncate", PERFECT_R2),
    ),
    Claim(
        "Sec. IV.B.2",
        "asjes",
        "more states needed for perfect R² without SPA",
        "comparison",
        (12, 17),
        _r2("spa", PERFECT_R2),
        _r2("truncate", PERFECT_R2),
        paper_text="12 vs 17",
    ),
    _acf("asjes", "truncate", 20, 81.5),
    _acf("asjes", "spa", 20, 96.86),
    _whiter("Fig. 14", "asjes", 20, 96.86, 81.5),
    Claim(
        "Fig. 15",
        "asjes",
        "SPA at 12 and 20 states closer to the true PSD than truncation (in-band error)",
        "comparison",
        (),
        Side(MAIN, "spa", "hinf_band_rel"),
        Side(MAIN, "truncate", "hinf_band_rel"),
        orders=(12, 20),
        paper_text="“beneficial”",
    ),
    Claim(
        "Sec. IV.B",
        "both",
        "Model 1 reduces further than Model 2 (R² ≥ 0.995, SPA)",
        "comparison",
        (2, 11),
        Side(MAIN, "spa", "r2", threshold=0.995, model="modal"),
        Side(MAIN, "spa", "r2", threshold=0.995, model="asjes"),
        paper_text="2 vs 11",
    ),
)


RULES = (
    "Order claims (the lowest order meeting an R² threshold, the order of a Hankel "
    "singular value drop): “reproduced” when our order is within ±1 of the paper's, else "
    "“easier here” (fewer states) or “harder here” (more), with the factor.",
    "Percentage claims: “number matches” when our share is within "
    f"±{ACF_POINTS:g} percentage points of the paper's (±{R2_POINTS:g} for an R² value, "
    "read as a percentage), else the difference. Separately, for an autocorrelation "
    "share, the error is “white” or “not white” by the Ljung-Box test over the first "
    "lags at the paper's rate (white when p ≥ "
    f"{LJUNG_LEVEL:g}). The two differ because the paper's share counts all lags "
    "1..N-1, where the autocorrelation estimate shrinks towards zero, so a share near "
    "100 % does not mean a white error; Ljung-Box weighs the first lags, where a "
    "non-white error shows.",
    "Comparison claims (A better than B): “same direction, size x of the paper's” or "
    "“reversed”. The effect is the difference in percentage points for shares (acf, "
    "R²) and the logarithm of the factor for orders and errors (a factor 2 here against "
    "4 in the paper is size 0.5); where the paper states a direction without a number, "
    "“same direction (the paper gives no size)”. Over a range of orders the verdict "
    "counts the orders in each direction. For autocorrelation comparisons the last "
    "column compares the Ljung-Box statistics Q (smaller is whiter) and gives each "
    "side's whiteness and p-value.",
    "Each rule is applied to every column: both MFLMR readings (`mflmr`, the source's; "
    "`mflmr-paper`, the paper's literal step 6) and both sampling rates.",
    "In-band and above-band errors are the exact H∞ norms of G − Gr over the 0-150 Hz "
    "band and above it, relative to the full model's over the same range: at every "
    "frequency the amplitude spectra (the square roots of the PSDs under unit white "
    "inputs) of the full and reduced models differ by at most that share of the full "
    "model's peak. They are frequency-domain numbers, the same at every sampling rate.",
)


def _rows_of(result: StudyResult, model: str) -> list[dict[str, Any]]:
    for m in result.models:
        if m.damping == model:
            return m.rows
    return []


def _hsv(result: StudyResult, model: str, method: str) -> np.ndarray | None:
    for m in result.models:
        if m.damping == model:
            s = m.hsv.get(method)
            return None if s is None else np.sort(np.abs(np.asarray(s, float)))[::-1]
    return None


def _measure(
    result: StudyResult, model: str, side: Side, method: str, rate: float, order: int | None = None
) -> float:
    """Our value of one side at one rate (orders as floats, shares in per cent)."""
    cfg = result.config
    model = side.model or model
    meth = method if side.method == MAIN else side.method
    rows = _rows_of(result, model)
    order = side.order if order is None else order
    key = side.key
    per_rate = key in ("r2", "acf_within")
    if rate != cfg.rate_hz:
        if not per_rate:
            return math.nan
        key = f"{key}_{rate_key(rate)}"
    if side.key == "missing":
        sel = [r for r in rows if r["method"] == meth and r["elimination"] == side.elimination]
        return float(sum(r["stable"] is not True for r in sel)) if sel else math.nan
    if side.key in ("hsv_gap", "hsv_tail"):
        s = _hsv(result, model, meth)
        if s is None or s.size < 12 or s[0] <= 0:
            return math.nan
        if side.key == "hsv_tail":
            return float(s[10] / s[0])
        head = s[: min(41, s.size)]
        with np.errstate(divide="ignore"):
            ratio = head[:-1] / head[1:]
        return float(np.argmax(ratio) + 1)
    if order is None:
        low = lowest_order(rows, meth, side.elimination, key, side.threshold)
        return math.nan if low is None else float(low)
    v = row_value(rows, meth, side.elimination, order, key)
    return 100 * v if per_rate else v


def _fmt(side: Side, v: float) -> str:
    if not np.isfinite(v):
        return "–"
    if side.lowest or side.key in ("hsv_gap", "missing"):
        return f"{v:.0f}"
    if side.key == "r2":
        return f"{v / 100:.4f}"
    if side.key == "acf_within":
        return f"{v:.2f} %"
    return f"{v:.3g}"


def _ljung(result: StudyResult, model: str, claim: Claim, method: str) -> str:
    """The whiteness column: Ljung-Box verdicts of the claim's models at the paper's rate."""
    rows = _rows_of(result, model)
    side, other = claim.side, claim.other
    if side.key != "acf_within":
        return ""

    def get(s: Side, k: int, key: str) -> float:
        meth = method if s.method == MAIN else s.method
        return row_value(rows, meth, s.elimination, k, key)

    if claim.kind == "percentage":
        return whiteness(get(side, side.order, "ljung_p"))
    if claim.orders:
        q = [(get(side, k, "ljung_q"), get(other, k, "ljung_q")) for k in claim.orders]
        eff = [math.log(b / a) if a > 0 and b > 0 else math.nan for a, b in q]
        ps = [get(s, k, "ljung_p") for k in claim.orders for s in (side, other)]
        white = sum(p >= LJUNG_LEVEL for p in ps if np.isfinite(p))
        return f"Q: {range_verdict(eff, claim.orders)}; white: {white} of {len(ps)} models"
    qa, qb = get(side, side.order, "ljung_q"), get(other, other.order, "ljung_q")
    pa, pb = get(side, side.order, "ljung_p"), get(other, other.order, "ljung_p")
    if not (np.isfinite(qa) and np.isfinite(qb)):
        return ""
    word = "same direction" if qa < qb else "reversed"
    white = ["white" if p >= LJUNG_LEVEL else "not white" for p in (pa, pb)]
    return f"Q {qa:.3g} vs {qb:.3g}: {word}; {white[0]} vs {white[1]} (p = {pa:.2g}, {pb:.2g})"


def _cell(result: StudyResult, model: str, claim: Claim, method: str, rate: float) -> str:
    side = claim.side
    if rate != result.config.rate_hz and side.key not in ("r2", "acf_within"):
        return "–"
    if claim.kind == "order":
        v = _measure(result, model, side, method, rate)
        low = int(v) if np.isfinite(v) else None
        return f"{_fmt(side, v)}: {order_verdict(low, int(claim.paper[0]))}"
    if claim.kind == "percentage":
        v = _measure(result, model, side, method, rate)
        return f"{_fmt(side, v)}: {number_verdict(v, claim.paper[0], claim.tolerance)}"
    other = claim.other
    assert other is not None
    if claim.orders:
        a = [_measure(result, model, side, method, rate, k) for k in claim.orders]
        b = [_measure(result, model, other, method, rate, k) for k in claim.orders]
        if not any(np.isfinite(x) for x in a):
            return "–"
        eff = [effect(side.key, x, y) for x, y in zip(a, b, strict=True)]
        return range_verdict(eff, claim.orders)
    a = _measure(result, model, side, method, rate)
    b = _measure(result, model, other, method, rate)
    if not (np.isfinite(a) or np.isfinite(b)):
        return "–"
    ours = effect(side.key, a, b, side.lowest)
    paper = effect(side.key, *claim.paper, side.lowest) if claim.paper else None
    return f"{_fmt(side, a)} vs {_fmt(other, b)}: {comparison_verdict(ours, paper)}"


def _uses_main(claim: Claim) -> bool:
    return claim.side.method == MAIN or (claim.other is not None and claim.other.method == MAIN)


def paper_table(result: StudyResult) -> list[list[str]]:
    """Every claim of the paper beside ours, with its verdict in every column.

    One row per claim, study model and (for MFLMR claims) each method of
    :data:`PAPER_METHODS` that ran; one column per sampling rate (value and verdict) and
    one for the Ljung-Box whiteness at the paper's rate. Claims whose model did not run
    are left out.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study` (with ``hsv`` for the Fig. 6 claims).

    Returns
    -------
    list of list of str
        A header row, then one row per claim, model and method.

    References
    ----------
    The paper's Sec. III (Figs 3-6), Sec. IV.B and eqs 6, 22-24 (the metrics).

    Examples
    --------
    Hand-made rows where R² ≥ 0.995 holds from order 5 on (Model 2, SPA):

    >>> from wingrom.study import ModelResult, StudyConfig, StudyResult
    >>> cfg = StudyConfig(models=("asjes",), methods=("mflmr",), orders=tuple(range(1, 13)),
    ...                   extra_rates_hz=())
    >>> rows = [dict(model="asjes", method="mflmr", elimination="spa", order=k, stable=True,
    ...              r2=0.999 if k >= 5 else 0.9) for k in range(1, 13)]
    >>> res = StudyResult(cfg, [ModelResult("asjes", 182, rows=rows)], None, 0.0)
    >>> table = paper_table(res)
    >>> table[0][-2:]
    ['ours @100 Hz', 'whiteness (Ljung-Box, 100 Hz)']
    >>> [r[-2] for r in table if r[2] == "R² ≥ 0.995 down to 11 states, SPA"]
    ['5: easier here (2.2× fewer)']
    """
    cfg = result.config
    rates = [cfg.rate_hz, *cfg.extra_rates_hz]
    ran = [m.damping for m in result.models]
    mains = [m for m in PAPER_METHODS if m in cfg.methods]
    head = ["source", "model", "claim", "kind", "method", "paper"]
    head += [f"ours @{r:g} Hz" for r in rates]
    head.append(f"whiteness (Ljung-Box, {cfg.rate_hz:g} Hz)")
    table = [head]
    for c in CLAIMS:
        if c.model == "both":
            models = ["modal"] if {"modal", "asjes"} <= set(ran) else []
        else:
            models = ran if c.model is None else [c.model] if c.model in ran else []
        methods = mains if _uses_main(c) else [c.side.method]
        for model in models:
            for meth in methods:
                needed = {s.method for s in (c.side, c.other) if s is not None} - {MAIN}
                if not needed <= set(cfg.methods):
                    continue
                label = (
                    "1 vs 2"
                    if c.model == "both"
                    else {"modal": "1", "asjes": "2"}.get(model, model)
                )
                paper = c.paper_text or f"{c.paper[0]:g}"
                shown = (
                    meth
                    if _uses_main(c)
                    else " / ".join(
                        dict.fromkeys(x.method for x in (c.side, c.other) if x is not None)
                    )
                )
                line = [c.source, label, c.text, c.kind, shown, paper]
                line += [_cell(result, model, c, meth, r) for r in rates]
                line.append(_ljung(result, model, c, meth))
                table.append(line)
    return table


def psd_table(result: StudyResult) -> list[list[str]]:
    """In-band and above-band errors of the orders the paper's PSD figures name.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.

    Returns
    -------
    list of list of str
        A header row, then one row per model, method, elimination and order (Model 1:
        20, 10, 5, 2 states, Figs 11-13; Model 2: 20 and 12, Fig. 15).

    References
    ----------
    The paper's Figs 11-13 and 15.

    Examples
    --------
    >>> from wingrom.study import StudyConfig, StudyResult
    >>> psd_table(StudyResult(StudyConfig(), [], None, 0.0))[0][-2:]
    ['in-band error', 'above-band error']
    """
    named = {"modal": (20, 10, 5, 2), "asjes": (20, 12)}
    mains = [m for m in PAPER_METHODS if m in result.config.methods]
    table = [["model", "method", "elimination", "order", "in-band error", "above-band error"]]
    for m in result.models:
        for meth in mains:
            for elim in ("spa", "truncate"):
                for k in named.get(m.damping, ()):
                    a = row_value(m.rows, meth, elim, k, "hinf_band_rel")
                    b = row_value(m.rows, meth, elim, k, "hinf_out_rel")
                    if np.isfinite(a) or np.isfinite(b):
                        label = {"modal": "1", "asjes": "2"}.get(m.damping, m.damping)
                        table.append([label, meth, elim, str(k), f"{a:.3g}", f"{b:.3g}"])
    return table
