"""The run-parameter deck as data: one dataclass per menu (and per row of a menu).

Two dialects describe the same run parameters: ``dynluls.def``, the public
lulshock 6.4 deck (docs/file-formats.md §2), and ``dynamics.def``, the v5.1
deck (docs/file-formats.md §3).  :class:`Deck` can hold every 6.4 field (plus
the few v5.1-only ones in :class:`DiskV51`), always **in the units of the
file** (the 6.4 file units where the two dialects differ), so writing a deck
back is exact.  Conversions to SI / internal units are in
:mod:`cml_dluls.units`.  Each field carries ``metadata`` with its file unit
(``unit``) and meaning (``doc``); see :func:`describe_fields`.

The menu classes whose names would otherwise clash with the physics objects
built from them carry the suffix ``Menu`` (:class:`SuspensionMenu`,
:class:`TrackProfileMenu`, :class:`FlutterMenu`, :class:`ContactZoneMenu`).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any, Callable

from ...errors import InputError
from .checks import file_index

#: Contact-element gap value that means "compute the gap from the coordinates"
#: (docs/file-formats.md §2.17: any ``f_cedist < -10`` does; docs/file-formats.md §3:
#: a v5.1 row without the fifth value does).  Written when a v5.1 row has no gap.
GAP_FROM_COORDS = -1.0e3
#: ``f_cedist`` below this is replaced by the coordinate difference (init_susp).
GAP_FROM_COORDS_BELOW = -10.0


def fld(default: Any = None, unit: str = "", doc: str = "", factory: Callable | None = None,
        row: type | None = None):
    """A dataclass field documented with its file unit and meaning (``row``: type of list rows)."""
    md = {"unit": unit, "doc": doc, "row": row}
    if factory is not None:
        return field(default_factory=factory, metadata=md)
    return field(default=default, metadata=md)


# =========================================================================== menus
@dataclass
class Problem:
    """Problem definition (6.4 lines 3-9; v5.1 ``*** Problem definition``)."""
    xl: float = fld(0.0, "m", "slider length, the length scale of everything")
    yl: float = fld(0.0, "xl", "slider width / xl (nondimensional, never divided again)")
    xg: float = fld(0.0, "xl", "x of the suspension attachment / pitch reference point from the leading edge")
    yg: float = fld(0.0, "xl", "y offset of that point from the slider centre line")
    zg: float = fld(0.0, "xl", "slider thickness / xl (friction and shear moment arms)")
    f0: float = fld(0.0, "kg", "suspension gram load (grams / 1000)")
    xf0: float = fld(0.0, "xl", "read but overwritten by xg (6.4); must equal xg in v5.1")
    yf0: float = fld(0.0, "xl", "read but overwritten by yg (6.4); must equal yg in v5.1")
    halt: float = fld(0.0, "m", "altitude; |halt| > 1 m selects the standard-atmosphere air properties")
    rpm: float = fld(0.0, "rev/min", "disk speed")
    dt: float = fld(0.0, "s", "coarse time step")
    tf: float = fld(0.0, "s", "final time")
    ra: float = fld(0.0, "m", "initial radial position of the slider")
    ra_if: float = fld(0.0, "m", "inner flyable radius (6.4 only; v5.1: no limit)")
    ra_of: float = fld(math.inf, "m", "outer flyable radius (6.4 only; v5.1: no limit)")


@dataclass
class Actuator:
    """Suspension / actuator geometry (6.4 line 12)."""
    iact: int = fld(0, "-", "0 no actuator kinematics, 1 rotary actuator")
    xact: float = fld(0.0, "m", "distance actuator pivot -> slider")
    dact: float = fld(0.0, "rad", "initial actuator rotation angle (ramp table uses -dact)")
    vact: float = fld(0.0, "rad/s", "initial actuator angular velocity")
    skeID: float = fld(0.0, "deg", "skew angle, IDEMA sign (internal ske = -skeID)")


@dataclass
class InitialCondition:
    """Initial condition (6.4 line 15)."""
    hm: float = fld(0.0, "m", "initial fly height of the reference plane at the trailing edge")
    hp: float = fld(0.0, "rad", "initial pitch (positive = leading edge higher)")
    hsID: float = fld(0.0, "rad", "initial roll, IDEMA sign (internal hs = -hsID)")
    xdisp: float = fld(0.0, "m", "initial in-plane slider displacement x (internal mm)")
    ydisp: float = fld(0.0, "m", "initial in-plane slider displacement y (internal mm)")
    zang: float = fld(0.0, "rad", "initial yaw of the slider DOF")


@dataclass
class SolutionControl:
    """Solution control (6.4 line 18)."""
    iqpo: int = fld(5, "-", "rarefaction model: 0 continuum, 1 first-order slip, 2 second-order, "
                    "3 asymptotic FK, 4 full FK, 5 FK database")
    akmax: float = fld(1.0e-6, "-", "residual tolerance of the Reynolds solver")
    emax: float = fld(1.0e-4, "-", "relative tolerance of the coupling iteration on zc, hx0, hy")
    idisc: int = fld(1, "-", "convection scheme: 1 power law, 2 central, 3 upwind, 4 hybrid, 5 exponential")


@dataclass
class GridControl:
    """Grid control (6.4 lines 21-35)."""
    iadapt: int = fld(0, "-", "1 = pressure-adaptive grid at t = 0")
    isymmetry: int = fld(0, "-", "1 = symmetric initial y grid (6.4 only)")
    ioldgrid: int = fld(0, "-", "1 = read the grid from x.dat / y.dat")
    nx: int = fld(66, "-", "grid points in x (generated grids rounded to 16k+2, min 34)")
    ny: int = fld(66, "-", "grid points in y")
    nsx: int = fld(1, "-", "number of grid sections in x (<= 49)")
    nsy: int = fld(1, "-", "number of grid sections in y (<= 49)")
    xnt: list = fld(unit="m", doc="x of the ends of sections 1..nsx-1", factory=list)
    nxt: list = fld(unit="-", doc="grid index at those section ends", factory=list)
    dxr: list = fld(unit="-", doc="expansion ratio of each x section (nsx values)", factory=lambda: [1.0])
    ynt: list = fld(unit="m", doc="y of the ends of sections 1..nsy-1", factory=list)
    nyt: list = fld(unit="-", doc="grid index at those section ends", factory=list)
    dyr: list = fld(unit="-", doc="expansion ratio of each y section (nsy values)", factory=lambda: [1.0])
    difmax: float = fld(100.0, "-", "cap on the ratio of largest to smallest pressure gradient")
    decay: float = fld(50.0, "1/xl", "exponential smoothing rate of the gradient density")
    ipmax: int = fld(0, "-", "1 = maximum instead of sum of the gradients along a grid line")


@dataclass
class TrackProfileMenu:
    """Measured-track-profile menu (6.4 line 38; the surface is
    :class:`cml_dluls.geometry.topography.TrackProfile`)."""
    inwave: int = fld(0, "-", "!= 0: superpose the track profile of wave.def")
    nfx: int = fld(0, "-", "number of points in wave.def (>= 0)")
    dfinit: float = fld(0.0, "xl", "initial circumferential offset into the profile (nondimensional)")


@dataclass
class DiskWave:
    """One disk waviness row (docs/file-formats.md §2.7)."""
    ftype: float = fld(0.0, "-", "0 sine, 1 elliptical, 2 cylindrical, 3 rectangular, 4 arbitrary (wN.dat); a real")
    fmag: float = fld(0.0, "m", "amplitude; for ftype 4 the file index N of wN.dat")
    fang: float = fld(0.0, "deg", "orientation")
    fxwlth: float = fld(0.0, "m", "wavelength in the first rotated direction (0 = none)")
    fywlth: float = fld(0.0, "m", "wavelength in the second rotated direction (0 = none)")
    fxdm: float = fld(0.0, "m", "asperity size x")
    fydm: float = fld(0.0, "m", "asperity size y")
    fras: float = fld(0.0, "m", "start of the radial band in which the row applies")
    frae: float = fld(0.0, "m", "end of the radial band")

    @property
    def file_index(self) -> int | None:
        """N of the ``wN.dat`` an ftype 4 row names by ``fmag`` (``None``: no index 1..10)."""
        return file_index(self.fmag)


@dataclass
class DiskZone:
    """One radial zone-profile row: parabola through three (radius, height) points."""
    frp1: float = fld(0.0, "m", "radius 1")
    fht1: float = fld(0.0, "m", "height 1")
    frp2: float = fld(0.0, "m", "radius 2")
    fht2: float = fld(0.0, "m", "height 2")
    frp3: float = fld(0.0, "m", "radius 3")
    fht3: float = fld(0.0, "m", "height 3")


@dataclass
class DiskAsperity:
    """One single disk asperity row."""
    fatype: float = fld(0.0, "-", "0 sine bump, 1 elliptical, 2 cylindrical, 3 rectangular, 4 arbitrary (aN.dat)")
    famag: float = fld(0.0, "m", "height; for fatype 4 the file index N of aN.dat")
    faang: float = fld(0.0, "deg", "orientation")
    fxloc: float = fld(0.0, "m", "circumferential position along the track")
    fyloc: float = fld(0.0, "m", "radial offset from the initial radius ra")
    faxdm: float = fld(0.0, "m", "full width x")
    faydm: float = fld(0.0, "m", "full width y")

    @property
    def file_index(self) -> int | None:
        """N of the ``aN.dat`` a fatype 4 row names by ``famag`` (``None``: no index 1..10)."""
        return file_index(self.famag)


@dataclass
class DiskTopography:
    """Disk topography (docs/file-formats.md §2.7); counts are the list lengths."""
    waves: list = fld(unit="", doc="disk waviness rows (nf_wave)", factory=list, row=DiskWave)
    zones: list = fld(unit="", doc="radial zone-profile rows (nf_zone)", factory=list, row=DiskZone)
    asperities: list = fld(unit="", doc="single asperities (nf_asper)", factory=list, row=DiskAsperity)
    tout: list = fld(unit="s", doc="times of the disktop1..3.dat outputs (only if waves or asperities)",
                     factory=lambda: [0.0, 0.0, 0.0])


@dataclass
class SliderWave:
    """One slider waviness row (docs/file-formats.md §2.8)."""
    stype: float = fld(0.0, "-", "0 sine, 1 elliptical, 2 cylindrical, 3 rectangular")
    smag: float = fld(0.0, "m", "amplitude")
    sang: float = fld(0.0, "deg", "orientation")
    sxwlth: float = fld(0.0, "m", "wavelength x")
    sywlth: float = fld(0.0, "m", "wavelength y")
    sxdm: float = fld(0.0, "m", "size x")
    sydm: float = fld(0.0, "m", "size y")


@dataclass
class SliderAsperity:
    """One slider asperity row (docs/file-formats.md §2.8)."""
    satype: float = fld(0.0, "-", "0 sine bump, 1 elliptical, 2 cylindrical, 3 rectangular")
    samag: float = fld(0.0, "m", "height")
    saang: float = fld(0.0, "deg", "orientation")
    sxloc: float = fld(0.0, "m", "x position on the slider")
    syloc: float = fld(0.0, "m", "y position on the slider")
    saxdm: float = fld(0.0, "m", "full width x")
    saydm: float = fld(0.0, "m", "full width y")


@dataclass
class SliderRoughness:
    """Slider roughness (docs/file-formats.md §2.8)."""
    waves: list = fld(unit="", doc="slider waviness rows (ns_wave)", factory=list, row=SliderWave)
    asperities: list = fld(unit="", doc="slider asperities (ns_asper)", factory=list, row=SliderAsperity)


@dataclass
class AccelPoint:
    """One row of the actuator angular-acceleration profile."""
    t: float = fld(0.0, "s", "time")
    aact: float = fld(0.0, "rad/s^2", "angular acceleration")


@dataclass
class TrackAccessing:
    """Track accessing (docs/file-formats.md §2.9): nap rows; 0 or 1 rows disable actuator motion."""
    points: list = fld(unit="", doc="piecewise-linear angular acceleration (nap rows)", factory=list, row=AccelPoint)


@dataclass
class SpeedPoint:
    """One row of the disk speed profile."""
    t: float = fld(0.0, "s", "time")
    rpm: float = fld(0.0, "rev/min", "disk speed")


@dataclass
class StartStop:
    """Slider start/stop (docs/file-formats.md §2.10): nsp rows."""
    points: list = fld(unit="", doc="piecewise-linear disk speed (first row t = 0, rpm = line 7 rpm)", factory=list, row=SpeedPoint)


@dataclass
class FlutterMenu:
    """Disk-flutter menu (docs/file-formats.md §2.11; the motion is
    :class:`cml_dluls.geometry.topography.Flutter`)."""
    kft: int = fld(0, "-", "!= 0: vertical disk motion ft_mag sin(2 pi ft_omg (t - ft_ts))")
    ft_ts: float = fld(0.0, "s", "start time")
    ft_tf: float = fld(0.0, "s", "end time")
    ft_omg: float = fld(0.0, "Hz", "frequency")
    ft_mag: float = fld(0.0, "m", "amplitude")


@dataclass
class Air:
    """Air parameters (docs/file-formats.md §2.12; v5.1 optional ``*** Air`` menu)."""
    p00: float = fld(1.01325e5, "Pa", "ambient pressure (used when |halt| <= 1 m)")
    al0: float = fld(6.35e-8, "m", "mean free path (used when |halt| <= 1 m)")
    amu0: float = fld(1.806e-5, "Pa s", "viscosity (used when |halt| <= 1 m)")
    tempCel: float = fld(25.0, "degC", "temperature for the altitude formulas (6.4 only)")


@dataclass
class Intermolecular:
    """Intermolecular forces and electrostatics (docs/file-formats.md §2.13)."""
    imf_opt: int = fld(0, "-", "1 = integrate van der Waals forces")
    ahc: float = fld(1.0e-19, "J", "Hamaker constant A")
    bhc: float = fld(1.0e-76, "J m^6", "constant B")
    elecpot: float = fld(0.0, "V", "slider-disk potential difference (6.4 only)")


@dataclass
class ContactZoneMenu:
    """One radial asperity-contact zone row of the contact menu (docs/file-formats.md §2.14;
    the contact model's zone is :class:`cml_dluls.contact.asperity.ContactZone`)."""
    rsikm: float = fld(0.0, "m", "asperity height standard deviation")
    ceta: float = fld(0.0, "1/m^2", "asperity areal density")
    rasper: float = fld(0.0, "m", "asperity tip radius")
    rcts: float = fld(0.0, "m", "zone start radius")
    rcte: float = fld(0.0, "m", "zone end radius")
    gldht: float = fld(0.0, "m", "glide height")


@dataclass
class Contact:
    """Contact (docs/file-formats.md §2.14)."""
    icmod: int = fld(0, "-", "0 none, 1 Greenwood-Williamson, 2 elastic-plastic")
    eyoung: float = fld(0.0, "Pa", "composite elastic modulus (also the impact model)")
    ydst: float = fld(0.0, "Pa", "yield strength")
    pratio: float = fld(0.3, "-", "Poisson ratio")
    frcoe: float = fld(0.0, "-", "friction coefficient")
    zones: list = fld(unit="", doc="radial contact zones (ncz <= 5)", factory=list, row=ContactZoneMenu)


@dataclass
class LoadUnload:
    """Load / unload control (docs/file-formats.md §2.15)."""
    luls_opt: int = fld(0, "-", "0 flying/shock, 1 load, 2 unload")
    outp_opt: int = fld(0, "-", "!= 0 opens press1..4.dat; 1 writes them at toutp")
    toutp: list = fld(unit="ms", doc="four pressure-output times", factory=lambda: [0.0, 0.0, 0.0, 0.0])


@dataclass
class Shock:
    """Shock (docs/file-formats.md §2.16)."""
    shk_mod: int = fld(0, "-", "1 half-sine, 2 square, 3 sine, 4 decaying sine, 5 shock_data.dat, 0 none")
    sx: float = fld(0.0, "-", "shock direction x (drive frame, normalised by the code)")
    sy: float = fld(0.0, "-", "shock direction y")
    sz: float = fld(1.0, "-", "shock direction z")
    T_st: float = fld(0.0, "s", "start time")
    T_sh: float = fld(0.0, "s", "duration / half period")
    acc_amp: float = fld(0.0, "G", "amplitude (sign flipped on input)")
    T_cnst: float = fld(1.0, "s", "decay time constant (shk_mod 4)")


@dataclass
class ContactElement:
    """One suspension contact element (dimple / limiter) row."""
    dofcu: int = fld(0, "-", "upper DOF (1-based)")
    dofcd: int = fld(0, "-", "lower DOF (1-based)")
    constat: int = fld(0, "-", "initial state: 1 closed, 0 open")
    gap: float = fld(0.0, "mm", "initial gap f_cedist (< -10: from the coordinates)")
    preload: float = fld(0.0, "mN", "constant preload force pair f_cepl")


@dataclass
class SuspensionMenu:
    """Suspension-model menu (docs/file-formats.md §2.17, first part; the dynamic model is
    :class:`cml_dluls.structure.suspension.SuspensionModel`)."""
    i_suspsize: int = fld(0, "-", "number of DOFs of the suspension matrices")
    i_dtfac: int = fld(10, "-", "fine sub-steps per coarse step after contact / non-convergence")
    cp00: float = fld(0.0, "rad", "pitch static angle (PSA)")
    cr00: float = fld(0.0, "rad", "roll static angle (RSA), IDEMA sign (stored negated)")
    i_dofux: int = fld(1, "-", "slider ux DOF (the six slider DOFs consecutive, in this order)")
    i_dofuy: int = fld(2, "-", "slider uy DOF")
    i_dofuz: int = fld(3, "-", "slider uz DOF")
    i_dofrotx: int = fld(4, "-", "slider roll DOF")
    i_dofroty: int = fld(5, "-", "slider pitch DOF")
    i_dofrotz: int = fld(6, "-", "slider yaw DOF")
    i_doftab: int = fld(0, "-", "lift-tab z DOF")
    i_dofflx: int = fld(0, "-", "flexure x DOF written to beam.dat (output only; 0 = none)")
    i_doffly: int = fld(0, "-", "flexure y DOF written to beam.dat")
    i_doflbx: int = fld(0, "-", "load-beam x DOF written to beam.dat")
    i_doflby: int = fld(0, "-", "load-beam y DOF written to beam.dat")
    elements: list = fld(unit="", doc="contact elements (i_nocele <= 9); element 1 is the dimple",
                         factory=list, row=ContactElement)
    susp_nb_1: float = fld(0.25, "-", "Newmark beta")
    susp_nb_2: float = fld(0.25, "-", "Newmark gamma / 2 (the file holds gamma/2)")
    susp_M_damp: float = fld(0.0, "1/s", "Rayleigh damping alpha (C = alpha M + beta K)")
    susp_K_damp: float = fld(0.0, "s", "Rayleigh damping beta")


@dataclass
class RampPoint:
    """One ramp-profile point."""
    theta: float = fld(0.0, "rad", "actuator position as -dact (f_rloc1)")
    z: float = fld(0.0, "mm", "ramp height relative to the tab static position (f_rloc2)")


@dataclass
class Ramp:
    """Ramp (docs/file-formats.md §2.17, second part)."""
    ramp_opt: int = fld(0, "-", "ramp-disk contact limiter (disk model only): 0 off, 1/2 on")
    ramp_clrnc: float = fld(0.0, "m", "ramp-disk clearance")
    x_ramp: float = fld(0.0, "m", "ramp distance from the actuator pivot (disk model only)")
    tht_ramp: float = fld(0.0, "deg", "ramp angle offset from the slider arm (disk model only)")
    points: list = fld(unit="", doc="ramp height profile for the lift tab (nrp rows)", factory=list, row=RampPoint)


@dataclass
class SupportSystem:
    """Support system (docs/file-formats.md §2.18)."""
    supp_opt: int = fld(-1, "-", "0 fixed disk, 1 hub, 2 spindle motor, 3 full drive; < 0 none "
                        "(must be outside 0..3 without the disk model)")
    data_opt_supp: int = fld(0, "-", "1 = write disk_intf.dat and w_FDB.dat")


@dataclass
class Disk:
    """Disk (docs/file-formats.md §2.19): the generated annular-plate FE model."""
    disk_opt: int = fld(0, "-", "1 = flexible rotating disk (only with luls_opt = 0)")
    data_opt_disk: int = fld(0, "-", "1 = write w_disk.dat every step")
    ri_disk: float = fld(0.0, "m", "inner (clamp) radius")
    ro_disk: float = fld(0.0, "m", "outer radius")
    t_disk: float = fld(0.0, "m", "thickness")
    E_disk: float = fld(0.0, "Pa", "Young's modulus")
    nu_disk: float = fld(0.0, "-", "Poisson ratio")
    den_disk: float = fld(0.0, "kg/m^3", "density")
    no_rad_elem: int = fld(0, "-", "radial elements")
    no_ang_elem: int = fld(0, "-", "angular elements")
    disk_nb_1: float = fld(0.25, "-", "Newmark beta")
    disk_nb_2: float = fld(0.25, "-", "Newmark gamma / 2")
    disk_M_damp: float = fld(0.0, "1/s", "Rayleigh alpha (also hub/housing/base)")
    disk_K_damp: float = fld(0.0, "s", "Rayleigh beta")


def _zeros33():
    return [[0.0, 0.0, 0.0] for _ in range(3)]


@dataclass
class SpindleMotor:
    """Spindle motor (docs/file-formats.md §2.20): six 3x3 fluid-bearing blocks (K_fdb, C_fdb rows)."""
    no_hub_dofs: int = fld(0, "-", "DOFs of the reduced hub model")
    no_hsng_dofs: int = fld(0, "-", "DOFs of the reduced housing model")
    k_journal_bottom: list = fld(unit="N/m", doc="K_fdb rows 1-3", factory=_zeros33)
    c_journal_bottom: list = fld(unit="N s/m", doc="C_fdb rows 1-3", factory=_zeros33)
    k_journal_top: list = fld(unit="N/m", doc="K_fdb rows 4-6", factory=_zeros33)
    c_journal_top: list = fld(unit="N s/m", doc="C_fdb rows 4-6", factory=_zeros33)
    k_thrust: list = fld(unit="N/m", doc="K_fdb rows 7-9", factory=_zeros33)
    c_thrust: list = fld(unit="N s/m", doc="C_fdb rows 7-9", factory=_zeros33)

    @property
    def K_fdb(self) -> list:
        """The 9x3 stiffness table in the Fortran row order."""
        return [list(r) for r in self.k_journal_bottom + self.k_journal_top + self.k_thrust]

    @property
    def C_fdb(self) -> list:
        """The 9x3 damping table in the Fortran row order."""
        return [list(r) for r in self.c_journal_bottom + self.c_journal_top + self.c_thrust]


@dataclass
class DiskInterfaceRow:
    """One disk-hub interface row: an ignored real, then the hub x, y and z DOFs."""
    dummy: float = fld(0.0, "-", "ignored")
    disk_dof1: int = fld(0, "-", "hub x DOF of the interface node")
    disk_dof2: int = fld(0, "-", "hub y DOF of the interface node")
    hub_dof: int = fld(0, "-", "hub z DOF tied to the disk's w")


@dataclass
class BearingNode:
    """One circumferential bearing node row (10 integers)."""
    ang: int = fld(0, "deg", "angular position (integer degrees)")
    ljx: int = fld(0, "-", "lower journal x DOF")
    ljy: int = fld(0, "-", "lower journal y DOF")
    ljz: int = fld(0, "-", "lower journal z DOF")
    ujx: int = fld(0, "-", "upper journal x DOF")
    ujy: int = fld(0, "-", "upper journal y DOF")
    ujz: int = fld(0, "-", "upper journal z DOF")
    tx: int = fld(0, "-", "thrust x DOF")
    ty: int = fld(0, "-", "thrust y DOF")
    tz: int = fld(0, "-", "thrust z DOF")


@dataclass
class RotorHub:
    """Rotor hub (docs/file-formats.md §2.21)."""
    disk_intf: list = fld(unit="", doc="disk interface rows (no_disk_intf_dofs; >= 1 with the disk model)",
                          factory=list)
    nodes: list = fld(unit="", doc="bearing nodes on the hub (no_crcm_node_hub)", factory=list, row=BearingNode)


@dataclass
class Housing:
    """Housing (docs/file-formats.md §2.22)."""
    nodes: list = fld(unit="", doc="bearing nodes on the housing (no_crcm_node_hsng)", factory=list, row=BearingNode)


@dataclass
class BaseInterfaceNode:
    """One base-plate / housing interface node row (7 integers)."""
    ang: int = fld(0, "deg", "angular position")
    bx: int = fld(0, "-", "base-plate x DOF")
    by: int = fld(0, "-", "base-plate y DOF")
    bz: int = fld(0, "-", "base-plate z DOF")
    hx: int = fld(0, "-", "housing x DOF")
    hy: int = fld(0, "-", "housing y DOF")
    hz: int = fld(0, "-", "housing z DOF")


@dataclass
class BasePlate:
    """Base plate (docs/file-formats.md §2.23)."""
    no_base_dofs: int = fld(0, "-", "DOFs of the reduced base-plate model")
    base_ang: float = fld(0.0, "deg", "rotation of the drive frame")
    nodes: list = fld(unit="", doc="interface nodes (no_base_intf_node)", factory=list, row=BaseInterfaceNode)


@dataclass
class DiskStation:
    """One v5.1 disk radial station (OD to ID)."""
    zdof: int = fld(0, "-", "z DOF of the station in the disk matrices")
    rotx: int = fld(0, "-", "rotation-about-x DOF")
    roty: int = fld(0, "-", "rotation-about-y DOF")


@dataclass
class DiskV51:
    """v5.1 ``*** Disk modeling`` menu (no 6.4 equivalent; 6.4 has :class:`Disk`)."""
    idmod: int = fld(0, "-", "1 = disk matrices from disk_*.txt (or the default Table 6.1 disk)")
    disksize: int = fld(0, "-", "size of the disk matrices")
    stations: list = fld(unit="", doc="radial stations, OD to ID (nsnodes)", factory=list, row=DiskStation)


@dataclass
class DeckSource:
    """Where a deck came from: file, dialect, and the line of every field read."""
    path: str
    dialect: str                       # "6.4" (dynluls.def) or "5.1" (dynamics.def)
    lines: dict = field(default_factory=dict)   # field path -> 1-based line
    defaults: list = field(default_factory=list)  # v5.1 optional lines that took defaults
    headings: dict = field(default_factory=dict)  # field path (rows: [*]) -> name in the header
    warnings: list = field(default_factory=list)  # legal but unusual values (deck line: why)

    @property
    def name(self) -> str:
        return Path(self.path).name

    def line_of(self, path: str) -> int | None:
        return self.lines.get(path)

    def heading_of(self, path: str) -> str | None:
        """The field's name as the deck's header line writes it (``viscosity (Ns/m^2)``);
        a row field adds its row (``fmag, row 2``), a list entry its index (``xnt(2)``)."""
        h = self.headings.get(path)
        if h is not None:
            return h
        m = re.match(r"^(.*)\[(\d+)\]\.(\w+)$", path)
        if m:
            h = self.headings.get(f"{m.group(1)}[*].{m.group(3)}")
            return f"{h}, row {int(m.group(2)) + 1}" if h else None
        m = re.match(r"^(grid\.\w+)\[(\d+)\]$", path)
        if m and m.group(1) in self.headings:
            first = 2 if m.group(1)[-3:] in ("xnt", "nxt", "ynt", "nyt") else 1
            return f"{self.headings[m.group(1)]}({int(m.group(2)) + first})"
        return None


@dataclass
class Deck:
    """Every run parameter of a deck, in the file's units (6.4 units where dialects differ)."""
    problem: Problem = field(default_factory=Problem)
    actuator: Actuator = field(default_factory=Actuator)
    initial: InitialCondition = field(default_factory=InitialCondition)
    solution: SolutionControl = field(default_factory=SolutionControl)
    grid: GridControl = field(default_factory=GridControl)
    track: TrackProfileMenu = field(default_factory=TrackProfileMenu)
    topography: DiskTopography = field(default_factory=DiskTopography)
    roughness: SliderRoughness = field(default_factory=SliderRoughness)
    track_access: TrackAccessing = field(default_factory=TrackAccessing)
    start_stop: StartStop = field(default_factory=StartStop)
    flutter: FlutterMenu = field(default_factory=FlutterMenu)
    air: Air = field(default_factory=Air)
    imf: Intermolecular = field(default_factory=Intermolecular)
    contact: Contact = field(default_factory=Contact)
    luls: LoadUnload = field(default_factory=LoadUnload)
    shock: Shock = field(default_factory=Shock)
    suspension: SuspensionMenu = field(default_factory=SuspensionMenu)
    ramp: Ramp = field(default_factory=Ramp)
    support: SupportSystem = field(default_factory=SupportSystem)
    disk: Disk = field(default_factory=Disk)
    spindle: SpindleMotor = field(default_factory=SpindleMotor)
    hub: RotorHub = field(default_factory=RotorHub)
    housing: Housing = field(default_factory=Housing)
    base: BasePlate = field(default_factory=BasePlate)
    disk51: DiskV51 = field(default_factory=DiskV51)
    source: DeckSource | None = field(default=None, compare=False, repr=False)

    # ------------------------------------------------------------------ helpers
    def line_of(self, path: str) -> int | None:
        """Deck line a field was read from (``None`` when built in memory / defaulted)."""
        return self.source.line_of(path) if self.source else None

    def heading(self, path: str) -> str | None:
        """The name of the field at ``path`` as the deck's header writes it (``None``: not read)."""
        return self.source.heading_of(path) if self.source else None

    def error(self, path: str, message: str, field_name: str | None = None) -> InputError:
        """An InputError naming the deck file, the line of the field at ``path`` and the
        field as the deck's header names it."""
        fname = self.source.path if self.source else "<deck>"
        name = field_name or path.rsplit(".", 1)[-1]
        return InputError(fname, self.line_of(path), message, name, heading=self.heading(path))

    @property
    def file_name(self) -> str:
        return self.source.name if self.source else "<deck>"

    @property
    def dialect(self) -> str | None:
        return self.source.dialect if self.source else None


def describe_fields(obj=Deck, prefix: str = "") -> list[tuple[str, str, str]]:
    """(path, unit, meaning) of every documented field of a menu class (default: all)."""
    out = []
    for f in fields(obj):
        if f.name == "source":
            continue
        md = f.metadata
        typ = f.default_factory
        if isinstance(typ, type) and is_dataclass(typ):
            out.extend(describe_fields(typ, prefix + f.name + "."))
        elif md.get("row") is not None:
            out.append((prefix + f.name, md.get("unit", ""), md.get("doc", "")))
            out.extend(describe_fields(md["row"], f"{prefix}{f.name}[*]."))
        else:
            out.append((prefix + f.name, md.get("unit", ""), md.get("doc", "")))
    return out

