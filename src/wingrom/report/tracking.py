"""Figures, table and HTML section of the rendered tracking scenario (wingrom track)."""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Any

from ..experiments.tracking import TrackingResult
from ..files import write_text
from .figures import _subplots, save_figure


def tracking_table(numbers: dict[str, Any]) -> list[list[str]]:
    """One row per tracker: frames, RMS pixel error, failures, frames/s.

    Parameters
    ----------
    numbers : dict
        ``TrackingResult.numbers`` (or ``tracking.json`` read back).

    Returns
    -------
    list of list of str
        Header row, then one row per tracker.

    Examples
    --------
    >>> t = tracking_table({"trackers": {"centroid": {"frames": 5, "rms_px": 0.01,
    ...     "not_ok_visible": 0, "ok_far": 0, "swaps": 0, "fps": 900.0}}})
    >>> t[1]
    ['centroid', '0-4', '0.0100', '0', '0', '-', '0', '-', '900.0']
    """
    head = [
        "tracker",
        "frames",
        "RMS error (px)",
        "visible but not ok",
        "ok > 1 px",
        "ok while hidden",
        "swaps",
        "re-acquired after (frames)",
        "frames/s (aided pipeline)",
    ]
    rows = [head]
    for name, s in numbers["trackers"].items():
        first = s.get("first_frame", 0)
        rms = "-" if s["rms_px"] is None else f"{s['rms_px']:.4f}"
        re = s.get("max_reacquisition_frames")
        rows.append(
            [
                name,
                f"{first}-{first + s['frames'] - 1}",
                rms,
                str(s["not_ok_visible"]),
                str(s["ok_far"]),
                str(s.get("ok_hidden", "-")),
                str(s["swaps"]),
                "-" if re is None else str(re),
                f"{s['fps']:.1f}",
            ]
        )
    return rows


def summary_lines(numbers: dict[str, Any]) -> list[str]:
    """The scenario's results as sentences.

    Parameters
    ----------
    numbers : dict
        ``TrackingResult.numbers``.

    Returns
    -------
    list of str
        One sentence per result.

    Examples
    --------
    >>> summary_lines({"frame": [64, 48], "markers": 1, "marker_radius_px": 3.0,
    ...                "render_fps": 900.0, "tip_rms_mm": 1.0, "order": 4,
    ...                "tip_error_mm": {"tracked": 0.1, "ideal": 0.1},
    ...                "tip_ratio_tracked_to_ideal": 1.0})[0][:40]
    '1 markers (radius 3.00 px) rendered at 6'
    """
    n = numbers
    out = [
        f"{n['markers']} markers (radius {n['marker_radius_px']:.2f} px) rendered at "
        f"{n['frame'][0]} x {n['frame'][1]}, {n['render_fps']:.0f} frames/s.",
        f"Tip heave RMS {n['tip_rms_mm']:.3f} mm; reduced filter ({n['order']} states) error: "
        + ", ".join(f"{k.replace('_', ' ')} {v:.4f} mm" for k, v in n["tip_error_mm"].items())
        + f" (tracked / ideal = {n['tip_ratio_tracked_to_ideal']:.3f}).",
    ]
    occ = n.get("occlusion")
    if occ:
        out.append(
            f"Occlusion: {occ['markers_hidden']} markers hidden; re-acquired at most "
            f"{occ['max_delay_frames']} frames after reappearing; {occ['ok_far']} ok "
            f"measurements more than 1 px off; {occ['swaps']} identity swaps."
        )
    st = n.get("stereo")
    if st:
        e = st["tip_pitch_error_mrad"]
        out.append(
            f"Stereo: triangulated 3-D marker RMS error {st['marker_3d_rms_mm']:.4f} mm "
            f"(x, y, z: {', '.join(f'{v:.4f}' for v in st['marker_3d_error_mm_by_axis'])} mm); "
            f"tip twist RMS {st['tip_pitch_rms_mrad']:.3f} mrad, filter error one camera "
            f"{e['one_camera']:.4f} mrad, two cameras {e['two_cameras']:.4f} mrad."
        )
    return out


