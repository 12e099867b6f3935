"""Air-bearing force, its positive/negative parts and centres, shear (docs/numerics.md §8.1, §2.4, §14).

``force.f: calc_ABS_force`` (the ``imf_opt = 0`` branch; the intermolecular force of
``imf_opt = 1`` belongs to the contact layer): midpoint rule over the interior nodes
with weights Δx_iΔy_j and integrand P − 1.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from ..profiles import NumericsProfile, CORRECTED

G_LEGACY = 9.81
#: single-precision literal 1.85e-5 of the shear viscosity, promoted to double (§14)
MU_SHEAR_LEGACY = float(np.float32(1.85e-5))


@dataclass(frozen=True)
class ABSForces:
    """Result of :func:`abs_force` (legacy units, §2.4).

    ``f`` total air-bearing force (N); ``xf`` (from the leading edge) and ``yf``
    (from the centre line) its centre, both dimensionless (units of L); ``fp``, ``fn``
    the positive and negative parts in **kgf** (as held in the legacy; ``* 9.81`` gives
    N as written to ``wload.dat``); ``xp, yp`` / ``xn, yn`` their centres;
    ``fl`` the dimensionless integral Σ(P − 1)ΔxΔy; shear force (N) and moments (N·m).
    """

    f: float
    xf: float
    yf: float
    fp: float
    xp: float
    yp: float
    fn: float
    xn: float
    yn: float
    fl: float
    fshear: float = 0.0
    zshear: float = 0.0
    tshear: float = 0.0
    rshear: float = 0.0

    def pitch_torque(self, xg: float, xl: float) -> float:
        """f·(xf − xg)·L (N·m), the air-bearing part of the suspension pitch torque."""
        return self.f * (self.xf - xg) * xl

    def roll_torque(self, yg: float, xl: float) -> float:
        """f·(yf − yg)·L (N·m), the air-bearing part of the suspension roll torque."""
        return self.f * (self.yf - yg) * xl

    def wload_row(self) -> tuple:
        """(f, xf, yf, fp·9.81, xp, yp, fn·9.81, xn, yn): ``wload.dat`` columns 2..10."""
        return (self.f, self.xf, self.yf, self.fp * G_LEGACY, self.xp, self.yp,
                self.fn * G_LEGACY, self.xn, self.yn)


def interior_index_maps(nx: int, ny: int, igp1: bool = False):
    """Node indices (0-based) of the integration and their neighbours (§8.1, igp1)."""
    def one(n):
        if igp1:
            tr = np.concatenate([np.arange(n - 2), [n - 1]])  # skip the inserted point n-2
        else:
            tr = np.arange(n)
        m = tr.size
        return tr[1:m - 1], tr[0:m - 2], tr[2:m]
    return one(nx), one(ny)


@dataclass(frozen=True)
class ForceGrid:
    """The grid-only parts of :func:`abs_force` for one grid (``force_grid``): the
    interior selection, the weights Δx_iΔy_j and the levers."""

    sel: tuple
    dxdy: np.ndarray
    xc: np.ndarray
    yr: np.ndarray
    x_half: np.ndarray
    ylever_legacy: np.ndarray
    ylever: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yl: float
    igp1: bool


def shear_moments(fshear: float, csk: float, ssk: float, zg: float, xl: float) -> tuple:
    """Pitch and roll moments (N·m) of the shear force ``fshear`` (N) about the pivot at
    height ``zg`` (units of L), the force along the disk's motion at skew cos/sin ``csk``,
    ``ssk``: (fshear·csk·zg·L, fshear·ssk·zg·L)."""
    return fshear * csk * zg * xl, fshear * ssk * zg * xl


def force_grid(x: np.ndarray, y: np.ndarray, yl: float, igp1: bool = False) -> ForceGrid:
    """Precompute the grid-only parts of :func:`abs_force` (pass it as ``grid``)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    (ic, im, ip), (jc, jm, jp) = interior_index_maps(x.size, y.size, igp1)
    delx = (x[ip] - x[im]) / 2.0
    dely = (y[jp] - y[jm]) / 2.0
    # a plain interior block is a slice (the same values as the index arrays, no copy)
    sel = ((slice(1, x.size - 1), slice(1, y.size - 1)) if not igp1 else np.ix_(ic, jc))
    return ForceGrid(sel=sel, dxdy=delx[:, None] * dely[None, :], xc=x[ic][:, None],
                     yr=(y[jc] - 0.5 * yl)[None, :], x_half=x[ic][:, None] - 0.5,
                     ylever_legacy=(y[jc] - 0.5)[None, :], ylever=(y[jc] - 0.5 * yl)[None, :],
                     x=x, y=y, yl=yl, igp1=igp1)


