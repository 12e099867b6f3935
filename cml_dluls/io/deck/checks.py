"""Field checks shared by both deck dialects, and the limits they enforce.

:func:`check_deck` is the deck-internal consistency both readers apply after
the layout is read (DOF indices, grid section ends, type-4 file indices, the
start/stop table, v5.1 disk stations) followed by :func:`check_physics`, the
physical ranges of the run parameters (finite reals, positive time step,
viscosity, pressure and moduli, |skew| < 90 deg, the slider inside the flyable
band and on the disk, shock widths, disk mesh); :func:`check_vectors` guards a
writer against grid vectors of the wrong length.  All take a
:class:`~cml_dluls.io.deck.schema.Deck`.  Errors are InputErrors naming the deck
line and the field as the deck's header names it (``viscosity (Ns/m^2)``);
legal but unusual values (no gram load, a standing disk, a negative Hamaker
constant) are warnings in the run log and ``deck.source.warnings``.
"""
from __future__ import annotations

import logging
import math
import re


log = logging.getLogger("cml_dluls.deck")

#: Hard limits of the legacy arrays (the fixed array sizes of the legacy program).
MAX_GRID_SECTIONS = 49
MAX_CONTACT_ZONES = 5
MAX_CONTACT_ELEMENTS = 9
MAX_GRID_POINTS = 1001
#: Choices of a 0/1 switch.
B01 = (0, 1)
#: Physical limits of the run parameters (see :func:`check_physics`).
MIN_TIME_STEP = 1.0e-12        #: s: below a picosecond the run would need tf/dt ~ 1e8+ steps
MAX_STEPS = 1.0e9              #: tf/dt above this never finishes
MAX_RPM = 1.0e6                #: rev/min: beyond it the disk speed is far supersonic
MAX_SKEW = 90.0                #: deg: |skew| must be below a right angle (acos of the pivot geometry)
#: Real fields that may be infinite (an open radial band).
MAY_BE_INFINITE = ("problem.ra_of", "contact.zones[*].rcte", "contact.zones[*].rcts",
                   "topography.waves[*].frae")


def file_index(v: float) -> int | None:
    """The file index N of a type-4 row (wN.dat / aN.dat): |v - N| <= 1e-5, N = 1..10."""
    for n in range(1, 11):
        if abs(v - n) <= 1.0e-5:
            return n
    return None


