"""Figure scaffolding shared by the post-processing figures.

The figures are plain :class:`matplotlib.figure.Figure` objects with an Agg canvas: no
pyplot, no backend switch and no global figure registry (so nothing is ever left open and
rendering is headless).  ``show=True`` creates the figure through pyplot instead, so that it
can be displayed with the user's interactive backend.

Each panel's axes carries its panel letter as its matplotlib label (``ax.get_label() == "c"``)
and each curve a descriptive label, so that the panels can be found and checked.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from cml_dluls.errors import InputError

from ._data import EventWindow

#: Figure size (inches) and default resolution: 13 x 9 in at 100 dpi = 1300 x 900 pixels,
#: readable at 100 % on a laptop screen.
FIGSIZE = (13.0, 9.0)
DPI = 100

MS = 1e3  # s -> ms, the time unit of every time axis


def new_figure(show: bool = False) -> Figure:
    """An empty figure (pyplot-managed only when ``show``).

    The panel layout is a fixed grid (:func:`grid`) rather than matplotlib's constrained
    layout: the labels are known in advance, and the fixed grid renders twice as fast.
    """
    if show:
        import matplotlib.pyplot as plt  # only for on-screen display

        return plt.figure(figsize=FIGSIZE, dpi=DPI)
    fig = Figure(figsize=FIGSIZE, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def grid(fig: Figure, nrows: int, ncols: int, title_lines: int = 1):
    """The panel grid, leaving room at the top for ``title_lines`` lines of title."""
    top = 0.915 - 0.022 * max(title_lines - 1, 0)
    return fig.add_gridspec(nrows, ncols, left=0.07, right=0.985, bottom=0.06, top=top,
                            hspace=0.5 if nrows > 2 else 0.32, wspace=0.2)


def panel(fig: Figure, spec, letter: str, title: str, ylabel: str,
          xlabel: str = "t (ms)", sharex=None):
    """Add one panel (axes labelled by its letter) with title, axis labels and a grid."""
    ax = fig.add_subplot(spec, sharex=sharex)
    ax.set_label(letter)
    ax.set_title(f"{letter}) {title}", loc="left", fontsize=11)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    return ax


def time_line(ax, t_s: np.ndarray, y: np.ndarray, label: str, **kw):
    """Plot ``y`` against time in ms."""
    return ax.plot(np.asarray(t_s) * MS, y, label=label, lw=kw.pop("lw", 1.3), **kw)[0]


def shade_events(axes, events: list[EventWindow]) -> None:
    """Shade the event windows (shock pulse, ramp contact) in every time panel."""
    for ax in axes:
        for ev in events:
            for a, b in ev.spans:
                ax.axvspan(a * MS, b * MS, color=ev.color, alpha=0.13, lw=0, zorder=0)


def legend(ax, **kw) -> None:
    """A legend, only when the panel has more than one labelled curve."""
    handles = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    if len(handles) > 1:
        ax.legend(fontsize=9, loc=kw.pop("loc", "best"), **kw)


def note(ax, text: str) -> None:
    """A centred message in an empty panel (e.g. 'no limiter elements')."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center",
            fontsize=11, color="0.4")


def finish(fig: Figure, name: str, run_path: Path, events: list[EventWindow],
           comments: tuple[str, ...] = (), save=None, dpi: int = DPI,
           show: bool = False, transient: bool = False) -> Figure:
    """Title (figure name, run folder's name, comments), the legend of the shading, powers
    of ten moved into the axis labels, optional PNG file.

    The shading legend goes into the first panel, together with that panel's curves;
    ``transient`` adds the entry of the hatched start-up transient (:func:`mark_transient`).
    With ``show`` the figure is then displayed (``pyplot.show()``, blocking in a script as
    the MATLAB figure windows stay open).
    """
    lines = [f"{name}: {Path(run_path).resolve().name}"]
    lines += [c for c in comments if c]
    fig.suptitle("\n".join(lines), fontsize=12, y=0.99, va="top")
    patches = [Patch(color=ev.color, alpha=0.3, label=ev.label) for ev in events if ev.spans]
    if transient:
        patches.append(Patch(facecolor="none", edgecolor=TRANSIENT_COLOR, hatch="///",
                             label="start-up transient"))
    if patches and fig.axes:
        first = fig.axes[0]
        curves = [ln for ln in first.get_lines() if not ln.get_label().startswith("_")]
        handles = (curves if len(curves) > 1 else []) + patches
        first.legend(handles=handles, fontsize=9, loc="best", framealpha=0.9)
    for ax in fig.axes:
        power_into_label(ax)
    if save is not None:
        save_png(fig, save, dpi)
    if show:
        import matplotlib.pyplot as plt

        plt.show()
    return fig


#: colour of the hatching that marks the start-up transient
TRANSIENT_COLOR = "0.7"

#: the start-up transient is looked for in this leading fraction of the time window
TRANSIENT_HEAD = 0.1


