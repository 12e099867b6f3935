"""``dynamics.def`` -- the v5.1 deck (docs/file-formats.md §3).

Same engine as ``dynluls.def`` (:mod:`.layout`), another layout table,
:data:`LAYOUT_51`.  v5.1 reading rules on top of the 6.4 ones:

* a menu starts with a title line whose first non-blank character is ``*``
  (checked: a missing or extra line is reported where it shifts a title);
* a header line that names values (its first token is a known value name,
  case-insensitive, units in parentheses and ``/xl`` ignored) must name the
  values of the layout, in order; a header with no recognisable names is
  free text;
* count-controlled lists keep their header line when the count is 0;
* the optional trailing lines (``beta gamma``, ``alpha betad``) and the
  optional ``*** Air`` menu take defaults when absent; the defaults are
  reported in the run log (logger ``cml_dluls.deck``) and in
  ``deck.source.defaults``.

Mapping onto :class:`~cml_dluls.io.deck.Deck` (6.4 units), decisions marked:

* ``gamma`` is the true Newmark gamma; the deck holds ``susp_nb_2 = gamma/2``
  as 6.4 does (exact: a factor 2).
* ``xf0, yf0`` "must equal xg, yg": a different value is an InputError.
* Contact-element rows ``dofcu dofcd constat preload [gap]``: without the
  fifth value the gap is computed from ``coords.txt``; the deck then holds
  :data:`~cml_dluls.io.deck.GAP_FROM_COORDS` (< -10, the 6.4 rule for "from
  the coordinates").  Decision: a written gap below -10 mm means "from the
  coordinates" in both dialects (the same engine rule), so conversion is exact.
* Asperity contact ``icmod gldht sigma eta rasp`` is one zone covering the
  whole disk: ``ContactZoneMenu(sigma, eta, rasp, 0, inf, gldht)``.  Decision:
  with ``icmod = 0`` and the default values of :data:`ASPERITY_DEFAULTS` the
  deck has no zone (``ncz = 0``, as the 6.4 decks of the same case); any other
  values are kept as one zone, so nothing written is lost.
* ``I_ey, I_ydst`` are ``eyoung, ydst`` (Poisson ratio defaults to 0.3,
  friction to 0: the :class:`~cml_dluls.io.deck.Contact` defaults).
* Shock: acceleration along +z, so the deck direction is (0, 0, 1).
* Actuator: no track-accessing menu; ``iact = 1`` turns at the constant
  velocity ``vact`` (6.4 rows ``0 0`` / ``1 0``), ``iact = 0`` has no table.
* ``ra`` only: the flyable-radius limits default to "no limit" (0, inf).
* The ``*** Disk modeling`` menu goes to :class:`~cml_dluls.io.deck.DiskV51`
  (no 6.4 equivalent; the 6.4 disk model stays off).
* 6.4-only menus take the :class:`Deck` defaults (support system off:
  ``supp_opt = -1``; air temperature 25 C, used only above 1 m altitude).
"""
from __future__ import annotations

import copy
import math
import re
from pathlib import Path

from ...errors import InputError
from .checks import B01, MAX_CONTACT_ELEMENTS, MAX_GRID_POINTS, MAX_GRID_SECTIONS, check_deck, check_vectors
from .compare import leaf_items, lost_fields, path_pattern
from .layout import F, H, Line, Opt, Rows, Title, Vec, log, read_layout, write_layout
from .schema import GAP_FROM_COORDS, AccelPoint, ContactElement, ContactZoneMenu, Deck, DiskStation, RampPoint
#: Asperity values written when a deck has no contact zone (the worked example's values).
ASPERITY_DEFAULTS = {"gldht": 0.0, "sigma": 3.0e-10, "eta": 1.0e12, "rasp": 1.0e-8}
#: Radial band of the single v5.1 zone: the whole disk.
WHOLE_DISK = (0.0, math.inf)
NEWMARK_DEFAULT = (0.25, 0.5)      # beta, gamma
DAMPING_DEFAULT = (0.0, 0.0)       # alpha (1/s), beta (s)

TITLE_51 = "CML Dynamic L/UL/S Simulator v5.1 input (dynamics.def)"


def _gap_out(g):
    return None if g == GAP_FROM_COORDS else g


