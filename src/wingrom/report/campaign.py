"""Files of ``wingrom campaign``: ``campaign.json``, ``report.md``, ``report.html``, figures."""

from __future__ import annotations

import base64
import csv
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from ..files import write_text, write_with
from .figures import _subplots, save_figure


def _fmt(x: Any, spec: str = ".2f") -> str:
    return "-" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, spec)


def flutter_table(doc: dict) -> list[list[str]]:
    """Rows (with a header) of the three flutter predictions.

    Parameters
    ----------
    doc : dict
        The ``campaign.json`` document.

    Returns
    -------
    list of list of str
        Route, speed, interval, note.

    Examples
    --------
    >>> d = {"flutter": {"by_method": {"damping_fit": {"speed": 30.0, "interval": [29, 31]}}}}
    >>> flutter_table(d)[1][:2]
    ['damping_fit', '30.00']
    """
    rows = [["route", "flutter speed (m/s)", "95 % interval (m/s)", "note"]]
    for k, v in doc["flutter"]["by_method"].items():
        lo, hi = (v.get("interval") or [None, None])[:2]
        rows.append([k, _fmt(v.get("speed")), f"{_fmt(lo)} - {_fmt(hi)}", v.get("note", "")])
    return rows


def points_table(doc: dict) -> list[list[str]]:
    """Rows (with a header) of the identified modes per run.

    Parameters
    ----------
    doc : dict
        The ``campaign.json`` document.

    Returns
    -------
    list of list of str
        Run, airspeed, ok fraction, method, frequency, damping and interval.

    Examples
    --------
    >>> d = {"points": [{"run": "r", "airspeed": 20.0, "tracking": {"ok_fraction": 1.0},
    ...     "modes": [{"frequency_hz": 3.0, "damping": 0.02, "damping_interval": [0.01, 0.03],
    ...                "method": "ssi"}]}]}
    >>> points_table(d)[1][3]
    'ssi'
    """
    rows = [["run", "airspeed (m/s)", "ok", "method", "f (Hz)", "damping", "95 % interval"]]
    for p in doc["points"]:
        for m in p["modes"]:
            lo, hi = m["damping_interval"]
            rows.append(
                [
                    p["run"],
                    _fmt(p["airspeed"]),
                    _fmt(p["tracking"]["ok_fraction"], ".3f"),
                    m["method"],
                    _fmt(m["frequency_hz"], ".3f"),
                    _fmt(m["damping"], ".4f"),
                    f"{_fmt(lo, '.4f')} - {_fmt(hi, '.4f')}",
                ]
            )
    return rows


def _trend_figure(doc: dict, details: dict, out: Path) -> Path:
    fig, (a1, a2) = _subplots(1, 2, figsize=(10.0, 4.0))
    for p in doc["points"]:
        for m in p["modes"]:
            c = "C0" if m["method"] == "ssi" else "C2"
            mk = "o" if m["method"] == "ssi" else "x"
            a1.plot(p["airspeed"], m["frequency_hz"], mk, c=c, ms=4)
            lo, hi = m["damping_interval"]
            if np.isfinite(lo) and np.isfinite(hi):
                a2.errorbar(
                    p["airspeed"],
                    m["damping"],
                    yerr=[[m["damping"] - lo], [hi - m["damping"]]],
                    fmt=mk,
                    c=c,
                    ms=4,
                    capsize=2,
                )
    V = [p["airspeed"] for p in doc["points"]]
    crit, part = details["critical_branch_hz"], details["partner_branch_hz"]
    a1.plot(V, crit, "-", c="C3", lw=1, label="wing file's model, critical branch")
    a1.plot(V, part, "--", c="C3", lw=1, label="wing file's model, partner")
    head = doc["flutter"]
    for ax in (a1, a2):
        if head["speed"]:
            ax.axvline(head["speed"], c="k", lw=1, ls=":")
        ax.set_xlabel("airspeed (m/s)")
    a1.set_ylabel("frequency (Hz)")
    a2.set_ylabel("damping ratio")
    a1.legend(fontsize=8)
    a1.set_title("Frequencies (o SSI, x two-step)", fontsize=10)
    a2.set_title("Damping, 95 % intervals; predicted flutter dotted", fontsize=10)
    return save_figure(fig, out, "trends", vector=False)  # the report shows the PNG


