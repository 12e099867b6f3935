"""``dynluls.def`` -- the lulshock 6.4 deck (docs/file-formats.md §2).

The layout table :data:`LAYOUT_64` lists every record in the order initws
(init.f) reads them; the shared engine of :mod:`.layout` reads and writes it.
Header lines are positional (their text is ignored, their number must be
exact); a data line with too few values continues on the next record; extra
values are ignored; zero-trip implied-DO lists still consume one record; the
``tout`` line exists only when there are disk waves or asperities.

Beyond what the legacy READs check, the reader rejects values the legacy
program would misuse (each an InputError naming the line and the field):

* unknown option values (``iqpo`` outside 0-5, ``luls_opt`` outside 0-2, ...).
  Decision: ``idisc`` outside 1-5 and ``shk_mod`` outside 0-5 are rejected,
  although the legacy code silently maps them to the power law and to "no
  shock" (docs/file-formats.md §2.4, §2.16), because such a value is almost
  always a typo;
* counts outside the fixed legacy arrays (:mod:`.checks`): nsx, nsy <= 49,
  ncz <= 5, i_nocele <= 9, nx, ny <= 1001;
* DOF indices outside 1..i_suspsize, slider DOFs not consecutive
  (docs/file-formats.md §2.17);
* ftype/fatype 4 rows whose file index is not 1..10 (docs/file-formats.md §2.7);
* NaN values (a legal Fortran real, never a meaningful parameter);
* values outside their physical range (:func:`.checks.check_physics`): a time
  step that is not a finite positive number, a negative viscosity, |skew| >= 90
  deg, the slider outside the flyable band, ... (legal but unusual values are
  warnings).

Decision: a ``/`` that ends a data line early is an InputError (the legacy
READ leaves the remaining items at their previous, uninitialised values).
"""
from __future__ import annotations

from pathlib import Path

from .checks import (B01, MAX_CONTACT_ELEMENTS, MAX_CONTACT_ZONES, MAX_GRID_POINTS, MAX_GRID_SECTIONS,
                     check_deck, check_vectors)
from .compare import lost_fields
from .layout import F, H, Line, Rows, Vec, When, read_layout, write_layout
from .schema import (AccelPoint, BaseInterfaceNode, BearingNode, ContactElement, ContactZoneMenu, Deck,
                     DiskAsperity, DiskInterfaceRow, DiskWave, DiskZone, RampPoint, SliderAsperity,
                     SliderWave, SpeedPoint)


def _row(*names, typ=float, **kw):
    return tuple(F(n, typ, **kw) for n in names)


def _fdb_block(path: str, title: str):
    return (H(title),) + tuple(
        Line(tuple(F(f"spindle.{path}[{i}][{j}]", float, name=f"{path}({i + 1},{j + 1})") for j in range(3)))
        for i in range(3))


