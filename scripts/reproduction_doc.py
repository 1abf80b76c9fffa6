"""Write docs/reproduction.md from a finished study directory (default out/).

    wingrom study --out out/ --quiet     # the full default study
    python scripts/reproduction_doc.py out/

Every table and every number of the document is computed here from out/study.csv,
out/series.npz and out/config.toml by the report's own functions
(:mod:`wingrom.report.paper` holds the claims and the verdict rules); the Hankel
singular values of the Fig. 6 claims are recomputed from the configuration. The
document names the commit of the wingrom it was made with.
"""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np

import wingrom
from wingrom.files import write_text
from wingrom.metrics import psd
from wingrom.report.paper import (
    PAPER_METHODS,
    RULES,
    comparison_verdict,
    effect,
    lowest_order,
    paper_table,
    psd_table,
    row_value,
)
from wingrom.report.render import md_table
from wingrom.report.tables import notes, stability_statement, summary_table
from wingrom.study import ModelResult, StudyResult, config, read_csv
from wingrom.study.models import prepare_model
from wingrom.study.results import rate_key
from wingrom.study.tasks import method_setup

ROOT = Path(__file__).resolve().parents[1]
LABEL = {"modal": "Model 1", "asjes": "Model 2"}


def _commit() -> str:
    """The commit of the wingrom source in use, marked when its tree has changes."""
    src = Path(wingrom.__file__).resolve().parent
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short=12", "HEAD"],
            cwd=src,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=src,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (not a git checkout)"
    return head + (" with uncommitted changes" if dirty else "")


def _load(out: Path) -> StudyResult:
    cfg = config.load(out / "config.toml")
    rows = read_csv(out / "study.csv")
    series = dict(np.load(out / "series.npz")) if (out / "series.npz").is_file() else {}
    models = []
    for d in cfg.models:
        prep = prepare_model(cfg, d)
        mr = ModelResult(d, prep.sys.n, rows=[r for r in rows if r["model"] == d])
        mr.series = {k.split("/", 1)[1]: v for k, v in series.items() if k.startswith(d + "/")}
        for meth in ("bt", *PAPER_METHODS):
            if meth in cfg.methods:
                mr.hsv[meth] = method_setup(cfg, meth, prep).hsv
        mr.poles = np.linalg.eigvals(np.asarray(prep.sys.A))
        models.append(mr)
    return StudyResult(cfg, models, out, float("nan"))


def _verdict_counts(table: list[list[str]]) -> str:
    words = (
        "reproduced",
        "easier here",
        "harder here",
        "not reached",
        "number matches",
        "number differs",
        "same direction",
        "reversed",
        "no difference here",
    )
    count: Counter[str] = Counter()
    cells = 0
    for row in table[1:]:
        for cell in row[6:-1]:
            if cell == "–":
                continue
            cells += 1
            for w in words:
                if w in cell.split(": ", 1)[-1].split(" (")[0] or cell.startswith(w):
                    count[w] += 1
                    break
    parts = ", ".join(f"{w} {count[w]}" for w in words if count[w])
    return f"{len(table) - 1} rows, {cells} judged cells: {parts}."


def _short(table: list[list[str]]) -> list[str]:
    """The headline claims with every column's verdict, read off the table."""
    head = table[0]
    picks = (
        "Model 1 reduces further than Model 2",
        "R² ≥ 0.995 down to 11 states, SPA",
        "R² > 0.995 down to 2 states, SPA",
        "acf within ±1.96/√N, 20 states, SPA",
        "SPA's error whiter than truncation's at 20 states",
        "Moore's BT reaches R² near 1",
        "Gawronski-Juang reaches R² near 1",
    )
    out = []
    for text in picks:
        rows = [r for r in table[1:] if r[2].startswith(text)]
        if not rows:
            continue
        cells = []
        for r in rows:
            where = f"Model {r[1]}, `{r[4]}`"
            for h, cell in zip(head[6:-1], r[6:-1], strict=True):
                if cell != "–":
                    cells.append(f"{where} {h.removeprefix('ours ')}: {cell}")
            if r[-1]:
                cells.append(f"{where} whiteness: {r[-1]}")
        out.append(f"*{rows[0][2]}* ({rows[0][0]}; paper {rows[0][5]}): " + "; ".join(cells) + ".")
    return out


