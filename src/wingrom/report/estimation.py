"""Figures and sentences of the estimation scenario (``wingrom estimate``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..experiments.estimation import EstimationResult
from ..files import write_text
from ..study.config import StudyConfig
from .figures import _subplots, save_figure


def estimation_figures(
    res: EstimationResult, out: Path, cfg: StudyConfig
) -> list[tuple[str, Path]]:
    """Draw the estimation figures into ``out``; returns ``(caption, png)`` pairs.

    Parameters
    ----------
    res : EstimationResult
        From :func:`wingrom.experiments.estimation.run_estimation`.
    out : Path
        Output folder (must exist).
    cfg : StudyConfig
        The configuration of the run.

    Returns
    -------
    list of (str, Path)
        Captions and PNG files (each also written as SVG).

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> cfg, res = small_estimation()  # run_estimation of a 2-section wing, shared here
    >>> tmp = tempfile.TemporaryDirectory()
    >>> [p.name for _, p in estimation_figures(res, Path(tmp.name), cfg)]
    ['est_tip.png', 'est_dropout.png', 'est_flutter.png']

    >>> tmp.cleanup()
    """
    figs = []
    S = res.series
    t = S["t"]
    win = (t >= 5.0) & (t < 7.0)
    fig, (a1, a2) = _subplots(2, 1, figsize=(9.0, 5.5), sharex=True)
    a1.plot(t[win], 1e3 * S["tip"][win], "k", lw=1.4, label="true (182 states)")
    a1.plot(t[win], 1e3 * S["tip_full"][win], lw=0.9, label="full-order filter")
    a1.plot(
        t[win],
        1e3 * S["tip_rom"][win],
        lw=0.9,
        ls="--",
        label=f"reduced filter (r={res.numbers['order']})",
    )
    a1.set_ylabel("tip heave (mm)")
    a1.legend(fontsize=7)
    sig = res.numbers["tip_sigma_mm"]
    for key, color in (("full_ss", "C0"), ("reduced_ss", "C1")):
        a2.axhspan(-2 * sig[key], 2 * sig[key], color=color, alpha=0.12, lw=0)
    a2.plot(t[win], 1e3 * (S["tip_full"] - S["tip"])[win], lw=0.8, label="full-order error")
    a2.plot(t[win], 1e3 * (S["tip_rom"] - S["tip"])[win], lw=0.8, label="reduced error")
    a2.text(
        0.01,
        0.04,
        f"shaded: each filter's ±2σ (full {sig['full_ss']:.3f} mm, reduced "
        f"{sig['reduced_ss']:.3f} mm)",
        transform=a2.transAxes,
        fontsize=7,
    )
    a2.set_ylabel("error (mm)")
    a2.set_xlabel("t (s)")
    a2.legend(fontsize=7)
    fig.suptitle(f"Tip heave from {cfg.camera_rate_hz:g} fps marker tracking", fontsize=10)
    fig.tight_layout()
    figs.append(("True vs estimated tip heave", save_figure(fig, out, "est_tip")))

    fig, axes = _subplots(2, 1, figsize=(9.0, 5.5), sharex=True)
    o0 = cfg.est_duration / 2
    win = (t >= o0 - 0.5) & (t < o0 + 1.0)
    for ax, key, title in (
        (axes[0], "drop", f"{100 * cfg.dropout:g} % random marker dropout"),
        (axes[1], "occ", "0.2 s total occlusion"),
    ):
        ax.plot(t[win], 1e3 * S[f"tip_{key}_true"][win], "k", lw=1.2, label="true")
        ax.plot(t[win], 1e3 * S[f"tip_{key}"][win], lw=0.9, label="reduced time-varying filter")
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("tip heave (mm)")
    axes[1].axvspan(o0, o0 + 0.2, color="0.85", label="occluded")
    axes[1].legend(fontsize=7)
    axes[1].set_xlabel("t (s)")
    fig.tight_layout()
    figs.append(
        ("Estimation through dropouts and an occlusion", save_figure(fig, out, "est_dropout"))
    )

    runs = res.numbers["runs"]
    V = np.array([r["V"] for r in runs])
    fig, (a1, a2) = _subplots(1, 2, figsize=(9.0, 4.0))
    a1.plot(S["V_ref"], S["zeta_ref"], "k", lw=1.0, label="model eigenvalues")
    a1.errorbar(
        V,
        [r["critical_damping"] for r in runs],
        yerr=[2 * r["critical_damping_std"] for r in runs],
        fmt="o",
        ms=4,
        capsize=3,
        label="identified (±2σ)",
    )
    a1.axhline(0, color="0.5", lw=0.6)
    vf = res.numbers["flutter_reference"]["speed"]
    if vf:
        a1.axvline(vf, color="r", ls="--", lw=0.8, label=f"flutter {vf:.1f} m/s")
    x0, x1 = 0.8 * V.min(), 1.15 * (vf or V.max())
    a1.set_xlim(x0, x1)
    # the y range follows the identified points and the model curve up to flutter, not the
    # model's steep fall beyond it
    ident = np.array([r["critical_damping"] for r in runs])
    spread = 2 * np.array([r["critical_damping_std"] for r in runs])
    Vr, zr = np.asarray(S["V_ref"]), np.asarray(S["zeta_ref"])
    shown = zr[(Vr >= x0) & (Vr <= (vf or x1))]
    top = float(np.nanmax(np.concatenate([ident + spread, shown])))
    low = float(np.nanmin(np.concatenate([ident - spread, shown, [0.0]])))
    a1.set_ylim(low - 0.25 * (top - low), top + 0.1 * (top - low))
    a1.set_xlabel("airspeed (m/s)")
    a1.set_ylabel("damping ratio of the critical mode")
    a1.legend(fontsize=7)
    q = 0.5 * cfg.rho * V**2
    F = np.array([r["flutter_margin"] for r in runs])
    Fn = np.array([r["nominal_flutter_margin"] for r in runs])
    # one power of ten in the axis label instead of matplotlib's offset text by the title
    big = float(np.nanmax(np.abs(np.concatenate([F, Fn])))) or 1.0
    exp = int(np.floor(np.log10(big)))
    sc = 10.0**exp
    a2.plot(q, F / sc, "o", label="identified")
    a2.plot(q, Fn / sc, "x", label="model")
    qq = np.linspace(q.min(), 0.5 * cfg.rho * (1.15 * (vf or V.max())) ** 2, 100)
    a2.plot(qq, np.polyval(np.polyfit(q, F, 2), qq) / sc, lw=0.8, label="quadratic fit in q")
    a2.axhline(0, color="0.5", lw=0.6)
    pred = res.numbers.get("flutter_margin_prediction")
    a2.set_title(
        "Zimmerman-Weissenburger margin"
        + (f": predicted {pred:.1f} m/s" if pred else ": no zero crossing"),
        fontsize=9,
    )
    a2.set_xlabel("dynamic pressure (Pa)")
    a2.set_ylabel(f"F (10^{exp} rad⁴/s⁴)" if exp else "F (rad⁴/s⁴)")
    a2.legend(fontsize=7)
    fig.tight_layout()
    figs.append(
        ("Identified damping and flutter margin vs airspeed", save_figure(fig, out, "est_flutter"))
    )
    return figs


def summary_lines(numbers: dict[str, Any]) -> list[str]:
    """The scenario's results as sentences (for the CLI, the Markdown and the HTML).

    Parameters
    ----------
    numbers : dict
        ``EstimationResult.numbers`` (or ``estimation.json`` read back).

    Returns
    -------
    list of str
        One sentence per result.

    Examples
    --------
    >>> cfg, res = small_estimation()  # run_estimation of a 2-section wing, shared here
    >>> lines = summary_lines(res.numbers)
    >>> lines[0][:17], len(lines)
    ('Tip heave RMS 0.9', 7)
    """
    e = numbers["rms_error_mm"]
    ref = numbers["flutter_reference"]
    out = [
        f"Tip heave RMS {numbers['tip_rms_mm']:.3f} mm; estimation RMS error: full-order "
        f"steady-state filter {e['full_ss']:.4f} mm, reduced ({numbers['order']} states) "
        f"{e['reduced_ss']:.4f} mm (ratio {numbers['ratio_reduced_to_full']:.3f}).",
        f"Reduced time-varying filter: {e['reduced_kf']:.4f} mm; with "
        f"{100 * numbers.get('dropout', 0.5):g} % random marker "
        f"dropout {e['reduced_kf_dropout50']:.4f} mm; through a 0.2 s total occlusion the "
        f"error peaks at {numbers['occlusion_max_error_mm']:.3f} mm and is back to "
        f"{numbers['occlusion_recovered_rms_mm']:.4f} mm RMS 0.2-1.2 s after it.",
        f"NIS inside its 95 % chi-square band on {100 * numbers['nis_within_95']:.1f} % of "
        "frames (reduced model, full-order truth); the filters' own 1σ tip-heave error: "
        f"full {numbers['tip_sigma_mm']['full_ss']:.4f} mm, reduced "
        f"{numbers['tip_sigma_mm']['reduced_ss']:.4f} mm.",
    ]
    pred = numbers.get("flutter_margin_prediction")
    out.append(
        "Flutter: eigenvalue analysis "
        + (f"{ref['speed']:.2f} m/s at {ref['frequency_hz']:.2f} Hz" if ref["speed"] else "none")
        + "; Zimmerman-Weissenburger prediction from the identified modes "
        + (f"{pred:.2f} m/s" if pred else "not available")
        + (
            f" (from the model's own modes {numbers['nominal_margin_prediction']:.2f} m/s)."
            if numbers.get("nominal_margin_prediction")
            else "."
        )
    )
    for r in numbers["runs"]:
        out.append(
            f"V = {r['V']:g} m/s: critical mode {r['critical_frequency_hz']:.2f} Hz, damping "
            f"{r['critical_damping']:.4f} ± {r['critical_damping_std']:.4f} (model "
            f"{r['nominal_critical_damping']:.4f})."
        )
    return out


def write_estimation_report(res: EstimationResult, out: str | Path, cfg: StudyConfig) -> Path:
    """Draw the figures and write ``estimation.md`` beside ``estimation.json``.

    Parameters
    ----------
    res : EstimationResult
        From :func:`wingrom.experiments.estimation.run_estimation`; its ``figures`` are set.
    out : str or Path
        Output folder (must exist).
    cfg : StudyConfig
        The configuration of the run.

    Returns
    -------
    Path
        The Markdown file.

    Raises
    ------
    FileFormatError
        When a file cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> cfg, res = small_estimation()  # run_estimation of a 2-section wing, shared here
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_estimation_report(res, tmp.name, cfg).name, len(res.figures)
    ('estimation.md', 3)

    >>> tmp.cleanup()
    """
    out = Path(out)
    res.figures = estimation_figures(res, out, cfg)
    lines = summary_lines(res.numbers)
    return write_text(
        out / "estimation.md",
        "# Reduced-order estimation and flutter monitoring\n\n"
        + "\n".join(f"- {x}" for x in lines)
        + "\n\n"
        + "\n".join(f"![{cap}]({p.name})" for cap, p in res.figures)
        + "\n",
    )