#: The 6.4 layout: every record of dynluls.def, with the header texts cml-dluls writes
#: (the comments name the sections of docs/file-formats.md).
LAYOUT_64 = (
    H("CML dynamic load/unload/shock simulator input (dynluls.def)"),
    # §2.1 problem definition
    H("*** Problem definition: xl(m) yl/xl xg/xl yg/xl zg/xl"),
    Line((F("problem.xl", lo=0.0), F("problem.yl"), F("problem.xg"), F("problem.yg"), F("problem.zg"))),
    H("f0(kg) xf0 yf0 (xf0,yf0 overwritten by xg,yg)"),
    Line((F("problem.f0"), F("problem.xf0"), F("problem.yf0"))),
    H("altitude(m) rpm dt(s) tf(s)"),
    Line((F("problem.halt"), F("problem.rpm"), F("problem.dt"), F("problem.tf"))),
    H("ra(m) ra_if(m) ra_of(m)"),
    Line((F("problem.ra"), F("problem.ra_if"), F("problem.ra_of"))),
    # §2.2 actuator
    H("*** Suspension / actuator"),
    H("iact xact(m) dact(rad) vact(rad/s) skew(deg,IDEMA)"),
    Line((F("actuator.iact", int, choices=B01), F("actuator.xact"), F("actuator.dact"),
          F("actuator.vact"), F("actuator.skeID"))),
    # §2.3 initial condition
    H("*** Initial condition"),
    H("hm(m) pitch(rad) roll(rad,IDEMA) xdisp(m) ydisp(m) yaw(rad)"),
    Line((F("initial.hm"), F("initial.hp"), F("initial.hsID"), F("initial.xdisp"),
          F("initial.ydisp"), F("initial.zang"))),
    # §2.4 solution control
    H("*** Solution control"),
    H("iqpo akmax emax idisc"),
    Line((F("solution.iqpo", int, choices=(0, 1, 2, 3, 4, 5)), F("solution.akmax"), F("solution.emax"),
          F("solution.idisc", int, choices=(1, 2, 3, 4, 5)))),
    # §2.5 grid control
    H("*** Grid control"),
    H("iadapt isymmetry ioldgrid nx ny nsx nsy"),
    Line((F("grid.iadapt", int, choices=B01), F("grid.isymmetry", int, choices=B01),
          F("grid.ioldgrid", int, choices=B01),
          F("grid.nx", int, lo=2, hi=MAX_GRID_POINTS), F("grid.ny", int, lo=2, hi=MAX_GRID_POINTS),
          F("grid.nsx", int, lo=1, hi=MAX_GRID_SECTIONS), F("grid.nsy", int, lo=1, hi=MAX_GRID_SECTIONS))),
    H("xnt(i),i=2,nsx"),
    Vec("grid.xnt", float, "xnt", lambda d: d.grid.nsx - 1),
    H("nxt(i),i=2,nsx"),
    Vec("grid.nxt", int, "nxt", lambda d: d.grid.nsx - 1, lo=1),
    H("dxr(i),i=1,nsx"),
    Vec("grid.dxr", float, "dxr", lambda d: d.grid.nsx),
    H("ynt(i),i=2,nsy"),
    Vec("grid.ynt", float, "ynt", lambda d: d.grid.nsy - 1),
    H("nyt(i),i=2,nsy"),
    Vec("grid.nyt", int, "nyt", lambda d: d.grid.nsy - 1, lo=1),
    H("dyr(i),i=1,nsy"),
    Vec("grid.dyr", float, "dyr", lambda d: d.grid.nsy),
    H("difmax decay ipmax"),
    Line((F("grid.difmax"), F("grid.decay"), F("grid.ipmax", int, choices=B01))),
    # §2.6 track profile
    H("*** Measured track profile"),
    H("inwave nfx dfinit"),
    Line((F("track.inwave", int), F("track.nfx", int, lo=0), F("track.dfinit"))),
    # §2.7 disk topography
    H("*** Disk topography"),
    H("nf_wave nf_zone nf_asper"),
    Line((F("topography.waves", int, name="nf_wave", count=True),
          F("topography.zones", int, name="nf_zone", count=True),
          F("topography.asperities", int, name="nf_asper", count=True))),
    H("waves: ftype fmag fang fxwlth fywlth fxdm fydm fras frae"),
    Rows("topography.waves", DiskWave,
         (F("ftype", choices=(0.0, 1.0, 2.0, 3.0, 4.0)),) + _row("fmag", "fang", "fxwlth", "fywlth",
                                                                   "fxdm", "fydm", "fras", "frae")),
    H("zones: frp1 fht1 frp2 fht2 frp3 fht3"),
    Rows("topography.zones", DiskZone, _row("frp1", "fht1", "frp2", "fht2", "frp3", "fht3")),
    H("asperities: fatype famag faang fxloc fyloc faxdm faydm"),
    Rows("topography.asperities", DiskAsperity,
         (F("fatype", choices=(0.0, 1.0, 2.0, 3.0, 4.0)),) + _row("famag", "faang", "fxloc", "fyloc",
                                                                    "faxdm", "faydm")),
    When(lambda d: bool(d.topography.waves or d.topography.asperities),
         (Line((F("topography.tout[0]", name="tout1"), F("topography.tout[1]", name="tout2"),
                F("topography.tout[2]", name="tout3"))),)),
    # §2.8 slider roughness
    H("*** Slider roughness"),
    H("ns_wave ns_asper"),
    Line((F("roughness.waves", int, name="ns_wave", count=True),
          F("roughness.asperities", int, name="ns_asper", count=True))),
    H("waves: stype smag sang sxwlth sywlth sxdm sydm"),
    Rows("roughness.waves", SliderWave,
         (F("stype", choices=(0.0, 1.0, 2.0, 3.0)),) + _row("smag", "sang", "sxwlth", "sywlth", "sxdm", "sydm")),
    H("asperities: satype samag saang sxloc syloc saxdm saydm"),
    Rows("roughness.asperities", SliderAsperity,
         (F("satype", choices=(0.0, 1.0, 2.0, 3.0)),) + _row("samag", "saang", "sxloc", "syloc",
                                                               "saxdm", "saydm")),
    # §2.9 track accessing
    H("*** Track accessing (actuator angular-acceleration profile)"),
    H("nap"),
    Line((F("track_access.points", int, name="nap", count=True),)),
    H("t(s) aact(rad/s^2)"),
    Rows("track_access.points", AccelPoint, _row("t", "aact")),
    # §2.10 start/stop
    H("*** Slider start/stop"),
    H("nsp"),
    Line((F("start_stop.points", int, name="nsp", count=True),)),
    H("t(s) rpm"),
    Rows("start_stop.points", SpeedPoint, _row("t", "rpm")),
    # §2.11 flutter
    H("*** Disk sinusoidal flutter"),
    H("kft ft_ts(s) ft_tf(s) ft_freq(Hz) ft_mag(m)"),
    Line((F("flutter.kft", int), F("flutter.ft_ts"), F("flutter.ft_tf"), F("flutter.ft_omg"),
          F("flutter.ft_mag"))),
    # §2.12 air
    H("*** Air parameters"),
    H("p0(Pa) mfp(m) viscosity(Ns/m^2) temperature(C)"),
    Line((F("air.p00"), F("air.al0"), F("air.amu0"), F("air.tempCel"))),
    # §2.13 intermolecular
    H("*** Intermolecular forces"),
    H("imf_opt ahc(J) bhc(Jm^6) elecpot(V)"),
    Line((F("imf.imf_opt", int, choices=B01), F("imf.ahc"), F("imf.bhc"), F("imf.elecpot"))),
    # §2.14 contact
    H("*** Contact"),
    H("icmod eyoung(Pa) yield(Pa) poisson frcoe"),
    Line((F("contact.icmod", int, choices=(0, 1, 2)), F("contact.eyoung"), F("contact.ydst"),
          F("contact.pratio"), F("contact.frcoe"))),
    H("ncz"),
    Line((F("contact.zones", int, name="ncz", count=True, hi=MAX_CONTACT_ZONES),)),
    H("sigma(m) eta(1/m^2) R(m) r_start(m) r_end(m) glide(m)"),
    Rows("contact.zones", ContactZoneMenu, _row("rsikm", "ceta", "rasper", "rcts", "rcte", "gldht")),
    # §2.15 load / unload
    H("*** Load / unload"),
    H("luls_opt outp_opt toutp1..4(ms)"),
    Line((F("luls.luls_opt", int, choices=(0, 1, 2)), F("luls.outp_opt", int),
          F("luls.toutp[0]", name="toutp(1)"), F("luls.toutp[1]", name="toutp(2)"),
          F("luls.toutp[2]", name="toutp(3)"), F("luls.toutp[3]", name="toutp(4)"))),
    # §2.16 shock
    H("*** Shock"),
    H("shk_mod dirx diry dirz T_st(s) T_sh(s) amp(G) T_cnst(s)"),
    Line((F("shock.shk_mod", int, choices=(0, 1, 2, 3, 4, 5)), F("shock.sx"), F("shock.sy"), F("shock.sz"),
          F("shock.T_st"), F("shock.T_sh"), F("shock.acc_amp"), F("shock.T_cnst"))),
    # §2.17 suspension model
    H("*** Suspension model"),
    H("i_suspsize i_dtfac pitch_static(rad) roll_static(rad,IDEMA)"),
    Line((F("suspension.i_suspsize", int, lo=1), F("suspension.i_dtfac", int, lo=1),
          F("suspension.cp00"), F("suspension.cr00"))),
    H("DOF: ux uy uz rotx roty rotz tab"),
    Line(tuple(F(f"suspension.{n}", int) for n in ("i_dofux", "i_dofuy", "i_dofuz", "i_dofrotx",
                                                   "i_dofroty", "i_dofrotz", "i_doftab"))),
    H("n_contact flex_x flex_y lb_x lb_y (output DOFs)"),
    Line((F("suspension.elements", int, name="i_nocele", count=True, hi=MAX_CONTACT_ELEMENTS),)
         + tuple(F(f"suspension.{n}", int) for n in ("i_dofflx", "i_doffly", "i_doflbx", "i_doflby"))),
    H("upper_dof lower_dof status gap(mm) preload(mN)"),
    Rows("suspension.elements", ContactElement,
         (F("dofcu", int, name="i_dofcu"), F("dofcd", int, name="i_dofcd"),
          F("constat", int, name="i_constat", choices=B01),
          F("gap", name="f_cedist"), F("preload", name="f_cepl"))),
    H("Newmark beta, gamma/2"),
    Line((F("suspension.susp_nb_1"), F("suspension.susp_nb_2"))),
    H("Rayleigh alpha(1/s) beta(s)"),
    Line((F("suspension.susp_M_damp"), F("suspension.susp_K_damp"))),
    # ramp
    H("*** Ramp"),
    H("ramp_opt ramp_clearance(m)"),
    Line((F("ramp.ramp_opt", int, choices=(0, 1, 2)), F("ramp.ramp_clrnc"))),
    H("x_ramp(m) tht_ramp(deg)"),
    Line((F("ramp.x_ramp"), F("ramp.tht_ramp"))),
    H("nrp"),
    Line((F("ramp.points", int, name="nrp", count=True),)),
    H("-dact(rad) tab_z(mm)"),
    Rows("ramp.points", RampPoint, (F("theta", name="f_rloc1"), F("z", name="f_rloc2"))),
    # §2.18 support system
    H("*** Support system"),
    H("supp_opt data_opt_supp"),
    Line((F("support.supp_opt", int, hi=3), F("support.data_opt_supp", int, choices=B01))),
    # §2.19 disk
    H("*** Disk"),
    H("disk_opt data_opt_disk"),
    Line((F("disk.disk_opt", int, choices=B01), F("disk.data_opt_disk", int, choices=B01))),
    H("ri(m) ro(m) thickness(m)"),
    Line((F("disk.ri_disk"), F("disk.ro_disk"), F("disk.t_disk"))),
    H("E(Pa) nu density(kg/m^3)"),
    Line((F("disk.E_disk"), F("disk.nu_disk"), F("disk.den_disk"))),
    H("n_rad_elem n_ang_elem"),
    Line((F("disk.no_rad_elem", int, lo=0), F("disk.no_ang_elem", int, lo=0))),
    H("Newmark beta, gamma/2"),
    Line((F("disk.disk_nb_1"), F("disk.disk_nb_2"))),
    H("Rayleigh alpha beta"),
    Line((F("disk.disk_M_damp"), F("disk.disk_K_damp"))),
    # §2.20 spindle motor
    H("*** Spindle motor"),
    H("no_hub_dofs no_hsng_dofs"),
    Line((F("spindle.no_hub_dofs", int, lo=0), F("spindle.no_hsng_dofs", int, lo=0))),
    *_fdb_block("k_journal_bottom", "K journal bottom"),
    *_fdb_block("c_journal_bottom", "C journal bottom"),
    *_fdb_block("k_journal_top", "K journal top"),
    *_fdb_block("c_journal_top", "C journal top"),
    *_fdb_block("k_thrust", "K thrust"),
    *_fdb_block("c_thrust", "C thrust"),
    # §2.21 rotor hub
    H("*** Rotor hub"),
    H("no_disk_intf_dofs"),
    Line((F("hub.disk_intf", int, name="no_disk_intf_dofs", count=True),)),
    H("dummy disk_dof1 disk_dof2 hub_dof"),
    Rows("hub.disk_intf", DiskInterfaceRow,
         (F("dummy", plain=True), F("disk_dof1", int), F("disk_dof2", int), F("hub_dof", int))),
    H("no_crcm_node_hub"),
    Line((F("hub.nodes", int, name="no_crcm_node_hub", count=True),)),
    H("ang ljx ljy ljz ujx ujy ujz tx ty tz"),
    Rows("hub.nodes", BearingNode, _row("ang", "ljx", "ljy", "ljz", "ujx", "ujy", "ujz", "tx", "ty", "tz",
                                        typ=int)),
    # §2.22 housing
    H("*** Housing"),
    H("no_crcm_node_hsng"),
    Line((F("housing.nodes", int, name="no_crcm_node_hsng", count=True),)),
    H("ang ljx ljy ljz ujx ujy ujz tx ty tz"),
    Rows("housing.nodes", BearingNode, _row("ang", "ljx", "ljy", "ljz", "ujx", "ujy", "ujz", "tx", "ty",
                                            "tz", typ=int)),
    # §2.23 base plate
    H("*** Base plate"),
    H("no_base_dofs base_ang(deg)"),
    Line((F("base.no_base_dofs", int, lo=0), F("base.base_ang"))),
    H("no_base_intf_node"),
    Line((F("base.nodes", int, name="no_base_intf_node", count=True),)),
    H("ang bx by bz hx hy hz"),
    Rows("base.nodes", BaseInterfaceNode, _row("ang", "bx", "by", "bz", "hx", "hy", "hz", typ=int)),
)

