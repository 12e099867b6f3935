"""The metrics of one run, computed from its legacy output tables.

======================  ======  =====================================================
metric                  unit    from
======================  ======  =====================================================
min_clearance           m       fhhist.dat ``clearance`` (minimum node clearance)
fh_min, fh_max          m       fhhist.dat ``fh`` (nominal fly height)
pitch_min, pitch_max    rad     fhhist.dat ``pitch``
roll_min, roll_max      rad     fhhist.dat ``roll``
max_asperity_force      N       contact.dat ``f``
max_impact_force        N       impact.dat ``f``
contact                 bool    any asperity or impact force non-zero, or the
                                minimum clearance reaching 0
dimple_max_separation   m       cestatii.dat: largest ``spacing1`` while the dimple
                                (element 1) is open; 0 when it never opens, empty
                                without contact elements
lift_off_time           s       unload runs (``luls_opt`` 2): first time the fly
                                height passes 100 nm; empty otherwise
landing_time            s       load runs (``luls_opt`` 1): first time the fly height
                                is within 20 % of its final value and stays there;
                                empty otherwise
======================  ======  =====================================================

Every metric is taken over the rows with ``t >= metrics_from`` (all rows by default).
The event times are those of :mod:`cml_dluls.simulation.loadunload`.
"""
from __future__ import annotations

import numpy as np

from ..io.results import Table
from ..simulation.loadunload import landing_time, lift_off_time

__all__ = ["METRICS", "METRIC_UNITS", "run_metrics", "empty_metrics", "first_contact"]

#: metric name -> unit, in the order of the results table
METRIC_UNITS = {
    "min_clearance": "m", "fh_min": "m", "fh_max": "m",
    "pitch_min": "rad", "pitch_max": "rad", "roll_min": "rad", "roll_max": "rad",
    "max_asperity_force": "N", "max_impact_force": "N", "contact": "bool",
    "dimple_max_separation": "m", "lift_off_time": "s", "landing_time": "s",
}
METRICS = tuple(METRIC_UNITS)


def empty_metrics() -> dict:
    return {name: None for name in METRICS}


def _rows(results, stem: str, t_from: float | None):
    if stem not in results:
        return None
    table = results[stem]
    if t_from is None or len(table) == 0:
        return table
    keep = table.t >= t_from
    return Table(table.name, table.columns, table.data[keep], table.units, table.path, table.spec)


def _ext(a, f):
    return float(f(a)) if a is not None and len(a) else None


def run_metrics(results, luls_opt: int = 0, metrics_from: float | None = None) -> dict:
    """The metrics of a run from its :class:`~cml_dluls.io.results.Results`."""
    m = empty_metrics()
    fh = _rows(results, "fhhist", metrics_from)
    clearance = None
    if fh is not None and len(fh):
        clearance = fh["clearance"]
        m["min_clearance"] = _ext(clearance, np.min)
        m["fh_min"], m["fh_max"] = _ext(fh["fh"], np.min), _ext(fh["fh"], np.max)
        m["pitch_min"], m["pitch_max"] = _ext(fh["pitch"], np.min), _ext(fh["pitch"], np.max)
        m["roll_min"], m["roll_max"] = _ext(fh["roll"], np.min), _ext(fh["roll"], np.max)
        if luls_opt == 2:
            m["lift_off_time"] = lift_off_time(fh.t, fh["fh"])
        elif luls_opt == 1:
            m["landing_time"] = landing_time(fh.t, fh["fh"], float(fh["fh"][-1]))
    forces = []
    for stem, name in (("contact", "max_asperity_force"), ("impact", "max_impact_force")):
        tab = _rows(results, stem, metrics_from)
        if tab is not None and len(tab):
            f = np.abs(tab["f"])
            m[name] = float(np.max(f))
            forces.append(bool(np.any(f != 0.0)))
    touched = clearance is not None and bool(np.any(clearance <= 0.0))
    if fh is not None:
        m["contact"] = any(forces) or touched
    ce = _rows(results, "cestatii", metrics_from)
    if ce is not None and "status1" in ce:
        if len(ce):
            open_ = ce["status1"] == 0
            sep = ce["spacing1"][open_]
            m["dimple_max_separation"] = max(0.0, float(np.max(sep))) * 1.0e-3 if sep.size else 0.0
    return m


def first_contact(t_from: float | None = None):
    """A ``stop_when`` for the time loop: ``"contact"`` at the first step at or after
    ``t_from`` (s) with an asperity or impact force or a minimum clearance <= 0 (what
    makes the ``contact`` metric true)."""
    def stop(st, stepper):
        if t_from is not None and st.t < t_from:
            return None
        f = st.forces
        if f.asperity.force != 0.0 or f.impact.force != 0.0 or stepper.last_min_clearance.value <= 0.0:
            return "contact"
        return None
    return stop