def _why(res: StudyResult) -> list[str]:
    """The reasons ours differ, each with the number from this run that backs it."""
    cfg = res.config
    m1, m2 = (next(m for m in res.models if m.damping == d) for d in ("modal", "asjes"))
    main = next(m for m in PAPER_METHODS if m in cfg.methods)
    band = cfg.band_hz[1]
    nyq = cfg.rate_hz / 2
    out = []

    modes = []
    for m in (m1, m2):
        f = np.abs(m.poles.imag[m.poles.imag > 0]) / (2 * np.pi)
        modes.append((int(np.sum(f <= nyq)), int(np.sum(f <= band)), f.size))
    bt = [lowest_order(m.rows, "bt", "truncate", "r2", 0.995) for m in (m1, m2)]
    out.append(
        "**A different wing.** Ours is wingrom's strip-theory model of the paper's geometry, "
        "not the paper's Proteus matrices (not published). Its tip heave is carried by few "
        f"low modes: of its {modes[0][2]} oscillatory pole pairs (Model 1), {modes[0][0]} lie "
        f"below {nyq:g} Hz and {modes[0][1]} below {band:g} Hz (Model 2: {modes[1][0]} and "
        f"{modes[1][1]}), so even Moore's balanced truncation reaches R² ≥ 0.995 from "
        f"{bt[0]} (Model 1) and {bt[1]} (Model 2) states, where the paper's needed 157: "
        "orders are comparable in kind, not digit for digit."
    )

    s1, s2 = (m.hsv.get("bt") for m in (m1, m2))
    err4 = [row_value(m.rows, main, "truncate", 4, "hinf_band_rel") for m in (m1, m2)]
    cases = []
    for meth in (x for x in PAPER_METHODS if x in cfg.methods):
        for rate in (cfg.rate_hz, *cfg.extra_rates_hz):
            key = "r2" if rate == cfg.rate_hz else f"r2_{rate_key(rate)}"
            a, b = (lowest_order(m.rows, meth, "spa", key, 0.995) for m in (m1, m2))
            word = "not computed"
            if a is not None and b is not None:
                word = comparison_verdict(effect("r2", a, b, lowest=True), None).split(" (")[0]
            cases.append(f"`{meth}` at {rate:g} Hz {a} vs {b} ({word})")
    if s1 is not None and s2 is not None:
        out.append(
            "**The model dependence.** The paper's central conclusion is that Model 1 "
            "reduces to 2 states and Model 2 only to 11 (R² ≥ 0.995 with SPA). Ours, Model 1 "
            f"vs Model 2: {'; '.join(cases)}. On our wing Asjes' damping (Model 2) puts "
            "the tip heave's energy into one state, which makes Model 2 the easier one at "
            f"the paper's rate: the first Hankel singular value of Model 2 is {s2[0] / s2[1]:.3g}× "
            f"the second (Model 1: {s1[0] / s1[1]:.3g}×), and at 4 states the in-band error "
            f"of `{main}` is {err4[1]:.3g} for Model 2 against {err4[0]:.3g} for Model 1."
        )

    full = m1.series.get(f"full/{_rate(cfg.extra_rates_hz)}") if cfg.extra_rates_hz else None
    if full is not None:
        rate = cfg.extra_rates_hz[0]
        f, p = psd(full, rate)
        total = float(np.sum(p))
        above = float(np.sum(p[f > nyq])) / total
        inband = float(np.sum(p[(f > nyq) & (f <= band)])) / total
        key = f"r2_{_rate(cfg.extra_rates_hz)}"
        lo = [
            (lowest_order(m.rows, main, e, "r2", 0.995), lowest_order(m.rows, main, e, key, 0.995))
            for m in (m1, m2)
            for e in ("truncate", "spa")
        ]
        out.append(
            f"**The sampling rate.** At the paper's {cfg.rate_hz:g} Hz a record shows only "
            f"0-{nyq:g} Hz of the 0-{band:g} Hz band. In our {rate:g} Hz record of Model 1, "
            f"{100 * above:.2g} % of the tip heave's power lies above {nyq:g} Hz "
            f"({100 * inband:.2g} % between {nyq:g} and {band:g} Hz), which a "
            f"{cfg.rate_hz:g} Hz record aliases below {nyq:g} Hz; R² ≥ 0.995 allows 0.5 %. "
            f"Where the band is resolved, `{main}` needs more states for "
            f"R² ≥ 0.995: Model 1 {lo[0][0]} → {lo[0][1]} (truncation) and {lo[1][0]} → "
            f"{lo[1][1]} (SPA), Model 2 {lo[2][0]} → {lo[2][1]} and {lo[3][0]} → {lo[3][1]} "
            f"({cfg.rate_hz:g} Hz → {rate:g} Hz)."
        )

    rows = [r for m in res.models for r in m.rows if r["stable"] is True]
    passing = [r for r in rows if r.get("acf_within", np.nan) >= 0.95]
    fooled = [r for r in passing if r.get("ljung_p", np.nan) < 0.05]
    spa = [r for r in rows if r["elimination"] == "spa" and np.isfinite(r.get("ljung_p", np.nan))]
    spa_white = sum(r["ljung_p"] >= 0.05 for r in spa)
    white = sum(r.get("ljung_p", 0.0) >= 0.05 for r in rows)
    out.append(
        "**The paper's whiteness metric is weak.** It counts all lags 1..N-1, where the "
        "autocorrelation estimate shrinks towards zero. Of the stable reduced models of "
        f"this run (every method, both models) {len(passing)} have at least 95 % of the "
        f"lags inside the bound, and {len(fooled)} of those fail the Ljung-Box test over "
        f"the first {cfg.acf_max_lag} lags. Of {len(spa)} SPA models, {spa_white} pass it "
        f"({white} of all {len(rows)} stable models). So the paper's 98 % shares can be "
        "matched (“number matches”) by errors that are not white."
    )

    orders = [k for k in range(2, 21)]
    hi = [
        (
            row_value(m1.rows, main, "spa", k, "hinf_out_rel"),
            row_value(m1.rows, main, "truncate", k, "hinf_out_rel"),
        )
        for k in orders
    ]
    worse = sum(a > b for a, b in hi if np.isfinite(a) and np.isfinite(b))
    r2lo = [row_value(m1.rows, main, e, 4, "r2") for e in ("spa", "truncate")]
    out.append(
        "**Singular perturbation changes D.** The SPA model passes D·u straight to the "
        "output, a white component of the error the full model does not have: it raises "
        "the acf share without improving the fit. Above the band the SPA error of "
        f"`{main}` is larger than truncation's at {worse} of {len(orders)} orders 2-20 "
        f"(Model 1), and at 4 states R² is {r2lo[0]:.4f} with SPA against {r2lo[1]:.4f} "
        "with truncation."
    )
    return out


