"""CML Air's face sampling of the recess (``misc.f90: ave_height``).

docs/numerics.md §18.1 item 2 and §18.2.1 step 4.  Every control-volume
face is sampled at the mid-points of equal sub-intervals (ends excluded): faces of
constant x with 10 samples along y, faces of constant y with 20 samples along x.  The
face extent is the CV extent; CVs of boundary nodes run to the boundary node.  Per
face: min, max, mean and c = (mean - min) / (max - min), the fraction of the face at
the *maximum* recess (c = 0.5 when max - min <= 1e-5 hm units).

Arrays are (nx, ny), indexed like the grid: the x-face between nodes (i-1, j) and
(i, j) is stored at [i, j] (i >= 1), the y-face between (i, j-1) and (i, j) at [i, j]
(j >= 1); index 0 is unused (zero).  Recesses are in units of ``geom.hm``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from ...geometry.rails import SliderGeometry
from ...geometry.recess import recess_kernel as _recess_at

__all__ = ["CMLFaces", "cmlair_faces", "X_FACE_SAMPLES", "Y_FACE_SAMPLES", "FLAT_TOL"]

#: samples along a constant-x face (``ave_multi`` passes nyd = 10)
X_FACE_SAMPLES = 10
#: samples along a constant-y face (nxd = 20)
Y_FACE_SAMPLES = 20
#: max - min at or below this (hm units) counts as a flat face (c = 0.5)
FLAT_TOL = 1.0e-5


@dataclass
class CMLFaces:
    """Face recess statistics (hm units): x faces ``xmax, xmin, xmean, xc``, y faces alike."""

    xmax: np.ndarray
    xmin: np.ndarray
    xmean: np.ndarray
    xc: np.ndarray
    ymax: np.ndarray
    ymin: np.ndarray
    ymean: np.ndarray
    yc: np.ndarray


@njit(cache=True, error_model="numpy", inline="always")
def _face_stats(x0, y0, d, along_x, n, tol, g):
    """(max, min, mean, c) of one face from ``n`` samples at the mid-points of equal
    sub-intervals of length ``d``: along x from ``x0`` at y = ``y0`` (``along_x``, a face
    of constant y) or along y from ``y0`` at x = ``x0``; ``g`` = ``geom.kernel_args()``."""
    s = 0.0
    hmax = -1.0e10
    hmin = 1.0e10
    for k in range(n):
        if along_x:
            r = _recess_at(x0 + d * (k + 0.5), y0, *g)
        else:
            r = _recess_at(x0, y0 + d * (k + 0.5), *g)
        s += r
        if hmax < r:
            hmax = r
        if hmin > r:
            hmin = r
    mean = s / n
    return hmax, hmin, mean, (mean - hmin) / (hmax - hmin) if hmax - hmin > tol else 0.5


@njit(cache=True, parallel=True, error_model="numpy")
def _faces_kernel(x, y, nxd, nyd, tol, out, g):
    nx = x.size
    ny = y.size
    xf = np.empty(nx + 1)
    yf = np.empty(ny + 1)
    xf[0] = x[0]
    xf[nx] = x[nx - 1]
    for i in range(1, nx):
        xf[i] = (x[i] + x[i - 1]) / 2.0
    yf[0] = y[0]
    yf[ny] = y[ny - 1]
    for j in range(1, ny):
        yf[j] = (y[j] + y[j - 1]) / 2.0
    # x faces: one task per face row j
    for j in prange(ny):
        dyf = (yf[j + 1] - yf[j]) / nyd
        for i in range(1, nx):
            out[0, i, j], out[1, i, j], out[2, i, j], out[3, i, j] = _face_stats(
                xf[i], yf[j], dyf, False, nyd, tol, g)
    # y faces: one task per face column i
    for i in prange(nx):
        dxf = (xf[i + 1] - xf[i]) / nxd
        for j in range(1, ny):
            out[4, i, j], out[5, i, j], out[6, i, j], out[7, i, j] = _face_stats(
                xf[i], yf[j], dxf, True, nxd, tol, g)


def cmlair_faces(geom: SliderGeometry, x, y) -> CMLFaces:
    """Face statistics of ``ave_height`` on the grid ``x`` (nx), ``y`` (ny)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    out = np.zeros((8, x.size, y.size))
    _faces_kernel(x, y, Y_FACE_SAMPLES, X_FACE_SAMPLES, FLAT_TOL, out, geom.kernel_args())
    return CMLFaces(*out)