def check_deck(deck) -> None:
    """Deck-internal consistency the legacy program relies on (both dialects).

    Raises InputError naming the deck line of the offending field.
    """
    s = deck.suspension
    n = s.i_suspsize
    slider = ("i_dofux", "i_dofuy", "i_dofuz", "i_dofrotx", "i_dofroty", "i_dofrotz")
    for name in slider + ("i_doftab",):
        v = getattr(s, name)
        if not 1 <= v <= n:
            raise deck.error(f"suspension.{name}", f"DOF {name} = {v} outside 1..i_suspsize = {n}")
    first = s.i_dofux
    for k, name in enumerate(slider):
        if getattr(s, name) != first + k:
            raise deck.error(f"suspension.{name}", (
                f"the six slider DOFs must be consecutive in the order ux uy uz rotx roty rotz "
                f"(i_dofux = {first}, so {name} must be {first + k}, found {getattr(s, name)})"))
    for name in ("i_dofflx", "i_doffly", "i_doflbx", "i_doflby"):
        v = getattr(s, name)
        # Decision: 0 is accepted for these output-only DOFs (v5.1 decks do not
        # have them); beam.dat then writes zeros for the column.
        if not 0 <= v <= n:
            raise deck.error(f"suspension.{name}", f"output DOF {name} = {v} outside 0..i_suspsize = {n}")
    for k, e in enumerate(s.elements):
        for attr, label in (("dofcu", "i_dofcu"), ("dofcd", "i_dofcd")):
            v = getattr(e, attr)
            if not 1 <= v <= n:
                raise deck.error(f"suspension.elements[{k}].{attr}",
                                 f"contact element {k + 1}: {label} = {v} outside 1..i_suspsize = {n}", label)
        if e.dofcu == e.dofcd:
            raise deck.error(f"suspension.elements[{k}].dofcd",
                             f"contact element {k + 1}: upper and lower DOF are both {e.dofcu}", "i_dofcd")
    g = deck.grid
    for axis, ends, idx in (("x", g.nxt, "nxt"), ("y", g.nyt, "nyt")):
        for k in range(1, len(ends)):
            if ends[k] <= ends[k - 1]:
                raise deck.error(f"grid.{idx}[{k}]", f"{idx} section end indices must increase "
                                 f"({idx}({k + 2}) = {ends[k]} after {ends[k - 1]})", idx)
    for k, w in enumerate(deck.topography.waves):
        if w.ftype == 4.0 and not file_index(w.fmag):
            raise deck.error(f"topography.waves[{k}].fmag",
                             f"disk wave {k + 1}: ftype 4 needs fmag = file index 1..10 of wN.dat, found {w.fmag!r}",
                             "fmag")
    for k, a in enumerate(deck.topography.asperities):
        if a.fatype == 4.0 and not file_index(a.famag):
            raise deck.error(f"topography.asperities[{k}].famag",
                             f"disk asperity {k + 1}: fatype 4 needs famag = file index 1..10 of aN.dat, "
                             f"found {a.famag!r}", "famag")
    if deck.start_stop.points:
        p0 = deck.start_stop.points[0]
        if p0.t != 0.0:
            raise deck.error("start_stop.points[0].t", "slider start/stop should start at t = 0", "t")
        if p0.rpm != deck.problem.rpm:
            raise deck.error("start_stop.points[0].rpm", (
                f"first start/stop rpm {p0.rpm!r} does not match the disk rpm {deck.problem.rpm!r} "
                "(legacy: 'RPM does not match initial start/stop speed')"), "rpm")
    ds = deck.disk51
    if ds.disksize > 0:
        for k, st in enumerate(ds.stations):
            for attr in ("zdof", "rotx", "roty"):
                v = getattr(st, attr)
                if not 1 <= v <= ds.disksize:
                    raise deck.error(f"disk51.stations[{k}].{attr}",
                                     f"disk station {k + 1}: {attr} = {v} outside 1..disksize = {ds.disksize}", attr)
    for name in ("nx", "ny"):
        if g.ioldgrid == 1 and getattr(g, name) > MAX_GRID_POINTS - 1:
            raise deck.error(f"grid.{name}", f"a saved grid may have at most {MAX_GRID_POINTS - 1} points", name)
    for w in check_physics(deck):
        log.warning("%s", w)


def _value(deck, path: str):
    """The value at a deck path (``problem.rpm``, ``grid.xnt[0]``, ``contact.zones[1].rcte``)."""
    obj = deck
    for name, index in re.findall(r"\.?([A-Za-z_]\w*)|\[(\d+)\]", path):
        obj = obj[int(index)] if index else getattr(obj, name)
    return obj


def _pattern(path: str) -> str:
    return re.sub(r"\[\d+\]", "[*]", path)