#: Written after the last record (never read: "anything after the last base-plate row").
TRAILER_64 = "*** end\n"


# =========================================================================== API
def parse_dynluls_def(text: str, path: str | Path = "dynluls.def") -> Deck:
    """Parse the text of a dynluls.def (``path`` is used in messages)."""
    deck, _ = read_layout(path, LAYOUT_64, "6.4", check_headers=False, text=text)
    check_deck(deck)
    return deck


def read_dynluls_def(path: str | Path) -> Deck:
    """Read a lulshock 6.4 ``dynluls.def`` into a :class:`Deck` (file units)."""
    deck, _ = read_layout(path, LAYOUT_64, "6.4", check_headers=False)
    check_deck(deck)
    return deck


def format_dynluls_def(deck: Deck) -> str:
    """The text of ``deck`` as a dynluls.def."""
    check_vectors(deck)
    return write_layout(deck, LAYOUT_64) + TRAILER_64


def fields_lost_in_64(deck: Deck) -> list[str]:
    """v5.1-only fields with non-default values that a dynluls.def cannot hold."""
    return lost_fields(deck, lambda pat: not pat.startswith("disk51"))


def write_dynluls_def(deck: Deck, path: str | Path) -> list[str]:
    """Write ``deck`` as a dynluls.def; returns the fields 6.4 cannot hold (v5.1-only)."""
    lost = fields_lost_in_64(deck)
    Path(path).write_text(format_dynluls_def(deck))
    return lost


__all__ = ["LAYOUT_64", "read_dynluls_def", "write_dynluls_def", "parse_dynluls_def",
           "format_dynluls_def", "fields_lost_in_64"]