def abs_force(x: np.ndarray, y: np.ndarray, p: np.ndarray, h: np.ndarray, *, yl: float,
              xl: float, p0: float, omega: float, ra: float, ske: float, zg: float = 0.0,
              hm: float = 1.0e-8, amu: Optional[float] = None, igp1: bool = False,
              profile: NumericsProfile = CORRECTED,
              previous: Optional[ABSForces] = None,
              grid: Optional[ForceGrid] = None) -> ABSForces:
    """Integrate the pressure ``p`` (P = p/p0, (nx, ny)) as ``calc_ABS_force`` does.

    ``h`` is the node clearance (units of h_m) used by the Couette shear.  With
    ``profile.shear_hardcoded`` (legacy) the shear uses μ = 1.85e-5
    (single precision) and the lever (y − 0.5); otherwise μ = ``amu`` and (y − yl/2).
    Decision (both profiles): the Couette velocity is the disk speed at the slider centre,
    U = ω·ra, along the centre skew; the local disk speed differs from it by at most
    ±L/(2 ra) (±1.6 % for a 0.85 mm slider at 27 mm) and its direction by ±atan(L/(2 ra)),
    first-order variations that cancel in the force.
    If ω = 0 the legacy returns zero forces and keeps the previous centres.
    ``grid``: :func:`force_grid` of (x, y, yl, igp1), computed here when not given.
    """
    p0xl = p0 * xl * xl / G_LEGACY
    if omega == 0.0:
        base = previous if previous is not None else ABSForces(0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                                                                0.0, 0.0, 0.0, 0.0)
        return replace(base, f=0.0, fp=0.0, fn=0.0, fl=0.0, fshear=0.0, zshear=0.0,
                       tshear=0.0, rshear=0.0)
    g = grid if grid is not None else force_grid(x, y, yl, igp1)
    dxdy = g.dxdy
    a = (p[g.sel] - 1.0) * dxdy
    xc = g.xc
    yr = g.yr
    fl = float(a.sum())
    tl = float((a * xc).sum())
    rl = float((a * yr).sum())
    neg = a <= 0.0
    an = np.where(neg, a, 0.0)
    apos = np.where(neg, 0.0, a)
    fn = float(an.sum())
    tln = float((an * xc).sum())
    rln = float((an * yr).sum())
    fp = float(apos.sum())
    tlp = float((apos * xc).sum())
    rlp = float((apos * yr).sum())
    if fp <= 1.0e-14:
        fp = 1.0e-14
        tlp = 0.5e-14
    if fn >= -1.0e-14:
        fn = -1.0e-14
        tln = -0.5e-14
    f = fl * p0xl * G_LEGACY
    if abs(f * 1000.0 / G_LEGACY) <= 1.0e-7:
        f = float(np.copysign(G_LEGACY / 1000.0 * 1.0e-7, f))
        fl = f / (p0xl * G_LEGACY)
    xf = tl / fl
    yf = rl / fl

    # Couette shear (always computed)
    ssk = np.sin(ske)
    csk = np.cos(ske)
    if profile.shear_hardcoded:
        mu = MU_SHEAR_LEGACY
        ylever = g.ylever_legacy
    else:
        mu = amu if amu is not None else MU_SHEAR_LEGACY
        ylever = g.ylever
    tau = mu * omega * ra / h[g.sel] / hm * dxdy * xl * xl
    fshear = float(tau.sum())
    zshear = float((tau * (csk * ylever * xl + ssk * g.x_half * xl)).sum())
    tshear, rshear = shear_moments(fshear, csk, ssk, zg, xl)
    return ABSForces(f=f, xf=xf, yf=yf, fp=fp * p0xl, xp=tlp / fp, yp=rlp / fp,
                     fn=fn * p0xl, xn=tln / fn, yn=rln / fn, fl=fl, fshear=fshear,
                     zshear=zshear, tshear=tshear, rshear=rshear)