def tracking_figures(res: TrackingResult, out: Path) -> list[tuple[str, Path]]:
    """Pixel-error histograms, tip heave truth vs tracked vs ideal, status over time.

    Parameters
    ----------
    res : TrackingResult
        From :func:`wingrom.experiments.tracking.run_tracking`.
    out : Path
        Output folder (must exist).

    Returns
    -------
    list of (str, Path)
        Captions and PNG files (each also written as SVG).

    Examples
    --------
    Figures from a result's series (a made-up second of a sine tip heave here):

    >>> import pathlib, tempfile
    >>> import numpy as np
    >>> from wingrom.experiments.tracking import TrackingResult
    >>> t = np.arange(100) / 100.0
    >>> tip = 1e-3 * np.sin(2 * np.pi * t)
    >>> res = TrackingResult(
    ...     numbers={"trackers": {"centroid": {}}},
    ...     series={"errors": {"centroid": np.full(50, 0.05)}, "t": t, "tip": tip,
    ...             "tip_tracked": tip + 1e-5, "tip_ideal": tip,
    ...             "status": np.zeros((100, 3), np.int8)})
    >>> [p.name for _, p in tracking_figures(res, pathlib.Path(tempfile.mkdtemp()))]
    ['track_errors.png', 'track_tip.png', 'track_status.png']
    """
    S = res.series
    figs = []
    fig, ax = _subplots(figsize=(8.0, 3.6))
    bins = [0.0, *list(10 ** (-3 + 3.6 * i / 60) for i in range(61))]  # 1e-3 .. 4 px
    for name, e in S["errors"].items():
        if e.size:
            w = [1.0 / e.size] * e.size  # share of the tracker's ok measurements per bin
            ax.hist(e, bins=bins, weights=w, histtype="step", label=name)
    ax.set_xscale("log")
    ax.set_xlim(1e-3, 4.0)
    ax.set_xlabel("pixel error of ok measurements (px, log scale)")
    ax.set_ylabel("share of measurements per bin")
    ax.legend(fontsize=7)
    fig.tight_layout()
    figs.append(
        (
            "Pixel error per tracker (against the renderer's truth)",
            save_figure(fig, out, "track_errors"),
        )
    )

    t = S["t"]
    n = t.size
    occ = res.numbers.get("occlusion")
    mid = n // 2
    win = slice(max(0, mid - n // 10), min(n, mid + n // 10))
    fig, (a1, a2) = _subplots(2, 1, figsize=(9.0, 5.0), sharex=True)
    a1.plot(t[win], 1e3 * S["tip"][win], "k", lw=1.3, label="true")
    a1.plot(t[win], 1e3 * S["tip_tracked"][win], lw=0.9, label="filter on tracked frames")
    a1.plot(t[win], 1e3 * S["tip_ideal"][win], lw=0.8, ls="--", label="filter on ideal pixels")
    a1.set_ylabel("tip heave (mm)")
    a1.legend(fontsize=7)
    a2.plot(t[win], 1e3 * (S["tip_tracked"] - S["tip"])[win], lw=0.8, label="tracked")
    a2.plot(t[win], 1e3 * (S["tip_ideal"] - S["tip"])[win], lw=0.8, label="ideal")
    a2.set_ylabel("error (mm)")
    a2.set_xlabel("t (s)")
    a2.legend(fontsize=7)
    fig.tight_layout()
    figs.append(
        (
            "Tip heave: truth, from tracked frames, from ideal pixels",
            save_figure(fig, out, "track_tip"),
        )
    )

    st = S["status"]
    fig, ax = _subplots(figsize=(9.0, 3.2))
    for code, label, color in (
        (0, "ok", "tab:green"),
        (1, "gated", "tab:orange"),
        (2, "lost", "tab:red"),
    ):
        ax.plot(t[: st.shape[0]], (st == code).sum(axis=1), lw=0.9, label=label, color=color)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("markers")
    # the reference tracker runs first: it is the first of the numbers' trackers
    ax.set_title(
        f"{next(iter(res.numbers['trackers']))} tracker, aided by the reduced filter"
        + (f"; {occ['markers_hidden']} markers occluded" if occ else ""),
        fontsize=9,
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    figs.append(("Marker status over time", save_figure(fig, out, "track_status")))
    return figs


def _data_uri(p: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(p.read_bytes()).decode()


def write_tracking_report(res: TrackingResult, out: str | Path) -> Path:
    """Draw the figures and write ``tracking.html`` (self-contained) and ``tracking.md``.

    Parameters
    ----------
    res : TrackingResult
        From :func:`wingrom.experiments.tracking.run_tracking`.
    out : str or Path
        Output folder (must exist).

    Returns
    -------
    Path
        The HTML file.

    Examples
    --------
    A tracking run renders and tracks a video (seconds to minutes), so the lines are
    not run here:

    >>> from wingrom.experiments.tracking import run_tracking
    >>> from wingrom.study import StudyConfig
    >>> res = run_tracking(StudyConfig(), "track_out", progress=False)  # doctest: +SKIP
    >>> write_tracking_report(res, "track_out").name  # doctest: +SKIP
    'tracking.html'
    """
    out = Path(out)
    figs = tracking_figures(res, out)
    lines = summary_lines(res.numbers)
    table = tracking_table(res.numbers)
    md = ["# Visual tracking of the rendered wing", ""]
    md += [f"- {x}" for x in lines] + [""]
    md += ["| " + " | ".join(table[0]) + " |", "|" + "---|" * len(table[0])]
    md += ["| " + " | ".join(r) + " |" for r in table[1:]] + [""]
    md += [f"![{c}]({p.name})" for c, p in figs]
    md += ["![annotated frames](tracking_preview.png)"]
    write_text(out / "tracking.md", "\n".join(md) + "\n")

    head = "".join(f"<th>{html.escape(c)}</th>" for c in table[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in table[1:]
    )
    parts = [
        "<!doctype html><meta charset='utf-8'><title>wingrom tracking</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:1000px;margin:2em auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:.2em .5em}"
        "img{max-width:100%}</style>",
        "<section id='tracking'><h2>Visual tracking of the rendered wing</h2><ul>",
        *(f"<li>{html.escape(x)}</li>" for x in lines),
        f"</ul><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>",
        *(
            f"<figure><img src='{_data_uri(p)}'><figcaption>{html.escape(c)}</figcaption></figure>"
            for c, p in figs
        ),
    ]
    prev = out / "tracking_preview.png"
    if prev.exists():
        parts.append(
            f"<figure><img src='{_data_uri(prev)}'><figcaption>Annotated frames (green ok, "
            "orange gated, red lost; white cross: the filter's prediction)"
            "</figcaption></figure>"
        )
    parts.append("</section>")
    return write_text(out / "tracking.html", "\n".join(parts) + "\n")
