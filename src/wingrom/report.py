"""Figures (PNG + SVG) and the HTML / Markdown report of a study (paper Figs 3-15).

:func:`write_report` draws the paper's figure set from a :class:`~wingrom.study.StudyResult`
(R^2 per order and method, HSVs, time response and scatter, error autocorrelation,
PSDs, pole maps, the sparsity of A) plus the exact band-error curves, and writes one
self-contained ``report.html`` (figures embedded) and ``report.md``. The paper
comparison is computed from the study's rows, never typed in: where a claim of the
paper does not hold on our wing the table says so and the notes say why.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from . import metrics
from .study import MODEL_LABEL, StudyResult, rate_key

COLORS = {
    "bt": "#1f77b4",
    "flbt": "#9467bd",
    "mflmr": "#d62728",
    "mflmr-seed": "#ff7f0e",
    "bpod": "#8c564b",
    "modal": "#2ca02c",
    "pod": "#7f7f7f",
    "irka": "#17becf",
}
FIGURE_SIZE = (9.0, 4.2)

# The paper's statements (Sec. IV.B), with what they claim about which quantity.
PAPER = {
    "modal": [
        ("lowest order with R² > 0.9995 (MFLMR, both eliminations)", "r2_0.9995", 4),
        ("lowest order with R² > 0.995 (MFLMR, both eliminations)", "r2_0.995", 2),
        ("acf within bound, 20 states, SPA", ("spa", 20), 98.28),
        ("acf within bound, 10 states, SPA", ("spa", 10), 98.55),
        ("acf within bound, 20 states, truncation", ("truncate", 20), 58.16),
        ("acf within bound, 10 states, truncation", ("truncate", 10), 57.93),
    ],
    "asjes": [
        ("lowest order with R² ≥ 0.995, SPA", ("r2_min", "spa"), 11),
        ("lowest order with R² ≥ 0.995, truncation", ("r2_min", "truncate"), 10),
        ("acf within bound, 20 states, SPA", ("spa", 20), 96.86),
        ("acf within bound, 20 states, truncation", ("truncate", 20), 81.5),
    ],
}


def _save(fig: Any, out: Path, name: str) -> Path:
    png = out / f"{name}.png"
    fig.savefig(png, dpi=100)
    fig.savefig(out / f"{name}.svg")
    plt.close(fig)
    return png


def _rows(result: StudyResult, model: str) -> list[dict[str, Any]]:
    return [r for r in result.rows if r["model"] == model]


def _combos(rows: Iterable[dict[str, Any]]) -> list[tuple[str, str]]:
    seen: list[tuple[str, str]] = []
    for r in rows:
        key = (r["method"], r["elimination"])
        if key not in seen:
            seen.append(key)
    return seen


def fig_r2(result: StudyResult, model: str, out: Path) -> Path:
    """R^2 per order for every method and elimination (paper Figs 3 and 5)."""
    rows = _rows(result, model)
    combos = _combos(rows)
    fig, axes = plt.subplots(len(combos), 1, figsize=(9.0, 1.25 * len(combos) + 0.8), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, (meth, elim) in zip(axes, combos, strict=True):
        sel = [r for r in rows if r["method"] == meth and r["elimination"] == elim]
        orders = np.array([r["order"] for r in sel])
        r2 = np.array([r["r2"] for r in sel], dtype=float)
        ok = np.isfinite(r2)
        ax.bar(orders[ok], np.clip(r2[ok], 0, 1), color=COLORS.get(meth, "k"), width=0.8)
        bad = [r["order"] for r in sel if r["stable"] is False]
        skipped = [r["order"] for r in sel if r["stable"] not in (True, False)]
        if bad:
            ax.plot(bad, np.full(len(bad), 0.05), "x", color="crimson", label="unstable")
        if skipped:
            ax.plot(skipped, np.full(len(skipped), 0.05), ".", color="0.5", label="not computed")
        ax.axhline(0.995, color="k", lw=0.6, ls=":")
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("R²", fontsize=8)
        ax.text(0.01, 0.9, f"{meth} / {elim}", transform=ax.transAxes, fontsize=8, va="top")
        if bad or skipped:
            ax.legend(loc="lower right", fontsize=7, frameon=False)
    axes[-1].set_xlabel("reduced order")
    fig.suptitle(f"R² of tip heave vs order, {MODEL_LABEL[model]}, {result.config.rate_hz:g} Hz")
    fig.tight_layout()
    return _save(fig, out, f"r2_{model}")


def fig_band_errors(result: StudyResult, model: str, out: Path) -> Path:
    """Exact relative in-band and out-of-band H-infinity errors per order."""
    rows = _rows(result, model)
    fig, axes = plt.subplots(1, 2, figsize=FIGURE_SIZE, sharey=True)
    for meth, elim in _combos(rows):
        sel = [r for r in rows if r["method"] == meth and r["elimination"] == elim]
        o = np.array([r["order"] for r in sel])
        for ax, key in zip(axes, ("hinf_band_rel", "hinf_out_rel"), strict=True):
            v = np.array([r[key] for r in sel], dtype=float)
            ax.semilogy(
                o,
                v,
                ls="-" if elim in ("truncate", "galerkin", "interpolation") else "--",
                color=COLORS.get(meth, "k"),
                label=f"{meth}/{elim}",
                lw=1.0,
            )
    lo, hi = result.config.band_hz
    axes[0].set_title(f"in band {lo:g}-{hi:g} Hz", fontsize=9)
    axes[1].set_title("out of band", fontsize=9)
    axes[0].set_ylabel("‖G − Gr‖∞ / ‖G‖∞ (same range)")
    for ax in axes:
        ax.set_xlabel("reduced order")
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=6, ncol=2)
    fig.suptitle(MODEL_LABEL[model], fontsize=10)
    fig.tight_layout()
    return _save(fig, out, f"band_errors_{model}")


def fig_hsv(result: StudyResult, out: Path) -> Path:
    """Hankel singular values of every Gramian pair (paper Fig. 6)."""
    fig, axes = plt.subplots(1, len(result.models), figsize=FIGURE_SIZE, sharey=True)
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
                color=COLORS.get(meth, "k"),
            )
        ax.set_title(MODEL_LABEL[m.damping], fontsize=9)
        ax.set_xlabel("index")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("σ_k / σ_1")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out, "hsv")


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
    return "mflmr" if "mflmr" in meths else meths[0]


def fig_time(result: StudyResult, model: str, out: Path) -> Path:
    """Tip heave of the full and reduced models, and true-vs-reduced scatter (Fig. 4)."""
    m = next(x for x in result.models if x.damping == model)
    meth = _main_method(result)
    elim = "spa" if "spa" in result.config.eliminations else result.config.eliminations[0]
    rate = result.config.rate_hz
    yt = m.series[f"full/{rate_key(rate)}"][:, 0]
    t = np.arange(yt.size) / rate
    reds = _pick(result, model, meth, elim, rate)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=FIGURE_SIZE, gridspec_kw={"width_ratios": [2, 1]})
    win = t <= min(10.0, t[-1])
    a1.plot(t[win], yt[win] * 1e3, "k", lw=1.2, label=f"full ({m.n} states)")
    for r, y in sorted(reds.items(), reverse=True):
        a1.plot(t[win], y[win, 0] * 1e3, lw=0.8, label=f"{meth}/{elim} r={r}")
        a2.plot(yt * 1e3, y[:, 0] * 1e3, ".", ms=1.5, label=f"r={r}")
    lim = np.max(np.abs(yt)) * 1e3
    a2.plot([-lim, lim], [-lim, lim], "k", lw=0.6)
    a1.set_xlabel("t (s)")
    a1.set_ylabel("tip heave (mm)")
    a2.set_xlabel("full (mm)")
    a2.set_ylabel("reduced (mm)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7, markerscale=5)
    fig.suptitle(f"{MODEL_LABEL[model]}, {rate:g} Hz", fontsize=10)
    fig.tight_layout()
    return _save(fig, out, f"time_{model}")


def fig_acf(result: StudyResult, model: str, out: Path, rate: float | None = None) -> Path:
    """Normalised error autocorrelation with the 95 % bound (Figs 9, 10, 14)."""
    m = next(x for x in result.models if x.damping == model)
    rate = result.config.rate_hz if rate is None else rate
    yt = m.series[f"full/{rate_key(rate)}"]
    meth = _main_method(result)
    orders = sorted(result.config.paper_orders, reverse=True)[:2]
    elims = list(result.config.eliminations)
    fig, axes = plt.subplots(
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
            ax.plot(ac.lags, ac.acf, lw=0.5, color=COLORS.get(meth, "k"))
            ax.axhline(ac.bound, color="k", ls="--", lw=0.7)
            ax.axhline(-ac.bound, color="k", ls="--", lw=0.7)
            ax.set_ylim(-0.3, 1.0)
            ax.set_title(
                f"{meth}/{elim}, r={r}: {100 * ac.within:.2f} % within ±1.96/√N", fontsize=8
            )
    for ax in axes[-1]:
        ax.set_xlabel("lag (samples)")
    for ax in axes[:, 0]:
        ax.set_ylabel("R_ee(τ)/R_ee(0)")
    fig.suptitle(f"Error autocorrelation, {MODEL_LABEL[model]}, {rate:g} Hz", fontsize=10)
    fig.tight_layout()
    return _save(fig, out, f"acf_{model}_{rate_key(rate)}")


def fig_psd(result: StudyResult, model: str, out: Path) -> Path:
    """PSD of the full and reduced tip heave, at the paper's rate and a faster one."""
    m = next(x for x in result.models if x.damping == model)
    rates = [result.config.rate_hz, *result.config.extra_rates_hz][:2]
    meth = _main_method(result)
    elim = "spa" if "spa" in result.config.eliminations else result.config.eliminations[0]
    fig, axes = plt.subplots(1, len(rates), figsize=FIGURE_SIZE, squeeze=False)
    for ax, rate in zip(axes[0], rates, strict=True):
        yt = m.series[f"full/{rate_key(rate)}"]
        f, P = metrics.psd(yt[:, 0], rate)
        ax.semilogy(f, P[:, 0], "k", lw=1.4, label="full")
        for r, y in sorted(_pick(result, model, meth, elim, rate).items(), reverse=True):
            f, P = metrics.psd(y[:, 0], rate)
            ax.semilogy(f, P[:, 0], lw=0.8, label=f"{meth}/{elim} r={r}")
        ax.axvline(min(result.config.band_hz[1], rate / 2), color="0.5", ls=":", lw=0.8)
        ax.set_title(f"{rate:g} Hz sampling (Nyquist {rate / 2:g} Hz)", fontsize=9)
        ax.set_xlabel("f (Hz)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("PSD (m²/Hz)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"PSD of tip heave, {MODEL_LABEL[model]}", fontsize=10)
    fig.tight_layout()
    return _save(fig, out, f"psd_{model}")


