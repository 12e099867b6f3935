"""Intermolecular (van der Waals) and electrostatic forces on the slider.

docs/numerics.md §8.2 and §8.3.  Grid conventions as in
:mod:`cml_dluls.contact.asperity` (normalised node coordinates, heights / hm).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..profiles import NumericsProfile

EPS0 = 8.85e-12          #: permittivity of vacuum as the legacy sets it (F/m)
SPACING_FLOOR_IMF = 32.0e-11   #: spa <= this (m) is replaced by 100 m (legacy)
SPACING_OFFSET_IMF = 0.12e-9   #: added to the spacing for the IMF evaluation (m)


@dataclass
class SurfaceForce:
    force: float = 0.0        #: N, positive pushes the slider away from the disk
    pitch_moment: float = 0.0  #: N m
    roll_moment: float = 0.0   #: N m
    x_centre: float = 0.0      #: normalised force centre
    y_centre: float = 0.0


def _interior_areas(x, y, igp1):
    """Control areas of interior nodes (legacy: i = 2..nx-1 or nx-2 with igp1)."""
    nx, ny = len(x), len(y)
    ie = nx - 2 if igp1 else nx - 1
    je = ny - 2 if igp1 else ny - 1
    dx = (x[2:ie + 1] - x[0:ie - 1]) / 2
    dy = (y[2:je + 1] - y[0:je - 1]) / 2
    return slice(1, ie), slice(1, je), dx, dy


def electrostatic_force(*, x, y, h, hm, xl, yl, xg, yg, potential, disk_moving=True,
                        igp1=False, dielectric=1.0) -> SurfaceForce:
    """Electrostatic attraction of a slider at potential ``potential`` (V) (section 8.3).

    Gap clamped at 0.2 nm; force negative (towards the disk); moments about the
    pivot ``(xg, yg)``.  The legacy adds this force to the negative ABS force
    (switch ``electrostatic_in_negative_force``): that is the caller's business.
    """
    out = SurfaceForce()
    if not disk_moving or potential == 0.0:
        return out
    si, sj, dx, dy = _interior_areas(np.asarray(x), np.asarray(y), igp1)
    gap = np.maximum(hm * np.asarray(h)[si, sj], 0.2e-9)
    dA = dx[:, None] * dy[None, :]
    el = EPS0 * dielectric * potential ** 2 * dA / 2.0 / gap ** 2
    X = np.asarray(x)[si][:, None]
    Y = np.asarray(y)[sj][None, :]
    f = -el.sum()
    if f != 0.0:
        out.x_centre = float((-el * X).sum() / f)
        out.y_centre = float((-el * (Y - 0.5 * yl)).sum() / f)
    out.force = float(f * xl * xl)
    out.pitch_moment = out.force * (out.x_centre - xg) * xl
    out.roll_moment = out.force * (out.y_centre - yg) * xl
    return out


def imf_spacing(nominal_spacing_m, floor_m=0.0):
    """The ``spa`` field the legacy stores after each accepted step (section 12.4)."""
    return np.asarray(nominal_spacing_m) + floor_m + SPACING_OFFSET_IMF


def intermolecular_force(*, x, y, spacing, xl, yl, xg, yg, hamaker_a, hamaker_b,
                         igp1=False, profile: NumericsProfile) -> tuple[SurfaceForce, np.ndarray]:
    """Gupta-Bogy intermolecular force p = -A/(6 pi h^3) + B/(45 pi h^9) (section 8.2).

    ``spacing`` is the ``spa`` field in metres (see :func:`imf_spacing`); returns the
    force and the (possibly modified) spacing, because the legacy permanently
    replaces spa <= 0.32 nm by 100 m.

    ``imf_defects`` (legacy): pi = 3.1416, one h^3 term in the interior h^9
    average, the (nx, ny) corner averaged with zeros, pitch moment about the
    leading edge and roll about the centre line.  Corrected: exact pi, consistent
    averages, moments about the pivot.
    """
    spa = np.array(spacing, dtype=float, copy=True)
    spa[spa <= SPACING_FLOOR_IMF] = 100.0
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    nx, ny = len(x), len(y)
    nxx, nyy = (nx - 1, ny - 1) if igp1 else (nx, ny)
    pi = 3.1416 if profile.imf_defects else np.pi
    c1 = hamaker_a / 6 / pi
    c2 = hamaker_b / 45 / pi
    from .asperity import cell_areas
    dx, dy = cell_areas(x, y, nxx, nyy)
    dA = dx[:, None] * dy[None, :]
    s3 = spa ** 3
    s9 = spa ** 9
    # neighbourhood averages over the 3x3 block clipped to the grid (edges 2x3, corners 2x2)
    pad3 = np.pad(s3, 1)
    pad9 = np.pad(s9, 1)
    cnt = np.pad(np.ones_like(spa), 1)
    if profile.imf_defects:
        # interior formula uses h^3 for the (i, j-1) neighbour in the h^9 average
        pad9_mixed = pad9.copy()
    sum3 = np.zeros_like(spa)
    sum9 = np.zeros_like(spa)
    n = np.zeros_like(spa)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            blk = (slice(1 + di, 1 + di + nx), slice(1 + dj, 1 + dj + ny))
            sum3 += pad3[blk]
            sum9 += pad9[blk]
            n += cnt[blk]
    avg3 = sum3 / n
    avg9 = sum9 / n
    if profile.imf_defects:
        interior = np.zeros((nx, ny), dtype=bool)
        interior[1:nx - 1, 1:ny - 1] = True
        # the (i, j-1) neighbour enters the interior h^9 average as h^3
        wrong = pad3[1:nx + 1, 0:ny] - pad9_mixed[1:nx + 1, 0:ny]
        avg9 = np.where(interior, avg9 + wrong / 9.0, avg9)
        # the (nx, ny) corner falls into the interior formula: 9 terms, unset ones 0
        avg3[nx - 1, ny - 1] = sum3[nx - 1, ny - 1] / 9.0
        avg9[nx - 1, ny - 1] = (sum9[nx - 1, ny - 1] + s3[nx - 1, ny - 2] - s9[nx - 1, ny - 2]) / 9.0
    a3 = avg3[:nxx, :nyy]
    a9 = avg9[:nxx, :nyy]
    v1 = c1 * dA / a3
    v2 = c2 * dA / a9
    X = x[:nxx, None]
    Y = y[None, :nyy]
    norm = xl * xl
    out = SurfaceForce()
    out.force = float((v2 - v1).sum() * norm)
    if profile.imf_defects:
        out.pitch_moment = float(((v2 - v1) * X).sum() * norm * xl)
        out.roll_moment = float(((v2 - v1) * (Y - yl / 2)).sum() * norm * xl)
    else:
        out.pitch_moment = float(((v2 - v1) * (X - xg)).sum() * norm * xl)
        out.roll_moment = float(((v2 - v1) * (Y - yl / 2 - yg)).sum() * norm * xl)
    return out, spa
