"""Shock pulses and the body forces they put on the suspension and the disk.

Units: the shock acceleration ``acc_val`` is in m/s^2 (SI); the suspension
inertia accelerations returned by :func:`suspension_shock_components` and
:func:`suspension_body_accelerations` are in **mm/s^2** (legacy mechanical
system, ``docs/numerics.md`` §2.4), to be multiplied by the mass
matrix (kg) to give mN.

Sections of ``docs/numerics.md``: 10 (``compute_shock``, pulse types
``shk_mod`` 1..5, direction vector, the drive-frame angle ``sldr_hdd_ang``,
loads by DOF type), 14 (single-precision 9.81 and pi); switches
``pivot_angle_zero_without_disk`` (the pivot angle is set to 0 when the
disk-centre distance is 0), ``user_shock_defects``, ``decaying_sine_absolute_time``,
``disk_model_defects``.

Sign convention (as coded): ``acc_amp = -G`` (deck value negated),
``acc_val = 9.81 acc_amp pulse(t)``; the suspension z DOFs get the
acceleration ``a_z = -A d3`` with ``A = -acc_val 1e3``, i.e.
``a_z = -9.81 G 1e3 d3 pulse`` mm/s^2: a positive-G +z shock pushes the
suspension towards the disk (-z): "+z presses the slider towards the disk".
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..profiles import NumericsProfile
from ..units import shock_amplitude_internal

__all__ = ["ShockParams", "G_SINGLE", "PI_SINGLE", "gravity", "pi_value", "pulse_shape",
           "shock_acceleration", "normalised_direction", "drive_triangle", "DriveTriangle",
           "actuator_centre_distance", "slider_drive_angle", "suspension_shock_components",
           "suspension_body_accelerations", "disk_shock_body_force", "user_shock_value"]

#: 9.81 and pi written as single-precision literals in the Fortran (section 14).
G_SINGLE = float(np.float32(9.81))          # 9.81000041961670
PI_SINGLE = float(np.float32(3.14159265358979))  # 3.14159274101257


def gravity(profile: NumericsProfile) -> float:
    return G_SINGLE if profile.single_precision_literals else 9.81


def pi_value(profile: NumericsProfile) -> float:
    return PI_SINGLE if profile.single_precision_literals else math.pi


@dataclass(frozen=True)
class ShockParams:
    """The deck's shock line ``shk_mod sx sy sz T_st T_sh acc_amp T_cnst``.

    ``amplitude_g`` is the deck value in G (sign as in the deck; the code's
    ``acc_amp`` is its negative).  ``user_table`` ``(k, 2)``: (t s, value) of
    ``shock_data.dat`` for shk_mod = 5.
    """

    shk_mod: int
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
    t_start: float = 0.0
    t_shock: float = 0.0
    amplitude_g: float = 0.0
    t_const: float = 1.0
    user_table: np.ndarray | None = None

    @property
    def acc_amp(self) -> float:
        return shock_amplitude_internal(self.amplitude_g)

    def validate(self, profile: NumericsProfile, *, file="dynluls.def", line=None) -> None:
        """Input checks (both profiles; the legacy program accepts these and
        produces NaN or garbage): zero direction with a shock on, pulse duration <= 0,
        decay time <= 0, a user shock without a table."""
        if self.shk_mod in (1, 2, 3, 4, 5) and not np.any(np.asarray(self.direction, float) != 0):
            raise InputError(file, line, "shock direction (0, 0, 0) with a shock defined", field="shk_dir")
        if self.shk_mod in (1, 2, 3, 4) and not self.t_shock > 0.0:
            raise InputError(file, line, f"shock duration T_sh must be > 0, got {self.t_shock}",
                             field="T_sh")
        if self.shk_mod == 4 and not self.t_const > 0.0:
            raise InputError(file, line, f"decay time T_cnst must be > 0, got {self.t_const}",
                             field="T_cnst")
        if self.shk_mod == 5 and (self.user_table is None or len(self.user_table) < 1):
            raise InputError("shock_data.dat", None, "user shock (shk_mod = 5) needs shock_data.dat",
                             field="shock_data")


def pulse_shape(shk_mod: int, t: float, t_start: float, t_shock: float, t_const: float,
                profile: NumericsProfile) -> float:
    """Dimensionless pulse(t) of shk_mod 1..4 (section 10); 0 for other modes.

    1 half-sine sin((t - T_st) pi / T_sh) for T_st < t < T_st + T_sh;
    2 square 1 on the same open interval; 3 sine for t > T_st (period 2 T_sh);
    4 decaying sine exp(-t/T_cnst) sin(...) for t > T_st -- absolute t with
    ``profile.decaying_sine_absolute_time``, t - T_st otherwise.
    """
    pi = pi_value(profile)
    if shk_mod == 1:
        if t > t_start and t < t_start + t_shock:
            return math.sin((t - t_start) * pi / t_shock)
        return 0.0
    if shk_mod == 2:
        return 1.0 if (t > t_start and t < t_start + t_shock) else 0.0
    if shk_mod == 3:
        return math.sin((t - t_start) * pi / t_shock) if t > t_start else 0.0
    if shk_mod == 4:
        if not t > t_start:
            return 0.0
        tau = t if profile.decaying_sine_absolute_time else t - t_start
        return math.exp(-tau / t_const) * math.sin((t - t_start) * pi / t_shock)
    return 0.0


def user_shock_value(table: np.ndarray, t: float, pivot: int,
                     profile: NumericsProfile) -> tuple[float, int]:
    """shk_mod = 5: table value at t (before the sign flip) and the new pivot.

    Legacy (``profile.user_shock_defects``): a pivot index kept
    between calls, starting at 0, i.e. *before* the first row.  The Fortran
    reads an element outside the array there; this port takes that virtual
    row 0 as (t, value) = (0, 0), which is what a zero-initialised static
    storage gives.  The search advances the
    pivot while ``t_p < t`` and ``p < npts - 1`` (1-based), then interpolates
    between rows p-1 and p, so inside the last segment the value is
    extrapolated from the segment before (as coded).  After the last time the
    value is 0.  Corrected: plain linear interpolation, 0 before the first and
    after the last time; the pivot is returned unchanged.
    """
    tab = np.asarray(table, dtype=float).reshape(-1, 2)
    npts = tab.shape[0]
    if npts == 0:
        return 0.0, pivot
    if not profile.user_shock_defects:
        ts, vs = tab[:, 0], tab[:, 1]
        if t > ts[-1] or t < ts[0]:
            return 0.0, pivot
        return float(np.interp(t, ts, vs)), pivot
    # 1-based rows 1..npts plus the virtual row 0 = (0, 0)
    tt = np.concatenate(([0.0], tab[:, 0]))
    vv = np.concatenate(([0.0], tab[:, 1]))
    p1 = pivot
    if tt[npts] < t:
        return 0.0, p1
    if tt[p1] == t:
        return float(vv[p1]), p1
    while tt[p1] < t and p1 < npts - 1:
        p1 += 1
    if tt[p1] == t:
        return float(vv[p1]), p1
    p2 = p1
    p1 = p1 - 1
    if p1 < 0:
        # pivot 0 and t below the virtual row: the legacy reads outside the
        # table; there is no defined value, take 0.
        return 0.0, 0
    val = (vv[p2] - vv[p1]) * t + (tt[p2] * vv[p1] - tt[p1] * vv[p2])
    val = val / (tt[p2] - tt[p1])
    return float(val), p1


def shock_acceleration(sp: ShockParams, t: float, profile: NumericsProfile,
                       pivot: int = 0) -> tuple[float, int]:
    """``compute_shock`` at t = t_val (the new time level): (acc_val m/s^2, pivot).

    shk_mod 1..4: ``9.81 acc_amp pulse(t)`` (single-precision 9.81 in the
    legacy).  shk_mod 5: ``-table(t)``.  ``shock_data.dat`` holds m/s^2
    (``docs/file-formats.md``), so both profiles use the table values as given,
    without a 9.81 factor (a user's m/s^2 table must not become 9.81 times
    stronger); the corrected profile fixes only the pivot and bounds quirks
    (switch ``user_shock_defects``).
    """
    g = gravity(profile)
    if sp.shk_mod in (1, 2, 3, 4):
        return g * sp.acc_amp * pulse_shape(sp.shk_mod, t, sp.t_start, sp.t_shock,
                                            sp.t_const, profile), pivot
    if sp.shk_mod == 5:
        if sp.user_table is None:
            return 0.0, pivot
        val, pivot = user_shock_value(sp.user_table, t, pivot, profile)
        return -val, pivot
    return 0.0, pivot


def normalised_direction(direction, profile: NumericsProfile) -> np.ndarray:
    """d = shk_dir / |shk_dir|.  A zero vector gives NaN as in the legacy
    (with ``profile.pivot_angle_zero_without_disk``: the NaN then reaches every
    suspension DOF) and zeros in the corrected profile;
    :meth:`ShockParams.validate` rejects a zero vector when a shock is on."""
    d = np.asarray(direction, dtype=float).reshape(3)
    nrm = math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)
    if nrm == 0.0:
        if profile.pivot_angle_zero_without_disk:
            return np.full(3, np.nan)
        return np.zeros(3)
    return d / nrm


@dataclass(frozen=True)
class DriveTriangle:
    """Disk centre / actuator pivot / slider (and ramp) triangle of ``initws``."""

    x_cent: float     # disk centre to pivot distance (m)
    tht_sldr: float   # angle at the pivot (rad)
    gam_sldr: float   # angle at the disk centre (rad)
    sldr_ang: float   # slider angle in the drive frame (rad)
    ramp_rad: float   # ramp radius (m)
    ramp_ang: float   # ramp angle in the drive frame (rad)


def drive_triangle(ra: float, xact: float, skew_idema_deg: float, base_ang: float,
                   x_ramp: float, tht_ramp_deg: float, profile: NumericsProfile) -> DriveTriangle:
    """Triangle geometry of ``initws`` (disk model): x_cent = sqrt(ra^2 + xact^2
    - 2 ra xact sin(skw)), tht_sldr = acos((x_cent^2 + xact^2 - ra^2)/(2 x_cent
    xact)), gam = pi/2 + skw - tht, slider angle gam + base_ang - pi; the ramp
    point at distance x_ramp from the pivot, angle tht_sldr + tht_ramp.
    ``skw`` is the IDEMA skew (not negated) in rad; ``base_ang`` in rad."""
    pi = pi_value(profile)
    skw = skew_idema_deg * (pi / 180.0)
    x_cent = math.sqrt(ra ** 2 + xact ** 2 - 2 * ra * xact * math.sin(skw))
    tht_sldr = math.acos((x_cent ** 2 + xact ** 2 - ra ** 2) / (2 * x_cent * xact))
    gam_sldr = 0.5 * pi + skw - tht_sldr
    sldr_ang = gam_sldr + base_ang - pi
    tht_r = tht_sldr + tht_ramp_deg * (pi / 180.0)
    ramp_rad = math.sqrt(x_ramp ** 2 + x_cent ** 2 - 2 * x_ramp * x_cent * math.cos(tht_r))
    gam_ramp = math.acos((x_cent ** 2 + ramp_rad ** 2 - x_ramp ** 2) / (2 * x_cent * ramp_rad))
    return DriveTriangle(x_cent, tht_sldr, gam_sldr, sldr_ang, ramp_rad, gam_ramp + base_ang - pi)


def actuator_centre_distance(disk_modelled: bool, luls_opt: int, ra: float, xact: float,
                             skew_idema_deg: float, profile: NumericsProfile) -> float:
    """``len_c2c``: the disk-centre-to-pivot distance used for the shock frame.

    Legacy: x_cent only for a shock run with the FE disk model, 0 otherwise
    (switch ``pivot_angle_zero_without_disk``).  Corrected (switch off): x_cent of
    the drive triangle in every configuration.
    """
    if (disk_modelled and luls_opt == 0) or not profile.pivot_angle_zero_without_disk:
        pi = pi_value(profile)
        skw = skew_idema_deg * (pi / 180.0)
        return math.sqrt(ra ** 2 + xact ** 2 - 2 * ra * xact * math.sin(skw))
    return 0.0


def slider_drive_angle(ra: float, xact: float, len_c2c: float, base_ang: float,
                       profile: NumericsProfile) -> float:
    """phi = ``sldr_hdd_ang`` = base_ang - acos((c^2 + xact^2 - ra^2)/(2 c xact)).

    With c = 0 the legacy arccos is NaN; the crash-fixed legacy build
    (``profile.pivot_angle_zero_without_disk``) sets the pivot angle to 0, so
    phi = base_ang.  The corrected profile never has c = 0 (see
    :func:`actuator_centre_distance`); if it does (xact = 0) phi = base_ang.
    """
    if len_c2c > 0.0 and xact != 0.0:
        return base_ang - math.acos((len_c2c ** 2 + xact ** 2 - ra ** 2) / (2 * len_c2c * xact))
    return base_ang


def suspension_shock_components(acc_val: float, direction: np.ndarray, phi: float,
                                luls_opt: int, profile: NumericsProfile) -> tuple[float, float, float]:
    """(a_x, a_y, a_z) in mm/s^2 for the suspension DOFs (section 10).

    A = -acc_val 1e3 (forced to 0 for load/unload runs, luls_opt != 0);
    a_x = A (d1 cos phi + d2 sin phi), a_y = A (d1 sin phi - d2 cos phi),
    a_z = -A d3.  The legacy multiplies even A = 0 by (possibly NaN) factors;
    the corrected profile skips the term when A = 0 (switch
    ``pivot_angle_zero_without_disk``).
    """
    A = -acc_val * 1.0e3 if luls_opt == 0 else 0.0
    d = np.asarray(direction, dtype=float)
    if A == 0.0 and not profile.pivot_angle_zero_without_disk:
        return 0.0, 0.0, 0.0
    c, s = math.cos(phi), math.sin(phi)
    return (A * ((d[0] * c) + (d[1] * s)), A * ((d[0] * s) - (d[1] * c)), -A * d[2])


def suspension_body_accelerations(dof_type: np.ndarray, coords: np.ndarray, vact: float,
                                  aact: float, ax: float = 0.0, ay: float = 0.0,
                                  az: float = 0.0) -> np.ndarray:
    """Acceleration field g (mm/s^2) per suspension DOF; the load is M g.

    type 1: vact^2 x_i + a_x; type 2: aact x_i + a_y; type 3: a_z;
    type 6: aact; any other type: 0 (x_i = coords[:, 0] in mm).
    """
    typ = np.asarray(dof_type)
    x = np.asarray(coords, dtype=float)[:, 0]
    g = np.zeros(typ.shape[0])
    m1, m2, m3, m6 = typ == 1, typ == 2, typ == 3, typ == 6
    g[m1] = ((vact ** 2) * x[m1]) + ax
    g[m2] = (aact * x[m2]) + ay
    g[m3] = az
    g[m6] = aact
    return g


def disk_shock_body_force(mass: np.ndarray, w_dofs: np.ndarray, acc_val: float,
                          direction: np.ndarray, profile: NumericsProfile) -> np.ndarray:
    """Shock load on the fixed FE disk (``supp_opt = 0``), SI.

    Legacy (``profile.disk_model_defects``): ``-sum_j M(i, w_j) acc_val``
    on every DOF -- z only, full magnitude, ignoring the direction.  Corrected:
    the same times the z direction cosine d3 (the disk transverse DOFs only
    feel the z component).
    """
    f = -np.asarray(mass)[:, np.asarray(w_dofs)].sum(axis=1) * acc_val
    if not profile.disk_model_defects:
        f = f * float(np.asarray(direction, float)[2])
    return f
