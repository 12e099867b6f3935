"""The v5.1 MATLAB post-processors as Python functions.

Same names and positional arguments as the m-files of the manual (dissertation Appendix
A.7): ``n1, n2`` select the rows (both 0: the whole history).  The panels and their sources
follow ``docs/file-formats.md`` §7.5; the columns are read by their catalogue names
(:mod:`cml_dluls.io.outputs.catalogue`), those of the 6.4 file set (§7.1, the legacy
Fortran's own outputs) or of the v5.1 output set (``docs/file-formats.md`` §3:
``attitude.dat``, ``shock.dat``, 6-column ``lultab.dat``).  Docstrings give the column
names with their 1-based numbers in the 6.4 layout.  Every function reads the output files of the current directory (or
``path=``, a directory or a :class:`mfiles_py.RunOutputs` to share the reading between
figures), returns the :class:`matplotlib.figure.Figure`, and writes a PNG when ``save=``
is given (``dpi=``, default 100: 1300 x 900 pixels).  ``show=True`` makes the figure through
pyplot and shows it on screen (``pyplot.show()``); otherwise rendering is headless (Agg).

Units (the manual's): time in ms, spacing in nm, angles in µrad (actuator angle in mrad),
forces in mN, suspension displacements in µm.

Row ranges: ``n1, n2`` count the rows of the figure's primary file (named in each
docstring) from 1, inclusive; the other files are cut to the same time window (join on
time, ``docs/file-formats.md`` §7.0 "Write schedule groups").  See :func:`mfiles_py._data.row_window`.
"""
from __future__ import annotations

import logging

import numpy as np

from cml_dluls.errors import InputError

from ._data import (CLEARANCE_SENTINEL, OutputTable, RunOutputs, event_windows, row_window,
                    shock_acceleration_g)
from ._plotting import (DPI, finish, grid, legend, log_scale_if_wide, mark_transient, new_figure, note,
                        panel, shade_events, startup_transient_end, time_line)

log = logging.getLogger("cml_dluls.mfiles")

__all__ = ["displaceLUL", "displaceSHOCK", "force", "cestat", "lulbehav", "actmot"]

#: the fhhist.dat columns of the attitude panels
_FHHIST = ("fh", "pitch", "roll", "clearance")

NM = 1e9      # m -> nm
URAD = 1e6    # rad -> µrad
MRAD = 1e3    # rad -> mrad
MN = 1e3      # N -> mN
UM_PER_MM = 1e3   # mm -> µm
UM_PER_M = 1e6    # m -> µm


def _scaled(x: np.ndarray, factor: float) -> np.ndarray:
    """``x * factor`` without overflow warnings (legacy runaway rows reach 1e50)."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.asarray(x, dtype=float) * factor


def _run(path) -> RunOutputs:
    """``path=`` may be a directory or a :class:`RunOutputs` already read (shared by figures)."""
    return path if isinstance(path, RunOutputs) else RunOutputs(path)


class _Window:
    """Rows n1..n2 of the primary file and the same time window of the other files."""

    def __init__(self, run: RunOutputs, primary: OutputTable, n1, n2):
        self.run = run
        self.t0, self.t1, self.tol = row_window(primary, n1, n2)
        self._primary_all = primary
        self._seen: dict[str, OutputTable] = {}
        self.primary = self(primary)

    def _nonfinite(self, tab: OutputTable) -> tuple[int, int, float] | None:
        """(rows with a NaN/Inf value, 1-based row of the first in the file, its time in s)
        over the window, or None."""
        t = tab.t
        inside = (t >= self.t0 - self.tol) & (t <= self.t1 + self.tol)
        bad = np.flatnonzero(inside & ~np.isfinite(tab.data).all(axis=1))
        if not bad.size:
            return None
        i = int(bad[0])
        return int(bad.size), i + 1, float(t[i])

    @staticmethod
    def _describe(name: str, bad: tuple[int, int, float]) -> str:
        n, row, t = bad
        when = f"t = {t * 1e3:.6g} ms" if np.isfinite(t) else "a non-finite t"
        return f"{name}: {n} row(s) with NaN/Inf values, the first at row {row} ({when})"

    def notes(self) -> tuple[str, ...]:
        """A title line naming the non-finite rows of the primary file, if any.

        Legacy runs can run away to NaN (``docs/numerics.md`` §16); the row number tells
        the reader which ``n2`` keeps to the physical part of the history.
        """
        bad = self._nonfinite(self._primary_all)
        return (self._describe(self._primary_all.name, bad),) if bad else ()

    def warn_nonfinite(self) -> None:
        """A warning (logger ``cml_dluls.mfiles``) for each file of the figure with NaN/Inf
        rows in the window: how many, from which row and time; they are drawn as gaps."""
        for tab in self._seen.values():
            bad = self._nonfinite(tab)
            if bad:
                log.warning("%s; the curves have gaps there", self._describe(tab.name, bad))

    def register(self, tab: OutputTable) -> None:
        """Count ``tab`` among the figure's files (for :meth:`warn_nonfinite`)."""
        self._seen.setdefault(tab.name, tab)

    def __call__(self, tab: OutputTable) -> OutputTable:
        self.register(tab)
        return tab.window(self.t0, self.t1, self.tol)

    def events(self):
        return event_windows(self.run, self.t0, self.t1, self.tol)


