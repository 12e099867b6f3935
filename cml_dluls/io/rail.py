"""``rail.dat``: the slider air-bearing-surface geometry file (CML Air format 4.26).

Described in ``docs/file-formats.md`` §4 (lexical rules §4.1, record layout §4.3,
the two readers' differences §4.6).  The :class:`Rail` tree holds the
file's values **in file units** (SI metres, radians, integer codes exactly as
written); nothing is normalised here.  The geometry layer
(:mod:`cml_dluls.geometry.rails`) turns a :class:`Rail` into the normalised
arrays the solvers use.

Record layout (one READ per record, list-directed)::

    1  title            must start with "CML" (legacy: else "version 3.0 and earlier")
    2  text             ignored
    3  L W T            slider length, width, thickness (m)
    4  nRails nWalls
    5  per rail:  npts type / npts x "x y iwall" / step: d  -  ramp: d1 d2 d3
    6  n_1 ... n_nWalls (only if nWalls > 0)
    7  per wall:  s_1 ... s_n / r_1 ... r_n
    8  xt ta d_base     taper length (m), taper angle (rad), base recess (m)
    9  crown camber twist (m)
    10 POI x values     (N = number of tokens on the line, N >= 4)
    11 POI y values     (N values)

Strictness (decisions): the legacy readers silently
mis-read a file whose counts do not match the rows that follow (list-directed
reads spill over lines).  This reader is stricter so that such files are
rejected with the file, line and field named:

* blank lines before a record of values are skipped (a list-directed READ passes
  over them); the two header lines are positional;
* fixed-structure records (lines 3, 4, rail headers, vertices, rail recesses,
  lines 8, 9) must hold exactly their values on one line (the legacy sizing
  pass ``get_rail_size`` already requires the vertex and recess records to be
  single lines);
* value lists (wall sizes, wall tables, POI y) may continue on following lines
  as list-directed input allows, but the last line read must not hold extra
  values;
* every real must be finite; counts must be >= 0, a rail needs >= 3 vertices,
  a wall profile >= 1 point; there must be >= 4 POIs and as many y as x values.

Wall indices outside ``0..nWalls`` are kept as written (so the file round-trips);
the geometry layer zeroes them with a warning (CML Air ``checkRail`` behaviour;
the dynamic code would index out of bounds).  The format version (last token
of the title, 4.26 in every known file) is not checked by either legacy
reader; it is only logged when different.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

from ..errors import InputError, log, shown
from .listdirected import ListDirectedFile, _tokenize_record, format_list, parse_fortran_float, parse_fortran_int

__all__ = ["RailPolygon", "WallProfile", "Rail", "read_rail", "write_rail", "parse_rail_text",
           "format_rail", "UserGeometry", "read_user_geometry", "read_user_geometries",
           "write_user_geometry"]

KNOWN_FORMAT_VERSION = "4.26"


@dataclass
class RailPolygon:
    """One rail (a polygon of the air-bearing surface), ``docs/file-formats.md`` §4.3, record 5.

    Attributes (file units):
        x, y: vertex coordinates (m), origin at the inner leading-edge corner; the
            polygon closes implicitly (the first vertex is not repeated).
        wall: wall-profile number (1-based, 0 = vertical wall) of the edge from
            vertex j to vertex j+1; the last entry belongs to the closing edge.
        kind: rail type as written: 0 = ramp (inclined plane), any other value = step.
        recess: step: ``[d]`` = recess of the flat top (m); ramp: ``[d1, d2, d3]`` =
            recesses at the first three vertices (m).  Positive = away from the disk.
        line: 1-based line of the rail header in the source file (not compared).
    """

    x: list[float]
    y: list[float]
    wall: list[int]
    kind: int
    recess: list[float]
    line: int | None = field(default=None, compare=False, repr=False)

    @property
    def is_ramp(self) -> bool:
        """True for a 3-point ramp rail (type 0), False for a step rail."""
        return self.kind == 0

    @property
    def n_points(self) -> int:
        return len(self.x)


@dataclass
class WallProfile:
    """A wall (edge) profile, ``docs/file-formats.md`` §4.3, record 7.

    Attributes:
        distance: normal distance of each profile point from the nominal rail edge
            (m), negative = inside the rail; ascending.
        recess: recess at each point (m), from the same zero-recess plane as the rails.
        line: 1-based line of the distance record (not compared).
    """

    distance: list[float]
    recess: list[float]
    line: int | None = field(default=None, compare=False, repr=False)

    @property
    def n_points(self) -> int:
        return len(self.distance)


@dataclass
class Rail:
    """The whole ``rail.dat`` (``docs/file-formats.md`` §4.3), values in file units.

    Attributes:
        title, subtitle: header lines 1 and 2 as written (title starts with "CML").
        length, width, thickness: slider size L, W, T (m) from line 3 (the dynamic
            code takes L and W from the deck instead; they must agree).
        rails: the rail polygons in file order (later rails lie on top).
        walls: the wall profiles, wall number w is ``walls[w-1]``.
        taper_length: xt (m); taper_angle: ta (rad); base_recess: d_base (m).
        crown, camber, twist: deformation amplitudes (m).
        poi_x, poi_y: points of interest (m); the dynamic code uses the first four.
        path: the file this was read from (not compared).
    """

    title: str
    subtitle: str
    length: float
    width: float
    thickness: float
    rails: list[RailPolygon]
    walls: list[WallProfile]
    taper_length: float
    taper_angle: float
    base_recess: float
    crown: float
    camber: float
    twist: float
    poi_x: list[float]
    poi_y: list[float]
    path: str | None = field(default=None, compare=False, repr=False)

    @property
    def format_version(self) -> str:
        """Last token of the title line (``4.26`` for every known file)."""
        toks = self.title.split()
        return toks[-1] if toks else ""

    def error(self, message: str, line: int | None = None, field: str | None = None) -> InputError:
        """An :class:`InputError` about this rail file (for the geometry layer's checks)."""
        return InputError(self.path or "rail.dat", line, message, field)


# --------------------------------------------------------------------- reading
class _Reader:
    """Record reader with the strict single-line and list rules described above."""

    def __init__(self, f: ListDirectedFile):
        self.f = f

    def _convert(self, tok: str, typ: type, name: str, line: int):
        try:
            if typ is int:
                return parse_fortran_int(tok)
            v = parse_fortran_float(tok)
        except ValueError:
            kind = "an integer" if typ is int else "a number"
            raise self.f.error(f"'{name}' must be {kind}, found {shown(tok)}", line, name) from None
        if not math.isfinite(v):
            raise self.f.error(f"'{name}' must be a finite number, found {shown(tok)}", line, name)
        return v

    def skip_blank(self) -> None:
        """Skip empty lines: a list-directed READ of values passes over blank records."""
        f = self.f
        while not f.at_end() and not _tokenize_record(f.peek())[0]:
            f.skip("blank line")

    def line_values(self, specs: Sequence[tuple[str, type]], what: str) -> tuple[list, int]:
        """Exactly ``len(specs)`` values on the next non-blank line; returns (values, line)."""
        f = self.f
        self.skip_blank()
        line = f.line_no
        if f.at_end():
            raise f.error(f"missing {what} (end of file)", line, specs[0][0])
        tokens, _ = _tokenize_record(f.skip(what))
        if len(tokens) < len(specs):
            name = specs[len(tokens)][0]
            got = "no values" if not tokens else f"only {len(tokens)} value(s)"
            raise f.error(f"{what}: expected {len(specs)} value(s) on one line "
                          f"({' '.join(n for n, _ in specs)}), found {got}", line, name)
        if len(tokens) > len(specs):
            raise f.error(f"{what}: expected {len(specs)} value(s) on one line "
                          f"({' '.join(n for n, _ in specs)}), found {len(tokens)} "
                          "(does a count not match the rows that follow?)", line, specs[-1][0])
        return [self._convert(t, typ, n, line) for t, (n, typ) in zip(tokens, specs)], line

    def list_values(self, n: int, typ: type, name: str, what: str) -> tuple[list, int]:
        """``n`` values starting on a new line, possibly continued on following lines;
        the last line read must not hold more values.  Returns (values, first line)."""
        f = self.f
        self.skip_blank()
        first = f.line_no
        out: list = []
        if n == 0:
            f.skip(what)  # a zero-trip READ still consumes one record
            return out, first
        while len(out) < n:
            if f.at_end():
                raise f.error(f"{what}: expected {n} value(s), found {len(out)} before the end of file",
                              f.line_no, f"{name}[{len(out) + 1}]")
            line = f.line_no
            tokens, _ = _tokenize_record(f.skip(what))
            need = n - len(out)
            if len(tokens) > need:
                raise f.error(f"{what}: expected {n} value(s), found {len(out) + len(tokens)} "
                              "(does a count not match the rows that follow?)", line, name)
            for t in tokens:
                out.append(self._convert(t, typ, f"{name}[{len(out) + 1}]", line))
        return out, first


def _read(f: ListDirectedFile) -> Rail:
    r = _Reader(f)
    if f.at_end():
        raise f.error("empty file: expected the CML title line", 1, "title")
    title = f.skip("title line")
    if not title.startswith("CML"):
        # init.f: the title must start with 'CML', else STOP
        raise f.error("rail.dat version 3.0 and earlier not supported (the title line must "
                      "start with 'CML')", 1, "title")
    if f.at_end():
        raise f.error("missing second header line (end of file)", 2, "header")
    subtitle = f.skip("second header line")
    (length, width, thickness), line = r.line_values(
        [("L", float), ("W", float), ("T", float)], "slider size 'L W T'")
    if length <= 0 or width <= 0:
        raise f.error(f"slider length and width must be positive (L = {length!r}, W = {width!r})",
                      line, "L" if length <= 0 else "W")
    (n_rails, n_walls), line = r.line_values([("nRails", int), ("nWalls", int)], "counts 'nRails nWalls'")
    if n_rails < 0:
        raise f.error(f"nRails must be >= 0, found {n_rails}", line, "nRails")
    if n_walls < 0:
        raise f.error(f"nWalls must be >= 0, found {n_walls}", line, "nWalls")

    rails: list[RailPolygon] = []
    for k in range(1, n_rails + 1):
        (npts, kind), hline = r.line_values([("npts", int), ("type", int)],
                                             f"rail {k} header 'npts type'")
        if npts < 3:
            raise f.error(f"rail {k}: a rail needs at least 3 vertices, found npts = {npts}",
                          hline, "npts")
        xs, ys, ws = [], [], []
        for j in range(1, npts + 1):
            (x, y, w), _ = r.line_values([("x", float), ("y", float), ("iwall", int)],
                                         f"rail {k} vertex {j} of {npts} 'x y iwall'")
            xs.append(x)
            ys.append(y)
            ws.append(w)
        if kind == 0:
            rec, _ = r.line_values([("d1", float), ("d2", float), ("d3", float)],
                                   f"rail {k} (ramp) recesses 'd1 d2 d3'")
        else:
            rec, _ = r.line_values([("d", float)], f"rail {k} (step) recess 'd'")
        rails.append(RailPolygon(xs, ys, ws, kind, list(rec), line=hline))

    sizes: list[int] = []
    if n_walls > 0:
        sizes, line = r.list_values(n_walls, int, "n", "wall-profile sizes")
        for w, n in enumerate(sizes, 1):
            if n < 1:
                raise f.error(f"wall profile {w}: number of points must be >= 1, found {n}", line,
                              f"n[{w}]")
    walls: list[WallProfile] = []
    for w, n in enumerate(sizes, 1):
        dist, line = r.list_values(n, float, "s", f"wall profile {w} distances")
        rec, _ = r.list_values(n, float, "r", f"wall profile {w} recesses")
        walls.append(WallProfile(dist, rec, line=line))
        if any(b < a for a, b in zip(dist, dist[1:])):
            log.warning("%s:%d: wall profile %d distances are not ascending; the interpolation "
                        "(s_i <= e < s_i+1) will skip the descending parts", f.name, line, w)

    (xt, ta, base), _ = r.line_values([("xt", float), ("ta", float), ("d_base", float)],
                                      "taper/base line 'xt ta d_base'")
    (crown, camber, twist), _ = r.line_values([("crown", float), ("camber", float), ("twist", float)],
                                              "deformation line 'crown camber twist'")
    r.skip_blank()
    line = f.line_no
    if f.at_end():
        raise f.error("missing points-of-interest x line (end of file)", line, "poi_x")
    tokens, _ = _tokenize_record(f.skip("points-of-interest x line"))
    if len(tokens) < 4:
        raise f.error(f"points of interest: at least 4 x values are required on one line, "
                      f"found {len(tokens)}", line, "poi_x")
    poi_x = [r._convert(t, float, f"poi_x[{i + 1}]", line) for i, t in enumerate(tokens)]
    poi_y, _ = r.list_values(len(poi_x), float, "poi_y", "points-of-interest y line")
    # nothing after the second POI line is read (``docs/file-formats.md`` §4.1)
    if KNOWN_FORMAT_VERSION not in title.split()[-1:]:
        log.info("%s: title %r does not carry format version %s", f.name, title.strip(),
                 KNOWN_FORMAT_VERSION)
    return Rail(title=title, subtitle=subtitle, length=length, width=width, thickness=thickness,
                rails=rails, walls=walls, taper_length=xt, taper_angle=ta, base_recess=base,
                crown=crown, camber=camber, twist=twist, poi_x=poi_x, poi_y=poi_y,
                path=str(f.path))


#: A rail vertex further outside the slider than this fraction of L is reported.
OUTSIDE_TOLERANCE = 0.05


def _segments_cross(p1, p2, q1, q2) -> bool:
    """The open segments p1-p2 and q1-q2 cross (a proper intersection, not a shared end)."""
    def orient(a, b, c):
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        return (v > 0) - (v < 0)
    o1, o2 = orient(p1, p2, q1), orient(p1, p2, q2)
    o3, o4 = orient(q1, q2, p1), orient(q1, q2, p2)
    return o1 * o2 < 0 and o3 * o4 < 0


def rail_warnings(rail: Rail) -> list[str]:
    """Legal but unusual rail geometry, one message each (``rail.dat:LINE: ...``).

    * a rail whose outline crosses itself: the inside test of a point (even-odd rule)
      then leaves holes in the rail where the outline overlaps;
    * a vertex more than :data:`OUTSIDE_TOLERANCE` x L outside the slider ``0..L x 0..W``:
      the part outside is cut off by the slider edge (usually a unit error, mm for m).
    """
    out = []
    name = Path(rail.path).name if rail.path else "rail.dat"
    tol = OUTSIDE_TOLERANCE * rail.length
    for k, r in enumerate(rail.rails, 1):
        pts = list(zip(r.x, r.y))
        n = len(pts)
        for j, (x, y) in enumerate(pts):
            if not (-tol <= x <= rail.length + tol and -tol <= y <= rail.width + tol):
                out.append(f"{name}:{(r.line or 0) + 1 + j}: rail {k} vertex {j + 1} ({x:.6g}, {y:.6g}) m "
                           f"lies outside the slider (0..{rail.length:.6g} x 0..{rail.width:.6g} m); "
                           "the part of the rail outside is cut off")
                break
        crossed = None
        if n <= 200:
            edges = [(pts[j], pts[(j + 1) % n]) for j in range(n)]
            for a in range(n):
                for b in range(a + 2, n):
                    if a == 0 and b == n - 1:
                        continue
                    if _segments_cross(*edges[a], *edges[b]):
                        crossed = (a, b)
                        break
                if crossed:
                    break
        if crossed:
            a, b = crossed
            out.append(f"{name}:{r.line}: rail {k} outline intersects itself (edge {a + 1} crosses edge "
                       f"{b + 1}); where it overlaps, the even-odd inside test leaves holes in the rail")
    return out


def read_rail(path: str | Path) -> Rail:
    """Read ``rail.dat`` (``docs/file-formats.md`` §4.3).  Raises :class:`InputError` on bad input;
    unusual geometry (:func:`rail_warnings`) is reported in the run log."""
    rail = _read(ListDirectedFile(path, name=None))
    for w in rail_warnings(rail):
        log.warning("%s", w)
    return rail


def parse_rail_text(text: str, name: str = "rail.dat") -> Rail:
    """Parse rail.dat content given as a string (``name`` is used in error messages)."""
    return _read(ListDirectedFile(name, text=text, name=name))


# --------------------------------------------------------------------- writing
def format_rail(rail: Rail) -> str:
    """The text of a rail.dat holding exactly ``rail``'s values (round-trips)."""
    out = [rail.title.rstrip("\n"), rail.subtitle.rstrip("\n"),
           format_list([float(rail.length), float(rail.width), float(rail.thickness)]),
           format_list([len(rail.rails), len(rail.walls)])]
    for r in rail.rails:
        if not (len(r.x) == len(r.y) == len(r.wall)) or len(r.x) < 3:
            raise ValueError("rail polygon: x, y and wall lists must have the same length >= 3")
        if len(r.recess) != (3 if r.kind == 0 else 1):
            raise ValueError("rail polygon: a step rail has 1 recess, a ramp (kind 0) 3")
        out.append(format_list([len(r.x), int(r.kind)]))
        for x, y, w in zip(r.x, r.y, r.wall):
            out.append(format_list([float(x), float(y), int(w)]))
        out.append(format_list([float(v) for v in r.recess]))
    if rail.walls:
        out.append(format_list([len(w.distance) for w in rail.walls]))
        for w in rail.walls:
            if len(w.distance) != len(w.recess) or not w.distance:
                raise ValueError("wall profile: distance and recess lists must have the same length >= 1")
            out.append(format_list([float(v) for v in w.distance]))
            out.append(format_list([float(v) for v in w.recess]))
    out.append(format_list([float(rail.taper_length), float(rail.taper_angle), float(rail.base_recess)]))
    out.append(format_list([float(rail.crown), float(rail.camber), float(rail.twist)]))
    if len(rail.poi_x) != len(rail.poi_y) or len(rail.poi_x) < 4:
        raise ValueError("points of interest: as many y as x values, at least 4")
    out.append(format_list([float(v) for v in rail.poi_x]))
    out.append(format_list([float(v) for v in rail.poi_y]))
    return "\n".join(out) + "\n"


def write_rail(rail: Rail, path: str | Path) -> None:
    """Write ``rail`` as a rail.dat that :func:`read_rail` reads back to equal values."""
    Path(path).write_text(format_rail(rail))


# --------------------------------------------------------------------- Usergeom files
@dataclass
class UserGeometry:
    """One CML Air user-defined geometry file ``UsergeomNN.dat`` (``docs/file-formats.md`` §4.4.6).

    CML Air only (``UserDefGeom.f90``); the dynamic code has no equivalent.

    Attributes:
        bounds: ``(x_low, x_up, y_low, y_up)`` in **mm** from the 4-word header line, or
            ``None`` for the old 2-word header (then CML Air uses 0..1 and 0..W/L, divided
            by L in mm like the 4-word values, which it treats as mm: a CML Air quirk kept
            by the geometry layer).
        table: ``nx`` rows of ``ny`` heights in **nm**, positive towards the disk (subtracted
            from the recess), on the uniform grid spanning the bounds.
    """

    bounds: tuple[float, float, float, float] | None
    table: list[list[float]]
    path: str | None = field(default=None, compare=False, repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.table), len(self.table[0]) if self.table else 0)


