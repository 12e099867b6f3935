"""``timestep(n1, n2)``: the step-size history of an error-controlled run (``timestep.dat``,
``docs/file-formats.md`` §7.7): a) the scaled local error estimate of every accepted step
against the tolerance line 1 (as the error estimate figure of the dissertation), b) the
step size, c) coupling passes and Reynolds iterations per step, d) rejected attempts."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from cml_dluls.errors import InputError
from cml_dluls.io.outputs import TIMESTEP_FILE
from cml_dluls.io.tables import read_table

from ._plotting import DPI, finish, grid, legend, new_figure, panel, time_line

__all__ = ["timestep"]


def timestep(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False, tol=None):
    """The figure of ``path/timestep.dat`` rows n1..n2 (1-based, 0 0 = all).

    ``tol``: the run's tolerance; without it the error panel shows the estimate as
    written (the default tolerance line is drawn at 1e-3)."""
    p = Path(path) / TIMESTEP_FILE.filename
    if not p.is_file():
        raise InputError(p, None, "no timestep.dat here: it is written by runs with "
                                  "--time-step adaptive")
    tab = np.atleast_2d(read_table(p))
    if tab.size == 0:
        raise InputError(p, None, "timestep.dat holds no rows")
    lo = max(int(n1), 1) - 1 if n1 else 0
    hi = int(n2) if n2 else tab.shape[0]
    tab = tab[lo:hi]
    t, dt, err, passes, reyn, rej = (tab[:, k] for k in range(6))
    fig = new_figure(show)
    gs = grid(fig, 2, 2)
    a = panel(fig, gs[0, 0], "a", "Local error estimate (Zienkiewicz-Xie)", "scaled error")
    time_line(a, t, np.maximum(err, 1e-30), "estimate", color="k", marker=".", ms=3, lw=0.8)
    a.axhline(1e-3 if tol is None else tol, color="tab:red", ls="--", label="tolerance")
    a.set_yscale("log")
    legend(a)
    b = panel(fig, gs[0, 1], "b", "Step size", "dt (us)", sharex=a)
    time_line(b, t, dt * 1e6, "dt", color="tab:blue", drawstyle="steps-pre")
    c = panel(fig, gs[1, 0], "c", "Work per step", "count", sharex=a)
    time_line(c, t, passes, "coupling passes", color="tab:green")
    time_line(c, t, reyn, "Reynolds iterations", color="tab:orange")
    legend(c)
    d = panel(fig, gs[1, 1], "d", "Rejected attempts", "count", sharex=a)
    time_line(d, t, rej, "rejected", color="tab:red", drawstyle="steps-pre")
    return finish(fig, "timestep", Path(path), [], (), save, dpi, show)
