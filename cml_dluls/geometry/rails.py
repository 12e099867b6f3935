"""Solver-ready slider geometry from a :class:`~cml_dluls.io.rail.Rail`.

Described in ``docs/file-formats.md`` §4.4 and ``docs/numerics.md`` §4.1 (the
legacy ``rail.f: norm_rail``, ``wall_profile``, ``colinear``).  :func:`prepare_geometry` does what the legacy
codes do at load time:

1. normalise lengths by the slider length ``xl`` and heights by the height scale
   ``hm`` (the dynamic code always uses ``hm = 10 nm``, :data:`LEGACY_HM`; CML Air
   uses run.dat's ``hm`` floored at 5 nm);
2. remove colinear rail vertices (three variants, see :class:`GeometryOptions`);
3. bounding boxes, the ramp planes (3x3 cofactor inverse, in the legacy order of
   operations so that the round-off is the same), the wall-profile mitred
   vertices, the "flush" bands of the rounded convex corners and the wall boxes.

The result, :class:`SliderGeometry`, holds flat numpy arrays that the numba
kernels of :mod:`cml_dluls.geometry.recess` evaluate.  All coordinates in it are
normalised (x/L, y/L) and all recesses are in units of ``hm``.

Public API used by other layers (documented contract):

* ``prepare_geometry(rail, xl=None, yl=None, hm=LEGACY_HM, profile=None, options=None)``
* ``rail_vertices(geom_or_rail) -> list[(x ndarray, y ndarray)]`` normalised vertices
  of every rail (after colinear removal) in file order, e.g. for grid snapping;
  ``geom.xt`` is the normalised taper end.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..errors import log
from ..io.rail import Rail

__all__ = ["LEGACY_HM", "CMLAIR_MIN_HM", "GeometryOptions", "CMLAIR_OPTIONS", "SliderGeometry",
           "prepare_geometry", "rail_vertices", "remove_colinear"]

#: Height scale of the dynamic code: ``init.f`` sets ``hm = 1.0d-08`` whatever the deck says.
LEGACY_HM = 1.0e-8
#: CML Air floors its height scale (run.dat ``hm``) at 5 nm (``READRUN``).
CMLAIR_MIN_HM = 5.0e-9
#: The colinear tolerance is the single-precision literal ``1.e-08`` (``docs/numerics.md`` §14).
COLINEAR_TOL = float(np.float32(1.0e-8))
#: ``intersection`` warns below this single-precision literal ``1.e-30``.
INTERSECTION_TOL = float(np.float32(1.0e-30))


@dataclass(frozen=True)
class GeometryOptions:
    """Load-time choices where the codes differ (``docs/file-formats.md`` §4.6).

    colinear:
        ``"legacy"``: the dynamic code's scan (``rail.f: colinear``): triples starting
        at the third vertex, restart at the fourth after a removal, coordinates and
        wall indices shifted together (``docs/numerics.md``, switch ``colinear_scan_quirk``);
        ``"cmlair"``: the same scan, but only the coordinates are shifted (CML Air
        ``init.f90: colinear``; the wall indices after a removed vertex are then
        misaligned by one);
        ``"all"``: corrected: every cyclic triple is tested until none is colinear;
        the merged edge keeps the wall index of its first part.
    apply_taper:
        apply the leading-edge taper ``r = max(r, ta*xt*(1 - x/xt))`` for x < xt (CML
        Air does; the dynamic code reads the taper but never applies it: ``docs/numerics.md``, switch ``taper_height_ignored``).
    """

    colinear: str = "all"
    apply_taper: bool = True

    @classmethod
    def from_profile(cls, profile) -> "GeometryOptions":
        """Options for a :class:`~cml_dluls.profiles.NumericsProfile` (switches ``colinear_scan_quirk``, ``taper_height_ignored``)."""
        return cls(colinear="legacy" if profile.colinear_scan_quirk else "all",
                   apply_taper=not profile.taper_height_ignored)


#: What CML Air's quick solver does (reference for ``cml-dluls geometry``).
CMLAIR_OPTIONS = GeometryOptions(colinear="cmlair", apply_taper=True)


@dataclass(frozen=True, eq=False)
class SliderGeometry:
    """Normalised rail geometry ready for the recess kernels.

    Lengths are divided by ``xl`` (so x runs 0..1 and y 0..``yl``), recesses by ``hm``.
    Per-rail arrays have one row per rail in file order; vertex arrays are padded to
    the largest rail and carry two wrap-around columns (index ``npts`` = vertex 0,
    ``npts+1`` = vertex 1).  Wall numbers are 1-based (0 = no profile).
    """

    xl: float
    yl: float
    hm: float
    npts: np.ndarray          # (nr,) int64
    xr: np.ndarray            # (nr, maxp+2)
    yr: np.ndarray
    wall: np.ndarray          # (nr, maxp+1) int64, column npts = column 0
    kind: np.ndarray          # (nr,) int64, 0 = ramp
    hstep: np.ndarray         # (nr,) step recess / hm (first ramp recess for ramps)
    cramp: np.ndarray         # (nr, 3) plane coefficients r = c0 x + c1 y + c2 (ramps)
    bbox: np.ndarray          # (nr, 4) xmin, xmax, ymin, ymax
    walled: np.ndarray        # (nr,) bool: step rail above the base recess
    xwi: np.ndarray           # (nr, maxp+1) inner mitred wall vertices, column npts = column 0
    ywi: np.ndarray
    xwo: np.ndarray           # outer mitred wall vertices
    ywo: np.ndarray
    flx_lo: np.ndarray        # (nr, maxp) flush band outer line, lower/upper end
    fly_lo: np.ndarray
    flx_up: np.ndarray
    fly_up: np.ndarray
    wbox: np.ndarray          # (nr, maxp, 4) xmin, xmax, ymin, ymax of each wall quad
    rwbox: np.ndarray         # (nr, 4) union of the wall boxes of the profiled edges (a pre-filter)
    nwp: np.ndarray           # (nw,) int64 wall-profile point counts
    wpt: np.ndarray           # (nw, maxwp) distances / xl
    wrc: np.ndarray           # (nw, maxwp) recesses / hm
    rebase: float
    crown: float
    camber: float
    twist: float
    xt: float                 # taper end / xl
    ht: float                 # taper depth xt*ta / hm
    apply_taper: bool
    poi_x: np.ndarray = field(default_factory=lambda: np.zeros(0))
    poi_y: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: CML Air user-defined geometry regions (``docs/file-formats.md`` §4.4.6): bounds (nreg, 4) normalised
    #: x_low, x_up, y_low, y_up; sizes (nreg, 2); tables (nreg, maxnx, maxny) in nm;
    #: udg_scale converts nm to units of hm (single-precision 1e-9 / hm, as CML Air).
    udg_bounds: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    udg_sizes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    udg_tables: np.ndarray = field(default_factory=lambda: np.zeros((0, 1, 1)))
    udg_scale: float = 0.0

    @property
    def n_rails(self) -> int:
        return int(self.npts.shape[0])

    def kernel_args(self) -> tuple:
        """The arrays and scalars in the order the numba kernels take them."""
        return (self.npts, self.xr, self.yr, self.wall, self.kind, self.hstep, self.cramp,
                self.bbox, self.walled, self.xwi, self.ywi, self.xwo, self.ywo,
                self.flx_lo, self.fly_lo, self.flx_up, self.fly_up, self.wbox, self.rwbox,
                self.nwp, self.wpt, self.wrc, float(self.rebase), float(self.crown),
                float(self.camber), float(self.twist), float(self.yl), float(self.xt),
                float(self.ht), bool(self.apply_taper), self.udg_bounds, self.udg_sizes,
                self.udg_tables, float(self.udg_scale))


# ----------------------------------------------------------------- colinear
def _colinear_det(x, y, i1, i2, i3) -> float:
    a1 = y[i2] - y[i1]
    a2 = y[i3] - y[i2]
    b1 = x[i1] - x[i2]
    b2 = x[i2] - x[i3]
    return a1 * b2 - a2 * b1


def remove_colinear(x: list[float], y: list[float], wall: list[int], mode: str,
                    rail_no: int = 0) -> tuple[list[float], list[float], list[int]]:
    """Remove colinear vertices of one rail (normalised coordinates), see :class:`GeometryOptions`.

    Returns new lists; a log message is written for every removal (the legacy codes
    print "Removing colinear point in rail k").
    """
    x, y, wall = list(x), list(y), list(wall)
    n = len(x)
    if n <= 2:
        return x, y, wall
    if mode in ("legacy", "cmlair"):
        j = 3  # 1-based vertex index of the first point of the tested triple
        while j <= n:
            i1, i2, i3 = j, j + 1, j + 2
            if i2 > n:
                i2, i3 = 1, 2
            if i3 > n:
                i3 = 1
            if abs(_colinear_det(x, y, i1 - 1, i2 - 1, i3 - 1)) < COLINEAR_TOL:
                log.info("Removing colinear point in rail %d", rail_no)
                del x[i2 - 1]
                del y[i2 - 1]
                if mode == "legacy":
                    del wall[i2 - 1]
                else:
                    # CML Air shifts only the coordinates: the index list keeps its
                    # length; its last entry is then unused.
                    pass
                n -= 1
                j = 3
            j += 1
        if mode == "cmlair":
            wall = wall[:n]
        return x, y, wall
    if mode != "all":
        raise ValueError(f"unknown colinear mode {mode!r}")
    changed = True
    while changed and n > 3:
        changed = False
        for j in range(n):
            p, q = (j - 1) % n, (j + 1) % n
            if abs(_colinear_det(x, y, p, j, q)) < COLINEAR_TOL:
                log.info("Removing colinear point in rail %d", rail_no)
                del x[j]
                del y[j]
                del wall[j]
                n -= 1
                changed = True
                break
    return x, y, wall


# ----------------------------------------------------------------- ramp plane
def _ramp_plane(x, y, h) -> tuple[float, float, float] | None:
    """Plane through (x_i, y_i, h_i), i = 0..2, by the cofactor inverse (legacy order)."""
    a11, a12, a13 = x[0], y[0], 1.0
    a21, a22, a23 = x[1], y[1], 1.0
    a31, a32, a33 = x[2], y[2], 1.0
    det = (a11 * a22 * a33 + a12 * a23 * a31 + a21 * a32 * a13
           - a13 * a22 * a31 - a12 * a21 * a33 - a32 * a23 * a11)
    if det == 0.0 or not math.isfinite(det):
        return None
    ai11 = a22 * a33 - a23 * a32
    ai12 = -(a21 * a33 - a23 * a31)
    ai13 = a21 * a32 - a31 * a22
    ai21 = -(a12 * a33 - a13 * a32)
    ai22 = a11 * a33 - a13 * a31
    ai23 = -(a11 * a32 - a12 * a31)
    ai31 = a12 * a23 - a13 * a22
    ai32 = -(a11 * a23 - a13 * a21)
    ai33 = a11 * a22 - a12 * a21
    inv = ((ai11 / det, ai21 / det, ai31 / det),
           (ai12 / det, ai22 / det, ai32 / det),
           (ai13 / det, ai23 / det, ai33 / det))
    out = []
    for row in inv:
        c = 0.0
        for a, b in zip(row, h):
            c = c + a * b
        out.append(c)
    return out[0], out[1], out[2]


# ----------------------------------------------------------------- walls
def _intersection(clock, x1, y1, x2, y2, x3, y3, di1, do1, di2, do2):
    """Inner and outer mitred wall vertices at (x2, y2) (offset lines intersected)."""
    a1 = y2 - y1
    a2 = y3 - y2
    b1 = x1 - x2
    b2 = x2 - x3
    c1 = x1 * y2 - x2 * y1
    c2 = x2 * y3 - x3 * y2
    coe1 = math.sqrt(a1 * a1 + b1 * b1)
    coe2 = math.sqrt(a2 * a2 + b2 * b2)
    c1i = c1 - coe1 * di1 * clock
    c2i = c2 - coe2 * di2 * clock
    c1o = c1 - coe1 * do1 * clock
    c2o = c2 - coe2 * do2 * clock
    det = a1 * b2 - a2 * b1
    if abs(det) < INTERSECTION_TOL:
        log.warning("wall profile: colinear rail vertices at (%g, %g) (division by zero in "
                    "the wall intersection)", x2, y2)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.float64(det)
        xi = float(np.float64(c1i * b2 - c2i * b1) / d)
        yi = float(np.float64(a1 * c2i - a2 * c1i) / d)
        xo = float(np.float64(c1o * b2 - c2o * b1) / d)
        yo = float(np.float64(a1 * c2o - a2 * c1o) / d)
    return xi, yi, xo, yo


def _orientation(x, y, n) -> float:
    """clock = -1 or +1 from the vertex of largest y (or smallest y if that is vertex 1)."""
    ymax, ymin = -1.0, 1.0
    iymax = iymin = -1
    for i in range(n):
        if y[i] > ymax:
            ymax, iymax = y[i], i
        if y[i] < ymin:
            ymin, iymin = y[i], i
    # decision: the legacy start values (-1, 1) leave the index unset when every y is
    # >= 1 (or <= -1); fall back to the true extreme then.
    if iymax < 0:
        iymax = int(np.argmax(y[:n]))
    if iymin < 0:
        iymin = int(np.argmin(y[:n]))
    im = iymin if iymax == 0 else iymax
    pm, nm = (im - 1) % n, (im + 1) % n
    if (x[im] - x[pm]) * (y[nm] - y[im]) > (x[nm] - x[im]) * (y[im] - y[pm]):
        return -1.0
    return 1.0


# ----------------------------------------------------------------- prepare
def prepare_geometry(rail: Rail, xl: float | None = None, yl: float | None = None,
                     hm: float = LEGACY_HM, profile=None,
                     options: GeometryOptions | None = None,
                     user_geometry: Sequence | None = None) -> SliderGeometry:
    """Normalise ``rail`` and precompute everything the recess kernels need.

    Args:
        rail: the parsed rail.dat (file units).
        xl: slider length (m) used to normalise lengths; default ``rail.length``
            (the dynamic code uses the deck's value, which must agree).
        yl: normalised slider width W/L; default ``rail.width / xl``.
        hm: height scale (m): :data:`LEGACY_HM` for the dynamic code, run.dat ``hm``
            floored at :data:`CMLAIR_MIN_HM` for CML Air.
        profile: a :class:`~cml_dluls.profiles.NumericsProfile`; selects the options
            when ``options`` is not given (default: corrected behaviour).
        options: explicit :class:`GeometryOptions`.
        user_geometry: CML Air ``UsergeomNN.dat`` tables
            (:class:`~cml_dluls.io.rail.UserGeometry`), CML Air only; their heights are
            subtracted after crown/camber/twist.

    Raises:
        InputError: a ramp rail whose first three vertices are colinear.
    """
    if options is None:
        options = GeometryOptions.from_profile(profile) if profile is not None else GeometryOptions()
    xl = float(rail.length if xl is None else xl)
    yl = float(rail.width / xl if yl is None else yl)
    hm = float(hm)
    if not (xl > 0.0 and yl > 0.0 and hm > 0.0) or not all(map(math.isfinite, (xl, yl, hm))):
        raise ValueError(f"prepare_geometry: xl, yl and hm must be positive (got {xl}, {yl}, {hm})")
    nw = len(rail.walls)
    nr = len(rail.rails)

    # vertices: normalise, colinear removal
    polys = []
    for k, r in enumerate(rail.rails, 1):
        xs = [v / xl for v in r.x]
        ys = [v / xl for v in r.y]
        ws = []
        for j, w in enumerate(r.wall, 1):
            if w < 0 or w > nw:
                # decision: CML Air's checkRail resets an index > nWalls to 0; the dynamic
                # code would read out of bounds.  Negative indices are zeroed too.
                log.warning("%s: rail %d vertex %d: wall index %d outside 0..%d, using 0 "
                            "(vertical wall)", rail.path or "rail.dat", k, j, w, nw)
                w = 0
            ws.append(int(w))
        xs, ys, ws = remove_colinear(xs, ys, ws, options.colinear, k)
        polys.append((xs, ys, ws))
    maxp = max([len(p[0]) for p in polys], default=1)

    npts = np.zeros(nr, dtype=np.int64)
    xr = np.zeros((nr, maxp + 2))
    yr = np.zeros((nr, maxp + 2))
    wall = np.zeros((nr, maxp + 1), dtype=np.int64)
    kind = np.zeros(nr, dtype=np.int64)
    hstep = np.zeros(nr)
    cramp = np.zeros((nr, 3))
    bbox = np.zeros((nr, 4))
    for k, ((xs, ys, ws), r) in enumerate(zip(polys, rail.rails)):
        n = len(xs)
        npts[k] = n
        xr[k, :n] = xs
        yr[k, :n] = ys
        xr[k, n], yr[k, n] = xs[0], ys[0]
        xr[k, n + 1], yr[k, n + 1] = xs[1], ys[1]
        wall[k, :n] = ws
        wall[k, n] = ws[0]
        kind[k] = r.kind
        # bounding box: the legacy starts from min = 1, max = 0
        bbox[k] = (min([1.0] + xs), max([0.0] + xs), min([1.0] + ys), max([0.0] + ys))
        hs = [v / hm for v in r.recess]
        hstep[k] = hs[0]
        if r.kind == 0:
            # d1..d3 belong to the file's first three vertices.  The legacy scans fit the
            # plane after the colinear removal (which may have removed one of them);
            # decision for the corrected scan: fit it through the vertices as written.
            if options.colinear == "all":
                px, py = [v / xl for v in r.x[:3]], [v / xl for v in r.y[:3]]
            else:
                px, py = xs, ys
            plane = _ramp_plane(px, py, hs)
            if plane is None:
                raise rail.error(f"rail {k + 1} is a ramp whose first three vertices are colinear "
                                 "(the plane through them is undefined)", r.line, "x")
            cramp[k] = plane

    nwp = np.array([w.n_points for w in rail.walls], dtype=np.int64)
    maxwp = int(nwp.max()) if nw else 1
    wpt = np.zeros((nw, maxwp))
    wrc = np.zeros((nw, maxwp))
    for w, prof in enumerate(rail.walls):
        wpt[w, :prof.n_points] = [v / xl for v in prof.distance]
        wrc[w, :prof.n_points] = [v / hm for v in prof.recess]
    rebase = rail.base_recess / hm

    walled = np.array([(kind[k] != 0 and hstep[k] < rebase) for k in range(nr)], dtype=np.bool_)
    xwi = np.zeros((nr, maxp + 1))
    ywi = np.zeros((nr, maxp + 1))
    xwo = np.zeros((nr, maxp + 1))
    ywo = np.zeros((nr, maxp + 1))
    flx_lo = np.zeros((nr, maxp))
    fly_lo = np.zeros((nr, maxp))
    flx_up = np.zeros((nr, maxp))
    fly_up = np.zeros((nr, maxp))
    for k in range(nr):
        if not walled[k]:
            continue
        n = int(npts[k])
        x, y, ws = xr[k], yr[k], wall[k]
        clock = _orientation(x, y, n)
        for i in range(n):
            p, q = (i - 1) % n, (i + 1) % n
            iwm, iw = ws[p], ws[i]
            di1, do1 = (0.0, 0.0) if iwm == 0 else (wpt[iwm - 1, 0], wpt[iwm - 1, nwp[iwm - 1] - 1])
            di2, do2 = (0.0, 0.0) if iw == 0 else (wpt[iw - 1, 0], wpt[iw - 1, nwp[iw - 1] - 1])
            xwi[k, i], ywi[k, i], xwo[k, i], ywo[k, i] = _intersection(
                clock, x[p], y[p], x[i], y[i], x[q], y[q], di1, do1, di2, do2)
        xwi[k, n], ywi[k, n], xwo[k, n], ywo[k, n] = xwi[k, 0], ywi[k, 0], xwo[k, 0], ywo[k, 0]
        # flush bands of the rounded convex corners: the inner wall line translated
        # outward by the nominal wall width, perpendicular to the edge
        for i in range(n):
            iw = ws[i]
            if iw <= 0:
                flx_lo[k, i], fly_lo[k, i] = xwi[k, i], ywi[k, i]
                flx_up[k, i], fly_up[k, i] = xwi[k, i + 1], ywi[k, i + 1]
                continue
            xm = xwi[k, i + 1] - xwi[k, i]
            ym = ywi[k, i + 1] - ywi[k, i]
            mag = math.sqrt(xm * xm + ym * ym)
            dnom = wpt[iw - 1, nwp[iw - 1] - 1] - wpt[iw - 1, 0]
            pct = dnom / mag if mag > 0.0 else 0.0
            xm, ym = -ym, xm
            xm = xm * pct * clock
            ym = ym * pct * clock
            flx_lo[k, i], fly_lo[k, i] = xm + xwi[k, i], ym + ywi[k, i]
            flx_up[k, i], fly_up[k, i] = xm + xwi[k, i + 1], ym + ywi[k, i + 1]
    wbox = np.zeros((nr, maxp, 4))
    for k in range(nr):
        n = int(npts[k])
        for i in range(n):
            xs4 = (xwi[k, i], xwi[k, i + 1], xwo[k, i], xwo[k, i + 1])
            ys4 = (ywi[k, i], ywi[k, i + 1], ywo[k, i], ywo[k, i + 1])
            wbox[k, i] = (min(xs4), max(xs4), min(ys4), max(ys4))
    rwbox = np.empty((nr, 4))
    rwbox[:, 0] = rwbox[:, 2] = np.inf
    rwbox[:, 1] = rwbox[:, 3] = -np.inf
    for k in range(nr):
        for i in range(int(npts[k])):
            if wall[k, i] != 0:
                rwbox[k, 0] = min(rwbox[k, 0], wbox[k, i, 0])
                rwbox[k, 1] = max(rwbox[k, 1], wbox[k, i, 1])
                rwbox[k, 2] = min(rwbox[k, 2], wbox[k, i, 2])
                rwbox[k, 3] = max(rwbox[k, 3], wbox[k, i, 3])

    udg = _user_geometry_arrays(user_geometry or (), xl, rail.width, hm)
    return SliderGeometry(
        **udg, xl=xl, yl=yl, hm=hm, npts=npts, xr=xr, yr=yr, wall=wall, kind=kind, hstep=hstep,
        cramp=cramp, bbox=bbox, walled=walled, xwi=xwi, ywi=ywi, xwo=xwo, ywo=ywo,
        flx_lo=flx_lo, fly_lo=fly_lo, flx_up=flx_up, fly_up=fly_up, wbox=wbox, rwbox=rwbox,
        nwp=nwp, wpt=wpt, wrc=wrc, rebase=rebase, crown=rail.crown / hm,
        camber=rail.camber / hm, twist=rail.twist / hm, xt=rail.taper_length / xl,
        ht=(rail.taper_length * rail.taper_angle) / hm, apply_taper=bool(options.apply_taper),
        poi_x=np.array([v / xl for v in rail.poi_x]), poi_y=np.array([v / xl for v in rail.poi_y]))


#: CML Air multiplies the user heights (nm) by the single-precision literal 0.000000001.
UDG_NM = float(np.float32(1.0e-9))


def _user_geometry_arrays(ugs, xl: float, width: float, hm: float) -> dict:
    """Flatten user-geometry tables for the kernels (``UserDefGeom.f90: ReadUDG``).

    Bounds in mm are divided by ``xl * 1000``.  The old 2-word header gives bounds
    (0, 1, 0, W) where W is the slider width **in metres** (ReadUDG runs before the width
    is normalised) - both then treated as mm, a CML Air quirk reproduced here.
    """
    n = len(ugs)
    if n == 0:
        return {}
    mx = max(u.shape[0] for u in ugs)
    my = max(u.shape[1] for u in ugs)
    b = np.zeros((n, 4))
    sz = np.zeros((n, 2), dtype=np.int64)
    t = np.zeros((n, mx, my))
    for k, u in enumerate(ugs):
        raw = u.bounds if u.bounds is not None else (0.0, 1.0, 0.0, width)
        b[k] = [v / (xl * 1000.0) for v in raw]
        sz[k] = u.shape
        t[k, :u.shape[0], :u.shape[1]] = np.asarray(u.table, dtype=np.float64)
    return dict(udg_bounds=b, udg_sizes=sz, udg_tables=t, udg_scale=UDG_NM / hm)


def rail_vertices(geom: SliderGeometry | Rail, **kwargs) -> list[tuple[np.ndarray, np.ndarray]]:
    """Normalised (x/L, y/L) vertices of every rail, file order, after colinear removal.

    ``geom`` may be a :class:`SliderGeometry` or a :class:`Rail` (then prepared with
    ``kwargs`` passed to :func:`prepare_geometry`).  This is what the legacy
    ``snapgrid`` takes its control coordinates from.
    """
    if isinstance(geom, Rail):
        geom = prepare_geometry(geom, **kwargs)
    out = []
    for k in range(geom.n_rails):
        n = int(geom.npts[k])
        out.append((geom.xr[k, :n].copy(), geom.yr[k, :n].copy()))
    return out