LAYOUT_51 = (
    H(TITLE_51),
    Title("*** Problem definition"),
    H("xl(m)  yl/xl  xg/xl  yg/xl  zg/xl", ("xl", "yl", "xg", "yg", "zg")),
    Line((F("problem.xl", lo=0.0), F("problem.yl"), F("problem.xg"), F("problem.yg"), F("problem.zg"))),
    H("f0(kg)  xf0/xl  yf0/xl", ("f0", "xf0", "yf0")),
    Line((F("problem.f0"), F("@xf0"), F("@yf0"))),
    H("halt(m)  rpm  dt(s)  tf(s)", (("halt", "altitude"), "rpm", "dt", "tf")),
    Line((F("problem.halt"), F("problem.rpm"), F("problem.dt"), F("problem.tf"))),
    H("ra(m)", ("ra",)),
    Line((F("problem.ra"),)),
    Title("*** Suspension (actuator)"),
    H("iact  xact(m)  dact(rad)  vact(rad/s)  ske(deg)", ("iact", "xact", "dact", "vact", ("ske", "skew"))),
    Line((F("actuator.iact", int, choices=B01), F("actuator.xact"), F("actuator.dact"), F("actuator.vact"),
          F("actuator.skeID", name="ske"))),
    Title("*** Initial flying condition"),
    H("hm(m)  hp(rad)  hr(rad)  dx(m)  dy(m)  yaw(rad)",
      ("hm", ("hp", "pitch"), ("hr", "roll"), ("dx", "xdisp"), ("dy", "ydisp"), ("yaw", "zang"))),
    Line((F("initial.hm"), F("initial.hp"), F("initial.hsID", name="hr"), F("initial.xdisp", name="dx"),
          F("initial.ydisp", name="dy"), F("initial.zang", name="yaw"))),
    Title("*** Solution control"),
    H("iqpo  akmax  emax  idisc", ("iqpo", "akmax", "emax", "idisc")),
    Line((F("solution.iqpo", int, choices=(0, 1, 2, 3, 4, 5)), F("solution.akmax"), F("solution.emax"),
          F("solution.idisc", int, choices=(1, 2, 3, 4, 5)))),
    Title("*** Grid control"),
    H("iadpt  ioldgrid  nx  ny  nsx  nsy", (("iadpt", "iadapt"), "ioldgrid", "nx", "ny", "nsx", "nsy")),
    Line((F("grid.iadapt", int, name="iadpt", choices=B01), F("grid.ioldgrid", int, choices=B01),
          F("grid.nx", int, lo=2, hi=MAX_GRID_POINTS), F("grid.ny", int, lo=2, hi=MAX_GRID_POINTS),
          F("grid.nsx", int, lo=1, hi=MAX_GRID_SECTIONS), F("grid.nsy", int, lo=1, hi=MAX_GRID_SECTIONS))),
    H("xnt(i),i=2,nsx", ("xnt",)),
    Vec("grid.xnt", float, "xnt", lambda d: d.grid.nsx - 1),
    H("nxt(i),i=2,nsx", ("nxt",)),
    Vec("grid.nxt", int, "nxt", lambda d: d.grid.nsx - 1, lo=1),
    H("dxr(i),i=1,nsx", ("dxr",)),
    Vec("grid.dxr", float, "dxr", lambda d: d.grid.nsx),
    H("ynt(i),i=2,nsy", ("ynt",)),
    Vec("grid.ynt", float, "ynt", lambda d: d.grid.nsy - 1),
    H("nyt(i),i=2,nsy", ("nyt",)),
    Vec("grid.nyt", int, "nyt", lambda d: d.grid.nsy - 1, lo=1),
    H("dyr(i),i=1,nsy", ("dyr",)),
    Vec("grid.dyr", float, "dyr", lambda d: d.grid.nsy),
    H("difmax  decay  ipmax", ("difmax", "decay", "ipmax")),
    Line((F("grid.difmax"), F("grid.decay"), F("grid.ipmax", int, choices=B01))),
    Title("*** Asperity contact"),
    H("icmod  gldht(m)  sigma(m)  eta(1/m^2)  rasp(m)", ("icmod", "gldht", "sigma", "eta", "rasp")),
    Line((F("contact.icmod", int, choices=(0, 1, 2)), F("@gldht"), F("@sigma"), F("@eta"), F("@rasp"))),
    Title("*** Intermolecular force"),
    H("imf  ahc(J)  bhc(Jm^6)", (("imf", "imf_opt"), "ahc", "bhc")),
    Line((F("imf.imf_opt", int, name="imf", choices=B01), F("imf.ahc"), F("imf.bhc"))),
    Title("*** Dynamic L/UL"),
    H("L/UL  OutPr5  p@t1(ms)  p@t2(ms)  p@t3(ms)  p@t4(ms)",
      (("l/ul", "luls_opt"), ("outpr5", "outp_opt"), "p@t1", "p@t2", "p@t3", "p@t4")),
    Line((F("luls.luls_opt", int, name="L/UL", choices=(0, 1, 2)), F("luls.outp_opt", int, name="OutPr5"),
          F("luls.toutp[0]", name="p@t1"), F("luls.toutp[1]", name="p@t2"),
          F("luls.toutp[2]", name="p@t3"), F("luls.toutp[3]", name="p@t4"))),
    H("S.pitch(rad)  S.roll(rad)  I_ey(Pa)  I_ydst(Pa)", ("s.pitch", "s.roll", "i_ey", "i_ydst")),
    Line((F("suspension.cp00", name="S.pitch"), F("suspension.cr00", name="S.roll"),
          F("contact.eyoung", name="I_ey"), F("contact.ydst", name="I_ydst"))),
    H("suspsz  dofux  dofuy  dofuz  dofrotx  dofroty  dofrotz  dofstab  dtfac",
      ("suspsz", "dofux", "dofuy", "dofuz", "dofrotx", "dofroty", "dofrotz", "dofstab", "dtfac")),
    Line((F("suspension.i_suspsize", int, name="suspsz", lo=1),
          F("suspension.i_dofux", int, name="dofux"), F("suspension.i_dofuy", int, name="dofuy"),
          F("suspension.i_dofuz", int, name="dofuz"), F("suspension.i_dofrotx", int, name="dofrotx"),
          F("suspension.i_dofroty", int, name="dofroty"), F("suspension.i_dofrotz", int, name="dofrotz"),
          F("suspension.i_doftab", int, name="dofstab"), F("suspension.i_dtfac", int, name="dtfac", lo=1))),
    H("nocele", ("nocele",)),
    Line((F("suspension.elements", int, name="nocele", count=True, hi=MAX_CONTACT_ELEMENTS),)),
    H("dofcu  dofcd  constat  preload(mN)  gap(mm)", ("dofcu", "dofcd", "constat", "preload", "gap")),
    Rows("suspension.elements", ContactElement,
         (F("dofcu", int), F("dofcd", int), F("constat", int, choices=B01), F("preload"),
          F("gap", optional=True, absent=GAP_FROM_COORDS, from_deck=_gap_out)), record_bound=True),
    H("nrp", ("nrp",)),
    Line((F("ramp.points", int, name="nrp", count=True),)),
    H("theta(rad)  z(mm)", ("theta", "z")),
    Rows("ramp.points", RampPoint, (F("theta"), F("z"))),
    Opt((H("beta  gamma", ("beta", "gamma")),
         Line((F("suspension.susp_nb_1", name="beta"),
               F("suspension.susp_nb_2", name="gamma", to_deck=lambda g: g / 2.0, from_deck=lambda v: 2.0 * v))),
         ), names=("beta",), what="Newmark line 'beta gamma' (defaults beta 0.25, gamma 0.5)"),
    Opt((H("alpha(1/s)  betad(s)", ("alpha", "betad")),
         Line((F("suspension.susp_M_damp", name="alpha"), F("suspension.susp_K_damp", name="betad"))),
         ), names=("alpha",), what="Rayleigh damping line 'alpha betad' (defaults 0 0)"),
    Title("*** Disk modeling"),
    H("idmod  disksize  nsnodes", ("idmod", "disksize", "nsnodes")),
    Line((F("disk51.idmod", int, choices=B01), F("disk51.disksize", int, lo=0),
          F("disk51.stations", int, name="nsnodes", count=True))),
    H("zdof  rotx  roty", ("zdof", "rotx", "roty")),
    Rows("disk51.stations", DiskStation, (F("zdof", int), F("rotx", int), F("roty", int))),
    Title("*** Shock"),
    H("shmod  sttime(s)  pulsewid(s)  magnitude(G)  tconst(s)",
      ("shmod", "sttime", "pulsewid", "magnitude", "tconst")),
    Line((F("shock.shk_mod", int, name="shmod", choices=(0, 1, 2, 3, 4)), F("shock.T_st", name="sttime"),
          F("shock.T_sh", name="pulsewid"), F("shock.acc_amp", name="magnitude"),
          F("shock.T_cnst", name="tconst"))),
    Opt((Title("*** Air"),
         H("p0(Pa)  mfp(m)  vis(Ns/m^2)", ("p0", "mfp", "vis")),
         Line((F("air.p00", name="p0"), F("air.al0", name="mfp"), F("air.amu0", name="vis"))),
         ), names=(), what="'*** Air' menu (defaults p0 1.01325e5 Pa, mfp 6.35e-8 m, vis 1.806e-5 Ns/m^2)"),
)


