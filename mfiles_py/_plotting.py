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
           show: bool = False) -> Figure:
    """Title (figure name, run directory, comments), event legend, optional PNG file.

    With ``show`` the figure is then displayed (``pyplot.show()``, blocking in a script as
    the MATLAB figure windows stay open).
    """
    lines = [f"{name}: {Path(run_path).resolve()}"]
    lines += [c for c in comments if c]
    fig.suptitle("\n".join(lines), fontsize=12, y=0.99, va="top")
    handles = [Patch(color=ev.color, alpha=0.3, label=ev.label) for ev in events if ev.spans]
    if handles:
        fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(0.995, 0.995),
                   fontsize=9, title="shaded", title_fontsize=9)
    if save is not None:
        save_png(fig, save, dpi)
    if show:
        import matplotlib.pyplot as plt

        plt.show()
    return fig


def save_png(fig: Figure, path, dpi: int = DPI) -> Path:
    """Write the figure as PNG; a path that cannot be written is an InputError naming it."""
    path = Path(path)
    try:
        fig.savefig(path, dpi=dpi, format="png")
    except OSError as exc:
        raise InputError(path, None, f"cannot write the figure ({exc.strerror or exc})") from None
    return path
