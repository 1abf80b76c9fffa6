"""The study's figures (paper Figs 3-15) as PNG and SVG, from a study result.

Figures are drawn on :class:`matplotlib.figure.Figure` objects directly, never
through ``pyplot``, so wingrom never changes the user's matplotlib backend.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.ticker import MaxNLocator

from .. import metrics
from ..study.results import MODEL_LABEL, StudyResult, rate_key
from .figures import (
    FIGURE_SIZE,
    FigurePool,
    _subplots,
    fixed_margins,
    log_ticks,
    method_color,
    save_figure,
    symlog_labels,
)
from .paper import PAPER_METHODS


def _rows(result: StudyResult, model: str) -> list[dict[str, Any]]:
    return [r for r in result.rows if r["model"] == model]


def _combos(rows: Iterable[dict[str, Any]]) -> list[tuple[str, str]]:
    seen: list[tuple[str, str]] = []
    for r in rows:
        key = (r["method"], r["elimination"])
        if key not in seen:
            seen.append(key)
    return seen


def fig_r2(result: StudyResult, model: str, out: Path, *, pool: FigurePool | None = None) -> Path:
    """R^2 per order for every method and elimination (paper Figs 3 and 5).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    model : {"modal", "asjes"}
        The study model.
    out : pathlib.Path
        Output folder (must exist).
    pool : FigurePool, optional
        Where a figure of the same layout drawn before is taken from (a new figure
        if omitted).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster only: no SVG).

    References
    ----------
    The paper's eq 6 (R^2) and Figs 3, 5.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_r2(result, "modal", result.out).name
    'r2_modal.png'
    """
    rows = _rows(result, model)
    combos = _combos(rows)
    fig, axes = (pool or FigurePool()).subplots(
        "r2", len(combos), 1, figsize=(9.0, 1.3 * len(combos) + 1.0), sharex=True
    )
    axes = np.atleast_1d(axes)
    # 1 - R² on a log axis: the paper's thresholds 0.995 and 0.9995 are 5e-3 and 5e-4
    vals = np.array([1.0 - r["r2"] for r in rows if np.isfinite(r["r2"])], dtype=float)
    pos = vals[vals > 0]
    lo = max(float(pos.min()) / 3 if pos.size else 1e-6, 1e-12)
    marks = lo * 1.6  # where unstable / not computed orders are marked, below the data
    for ax, (meth, elim) in zip(axes, combos, strict=True):
        sel = [r for r in rows if r["method"] == meth and r["elimination"] == elim]
        orders = np.array([r["order"] for r in sel])
        miss = np.array([1.0 - r["r2"] for r in sel], dtype=float)
        ok = np.isfinite(miss)
        ax.semilogy(
            orders[ok], np.maximum(miss[ok], lo), "o-", ms=2.5, lw=0.8, color=method_color(meth)
        )
        bad = [r["order"] for r in sel if r["stable"] is False]
        skipped = [r["order"] for r in sel if r["stable"] not in (True, False)]
        if bad:
            ax.plot(bad, np.full(len(bad), marks), "x", color="crimson", label="unstable")
        if skipped:
            ax.plot(skipped, np.full(len(skipped), marks), ".", color="0.5", label="not computed")
        ax.axhline(5e-3, color="k", lw=0.7, ls=":", label="R² = 0.995")
        ax.axhline(5e-4, color="k", lw=0.7, ls="--", label="R² = 0.9995")
        ax.set_ylim(lo, 1.5)
        log_ticks(ax, labels=4)
        ax.set_ylabel("1 − R²", fontsize=8)
        ax.set_title(f"{meth} / {elim}", fontsize=8, loc="left", pad=2, y=1.0)
        ax.grid(True, which="major", axis="y", alpha=0.3)
    # orders are whole numbers; the shared order axis is drawn under the bottom panel
    # only, and its label is the figure's, so no panel measures its siblings' ticks
    axes[-1].xaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
    for ax in axes[:-1]:
        ax.xaxis.set_visible(False)
    axes[0].legend(loc="upper right", fontsize=7, frameon=False, ncol=4)
    fig.supxlabel("reduced order", fontsize=10)
    fig.suptitle(
        f"1 − R² of tip heave vs order, {MODEL_LABEL[model]}, {result.config.rate_hz:g} Hz "
        "(lower is better)",
        fontsize=10,
    )
    fixed_margins(fig, top=0.55, hspace=0.3)
    return save_figure(fig, out, f"r2_{model}", vector=False)


def fig_band_errors(
    result: StudyResult, model: str, out: Path, *, pool: FigurePool | None = None
) -> Path:
    """Exact relative in-band and out-of-band H-infinity errors per order.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    model : {"modal", "asjes"}
        The study model.
    out : pathlib.Path
        Output folder (must exist).
    pool : FigurePool, optional
        Where a figure of the same layout drawn before is taken from (a new figure
        if omitted).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster only: no SVG).

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_band_errors(result, "modal", result.out).name
    'band_errors_modal.png'
    """
    rows = _rows(result, model)
    fig, axes = (pool or FigurePool()).subplots(
        "band_errors", 1, 2, figsize=FIGURE_SIZE, sharey=True
    )
    for meth, elim in _combos(rows):
        sel = [r for r in rows if r["method"] == meth and r["elimination"] == elim]
        o = np.array([r["order"] for r in sel])
        for ax, key in zip(axes, ("hinf_band_rel", "hinf_out_rel"), strict=True):
            v = np.array([r[key] for r in sel], dtype=float)
            ax.semilogy(
                o,
                v,
                ls="-" if elim in ("truncate", "galerkin", "interpolation") else "--",
                color=method_color(meth),
                label=f"{meth}/{elim}",
                lw=1.0,
            )
    lo, hi = result.config.band_hz
    axes[0].set_title(f"in band {lo:g}-{hi:g} Hz", fontsize=9, y=1.0)
    axes[1].set_title("out of band", fontsize=9, y=1.0)
    axes[0].set_ylabel("‖G − Gr‖∞ / ‖G‖∞ (same range)")
    for ax in axes:
        ax.set_xlabel("reduced order")
        ax.xaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
        log_ticks(ax, minor_grid=0.3)
        ax.grid(True, which="major", alpha=0.3)
    axes[1].legend(fontsize=6, ncol=2)
    fig.suptitle(MODEL_LABEL[model], fontsize=10)
    fixed_margins(fig, top=0.6, wspace=0.2)
    return save_figure(fig, out, f"band_errors_{model}", vector=False)


def fig_hsv(result: StudyResult, out: Path) -> Path:
    """Hankel singular values of every Gramian pair (paper Fig. 6).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    out : pathlib.Path
        Output folder (must exist).

    Returns
    -------
    pathlib.Path
        The PNG file (an SVG is written beside it).

    References
    ----------
    The paper's Fig. 6.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_hsv(result, result.out).name
    'hsv.png'
    """
    fig, axes = _subplots(1, len(result.models), figsize=FIGURE_SIZE, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, m in zip(axes, result.models, strict=True):
        for meth, s in m.hsv.items():
            ax.semilogy(
                np.arange(1, s.size + 1),
                s / s[0],
                ".-",
                ms=3,
                lw=0.8,
                label=meth,
                color=method_color(meth),
            )
        ax.set_title(MODEL_LABEL[m.damping], fontsize=9, y=1.0)
        ax.set_xlabel("index")
        ax.xaxis.set_major_locator(MaxNLocator(nbins=6, integer=True))
    for ax in axes:
        log_ticks(ax, minor_grid=0.3)
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("σ_k / σ_1")
    axes[0].legend(fontsize=7)
    fixed_margins(fig, top=0.35, wspace=0.2)
    return save_figure(fig, out, "hsv")


def _pick(result: StudyResult, model: str, method: str, elim: str, rate: float) -> dict[int, Any]:
    m = next(x for x in result.models if x.damping == model)
    got = {}
    for r in result.config.paper_orders:
        key = f"{method}/{elim}/{r}/{rate_key(rate)}"
        if key in m.series:
            got[r] = m.series[key]
    return got


def _main_method(result: StudyResult) -> str:
    meths = result.config.methods
    return next((m for m in PAPER_METHODS if m in meths), meths[0])


def fig_time(result: StudyResult, model: str, out: Path, *, pool: FigurePool | None = None) -> Path:
    """Tip heave of the full and reduced models, and true-vs-reduced scatter (Fig. 4).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    model : {"modal", "asjes"}
        The study model.
    out : pathlib.Path
        Output folder (must exist).
    pool : FigurePool, optional
        Where a figure of the same layout drawn before is taken from (a new figure
        if omitted).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster of many points: no SVG).

    References
    ----------
    The paper's Fig. 4.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_time(result, "modal", result.out).name
    'time_modal.png'
    """
    m = next(x for x in result.models if x.damping == model)
    meth = _main_method(result)
    elim = "spa" if "spa" in result.config.eliminations else result.config.eliminations[0]
    rate = result.config.rate_hz
    yt = m.series[f"full/{rate_key(rate)}"][:, 0]
    t = np.arange(yt.size) / rate
    reds = _pick(result, model, meth, elim, rate)
    fig, (a1, a2) = (pool or FigurePool()).subplots(
        "time", 1, 2, figsize=FIGURE_SIZE, gridspec_kw={"width_ratios": [2, 1]}
    )
    win = t <= min(10.0, t[-1])
    a1.plot(t[win], yt[win] * 1e3, "k", lw=1.2, label=f"full ({m.n} states)")
    # the lowest order strays furthest: drawn first, so the better orders stay visible on top
    for r, y in sorted(reds.items()):
        a1.plot(t[win], y[win, 0] * 1e3, lw=0.8, label=f"{meth}/{elim} r={r}")
        a2.plot(yt * 1e3, y[:, 0] * 1e3, ".", ms=1.5, alpha=0.5, label=f"r={r}")
    lim = np.max(np.abs(yt)) * 1e3
    a2.plot([-lim, lim], [-lim, lim], "k", lw=0.6)
    for ax in (a1, a2):
        ax.locator_params(nbins=5)
    a1.set_xlabel("t (s)")
    a1.set_ylabel("tip heave (mm)")
    a2.set_xlabel("full (mm)")
    a2.set_ylabel("reduced (mm)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7, markerscale=5)
    fig.suptitle(f"{MODEL_LABEL[model]}, {rate:g} Hz", fontsize=10)
    fixed_margins(fig, left=0.75, top=0.4, wspace=0.85)
    return save_figure(fig, out, f"time_{model}", vector=False)


def fig_acf(
    result: StudyResult,
    model: str,
    out: Path,
    rate: float | None = None,
    *,
    pool: FigurePool | None = None,
) -> Path:
    """Normalised error autocorrelation with the 95 % bound (Figs 9, 10, 14).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    model : {"modal", "asjes"}
        The study model.
    out : pathlib.Path
        Output folder (must exist).
    rate : float, optional
        Sample rate of the record (default the paper's ``rate_hz``).
    pool : FigurePool, optional
        Where a figure of the same layout drawn before is taken from (a new figure
        if omitted).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster of many points: no SVG).

    References
    ----------
    The paper's eqs 22-24 and Figs 9, 10, 14.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_acf(result, "modal", result.out).name
    'acf_modal_100hz.png'
    """
    m = next(x for x in result.models if x.damping == model)
    rate = result.config.rate_hz if rate is None else rate
    yt = m.series[f"full/{rate_key(rate)}"]
    meth = _main_method(result)
    orders = sorted(result.config.paper_orders, reverse=True)[:2]
    elims = list(result.config.eliminations)
    fig, axes = (pool or FigurePool()).subplots(
        "acf",
        len(orders),
        len(elims),
        figsize=(9.0, 2.2 * len(orders) + 0.6),
        sharex=True,
        sharey=True,
        squeeze=False,
    )
    for i, r in enumerate(orders):
        for j, elim in enumerate(elims):
            ax = axes[i, j]
            y = _pick(result, model, meth, elim, rate).get(r)
            if y is None:
                ax.text(0.5, 0.5, "not computed / unstable", ha="center", transform=ax.transAxes)
                continue
            ac = metrics.error_autocorrelation(yt[:, 0], y[:, 0])
            lags = result.config.acf_max_lag
            lb = metrics.ljung_box(yt[:, 0], y[:, 0], lags=min(lags, yt.shape[0] - 2))
            # lag 0 is 1 by definition; a log lag axis shows the first lags and the tail
            ax.semilogx(ac.lags[1:], ac.acf[1:], lw=0.6, color=method_color(meth))
            ax.axhline(ac.bound, color="k", ls="--", lw=0.7)
            ax.axhline(-ac.bound, color="k", ls="--", lw=0.7)
            ax.axvspan(1, lags, color="0.9", zorder=0)
            ax.set_ylim(-1.0, 1.0)
            ax.yaxis.set_major_locator(MaxNLocator(nbins=4))
            log_ticks(ax, "x", subs=(2.0, 5.0))
            ax.set_title(
                f"{meth}/{elim}, r={r}: all lags {100 * ac.within:.1f} % within; "
                f"first {lags} {100 * lb.within:.0f} %, Ljung-Box p = {lb.p:.2g}",
                fontsize=7.5,
                # an explicit height spares measuring the axis under the title on each
                # draw (no figure draws above its axes)
                y=1.0,
            )
    fig.supxlabel(
        f"lag (samples, log scale); shaded: the first {result.config.acf_max_lag} lags, "
        "those of the Ljung-Box test",
        fontsize=9,
    )
    for ax in axes[:, 0]:
        ax.set_ylabel("R_ee(τ)/R_ee(0)")
    fig.suptitle(f"Error autocorrelation, {MODEL_LABEL[model]}, {rate:g} Hz", fontsize=10)
    fixed_margins(fig, left=0.75, top=0.6, bottom=0.6, hspace=0.35, wspace=0.2)
    return save_figure(fig, out, f"acf_{model}_{rate_key(rate)}", vector=False)


def fig_psd(result: StudyResult, model: str, out: Path, *, pool: FigurePool | None = None) -> Path:
    """PSD of the full and reduced tip heave, at the paper's rate and a faster one.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    model : {"modal", "asjes"}
        The study model.
    out : pathlib.Path
        Output folder (must exist).
    pool : FigurePool, optional
        Where a figure of the same layout drawn before is taken from (a new figure
        if omitted).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster of many points: no SVG).

    References
    ----------
    The paper's Figs 11-13, 15.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_psd(result, "modal", result.out).name
    'psd_modal.png'
    """
    m = next(x for x in result.models if x.damping == model)
    rates = [result.config.rate_hz, *result.config.extra_rates_hz][:2]
    meth = _main_method(result)
    elim = "spa" if "spa" in result.config.eliminations else result.config.eliminations[0]
    fig, axes = (pool or FigurePool()).subplots(
        "psd", 1, len(rates), figsize=FIGURE_SIZE, squeeze=False
    )
    for ax, rate in zip(axes[0], rates, strict=True):
        yt = m.series[f"full/{rate_key(rate)}"]
        f, P = metrics.psd(yt[:, 0], rate)
        ax.semilogy(f, P[:, 0], "k", lw=1.4, label="full")
        for r, y in sorted(_pick(result, model, meth, elim, rate).items(), reverse=True):
            f, P = metrics.psd(y[:, 0], rate)
            ax.semilogy(f, P[:, 0], lw=0.8, label=f"{meth}/{elim} r={r}")
        ax.axvline(min(result.config.band_hz[1], rate / 2), color="0.5", ls=":", lw=0.8)
        ax.set_title(f"{rate:g} Hz sampling (Nyquist {rate / 2:g} Hz)", fontsize=9, y=1.0)
        ax.set_xlabel("f (Hz)")
        ax.xaxis.set_major_locator(MaxNLocator(nbins=5))
        log_ticks(ax, minor_grid=0.3)
        ax.grid(True, which="major", alpha=0.3)
    axes[0, 0].set_ylabel("PSD (m²/Hz)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"PSD of tip heave, {MODEL_LABEL[model]}", fontsize=10)
    fixed_margins(fig, top=0.6, wspace=0.8)
    return save_figure(fig, out, f"psd_{model}", vector=False)


def fig_poles(result: StudyResult, out: Path) -> Path:
    """Pole maps of the study models (paper Fig. 8).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    out : pathlib.Path
        Output folder (must exist).

    Returns
    -------
    pathlib.Path
        The PNG file (an SVG is written beside it).

    References
    ----------
    The paper's Fig. 8.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_poles(result, result.out).name
    'poles.png'
    """
    fig, ax = _subplots(figsize=FIGURE_SIZE)
    for m, mk in zip(result.models, ("o", "x"), strict=False):
        p = m.poles
        ax.plot(
            p.real, np.abs(p.imag) / (2 * np.pi), mk, ms=4, mfc="none", label=MODEL_LABEL[m.damping]
        )
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("symlog", linthresh=1.0)
    symlog_labels(ax, "x")
    symlog_labels(ax, "y")
    ax.set_xlabel("Re λ (1/s)")
    ax.set_ylabel("|Im λ| / 2π (Hz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fixed_margins(fig, top=0.2)
    return save_figure(fig, out, "poles")


def fig_sparsity(result: StudyResult, out: Path) -> Path:
    """Non-zero pattern of the system matrix A (paper Fig. 7).

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.
    out : pathlib.Path
        Output folder (must exist).

    Returns
    -------
    pathlib.Path
        The PNG file (a raster of many points: no SVG).

    References
    ----------
    The paper's Fig. 7.

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> fig_sparsity(result, result.out).name
    'sparsity.png'
    """
    m = result.models[0]
    fig, ax = _subplots(figsize=(5.0, 5.0))
    ax.spy(m.A, markersize=1.0, color="tab:blue")
    ax.set_title(f"A ({m.n} x {m.n}), {np.count_nonzero(m.A)} non-zeros", fontsize=9)
    fixed_margins(fig, left=0.55, right=0.2, bottom=0.2, top=0.7)
    return save_figure(fig, out, "sparsity", vector=False)