# =========================================================================== mapping
def _post_read(deck: Deck, scratch: dict) -> None:
    src = deck.source
    p = deck.problem
    for name, ref in (("xf0", "xg"), ("yf0", "yg")):
        v = scratch[name]
        if v != getattr(p, ref):
            raise InputError(src.path, src.lines.get("@" + name), (
                f"{name} = {v!r} must equal {ref} = {getattr(p, ref)!r} (docs/file-formats.md §3)"), name)
        setattr(p, name, v)
    asp = {k: scratch[k] for k in ASPERITY_DEFAULTS}
    if deck.contact.icmod == 0 and asp == ASPERITY_DEFAULTS:
        deck.contact.zones = []
    else:
        deck.contact.zones = [ContactZoneMenu(rsikm=asp["sigma"], ceta=asp["eta"], rasper=asp["rasp"],
                                          rcts=WHOLE_DISK[0], rcte=WHOLE_DISK[1], gldht=asp["gldht"])]
        # the zone's fields are the v5.1 asperity line's: errors on them name that line
        for attr, name in (("rsikm", "sigma"), ("ceta", "eta"), ("rasper", "rasp"), ("gldht", "gldht")):
            if "@" + name in src.lines:
                src.lines.setdefault(f"contact.zones[0].{attr}", src.lines["@" + name])
    deck.shock.sx, deck.shock.sy, deck.shock.sz = 0.0, 0.0, 1.0
    deck.track_access.points = _v51_motion_rows(deck.actuator.iact)
    for what in src.defaults:
        log.info("%s: %s", src.name, what)