def fig_poles(result: StudyResult, out: Path) -> Path:
    """Pole maps of the study models (paper Fig. 8)."""
    fig, ax = plt.subplots(figsize=FIGURE_SIZE)
    for m, mk in zip(result.models, ("o", "x"), strict=False):
        p = m.poles
        ax.plot(
            p.real, np.abs(p.imag) / (2 * np.pi), mk, ms=4, mfc="none", label=MODEL_LABEL[m.damping]
        )
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re λ (1/s)")
    ax.set_ylabel("|Im λ| / 2π (Hz)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out, "poles")


def fig_sparsity(result: StudyResult, out: Path) -> Path:
    """Non-zero pattern of the system matrix A (paper Fig. 7)."""
    m = result.models[0]
    fig, ax = plt.subplots(figsize=(5.0, 5.0))
    ax.spy(m.A, markersize=1.0, color="tab:blue")
    ax.set_title(f"A ({m.n} x {m.n}), {np.count_nonzero(m.A)} non-zeros", fontsize=9)
    fig.tight_layout()
    return _save(fig, out, "sparsity")


# --------------------------------------------------------------------- tables
def _lowest(rows: list[dict[str, Any]], method: str, elim: str, key: str, thr: float) -> Any:
    """Lowest order from which every computed order up to the largest meets ``thr``.

    The paper's reading ("achieved up to 4 states remaining"): orders that were not
    computed (above the numerically minimal order) are skipped, an unstable or failing
    order breaks the run.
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


def _value(rows: list[dict[str, Any]], method: str, elim: str, order: int, key: str) -> float:
    for r in rows:
        if r["method"] == method and r["elimination"] == elim and r["order"] == order:
            return r.get(key, math.nan)
    return math.nan


def summary_table(result: StudyResult) -> list[list[str]]:
    """Lowest order per method with R² ≥ 0.995 and with acf_within ≥ 95 %, per rate."""
    cfg = result.config
    extra = [rate_key(r) for r in cfg.extra_rates_hz]
    head = ["model", "method", "elim", "stable orders", "R²≥0.995", "acf≥95 %"]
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
                str(_lowest(rows, meth, elim, "r2", 0.995) or "–"),
                str(_lowest(rows, meth, elim, "acf_within", 0.95) or "–"),
            ]
            for k in extra:
                line.append(str(_lowest(rows, meth, elim, f"r2_{k}", 0.995) or "–"))
                line.append(str(_lowest(rows, meth, elim, f"acf_within_{k}", 0.95) or "–"))
            table.append(line)
    return table


def paper_table(result: StudyResult) -> list[list[str]]:
    """The paper's numbers beside ours, for ``mflmr`` (source) and ``mflmr-seed`` (literal)."""
    cfg = result.config
    rates = [cfg.rate_hz, *cfg.extra_rates_hz]
    methods = [m for m in ("mflmr", "mflmr-seed") if m in cfg.methods]
    head = ["model", "claim", "paper"]
    for meth in methods:
        for rate in rates:
            head.append(f"{meth} @{rate:g} Hz")
    head.append(f"reproduced ({methods[0]} @{cfg.rate_hz:g} Hz)" if methods else "reproduced")
    table = [head]

    def key(base: str, rate: float) -> str:
        return base if rate == cfg.rate_hz else f"{base}_{rate_key(rate)}"

    for m in result.models:
        rows = m.rows
        for claim, what, paper in PAPER.get(m.damping, []):
            line = [m.damping, claim, f"{paper}" + (" %" if isinstance(paper, float) else "")]
            verdict = ""
            for meth in methods:
                for rate in rates:
                    first = meth == methods[0] and rate == cfg.rate_hz
                    if isinstance(what, str) and what.startswith("r2_"):
                        thr = float(what[3:])
                        lows = [
                            _lowest(rows, meth, e, key("r2", rate), thr) for e in cfg.eliminations
                        ]
                        cell = " / ".join(str(x or "–") for x in lows)
                        if first:
                            verdict = _order_verdict(lows, paper)
                    elif what[0] == "r2_min":
                        low = _lowest(rows, meth, what[1], key("r2", rate), 0.995)
                        cell = str(low or "–")
                        if first:
                            verdict = _order_verdict([low], paper)
                    else:
                        v = _value(rows, meth, what[0], what[1], key("acf_within", rate))
                        cell = "–" if not np.isfinite(v) else f"{100 * v:.2f} %"
                        if first:
                            verdict = (
                                "not computed"
                                if not np.isfinite(v)
                                else "yes (within 3 points)"
                                if abs(100 * v - paper) <= 3.0
                                else f"no ({100 * v - paper:+.1f} points)"
                            )
                    line.append(cell)
            line.append(verdict)
            table.append(line)
        # the paper's qualitative claim: SPA's error is whiter than truncation's
        for r in (10, 20):
            line = [m.damping, f"acf within: SPA above truncation at {r} states", "yes"]
            verdict = ""
            for meth in methods:
                for rate in rates:
                    a = _value(rows, meth, "spa", r, key("acf_within", rate))
                    b = _value(rows, meth, "truncate", r, key("acf_within", rate))
                    ok = np.isfinite(a) and np.isfinite(b)
                    cell = f"{'yes' if a > b else 'no'} ({100 * (a - b):+.1f})" if ok else "–"
                    line.append(cell)
                    if meth == methods[0] and rate == cfg.rate_hz:
                        verdict = cell.split(" ")[0]
            line.append(verdict)
            table.append(line)
    return table


def _order_verdict(lows: list[Any], paper: int) -> str:
    """An order claim holds when our lowest order is at most the paper's."""
    if any(x is None for x in lows):
        return "no (threshold not reached)"
    worst = max(lows)
    return "yes" if worst <= paper else f"no (needs {worst})"


def _stability_statement(result: StudyResult) -> str:
    parts = []
    for m in result.models:
        for meth in ("bt", "mflmr"):
            sel = [r for r in m.rows if r["method"] == meth]
            if not sel:
                continue
            computed = [r for r in sel if r["stable"] in (True, False)]
            stable = sum(r["stable"] is True for r in computed)
            parts.append(f"{m.damping}/{meth}: {stable} of {len(computed)} reduced models stable")
    return "; ".join(parts)


def notes(result: StudyResult) -> list[str]:
    cfg = result.config
    n = result.models[0].n
    out = [
        f"The wing is wingrom's own {n}-state strip-theory model of the paper's geometry "
        "(Wing.seed, docs/wing.md), not the Proteus matrices of the paper, which are not "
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
        "Orders above a Balancer's numerically minimal order (HSVs below n·eps·σ_1) and "
        "modal orders that would split a complex pair are not computed (grey dots); "
        "unstable models are marked with red crosses and score nothing.",
    ]
    return out


# --------------------------------------------------------------------- output
def _md_table(t: list[list[str]]) -> str:
    lines = ["| " + " | ".join(t[0]) + " |", "|" + "---|" * len(t[0])]
    lines += ["| " + " | ".join(r) + " |" for r in t[1:]]
    return "\n".join(lines)


def _html_table(t: list[list[str]]) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in t[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in t[1:]
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;font-size:.85em;margin:1em 0}
td,th{border:1px solid #ccc;padding:.25em .5em;text-align:left}th{background:#f3f3f3}
figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}.small{font-size:.85em;color:#555}
"""

_ERRORS = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); }, true);
</script>"""

# Fills #render-status so a headless browser's DOM dump shows what rendered:
# the page's error count, then each image's natural size and its box on the page.
_CHECK = """
<script>
window.addEventListener('load', function () {
  var imgs = Array.from(document.images);
  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; });
  var el = document.getElementById('render-status');
  el.textContent = 'errors ' + window.__errors.length + ' images ' + ok.length + '/' +
    imgs.length + ' height ' + document.documentElement.scrollHeight + ' ' +
    imgs.map(function (i) {
      var r = i.getBoundingClientRect();
      return i.id + ':' + i.naturalWidth + 'x' + i.naturalHeight + '@' +
        Math.round(r.left + window.scrollX) + ',' + Math.round(r.top + window.scrollY) + ',' +
        Math.round(r.width) + ',' + Math.round(r.height);
    }).join(' ');
});
</script>
"""


def write_report(result: StudyResult) -> dict[str, Path]:
    """Draw every figure and write ``report.html`` and ``report.md`` into ``result.out``."""
    out = result.out
    cfg = result.config
    figs: list[tuple[str, Path]] = []
    for m in result.models:
        d = m.damping
        figs.append((f"R² per order, {MODEL_LABEL[d]} (paper Figs 3, 5)", fig_r2(result, d, out)))
        figs.append((f"Exact band errors, {MODEL_LABEL[d]}", fig_band_errors(result, d, out)))
        figs.append(
            (f"Time response and scatter, {MODEL_LABEL[d]} (Fig. 4)", fig_time(result, d, out))
        )
        for rate in (cfg.rate_hz, *cfg.extra_rates_hz[:1]):
            figs.append(
                (
                    f"Error autocorrelation, {MODEL_LABEL[d]}, {rate:g} Hz (Figs 9, 10, 14)",
                    fig_acf(result, d, out, rate),
                )
            )
        figs.append((f"PSD, {MODEL_LABEL[d]} (Figs 11-13, 15)", fig_psd(result, d, out)))
    figs.append(("Hankel singular values (Fig. 6)", fig_hsv(result, out)))
    figs.append(("Pole maps (Fig. 8)", fig_poles(result, out)))
    figs.append(("Sparsity of A (Fig. 7)", fig_sparsity(result, out)))

    est_json = out / "estimation.json"
    est_lines: list[str] = []
    est_figs: list[tuple[str, Path]] = []
    if est_json.is_file():  # written by `wingrom estimate --out` into the same directory
        import json

        from .monitor import summary_lines

        est_lines = summary_lines(json.loads(est_json.read_text()))
        caps = {
            "est_tip": "True vs estimated tip heave (full and reduced filters)",
            "est_dropout": "Reduced filter through marker dropouts and an occlusion",
            "est_flutter": "Identified damping and flutter margin approaching flutter",
        }
        est_figs = [(c, out / f"{k}.png") for k, c in caps.items() if (out / f"{k}.png").is_file()]
    summary, paper = summary_table(result), paper_table(result)
    stab = _stability_statement(result)
    orders = "1..n-1" if cfg.orders == "all" else f"{min(cfg.orders)}..{max(cfg.orders)}"
    setup = (
        f"{cfg.wing} wing, {result.models[0].n} states, V = {cfg.airspeed:g} m/s, "
        f"ρ = {cfg.rho:g} kg/m³, ζ = {cfg.zeta:g}; excitation {cfg.excitation} "
        f"({cfg.inputs}; force σ {cfg.force_sigma:g} N, moment σ {cfg.moment_sigma:g} N m), "
        f"{cfg.duration:g} s at {cfg.rate_hz:g} Hz"
        + "".join(f" and {r:g} Hz" for r in cfg.extra_rates_hz)
        + f", seed {cfg.seed}; band {cfg.band_hz[0]:g}-{cfg.band_hz[1]:g} Hz; output "
        + ", ".join(cfg.outputs)
        + f"; methods {', '.join(cfg.methods)}; orders {orders}; "
        f"study time {result.seconds:.0f} s."
    )
    nts = notes(result)

    md = [
        "# wingrom study report",
        "",
        f"Setup: {setup}",
        "",
        f"Stability: {stab}.",
        "",
        "## The paper's numbers beside ours",
        "",
        _md_table(paper),
        "",
        "## Lowest order per method",
        "",
        _md_table(summary),
        "",
        "## Notes",
        "",
        *[f"- {x}" for x in nts],
        "",
        "## Figures",
        "",
        *[f"![{cap}]({p.name})" for cap, p in figs],
        "",
    ]
    if est_lines:
        md += [
            "## Reduced-order estimation (`wingrom estimate`)",
            "",
            *[f"- {x}" for x in est_lines],
            "",
            *[f"![{cap}]({p.name})" for cap, p in est_figs],
            "",
        ]
    (out / "report.md").write_text("\n".join(md), encoding="utf-8")

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>wingrom study report</title>",
        f"<style>{_CSS}</style>{_ERRORS}</head><body>",
        "<h1>wingrom study report</h1>",
        f"<p>{html.escape(setup)}</p>",
        f"<p><b>Stability.</b> {html.escape(stab)}.</p>",
        "<h2>The paper's numbers beside ours</h2>",
        _html_table(paper),
        "<h2>Lowest order per method</h2>",
        _html_table(summary),
        "<h2>Notes</h2><ul>",
        *[f"<li>{html.escape(x)}</li>" for x in nts],
        "</ul><h2>Figures</h2>",
    ]
    for k, (cap, p) in enumerate(figs):
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        parts.append(
            f"<figure><img id='fig{k}' alt='{html.escape(cap)}' "
            f"src='data:image/png;base64,{data}'><figcaption>{html.escape(cap)}"
            f"</figcaption></figure>"
        )
    if est_lines:
        parts.append("<h2>Reduced-order estimation (wingrom estimate)</h2><ul>")
        parts += [f"<li>{html.escape(x)}</li>" for x in est_lines]
        parts.append("</ul>")
        for k, (cap, p) in enumerate(est_figs):
            data = base64.b64encode(p.read_bytes()).decode("ascii")
            parts.append(
                f"<figure><img id='est{k}' alt='{html.escape(cap)}' "
                f"src='data:image/png;base64,{data}'><figcaption>{html.escape(cap)}"
                f"</figcaption></figure>"
            )
    parts.append("<p class='small'>Render check: <span id='render-status'>pending</span></p>")
    parts.append(_CHECK + "</body></html>")
    (out / "report.html").write_text("\n".join(parts), encoding="utf-8")
    return {"html": out / "report.html", "md": out / "report.md", **{p.stem: p for _, p in figs}}
