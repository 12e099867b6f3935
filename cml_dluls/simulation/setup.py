"""Pre-processing of a run: everything built once before the time loop.

docs/numerics.md §1 (program flow, steps 2-12), §2 (units and air properties), §5
(grid) and §12.1 (t = 0).  :func:`build_model` turns a read
:class:`~cml_dluls.case.Case` into a :class:`Model`: the slider geometry on the final
(sectioned / snapped / adapted) grid, the air bearing on that grid, the suspension with
its static deflection and ``susp_0`` state, actuator, shock and contact parameters, and
the steady pressure at t = 0.

The model holds internal units only (docs/numerics.md §2: lengths / L, heights / h_m,
SI forces; the suspension in mm/mN): the deck's values the time loop needs are converted
once here (:mod:`cml_dluls.units`) into small frozen parameter sets
(:class:`SurfaceForceParams`, :class:`DriveGeometry`, :class:`OutputParams`); the model
does not carry the deck.  It is read-only during the run; the time-varying quantities
live in :mod:`.state`.  Nothing here opens a file: the case holds everything read.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..airbearing.bearing import BearingConditions
from ..airbearing.flow_factors import FlowModel
from ..airbearing.fv.bearing_fv import FVAirBearing
from ..airbearing.fv.reynolds import ReynoldsSettings
from ..airbearing.interface import AirBearing
from ..airbearing.types import Attitude
from ..contact.asperity import AsperityParams, ContactZone
from ..contact.fe_impact import FEImpactModel
from ..contact.impact import BulkImpactModel
from ..errors import InputError
from ..geometry.grid import (Grid, GridControls, build_grid, controls_from_geometry,
                             grid_from_saved)
from ..geometry.rails import prepare_geometry
from ..geometry.recess import face_recesses, node_recess, point_recess
from ..geometry.topography import Topography, surfaces_from_deck
from ..io.outputs import OutputOptions
from ..profiles import NumericsProfile
from ..structure.actuator import ActuatorParams, ActuatorState, initial_actuator_state
from ..structure.from_deck import (actuator_params_from_deck, base_angle_rad,
                                   initial_attitude_from_deck, shock_params_from_deck,
                                   suspension_params_from_deck)
from ..structure.shock import PI_SINGLE, ShockParams, actuator_centre_distance, normalised_direction
from ..structure.suspension import InitialState, SuspensionModel
from ..units import HM, height_nd, length_nd, ms_to_s
from .disk_coupling import build_disk_coupling, disk_is_modelled

__all__ = ["Model", "SurfaceForceParams", "DriveGeometry", "OutputParams", "build_model",
           "air_properties", "surfaces_from_case", "HM", "AIR_BEARINGS"]

AIR_BEARINGS = ("fv", "fe")
#: Reynolds solver of the pre-processing steady solves (the adaptive grid depends on it)
PREPROCESS_SOLVER = "legacy"


def air_properties(deck, profile: NumericsProfile) -> tuple[float, float, float]:
    """(p0 Pa, mean free path m, viscosity Pa s) of docs/numerics.md §2.3.

    |halt| > 1 m: standard atmosphere at the altitude for p0, the user temperature
    for the mean free path and Sutherland's viscosity (pi and 110.4 are
    single-precision literals in the legacy, docs/numerics.md §14); otherwise the deck
    values.
    """
    a, halt = deck.air, deck.problem.halt
    if abs(halt) <= 1.0:
        return float(a.p00), float(a.al0), float(a.amu0)
    single = profile.single_precision_literals
    pi = PI_SINGLE if single else math.pi
    c110 = float(np.float32(110.4)) if single else 110.4
    tstd = 288.15 - 0.0065 * halt
    p0 = 101325.0 * (tstd / 288.15) ** 5.25588
    tk = a.tempCel + 273.15
    dm, na, rgas = 3.65e-10, 6.02213e23, 8.31432
    mfp = rgas * tk / (math.sqrt(2.0) * pi * dm * dm * na * p0)
    mu = 1.458e-6 * tk ** 1.5 / (tk + c110)
    return p0, mfp, mu


@dataclass(frozen=True)
class SurfaceForceParams:
    """Intermolecular and electrostatic forces (docs/numerics.md §8.2-§8.3), SI.

    ``imf``: the intermolecular force is on (``imf_opt = 1``); ``hamaker_a``,
    ``hamaker_b`` the Hamaker constants (J); ``potential`` the slider-disk potential (V).
    """

    imf: bool
    hamaker_a: float
    hamaker_b: float
    potential: float

    @classmethod
    def from_deck(cls, deck) -> "SurfaceForceParams":
        m = deck.imf
        return cls(imf=m.imf_opt == 1, hamaker_a=float(m.ahc), hamaker_b=float(m.bhc),
                   potential=float(m.elecpot))


@dataclass(frozen=True)
class DriveGeometry:
    """Where the slider sits in the drive (docs/numerics.md §10): ``xact`` pivot-slider
    distance (m), ``len_c2c`` pivot-disk-centre distance (m, 0 without the disk model
    unless the profile computes it), ``base_ang`` the base angle (rad)."""

    xact: float
    len_c2c: float
    base_ang: float


@dataclass(frozen=True)
class OutputParams:
    """What the output writers need of the deck: ``options`` (which files exist, their
    widths), ``v51`` (a dynamics.def run writes the v5.1 layouts), ``pressure_snapshots``
    (``outp_opt = 1``) and ``pressure_times`` (the four ``toutp`` in s)."""

    options: OutputOptions
    v51: bool
    pressure_snapshots: bool
    pressure_times: tuple

    @classmethod
    def from_deck(cls, deck, n_disk_dofs: int, n_disk_intf_dofs: int = 0,
                  n_fdb_values: int = 0) -> "OutputParams":
        luls = deck.luls
        return cls(options=OutputOptions.from_deck(deck, n_disk_dofs=n_disk_dofs,
                                                   n_disk_intf_dofs=n_disk_intf_dofs,
                                                   n_fdb_values=n_fdb_values),
                   v51=getattr(deck.source, "dialect", "6.4") == "5.1",
                   pressure_snapshots=luls.outp_opt == 1,
                   pressure_times=tuple(ms_to_s(float(v))
                                        for v in (list(luls.toutp) + [0.0] * 4)[:4]))


@dataclass
class Model:
    """Everything fixed during a run (see the module docstring).

    Lengths follow the legacy: in-plane coordinates divided by ``xl``, heights
    in units of ``hm``; the suspension in mm/mN (docs/numerics.md §2.4).
    """

    profile: NumericsProfile
    air_bearing: str
    xl: float
    yl: float
    xg: float
    yg: float
    zg: float
    dt: float
    tf: float
    dtfac: int
    emax: float
    luls_opt: int                 #: 0 flying / shock, 1 load, 2 unload
    grid: Grid
    geom: object
    hxy: np.ndarray
    faces: object
    bearing: AirBearing
    conditions: BearingConditions  #: operating point at t = 0
    susp: SuspensionModel
    init: InitialState
    actuator: ActuatorParams
    actuator0: ActuatorState
    shock: ShockParams
    shock_dir: np.ndarray
    drive: DriveGeometry
    surface: SurfaceForceParams
    friction: float               #: Coulomb coefficient of the contact shear (frcoe)
    asperity: Optional[AsperityParams]
    impact: BulkImpactModel       #: or FEImpactModel under --air-bearing fe
    poi_x: np.ndarray
    poi_y: np.ndarray
    thh: np.ndarray
    attitude0: Attitude           #: attitude of the t = 0 steady solve
    p0_steady: np.ndarray         #: steady pressure at t = 0 (reyneq(1))
    initial_residual: float
    write_mesh: bool
    omega: float                  #: disk speed at t = 0 (0 when rpm = 0, docs/numerics.md §12.1)
    output: OutputParams
    hm: float = HM
    warnings: list = field(default_factory=list)
    #: the disk in the loop (:class:`~.disk_coupling.DiskCoupling`) or None (docs/numerics.md §11)
    disk: Optional[object] = None
    #: disk topography / slider roughness on the grid (docs/numerics.md §4.5) or None when
    #: the deck has none (then every film height is exactly the one without a floor)
    topography: Optional[Topography] = None
    #: the FE film's mesh options (``--fe-mesh``), a ready FE mesh, or None: the default mesh
    fe_mesh: Optional[object] = None


def surfaces_from_case(case, profile: NumericsProfile):
    """Disk and slider surfaces of the case (docs/numerics.md §4.5) from the deck rows and
    the profile files read with the case (``wave.def``, ``wN.dat``, ``aN.dat``,
    docs/file-formats.md); (None, None, notes) when the deck has no topography,
    roughness, track profile or flutter.  ``notes``: warnings for the run log.

    Every type-4 profile keeps its own point count (the legacy keeps one count per kind,
    the last file read); differing counts are reported, since the legacy program would
    mishandle them."""
    deck = case.deck
    t, r = deck.topography, deck.roughness
    if not (t.waves or t.zones or t.asperities or r.waves or r.asperities
            or deck.track.inwave != 0 or deck.flutter.kft != 0):
        return None, None, []
    waves, asps = case.wave_profiles, case.asperity_profiles
    disk, slider = surfaces_from_deck(deck, wave_files=waves, asperity_files=asps,
                                      track_file=case.track_profile, profile=profile, hm=HM)
    notes = []
    for kind, files in (("w", waves), ("a", asps)):
        counts = {n: len(f.r) for n, f in files.items()}
        if len(set(counts.values())) > 1:
            notes.append(f"type-4 profiles {', '.join(f'{kind}{n}.dat' for n in counts)} have "
                         f"different point counts {sorted(set(counts.values()))}: each is used "
                         "with its own count (the legacy program uses the last file's count "
                         "for all of them)")
    if disk.active or slider.active:
        return disk, slider, notes
    return None, None, notes


def _topography_on(grid, disk, slider, *, xg, yg, yl, profile, tout, initial=None):
    if disk is None:
        return None
    init = initial if initial is not None and initial.x.size == grid.x.size \
        and initial.y.size == grid.y.size else None
    return Topography.on_grid(disk, slider, grid.x, grid.y, xg=xg, yg=yg, yl=yl,
                              initial_x=None if init is None else init.x,
                              initial_y=None if init is None else init.y,
                              profile=profile, tout=tout)


def _floor_t0(topo, bearing: AirBearing):
    """hfloor − hsad at t = 0, dfx = 0 (docs/numerics.md §12.1: the pre-processing
    get_toth), or None."""
    if topo is None:
        return None
    b = bearing.numbers
    xl = bearing.conditions.xl
    return bearing.film_floor(topo, topo.node_floor(0.0, 0.0, b.ra / xl, b.ske), 0.0, 0.0,
                              b.ra / xl, b.ske)


def _reynolds_settings(deck, profile, mfp, solver) -> ReynoldsSettings:
    s = deck.solution
    return ReynoldsSettings(flow=FlowModel.from_mean_free_path(s.iqpo, mfp, HM), idisc=s.idisc,
                            akmax=s.akmax, solver=solver, profile=profile)


def build_model(case, profile: NumericsProfile, *, air_bearing: str = "fv",
                tf: Optional[float] = None, solver: Optional[str] = None,
                disk_reaction: bool = False, fe_mesh=None) -> Model:
    """Pre-process ``case`` (docs/numerics.md §1 steps 2-12, §12.1 items 1-3).

    ``solver``: the Reynolds solver of the time loop (``"legacy"`` or ``"newton"``;
    default None: the profile's choice, see
    :class:`~cml_dluls.airbearing.fv.reynolds.ReynoldsSettings`).
    The pre-processing steady solve before adaptation always uses the legacy iteration,
    so the adapted grid reproduces the legacy x.dat/y.dat in every profile (the grid
    depends on the O(akmax) details of the converged pressure).
    ``fe_mesh``: the FE film's :class:`~cml_dluls.airbearing.fe.mesh.MeshOptions` under
    ``air_bearing="fe"``, or a ready :class:`~cml_dluls.airbearing.fe.mesh.FEMesh` of the
    slider (e.g. one refined by :func:`~cml_dluls.airbearing.fe.refine.adapt_forward`); None:
    the default dense-edge mesh of the time loop.
    """
    if air_bearing not in AIR_BEARINGS:
        raise InputError(None, None, f"unknown air bearing {air_bearing!r} (fv, fe)",
                         field="--air-bearing")
    if fe_mesh is not None and air_bearing != "fe":
        raise InputError(None, None, "--fe-mesh sets the FE film's mesh: it needs --air-bearing fe",
                         field="--fe-mesh")
    deck = case.deck
    disk_surface, slider_surface, topo_notes = surfaces_from_case(case, profile)
    pr = deck.problem
    xl, yl, xg, yg, zg = float(pr.xl), float(pr.yl), float(pr.xg), float(pr.yg), float(pr.zg)
    p0, mfp, amu = air_properties(deck, profile)
    loop_settings = _reynolds_settings(deck, profile, mfp, solver)

    # ---- geometry and grid (docs/numerics.md §1 steps 5-9)
    geom = prepare_geometry(case.rail, xl=xl, yl=yl, profile=profile)
    controls = GridControls.from_deck(deck, xt=geom.xt)
    rail_ctrl = controls_from_geometry(geom, yl=controls.yl)
    old = None
    if deck.grid.ioldgrid == 1:
        old = grid_from_saved(case.grid, deck.grid.nx, deck.grid.ny, profile, deck)

    act = actuator_params_from_deck(deck)
    act0 = initial_actuator_state(act, profile)
    omega_ref = act.initial_omega()            # squeeze-number reference (docs/numerics.md §2.2)
    omega = 0.0 if pr.rpm == 0.0 else omega_ref        # docs/numerics.md §12.1 item 2
    conditions = BearingConditions(
        omega=omega, ra=float(pr.ra), ske=act.ske_init, xg=xg, yl=yl, xl=xl, amu=amu, p0=p0,
        hm=HM, iact=int(deck.actuator.iact), xact=float(deck.actuator.xact),
        dact=float(deck.actuator.dact), vact=float(deck.actuator.vact), ra_init=float(pr.ra),
        ske_init=act.ske_init, ra_if=float(pr.ra_if), ra_of=float(pr.ra_of))

    # initial attitude of the deck (docs/numerics.md §3)
    ia = initial_attitude_from_deck(deck)
    hmin_in = height_nd(deck.initial.hm)
    att_in = Attitude(hmin_in, ia.hx0, ia.hy)

    pre_settings = _reynolds_settings(deck, profile, mfp, PREPROCESS_SOLVER)

    def bearing_on(g: Grid, settings: ReynoldsSettings) -> FVAirBearing:
        hxy = node_recess(geom, g.x, g.y)
        faces = face_recesses(geom, g.x, g.y)
        return FVAirBearing(g.x, g.y, hxy, faces, conditions, settings, omega0=omega_ref,
                            zg=zg, igp1=bool(getattr(g, "igp1", 0)))

    def solve_steady(g: Grid, p_guess):
        b = bearing_on(g, pre_settings)
        topo_g = _topography_on(g, disk_surface, slider_surface, xg=xg, yg=yg, yl=yl,
                                profile=profile, tout=deck.topography.tout)
        clr = b.clearance(att_in, _floor_t0(topo_g, b))
        if clr.crash:
            raise InputError(case.deck_path, deck.line_of("initial.hm"),
                             "the initial attitude puts the slider into the disk (crash at t = 0)",
                             field="hm")
        return b.solve_steady(att_in, p_guess, clearance=clr).p

    build = build_grid(controls, rail_ctrl, solve_steady if omega != 0.0 else None, old=old,
                       profile=profile)
    grid = build.grid
    # slider roughness: legacy keeps the values of the grid before adaptation
    # (docs/numerics.md, switch `roughness_not_regridded`)
    topography = _topography_on(grid, disk_surface, slider_surface, xg=xg, yg=yg, yl=yl,
                                profile=profile, tout=deck.topography.tout,
                                initial=build.initial_grid)

    # ---- suspension (docs/numerics.md §1 step 11, §9)
    sp = suspension_params_from_deck(deck)
    susp = SuspensionModel(case.suspension, sp, profile)
    init = susp.initial_state(ia, vact=act0.vact, aact=0.0, dact=act0.dact)

    # ---- the air bearing of the time loop and the steady state at t = 0
    bearing: AirBearing = bearing_on(grid, loop_settings)
    fv_bearing = bearing
    if air_bearing == "fe":
        # the SUPG finite-element film on a conforming mesh; the FV grid stays for the
        # clearance, contact and output quantities (cml_dluls.airbearing.fe.air_bearing)
        from ..airbearing.fe.air_bearing import FEAirBearing
        from ..airbearing.fe.mesh import FEMesh
        if fe_mesh is None:
            bearing = FEAirBearing(fv_bearing, geom)
        elif isinstance(fe_mesh, FEMesh):
            if not math.isclose(fe_mesh.yl, geom.yl, rel_tol=1e-6):
                raise InputError("--fe-mesh", None, f"the FE mesh is of a slider of width "
                                 f"W/L = {fe_mesh.yl:.6g}, the deck's slider has W/L = "
                                 f"{geom.yl:.6g}: a mesh of another slider")
            bearing = FEAirBearing(fv_bearing, geom, mesh=fe_mesh)
        else:
            bearing = FEAirBearing(fv_bearing, geom, mesh_options=fe_mesh)
    if deck.grid.iadapt == 1:
        # grid.f adaptive: steady solve on the adapted grid at the input attitude, from the
        # interpolated pressure
        att0, guess = att_in, build.pressure_guess
    else:
        # dynamic_solver: steady solve at the attitude after susp_0 (hmin kept,
        # docs/numerics.md §13)
        att0 = Attitude(hmin_in, init.hx0, init.hy)
        guess = None
    clr0 = bearing.clearance(att0, _floor_t0(topography, bearing))
    if clr0.crash:
        raise InputError(case.deck_path, deck.line_of("initial.hm"),
                         "the initial attitude puts the slider into the disk (crash at t = 0)",
                         field="hm")
    if air_bearing == "fe":
        pre_bearing = bearing
    else:
        pre_bearing = (bearing_on(grid, pre_settings) if loop_settings.solver != PREPROCESS_SOLVER
                       else bearing)
    if omega != 0.0:
        st0 = pre_bearing.solve_steady(att0, guess, clearance=clr0)
        p_steady, res0 = st0.p, st0.residual
    else:
        p_steady, res0 = np.ones((grid.nx, grid.ny)), 0.0

    shock = shock_params_from_deck(deck, case.shock_table)
    base_ang = base_angle_rad(deck, PI_SINGLE if profile.single_precision_literals else math.pi)
    len_c2c = actuator_centre_distance(disk_is_modelled(deck), int(deck.luls.luls_opt),
                                       float(pr.ra), float(deck.actuator.xact),
                                       float(deck.actuator.skeID), profile)
    c = deck.contact
    asperity = None
    if c.icmod in (1, 2) and c.zones:
        asperity = AsperityParams(
            model=int(c.icmod),
            zones=tuple(ContactZone(z.rcts, z.rcte, z.rsikm, z.ceta, z.rasper, z.gldht)
                        for z in c.zones),
            youngs_modulus=float(c.eyoung), friction=float(c.frcoe),
            yield_coefficient=1.282 + 1.158 * float(c.pratio), yield_strength=float(c.ydst))
    impact = BulkImpactModel(float(c.eyoung), float(c.pratio), profile,
                             source=(getattr(deck.source, "path", None), deck.line_of("contact.eyoung")))
    if air_bearing == "fe":
        # the boundary-element impact model on the FE nodes (cml_dluls.contact.fe_impact)
        impact = FEImpactModel(bearing.mesh.nodes, bearing.node_areas, float(c.eyoung),
                               float(c.pratio), fallback=impact, source=impact.source)

    rail = case.rail
    poi_x = length_nd(np.asarray(rail.poi_x[:4], float), xl)
    poi_y = length_nd(np.asarray(rail.poi_y[:4], float), xl)
    thh = np.asarray(point_recess(geom, poi_x, poi_y), float)

    shock_dir = normalised_direction((shock.direction), profile)
    disk, _disk_note = build_disk_coupling(case, deck, profile, xact=float(deck.actuator.xact),
                                          len_c2c=len_c2c, base_ang=base_ang,
                                          shock_dir=shock_dir, reaction=disk_reaction)
    warnings = list(getattr(case, "warnings", [])) + topo_notes
    t_final = float(pr.tf if tf is None else tf)
    n_disk = int(getattr(getattr(disk, "plate", None), "ndof", 0) or 0)
    n_intf = n_fdb = 0
    if disk is not None and disk.is_supported:      # disk_intf.dat / w_FDB.dat row lengths
        n_intf = len(disk.plate.layout.intf)
        n_fdb = int(disk.plate.bearing_displacements().size)
    return Model(profile=profile, air_bearing=air_bearing, xl=xl, yl=yl, xg=xg, yg=yg, zg=zg,
                 dt=float(pr.dt), tf=t_final, dtfac=int(deck.suspension.i_dtfac),
                 emax=float(deck.solution.emax), luls_opt=int(deck.luls.luls_opt), grid=grid,
                 geom=geom, hxy=fv_bearing.hxy, faces=fv_bearing.faces, bearing=bearing,
                 conditions=conditions, susp=susp, init=init, actuator=act, actuator0=act0,
                 shock=shock, shock_dir=normalised_direction((shock.direction), profile),
                 drive=DriveGeometry(float(deck.actuator.xact), len_c2c, base_ang),
                 surface=SurfaceForceParams.from_deck(deck),
                 friction=float(deck.contact.frcoe), asperity=asperity, impact=impact,
                 poi_x=poi_x, poi_y=poi_y, thh=thh, attitude0=att0, p0_steady=p_steady,
                 initial_residual=float(res0), write_mesh=build.write_mesh, omega=omega,
                 output=OutputParams.from_deck(deck, n_disk, n_intf, n_fdb), warnings=warnings, disk=disk,
                 topography=topography, fe_mesh=fe_mesh)