def _v51_motion_rows(iact: int) -> list:
    """Actuator-acceleration rows a v5.1 deck implies.

    Decision: v5.1 has no track-accessing menu; with ``iact = 1`` the actuator
    turns at the constant angular velocity ``vact`` (the load/unload runs of the
    manual), which 6.4 expresses by the rows ``0 0`` and ``1 0``
    (docs/file-formats.md §2.9: nap <= 1 would disable the motion); with ``iact = 0``
    there is no table.
    """
    return [AccelPoint(0.0, 0.0), AccelPoint(1.0, 0.0)] if iact == 1 else []


def actuator_motion(deck: Deck) -> str:
    """How the actuator moves: ``"none"`` (nap <= 1), ``"constant"`` (all aact 0) or ``"profile"``."""
    pts = deck.track_access.points
    if len(pts) <= 1:
        return "none"
    return "constant" if all(p.aact == 0.0 for p in pts) else "profile"


def _zone_for_v51(deck: Deck) -> tuple[ContactZoneMenu | None, list[str]]:
    """The one zone v5.1 can hold (the first containing ra, legacy rule) and what is lost."""
    zones = deck.contact.zones
    lost = []
    if not zones:
        return None, lost
    ra = deck.problem.ra
    chosen = next((z for z in zones if z.rcts <= ra <= z.rcte), zones[0])
    if len(zones) > 1:
        lost.append(f"contact zones: {len(zones)} zones (ncz); v5.1 holds one, the zone containing ra is kept")
    if (chosen.rcts, chosen.rcte) != WHOLE_DISK:
        lost.append(f"contact zone radial band {chosen.rcts!r}..{chosen.rcte!r} m: v5.1's zone covers the whole disk")
    return chosen, lost


def _v51_copy(deck: Deck) -> tuple[Deck, dict, list[str]]:
    """Deck adjusted to what v5.1 can say, scratch values, and the lost-field notes of the mapping."""
    d = copy.deepcopy(deck)
    lost: list[str] = []
    zone, zl = _zone_for_v51(d)
    lost += zl
    if zone is None:
        scratch = dict(ASPERITY_DEFAULTS)
        if d.contact.icmod != 0:
            lost.append(f"icmod = {d.contact.icmod} with no contact zone (no asperity contact in 6.4): "
                        "written as icmod 0")
            d.contact.icmod = 0
    else:
        scratch = {"gldht": zone.gldht, "sigma": zone.rsikm, "eta": zone.ceta, "rasp": zone.rasper}
    scratch["xf0"], scratch["yf0"] = d.problem.xg, d.problem.yg
    if d.shock.shk_mod not in (0, 1, 2, 3, 4):
        lost.append(f"shk_mod = {d.shock.shk_mod} (user shock table): v5.1 has shmod 0..4; written as 0")
        d.shock.shk_mod = 0
    s = d.shock
    if not (s.sx == 0.0 and s.sy == 0.0 and s.sz > 0.0):
        lost.append(f"shock direction ({s.sx!r}, {s.sy!r}, {s.sz!r}): v5.1 shocks act along +z")
    motion = actuator_motion(d)
    implied = "constant" if d.actuator.iact == 1 else "none"
    if motion != implied:
        n = len(d.track_access.points)
        lost.append(f"actuator motion: iact = {d.actuator.iact} with {n} acceleration row(s) ({motion}); "
                    f"v5.1 implies {'constant velocity vact' if implied == 'constant' else 'no motion'}")
    return d, scratch, lost