def _slider_z(run: RunOutputs) -> OutputTable:
    """The file of the slider-centre z displacement ``uz`` (mm): slider.dat (6.4), else
    attitude.dat (v5.1).

    slider.dat's uz (col 5) is ``uz - zslider0``, the displacement from the gram-load
    static position (``docs/file-formats.md`` §7.1.10); v5.1's attitude.dat uz (col 4) is
    the slider z displacement (``docs/file-formats.md`` §3), read with the same meaning.
    """
    return run.first_of(("slider.dat", "attitude.dat"), (("uz",), ("uz",)))


def _disk_z_um(run: RunOutputs) -> tuple[OutputTable, np.ndarray]:
    """Disk displacement under the slider in µm: disk_atd.dat ``w`` (col 3, m) or
    shock.dat ``disk_z`` (col 3, mm)."""
    tab = run.first_of(("disk_atd.dat", "shock.dat"), (("w",), ("disk_z",)))
    if tab.name == "disk_atd.dat":
        return tab, _scaled(tab.col("w"), UM_PER_M)
    return tab, _scaled(tab.col("disk_z"), UM_PER_MM)


def _clearance_nm(fh: OutputTable) -> np.ndarray:
    """fhhist.dat ``clearance`` (col 6) in nm; the 1e22 'no finite node' sentinel
    (``docs/file-formats.md`` §7.1.1) is not plotted."""
    c = fh.col("clearance")
    c = np.where(np.isclose(c, CLEARANCE_SENTINEL, rtol=1e-12, atol=0.0), np.nan, c)
    return _scaled(c, NM)


def _attitude_panels(fig, specs, letters, fh: OutputTable, sharex):
    """The four fhhist.dat panels shared by displaceLUL and displaceSHOCK."""
    fl, cl, pl, rl = letters
    axes = []
    ax = panel(fig, specs[0], fl, "Nominal fly height (trailing-edge centre)", "FH (nm)", sharex=sharex)
    time_line(ax, fh.t, _scaled(fh.col("fh"), NM), "nominal FH")
    axes.append(ax)
    ax = panel(fig, specs[1], cl, "Minimum clearance", "clearance (nm)", sharex=sharex)
    time_line(ax, fh.t, _clearance_nm(fh), "minimum clearance", color="tab:red")
    axes.append(ax)
    ax = panel(fig, specs[2], pl, "Pitch", "pitch (µrad)", sharex=sharex)
    time_line(ax, fh.t, _scaled(fh.col("pitch"), URAD), "pitch", color="tab:green")
    axes.append(ax)
    ax = panel(fig, specs[3], rl, "Roll (IDEMA sign)", "roll (µrad)", sharex=sharex)
    time_line(ax, fh.t, _scaled(fh.col("roll"), URAD), "roll", color="tab:brown")
    axes.append(ax)
    return axes


def _label_last_value(ax, unit: str) -> None:
    """Write the last finite value of the panel's first curve beside its end."""
    ln = ax.get_lines()[0]
    x, y = np.asarray(ln.get_xdata(), dtype=float), np.asarray(ln.get_ydata(), dtype=float)
    ok = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if ok.size:
        i = ok[-1]
        ax.annotate(f"{y[i]:.3g} {unit}", xy=(x[i], y[i]), xytext=(-2, 6),
                    textcoords="offset points", ha="right", va="bottom", fontsize=8,
                    color=ln.get_color())