def _rate(rates: tuple[float, ...]) -> str:
    return rate_key(rates[0])


def _main(outdir: str = "out") -> None:
    """Write docs/reproduction.md from the study in ``outdir``.

    Parameters
    ----------
    outdir : str, optional
        The study's output directory.
    """
    res = _load(Path(outdir))
    table = paper_table(res)
    text = [
        "# Reproduction of the paper's Sections III-IV",
        "",
        "Made from the full default study by",
        "",
        "    wingrom study --out out/ --quiet",
        "    python scripts/reproduction_doc.py out/",
        "",
        f"with wingrom {wingrom.__version__} at commit {_commit()} (the default "
        "configuration is `wingrom study --print-config`; the run's own report, with every "
        "figure, is `out/report.html`). Every number below is computed from that run.",
        "",
        "## How each claim is judged",
        "",
        *[f"- {x}" for x in RULES],
        "- “Lowest order” is the lowest order from which every larger computed order meets "
        "the threshold (an unstable or failing order ends the run; orders above a method's "
        "numerically minimal order are not computed and are skipped).",
        "- Model 1 is the paper's modal damping (2ζω), Model 2 Asjes' damping (eq 21). The "
        "paper's Figs 3-6 are drawn for one wing model that it does not name as 1 or 2; "
        "their claims are judged on both.",
        "",
        "## In short",
        "",
        *[f"- {x}" for x in _short(table)],
        "",
        "## Every claim beside ours",
        "",
        _verdict_counts(table),
        "",
        md_table(table),
        "",
        "### In-band and above-band errors of the orders the PSD figures name",
        "",
        "Relative H∞ errors of G − Gr over 0-"
        f"{res.config.band_hz[1]:g} Hz and above it (see the rules).",
        "",
        md_table(psd_table(res)),
        "",
        "## Why ours differ",
        "",
        *[f"{k}. {x}" for k, x in enumerate(_why(res), 1)],
        "",
        "## Lowest order per method",
        "",
        f"Stability: {stability_statement(res)}.",
        "",
        md_table(summary_table(res)),
        "",
        "## Notes on the metrics",
        "",
        *[f"- {x}" for x in notes(res)],
        "",
    ]
    write_text(ROOT / "docs" / "reproduction.md", "\n".join(text))
    print("wrote docs/reproduction.md")


if __name__ == "__main__":
    _main(*sys.argv[1:])
