"""The study report: ``report.md`` and a self-contained ``report.html``.

:func:`write_report` draws the paper's figure set (:mod:`wingrom.report.study_figures`)
from a :class:`~wingrom.study.results.StudyResult`, evaluates the paper's claims
(:mod:`wingrom.report.paper`, :mod:`wingrom.report.tables`) and writes both documents;
where a claim of the paper does not hold on our wing the table says so and the notes
say why.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path

from ..files import write_text
from ..study.results import MODEL_LABEL, StudyResult
from .estimation import summary_lines
from .figures import FigurePool
from .paper import RULES, paper_table, psd_table
from .study_figures import (
    fig_acf,
    fig_band_errors,
    fig_hsv,
    fig_poles,
    fig_psd,
    fig_r2,
    fig_sparsity,
    fig_time,
)
from .tables import explanations, notes, stability_statement, summary_table


# --------------------------------------------------------------------- output
def md_table(t: list[list[str]]) -> str:
    """A Markdown table of rows of cells (the first row is the header).

    Parameters
    ----------
    t : list of list of str
        The header row, then the body rows.

    Returns
    -------
    str
        The table, one line per row.

    Examples
    --------
    >>> print(md_table([["order", "error"], ["2", "0.1"]]))
    | order | error |
    |---|---|
    | 2 | 0.1 |
    """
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
.claims{overflow-x:auto}.claims table{font-size:.75em}.claims td{white-space:nowrap}
"""


def write_report(result: StudyResult) -> dict[str, Path]:
    """Draw every figure and write ``report.html`` and ``report.md`` into ``result.out``.

    If ``estimation.json`` (from ``wingrom estimate``) is in the same folder its
    sentences and figures are added. ``report.html`` embeds its figures, so it is
    self-contained.

    Parameters
    ----------
    result : StudyResult
        From :func:`wingrom.experiments.comparison.run_study`.

    Returns
    -------
    dict of str to pathlib.Path
        ``"html"``, ``"md"`` and one entry per figure (by file stem).

    Raises
    ------
    FileFormatError
        When a file cannot be written.

    References
    ----------
    The paper's Sec. IV (Figs 3-15 and the numbers of Sec. IV.B).

    Examples
    --------
    >>> result = small_study()  # run_study of a 2-section wing, shared by these examples
    >>> files = write_report(result)
    >>> files["md"].name, files["html"].read_text().startswith("<!DOCTYPE html>")
    ('report.md', True)
    """
    out = result.out
    cfg = result.config
    figs: list[tuple[str, Path]] = []
    pool = FigurePool()
    for m in result.models:
        d = m.damping
        figs.append(
            (f"R² per order, {MODEL_LABEL[d]} (paper Figs 3, 5)", fig_r2(result, d, out, pool=pool))
        )
        figs.append(
            (f"Exact band errors, {MODEL_LABEL[d]}", fig_band_errors(result, d, out, pool=pool))
        )
        figs.append(
            (
                f"Time response and scatter, {MODEL_LABEL[d]} (Fig. 4)",
                fig_time(result, d, out, pool=pool),
            )
        )
        for rate in (cfg.rate_hz, *cfg.extra_rates_hz[:1]):
            figs.append(
                (
                    f"Error autocorrelation, {MODEL_LABEL[d]}, {rate:g} Hz (Figs 9, 10, 14)",
                    fig_acf(result, d, out, rate, pool=pool),
                )
            )
        figs.append((f"PSD, {MODEL_LABEL[d]} (Figs 11-13, 15)", fig_psd(result, d, out, pool=pool)))
    figs.append(("Hankel singular values (Fig. 6)", fig_hsv(result, out)))
    figs.append(("Pole maps (Fig. 8)", fig_poles(result, out)))
    figs.append(("Sparsity of A (Fig. 7)", fig_sparsity(result, out)))

    est_json = out / "estimation.json"
    est_lines: list[str] = []
    est_figs: list[tuple[str, Path]] = []
    if est_json.is_file():  # written by `wingrom estimate --out` into the same directory
        est_lines = summary_lines(json.loads(est_json.read_text()))
        caps = {
            "est_tip": "True vs estimated tip heave (full and reduced filters)",
            "est_dropout": "Reduced filter through marker dropouts and an occlusion",
            "est_flutter": "Identified damping and flutter margin approaching flutter",
        }
        est_figs = [(c, out / f"{k}.png") for k, c in caps.items() if (out / f"{k}.png").is_file()]
    summary, paper, psd = summary_table(result), paper_table(result), psd_table(result)
    stab = stability_statement(result)
    orders = "1..n-1" if cfg.orders == "all" else f"{min(cfg.orders)}..{max(cfg.orders)}"
    setup = (
        f"{cfg.wing.wing} wing, {result.models[0].n} states, V = {cfg.airspeed:g} m/s, "
        f"ρ = {cfg.rho:g} kg/m³, ζ = {cfg.zeta:g}; excitation {cfg.excitation.excitation} "
        f"({cfg.inputs}; force σ {cfg.force_sigma:g} N, moment σ {cfg.moment_sigma:g} N m), "
        f"{cfg.duration:g} s at {cfg.rate_hz:g} Hz"
        + "".join(f" and {r:g} Hz" for r in cfg.extra_rates_hz)
        + f", seed {cfg.seed}; band {cfg.band_hz[0]:g}-{cfg.band_hz[1]:g} Hz; output "
        + ", ".join(cfg.outputs)
        + f"; methods {', '.join(cfg.methods)}; orders {orders}; "
        f"study time {result.seconds:.1f} s."
    )
    nts = notes(result)
    how = explanations(result)

    md = [
        "# wingrom study report",
        "",
        f"Setup: {setup}",
        "",
        f"Stability: {stab}.",
        "",
        "## How to read the tables",
        "",
        *[f"- {x}" for x in how],
        "",
        "## The paper's numbers beside ours",
        "",
        *[f"- {x}" for x in RULES],
        "",
        md_table(paper),
        "",
        "In-band and above-band errors of the orders the paper's PSD figures name:",
        "",
        md_table(psd),
        "",
        "## Lowest order per method",
        "",
        md_table(summary),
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
    write_text(out / "report.md", "\n".join(md))

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>wingrom study report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>wingrom study report</h1>",
        f"<p>{html.escape(setup)}</p>",
        f"<p><b>Stability.</b> {html.escape(stab)}.</p>",
        "<h2>How to read the tables</h2><ul>",
        *[f"<li>{html.escape(x)}</li>" for x in how],
        "</ul>",
        "<h2>The paper's numbers beside ours</h2><ul>",
        *[f"<li>{html.escape(x)}</li>" for x in RULES],
        "</ul><div class='claims'>",
        _html_table(paper),
        "</div>",
        "<p>In-band and above-band errors of the orders the paper's PSD figures name:</p>",
        _html_table(psd),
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
    parts.append("</body></html>")
    write_text(out / "report.html", "\n".join(parts))
    return {"html": out / "report.html", "md": out / "report.md", **{p.stem: p for _, p in figs}}
