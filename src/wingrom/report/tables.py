"""The report's tables, computed from the study's rows (never typed in).

The paper's claims and their verdicts are in :mod:`wingrom.report.paper`; this module
holds the per-method summary, the notes and the helpers both read the rows with.
"""

from __future__ import annotations

from ..reduction import registry
from ..study.results import StudyResult, rate_key
from .paper import LJUNG_LEVEL, lowest_order
from .study_figures import _combos


def summary_table(result: StudyResult) -> list[list[str]]:
    """Lowest order per method with R² ≥ 0.995 and with acf_within ≥ 95 %, per rate.

    "Lowest" is the paper's reading: the lowest order from which every computed order up
    to the largest meets the threshold.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.

    Returns
    -------
    list of list of str
        A header row, then one row per model, method and elimination.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> summary_table(result)[0][:4]
    ['model', 'method', 'elim', 'stable orders']
    """
    cfg = result.config
    extra = [rate_key(r) for r in cfg.extra_rates_hz]
    lags = cfg.acf_max_lag
    head = ["model", "method", "elim", "stable orders", "R²≥0.995", "acf≥95 %"]
    head += [f"acf{lags}≥95 %", "Ljung-Box p≥0.05"]
    for k in extra:
        head += [f"R²≥0.995 @{k}", f"acf≥95 % @{k}"]
    table = [head]
    for m in result.models:
        rows = m.rows
        for meth, elim in _combos(rows):
            sel = [r for r in rows if r["method"] == meth and r["elimination"] == elim]
            stable = sum(r["stable"] is True for r in sel)
            computed = sum(r["stable"] in (True, False) for r in sel)
            line = [
                m.damping,
                meth,
                elim,
                f"{stable}/{computed}",
                str(lowest_order(rows, meth, elim, "r2", 0.995) or "–"),
                str(lowest_order(rows, meth, elim, "acf_within", 0.95) or "–"),
                str(lowest_order(rows, meth, elim, "acf_within_l", 0.95) or "–"),
                str(lowest_order(rows, meth, elim, "ljung_p", LJUNG_LEVEL) or "–"),
            ]
            for k in extra:
                line.append(str(lowest_order(rows, meth, elim, f"r2_{k}", 0.995) or "–"))
                line.append(str(lowest_order(rows, meth, elim, f"acf_within_{k}", 0.95) or "–"))
            table.append(line)
    return table


def stability_statement(result: StudyResult) -> str:
    """One sentence per model and method: how many reduced models are stable.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.

    Returns
    -------
    str
        The statement, with which methods are stable by theory.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> stability_statement(result).startswith("modal/")
    True
    """
    parts = []
    methods = result.config.methods
    for m in result.models:
        for meth in methods:
            sel = [r for r in m.rows if r["method"] == meth]
            if not sel:
                continue
            computed = [r for r in sel if r["stable"] in (True, False)]
            stable = sum(r["stable"] is True for r in computed)
            parts.append(f"{m.damping}/{meth}: {stable} of {len(computed)} reduced models stable")
    promised = [m for m in methods if registry.METHODS[m].stable]
    others = [m for m in methods if not registry.METHODS[m].stable]
    return "; ".join(parts) + (
        f" (stable by theory: {', '.join(promised) or 'none'}, a balanced one wherever the "
        f"order does not cut a cluster of equal HSVs; no guarantee: {', '.join(others) or 'none'}"
        "; see docs/reduction.md)"
    )


