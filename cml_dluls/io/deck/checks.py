"""Field checks shared by both deck dialects, and the limits they enforce.

:func:`check_deck` is the deck-internal consistency both readers apply after
the layout is read (DOF indices, grid section ends, type-4 file indices, the
start/stop table, v5.1 disk stations); :func:`check_vectors` guards a writer
against grid vectors of the wrong length.  Both take a
:class:`~cml_dluls.io.deck.schema.Deck`.
"""
from __future__ import annotations

#: Hard limits of the legacy arrays (the fixed array sizes of the legacy program).
MAX_GRID_SECTIONS = 49
MAX_CONTACT_ZONES = 5
MAX_CONTACT_ELEMENTS = 9
MAX_GRID_POINTS = 1001
#: Choices of a 0/1 switch.
B01 = (0, 1)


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


def check_vectors(deck) -> None:
    """The grid section vectors have the lengths nsx / nsy call for (before a deck is written)."""
    g = deck.grid
    for name, n in (("xnt", g.nsx - 1), ("nxt", g.nsx - 1), ("dxr", g.nsx),
                    ("ynt", g.nsy - 1), ("nyt", g.nsy - 1), ("dyr", g.nsy)):
        if len(getattr(g, name)) != max(n, 0):
            raise ValueError(f"grid.{name} has {len(getattr(g, name))} values, nsx/nsy need {n}")

