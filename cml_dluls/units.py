"""Unit and sign conversions from the deck's file units to SI / internal units.

Every conversion the legacy reader (initws in init.f, init_susp in
suspension.f) applies on input is ONE small function or constant here, named
after what it converts (``docs/file-formats.md`` §2 and §5; the sign flips and
unit changes on input are listed with each field there).  The deck (:class:`cml_dluls.io.deck.Deck`) keeps the file
units; physics code calls these functions.  Each function is written with the
same floating-point operations, in the same order, as the legacy code
(``x*twopi/360`` is not ``x*(pi/180)``), so the ``legacy`` profile gets the
same bits.

Sign conventions
----------------
* Skew: the file holds the IDEMA skew ``skeID`` (deg); the code uses
  ``ske = -skeID`` (then radians).
* Initial roll: file ``hsID`` (IDEMA), internal ``hs = -hsID``.
* Roll static angle: file ``cr00`` (IDEMA), internal ``-cr00``.
* Shock amplitude: file ``acc_amp`` (G), internal ``-acc_amp`` ("LULS
  convention"); the acceleration is ``G_SHOCK * (-acc_amp) * pulse(t)``
  (:func:`cml_dluls.structure.shock.shock_acceleration`).
* The user shock table (``shock_data.dat``) is negated when used.

Scales
------
* :data:`HM` = 1e-8 m is the height scale of the whole run (the deck's ``hm``
  is only the initial trailing-edge height, ``hmin = hm / HM``).
* Lengths are nondimensionalised by the slider length ``xl``; ``yl, xg, yg,
  zg`` and ``dfinit`` are already nondimensional in the file.
* The suspension works in mm, kg, s, mN.
"""
from __future__ import annotations

import math

#: Height scale (m): every nondimensional height is h / HM (legacy ``hm = 1.0d-08``).
HM = 1.0e-8
#: ``twopi = 8*atan(1)`` as init.f computes it.
TWOPI = 8.0 * math.atan(1.0)
#: The truncated literal ``pi = 3.14159265358979`` of init.f (used for the
#: hub/housing/base angles, base_ang, and the disk-model skew and ramp angles).
PI_LITERAL = 3.14159265358979
#: Gravity used for the gram load and the shock amplitude (legacy 9.81, not 9.80665).
G_LOAD = 9.81
G_SHOCK = 9.81
#: Standard gravity of the air-property block (not used by the legacy formulas in the end).
G0_AIR = 9.80665
#: The mean free path is multiplied by this for first-order slip (iqpo = 1).
MFP_FIRST_ORDER_SLIP_FACTOR = 1.25
#: Rotations per minute used for the bearing number when rpm = 0 and there is no speed table.
DEFAULT_RPM_NO_DISK_MOTION = 5400.0

# Suspension unit system (mm, kg, s, mN): factors applied to SI quantities.
M_TO_MM = 1.0e3            # heights and in-plane displacements m -> mm
N_TO_MN = 1.0e3            # air-bearing force N -> mN
NM_TO_MNMM = 1.0e6         # moments N m -> mN mm
MS2_TO_MMS2 = 1.0e3        # accelerations m/s^2 -> mm/s^2
MS_TO_S = 1.0e3            # divisor: toutp ms -> s


# --------------------------------------------------------------------------- signs
def skew_internal_deg(skeID: float) -> float:
    """IDEMA skew (deg, file) -> internal skew ``ske = -skeID`` (deg)."""
    return -skeID


def skew_internal_rad(skeID: float) -> float:
    """IDEMA skew (deg, file) -> internal skew in radians (``twopi*ske/360``)."""
    return TWOPI * (-skeID) / 360.0


def skew_disk_model_rad(skeID: float) -> float:
    """IDEMA skew (deg) -> radians as the disk-model triangle uses it (``skw*(pi/180)``, no sign flip)."""
    return skeID * (PI_LITERAL / 180.0)


def roll_internal(hsID: float) -> float:
    """Initial roll, IDEMA sign (rad, file) -> internal ``hs = -hsID``."""
    return -hsID


def roll_static_internal(cr00: float) -> float:
    """Roll static angle, IDEMA sign (rad, file) -> internal ``-cr00``."""
    return -cr00


def shock_amplitude_internal(acc_amp: float) -> float:
    """Shock amplitude (G, file) -> internal ``-acc_amp`` (LULS convention)."""
    return -acc_amp


# --------------------------------------------------------------------------- lengths, heights
def height_nd(h_m: float) -> float:
    """A height in metres -> nondimensional (``h / 1e-8``), e.g. ``hmin = hm / HM``."""
    return h_m / HM


def length_nd(x_m: float, xl: float) -> float:
    """A length in metres -> nondimensional (``x / xl``)."""
    return x_m / xl


def half_width_nd(w_m: float, xl: float) -> float:
    """An asperity full width (m) -> nondimensional half width (``w / xl / 2``)."""
    return w_m / xl / 2.0


def width_m(yl_nd: float, xl: float) -> float:
    """The slider width in metres from the deck's nondimensional ``yl``."""
    return yl_nd * xl


def m_to_mm(x_m: float) -> float:
    """Metres -> millimetres (initial xdisp, ydisp; heights into the suspension)."""
    return x_m * M_TO_MM


def mm_to_m(x_mm: float) -> float:
    return x_mm / M_TO_MM


def ms_to_s(t_ms: float) -> float:
    """Milliseconds -> seconds (``toutp/1.0d3``)."""
    return t_ms / MS_TO_S


# --------------------------------------------------------------------------- angles, rates
def deg_to_rad(a_deg: float) -> float:
    """Degrees -> radians as the topography/roughness rows do (``a*twopi/360``)."""
    return a_deg * TWOPI / 360.0


def deg_to_rad_literal_pi(a_deg: float) -> float:
    """Degrees -> radians with the truncated pi literal (``(pi/180)*a``: base_ang, bearing-node angles)."""
    return (PI_LITERAL / 180.0) * a_deg


def hz_to_rad_s(f_hz: float) -> float:
    """Flutter frequency Hz -> rad/s (``ft_omg*twopi``)."""
    return f_hz * TWOPI


def rpm_to_rad_s(rpm: float) -> float:
    """Disk speed rev/min -> rad/s (``twopi*rpm/60``)."""
    return TWOPI * rpm / 60.0


# --------------------------------------------------------------------------- forces
def gram_load_n(f0_kg: float) -> float:
    """Gram load (kg, file) -> newtons (``f0*9.81``)."""
    return f0_kg * G_LOAD


def gram_load_mn(f0_kg: float) -> float:
    """Gram load (kg, file) -> millinewtons for the static suspension solve (``f0*9.81e3``)."""
    return f0_kg * 9.81e3


def newmark_gamma(nb_2: float) -> float:
    """The 6.4 file's Newmark second parameter (gamma/2) -> gamma (``2*nb_2``)."""
    return 2.0 * nb_2


def contact_gap_from_coords(gap_mm: float) -> bool:
    """True when a contact-element gap means "compute from the coordinates" (f_cedist < -10)."""
    return gap_mm < -10.0


__all__ = [n for n in dir() if not n.startswith("_") and n not in ("annotations", "math")]
