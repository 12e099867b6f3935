"""CML Air (quick solver) geometry conventions: its grids and its node sampling.

Used by ``cml-dluls geometry`` (reproduces CML Air's geometry-only run,
``isolv = 2``, whose ``geom.dat`` is the reference for the rail.dat interpreter,
``docs/file-formats.md`` §4.5) and by steady-state checks against CML Air.

* Grid size rule (``init.f90: READRUN``): n <- max(min(int((n+7)/16)*16+1,
  int((1000-2)/16)*16+1), 33), i.e. 16k+1 between 33 and 993.
* Initial grid (``grid.f90: get_grids``): sections with geometric spacing; with
  one section and ratio 1 this is the uniform grid, built by cumulative addition of
  the spacing (so the nodes carry the round-off of that sum, as CML Air's do).
* Node sampling (``misc.f90: getHeight``): boundary nodes are evaluated at points
  moved 1e-8 (normalised) inside the slider (``docs/file-formats.md`` §4.4.7).
"""
from __future__ import annotations

import numpy as np

from ..errors import InputError
from .rails import CMLAIR_MIN_HM, SliderGeometry
from .recess import point_recess

__all__ = ["cmlair_grid_size", "cmlair_section_grid", "cmlair_uniform_grid",
           "cmlair_node_recess", "cmlair_height_scale", "BOUNDARY_NUDGE"]

#: Boundary nodes are sampled this far (x/L units) inside the slider (``getHeight``).
BOUNDARY_NUDGE = 1.0e-8
#: CML Air's grid arrays hold at most 1000 points (``common.f90``: nxx = nyx = 1000).
CMLAIR_MAX_POINTS = 1000


def cmlair_grid_size(n: int) -> int:
    """CML Air's rounding of a requested grid size to 16k+1 (33 <= n <= 993)."""
    n = int(n)
    return max(min(int((n + 7) / 16) * 16 + 1, int((CMLAIR_MAX_POINTS - 2) / 16) * 16 + 1), 33)


def cmlair_height_scale(hm: float) -> float:
    """CML Air's internal height scale: run.dat ``hm`` floored at 5 nm."""
    hm = float(hm)
    return hm if hm >= CMLAIR_MIN_HM else CMLAIR_MIN_HM


def cmlair_section_grid(n: int, end: float, ends=(), indices=(), ratios=(1.0,),
                        symmetric: bool = False) -> np.ndarray:
    """Sectioned geometric grid of ``get_grids`` (one direction), normalised units.

    Args:
        n: number of nodes.
        end: last coordinate (1 for x, W/L for y).
        ends: end coordinates of sections 1..ns-1 (normalised), i.e. ``xnt(2..ns)``.
        indices: 1-based end node index of sections 1..ns-1, ``nxt(2..ns)``.
        ratios: expansion ratio of each of the ns sections, ``dxr(1..ns)``.
        symmetric: ``isymm = 1`` (y only): build the half up to end/2 with index
            int(n/2)+1 and mirror it.
    """
    ns = len(ratios)
    if len(ends) != ns - 1 or len(indices) != ns - 1:
        raise ValueError("sections: need ns-1 end coordinates and end indices for ns ratios")
    xnt = [0.0] + [float(v) for v in ends] + [end / 2 if symmetric else float(end)]
    nxt = [1] + [int(v) for v in indices] + [int(n / 2) + 1 if symmetric else int(n)]
    x = np.zeros(n + 1)   # 1-based work arrays, like the Fortran
    dx = np.zeros(n + 1)
    for s in range(ns):
        a, b = nxt[s], nxt[s + 1]
        if not (1 <= a <= b <= n):
            raise ValueError(f"grid section {s + 1}: end indices must increase within 1..{n}")
        x[a] = xnt[s]
        dx[a] = 1.0
        for k in range(a + 1, b + 1):
            dx[k] = dx[k - 1] * float(ratios[s])
            x[k] = x[k - 1] + dx[k - 1]
        if symmetric and s == ns - 1 and int(n) % 2 == 0:
            const = (xnt[s + 1] - xnt[s]) / (x[b] - xnt[s] - dx[nxt[ns] - 1] / 2.0)
        else:
            const = (xnt[s + 1] - xnt[s]) / (x[b] - xnt[s])
        for k in range(a + 1, b + 1):
            dx[k - 1] = dx[k - 1] * const
            x[k] = x[k - 1] + dx[k - 1]
    if symmetric:
        for k in range(n, int(n / 2), -1):
            x[k] = end - x[n - k + 1]
    return x[1:].copy()


def cmlair_uniform_grid(n: int, end: float = 1.0) -> np.ndarray:
    """CML Air's uniform grid (one section, ratio 1): cumulative sums of end/(n-1)."""
    return cmlair_section_grid(n, end)


def cmlair_initial_grid(nx: int, ny: int, xl: float, yl: float, run=None):
    """CML Air's initial grid ``(x, y)`` (normalised): one uniform section each way when
    ``run`` is None, else the sections of run.dat (``run``, a ``RunDat``; section ends in m).
    A section table the grid cannot be built from is an input error naming run.dat."""
    if run is None:
        return cmlair_section_grid(nx, 1.0), cmlair_section_grid(ny, yl)
    try:
        x = cmlair_section_grid(nx, 1.0, [v / xl for v in run.xnt], run.nxt, run.dxr)
        y = cmlair_section_grid(ny, yl, [v / xl for v in run.ynt], run.nyt, run.dyr,
                                symmetric=run.isymm == 1)
    except ValueError as exc:
        raise InputError(run.path or "run.dat", None, f"grid sections: {exc}", "nxt") from None
    return x, y


def cmlair_node_recess(geom: SliderGeometry, x, y, nudge: float = BOUNDARY_NUDGE) -> np.ndarray:
    """Recess / hm at the grid nodes as CML Air samples them (``getHeight``).

    Nodes on x = 0, x = 1, y = 0, y = yl are evaluated at ``nudge``, ``1 - nudge``,
    ``nudge``, ``yl - nudge``, so that rails touching the outline are picked up.
    """
    xs = np.array(x, dtype=np.float64)
    ys = np.array(y, dtype=np.float64)
    xs[0] = nudge
    xs[-1] = 1.0 - nudge
    ys[0] = nudge
    ys[-1] = geom.yl - nudge
    return point_recess(geom, xs[:, None], ys[None, :])