def read_user_geometry(path: str | Path) -> UserGeometry:
    """Read one ``UsergeomNN.dat``: header ``xlow xup ylow yup`` (mm) then ``nx ny``, then
    ``nx`` records of ``ny`` values (nm); or the old header ``nx ny`` alone.

    Decision: tables need at least 3 x 3 points (the quadratic interpolation reads three
    rows and columns; CML Air would index out of bounds).
    """
    f = ListDirectedFile(path)
    r = _Reader(f)
    if f.at_end():
        raise f.error("empty user geometry file", 1, "header")
    words = len(_tokenize_record(f.peek())[0])
    if words == 4:
        b, _ = r.line_values([("x_low", float), ("x_up", float), ("y_low", float), ("y_up", float)],
                             "user geometry bounds 'xlow xup ylow yup' (mm)")
        bounds = tuple(b)
        if not (bounds[1] > bounds[0] and bounds[3] > bounds[2]):
            raise f.error("user geometry bounds must satisfy xlow < xup and ylow < yup", 1, "x_up")
    elif words == 2:
        bounds = None
    else:
        raise f.error(f"the first line must hold 4 values (xlow xup ylow yup, mm) or 2 (nx ny), "
                      f"found {words}", 1, "header")
    (nx, ny), line = r.line_values([("nx", int), ("ny", int)], "user geometry size 'nx ny'")
    if nx < 3 or ny < 3:
        raise f.error(f"user geometry tables need nx, ny >= 3, found {nx} x {ny}", line, "nx")
    table = []
    for i in range(nx):
        row, _ = r.list_values(ny, float, f"h[{i + 1}]", f"user geometry row {i + 1} of {nx}")
        table.append(row)
    return UserGeometry(bounds, table, path=str(path))


def read_user_geometries(dirpath: str | Path) -> list[UserGeometry]:
    """All ``Usergeom01.dat``, ``Usergeom02.dat``, ... in ``dirpath`` (CML Air stops at the
    first missing number)."""
    out = []
    d = Path(dirpath)
    k = 1
    while k < 100:
        p = d / f"Usergeom{k:02d}.dat"
        if not p.is_file():
            break
        out.append(read_user_geometry(p))
        k += 1
    return out


def write_user_geometry(ug: UserGeometry, path: str | Path) -> None:
    """Write a ``UsergeomNN.dat`` that :func:`read_user_geometry` reads back exactly."""
    lines = []
    if ug.bounds is not None:
        lines.append(format_list([float(v) for v in ug.bounds]))
    nx, ny = ug.shape
    lines.append(format_list([nx, ny]))
    lines += [format_list([float(v) for v in row]) for row in ug.table]
    Path(path).write_text("\n".join(lines) + "\n")