def check_physics(deck) -> list[str]:
    """The physical ranges of the run parameters.

    Raises InputError (deck line, the field as the deck's header names it) for a value
    the simulation cannot use (a time step of zero or infinity, a negative viscosity, a
    skew of 90 degrees, ...); returns a warning, prefixed with the deck line, for each value
    that is legal but unusual.  Also stored in ``deck.source.warnings``.
    """
    warnings: list[str] = []

    def name(path):
        return deck.heading(path) or path.rsplit(".", 1)[-1]

    def fail(path, what):
        return deck.error(path, f"{name(path)} = {_num(_get(path))} {what}")

    def warn(path, what):
        line = deck.line_of(path)
        where = f"{deck.file_name}:{line}" if line else deck.file_name
        warnings.append(f"{where}: {name(path)} = {_num(_get(path))} {what}")

    def _get(path):
        return _value(deck, path)

    # non-finite reals (NaN is rejected while reading)
    for path in (deck.source.lines if deck.source else {}):
        if path.startswith(("@", "len(")):
            continue
        try:
            v = _get(path)
        except (AttributeError, IndexError, TypeError, ValueError):
            continue
        if isinstance(v, float) and math.isinf(v) and _pattern(path) not in MAY_BE_INFINITE:
            raise fail(path, "is not a finite number")

    p, a, air, c = deck.problem, deck.actuator, deck.air, deck.contact
    if not p.xl > 0.0:
        raise fail("problem.xl", "must be > 0 (the slider length)")
    if not p.yl > 0.0:
        raise fail("problem.yl", "must be > 0 (the slider width / xl)")
    if p.f0 < 0.0:
        raise fail("problem.f0", "must be >= 0 (the gram load pushes the slider towards the disk)")
    if p.f0 == 0.0:
        warn("problem.f0", "(no gram load: the slider is held by the suspension preload alone)")
    if p.rpm < 0.0:
        raise fail("problem.rpm", "must be >= 0 (the disk speed; the disk turns one way)")
    if p.rpm > MAX_RPM:
        raise fail("problem.rpm", f"exceeds {MAX_RPM:g} rev/min (the disk speed would be far "
                                  "supersonic, outside the air-bearing model)")
    if p.rpm == 0.0 and deck.grid.iadapt == 1:
        raise fail("problem.rpm", "cannot be used with the adaptive grid (iadapt = 1 solves the "
                                  "steady air bearing at t = 0, which needs a turning disk)")
    if p.rpm == 0.0:
        warn("problem.rpm", "(the disk stands still: no air bearing)")
    if not p.dt > 0.0:
        raise fail("problem.dt", "must be > 0 (the time step)")
    if p.dt < MIN_TIME_STEP:
        raise fail("problem.dt", f"is below {MIN_TIME_STEP:g} s (the run would need "
                                 f"{p.tf / p.dt:.3g} steps)")
    if not p.tf > 0.0:
        raise fail("problem.tf", "must be > 0 (the final time)")
    if p.tf < p.dt:
        raise fail("problem.tf", f"is shorter than the time step dt = {_num(p.dt)} s (no step to run)")
    if p.tf / p.dt > MAX_STEPS:
        raise fail("problem.tf", f"needs {p.tf / p.dt:.3g} steps of dt = {_num(p.dt)} s "
                                 f"(more than {MAX_STEPS:g})")
    if not p.ra > 0.0:
        raise fail("problem.ra", "must be > 0 (the radial position of the slider)")
    if p.ra_if < 0.0:
        raise fail("problem.ra_if", "must be >= 0 (the inner flyable radius)")
    if not p.ra_of > p.ra_if:
        raise fail("problem.ra_of", f"must exceed the inner flyable radius ra_if = {_num(p.ra_if)} m")
    if not p.ra_if <= p.ra <= p.ra_of:
        raise fail("problem.ra", f"lies outside the flyable band ra_if .. ra_of = "
                                 f"{_num(p.ra_if)} .. {_num(p.ra_of)} m")
    if not abs(a.skeID) < MAX_SKEW:
        raise fail("actuator.skeID", f"must lie strictly between -{MAX_SKEW:g} and {MAX_SKEW:g} degrees")
    if a.iact == 1 and not a.xact > 0.0:
        raise fail("actuator.xact", "must be > 0 with the rotary actuator (iact = 1)")
    sol = deck.solution
    if not sol.akmax > 0.0:
        raise fail("solution.akmax", "must be > 0 (the Reynolds residual tolerance)")
    if not sol.emax > 0.0:
        raise fail("solution.emax", "must be > 0 (the coupling tolerance)")
    _check_grid(deck, fail)
    # air
    if not air.p00 > 0.0:
        raise fail("air.p00", "must be > 0 (the ambient pressure)")
    if air.al0 < 0.0:
        raise fail("air.al0", "must be >= 0 (the mean free path of air)")
    if air.al0 == 0.0 and sol.iqpo >= 3:
        raise fail("air.al0", f"must be > 0 with the rarefaction model iqpo = {sol.iqpo} "
                              "(the inverse Knudsen number would be infinite)")
    if not air.amu0 > 0.0:
        raise fail("air.amu0", "must be > 0 (the viscosity of air, 1.8e-5 Ns/m^2)")
    if air.tempCel <= -273.15:
        raise fail("air.tempCel", "is below absolute zero")
    if deck.imf.ahc < 0.0:
        warn("imf.ahc", "(a negative Hamaker constant makes the van der Waals force repulsive)")
    if deck.imf.bhc < 0.0:
        warn("imf.bhc", "(a negative repulsive constant makes the short-range force attractive)")
    # contact
    if not c.eyoung > 0.0:
        raise fail("contact.eyoung", "must be > 0 (Young's modulus)")
    if not c.ydst > 0.0:
        raise fail("contact.ydst", "must be > 0 (the yield strength)")
    if not -1.0 < c.pratio < 0.5:
        raise fail("contact.pratio", "must lie in (-1, 0.5) (Poisson's ratio)")
    if c.frcoe < 0.0:
        raise fail("contact.frcoe", "must be >= 0 (the friction coefficient)")
    for k, z in enumerate(c.zones):
        for attr, what in (("rsikm", "the asperity height deviation"), ("rasper", "the asperity radius")):
            if not getattr(z, attr) > 0.0:
                raise fail(f"contact.zones[{k}].{attr}", f"must be > 0 ({what})")
        if z.ceta < 0.0:
            raise fail(f"contact.zones[{k}].ceta", "must be >= 0 (the asperity density)")
        if z.rcte < z.rcts:
            raise fail(f"contact.zones[{k}].rcte", f"is below the zone's start radius {_num(z.rcts)} m")
    _check_shock(deck, fail)
    s = deck.suspension
    if p.dt / s.i_dtfac < MIN_TIME_STEP:
        raise fail("suspension.i_dtfac", f"makes the fine time step dt / i_dtfac = {p.dt / s.i_dtfac:.3g} s "
                                         f"(below {MIN_TIME_STEP:g} s)")
    for path, what in (("suspension.susp_nb_1", "Newmark beta"), ("suspension.susp_nb_2", "Newmark gamma"),
                       ("suspension.susp_M_damp", "the mass-proportional damping"),
                       ("suspension.susp_K_damp", "the stiffness-proportional damping")):
        if _get(path) < 0.0:
            raise fail(path, f"must be >= 0 ({what})")
    _check_disk(deck, fail)
    if deck.source is not None:
        deck.source.warnings = list(warnings)
    return warnings


