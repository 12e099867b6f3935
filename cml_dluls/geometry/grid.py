"""The air-bearing grid: size rules, sectioned grid, snapping, old grids, the pipeline.

Numerics: ``docs/numerics.md`` §5 (§5.1 size rules, §5.2 sectioned grid, §5.3
snapping, §5.4 adaptive grid, in :mod:`.adaptive`), §1 steps 5-9 and §13 (order
of the pre-processing), §16 items 19-21; section numbers below are that file's.

Coordinates are normalised by the slider length ``xl``: x runs over [0, 1], y
over [0, yl] with ``yl`` = width / length (the deck's ``yl/xl``).  Arrays are
0-based; where the legacy code's 1-based indices matter the docstrings say so.

The pre-processing order (§1, steps 5-9):

1. ``ioldgrid = 0``: sectioned geometric grid (:func:`sectioned_grid`) on the
   16n+2 sizes of :func:`grid_size`; ``ioldgrid = 1``: the saved ``x.dat``,
   ``y.dat`` as ``read_case`` read them (:func:`grid_from_saved`, :func:`old_grid`);
2. ``ioldgrid = 0`` or ``iadapt = 1``: snap grid lines to the rail vertices;
3. ``iadapt = 1``: steady pressure on that grid, one adaptive re-grid, snap
   again (the solver is a callable, see :func:`build_grid`).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np
from numba import njit

from ..errors import InputError
from ..profiles import CORRECTED, NumericsProfile
from .adaptive import AdaptiveResult, adaptive_grid

log = logging.getLogger("cml_dluls.geometry.grid")

#: work-array limit of the legacy adaptive and snapping routines (§15)
MAX_GRID_POINTS = 1010
#: de-duplication tolerance of the snapping control values (``sort(1.d-3, ...)``)
SNAP_DEDUP_TOL = 1.0e-3


# ---------------------------------------------------------------------------
# 5.1 size rules
# ---------------------------------------------------------------------------
def _nint(v: float) -> int:
    """Fortran ``NINT``: round to nearest, halves away from zero."""
    return int(math.copysign(math.floor(abs(v) + 0.5), v))


def round_grid_size(n: int) -> int:
    """The new-grid size rule ``max(nint((n - 2.0)/16.0)*16 + 2, 34)`` (§5.1).

    The division is single precision in the Fortran (``2.0`` and ``16.0`` are
    REAL literals); it is exact for every grid size, but is done in float32 here
    all the same.
    """
    q = float(np.float32(np.float32(n) - np.float32(2.0)) / np.float32(16.0))
    return max(_nint(q) * 16 + 2, 34)


def grid_size(nx: int, ny: int, ioldgrid: int = 0) -> tuple[int, int]:
    """Grid sizes the legacy code uses for deck values ``nx``, ``ny`` (§5.1).

    New grid: both rounded to 16n + 2 (n >= 2), with a warning when changed.
    Old grid: the deck sizes are returned unchanged (the 16n+1 rule is applied
    by :func:`old_grid` once the saved coordinates are known).
    """
    if ioldgrid == 1:
        return int(nx), int(ny)
    out = []
    for name, n in (("nx", nx), ("ny", ny)):
        m = round_grid_size(int(n))
        if m != n:
            log.warning("grid size %s = %d is not of the form 16n+2 (n >= 2): using %s = %d",
                        name, n, name, m)
        out.append(m)
    nxo, nyo = out
    if nyo > nxo:
        # §16 item 18: the Reynolds solver's work arrays are sized by nx and reused for y lines
        log.warning("ny = %d > nx = %d: the legacy Reynolds solver requires ny <= nx", nyo, nxo)
    if nxo > MAX_GRID_POINTS or nyo > MAX_GRID_POINTS:
        log.warning("grid %d x %d exceeds the legacy limit of %d points per direction",
                    nxo, nyo, MAX_GRID_POINTS)
    return nxo, nyo


# ---------------------------------------------------------------------------
# the grid object
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Grid:
    """A tensor-product air-bearing grid (normalised by the slider length).

    ``ixtr``/``jytr`` map the *user* nodes (those written to the outputs and
    used by the force integration) to grid indices, 0-based.  Without an
    inserted point (``igp1 = 0``) they are the identity of length nx / ny.
    With an old 16n+1 grid (``igp1 = 1``, §5.1) a point was inserted
    before the end: the maps have one entry less than the grid and the last
    user node maps to the last grid node (the legacy's ``ixtr(nx-1) = nx``),
    skipping the inserted midpoint.
    """
    x: np.ndarray
    y: np.ndarray
    ixtr: np.ndarray = field(default=None)  # type: ignore[assignment]
    jytr: np.ndarray = field(default=None)  # type: ignore[assignment]
    igp1: int = 0

    def __post_init__(self):
        object.__setattr__(self, "x", np.asarray(self.x, dtype=np.float64))
        object.__setattr__(self, "y", np.asarray(self.y, dtype=np.float64))
        if self.ixtr is None:
            object.__setattr__(self, "ixtr", np.arange(self.x.size))
        if self.jytr is None:
            object.__setattr__(self, "jytr", np.arange(self.y.size))

    @property
    def nx(self) -> int:
        return int(self.x.size)

    @property
    def ny(self) -> int:
        return int(self.y.size)

    def with_coords(self, x: np.ndarray, y: np.ndarray) -> "Grid":
        """The same grid topology (sizes, index maps) with new coordinates."""
        if len(x) != self.nx or len(y) != self.ny:
            raise ValueError("with_coords keeps the grid sizes")
        return Grid(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64),
                    self.ixtr, self.jytr, self.igp1)


# ---------------------------------------------------------------------------
# 5.2 sectioned geometric grid
# ---------------------------------------------------------------------------
def sectioned_axis(n: int, ends: Sequence[float], end_indices: Sequence[int],
                   ratios: Sequence[float], length: float, symmetric: bool = False) -> np.ndarray:
    """One axis of the sectioned geometric grid (``grid.f: get_grids``, §5.2).

    ``ends``: section end coordinates ``xnt(2..ns)`` (normalised), ``end_indices``:
    the 1-based end node numbers ``nxt(2..ns)``, ``ratios``: expansion ratios
    ``dxr(1..ns)``; ``length`` is 1 for x and ``yl`` for y.  With ``symmetric``
    (the y grid of ``isymmetry = 1``) the sections describe the half width:
    the last ends at ``length/2`` with node ``n//2 + 1``; when ``n`` is even
    the centre line falls midway between nodes ``n/2`` and ``n/2 + 1``; the
    other half is mirrored.

    Each section is built with a unit first step multiplied by the ratio, then
    rescaled so that it ends at its end coordinate; the rescaled positions are
    accumulated again (so the last node is the end coordinate up to rounding,
    as in the Fortran).
    """
    ns = len(ratios)
    if len(ends) != ns - 1 or len(end_indices) != ns - 1:
        raise ValueError("sections: need ns-1 end coordinates and end indices for ns ratios")
    xnt = [0.0] + [float(v) for v in ends] + [length / 2 if symmetric else float(length)]
    nxt = [1] + [int(v) for v in end_indices] + [int(n // 2) + 1 if symmetric else int(n)]
    for s in range(ns):
        if not nxt[s] < nxt[s + 1] <= n:
            raise ValueError(f"section end indices must increase within 1..{n}: {nxt}")
    x = np.zeros(n + 2)     # 1-based work arrays
    dx = np.zeros(n + 2)
    for s in range(ns):
        a, b = nxt[s], nxt[s + 1]
        x[a] = xnt[s]
        dx[a] = 1.0
        for k in range(a + 1, b + 1):
            dx[k] = dx[k - 1] * ratios[s]
            x[k] = x[k - 1] + dx[k - 1]
        if symmetric and s == ns - 1 and n % 2 == 0:
            const = (xnt[s + 1] - xnt[s]) / (x[b] - xnt[s] - dx[b - 1] / 2.0)
        else:
            const = (xnt[s + 1] - xnt[s]) / (x[b] - xnt[s])
        for k in range(a + 1, b + 1):
            dx[k - 1] = dx[k - 1] * const
            x[k] = x[k - 1] + dx[k - 1]
    if symmetric:
        for k in range(n, n // 2, -1):
            x[k] = length - x[n - k + 1]
    return x[1:n + 1].copy()


@dataclass(frozen=True)
class GridControls:
    """The deck's grid controls (``dynluls.def`` grid menu), normalised.

    Section coordinates ``xnt``, ``ynt`` are normalised by the slider length
    (the deck gives metres; ``norm_rail`` divides by ``xl``).  ``yl`` is the
    normalised width, ``xt`` the normalised taper length from ``rail.dat``.
    """
    nx: int
    ny: int
    iadapt: int = 0
    isymmetry: int = 0
    ioldgrid: int = 0
    xnt: tuple = ()
    nxt: tuple = ()
    dxr: tuple = (1.0,)
    ynt: tuple = ()
    nyt: tuple = ()
    dyr: tuple = (1.0,)
    difmax: float = 100.0
    decay: float = 50.0
    ipmax: int = 0
    yl: float = 1.0
    xt: float = 0.0

    @classmethod
    def from_deck(cls, deck, *, xt: float = 0.0, xl: Optional[float] = None) -> "GridControls":
        """Build from a :class:`cml_dluls.io.deck.Deck` (``deck.grid``, ``deck.problem``) or
        any flat object with the deck's attribute names (``nx``, ``xnt``, ..., ``xl``, ``yl``).

        ``xt`` is the normalised taper length (``SliderGeometry.xt``).  ``xnt``/``ynt``
        (metres in the deck) are divided by ``xl`` as ``norm_rail`` does.
        """
        grid = getattr(deck, "grid", deck)
        prob = getattr(deck, "problem", deck)
        g = lambda name, default=None: getattr(grid, name, default)  # noqa: E731
        length = float(xl if xl is not None else getattr(prob, "xl"))
        # norm_rail: xnt(i) = xnt(i) / xl (a division, kept as such for the rounding)
        xnt = tuple(float(v) / length for v in (g("xnt", ()) or ()))
        ynt = tuple(float(v) / length for v in (g("ynt", ()) or ()))
        if int(g("ioldgrid", 0)) == 0:
            # section end indices must lie inside the grid the legacy actually builds
            # (16n+2 sizes; the symmetric y grid's sections end at ny//2 + 1)
            nxr, nyr = round_grid_size(int(g("nx"))), round_grid_size(int(g("ny")))
            ylast = nyr // 2 + 1 if int(g("isymmetry", 0)) == 1 else nyr
            for name, idx, last in (("nxt", g("nxt", ()) or (), nxr), ("nyt", g("nyt", ()) or (), ylast)):
                for k, v in enumerate(idx):
                    if not 1 < int(v) < last:
                        msg = (f"{name}({k + 2}) = {v}: section end indices must lie strictly "
                               f"between 1 and {last} (the grid end index)")
                        if hasattr(deck, "error"):
                            raise deck.error(f"grid.{name}[{k}]", msg, name)
                        raise InputError(None, None, msg, name)
        return cls(nx=int(g("nx")), ny=int(g("ny")), iadapt=int(g("iadapt", 0)),
                   isymmetry=int(g("isymmetry", 0)), ioldgrid=int(g("ioldgrid", 0)),
                   xnt=xnt, nxt=tuple(int(v) for v in (g("nxt", ()) or ())),
                   dxr=tuple(float(v) for v in (g("dxr", (1.0,)) or (1.0,))),
                   ynt=ynt, nyt=tuple(int(v) for v in (g("nyt", ()) or ())),
                   dyr=tuple(float(v) for v in (g("dyr", (1.0,)) or (1.0,))),
                   difmax=float(g("difmax", 100.0)), decay=float(g("decay", 50.0)),
                   ipmax=int(g("ipmax", 0)), yl=float(getattr(prob, "yl")), xt=float(xt))


def sectioned_grid(c: GridControls) -> Grid:
    """The initial (non-adaptive) grid of ``ioldgrid = 0`` on the 16n+2 sizes (§5.2).

    Note the legacy division ``xnt(i) / xl`` is done by the caller
    (:meth:`GridControls.from_deck`); here ``c.xnt`` is already normalised.
    """
    nx, ny = grid_size(c.nx, c.ny, 0)
    x = sectioned_axis(nx, c.xnt, c.nxt, c.dxr, 1.0)
    y = sectioned_axis(ny, c.ynt, c.nyt, c.dyr, c.yl, symmetric=(c.isymmetry == 1))
    return Grid(x, y)


# ---------------------------------------------------------------------------
# 5.3 snapping to rail vertices
# ---------------------------------------------------------------------------
def sort_dedup(values: Sequence[float], eps: float = SNAP_DEDUP_TOL) -> np.ndarray:
    """``math_utility.f: sort``: ascending sort, then drop every value within ``eps``
    of its *original* sorted predecessor (not of the last value kept)."""
    v = np.sort(np.asarray(values, dtype=np.float64), kind="stable")
    if v.size <= 1:
        return v
    keep = np.concatenate(([True], np.abs(np.diff(v)) > eps))
    return v[keep]


def snap_controls(vertices: Sequence[tuple[Sequence[float], Sequence[float]]],
                  yl: float, xt: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Control coordinates for snapping (§5.3).

    ``vertices``: one ``(x, y)`` pair of arrays per rail, normalised by the
    slider length, *after* the colinear-point removal of ``rail.f: colinear``
    (switch `colinear_scan_quirk` is the rail geometry's business), without wrap-around copies:
    what :func:`cml_dluls.geometry.rails.rail_vertices` returns.  ``yl``: the
    deck's normalised width; ``xt``: the normalised taper length.

    Every vertex x strictly inside (0, 1) and y strictly inside (0, yl), plus
    ``xt`` when > 0; each list sorted and de-duplicated with tolerance 1e-3
    (only when it has more than one value, as the Fortran).
    """
    xs: list[float] = []
    ys: list[float] = []
    for rx, ry in vertices:
        for vx, vy in zip(rx, ry):
            if 0.0 < vx < 1.0:
                xs.append(float(vx))
            if 0.0 < vy < yl:
                ys.append(float(vy))
    if xt > 0.0:
        xs.append(float(xt))
    xc = sort_dedup(xs) if len(xs) > 1 else np.asarray(xs, dtype=np.float64)
    yc = sort_dedup(ys) if len(ys) > 1 else np.asarray(ys, dtype=np.float64)
    return xc, yc


def controls_from_geometry(geom, yl: Optional[float] = None) -> tuple[np.ndarray, np.ndarray]:
    """Snapping controls from a prepared rail geometry
    (:class:`cml_dluls.geometry.rails.SliderGeometry`: fields ``npts``, ``xr``, ``yr``
    normalised and after colinear removal, ``xt`` normalised, ``yl``).

    ``yl`` overrides the geometry's width: the legacy snaps with the deck's
    ``yl/xl``, which the geometry should carry as well.
    """
    verts = [(np.asarray(geom.xr[k, :int(n)]), np.asarray(geom.yr[k, :int(n)]))
             for k, n in enumerate(np.asarray(geom.npts))]
    return snap_controls(verts, float(geom.yl if yl is None else yl), float(geom.xt))


@njit(cache=True, error_model="numpy")
def _snap_axis(x0, ctrl, end):
    n = x0.shape[0]
    nc = ctrl.shape[0]
    xr = np.zeros(n + 1)    # 1-based work arrays, as the Fortran
    xt = np.zeros(n + 1)
    for i in range(n):
        xr[i + 1] = x0[i]
        xt[i + 1] = x0[i]
    if nc <= n - 2:
        index = 2
        for i in range(1, nc + 1):
            c = ctrl[i - 1]
            indexold = index
            if xr[index] > c:
                xr[index] = c
                index += 1
            else:
                for ip in range(index, n):
                    if c >= xr[ip] and c < xr[ip + 1]:
                        if abs(c - xr[ip]) <= abs(c - xr[ip + 1]):
                            index = ip
                        else:
                            index = ip + 1
                        index = min(n - 1 - nc + i, index)
                        xr[index] = c
                        index += 1
                        break
            co = (xr[index - 1] - xr[indexold - 1]) / (xt[index - 1] - xt[indexold - 1])
            for ik in range(indexold, index - 1):
                xr[ik] = xr[indexold - 1] + co * (xr[ik] - xt[indexold - 1])
        co = (end - xr[index - 1]) / (end - xt[index - 1])
        for ik in range(index, n):
            xr[ik] = xr[index - 1] + co * (xr[ik] - xt[index - 1])
    out = np.empty(n)
    for i in range(n):
        out[i] = xr[i + 1]
    return out


def snap_axis(x: np.ndarray, controls: np.ndarray, end: float) -> np.ndarray:
    """Move grid lines onto the control values (``grid.f: snapgrid``, §5.3).

    ``controls`` must be sorted and de-duplicated (:func:`snap_controls`);
    ``end`` is 1 for x and ``yl`` for y.  Nothing moves when there are more
    control values than interior lines (n - 2).  The end points never move.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    c = np.ascontiguousarray(controls, dtype=np.float64)
    if c.size > x.size - 2:
        log.info("snapping skipped: %d control values for %d interior grid lines",
                 c.size, x.size - 2)
    return _snap_axis(x, c, float(end))


def snap_grid(grid: Grid, controls: tuple[np.ndarray, np.ndarray], yl: float) -> Grid:
    """Snap both axes of ``grid`` to ``controls = (x_controls, y_controls)``."""
    xc, yc = controls
    return grid.with_coords(snap_axis(grid.x, xc, 1.0), snap_axis(grid.y, yc, yl))


# ---------------------------------------------------------------------------
# 5.1 old grid (ioldgrid = 1)
# ---------------------------------------------------------------------------
def old_grid(x_values: Sequence[float], y_values: Sequence[float], nx: int, ny: int,
             profile: NumericsProfile = CORRECTED, *, source: str | Path | None = None,
             line: int | None = None) -> Grid:
    """The grid of ``ioldgrid = 1`` from saved coordinates (§5.1; switch `oldgrid_midpoint_quirk`).

    ``x_values``/``y_values``: the first ``nx``/``ny`` values of ``x.dat`` /
    ``y.dat`` (the deck's sizes).  If nx or ny is 16n+1, a point is inserted
    midway between the last two points and ``igp1 = 1``:

    * legacy (``oldgrid_midpoint_quirk``): the insertion is done in *both*
      directions but the size grows only where it is 16n+1, so the other
      direction's last point is replaced by the midpoint; both index maps skip
      their last-but-one grid node;
    * corrected: only the 16n+1 direction(s) get the point; the other map is
      the identity.

    The legacy code does not check the sizes otherwise (buffer over-read); the
    port rejects sizes that are neither 16n+1 nor 16n+2 in both profiles
    (``InputError`` on ``source``:``line``, field nx/ny): the Reynolds solver
    needs 16n+2.
    """
    quirk = bool(profile.oldgrid_midpoint_quirk)
    for name, n in (("nx", nx), ("ny", ny)):
        if n % 16 not in (1, 2) or n < 17:
            raise InputError(source, line,
                             f"old grid (ioldgrid = 1) needs {name} = 16n+1 or 16n+2, got {n}", name)
    x = np.array(x_values[:nx], dtype=np.float64)
    y = np.array(y_values[:ny], dtype=np.float64)
    if x.size != nx or y.size != ny:
        raise InputError(source, line, f"old grid: x.dat/y.dat hold fewer than nx = {nx} / ny = {ny} values")
    gx, gy = nx % 16 == 1, ny % 16 == 1
    if not (gx or gy):
        return Grid(x, y)

    def inserted(a: np.ndarray) -> np.ndarray:
        return np.concatenate((a[:-1], [(a[-2] + a[-1]) / 2.0], a[-1:]))

    def with_map(n_user: int) -> np.ndarray:
        m = np.arange(n_user)
        m[-1] = n_user        # last user node -> last grid node (skips the midpoint)
        return m

    if quirk:
        xn = inserted(x) if gx else np.concatenate((x[:-1], [(x[-2] + x[-1]) / 2.0]))
        yn = inserted(y) if gy else np.concatenate((y[:-1], [(y[-2] + y[-1]) / 2.0]))
        if gx != gy:
            log.warning("old grid: only one of nx = %d, ny = %d is 16n+1; as the legacy code, the "
                        "other direction's last point is replaced by a midpoint", nx, ny)
        # legacy maps (ixtr(1..n-2) = identity, ixtr(n-1) = n) over the first n-1 nodes of the
        # final grid, for both directions
        return Grid(xn, yn, with_map(xn.size - 1), with_map(yn.size - 1), 1)
    xn = inserted(x) if gx else x
    yn = inserted(y) if gy else y
    ixtr = with_map(x.size) if gx else np.arange(x.size)
    jytr = with_map(y.size) if gy else np.arange(y.size)
    return Grid(xn, yn, ixtr, jytr, 1)


def grid_from_saved(saved, nx: int, ny: int, profile: NumericsProfile = CORRECTED,
                    deck=None) -> Grid:
    """:func:`old_grid` of a run directory's saved grid, with the deck sizes.

    ``saved``: the :class:`cml_dluls.io.grid_files.SavedGrid` that ``read_case`` read
    from x.dat/y.dat (the first nx/ny values, and any further values of the files).  The
    legacy ignores further values; the corrected profile (``oldgrid_midpoint_quirk``
    off, docs/numerics.md, switch `oldgrid_midpoint_quirk`: "sizes not checked") rejects
    them, as they nearly always mean an nx/ny that does not belong to the file.  ``deck``
    (a :class:`cml_dluls.io.deck.Deck`), when given, is named in size errors (file and
    line of nx/ny).
    """
    quirk = bool(profile.oldgrid_midpoint_quirk)
    source, line = None, None
    if deck is not None and getattr(deck, "source", None) is not None:
        source, line = deck.source.path, deck.line_of("grid.nx")
    for name, n in (("nx", nx), ("ny", ny)):
        if n % 16 not in (1, 2) or n < 17:
            raise InputError(source, line,
                             f"old grid (ioldgrid = 1) needs {name} = 16n+1 or 16n+2, got {n}", name)
    saved.check_extra(quirk)
    return old_grid(saved.x, saved.y, nx, ny, profile, source=source, line=line)


# ---------------------------------------------------------------------------
# §1 steps 5-9 / §13: the pre-processing pipeline
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class GridBuild:
    """Result of :func:`build_grid`."""
    grid: Grid                           #: the final grid (the one the transient uses)
    pressure_guess: Optional[np.ndarray]  #: pressure interpolated onto it (None without adaptation)
    initial_grid: Grid                   #: the grid before adaptation (sectioned/old, snapped)
    initial_pressure: Optional[np.ndarray]  #: the steady pressure on ``initial_grid``
    adaptive: Optional[AdaptiveResult] = None
    write_mesh: bool = True              #: the legacy writes x.dat/y.dat only when ioldgrid = 0


SteadySolver = Callable[[Grid, Optional[np.ndarray]], np.ndarray]


def build_grid(controls: GridControls, rail_controls: tuple[np.ndarray, np.ndarray],
               solve_steady: Optional[SteadySolver] = None, *,
               old: Optional[Grid] = None,
               profile: NumericsProfile = CORRECTED) -> GridBuild:
    """The grid of a run, in the legacy order (§1 steps 5-9, §5.4 step 10).

    ``rail_controls``: from :func:`snap_controls`.  ``solve_steady(grid, p0)``
    returns the steady pressure ``p[i, j]`` on ``grid`` (the caller binds the
    attitude, bearing numbers, heights; ``p0`` is an initial guess or None);
    it is needed only when ``iadapt = 1``.  ``old``: the saved grid of x.dat/y.dat
    (:func:`grid_from_saved`, :func:`old_grid`) when ``ioldgrid = 1``.

    The final steady solve on the adapted grid (from ``pressure_guess``) is the
    caller's: the pressure is not re-interpolated after the snap.
    """
    c = controls
    if c.ioldgrid == 1:
        if old is None:
            raise ValueError("ioldgrid = 1 needs the old grid (grid_from_saved)")
        grid = old
    else:
        grid = sectioned_grid(c)
    if c.ioldgrid == 0 or c.iadapt == 1:
        grid = snap_grid(grid, rail_controls, c.yl)
    if c.iadapt != 1:
        return GridBuild(grid, None, grid, None, None, write_mesh=(c.ioldgrid == 0))
    if solve_steady is None:
        raise ValueError("iadapt = 1 needs the steady Reynolds solver")
    p = np.asarray(solve_steady(grid, None), dtype=np.float64)
    ad = adaptive_grid(grid.x, grid.y, p, difmax=c.difmax, decay=c.decay, ipmax=c.ipmax,
                       yl=c.yl, xt=c.xt, profile=profile)
    new = snap_grid(grid.with_coords(ad.x, ad.y), rail_controls, c.yl)
    return GridBuild(new, ad.p, grid, p, ad, write_mesh=(c.ioldgrid == 0))
