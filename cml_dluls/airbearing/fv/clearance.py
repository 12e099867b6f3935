"""Clearance of the film from recesses and slider attitude (``grid.f: gethx``, ``get_toth``).

Inputs are the node/face recesses of the slider on the grid (docs/numerics.md
§4.2-§4.3, produced by the geometry layer, ``gethx1``): the node array ``hxy`` and any
object with attributes ``hyd``, ``hyu``, ``eta`` (west faces), ``hxl``, ``hxr``, ``zta``
(south faces) in the layout of :mod:`.discretisation`, units of h_m.  The reference plane
(docs/numerics.md §3) z(x, y) = hmin − hx0·(1 − x) + hy·(y − yl/2) is added at the face
mid-points and at the nodes (docs/numerics.md §4.4); the optional disk floor minus slider
roughness (``hfloor − hsad`` at the nodes) is added at interior nodes and, averaged over
the two nodes across each face, at the faces (docs/numerics.md §4.5).

:class:`~cml_dluls.airbearing.types.Attitude` and
:class:`~cml_dluls.airbearing.types.Clearance` are defined in :mod:`..types`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numba import njit

from ...profiles import CORRECTED, NumericsProfile
from ..types import Attitude, Clearance

__all__ = ["Attitude", "Clearance", "FaceRecess", "film_clearance", "clamp_crashed",
           "CLAMP_BELOW_M", "CLAMP_TO_M"]


@dataclass
class FaceRecess:
    """Face recesses (units of h_m), layout of :mod:`.discretisation` (the fields of
    ``cml_dluls.geometry.recess.FaceRecesses``, which may be passed instead)."""

    hyd: np.ndarray
    hyu: np.ndarray
    eta: np.ndarray
    hxl: np.ndarray
    hxr: np.ndarray
    zta: np.ndarray


@njit(cache=True, error_model="numpy", inline="always")
def _plane(hmin, hx0, hy, xv, yv, yl):
    return (hmin - hx0 * (1.0 - xv)) + hy * (yv - 0.5 * yl)


@njit(cache=True, error_model="numpy")
def _film_kernel(hxy, rhyd, rhyu, rhxl, rhxr, x, y, hmin, hx0, hy, yl, fl, has_floor,
                 interior_floor, h, hyd, hyu, hxl, hxr):
    """Node and face clearances into ``h``, ``hyd``, ``hyu``, ``hxl``, ``hxr`` (zero
    outside their valid ranges, see :mod:`.discretisation`); returns the crash flag.

    Face mid-points: south faces at x = (x_{i-1} + x_i)/2 + Δx_i/2, y = y_{j-1/2}; west
    faces at x = x_{i-1/2}, y = (y_{j-1} + y_j)/2 + Δy_j/2 (Δ = half the distance of the
    two neighbours); the floor ``fl`` (if ``has_floor``) enters the faces as the mean of
    the two nodes across them, the nodes all (or, with ``interior_floor``, the interior
    ones only).
    """
    nx = x.size
    ny = y.size
    for i in range(nx):
        px = hmin - hx0 * (1.0 - x[i])
        for j in range(ny):
            v = hxy[i, j] + (px + hy * (y[j] - 0.5 * yl))
            if has_floor and (not interior_floor or (0 < i < nx - 1 and 0 < j < ny - 1)):
                v += fl[i, j]
            h[i, j] = v
    hxl[:, :] = 0.0
    hxr[:, :] = 0.0
    hyd[:, :] = 0.0
    hyu[:, :] = 0.0
    for i in range(1, nx - 1):
        xv = 0.5 * (x[i - 1] + x[i]) + 0.5 * ((x[i + 1] - x[i - 1]) / 2.0)
        for j in range(1, ny):
            z = _plane(hmin, hx0, hy, xv, 0.5 * (y[j - 1] + y[j]), yl)
            a = rhxl[i, j] + z
            b = rhxr[i, j] + z
            if has_floor:
                f = 0.5 * (fl[i, j] + fl[i, j - 1])
                a += f
                b += f
            hxl[i, j] = a
            hxr[i, j] = b
    for i in range(1, nx):
        xm = 0.5 * (x[i - 1] + x[i])
        for j in range(1, ny - 1):
            yv = 0.5 * (y[j - 1] + y[j]) + 0.5 * ((y[j + 1] - y[j - 1]) / 2.0)
            z = _plane(hmin, hx0, hy, xm, yv, yl)
            a = rhyd[i, j] + z
            b = rhyu[i, j] + z
            if has_floor:
                f = 0.5 * (fl[i, j] + fl[i - 1, j])
                a += f
                b += f
            hyd[i, j] = a
            hyu[i, j] = b
    crash = False
    for i in range(1, nx - 1):
        for j in range(1, ny - 1):
            if (hxl[i, j] <= 0 or hxr[i, j] <= 0 or hyd[i, j] <= 0 or hyu[i, j] <= 0
                    or h[i, j] <= 0):
                crash = True
        if hxl[i, ny - 1] <= 0 or hxr[i, ny - 1] <= 0:
            crash = True
    for j in range(1, ny - 1):
        if hyd[nx - 1, j] <= 0 or hyu[nx - 1, j] <= 0:
            crash = True
    return crash


def _crash_at(h, hyd, hyu, hxl, hxr):
    """(i, j) of the last offending CV in the legacy loop order (i outer, j inner)."""
    nx, ny = h.shape
    bad = ((hxl[1:-1, 1:-1] <= 0) | (hxr[1:-1, 1:-1] <= 0) | (hyd[1:-1, 1:-1] <= 0)
           | (hyu[1:-1, 1:-1] <= 0) | (h[1:-1, 1:-1] <= 0))
    bad_n = (hxl[1:-1, -1] <= 0) | (hxr[1:-1, -1] <= 0)     # north faces of the last row
    bad_e = (hyd[-1, 1:-1] <= 0) | (hyu[-1, 1:-1] <= 0)     # east faces of the last column
    ii, jj = np.nonzero(bad)
    ci = np.concatenate([ii + 1, np.nonzero(bad_n)[0] + 1,
                         np.full(int(bad_e.sum()), nx - 2)])
    cj = np.concatenate([jj + 1, np.full(int(bad_n.sum()), ny - 2),
                         np.nonzero(bad_e)[0] + 1])
    k = np.lexsort((cj, ci))[-1]
    return int(ci[k]), int(cj[k])


def _f64(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def film_clearance(hxy: np.ndarray, recess, x: np.ndarray, y: np.ndarray, att: Attitude,
                   yl: float,
                   floor: Optional[np.ndarray] = None,
                   profile: NumericsProfile = CORRECTED) -> Clearance:
    """Node and face clearances for attitude ``att`` (``gethx`` + floor of ``get_toth``).

    ``hxy`` (nx, ny) node recesses, ``recess`` the face recesses (:class:`FaceRecess`).

    ``floor`` (nx, ny) is hfloor − hsad at the nodes (units of h_m) or None.  Boundary
    nodes receive the floor only when ``profile.boundary_nodes_without_floor`` is off
    (legacy: never; docs/numerics.md, switch `boundary_nodes_without_floor`).
    """
    x = _f64(x)
    y = _f64(y)
    nx, ny = x.size, y.size
    h = np.empty((nx, ny))
    hxl = np.empty((nx, ny))
    hxr = np.empty((nx, ny))
    hyd = np.empty((nx, ny))
    hyu = np.empty((nx, ny))
    fl = _f64(floor) if floor is not None else np.zeros((1, 1))
    crash = bool(_film_kernel(_f64(hxy), _f64(recess.hyd), _f64(recess.hyu), _f64(recess.hxl),
                              _f64(recess.hxr), x, y, float(att.hmin), float(att.hx0),
                              float(att.hy), float(yl), fl, floor is not None,
                              bool(profile.boundary_nodes_without_floor), h, hyd, hyu, hxl, hxr))
    crash_at = _crash_at(h, hyd, hyu, hxl, hxr) if crash else None
    return Clearance(h, hyd, hyu, np.asarray(recess.eta, float).copy(), hxl, hxr,
                     np.asarray(recess.zta, float).copy(), crash, crash_at)


#: fine-stepping clamp of crashed heights (``dynamics.f: dynamic_solver_contact``,
#: docs/numerics.md §12.3)
CLAMP_BELOW_M = 1.0e-10
CLAMP_TO_M = 2.0e-6


def clamp_crashed(clr: Clearance, hm: float = 1.0e-8, single_precision: bool = False) -> Clearance:
    """Every node/face height < 1e-10 m/h_m set to 2e-6 m/h_m (removes the air film,
    docs/numerics.md §12.3).

    The second clamp of a fine sub-step uses the single-precision literal 2e-6
    (``single_precision=True``, docs/numerics.md §14).  Returns a new :class:`Clearance`.
    """
    lo = CLAMP_BELOW_M / hm
    to = (float(np.float32(CLAMP_TO_M)) if single_precision else CLAMP_TO_M) / hm
    out = clr.copy()
    for name in ("h", "hyd", "hyu", "hxl", "hxr"):
        a = getattr(out, name)
        a[a < lo] = to
    return out