def explanations(result: StudyResult) -> list[str]:
    """How to read the two tables (printed above them in both reports).

    Parameters
    ----------
    result : StudyResult
        The study (its config gives the lag count).

    Returns
    -------
    list of str
        One sentence per point.

    Examples
    --------
    >>> from wingrom.study import StudyConfig, StudyResult
    >>> lines = explanations(StudyResult(StudyConfig(), [], None, 0.0))
    >>> "truncation / singular-perturbation" in lines[0]
    True
    """
    cfg = result.config
    lags = cfg.acf_max_lag
    return [
        "Orders such as “9 / 11” are the truncation / singular-perturbation (SPA) results, "
        "in that order; “–” means the threshold is never met for good.",
        "“Lowest order” is the lowest order from which every larger computed order meets "
        "the threshold: an order that is unstable or misses the threshold ends the run, so "
        "a single lucky order does not count. Orders that were not computed (above the "
        "numerically minimal order) are skipped.",
        "The verdicts of the paper's table follow one rule per kind of claim, stated above it.",
        "acf (the paper's eqs 22-24) is the share of ALL lags 1..N-1 inside ±1.96/√N. It "
        "passes useless models (the sum behind a large lag has few terms and shrinks to "
        "zero), so the report's whiteness verdicts rest instead on the first "
        f"{lags} lags (acf{lags}, MATLAB resid's default) and on the Ljung-Box test over "
        f"the same lags: the error counts as white when its p-value is at least "
        f"{LJUNG_LEVEL:g}. The paper's acf numbers are still given, as the paper's metric.",
        "“stable orders” counts the stable reduced models among those computed. “study "
        "time” is the wall-clock time of the run (simulations, reductions, scores and "
        "study.csv, series.npz), without drawing the figures and this report; the command "
        "prints the same number.",
    ]


def notes(result: StudyResult) -> list[str]:
    """The report's notes: how our setup differs from the paper's and how to read each column.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.

    Returns
    -------
    list of str
        One paragraph per note.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> notes(result)[0][:40]
    "The wing is wingrom's own 28-state strip"
    """
    cfg = result.config
    n = result.models[0].n
    out = [
        f"The wing is wingrom's own {n}-state strip-theory model of the paper's geometry "
        "(Wing.paper, docs/wing.md), not the Proteus matrices of the paper, which are not "
        "published: orders and percentages are comparable in kind, not digit for digit.",
        f"At the paper's {cfg.rate_hz:g} Hz the record cannot see the {cfg.band_hz[0]:g}-"
        f"{cfg.band_hz[1]:g} Hz band above its Nyquist frequency {cfg.rate_hz / 2:g} Hz: "
        "the response between those frequencies is aliased into the record and the "
        "time-domain metrics test only the first part of the band. The columns at "
        + ", ".join(f"{r:g} Hz" for r in cfg.extra_rates_hz)
        + " repeat the metrics on a record that resolves the whole band.",
        "acf_within counts every lag 1..N-1 as the paper does (eqs 22-24). The sum behind "
        "R_ee(τ) has N-τ terms, so at large lags it shrinks towards zero and the share "
        "inside ±1.96/√N exceeds 95 % even for a non-white error; the acf_within_l column "
        f"of study.csv uses the first {cfg.acf_max_lag} lags (Ljung's whiteness test).",
        "R² is the squared Pearson correlation (eq 6), blind to gain and offset errors; "
        "study.csv also has r2_det, the coefficient of determination, which is not.",
        "Singular perturbation (eq 20) changes D: with white-noise force inputs the SPA "
        "model passes D·u straight to the output, a white component of the error that the "
        "full model does not have (the flat floor in the PSD figures). It raises "
        "acf_within without improving the fit, and lowers R² at the lowest orders.",
        "hinf_band and hinf_out are exact H∞ norms of G − Gr over the band and its "
        "complement (level-set method), not grid maxima.",
        "series.npz keeps the responses the figures draw: the full model at "
        "every rate and the main method at the figure orders. Any other response is "
        "recomputed exactly from config.toml (same seed): wingrom.simulate of the reduced "
        "model on wingrom.study.models.excitation(cfg, sys, rate, cfg.seed + k) for the "
        "k-th rate (k = 0 at the paper's rate).",
        "Orders above a Balancer's numerically minimal order (HSVs below n·eps·σ_1) and "
        "modal orders that would split a complex pair are not computed (grey dots); "
        "unstable models are marked with red crosses and score nothing.",
    ]
    return out