def displaceLUL(n1=0, n2=0, comment1="", comment2="", comment3="", comment4="", *,
                path=".", save=None, dpi=DPI, show=False):
    """L/UL displacements and attitude (primary file for ``n1, n2``: fhhist.dat).

    a) L/UL tab (lultab.dat tab_z, col 3) and slider-centre (slider.dat uz, col 5)
    displacements, µm; b) nominal FH (fhhist fh, col 2), c) minimum clearance (clearance,
    col 6), nm; d) pitch (col 3), e) roll (col 4), µrad.  The comments are printed under
    the title.

    The files hold the tab and slider displacements relative to their gram-load
    static positions (``- ztab0``, ``- zslider0``, ``docs/file-formats.md`` §7.1.10,
    §7.1.12); the
    static positions themselves are not in any output file, so panel a) shows the
    displacements from the static position (both curves share that reference).
    """
    run = _run(path)
    fh_all = run.table("fhhist.dat", *_FHHIST)
    w = _Window(run, fh_all, n1, n2)
    fh = w.primary
    lul = w(run.table("lultab.dat", "tab_z"))
    sl = w(_slider_z(run))

    fig = new_figure(show)
    comments = tuple(c for c in (comment1, comment2, comment3, comment4) if c) + w.notes()
    gs = grid(fig, 3, 2, 1 + len(comments))
    a = panel(fig, gs[0, :], "a",
              "L/UL tab and slider-centre displacement (from the gram-load static position)",
              "displacement (µm)")
    time_line(a, lul.t, _scaled(lul.col("tab_z"), UM_PER_MM), "L/UL tab")
    time_line(a, sl.t, _scaled(sl.col("uz"), UM_PER_MM), "slider centre")
    legend(a)
    axes = [a] + _attitude_panels(fig, [gs[1, 0], gs[1, 1], gs[2, 0], gs[2, 1]],
                                  "bcde", fh, a)
    for ax in axes[1:3]:        # from micrometres down to the flying height
        log_scale_if_wide(ax)
        _label_last_value(ax, "nm")
    events = w.events()
    shade_events(axes, events)
    w.warn_nonfinite()
    return finish(fig, "displaceLUL", run.path, events,
                  comments, save, dpi, show)


def displaceSHOCK(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False):
    """Shock response (primary file for ``n1, n2``: fhhist.dat).

    a) applied acceleration (disk_atd acc, col 2, / 9.81, or v5.1 shock.dat acc), G;
    b) displacements, µm: L/UL tab at the load-beam tip (lultab tab_z, col 3), slider
    centre (slider uz, col 5), disk under the slider (disk_atd w, col 3, m; shock.dat
    disk_z, mm); c) nominal FH, d) minimum clearance (nm); e) pitch, f) roll (µrad).

    ``docs/file-formats.md`` §7.5 offers "beam cols 4-5 (load beam) or lultab col 3"; the
    tab (lultab tab_z) is used because it shares the static-position reference of the slider
    curve, while beam.dat holds absolute displacements (including the static deflection,
    tenths of a mm) that would flatten the other curves.
    """
    run = _run(path)
    fh_all = run.table("fhhist.dat", *_FHHIST)
    w = _Window(run, fh_all, n1, n2)
    fh = w.primary
    disk_tab, disk_um = _disk_z_um(run)
    keep = (disk_tab.t >= w.t0 - w.tol) & (disk_tab.t <= w.t1 + w.tol)
    w.register(disk_tab)
    acc = w(shock_acceleration_g(run))
    lul = w(run.table("lultab.dat", "tab_z"))
    sl = w(_slider_z(run))

    fig = new_figure(show)
    gs = grid(fig, 3, 2, 1 + len(w.notes()))
    a = panel(fig, gs[0, 0], "a", "Applied shock acceleration", "acceleration (G)")
    time_line(a, acc.t, acc.col("acc"), "acceleration", color="tab:orange")
    b = panel(fig, gs[0, 1], "b", "Displacements (from the static position)",
              "displacement (µm)", sharex=a)
    time_line(b, lul.t, _scaled(lul.col("tab_z"), UM_PER_MM), "L/UL tab (load-beam tip)")
    # the slider follows the disk within nanometres: the disk is a wide pale band under
    # the slider-centre line, which is drawn on top
    time_line(b, disk_tab.t[keep], disk_um[keep], "disk under the slider",
              color="tab:green", lw=5, alpha=0.35, solid_capstyle="butt")
    time_line(b, sl.t, _scaled(sl.col("uz"), UM_PER_MM), "slider centre", color="tab:red",
              zorder=3)
    legend(b)
    attitude = _attitude_panels(fig, [gs[1, 0], gs[1, 1], gs[2, 0], gs[2, 1]], "cdef", fh, a)
    t_end = startup_transient_end(attitude)
    if t_end is not None:
        mark_transient(attitude, t_end)
    events = w.events()
    shade_events([a, b] + attitude, events)
    w.warn_nonfinite()
    return finish(fig, "displaceSHOCK", run.path, events, w.notes(), save, dpi, show,
                  transient=t_end is not None)