def _layout_patterns(items) -> set[str]:
    out: set[str] = set()
    for item in items:
        if isinstance(item, Line):
            for f in item.fields:
                if f.path.startswith("@"):
                    continue
                if f.count:
                    out.add(f.path + ".len")
                else:
                    out.add(path_pattern(f.path))
                    out.add(re.sub(r"\[\d+\]$", "", f.path))
        elif isinstance(item, Vec):
            out.add(item.path)
        elif isinstance(item, Rows):
            out.add(item.path + ".len")
            out.update(f"{item.path}[*].{f.path}" for f in item.fields)
        elif isinstance(item, Opt):
            out |= _layout_patterns(item.items)
    return out


#: Deck paths (patterns, ``[*]`` for any row) that a v5.1 deck holds directly.
V51_PATHS = frozenset(_layout_patterns(LAYOUT_51))
#: Deck paths v5.1 holds through the mapping (zones, shock direction, xf0/yf0 = xg/yg).
V51_MAPPED = frozenset({"contact.zones.len", "contact.zones[*].rsikm", "contact.zones[*].ceta",
                        "contact.zones[*].rasper", "contact.zones[*].rcts", "contact.zones[*].rcte",
                        "contact.zones[*].gldht", "shock.sx", "shock.sy", "shock.sz",
                        "problem.xf0", "problem.yf0",
                        "track_access.points.len", "track_access.points[*].t", "track_access.points[*].aact"})


def held_view(deck: Deck) -> dict:
    """The part of ``deck`` a v5.1 deck can hold, as ``{path: value}``.

    Two decks with equal views describe the same v5.1 run.  The zone and the
    shock direction are compared as v5.1 holds them (one whole-disk zone or
    none, as the asperity line it writes; a unit +z direction).
    """
    view = {k: v for k, v in leaf_items(deck).items() if path_pattern(k) in V51_PATHS}
    _, scratch, _ = _v51_copy(deck)
    view["contact.asperity_line"] = tuple(scratch[k] for k in ("gldht", "sigma", "eta", "rasp"))
    s = deck.shock
    view["shock.direction_is_z"] = (s.sx == 0.0 and s.sy == 0.0 and s.sz > 0.0)
    view["actuator.motion"] = actuator_motion(deck)
    return view


def fields_lost_in_51(deck: Deck) -> list[str]:
    """6.4 fields with non-default values that a dynamics.def cannot hold (for ``convert``)."""
    lost = lost_fields(deck, lambda pat: pat in V51_PATHS or pat in V51_MAPPED)
    _, _, notes = _v51_copy(deck)
    return lost + notes


# =========================================================================== API
def _finish(deck: Deck, scratch: dict) -> Deck:
    _post_read(deck, scratch)
    check_deck(deck)
    return deck


def read_dynamics_def(path: str | Path) -> Deck:
    """Read a v5.1 ``dynamics.def`` into a :class:`Deck` (6.4 file units)."""
    deck, scratch = read_layout(path, LAYOUT_51, "5.1", check_headers=True)
    return _finish(deck, scratch)


def parse_dynamics_def(text: str, path: str | Path = "dynamics.def") -> Deck:
    deck, scratch = read_layout(path, LAYOUT_51, "5.1", check_headers=True, text=text)
    return _finish(deck, scratch)


def format_dynamics_def(deck: Deck) -> str:
    """The text of ``deck`` as a dynamics.def (fields v5.1 cannot hold are dropped)."""
    check_vectors(deck)
    d, scratch, _ = _v51_copy(deck)
    return write_layout(d, LAYOUT_51, scratch)


def write_dynamics_def(deck: Deck, path: str | Path) -> list[str]:
    """Write ``deck`` as a dynamics.def; returns the fields v5.1 cannot hold."""
    lost = fields_lost_in_51(deck)
    Path(path).write_text(format_dynamics_def(deck))
    return lost


__all__ = ["LAYOUT_51", "read_dynamics_def", "write_dynamics_def", "parse_dynamics_def",
           "format_dynamics_def", "held_view", "fields_lost_in_51"]
