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


def _plane(att: Attitude, xv, yv, yl):
    return (att.hmin - att.hx0 * (1.0 - xv)) + att.hy * (yv - 0.5 * yl)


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
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    nx, ny = x.size, y.size
    xm = 0.5 * (x[:-1] + x[1:])          # x_{i-1/2} for i = 1..nx-1
    ym = 0.5 * (y[:-1] + y[1:])
    delx = np.zeros(nx)
    dely = np.zeros(ny)
    delx[1:-1] = (x[2:] - x[:-2]) / 2.0
    dely[1:-1] = (y[2:] - y[:-2]) / 2.0

    h = np.asarray(hxy, float) + _plane(att, x[:, None], y[None, :], yl)
    # south faces: x at the CV centre of the face, y = y_{j-1/2}; i = 1..nx-2, j = 1..ny-1
    hxl = np.zeros((nx, ny))
    hxr = np.zeros((nx, ny))
    xv = xm[:-1] + 0.5 * delx[1:-1]        # (x_{i-1}+x_i)/2 + delx_i/2, i=1..nx-2
    zs = _plane(att, xv[:, None], ym[None, :], yl)
    hxl[1:-1, 1:] = np.asarray(recess.hxl, float)[1:-1, 1:] + zs
    hxr[1:-1, 1:] = np.asarray(recess.hxr, float)[1:-1, 1:] + zs
    # west faces: x = x_{i-1/2}, y at the face centre; i = 1..nx-1, j = 1..ny-2
    hyd = np.zeros((nx, ny))
    hyu = np.zeros((nx, ny))
    yv = ym[:-1] + 0.5 * dely[1:-1]
    zw = _plane(att, xm[:, None], yv[None, :], yl)
    hyd[1:, 1:-1] = np.asarray(recess.hyd, float)[1:, 1:-1] + zw
    hyu[1:, 1:-1] = np.asarray(recess.hyu, float)[1:, 1:-1] + zw

    if floor is not None:
        fl = np.asarray(floor, float)
        fs = 0.5 * (fl[1:-1, 1:] + fl[1:-1, :-1])      # south faces: nodes (i,j), (i,j-1)
        hxl[1:-1, 1:] += fs
        hxr[1:-1, 1:] += fs
        fw = 0.5 * (fl[1:, 1:-1] + fl[:-1, 1:-1])      # west faces: nodes (i,j), (i-1,j)
        hyd[1:, 1:-1] += fw
        hyu[1:, 1:-1] += fw
        if profile.boundary_nodes_without_floor:
            h[1:-1, 1:-1] += fl[1:-1, 1:-1]
        else:
            h += fl

    bad = ((hxl[1:-1, 1:-1] <= 0) | (hxr[1:-1, 1:-1] <= 0) | (hyd[1:-1, 1:-1] <= 0)
           | (hyu[1:-1, 1:-1] <= 0) | (h[1:-1, 1:-1] <= 0))
    bad_n = (hxl[1:-1, -1] <= 0) | (hxr[1:-1, -1] <= 0)     # north faces of the last row
    bad_e = (hyd[-1, 1:-1] <= 0) | (hyu[-1, 1:-1] <= 0)     # east faces of the last column
    crash = bool(bad.any() or bad_n.any() or bad_e.any())
    crash_at = None
    if crash:
        # the legacy loop runs i outer, j inner: report the last offending CV in that order
        ii, jj = np.nonzero(bad)
        ci = np.concatenate([ii + 1, np.nonzero(bad_n)[0] + 1,
                             np.full(int(bad_e.sum()), nx - 2)])
        cj = np.concatenate([jj + 1, np.full(int(bad_n.sum()), ny - 2),
                             np.nonzero(bad_e)[0] + 1])
        k = np.lexsort((cj, ci))[-1]
        crash_at = (int(ci[k]), int(cj[k]))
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
