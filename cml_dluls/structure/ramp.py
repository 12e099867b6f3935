"""Lift-tab ramp profile and the disk-ramp clearance limiter.

Units (legacy mechanical system, ``docs/numerics.md`` §2.4): the ramp
table holds the actuator position ``theta = -dact`` in rad and the ramp surface
height in **mm** relative to the tab's static position ``ztab0`` (the tab z
displacement under the gram load, section 9.2).  The disk-ramp limiter works
in SI metres (disk model, section 11).

Sections of ``docs/numerics.md``: 9.6 (ramp profile), 9.7 (tab-ramp
impact/release, applied in :mod:`cml_dluls.structure.suspension`), 11 (disk-ramp
contact) and 16 item 12 (segment search without upper bound);
``docs/file-formats.md`` §2.17 (``nrp`` rows ``f_rloc1 f_rloc2``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["RampProfile", "ramp_height", "ramp_target_step", "tab_ramp_clearance",
           "DiskRampLimiter", "TAB_CONTACT_TOL_MM"]

#: the tab meets the ramp when ``u_tab - u_ramp <= -1e-6 mm`` (section 9.7).
TAB_CONTACT_TOL_MM = 1.0e-6


@dataclass(frozen=True)
class RampProfile:
    """Ramp height table ``z(theta)``, theta = -dact (rad), z (mm above ztab0).

    Build it with :meth:`from_table`, which validates the input.
    """

    theta: np.ndarray
    z: np.ndarray

    @classmethod
    def from_table(cls, theta, z, *, file="dynluls.def", line=None) -> "RampProfile":
        """Validate and build the profile from the deck's ``nrp`` rows.

        Raises :class:`InputError` (naming ``file``/``line``) for fewer than two
        points, non-finite values or angles that are not strictly increasing.
        The legacy program accepts those silently (a repeated angle divides by
        zero, a decreasing table makes its segment search read past the table).
        """
        th = np.asarray(theta, dtype=float).ravel()
        zz = np.asarray(z, dtype=float).ravel()
        if th.size != zz.size:
            raise InputError(file, line, f"ramp table has {th.size} angles but {zz.size} heights",
                             field="f_rloc")
        if th.size < 2:
            raise InputError(file, line, f"ramp table needs at least 2 points (nrp = {th.size})",
                             field="nrp")
        if not (np.all(np.isfinite(th)) and np.all(np.isfinite(zz))):
            raise InputError(file, line, "ramp table has non-finite values", field="f_rloc")
        bad = np.nonzero(np.diff(th) <= 0.0)[0]
        if bad.size:
            k = int(bad[0])
            raise InputError(
                file, None if line is None else line + k + 1,
                f"ramp angles (-dact) must increase strictly: row {k + 2} "
                f"({th[k + 1]:.9g} rad) does not exceed row {k + 1} ({th[k]:.9g} rad)",
                field="f_rloc1")
        th.setflags(write=False)
        zz.setflags(write=False)
        return cls(th, zz)

    @property
    def npoints(self) -> int:
        return int(self.theta.size)

    def segment(self, dact: float) -> int:
        """0-based segment index k of section 9.6 for actuator angle ``dact``.

        Search: k = 0, increase while ``-dact > theta[k+1]``.  The legacy search
        has no upper bound (it reads past the table, docs/numerics.md §16 item 12); here it stops
        at the last point, i.e. ``k = nrp - 1`` means "beyond the table".
        Below the first point k = 0 (the first segment is extrapolated, as the
        legacy code does).
        """
        x = -dact
        k = int(np.searchsorted(self.theta, x, side="left")) - 1
        # searchsorted(left) - 1 gives the largest k with theta[k] < x; the
        # legacy loop gives the smallest k with x <= theta[k+1], i.e. the same
        # k for a strictly increasing table.
        return min(max(k, 0), self.npoints - 1)

    def on_table(self, dact: float) -> bool:
        """True when the tab position lies before the last table point (k < nrp)."""
        return self.segment(dact) < self.npoints - 1

    def check_initial_on_ramp(self, dact0: float, *, file="dynluls.def", line=None) -> None:
        """Load runs: the tab must start on the table (legacy STOP "Tab is off
        the ramp initially for loading process", section 9.3) -> InputError."""
        if not self.on_table(dact0):
            raise InputError(
                file, line,
                f"tab is off the ramp at t = 0: -dact = {-dact0:.9g} rad is not below the last "
                f"ramp point {self.theta[-1]:.9g} rad (load run, luls_opt = 1)",
                field="dact")


def ramp_height(ramp: RampProfile, dact: float, ztab0: float, held: float) -> float:
    """Ramp surface height (mm, suspension frame) under the tab at ``dact``.

    Section 9.6: on segment k < nrp the linear interpolation
    ``ztab0 + (z_k (theta_{k+1} + dact) + z_{k+1} (-dact - theta_k)) / (theta_{k+1} - theta_k)``
    (the legacy's exact operation order); beyond the table the previous value
    ``held`` is kept.
    """
    k = ramp.segment(dact)
    if k >= ramp.npoints - 1:
        return float(held)
    t0, t1 = ramp.theta[k], ramp.theta[k + 1]
    z0, z1 = ramp.z[k], ramp.z[k + 1]
    return float(ztab0 + (z0 * (t1 + dact) + z1 * (-dact - t0)) / (t1 - t0))


def ramp_target_step(ramp: RampProfile, dact: float, ztab0: float, u_prev: float, v_prev: float,
                     dt: float, dt_prev: float | None = None) -> tuple[float, float, float]:
    """Ramp target of one suspension solve (section 9.5 step 2).

    u_r = ramp height at ``dact`` (held at ``u_prev`` beyond the table),
    v_r = (u_r - u_prev)/dt (backward difference of the committed previous value
    ``f_ulul``), a_r = (v_r - v_prev)/dt with ``dt_prev`` None (the legacy backward
    difference, docs/numerics.md, switch `ramp_backward_difference`), else the divided
    difference (v_r - v_prev)/((dt + dt_prev)/2) over the step ``dt_prev`` of the committed
    ``v_prev``: exact for a target that is quadratic in time whatever the two steps, and the
    same number as the backward difference when they are equal.
    """
    u = ramp_height(ramp, dact, ztab0, held=u_prev)
    v = (u - u_prev) / dt
    if dt_prev is None:
        a = (v - v_prev) / dt
    else:
        a = (v - v_prev) / (0.5 * (dt + dt_prev))
    return u, v, a


def tab_ramp_clearance(u_tab: float, u_ramp: float) -> float:
    """Tab-to-ramp clearance (mm): ``u_tab - u_ramp``; contact when <= -1e-6 mm."""
    return float(u_tab - u_ramp)


@dataclass(frozen=True)
class DiskRampLimiter:
    """Disk-ramp contact limiter of the FE disk model (section 11).

    ``ramp_opt`` 0 off, 1 top ramp only, 2 top and bottom; ``clearance`` in m.
    """

    ramp_opt: int
    clearance: float

    def __post_init__(self):
        if self.ramp_opt not in (0, 1, 2):
            raise InputError("dynluls.def", None, f"ramp_opt must be 0, 1 or 2, got {self.ramp_opt}",
                             field="ramp_opt")
        if not np.isfinite(self.clearance) or self.clearance < 0.0:
            raise InputError("dynluls.def", None,
                             f"ramp clearance must be >= 0, got {self.clearance}", field="ramp_clrnc")

    def target(self, w_under_ramp: float) -> float | None:
        """Constraint value for the disk displacement under the ramp, or None.

        If |w| exceeds the clearance: w > 0 -> +clearance (top ramp, any
        ramp_opt != 0); w < 0 -> -clearance only with ramp_opt = 2.
        """
        if self.ramp_opt == 0 or not abs(w_under_ramp) > self.clearance:
            return None
        if w_under_ramp > 0.0:
            return self.clearance
        if self.ramp_opt == 2:
            return -self.clearance
        return None