def _curves(ax):
    """(x, y) float arrays of the labelled curves of ``ax``."""
    out = []
    for ln in ax.get_lines():
        if ln.get_label().startswith("_"):
            continue
        out.append((np.asarray(ln.get_xdata(), dtype=float), np.asarray(ln.get_ydata(), dtype=float)))
    return out


def startup_transient_end(axes) -> float | None:
    """End (ms) of a start-up transient in the time panels ``axes``, or None.

    A run starts from the deck's initial state, and its first steps (the slider and the
    suspension settling onto each other) can swing far beyond what the rest of the run
    does.  In each curve, the rows of the first ``TRANSIENT_HEAD`` of the time window that
    lie outside the range of the rest, widened by a quarter of that range on each side,
    are transient; the transient ends at the latest such row over all curves.
    """
    end = None
    for ax in axes:
        for x, y in _curves(ax):
            ok = np.isfinite(x) & np.isfinite(y)
            x, y = x[ok], y[ok]
            if x.size < 20:
                continue
            head = x <= x[0] + TRANSIENT_HEAD * (x[-1] - x[0])
            tail = ~head
            if tail.sum() < 10:
                continue
            lo, hi = float(y[tail].min()), float(y[tail].max())
            pad = 0.25 * (hi - lo) if hi > lo else 0.1 * abs(hi) + 1e-300
            out = head & ((y < lo - pad) | (y > hi + pad))
            if out.any():
                t = float(x[np.flatnonzero(out)[-1]])
                end = t if end is None else max(end, t)
    return end


def mark_transient(axes, t_end_ms: float) -> None:
    """Hatch the start-up transient (window start .. ``t_end_ms``) in every panel and scale
    each panel to the curves after it; a panel whose transient goes off that scale says
    so in its right-hand title, with the transient's range."""
    for ax in axes:
        curves = _curves(ax)
        if not curves:
            continue
        x0 = min(float(np.nanmin(x)) for x, _ in curves if x.size)
        ax.axvspan(x0, t_end_ms, facecolor="none", edgecolor=TRANSIENT_COLOR, hatch="///",
                   lw=0, zorder=0)
        after = [y[(x > t_end_ms) & np.isfinite(y)] for x, y in curves]
        before = [y[(x <= t_end_ms) & np.isfinite(y)] for x, y in curves]
        after = np.concatenate(after) if after else np.zeros(0)
        before = np.concatenate(before) if before else np.zeros(0)
        if not after.size or not before.size:
            continue
        lo, hi = float(after.min()), float(after.max())
        if before.min() >= lo and before.max() <= hi:
            continue
        m = 0.06 * (hi - lo) if hi > lo else 0.1 * abs(hi) + 1e-300
        ax.set_ylim(lo - m, hi + m)
        ax.set_title(f"transient off scale: {before.min():.3g} to {before.max():.3g}",
                     loc="right", fontsize=8, color="0.35")


def log_scale_if_wide(ax, decades: float = 1.0) -> None:
    """A logarithmic y axis when the panel's curves span more than ``decades`` decades
    (a symmetric-log axis, linear within 1 unit of zero, when they reach zero or below)."""
    ys = [y[np.isfinite(y)] for _, y in _curves(ax)]
    ys = np.concatenate(ys) if ys else np.zeros(0)
    if not ys.size:
        return
    hi = float(np.abs(ys).max())
    pos = ys[ys > 0]
    if hi <= 0 or not pos.size:
        return
    if ys.min() > 0:
        if np.log10(hi / float(pos.min())) <= decades:
            return
        ax.set_yscale("log")
    else:
        if np.log10(hi) > decades:
            ax.set_yscale("symlog", linthresh=1.0)
        return
    # plain numbers at 1, 2, 5 x 10^k, so that the values can be read off
    plain = FuncFormatter(lambda v, _pos: f"{v:g}")
    ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(NullFormatter())


def power_into_label(ax) -> None:
    """Write the tick labels of a linear y axis whose values reach 1e4 or more (or stay
    below 1e-2) without matplotlib's offset text above the axes: the ticks are divided by
    a power of ten, which goes into the axis label ("(m/s², ×1e6)")."""
    if ax.get_yscale() != "linear":
        return
    lo, hi = ax.get_ylim()
    m = max(abs(lo), abs(hi))
    if not np.isfinite(m) or m == 0 or 1e-2 <= m < 1e4:
        return
    p = 3 * int(np.floor(np.log10(m) / 3))
    if p == 0:
        return
    scale = 10.0 ** p
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v / scale:.6g}"))
    label = ax.get_ylabel()
    tag = f"×1e{p}"
    ax.set_ylabel(f"{label[:-1]}, {tag})" if label.endswith(")") else f"{label} ({tag})")


def save_png(fig: Figure, path, dpi: int = DPI) -> Path:
    """Write the figure as PNG; a path that cannot be written is an InputError naming it."""
    path = Path(path)
    try:
        fig.savefig(path, dpi=dpi, format="png")
    except OSError as exc:
        raise InputError(path, None, f"cannot write the figure ({exc.strerror or exc})") from None
    return path
