"""Figure plumbing shared by every figure of wingrom: colours, sizes, atomic saving."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import rc_context, rcParams
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import TICKDOWN, TICKLEFT, Line2D
from matplotlib.ticker import FixedFormatter, FixedLocator, FuncFormatter, NullLocator

from ..files import write_with
from ..reduction import registry

FIGURE_SIZE = (9.0, 4.2)
#: The colours of the methods, in the registry's order (cycled past the eighth).
PALETTE = ("#1f77b4", "#9467bd", "#d62728", "#ff7f0e", "#8c564b", "#2ca02c", "#7f7f7f", "#17becf")


def method_color(method: str) -> str:
    """The colour of ``method``: its place in the registry, cycling through :data:`PALETTE`.

    Parameters
    ----------
    method : str
        A method name (a name outside the registry is drawn black).

    Returns
    -------
    str
        A hex colour.

    Examples
    --------
    >>> method_color("bt"), method_color("mflmr"), method_color("full")
    ('#1f77b4', '#d62728', 'k')
    """
    names = list(registry.METHODS)
    if method not in names:
        return "k"
    return PALETTE[names.index(method) % len(PALETTE)]


#: Superscript digits: decade labels are plain text, so no math-text parser runs.
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def decade_label(k: int) -> str:
    """The label of the decade ``10**k`` as plain text with a superscript exponent.

    Parameters
    ----------
    k : int
        The exponent.

    Returns
    -------
    str
        ``"10"`` and the superscript ``k``.

    Examples
    --------
    >>> decade_label(-3), decade_label(2)
    ('10⁻³', '10²')
    """
    return "10" + str(int(k)).translate(_SUPERSCRIPT)


def log_ticks(
    ax: Axes,
    axis: str = "y",
    *,
    labels: int = 6,
    subs: Sequence[float] = (2, 3, 4, 5, 6, 7, 8, 9),
    minor_grid: float | None = None,
) -> None:
    """Place the ticks of a log axis once, from its limits: labelled decades, unlabelled minors.

    A tick object of matplotlib (marks, label, grid line) costs milliseconds to make
    and draw, and a log axis makes dozens of them, with labels set by the math-text
    parser. Here the axis gets at most ``labels`` decade ticks, labelled in plain
    text, and its minor ticks (``subs`` of each decade, or the unlabelled decades when
    the decades are thinned) are drawn as one line of tick-shaped markers, and their
    grid, if wanted, as one line collection. The limits are fixed at their autoscaled
    values, so call this after the data are plotted.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes whose ``axis`` is on a log scale.
    axis : {"x", "y"}
        Which axis.
    labels : int
        Most labelled decades; every second, third, ... decade is labelled past that.
    subs : sequence of float
        Minor ticks at these multiples of each decade (used when every decade is
        labelled and the axis spans at most ten decades, as matplotlib's own log axis).
    minor_grid : float, optional
        Alpha of grid lines at the minor ticks (none if omitted).

    Examples
    --------
    >>> fig, ax = _subplots()
    >>> _ = ax.semilogy([0, 1], [1e-3, 1.0])
    >>> log_ticks(ax, labels=4)
    >>> [t.get_text() for t in ax.get_yticklabels()]
    ['10⁻³', '10⁻²', '10⁻¹', '10⁰']
    """
    ax_axis = ax.yaxis if axis == "y" else ax.xaxis
    lims = ax.get_ylim() if axis == "y" else ax.get_xlim()
    (ax.set_ylim if axis == "y" else ax.set_xlim)(*lims)
    lo, hi = np.log10(sorted(lims))
    k0, k1 = math.ceil(lo - 1e-9), math.floor(hi + 1e-9)
    step = max(1, math.ceil((k1 - k0 + 1) / max(labels, 1)))
    first = math.ceil(k0 / step) * step
    major = list(range(first, k1 + 1, step))
    ax_axis.set_major_locator(FixedLocator([10.0**k for k in major]))
    ax_axis.set_major_formatter(FixedFormatter([decade_label(k) for k in major]))
    ax_axis.set_minor_locator(NullLocator())
    if step == 1 and hi - lo <= 10:
        minor = [m * 10.0**k for k in range(k0 - 1, k1 + 1) for m in subs]
    else:
        minor = [10.0**k for k in range(k0, k1 + 1) if k not in major]
    minor = [v for v in minor if lims[0] <= v <= lims[1] or lims[1] <= v <= lims[0]]
    if not minor:
        return
    tr = ax.get_yaxis_transform() if axis == "y" else ax.get_xaxis_transform()
    zeros = np.zeros(len(minor))
    xy = (zeros, minor) if axis == "y" else (minor, zeros)
    ax.add_artist(
        Line2D(
            *xy,
            ls="none",
            marker=TICKLEFT if axis == "y" else TICKDOWN,
            ms=rcParams[f"{axis}tick.minor.size"],
            mew=rcParams[f"{axis}tick.minor.width"],
            color=rcParams[f"{axis}tick.color"],
            transform=tr,
            clip_on=False,
        )
    )
    if minor_grid is not None:
        seg = [[(0, v), (1, v)] if axis == "y" else [(v, 0), (v, 1)] for v in minor]
        ax.add_artist(
            LineCollection(
                seg,
                transform=tr,
                colors=rcParams["grid.color"],
                linewidths=rcParams["grid.linewidth"],
                linestyles=rcParams["grid.linestyle"],
                alpha=minor_grid,
                zorder=1.5,
            )
        )


def symlog_labels(ax: Axes, axis: str = "y") -> None:
    """Label a symmetric-log axis in plain text (``0``, ``10²``, ``−10³``) instead of math text.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes whose ``axis`` is on a ``"symlog"`` scale.
    axis : {"x", "y"}
        Which axis.

    Examples
    --------
    >>> fig, ax = _subplots()
    >>> _ = ax.plot([-100, 100], [0, 1])
    >>> ax.set_xscale("symlog", linthresh=1.0)
    >>> symlog_labels(ax, "x")
    >>> ax.xaxis.get_major_formatter()(-100.0, 0)
    '−10²'
    """
    (ax.yaxis if axis == "y" else ax.xaxis).set_major_formatter(FuncFormatter(_symlog_label))


def _symlog_label(v: float, _pos: int | None = None) -> str:
    if v == 0:
        return "0"
    k = math.log10(abs(v))
    text = decade_label(round(k)) if abs(k - round(k)) < 1e-9 else f"{abs(v):g}"
    return ("−" if v < 0 else "") + text


def _subplots(*args: Any, figsize: tuple[float, float] = FIGURE_SIZE, **kwargs: Any) -> Any:
    """``(fig, axes)`` like ``pyplot.subplots``, on a pyplot-free :class:`Figure`."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*args, **kwargs)


class FigurePool:
    """Figures of one layout drawn one after another on the same Figure object.

    Making axes and their ticks costs about as much as drawing them, and a report
    draws the same layout for each model and sample rate. A figure taken from the pool
    a second time is the one drawn before, with its data, texts and legends removed,
    its colour cycle restarted and its limits back on autoscale; its axes, scales and
    ticks are kept (each figure sets its own scales, locators, titles and labels
    again). Take a figure again only after the previous one is saved.

    Examples
    --------
    >>> pool = FigurePool()
    >>> fig, ax = pool.subplots("line")
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> again, ax2 = pool.subplots("line")
    >>> again is fig, ax2 is ax, len(ax2.lines)
    (True, True, 0)
    """

    def __init__(self) -> None:
        self._figures: dict[str, tuple[Figure, Any]] = {}

    def subplots(
        self,
        name: str,
        nrows: int = 1,
        ncols: int = 1,
        *,
        figsize: tuple[float, float] = FIGURE_SIZE,
        sharex: bool = False,
        sharey: bool = False,
        squeeze: bool = True,
        gridspec_kw: dict[str, Any] | None = None,
    ) -> Any:
        """``(fig, axes)`` like :func:`_subplots`, reused for the same ``name`` and layout.

        Parameters
        ----------
        name : str
            The figure's kind; with the layout arguments it names the figure to reuse.
        nrows, ncols : int
            The grid of axes.
        figsize : tuple of float
            Figure size, inches.
        sharex, sharey, squeeze : bool
            As in :meth:`matplotlib.figure.Figure.subplots`.
        gridspec_kw : dict, optional
            As in :meth:`matplotlib.figure.Figure.subplots`.

        Returns
        -------
        tuple
            The figure and its axes, as ``Figure.subplots`` returns them.

        Examples
        --------
        >>> fig, axes = FigurePool().subplots("pair", 1, 2)
        >>> len(axes)
        2
        """
        kwargs = {"sharex": sharex, "sharey": sharey, "squeeze": squeeze}
        kwargs["gridspec_kw"] = gridspec_kw
        args = (nrows, ncols)
        key = repr((name, args, figsize, sorted(kwargs.items())))
        if key not in self._figures:
            self._figures[key] = _subplots(*args, figsize=figsize, **kwargs)
            return self._figures[key]
        fig, axes = self._figures[key]
        for ax in fig.axes:
            for artist in [*ax.lines, *ax.collections, *ax.patches, *ax.texts, *ax.artists]:
                artist.remove()
            if ax.legend_ is not None:
                ax.legend_.remove()
            for title in ("left", "center", "right"):
                ax.set_title("", loc=title)
            ax.set_xlabel("")
            ax.set_ylabel("")
            ax.set_prop_cycle(None)
            ax.relim()
            ax.autoscale()
        return fig, axes


def fixed_margins(
    fig: Figure,
    *,
    left: float = 0.8,
    right: float = 0.15,
    bottom: float = 0.55,
    top: float = 0.45,
    wspace: float = 0.3,
    hspace: float = 0.35,
) -> None:
    """Place the axes of ``fig``'s grid with margins and gaps given in inches.

    A layout engine (``tight_layout``, constrained layout) measures every text of the
    figure before it is drawn, which costs about as much as drawing it; margins fixed
    in inches hold tick labels, axis labels and titles of a figure whose texts are
    known, and keep the same room for them whatever the figure's size.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure whose axes come from one grid (``fig.subplots``).
    left, right, bottom, top : float
        Margins, inches.
    wspace, hspace : float
        Gaps between columns and between rows, inches.

    Examples
    --------
    >>> fig, axes = _subplots(1, 2)
    >>> fixed_margins(fig, left=0.9)
    >>> round(float(fig.subplotpars.left * fig.get_size_inches()[0]), 3)
    0.9
    """
    w, h = fig.get_size_inches()
    nrows, ncols = fig.axes[0].get_subplotspec().get_gridspec().get_geometry()
    ax_w = (w - left - right - (ncols - 1) * wspace) / ncols
    ax_h = (h - top - bottom - (nrows - 1) * hspace) / nrows
    fig.subplots_adjust(
        left=left / w,
        right=1.0 - right / w,
        bottom=bottom / h,
        top=1.0 - top / h,
        wspace=wspace / ax_w,
        hspace=hspace / ax_h,
    )


def save_figure(fig: Figure, out: Path, name: str, *, dpi: int = 100, vector: bool = True) -> Path:
    """Write ``fig`` as ``out/name.png`` and, if ``vector``, ``out/name.svg``, each atomically.

    Each format draws the figure anew: a figure of many points (time series, scatter,
    autocorrelations) is cheaper and smaller as PNG only.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    out : Path
        Output folder.
    name : str
        File stem.
    dpi : int
        PNG resolution.
    vector : bool
        Also write the SVG.

    Returns
    -------
    Path
        The PNG file.

    Raises
    ------
    FileFormatError
        If the folder is missing or not writable.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> fig, ax = _subplots()
    >>> _ = ax.plot([0, 1], [0, 1])
    >>> save_figure(fig, pathlib.Path(tempfile.mkdtemp()), "line").name
    'line.png'
    """
    png = out / f"{name}.png"
    # the fastest zlib level: about a third less time than the default for a tenth
    # more bytes on these figures
    png_options = {"compress_level": 1}
    write_with(png, lambda fh: fig.savefig(fh, format="png", dpi=dpi, pil_kwargs=png_options))
    if vector:
        # text as SVG text, not as glyph outlines: a smaller file, drawn in less time
        with rc_context({"svg.fonttype": "none"}):
            write_with(out / f"{name}.svg", lambda fh: fig.savefig(fh, format="svg"))
    return png