def force(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False):
    """Forces on the slider (primary file for ``n1, n2``: wload.dat).

    a) air-bearing forces: positive (wload fp, col 5), negative (fn, col 8; includes the
    electrostatic force, ``docs/file-formats.md`` §7.6), net (f, col 2), mN; b) bearing
    force centre (xf, yf, cols 3-4, x from the leading edge and y from the centre line,
    /L); c) asperity contact force (contact.dat f, col 2), d) elastic impact force
    (impact.dat f, col 2), mN.
    """
    run = _run(path)
    wl_all = run.table("wload.dat", "f", "xf", "yf", "fp", "fn")
    w = _Window(run, wl_all, n1, n2)
    wl = w.primary
    ct = w(run.table("contact.dat", "f"))
    im = w(run.table("impact.dat", "f"))

    fig = new_figure(show)
    gs = grid(fig, 2, 2, 1 + len(w.notes()))
    a = panel(fig, gs[0, 0], "a", "Air-bearing forces", "force (mN)")
    time_line(a, wl.t, _scaled(wl.col("fp"), MN), "positive", color="tab:blue", lw=4,
              alpha=0.45)
    time_line(a, wl.t, _scaled(wl.col("fn"), MN), "negative", color="tab:red")
    time_line(a, wl.t, _scaled(wl.col("f"), MN), "net", color="k")
    legend(a)
    b = panel(fig, gs[0, 1], "b", "Air-bearing force centre", "position / slider length L",
              sharex=a)
    time_line(b, wl.t, wl.col("xf"), "x_f / L (from the leading edge)")
    time_line(b, wl.t, wl.col("yf"), "y_f / L (from the centre line)")
    legend(b)
    c = panel(fig, gs[1, 0], "c", "Asperity contact force", "force (mN)", sharex=a)
    time_line(c, ct.t, _scaled(ct.col("f"), MN), "asperity contact force", color="tab:purple")
    d = panel(fig, gs[1, 1], "d", "Elastic impact force", "force (mN)", sharex=a)
    time_line(d, im.t, _scaled(im.col("f"), MN), "impact force", color="tab:brown")
    events = w.events()
    shade_events([a, b, c, d], events)
    w.warn_nonfinite()
    return finish(fig, "force", run.path, events, w.notes(), save, dpi, show)


def _contact_elements(ce: OutputTable) -> int:
    """Number of contact elements of cestatii.dat: t, then (status, spacing, force) each."""
    n, rest = divmod(ce.ncols - 1, 3)
    if n < 1 or rest:
        raise InputError(ce.path, None, f"has {ce.ncols} columns; expected 1 + 3 per "
                         "contact element (status, spacing, force)")
    return n


