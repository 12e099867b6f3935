"""Load/unload specifics of the time loop: event times of a load/unload run.

The ramp and actuator physics live in :mod:`cml_dluls.structure` (``suspension.py``
docs/numerics.md §9.5-§9.7, ``actuator.py`` §7, ``ramp.py`` §9.6); the stepper
advances them with the lags of docs/numerics.md §17 item 2 (the
actuator angle, ra/skew and the bearing numbers of a step are those of the previous
time level; the ramp height of a suspension solve is taken at that lagged angle).
This module holds what only a load/unload *case* needs on top of that:

* :func:`lift_off_time`, :func:`landing_time`, :func:`ramp_events` -- the event times
  of a load/unload run (FH passing 100 nm; FH first within 20 % of steady and
  staying there; ramp status changes), computed from the written histories.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

__all__ = ["lift_off_time", "landing_time", "ramp_events"]


# ------------------------------------------------------------------ event times
def _first_sustained(t: np.ndarray, ok: np.ndarray) -> Optional[float]:
    """First time from which ``ok`` holds on every later row (None if never)."""
    if ok.size == 0 or not ok[-1]:
        return None
    bad = np.nonzero(~ok)[0]
    k = 0 if bad.size == 0 else int(bad[-1]) + 1
    return float(t[k])


def lift_off_time(t: np.ndarray, fh: np.ndarray, threshold: float = 100e-9) -> Optional[float]:
    """Unload lift-off: the first time the nominal FH (fhhist col 2, m) passes
    ``threshold`` (FH > 100 nm); None if it never does.

    The first row with FH > threshold, no interpolation between rows."""
    k = np.nonzero(np.asarray(fh) > threshold)[0]
    return None if k.size == 0 else float(np.asarray(t)[k[0]])


def landing_time(t: np.ndarray, fh: np.ndarray, steady_fh: float,
                 band: float = 0.20) -> Optional[float]:
    """Load landing: the first time the nominal FH is within ``band`` of ``steady_fh`` and
    stays there to the end of the run; None otherwise."""
    fh = np.asarray(fh, float)
    ok = np.abs(fh - steady_fh) <= band * abs(steady_fh)
    return _first_sustained(np.asarray(t, float), ok)


def ramp_events(t: np.ndarray, status: np.ndarray) -> list[tuple[float, int, int]]:
    """(time, old, new) of every lultab.dat ramp-status change (first row: none)."""
    s = np.asarray(status).astype(int)
    k = np.nonzero(np.diff(s) != 0)[0] + 1
    return [(float(t[i]), int(s[i - 1]), int(s[i])) for i in k]