def _first_frame(details: dict, doc: dict, out: Path) -> Path | None:
    import cv2

    from ..vision import open_frames

    try:
        src = open_frames(details["first_frame"])
        frame = next(iter(src))
    except Exception:  # the figure is optional; the numbers are not
        return None
    run = doc["points"][0]["run"]
    img = cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    with open(out / "runs" / run / "tracks.csv", newline="", encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            if r["frame"] != "0":
                break
            if r["u"]:
                c = (round(float(r["u"])), round(float(r["v"])))
                cv2.circle(img, c, 8, (0, 200, 0), 1)
                cv2.putText(img, r["marker"], (c[0] + 9, c[1] - 9), 0, 0.4, (0, 200, 0), 1)
    ok, buf = cv2.imencode(".png", img)
    return write_with(out / "first_frame.png", lambda fh: fh.write(buf.tobytes())) if ok else None


def _uri(p: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(p.read_bytes()).decode()


def write_campaign(result: dict, out: str | Path) -> list[Path]:
    """Write ``campaign.json``, the trend figure, the annotated first frame and the reports.

    Parameters
    ----------
    result : dict
        From :func:`wingrom.experiments.campaign.run_campaign`.
    out : str or Path
        The campaign folder.

    Returns
    -------
    list of Path
        The files written.

    Examples
    --------
    >>> callable(write_campaign)
    True
    """
    out = Path(out)
    details = result["_details"]
    doc = {k: v for k, v in result.items() if not k.startswith("_")}
    files = [write_text(out / "campaign.json", json.dumps(doc, indent=2, default=float))]
    figs = [("Trends of frequency and damping over airspeed", _trend_figure(doc, details, out))]
    ff = _first_frame(details, doc, out)
    if ff is not None:
        figs.append(("First frame of the first run with the markers", ff))
    ft, pt = flutter_table(doc), points_table(doc)
    fl = doc["flutter"]
    lines = [
        f"Predicted flutter speed ({fl['method']}, the headline): {_fmt(fl['speed'])} m/s, "
        f"95 % interval {_fmt(fl['interval'][0])} - {_fmt(fl['interval'][1])} m/s",
        f"The wing file's model before updating: {_fmt(doc['model_flutter_speed'])} m/s",
        f"Camera pose reprojection RMS (mean over runs): "
        f"{_fmt(doc['camera']['reprojection_rms_px'], '.3f')} px",
        f"Campaign time: {_fmt(details['seconds'], '.1f')} s for {len(doc['points'])} runs",
        "The headline is the updated model: extrapolating damping or the flutter margin "
        "from subcritical points depends on the curve's shape near flutter, the model "
        "carries the physics in between.",
    ]
    mu = fl["by_method"].get("model_updated", {}).get("factors")
    if mu:
        lines.append(
            f"Fitted factors: stiffness {mu['stiffness']:.4f} +- {mu['stiffness_std']:.4f}, "
            f"inertia {mu['inertia']:.4f} +- {mu['inertia_std']:.4f}, zeta {mu['zeta']:.4f} "
            f"+- {mu['zeta_std']:.4f}"
        )

    def _md_table(t: list[list[str]]) -> list[str]:
        return [
            "| " + " | ".join(t[0]) + " |",
            "|" + "---|" * len(t[0]),
            *["| " + " | ".join(r) + " |" for r in t[1:]],
        ]

    md = ["# Flutter test campaign", "", *[f"- {x}" for x in lines], ""]
    md += ["## Flutter speed by route", "", *_md_table(ft), ""]
    md += ["## Identified modes per run", "", *_md_table(pt), ""]
    md += [f"![{c}]({p.name})" for c, p in figs]
    files.append(write_text(out / "report.md", "\n".join(md) + "\n"))

    def _html_table(t: list[list[str]]) -> str:
        head = "".join(f"<th>{html.escape(c)}</th>" for c in t[0])
        body = "".join(
            "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in t[1:]
        )
        return f"<table><tr>{head}</tr>{body}</table>"

    h = [
        "<!doctype html><html><head><meta charset='utf-8'><title>Flutter test campaign</title>",
        "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}td,th{padding:2px 8px;"
        "border-bottom:1px solid #ddd}</style></head><body><h1>Flutter test campaign</h1><ul>",
        *[f"<li>{html.escape(x)}</li>" for x in lines],
        "</ul><h2>Flutter speed by route</h2>",
        _html_table(ft),
        "<h2>Identified modes per run</h2>",
        _html_table(pt),
        *[
            f"<figure><img src='{_uri(p)}'><figcaption>{html.escape(c)}</figcaption></figure>"
            for c, p in figs
        ],
        "</body></html>",
    ]
    files.append(write_text(out / "report.html", "\n".join(h) + "\n"))
    return files
