"""Rows of the legacy output files from the run state, one writer per output set.

Section numbers (§7.x) are those of ``docs/file-formats.md`` (the output files).
The time stepper calls a sink at the points where the legacy program writes
(``group_a``, ``group_b``, ``actuator``, ``disk_atd``, ``disktop_snapshot``;
write-schedule groups A-D of §7.0).  The controller's
:class:`~.controller.OutputWriter` passes each call to the row writers of the
run's output sets:

* :class:`CommonRows` -- the files every run writes in the same layout (the 6.4
  set of §7.1 without cpressures, imf and lultab), the pressure snapshots
  press1-4.dat and the disktop1-3.dat snapshots (§7.2);
* :class:`Rows64` -- cpressures.dat, imf.dat and lultab.dat in the 6.4 layout;
* :class:`~.v51_rows.RowsV51` -- the v5.1 set (``docs/file-formats.md`` §3):
  the same three files in the v5.1 layout, attitude.dat and shock.dat.

A run read from ``dynluls.def`` writes ``CommonRows`` + ``Rows64``, one read
from ``dynamics.def`` ``CommonRows`` + ``RowsV51`` (the files
:func:`cml_dluls.io.outputs.files_for_options` opens).
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from ..io.outputs import OutputSet, write_disktop
from ..structure.actuator import actuator_log_row
from .disk_coupling import ZERO_READING
from .setup import Model
from .state import FineMaxima, MinClearance, RunState

__all__ = ["RowSet", "CommonRows", "Rows64", "disktop_rows", "lultab_row"]


class RowSet:
    """One output set's row writer: the stepper's write points, each a no-op by default."""

    def __init__(self, model: Model, out: OutputSet):
        self.m = model
        self.out = out

    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        """Group A (hpoint, hfloor, fhhist, wload, cpressures, contact, impact, imf, electro)."""

    def group_b(self, st: RunState, events) -> None:
        """Group B (slider, cestatii, lultab, beam: ``advance_susp``)."""

    def actuator(self, act) -> None:
        """Group C (actuator: ``adv_actuator``)."""

    def disk_atd(self, st: RunState) -> None:
        """Group D (disk_atd, w_disk; v5.1 shock.dat)."""

    def disktop_snapshot(self, t: float, dt: float, hfloor) -> None:
        """disktop1..3.dat after a converged (sub-)step."""


def disktop_rows(model: Model, hfloor) -> np.ndarray:
    """−h_m·hfloor on the user nodes (nx rows i x ny values j; igp1 index maps)."""
    g = model.grid
    return -model.hm * np.asarray(hfloor)[np.ix_(g.ixtr, g.jytr)]


def lultab_row(model: Model, st: RunState) -> tuple:
    """The 6.4 lultab.dat row (§7.1.12): t, ramp status, tab and ramp heights from ztab0,
    ramp force, actuator angle, ramp-profile velocity and acceleration."""
    s, ss = model.susp, st.susp
    return (st.t, 1 if ss.ramp_on else 0, s.tab_displacement(ss), s.ramp_force(ss),
            st.act.dact, ss.ramp_u - s.static.ztab0, ss.ramp_v, ss.ramp_a)


class CommonRows(RowSet):
    """The files both dialects write in the same layout (§7.1), press1-4 and disktop1-3."""

    def __init__(self, model: Model, out: OutputSet):
        super().__init__(model, out)
        self._press_pending = set()
        if model.output.pressure_snapshots:
            self._press_pending = {1, 2, 3, 4}
        self.toutp = list(model.output.pressure_times)
        self.last_min = (0, 0)
        self.out_dir = Path(out.directory) if hasattr(out, "directory") else None
        # the four points of interest (x, y, recess) as floats, for hpoint.dat
        self._poi = tuple(zip(np.asarray(model.poi_x[:4], float).tolist(),
                              np.asarray(model.poi_y[:4], float).tolist(),
                              np.asarray(model.thh[:4], float).tolist()))

    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        m, o = self.m, self.out
        hm, xl, yl, xg = m.hm, m.xl, m.yl, m.xg
        a = st.attitude
        hmin = a.zc + a.hx0 * (1.0 - xg)
        hp = -a.hx0 * hm / xl
        hyy = a.hy * hm / xl
        t = st.t
        if fine is None and self._press_pending:
            for k in sorted(self._press_pending):
                if t >= self.toutp[k - 1]:
                    o.write_pressure_snapshot(k, (st.p - 1.0).T)
                    self._press_pending.discard(k)
        flht = [hmin * hm + hp * (1.0 - px) * xl - (a.hy * hm / xl) * (0.5 * yl - py) * xl + hm * th
                for px, py, th in self._poi]
        o["hpoint"].write(t, *flht)
        topo = m.topography
        if topo is None:
            o["hfloor"].write(t, -hm * 0.0, -hm * 0.0, -hm * 0.0, -hm * 0.0)
        else:
            # disk elevation under the POI at the new time level (dfx already advanced)
            b = m.bearing.numbers
            hloc = topo.point_floor(m.poi_x, m.poi_y, t, st.dfx, b.ra / xl, b.ske)
            o["hfloor"].write(t, *(-hm * hloc))
        if mc.value < 1.0e30:
            self.last_min = (mc.i, mc.j)
        i, j = self.last_min
        o["fhhist"].write(t, hmin * hm, hp, -hyy, a.zc * hm, mc.value * hm, m.grid.x[i] * xl,
                          m.grid.y[j] * xl)
        f = st.forces
        ab = f.abs
        fn = ab.fn
        if m.profile.electrostatic_in_negative_force:
            fn = fn + f.elec.force          # docs/numerics.md, switch `electrostatic_in_negative_force`
        o["wload"].write(t, ab.f, ab.xf, ab.yf, ab.fp * 9.81, ab.xp, ab.yp, fn * 9.81, ab.xn, ab.yn)
        if fine is None:
            asp = f.asperity
            o["contact"].write(t, asp.force, asp.pitch_moment, asp.roll_moment, asp.area_ratio)
            o["impact"].write(t, 0.0, 0.0, 0.0, 0.0)
        else:
            o["contact"].write(t, *fine.contact)
            o["impact"].write(t, *fine.impact)
        o["electro"].write(t, f.elec.force, f.elec.pitch_moment, f.elec.roll_moment)

    def disktop_snapshot(self, t: float, dt: float, hfloor) -> None:
        """disktop1..3.dat at the old time level t of a converged (sub-)step of size dt:
        the first k with t >= tout_k and t − tout_k < dt (``roughness.f: disktop``)."""
        if self.out_dir is None:
            return
        tout = self.m.topography.tout
        if not any(abs(t - tk) < dt for tk in tout):
            return
        for k, tk in enumerate(tout, start=1):
            if t >= tk and (t - tk) < dt:
                write_disktop(self.out_dir / f"disktop{k}.dat", disktop_rows(self.m, hfloor),
                              snapshot=True)
                return

    def group_b(self, st: RunState, events) -> None:
        m, o = self.m, self.out
        s, tr = m.susp, st.trial
        ss = st.susp
        o["slider"].write(st.t, tr.fldz, *s.slider_displacements(ss))
        gaps = s.contact_gaps(ss).tolist()
        forces = s.contact_forces(ss).tolist()
        vals = [st.t]
        for k in range(s.nc):
            vals += [1 if ss.closed[k] else 0, gaps[k], forces[k]]
        o["cestatii"].write(*vals)
        o["beam"].write(st.t, *s.beam_displacements(ss))

    def actuator(self, act) -> None:
        self.out["actuator"].write(*actuator_log_row(self.m.actuator, act))

    def disk_atd(self, st: RunState) -> None:
        # no disk model: zeros except the acceleration (§7.1.15)
        d = st.disk if st.disk is not None else ZERO_READING
        if "disk_atd" in self.out:
            self.out["disk_atd"].write(st.t, -st.acc_val, d.w, d.slope_x, d.slope_y, d.ramp)
        if "w_disk" in self.out and self.m.disk is not None:
            # §7.1.16: t, then every disk DOF (4 per node, SI)
            self.out["w_disk"].write(st.t, *self.m.disk.plate.w)
        dk = self.m.disk
        if "disk_intf" in self.out and dk is not None and dk.is_supported \
                and st.t > 0.0 and st.disk is dk.cur:
            # §7.1.17, coarse steps only (a fine sub-step carries an interpolated reading):
            # t, hub x, y, z of each interface row; t, the bearing DOFs
            plate = dk.plate
            self.out["disk_intf"].write(st.t, *plate.interface_displacements().ravel())
            self.out["w_FDB"].write(st.t, *plate.bearing_displacements())


class Rows64(RowSet):
    """cpressures.dat, imf.dat and lultab.dat in the 6.4 layout (§7.1.3, 7.1.6, 7.1.12)."""

    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        f, o = st.forces, self.out
        o["cpressures"].write(st.t, f.asperity.max_pressure, f.impact.max_pressure)
        o["imf"].write(st.t, f.imf.force, f.imf.pitch_moment, f.imf.roll_moment)

    def group_b(self, st: RunState, events) -> None:
        self.out["lultab"].write(*lultab_row(self.m, st))
