"""Rows of the v5.1 output files from the quantities of the 6.4 rows.

``dynamics-def-v51.md`` "v5.1 output set" and ``legacy-outputs.md`` section 4
(mapping to the v5.1 outputs): a run read from ``dynamics.def`` writes
``cpressures.dat``, ``imf.dat`` and ``lultab.dat`` in the v5.1 layout and units and
adds ``attitude.dat`` (and ``shock.dat``, see :func:`.disk_coupling.shock_row`).

Decisions (the v5.1 page gives columns and units only):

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

import numpy as np

__all__ = ["cpressures_v51", "imf_v51", "lultab_v51", "attitude_row"]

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