def _check_grid(deck, fail) -> None:
    g, yl = deck.grid, deck.problem.yl
    for name, ends, top, what in (("xnt", g.xnt, 1.0, "1 (the trailing edge, x/xl)"),
                                  ("ynt", g.ynt, yl, f"yl = {_num(yl)} (the slider width / xl)")):
        for k, v in enumerate(ends):
            path = f"grid.{name}[{k}]"
            if not 0.0 < v < top:
                raise fail(path, f"must lie strictly between 0 and {what}")
            if k and not v > ends[k - 1]:
                raise fail(path, f"must exceed the previous section end {_num(ends[k - 1])}")
    for name, n, ends in (("nxt", g.nx, g.nxt), ("nyt", g.ny, g.nyt)):
        for k, v in enumerate(ends):
            if v >= n:
                raise fail(f"grid.{name}[{k}]", f"must be below the number of grid points {n}")
    for name, ratios in (("dxr", g.dxr), ("dyr", g.dyr)):
        for k, v in enumerate(ratios):
            if not v > 0.0:
                raise fail(f"grid.{name}[{k}]", "must be > 0 (the expansion ratio of a section)")
    if g.iadapt == 1:
        if not g.difmax > 0.0:
            raise fail("grid.difmax", "must be > 0 (the gradient ratio of the adaptive grid)")
        if g.decay < 0.0:
            raise fail("grid.decay", "must be >= 0 (the smoothing rate of the adaptive grid)")