def cestat(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False):
    """Dimple and limiter contact elements (primary file for ``n1, n2``: cestatii.dat).

    a) dimple spacing (element 1: spacing1, col 3), µm; b) dimple force (force1, col 4),
    mN; c) limiter spacings (elements k = 2..: spacing<k>, cols 3k), µm; d) limiter forces
    (force<k>, cols 3k+1), mN.
    """
    run = _run(path)
    ce_all = run.table("cestatii.dat", "spacing1", "force1")
    n_el = _contact_elements(ce_all)
    w = _Window(run, ce_all, n1, n2)
    ce = w.primary

    fig = new_figure(show)
    gs = grid(fig, 2, 2, 1 + len(w.notes()))
    a = panel(fig, gs[0, 0], "a", "Dimple spacing", "spacing (µm)")
    time_line(a, ce.t, _scaled(ce.col("spacing1"), UM_PER_MM), "dimple")
    b = panel(fig, gs[0, 1], "b", "Dimple contact force", "force (mN)", sharex=a)
    time_line(b, ce.t, ce.col("force1"), "dimple")
    c = panel(fig, gs[1, 0], "c", "Limiter spacing", "spacing (µm)", sharex=a)
    d = panel(fig, gs[1, 1], "d", "Limiter contact forces", "force (mN)", sharex=a)
    for k in range(1, n_el):
        ls = "-" if k == 1 else (0, (4, 2 * k))       # symmetric limiters overlap: dash the others
        time_line(c, ce.t, _scaled(ce.col(f"spacing{k + 1}"), UM_PER_MM), f"limiter {k}", ls=ls)
        time_line(d, ce.t, ce.col(f"force{k + 1}"), f"limiter {k}", ls=ls)
    if n_el == 1:
        note(c, "no limiter elements")
        note(d, "no limiter elements")
    for ax in (a, b, c, d):
        legend(ax)
    events = w.events()
    shade_events([a, b, c, d], events)
    w.warn_nonfinite()
    return finish(fig, "cestat", run.path, events, w.notes(), save, dpi, show)


