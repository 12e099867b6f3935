"""Rotary actuator kinematics and the spindle speed history.

Units: SI as in the deck (m, rad, rad/s, rad/s^2, s).  The suspension inertia
loads use ``vact`` and ``aact`` with the suspension coordinates in mm (see
:mod:`cml_dluls.structure.suspension`).

Sections of ``docs/numerics.md``: 7.1 (actuator geometry, actuator-induced
slider velocity, effective skew), 7.2 (``adv_actuator``: actuator angle,
velocity, acceleration from the piecewise-linear acceleration profile ``nap``,
disk speed from the piecewise-linear table ``nsp``), 3 (IDEMA skew sign);
switch ``actuator_lags`` (``nap`` <= 1 freezes the actuator; the induced velocity
uses the reference skew); the ``nap``/``nsp`` tables: ``docs/file-formats.md``
§2.9/§2.10.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from ..errors import InputError, NumericalError
from ..profiles import NumericsProfile

__all__ = ["ActuatorParams", "ActuatorState", "initial_actuator_state", "advance_actuator",
           "actuator_kinematics_at",
           "spindle_speed", "actuator_geometry", "actuator_induced_velocity",
           "disk_relative_velocity", "effective_skew", "actuator_log_row", "TWOPI"]

#: 2*pi as the legacy computes it (8*atan(1) in double, section 14).
TWOPI = 8.0 * math.atan(1.0)


@dataclass(frozen=True)
class ActuatorParams:
    """Actuator / spindle inputs (deck lines 7, 8, 12 and the nap/nsp menus).

    ``skew_idema_deg`` is the deck's IDEMA skew; the internal skew is
    ``ske = -skew`` in rad (section 3).  ``accel_table`` is ``(nap, 2)``:
    (t s, angular acceleration rad/s^2); ``speed_table`` is ``(nsp, 2)``:
    (t s, rpm) as in the deck (converted to rad/s here).
    """

    iact: int
    xact: float             # m, pivot -> slider
    dact0: float            # rad, initial actuator angle
    vact0: float            # rad/s, initial angular velocity
    skew_idema_deg: float   # deg, IDEMA sign
    ra0: float              # m, reference radius (ra_init)
    ra_inner: float = 0.0   # m, ra_if
    ra_outer: float = math.inf  # m, ra_of
    rpm: float = 0.0
    accel_table: np.ndarray = None  # (nap, 2)
    speed_table: np.ndarray = None  # (nsp, 2) in rpm

    def __post_init__(self):
        acc = np.zeros((0, 2)) if self.accel_table is None else np.asarray(self.accel_table, float)
        spd = np.zeros((0, 2)) if self.speed_table is None else np.asarray(self.speed_table, float)
        acc = acc.reshape(-1, 2)
        spd = spd.reshape(-1, 2)
        object.__setattr__(self, "accel_table", acc)
        object.__setattr__(self, "speed_table", spd)
        if spd.shape[0]:
            # legacy STOPs (initws): the table must start at t = 0 with the deck rpm
            if spd[0, 0] != 0.0:
                raise InputError("dynluls.def", None,
                                 f"slider start/stop table must start at t = 0 (got {spd[0, 0]:.9g} s)",
                                 field="nsp")
            if spd[0, 1] != self.rpm:
                raise InputError("dynluls.def", None,
                                 f"rpm {self.rpm:.9g} does not match the initial start/stop speed "
                                 f"{spd[0, 1]:.9g}", field="rpm")
        if acc.shape[0] >= 2 and np.any(np.diff(acc[:, 0]) < 0.0):
            raise InputError("dynluls.def", None,
                             "actuator acceleration profile times must not decrease", field="nap")

    @property
    def ske_init(self) -> float:
        """Internal reference skew (rad): ``twopi * (-skeID) / 360``."""
        return TWOPI * (-self.skew_idema_deg) / 360.0

    @property
    def nap(self) -> int:
        return int(self.accel_table.shape[0])

    @property
    def nsp(self) -> int:
        return int(self.speed_table.shape[0])

    @property
    def omega_table(self) -> np.ndarray:
        """Speed table with rpm converted to rad/s (``twopi*rpm/60``)."""
        out = self.speed_table.copy()
        out[:, 1] = TWOPI * out[:, 1] / 60.0
        return out

    def initial_omega(self) -> float:
        """Disk angular speed at t = 0 (rad/s) as used for the flow (omega).

        rpm = 0 with no table gives omega = 0 (the 5400 rpm default only enters
        the squeeze number); rpm = 0 with a table gives the table's maximum
        (initws) -- but ``dynamic_solver`` then sets omega = 0 when rpm = 0
        (section 12.1 item 2), which the time loop applies.
        """
        if self.rpm == 0.0 and self.nsp:
            return TWOPI * float(np.max(self.speed_table[:, 1])) / 60.0
        if self.rpm == 0.0:
            return TWOPI * 5400.0 / 60.0
        return TWOPI * self.rpm / 60.0


@dataclass(frozen=True)
class ActuatorState:
    """Actuator and spindle state at one time level (``adv_actuator`` globals)."""

    t: float
    dact: float
    vact: float
    aact: float
    dst: float      # segment start angle
    vst: float      # segment start velocity
    omega: float    # disk speed, rad/s
    ra: float       # slider radius, m
    ske: float      # internal skew, rad
    skeeft: float   # effective skew, rad


def initial_actuator_state(p: ActuatorParams, profile: NumericsProfile,
                           omega0: float | None = None) -> ActuatorState:
    """State before the loop (section 12.1 item 2: dst = dact, vst = vact, aact = 0),
    with the geometry of ``calc_bearing_number`` for the initial dact (skeeft
    stays 0 for iact = 0, as in the legacy)."""
    omega = p.initial_omega() if omega0 is None else omega0
    ra, ske = actuator_geometry(p, p.dact0)
    uax, uay = actuator_induced_velocity(p, p.vact0, ske, profile)
    st = ActuatorState(t=0.0, dact=p.dact0, vact=p.vact0, aact=0.0, dst=p.dact0, vst=p.vact0,
                       omega=omega, ra=ra, ske=ske, skeeft=0.0)
    return replace(st, skeeft=effective_skew(omega, ra, ske, uax, uay) if p.iact == 1 else 0.0)


def spindle_speed(p: ActuatorParams, t: float, omega_prev: float) -> float:
    """Disk speed at time t (section 7.2): piecewise-linear in the (t, rad/s)
    table, constant outside; unchanged (``omega_prev``) when nsp = 0."""
    if p.nsp == 0:
        return omega_prev
    tab = p.omega_table
    if t <= tab[0, 0]:
        return float(tab[0, 1])
    if t >= tab[-1, 0]:
        return float(tab[-1, 1])
    # first i with t_i < t <= t_{i+1}
    i = int(np.searchsorted(tab[:, 0], t, side="left")) - 1
    u1, u2 = tab[i, 0], tab[i + 1, 0]
    h1, h2 = tab[i, 1], tab[i + 1, 1]
    xmi = (h2 - h1) / (u2 - u1)
    return float(xmi * (t - u1) + h1)


def advance_actuator(p: ActuatorParams, s: ActuatorState, t: float, dt: float) -> ActuatorState:
    """``adv_actuator`` at the new time t (section 7.2); dt is the current step.

    Returns the new state with dact, vact, aact (and the segment-start values
    dst, vst advanced when the next step leaves the segment) and omega.  The
    geometry (ra, ske, skeeft) is NOT updated here: the legacy updates it in
    ``calc_bearing_number`` only when omega != 0 and (nap != 0 or nsp != 0);
    the time loop calls :func:`actuator_geometry` then.
    """
    omega = spindle_speed(p, t, s.omega)
    if p.nap <= 1:
        # nap = 0 or 1 freezes dact, vact, aact at their values (as the legacy does)
        return replace(s, t=t, omega=omega)
    hac = p.accel_table
    dst, vst = s.dst, s.vst
    if t <= hac[0, 0]:
        dact = vst * t + dst
        if abs(hac[0, 0] - t) <= dt / 2.0:
            dst = dact
        return replace(s, t=t, omega=omega, aact=0.0, vact=vst, dact=dact, dst=dst)
    if t > hac[-1, 0]:
        dact = vst * (t - hac[-1, 0]) + dst
        return replace(s, t=t, omega=omega, aact=0.0, vact=vst, dact=dact)
    for i in range(p.nap - 1):
        u1, u2 = hac[i, 0], hac[i + 1, 0]
        if not (t > u1 and t <= u2):
            continue
        if abs(u1 - u2) <= 1.0e-10:
            continue
        h1, h2 = hac[i, 1], hac[i + 1, 1]
        xmi = (h2 - h1) / (u2 - u1)
        ui = t - u1
        aact = xmi * ui + h1
        vact = (ui * xmi / 2.0 + h1) * ui + vst
        dact = ((ui * xmi / 6.0 + h1 / 2.0) * ui + vst) * ui + dst
        if t + dt > u2:
            ui = u2 - u1
            dst = ((ui * xmi / 6.0 + h1 / 2.0) * ui + vst) * ui + dst
            vst = (ui * xmi / 2.0 + h1) * ui + vst
        return replace(s, t=t, omega=omega, aact=aact, vact=vact, dact=dact, dst=dst, vst=vst)
    # t inside the profile range but only in zero-length segments: nothing changes
    return replace(s, t=t, omega=omega)


def actuator_kinematics_at(p: ActuatorParams, s: ActuatorState, t: float,
                           dt: float) -> Optional[tuple[float, float, float]]:
    """(dact, vact, aact) at time ``t`` from the state ``s`` of time ``s.t``, or None when
    ``t`` is ``s.t`` (to round-off).  Forward: :func:`advance_actuator` (``dt`` the current
    step); backward (a time less than a step before ``s.t``): along the state's velocity and
    acceleration, dact − vact τ + aact τ²/2, vact − aact τ (exact for a constant angular
    acceleration, the profile segments' jerk is left out)."""
    tol = 1e-12 * max(abs(s.t), dt)
    if t > s.t + tol:
        ev = advance_actuator(p, s, t, dt)
        return ev.dact, ev.vact, ev.aact
    if t < s.t - tol:
        tau = s.t - t
        a = s.aact
        return s.dact - s.vact * tau + 0.5 * a * tau * tau, s.vact - a * tau, a
    return None


def actuator_geometry(p: ActuatorParams, dact: float) -> tuple[float, float]:
    """Slider radius ra (m) and internal skew ske (rad) for actuator angle dact.

    iact = 1 (section 7.1): dex = xact sin(dact + ske0), dey = xact (cos ske0 -
    cos(dact + ske0)), r_ref = ra0 + xact sin ske0, ske = atan(dey/(r_ref - dex))
    + dact + ske0, ra = sqrt(dey^2 + (r_ref - dex)^2).  A radius outside
    [ra_if, ra_of] stops the legacy program: :class:`NumericalError` here.
    iact = 0: ra = ra0, ske = ske0.
    """
    ske0 = p.ske_init
    if p.iact != 1:
        return p.ra0, ske0
    dex = p.xact * math.sin(dact + ske0)
    dey = p.xact * (math.cos(ske0) - math.cos(dact + ske0))
    raref = p.ra0 + p.xact * math.sin(ske0)
    ske = math.atan(dey / (raref - dex)) + dact + ske0
    ra = math.sqrt(dey * dey + (raref - dex) * (raref - dex))
    if ra < p.ra_inner:
        raise NumericalError(f"radial location {ra:.9g} m < inner flyable radius {p.ra_inner:.9g} m")
    if ra > p.ra_outer:
        raise NumericalError(f"radial location {ra:.9g} m > outer flyable radius {p.ra_outer:.9g} m")
    return ra, ske


def actuator_induced_velocity(p: ActuatorParams, vact: float, ske: float,
                              profile: NumericsProfile) -> tuple[float, float]:
    """In-plane slider velocity (m/s) due to the actuator rotation (section 7.1).

    u_ax = vact xact sin(s), u_ay = vact xact cos(s) with s the **reference**
    skew ``ske_init`` in the legacy (``profile.actuator_lags``) and
    the current skew ``ske`` in the corrected profile.  Zero for iact != 1.
    """
    if p.iact != 1:
        return 0.0, 0.0
    s = p.ske_init if profile.actuator_lags else ske
    return vact * p.xact * math.sin(s), vact * p.xact * math.cos(s)


def disk_relative_velocity(x_s, y_c, omega: float, ra: float, ske: float,
                           uax: float = 0.0, uay: float = 0.0):
    """Disk-relative surface velocity (m/s) at slider points (section 7.1).

    ``x_s = (xg - x) L`` and ``y_c = (yl/2 - y) L`` (m, broadcastable arrays);
    u_x = omega (ra cos ske - y_c) - u_ax, u_y = omega (ra sin ske + x_s) + u_ay.
    """
    csk, ssk = math.cos(ske), math.sin(ske)
    ux = omega * (ra * csk - np.asarray(y_c)) - uax
    uy = omega * (ra * ssk + np.asarray(x_s)) + uay
    return ux, uy


def effective_skew(omega: float, ra: float, ske: float, uax: float, uay: float) -> float:
    """``skeeft = atan2(omega ra sin ske + u_ay, omega ra cos ske - u_ax)`` (rad)."""
    return math.atan2(omega * ra * math.sin(ske) + uay, omega * ra * math.cos(ske) - uax)


def actuator_log_row(p: ActuatorParams, s: ActuatorState) -> tuple[float, ...]:
    """Values of one ``actuator.dat`` row: t, ra, vact*xact, aact*xact,
    ske (deg, internal sign), skeeft (deg), omega (rpm)."""
    return (s.t, s.ra, s.vact * p.xact, s.aact * p.xact, s.ske * 360.0 / TWOPI,
            s.skeeft * 360.0 / TWOPI, s.omega * 60.0 / TWOPI)