def _check_shock(deck, fail) -> None:
    sh = deck.shock
    if sh.shk_mod in (1, 2, 3, 4):
        if not sh.T_sh > 0.0:
            what = {1: "the pulse width", 2: "the pulse width", 3: "the half period of the vibration",
                    4: "the half period of the decaying sine"}[sh.shk_mod]
            raise fail("shock.T_sh", f"must be > 0 ({what}, shock type {sh.shk_mod})")
        if sh.T_st < 0.0:
            raise fail("shock.T_st", "must be >= 0 (the start time of the shock)")
    if sh.shk_mod == 4 and not sh.T_cnst > 0.0:
        raise fail("shock.T_cnst", "must be > 0 (the time constant of the decaying sine)")


def disk_model_on(deck) -> bool:
    """The 6.4 FE disk is modelled: ``disk_opt = 1`` in a flying / shock run (luls_opt 0)."""
    return deck.disk.disk_opt == 1 and deck.luls.luls_opt == 0


def _check_disk(deck, fail) -> None:
    if not disk_model_on(deck):
        return
    dk = deck.disk
    if dk.ri_disk < 0.0:
        raise fail("disk.ri_disk", "must be >= 0 (the clamp radius)")
    if not dk.ro_disk > dk.ri_disk:
        raise fail("disk.ro_disk", f"must exceed the inner radius {_num(dk.ri_disk)} m")
    if not dk.t_disk > 0.0:
        raise fail("disk.t_disk", "must be > 0 (the disk thickness)")
    if not dk.E_disk > 0.0:
        raise fail("disk.E_disk", "must be > 0 (Young's modulus of the disk)")
    if not -1.0 < dk.nu_disk < 0.5:
        raise fail("disk.nu_disk", "must lie in (-1, 0.5) (Poisson's ratio of the disk)")
    if not dk.den_disk > 0.0:
        raise fail("disk.den_disk", "must be > 0 (the density of the disk)")
    if dk.no_rad_elem < 1:
        raise fail("disk.no_rad_elem", "must be >= 1 (radial elements of the disk mesh)")
    if dk.no_ang_elem < 1:
        raise fail("disk.no_ang_elem", "must be >= 1 (angular elements of the disk mesh)")
    ra = deck.problem.ra
    if not ra < dk.ro_disk:
        raise fail("disk.ro_disk", f"does not exceed the slider's radius ra = {_num(ra)} m (the slider must "
                                   "lie on the disk)")
    if not dk.ri_disk < ra:
        raise fail("disk.ri_disk", f"is not below the slider's radius ra = {_num(ra)} m (the slider must "
                                   "lie on the disk)")
    for path in ("disk.disk_nb_1", "disk.disk_nb_2", "disk.disk_M_damp", "disk.disk_K_damp"):
        if _value(deck, path) < 0.0:
            raise fail(path, "must be >= 0")
    supp = deck.support.supp_opt
    if supp < 0:
        raise fail("support.supp_opt", "cannot be used with the disk model (disk_opt = 1): the disk "
                                       "needs supp_opt = 0 (disk clamped at the hub radius)")
    if supp > 3:
        raise fail("support.supp_opt", "must be 0 (fixed disk), 1 (hub), 2 (spindle motor) or 3 "
                                       "(full drive) with the disk model")


def _num(v) -> str:
    """A value in a message: ``-1.806e-05``, ``90``, ``inf``."""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def check_vectors(deck) -> None:
    """The grid section vectors have the lengths nsx / nsy call for (before a deck is written)."""
    g = deck.grid
    for name, n in (("xnt", g.nsx - 1), ("nxt", g.nsx - 1), ("dxr", g.nsx),
                    ("ynt", g.nsy - 1), ("nyt", g.nsy - 1), ("dyr", g.nsy)):
        if len(getattr(g, name)) != max(n, 0):
            raise ValueError(f"grid.{name} has {len(getattr(g, name))} values, nsx/nsy need {n}")