def _derivative(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """dy/dt on the (non-uniform) row times; rows with non-increasing time are dropped."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 2:
        return t, np.full_like(t, np.nan)
    keep = np.concatenate(([True], np.diff(t) > 0))
    t, y = t[keep], y[keep]
    if t.size < 2:
        return t, np.full_like(t, np.nan)
    with np.errstate(all="ignore"):
        return t, np.gradient(y, t)


def lulbehav(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False):
    """Load/unload tab and ramp behaviour (primary file for ``n1, n2``: lultab.dat).

    a) ramp height under the tab (lultab ramp_z, col 6) and tab displacement (tab_z, col 3)
    vs time, µm; b) the same vs the actuator angle (dact, col 5, mrad); c) ramp contact
    force (ramp_force, col 4), mN; d) actuator angle (dact), mrad; e) tab velocity, m/s;
    f) tab acceleration, m/s^2.

    ``docs/file-formats.md`` §7.5: the tab's own velocity and acceleration are not in any
    output file, so e) and f) differentiate the tab displacement (tab_z) numerically on the
    row times (second-order central differences); the public file's ramp-profile velocity
    and acceleration (ramp_v, ramp_a, cols 7-8, 6.4 set only) are drawn dashed for
    comparison.
    """
    run = _run(path)
    lul_all = run.table("lultab.dat", "tab_z", "ramp_force", "dact", "ramp_z")
    w = _Window(run, lul_all, n1, n2)
    lul = w.primary
    tab_um = _scaled(lul.col("tab_z"), UM_PER_MM)
    ramp_um = _scaled(lul.col("ramp_z"), UM_PER_MM)
    dact_mrad = _scaled(lul.col("dact"), MRAD)

    fig = new_figure(show)
    gs = grid(fig, 3, 2, 1 + len(w.notes()))
    a = panel(fig, gs[0, 0], "a", "Ramp profile under the tab and tab displacement",
              "height (µm, from the static tab position)")
    time_line(a, lul.t, ramp_um, "ramp under the tab", color="0.4", ls="--")
    time_line(a, lul.t, tab_um, "tab", color="tab:blue")
    legend(a)
    b = panel(fig, gs[0, 1], "b", "Ramp profile and tab displacement vs actuator angle",
              "height (µm, from the static tab position)", xlabel="actuator angle dact (mrad)")
    b.plot(dact_mrad, ramp_um, color="0.4", ls="--", lw=1.3, label="ramp under the tab")
    b.plot(dact_mrad, tab_um, color="tab:blue", lw=1.3, label="tab")
    legend(b)
    c = panel(fig, gs[1, 0], "c", "Ramp contact force", "force (mN)", sharex=a)
    time_line(c, lul.t, lul.col("ramp_force"), "ramp contact force", color="tab:purple")
    d = panel(fig, gs[1, 1], "d", "Actuator angle", "dact (mrad)", sharex=a)
    time_line(d, lul.t, dact_mrad, "actuator angle", color="tab:green")

    tv, vel = _derivative(lul.t, lul.col("tab_z"))     # mm/s
    ta, accel = _derivative(tv, vel)                    # mm/s^2
    e = panel(fig, gs[2, 0], "e", "Tab velocity", "velocity (m/s)", sharex=a)
    time_line(e, tv, _scaled(vel, 1e-3), "tab (d/dt of the displacement)", color="tab:blue")
    f = panel(fig, gs[2, 1], "f", "Tab acceleration", "acceleration (m/s²)", sharex=a)
    time_line(f, ta, _scaled(accel, 1e-3), "tab (d²/dt² of the displacement)", color="tab:blue")
    if "ramp_v" in lul and "ramp_a" in lul:
        time_line(e, lul.t, _scaled(lul.col("ramp_v"), 1e-3), "ramp profile (lultab col 7)",
                  color="0.4", ls="--")
        time_line(f, lul.t, _scaled(lul.col("ramp_a"), 1e-3), "ramp profile (lultab col 8)",
                  color="0.4", ls="--")
    legend(e)
    legend(f)
    t_end = startup_transient_end([c, e, f])
    if t_end is not None:
        mark_transient([c, e, f], t_end)
    events = w.events()
    shade_events([a, c, d, e, f], events)
    w.warn_nonfinite()
    return finish(fig, "lulbehav", run.path, events, w.notes(), save, dpi, show,
                  transient=t_end is not None)


def actmot(n1=0, n2=0, *, path=".", save=None, dpi=DPI, show=False):
    """Actuator motion (primary file for ``n1, n2``: actuator.dat).

    The manual's actmot panel list repeats lulbehav's (``docs/file-formats.md`` §7.5,
    "likely a copy error"); this figure shows the actuator motion that the outputs hold
    instead: a) actuator angle (lultab dact, col 5), mrad; b) radius (actuator ra, col 2),
    mm; c) tangential velocity vact*xact (v, col 3), m/s; d) tangential acceleration (a,
    col 4), m/s^2; e) skew and effective skew (skew, skew_eff, cols 5, 6, converted from
    the internal sign to IDEMA: negated), deg; f) disk speed (rpm, col 7), rpm.
    """
    run = _run(path)
    act_all = run.table("actuator.dat", "ra", "v", "a", "skew", "skew_eff", "rpm")
    w = _Window(run, act_all, n1, n2)
    act = w.primary
    lul = w(run.table("lultab.dat", "dact"))

    fig = new_figure(show)
    gs = grid(fig, 3, 2, 1 + len(w.notes()))
    a = panel(fig, gs[0, 0], "a", "Actuator angle", "dact (mrad)")
    time_line(a, lul.t, _scaled(lul.col("dact"), MRAD), "actuator angle", color="tab:green")
    b = panel(fig, gs[0, 1], "b", "Radial position of the slider", "radius (mm)", sharex=a)
    time_line(b, act.t, _scaled(act.col("ra"), 1e3), "radius")
    c = panel(fig, gs[1, 0], "c", "Tangential velocity of the actuator", "velocity (m/s)",
              sharex=a)
    time_line(c, act.t, act.col("v"), "vact · xact")
    d = panel(fig, gs[1, 1], "d", "Tangential acceleration of the actuator",
              "acceleration (m/s²)", sharex=a)
    time_line(d, act.t, act.col("a"), "aact · xact")
    e = panel(fig, gs[2, 0], "e", "Skew angle (IDEMA sign)", "skew (deg)", sharex=a)
    time_line(e, act.t, -act.col("skew"), "skew")
    time_line(e, act.t, -act.col("skew_eff"), "effective skew", ls="--")
    legend(e)
    f = panel(fig, gs[2, 1], "f", "Disk speed", "speed (rpm)", sharex=a)
    time_line(f, act.t, act.col("rpm"), "disk speed", color="k")
    events = w.events()
    shade_events([a, b, c, d, e, f], events)
    w.warn_nonfinite()
    return finish(fig, "actmot", run.path, events, w.notes(), save, dpi, show)
