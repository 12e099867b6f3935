"""The disk inside the coupled time loop.

docs/numerics.md §10, §11 and §12.2-§12.3 (``dynamics.f: dynamic_solver``,
``dynamic_solver_contact``, ``spin_disk.f: solve_disk``, ``disk_attitude``,
``intrp_disk_atd``):

* the disk is advanced **once per coarse step, before the coupling iteration**,
  to t_{n+1} under the shock body force evaluated at t_{n+1};
* then the slider's radius and angle on the disk are formed (radius ``ra``,
  angle acos((c^2 + ra^2 - xact^2) / (2 c ra)) + base_ang - pi with c =
  ``len_c2c``; the fixed disk has no centre motion) and the response is read
  there: w_trn = -w, Dw_rad = -dw/dr, Dw_ang = (1/r) dw/dtheta;
* the slider sees zc = zc_susp - w_trn/h_m, hx0 = hx0_susp + Dw_x L/h_m,
  hy = hy_susp + Dw_y L/h_m with Dw_x = -Dw_rad sin ske - Dw_ang cos ske,
  Dw_y = Dw_rad cos ske - Dw_ang sin ske (ske the current internal skew);
* a fine-stepped interval uses (w_trn, Dw_rad, Dw_ang) linearly interpolated
  between the previous and the current coarse values: sub-step k of n gets
  prv + k (cur - prv)/n (``intrp_disk_atd``); the disk itself is not re-solved.

Two disk models:

* the 6.4 ``disk_opt = 1`` route (``luls_opt = 0``, ``supp_opt = 0``): the 2-D
  annular plate :class:`~cml_dluls.structure.disk.DiskModel` from the deck's disk
  menu; with ``supp_opt`` 1-3 the plate on its hub / spindle motor / base plate,
  :class:`~cml_dluls.structure.disk_supports.SupportedDisk` (docs/numerics.md §11.1),
  from the support matrices read with the case (:attr:`cml_dluls.case.Case.support_matrices`);
* the v5.1 ``idmod = 1`` route: :class:`~cml_dluls.structure.disk_axisymmetric.StationDisk`
  from the ``disk_mass.txt`` / ``disk_stiffness.txt`` / ``disk_coords.txt`` matrices
read with the case (:attr:`cml_dluls.case.Case.disk_matrices`) or, without them, the
built-in Table 6.1 axisymmetric plate.

Nothing here reads a file: the builders take what :func:`cml_dluls.case.read_case` read.

Coupling.  Legacy (and by default every profile): one-way, the air-bearing force
does not act on the disk (docs/numerics.md, switch `disk_model_defects`).
``reaction=True`` (corrected profile only, an option of :func:`cml_dluls.run` /
``build_model``) applies the slider's normal reaction to the 2-D plate as a point load
at the slider, staggered: the disk step to t_{n+1} is loaded by the forces of the last
accepted step.  The load is the change of the slider's total normal force (air bearing + asperity contact + impact +
intermolecular + electrostatic) since t = 0, because the t = 0 steady state is the
reference configuration of the disk (its static deflection under the steady flying
load is part of the initial spacing); the v5.1 station disk is axisymmetric, where a
point load has no meaning, so it stays one-way.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..case import disk_is_modelled
from ..errors import InputError
from ..profiles import NumericsProfile
from ..structure.disk import (TABLE_6_1, DiskModel, DiskParams, disk_params_from_deck,
                              disk_under_slider, shape_functions)
from ..structure.disk_supports import SupportedDisk, support_layout_from_deck
from ..structure.disk_axisymmetric import (StationDisk, axisymmetric_plate,
                                           disk_under_slider_v51, station_disk_from_files)
from ..structure.shock import pi_value

__all__ = ["DiskReading", "DiskCoupling", "build_disk_coupling", "disk_is_modelled",
           "disk_step", "slider_normal_force", "ZERO_READING"]


@dataclass(frozen=True)
class DiskReading:
    """The disk under the slider as the slider uses it (``disp_cur`` plus the slopes).

    ``w`` = w_trn (m, subtracted from zc), ``d_rad`` = Dw_rad, ``d_ang`` = Dw_ang
    (rad), ``slope_x`` / ``slope_y`` = Dw_x_susp / Dw_y_susp (rad) at the skew of the
    step that formed them, ``ramp`` = ramp_cntf (0: no ramp-limiter contact model).
    """
    w: float = 0.0
    d_rad: float = 0.0
    d_ang: float = 0.0
    slope_x: float = 0.0
    slope_y: float = 0.0
    ramp: float = 0.0

    def at_skew(self, ske: float) -> "DiskReading":
        """The slopes along the suspension axes at the internal skew ``ske``."""
        ssk, csk = math.sin(ske), math.cos(ske)
        return DiskReading(self.w, self.d_rad, self.d_ang,
                           -(self.d_rad * ssk) - (self.d_ang * csk),
                           (self.d_rad * csk) - (self.d_ang * ssk), self.ramp)


ZERO_READING = DiskReading()


class DiskCoupling:
    """A disk model advanced by the time loop and read at the slider.

    ``plate``: a :class:`DiskModel` (6.4) or a :class:`StationDisk` (v5.1).
    ``xact``, ``len_c2c``, ``base_ang`` place the slider on the disk.
    """

    def __init__(self, plate, profile: NumericsProfile, *, xact: float, len_c2c: float,
                 base_ang: float, shock_dir_z: float = 1.0, reaction: bool = False,
                 limiter=None, ramp_polar: Optional[tuple[float, float]] = None):
        self.plate = plate
        self.profile = profile
        self.xact = float(xact)
        self.len_c2c = float(len_c2c)
        self.base_ang = float(base_ang)
        self.pi = pi_value(profile)
        # switch `disk_model_defects`: the legacy plate feels the shock along z at full
        # magnitude whatever the direction; corrected: the z component of the unit direction
        self.shock_scale = 1.0 if profile.disk_model_defects else float(shock_dir_z)
        self.reaction = bool(reaction)
        self.prv = ZERO_READING
        self.cur = ZERO_READING
        self.f0: Optional[float] = None    # slider normal force at t = 0 (reaction reference)
        # disk-ramp limiter (ramp_opt 1, 2): the ramp's lowest point (r, angle in the drive
        # frame); read on the plate in the same frame as the slider (switch `disk_model_defects`)
        self.limiter = limiter if (limiter is not None and limiter.ramp_opt != 0) else None
        self.ramp_polar = ramp_polar

    @property
    def is_plate(self) -> bool:
        return isinstance(self.plate, (DiskModel, SupportedDisk))

    @property
    def is_supported(self) -> bool:
        """The plate on its hub / spindle / base model (supp_opt 1-3)."""
        return isinstance(self.plate, SupportedDisk)

    @staticmethod
    def _shifted(r: float, th: float, centre: tuple[float, float]) -> tuple[float, float]:
        """Polar position of (r, th) relative to a moved disk centre."""
        x, y = r * math.cos(th) - centre[0], r * math.sin(th) - centre[1]
        a = math.atan2(y, x)
        return math.hypot(x, y), a + 2.0 * math.pi if a < 0.0 else a

    # -------------------------------------------------------------- slider position
    def slider_position(self, ra: float) -> tuple[float, float]:
        """(r, theta) of the slider on the disk (``dynamic_solver``: sldr_rad, sldr_ang)."""
        c, xa = self.len_c2c, self.xact
        if c > 0.0 and ra > 0.0:
            arg = (c * c + ra * ra - xa * xa) / (2.0 * c * ra)
            ang = math.acos(max(-1.0, min(1.0, arg))) + self.base_ang - self.pi
        else:
            ang = self.base_ang - self.pi
        # the legacy's quadrant logic of ATAN(|y/x|) is atan2 mapped to [0, 2 pi)
        x, y = ra * math.cos(ang), ra * math.sin(ang)
        th = math.atan2(y, x)
        if th < 0.0:
            th += 2.0 * self.pi
        return math.hypot(x, y), th

    # -------------------------------------------------------------- one coarse step
    def advance(self, t_new: float, dt: float, acc_val: float, ra: float, ske: float,
                slider_force: Optional[float] = None) -> DiskReading:
        """Disk step to ``t_new`` under ``acc_val`` (m/s^2); returns the new reading.

        ``slider_force``: total normal force (N) on the slider at the last accepted step
        (used only with ``reaction``)."""
        self.prv = self.cur
        r, th = self.slider_position(ra)
        acc = acc_val * self.shock_scale
        if self.is_supported:
            # docs/numerics.md §11.1: the support model maps the shock direction itself;
            # the ramp is located from the centre of the last step, the slider from the new one
            point = None
            if self.limiter is not None:
                rr, ang = self._shifted(*self.ramp_polar, self.plate.centre(t_new - dt))
                point = (rr, self.plate.reading_angle(ang, t_new) % (2.0 * math.pi))
            ramp = self.plate.step(dt, acc_val, None, limiter=self.limiter, ramp_point=point,
                                   t=t_new)
            rs, ths = self._shifted(r, th, self.plate.centre(t_new))
            d = disk_under_slider(self.plate, rs, ths, t_new, ske)
        elif self.is_plate:
            ext = None
            if self.reaction and slider_force is not None:
                if self.f0 is None:
                    self.f0 = float(slider_force)
                ext = self._point_load(r, th, float(slider_force) - self.f0)
            point = None
            if self.limiter is not None:
                rr, ang = self.ramp_polar
                point = (rr, self.plate.reading_angle(ang, t_new) % (2.0 * math.pi))
            ramp = self.plate.step(dt, acc, ext, limiter=self.limiter, ramp_point=point)
            d = disk_under_slider(self.plate, r, th, t_new, ske)
        else:
            self.plate.step(dt, acc)
            d = disk_under_slider_v51(self.plate, r, ske)
            ramp = 0.0
        self.cur = DiskReading(d.w, d.d_rad, d.d_ang, d.slope_x, d.slope_y, ramp)
        return self.cur

    def fine(self, ksub: int, nsub: int, ske: float) -> DiskReading:
        """Sub-step ``ksub`` (1..nsub) of a fine-stepped interval (``intrp_disk_atd``)."""
        p, c = self.prv, self.cur
        f = float(nsub)
        vals = [pv + ((cv - pv) / f) * float(ksub)
                for pv, cv in ((p.w, c.w), (p.d_rad, c.d_rad), (p.d_ang, c.d_ang))]
        return DiskReading(*vals, ramp=c.ramp).at_skew(ske)   # ramp_cntf keeps its coarse value

    def _point_load(self, r: float, theta: float, force: float) -> np.ndarray:
        """Consistent nodal load of a point force (N, along +w: away from the slider)."""
        pl = self.plate
        i, j, a, b = pl.locate(r, theta)
        s = shape_functions(a, b, pl.drad, pl.dang)
        f = np.zeros(pl.ndof)
        np.add.at(f, pl.element_dofs(i, j), s["N"] * force)
        return f


def _station_disk(case, deck) -> tuple[StationDisk, str]:
    """The v5.1 disk: from the disk matrices read with the case (disk_*.txt) when
    present, else Table 6.1."""
    from ..io.disk_files import DISK_FILES
    mats = getattr(case, "disk_matrices", None)
    d51 = deck.disk51
    if mats is not None:
        st = d51.stations
        if len(st) < 3:
            raise InputError(case.deck_path, deck.line_of("disk51.idmod"),
                             "the disk model needs at least 3 radial stations (nsnodes)",
                             field="nsnodes")
        rows = []
        for k, s in enumerate(st):
            for name in ("zdof", "rotx", "roty"):
                v = int(getattr(s, name))
                if v < 0 or v > mats.n or (name == "zdof" and v == 0):
                    raise InputError(case.deck_path, deck.line_of(f"disk51.stations[{k}].{name}"),
                                     f"station {k + 1}: {name} = {v} outside 1..{mats.n}",
                                     field=name)
            rows.append((s.zdof, s.rotx, s.roty))
        zd = np.array([r[0] for r in rows]) - 1
        # The station radius is the x coordinate (mm) of the node of its z DOF
        # ("radial stations on the x axis"); the matrices are taken as already
        # constrained at the clamp (no DOF is held at zero here).
        radius = np.abs(mats.coords[zd, 0]) * 1e-3
        disk = station_disk_from_files(mats.mass, mats.stiffness, mats.dof_type, rows,
                                       station_r=radius)
        return disk, "v5.1 disk matrices " + ", ".join(DISK_FILES)
    return axisymmetric_plate(TABLE_6_1), "built-in Table 6.1 disk (no disk_*.txt)"


def build_disk_coupling(case, deck, profile: NumericsProfile, *, xact: float, len_c2c: float,
                        base_ang: float, shock_dir, reaction: bool = False):
    """The :class:`DiskCoupling` of a run, or ``None`` when the disk is not modelled.

    Returns ``(coupling, note)``; ``note`` says which disk was built (run log)."""
    if not disk_is_modelled(deck):
        return None, ""
    if reaction and profile.disk_model_defects:
        raise InputError(case.deck_path if case is not None else None, None,
                         "the slider reaction on the disk is an option of the corrected profile "
                         "(the legacy disk model is one-way coupled)", field="disk_reaction")
    dz = float(shock_dir[2]) if np.isfinite(shock_dir[2]) else 1.0
    if getattr(deck.source, "dialect", "6.4") == "5.1":
        plate, note = _station_disk(case, deck)
        # v5.1: the shock is along +z in G (docs/file-formats.md §3, shock menu)
        return DiskCoupling(plate, profile, xact=xact, len_c2c=len_c2c, base_ang=base_ang,
                            shock_dir_z=1.0, reaction=False), note
    supp = int(deck.support.supp_opt)
    if supp >= 1 and reaction:
        raise InputError(case.deck_path if case is not None else None, None,
                         "the slider reaction on the disk is not available with the disk "
                         "supports (supp_opt 1-3)", field="disk_reaction")
    limiter, ramp_polar, note = None, None, ""
    if int(deck.ramp.ramp_opt) != 0:
        from ..structure.ramp import DiskRampLimiter
        from ..structure.shock import drive_triangle
        limiter = DiskRampLimiter(int(deck.ramp.ramp_opt), float(deck.ramp.ramp_clrnc))
        tri = drive_triangle(float(deck.problem.ra), float(xact), float(deck.actuator.skeID),
                             base_ang, float(deck.ramp.x_ramp), float(deck.ramp.tht_ramp),
                             profile)
        ramp_polar = (tri.ramp_rad, tri.ramp_ang)
        note = (f", disk-ramp limiter ramp_opt = {limiter.ramp_opt} at r = {tri.ramp_rad:.6g} m, "
                f"clearance {limiter.clearance:g} m")
    params: DiskParams = disk_params_from_deck(deck)
    plate = DiskModel(params, profile)
    if supp >= 1:
        bodies = getattr(case, "support_matrices", None) or {}
        plate = SupportedDisk(plate, bodies, support_layout_from_deck(deck),
                              np.nan_to_num(np.asarray(shock_dir, dtype=float)))
        note = (f", on the {('', 'rotating hub', 'spindle motor', 'full drive')[supp]} "
                f"(supp_opt = {supp}, {plate.n} DOFs)") + note
    return DiskCoupling(plate, profile, xact=xact, len_c2c=len_c2c, base_ang=base_ang,
                        shock_dir_z=dz, reaction=reaction, limiter=limiter,
                        ramp_polar=ramp_polar), (
        f"annular plate disk {params.n_rad} x {params.n_ang} elements (disk_opt = 1)" + note)


def slider_normal_force(forces) -> float:
    """Total normal force (N) of a :class:`~.state.ForceSet` on the slider: air bearing,
    asperity contact, impact, intermolecular and electrostatic (the F_z of
    docs/numerics.md §9.5)."""
    return float(forces.abs.f + forces.asperity.force + forces.impact.force + forces.imf.force
                 + forces.elec.force)


def disk_step(coupling: DiskCoupling, st, t_new: float, dt: float, acc_val: float,
              bearing) -> DiskReading:
    """docs/numerics.md §12.2 item 2: the coarse disk step of the stepper (``bearing``: the
    current bearing numbers, radius ``ra`` and internal skew ``ske``)."""
    force = slider_normal_force(st.forces) if coupling.reaction else None
    return coupling.advance(t_new, dt, acc_val, float(bearing.ra), float(bearing.ske), force)


def shock_row(t: float, acc_val: float, d: DiskReading, profile: NumericsProfile) -> tuple:
    """One v5.1 ``shock.dat`` row: t; acceleration (G); disk z displacement (mm); disk
    "roll" (rad); disk "pitch" (rad).

    Column meanings (docs/file-formats.md §3 gives the column names only): the
    acceleration is -acc_val / 9.81 (the applied acceleration in G, positive for a positive input G, as
    disk_atd.dat column 2 is in m/s^2); the disk z displacement is w_trn in mm (along
    the slider's +z, i.e. towards the slider, the sign disk_atd.dat uses); "roll" is the
    slope along the suspension y axis (Dw_y_susp, it adds to the slider roll hy) and
    "pitch" the slope along x (Dw_x_susp, it adds to hx0).
    """
    from ..structure.shock import gravity
    return (t, -acc_val / gravity(profile), d.w * 1.0e3, d.slope_y, d.slope_x)
