"""Figures and the HTML section of ``wingrom suppress`` (pyplot-free)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..experiments.suppression import SuppressionResult
from ..files import write_text
from ..lti.bands import hz_to_rad
from .figures import _subplots, save_figure


def root_locus_figure(res: SuppressionResult, fmax_hz: float = 40.0) -> Figure:
    """Open- and closed-loop eigenvalues over airspeed (continuous equivalents ``log z / dt``).

    Parameters
    ----------
    res : SuppressionResult
        From :func:`wingrom.experiments.suppression.run`.
    fmax_hz : float
        Show modes below this frequency.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: open loop, closed loop; colour = airspeed.

    Examples
    --------
    A full ``wingrom suppress`` run takes minutes, so the lines are not run here:

    >>> from wingrom.experiments import suppression
    >>> from wingrom.study import StudyConfig
    >>> res = suppression.run(StudyConfig(), "suppress_out")  # doctest: +SKIP
    >>> root_locus_figure(res, fmax_hz=30.0).savefig("suppress_out/locus.png")  # doctest: +SKIP
    """
    sw = res.sweep
    fig, ax = _subplots(1, 2, sharey=True, figsize=(10.0, 4.5))
    vmin, vmax = float(sw["speeds"][0]), float(sw["speeds"][-1])
    for a, key, title in ((ax[0], "open", "open loop"), (ax[1], "closed", "closed loop")):
        for V, z in zip(sw["speeds"], sw[key], strict=True):
            s = np.log(z.astype(complex)) / sw["dt"]
            keep = (np.abs(s.imag) < hz_to_rad(fmax_hz)) & (s.imag >= 0)
            col = (float(V) - vmin) / (vmax - vmin)
            a.scatter(s.real[keep], s.imag[keep] / (2 * np.pi), s=6, color=(col, 0.2, 1 - col))
        a.axvline(0.0, color="k", lw=0.8)
        a.set_title(f"{title} ({vmin:.0f}-{vmax:.0f} m/s, blue -> red)")
        a.set_xlabel("Re s (1/s)")
        a.set_xlim(-60, 30)
    ax[0].set_ylabel("frequency (Hz)")
    return fig


def response_figure(res: SuppressionResult) -> Figure:
    """Root bending (open vs closed loop) and flap activity with the actuator limits.

    Parameters
    ----------
    res : SuppressionResult
        From :func:`wingrom.experiments.suppression.run`.

    Returns
    -------
    matplotlib.figure.Figure
        Three stacked panels.

    Examples
    --------
    A full ``wingrom suppress`` run takes minutes, so the lines are not run here:

    >>> from wingrom.experiments import suppression
    >>> from wingrom.study import StudyConfig
    >>> res = suppression.run(StudyConfig(), "suppress_out")  # doctest: +SKIP
    >>> response_figure(res).savefig("suppress_out/responses.png")  # doctest: +SKIP
    """
    r = res.responses
    lim = res.summary["limits"]
    fig, ax = _subplots(3, 1, figsize=(9.0, 8.0))
    k08 = next(k for k in r if k.endswith("_open"))
    c08 = k08.replace("_open", "_closed")
    ax[0].plot(r[k08]["t"], r[k08]["root_bending"], lw=0.7, color="0.5", label="open loop")
    ax[0].plot(r[c08]["t"], r[c08]["root_bending"], lw=0.7, label="closed loop")
    ax[0].set_ylabel("root bending (N m)")
    ax[0].set_title(f"Dryden turbulence, {k08.split('_')[1]} x flutter speed")
    ax[0].legend(loc="upper right")
    c11 = "dryden_1.1_closed"
    for a, sig, lab, L in (
        (ax[1], "flap_deflection", "flap deflection (rad)", lim["max_deflection"]),
        (ax[2], "flap_rate", "flap rate (rad/s)", lim["max_rate"]),
    ):
        a.plot(r[c11]["t"], r[c11][sig], lw=0.7, label="Dryden, 1.1 x")
        a.plot(r[c08]["t"], r[c08][sig], lw=0.7, label=f"Dryden, {k08.split('_')[1]} x")
        for y in (-L, L):
            a.axhline(y, color="r", ls="--", lw=0.8)
        a.set_ylabel(lab)
        a.legend(loc="upper right")
    ax[2].set_xlabel("time (s)")
    return fig


def margins_figure(res: SuppressionResult) -> Figure:
    """Nyquist plot of the loop at the flap input and ``|1 + L|`` against frequency.

    Parameters
    ----------
    res : SuppressionResult
        From :func:`wingrom.experiments.suppression.run`.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels.

    Examples
    --------
    A full ``wingrom suppress`` run takes minutes, so the lines are not run here:

    >>> from wingrom.experiments import suppression
    >>> from wingrom.study import StudyConfig
    >>> res = suppression.run(StudyConfig(), "suppress_out")  # doctest: +SKIP
    >>> margins_figure(res).savefig("suppress_out/margins.png")  # doctest: +SKIP
    """
    m = res.margins
    fig, ax = _subplots(1, 2, figsize=(10.0, 4.5))
    ax[0].plot(m.L.real, m.L.imag, lw=0.8)
    ax[0].plot(m.L.real, -m.L.imag, lw=0.8, ls=":")
    ax[0].plot([-1], [0], "r+", ms=10)
    ax[0].set_xlim(-3, 2)
    ax[0].set_ylim(-2.5, 2.5)
    ax[0].set_title(f"L at the flap input: GM {m.gain_db:.1f} dB, PM {m.phase_deg:.0f} deg")
    ax[1].semilogx(m.w / (2 * np.pi), np.abs(1 + m.L), lw=0.8)
    ax[1].axhline(m.disk, color="r", ls="--", lw=0.8)
    ax[1].set_xlabel("frequency (Hz)")
    ax[1].set_ylabel("|1 + L|")
    ax[1].set_title(f"min |1 + L| = {m.disk:.2f}")
    return fig


def vision_figure(res: SuppressionResult) -> Figure:
    """The loop fed by tracked pixels against the ideal-pixel loop on the same gusts.

    Parameters
    ----------
    res : SuppressionResult
        With ``summary["vision"]`` (:func:`wingrom.experiments.vision_loop.run_vision`).

    Returns
    -------
    matplotlib.figure.Figure
        Flap command and root bending at 1.1 x (with and without the occluder), root
        bending below flutter, and the tracking error.

    Examples
    --------
    A full ``wingrom suppress`` run takes minutes, so the lines are not run here:

    >>> from wingrom.experiments import suppression
    >>> from wingrom.study import StudyConfig
    >>> res = suppression.run(StudyConfig(), "suppress_out")  # doctest: +SKIP
    >>> vision_figure(res).savefig("suppress_out/vision.png")  # doctest: +SKIP
    """
    r, v = res.responses, res.summary["vision"]
    below = next(k for k in v["cases"] if not k.startswith("1.1"))
    fig, ax = _subplots(4, 1, sharex=True, figsize=(9.0, 10.0))
    c11, occ, lo = r["vision_1.1"], r["vision_1.1_occluded"], r[f"vision_{below}"]
    ax[0].plot(c11["t"], c11["command"], lw=0.7, color="0.4", label="ideal pixels (noise-free)")
    ax[0].plot(c11["t"], c11["vision_command"], lw=0.7, label="tracked pixels")
    ax[0].plot(occ["t"], occ["vision_command"], lw=0.7, ls=":", label="tracked, occluded")
    ax[0].set_ylabel("flap command (rad)")
    ax[0].set_title(f"Dryden turbulence, 1.1 x flutter speed ({v['tracker']} tracker)")
    ax[1].plot(
        c11["t"], c11["root_bending"], lw=0.7, color="0.4", label="ideal pixels (noise-free)"
    )
    ax[1].plot(c11["t"], c11["vision_root_bending"], lw=0.7, label="tracked pixels")
    ax[1].plot(occ["t"], occ["vision_root_bending"], lw=0.7, ls=":", label="tracked, occluded")
    ax[1].set_ylabel("root bending, 1.1 x (N m)")
    o = r.get(f"vision_{below}_open")
    if o is not None:
        ax[2].plot(o["t"], o["root_bending"], lw=0.7, color="0.75", label="open loop")
    ax[2].plot(lo["t"], lo["root_bending"], lw=0.7, color="0.4", label="ideal pixels (noise-free)")
    ax[2].plot(lo["t"], lo["vision_root_bending"], lw=0.7, label="tracked pixels")
    ax[2].set_ylabel(f"root bending, {below} x (N m)")
    for name, d in (("1.1 x", c11), ("1.1 x, occluded", occ), (f"{below} x", lo)):
        ax[3].plot(d["t"], np.fmax.reduce(d["pixel_error"], axis=1), lw=0.6, label=name)
    ax[3].set_ylabel("largest tracking error (px)")
    ax[3].set_xlabel("time (s)")
    for a in ax:
        a.legend(loc="upper right", fontsize=7)
    return fig


def _vision_rows(v: dict) -> list[tuple[str, str]]:
    rows = []
    for key, e in v["cases"].items():
        txt = (
            f"RMS root bending {e['vision_rms_root_bending']:.2f} N m (ideal pixels "
            f"{e['ideal_rms_root_bending']:.2f}); max |beta| {e['vision_max_deflection']:.3f} "
            f"rad, max |beta'| {e['vision_max_rate']:.2f} rad/s; tracking RMS "
            f"{e['tracking']['rms_px']} px; "
            + ("bounded" if e["bounded"] else "NOT bounded")
            + (", within limits" if e["within_limits"] else ", OUTSIDE limits")
        )
        if "vision_reduction" in e:
            txt += (
                f"; RMS reduction -{100 * e['vision_reduction']:.1f} % (ideal "
                f"-{100 * e['ideal_reduction']:.1f} %)"
            )
        if "occlusion" in e:
            txt += (
                f"; {e['occlusion']['markers_hidden']} markers hidden, re-acquired after "
                f"{e['occlusion']['max_delay_frames']} frames"
            )
        how = f"{v.get('measurement', 'linear')} camera model, gust {v['gust_sigma']:g} m/s"
        rows.append((f"tracked pixels, {key} x ({e['controller']}; {how})", txt))
    return rows


def write_suppression_report(res: SuppressionResult, out: str | Path) -> Path:
    """Save the three figures and ``suppression.html`` (a table of the measured numbers).

    Parameters
    ----------
    res : SuppressionResult
        From :func:`wingrom.experiments.suppression.run`.
    out : str or Path
        Folder (the one ``run`` wrote).

    Returns
    -------
    Path
        The HTML file.

    Examples
    --------
    A full ``wingrom suppress`` run takes minutes, so the lines are not run here:

    >>> from wingrom.experiments import suppression
    >>> from wingrom.study import StudyConfig
    >>> res = suppression.run(StudyConfig(), "suppress_out")  # doctest: +SKIP
    >>> write_suppression_report(res, "suppress_out").name  # doctest: +SKIP
    'suppression.html'
    """
    out = Path(out)
    figs = {
        "suppression_root_locus": root_locus_figure(res),
        "suppression_responses": response_figure(res),
        "suppression_margins": margins_figure(res),
    }
    if "vision" in res.summary:
        figs["suppression_vision"] = vision_figure(res)
    for name, fig in figs.items():
        save_figure(fig, out, name)
    s = res.summary
    d = s["dryden"]
    rows = [
        ("open-loop flutter speed (m/s)", f"{s['open_loop_flutter_speed']:.2f}"),
        ("closed-loop flutter speed (m/s)", f"{s['closed_loop_flutter_speed'] or np.inf:.2f}"),
        (
            "controller order / delay frames / sign",
            f"{s['controller_order']} / {s['delay_frames']} / {s['feedback_sign']:+d}",
        ),
        (
            "margins at design speed",
            f"{s['margins_at_design']['gain_db']:.1f} dB, "
            f"{s['margins_at_design']['phase_deg']:.0f} deg, min|1+L| "
            f"{s['margins_at_design']['disk']:.2f}",
        ),
    ]
    for key, e in d.items():
        txt = (
            f"max |beta| {e['max_deflection']:.3f} rad, max |beta'| {e['max_rate']:.2f} rad/s, "
            f"RMS root bending {e['closed_rms_root_bending']:.1f} N m"
        )
        if "reduction" in e:
            txt += f" (open loop {e['open_rms_root_bending']:.1f}, -{100 * e['reduction']:.0f} %)"
        rows.append((f"Dryden at {key} x flutter ({e['controller']})", txt))
    it = s.get("interpolated_schedule")
    if it:
        v = it["closed_loop_flutter_speed"]
        top = max(it["sweep_speeds"])
        rows.append(
            (
                f"interpolated schedule ({it['order']}-state common basis, "
                f"{len(it['design_speeds'])} designs)",
                (f"closed-loop flutter {v:.2f} m/s" if v else f"stable to {top:.1f} m/s")
                + f"; margins at 1.2 x {it['margins_at_1p2']['gain_db']:.1f} dB, "
                f"{it['margins_at_1p2']['phase_deg']:.0f} deg",
            )
        )
    if "vision" in s:
        rows += _vision_rows(s["vision"])
    body = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in rows)
    imgs = "".join(f'<p><img src="{n}.png" alt="{n}"></p>' for n in figs)
    page = (
        "<section><h2>Flutter suppression from camera measurements</h2>"
        f"<table>{body}</table>{imgs}</section>\n"
    )
    return write_text(out / "suppression.html", page)
