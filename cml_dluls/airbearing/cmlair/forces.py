"""CML Air's force and moment integration (``force.f90: getfxp``, ``shear``).

docs/numerics.md §18.1 items 15, 17, 20 and §18.2.1 step 6.  Units as
CML Air's: forces in kg (g = 9.81), torques in kg times the slider length (so a
torque in N m is ``value * L * 9.81``), about the load point (0.5 + xf0, yl/2 + yf0).

* air bearing: midpoint rule over interior nodes, integrand P - 1;
* intermolecular force (``use_imf``): per interior node -A/(6 pi h^3) + B/(45 pi h^9),
  h = hm (mean recess of the node's west x-face + node plane height);
* shear (only when the slider thickness ``zl`` is non-zero): Poiseuille and Couette
  shear forces times the lever zl, added to the pitch/roll torques.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ForceParams", "CMLForces", "cml_forces", "G"]

#: CML Air's gravity constant
G = 9.81
#: CML Air's pi in the IMF constants (``getfxp``)
PI_IMF = 3.141592653589793


@dataclass(frozen=True)
class ForceParams:
    """What the integration needs besides P and the plane: geometry, air, options."""

    xl: float          # slider length (m)
    yl: float          # width / length
    zl: float          # thickness / length (shear lever)
    hm: float          # height scale (m)
    p0: float
    mu: float
    al: float          # mean free path / hm
    xf0: float         # load point offsets / length
    yf0: float
    accommodation: float = 1.0
    use_imf: bool = False
    hamaker_a: float = 0.0
    hamaker_b: float = 0.0


@dataclass
class CMLForces:
    """Forces (kg) and torques (kg L) of one pressure field; ``f``, ``xf``, ``yf`` totals."""

    f: float
    xf: float
    yf: float
    fpos: float
    fneg: float
    fimf: float
    shear_x: float      # shear forces (kg), CML Air's X-/Y-SHEAR FORCE
    shear_y: float
    x_pos: float        # centres of positive / negative pressure force (x/L, y/L)
    x_neg: float
    y_pos: float
    y_neg: float

    def vector(self) -> np.ndarray:
        return np.array([self.f, self.xf, self.yf])


def _weights(x, y):
    dx = (x[2:] - x[:-2]) / 2.0
    dy = (y[2:] - y[:-2]) / 2.0
    return dx[:, None] * dy[None, :]


def cml_forces(fp: ForceParams, x, y, p, hn, faces, bx, by) -> CMLForces:
    """``getfxp`` for pressure ``p`` (nx, ny) and plane heights ``hn`` (hm units)."""
    w = _weights(x, y)
    a = (p[1:-1, 1:-1] - 1.0) * w
    lx = x[1:-1, None] - 0.5 - fp.xf0
    ly = y[None, 1:-1] - fp.yl / 2.0 - fp.yf0
    p0xl = fp.p0 * fp.xl * fp.xl / G
    pos = a > 0.0
    fpos = float(a[pos].sum()) * p0xl
    fneg = float(a[~pos].sum()) * p0xl
    f = fpos + fneg
    xf = float((a * lx).sum()) * p0xl
    yf = float((a * ly).sum()) * p0xl
    xs = x[1:-1, None] + 0.0 * a
    ys = y[None, 1:-1] + 0.0 * a
    apos = np.where(pos, a, 0.0)
    aneg = np.where(pos, 0.0, a)
    x_pos = float((apos * xs).sum() / apos.sum()) if apos.sum() != 0.0 else 0.0
    y_pos = float((apos * ys).sum() / apos.sum()) if apos.sum() != 0.0 else 0.0
    x_neg = float((aneg * xs).sum() / aneg.sum()) if aneg.sum() != 0.0 else 0.0
    y_neg = float((aneg * ys).sum() / aneg.sum()) if aneg.sum() != 0.0 else 0.0
    fimf = 0.0
    if fp.use_imf:
        gap = fp.hm * (faces.xmean[1:-1, 1:-1] + hn[1:-1, 1:-1])
        v1 = fp.hamaker_a / 6.0 / PI_IMF * w / gap ** 3
        v2 = fp.hamaker_b / 45.0 / PI_IMF * w / gap ** 9
        norm = fp.xl * fp.xl / G
        fimf = float((v2 - v1).sum()) * norm
        f += fimf
        xf += float(((v2 - v1) * lx).sum()) * norm
        yf += float(((v2 - v1) * ly).sum()) * norm
        fpos += float(v2.sum()) * norm
        fneg -= float(v1.sum()) * norm
    sx = sy = 0.0
    if fp.zl != 0.0:
        fsp, fsr = _shear(fp, x, y, p, hn, faces, bx, by)
        xf += fsp
        yf += fsr
        sx, sy = fsp / fp.zl, fsr / fp.zl
    return CMLForces(f, xf, yf, fpos, fneg, fimf, sx, sy, x_pos, x_neg, y_pos, y_neg)


def _half_widths(c):
    """CV widths of ``shear``: (c[k+1] - c[k-1]) / 2 with the index clamped at the ends."""
    d = np.empty(c.size)
    d[1:-1] = (c[2:] - c[:-2]) / 2.0
    d[0] = (c[1] - c[0]) / 2.0
    d[-1] = (c[-1] - c[-2]) / 2.0
    return d


def _shear(fp: ForceParams, x, y, p, hn, faces, bx, by):
    """``shear``: (fsp, fsr) = shear torques (kg L) about the slider's mid-plane."""
    coeff1 = fp.zl * fp.xl * fp.p0 * fp.hm / G
    coeff2 = fp.zl * fp.mu * fp.xl ** 3 / fp.hm / G
    cor = (2.0 - fp.accommodation) / fp.accommodation
    dyc = _half_widths(y)
    dxc = _half_widths(x)
    # x direction: faces between i and i+1 (stored at i+1), every row j
    dx = np.diff(x)[:, None]
    hx = faces.xmean[1:, :] + (hn[:-1, :] + hn[1:, :]) / 2.0
    fsp1 = float((-(p[1:, :] - p[:-1, :]) * dyc[None, :] * hx / 2.0).sum())
    bear = (bx[:-1, :] + bx[1:, :]) / 2.0
    fsp2 = float((bear * dx * dyc[None, :] / (hx + 2.0 * cor * fp.al)).sum())
    # y direction
    dy = np.diff(y)[None, :]
    hy = faces.ymean[:, 1:] + (hn[:, :-1] + hn[:, 1:]) / 2.0
    fsr1 = float((-(p[:, 1:] - p[:, :-1]) * dxc[:, None] * hy / 2.0).sum())
    bear = (by[:, :-1] + by[:, 1:]) / 2.0
    fsr2 = float((bear * dxc[:, None] * dy / (hy + 2.0 * cor * fp.al)).sum())
    return fsp1 * coeff1 + fsp2 * coeff2, fsr1 * coeff1 + fsr2 * coeff2
