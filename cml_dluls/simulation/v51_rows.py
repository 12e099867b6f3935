"""The v5.1 output set: rows of the v5.1 files from the quantities of the 6.4 rows.

``docs/file-formats.md`` §3 ("v5.1 output set") and §7.4 (mapping to the v5.1
outputs): a run read from ``dynamics.def`` writes ``cpressures.dat``, ``imf.dat`` and
``lultab.dat`` in the v5.1 layout and units and adds ``attitude.dat`` (and
``shock.dat``, see :func:`.disk_coupling.shock_row`).  :class:`RowsV51` is that set's
row writer (the other files are :class:`~.output_rows.CommonRows`').

The row values (the v5.1 format description gives columns and units only):

* ``cpressures.dat``: col 2 = f_maxcrp (units of p0) * p0 / 101325 Pa (atm); col 3 =
  f_maximp (kPa) / 101.325 (atm);
* ``imf.dat``: force N -> mN; the pitch moment about the slider centre is the 6.4
  leading-edge moment minus fvdw * L/2 (N m -> mN mm), the roll moment is already about
  the centre line (N m -> mN mm);
* ``lultab.dat``: the 6.4 row without the two ramp-profile columns (tab and ramp heights
  relative to the gram-load tab position ztab0, as in 6.4);
* ``attitude.dat``: the six slider DOF displacements as ``slider.dat`` has them
  (relative to the gram-load static state), then the raw velocities and accelerations
  of the same DOFs; rows at t = 0, every coarse step and every fine sub-step.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .disk_coupling import ZERO_READING, shock_row
from .output_rows import RowSet, lultab_row
from .state import FineMaxima, MinClearance, RunState

__all__ = ["RowsV51", "cpressures_v51", "imf_v51", "lultab_v51", "attitude_row"]

ATM = 101325.0


def cpressures_v51(t, p_contact_p0, p_impact_kpa, p0):
    return (t, p_contact_p0 * p0 / ATM, p_impact_kpa * 1.0e3 / ATM)


def imf_v51(t, fvdw, yfvdw, xfvdw, xl):
    return (t, fvdw * 1.0e3, (yfvdw - fvdw * 0.5 * xl) * 1.0e6, xfvdw * 1.0e6)


def lultab_v51(row64):
    """(t, status, tab, ramp force, dact, ramp height) of the 6.4 lultab row."""
    return tuple(row64[:6])


def attitude_row(t, susp_model, ss) -> tuple:
    """19 columns: t, slider displacements (mm, rad), velocities, accelerations."""
    d = susp_model.params.dofs
    idx = [d.ux, d.uy, d.uz, d.rotx, d.roty, d.rotz]
    disp = susp_model.slider_displacements(ss)
    return (t, *np.asarray(disp, float), *np.asarray(ss.v, float)[idx],
            *np.asarray(ss.a, float)[idx])


class RowsV51(RowSet):
    """cpressures.dat, imf.dat, lultab.dat in the v5.1 layout, attitude.dat and shock.dat."""

    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        m, o, f, t = self.m, self.out, st.forces, st.t
        o["cpressures"].write(*cpressures_v51(t, f.asperity.max_pressure, f.impact.max_pressure,
                                              m.conditions.p0))
        if st.step == 0:
            o["attitude"].write(*attitude_row(t, m.susp, st.susp))
        o["imf"].write(*imf_v51(t, f.imf.force, f.imf.pitch_moment, f.imf.roll_moment, m.xl))

    def group_b(self, st: RunState, events) -> None:
        o = self.out
        o["lultab"].write(*lultab_v51(lultab_row(self.m, st)))
        o["attitude"].write(*attitude_row(st.t, self.m.susp, st.susp))

    def disk_atd(self, st: RunState) -> None:
        # shock.dat is opened with luls_opt = 0 only (docs/file-formats.md §7.4)
        if "shock" in self.out:
            d = st.disk if st.disk is not None else ZERO_READING
            self.out["shock"].write(*shock_row(st.t, st.acc_val, d, self.m.profile))
