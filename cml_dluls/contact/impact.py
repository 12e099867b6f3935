"""Bulk-interference (impact) force when the slider penetrates the disk.

docs/numerics.md §8.5; called by the time loop only during fine stepping
after a crash (a non-positive clearance).  The interference field is sampled on
a coarse 10 x 10 grid over the slider; an elastic half-space compliance matrix
(bilinear pressure cells, analytic 1/r integrals) links contact pressures and
interferences; an active-set loop drops tensile nodes.

``legacy`` (switch ``impact_model_defects``) reproduces the crash-fixed legacy
build (only corners that are contact nodes inside the grid receive coefficients,
the moment levers are those of the contact nodes): the compliance matrix accumulates over calls (it is
never reset), the influence stencil spans cell offsets -9..+1 only, the
contribution of a cell is added at the index of its LAST corner for all four
corner coefficients, the kernel constant is (1 - 2 nu)(1 + nu)/(2 E pi) with
pi = 3.142, logarithms come from the legacy AGM routine, the active-set removal
skips the entry shifted into a removed slot, the inverse is the legacy
Gauss-Jordan with its signed pivot (:mod:`cml_dluls.numerics.gauss_jordan`), and the roll lever arm lacks the 1e3 factor.
``corrected`` builds the matrix afresh at each call with a stencil symmetric
about the node, distributes each cell's four corner coefficients to their own
corners, uses the Boussinesq kernel (1 - nu^2)/(pi E r) of the dissertation
(chapter 3), exact logarithms and pi, a direct solve, and consistent moments
about the pivot.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..numerics.gauss_jordan import gauss_jordan_inverse_legacy
from ..profiles import NumericsProfile

NRED = 10          #: coarse grid points per direction
MAX_CONTACT = 500  #: legacy limit on contact nodes
NRAD = 10          #: stencil radius (cells)


def require_impact_modulus(youngs_modulus: float, source) -> None:
    """An InputError at the deck's line ``source`` = (file, line) when the slider penetrates
    the disk with an impact elastic modulus that is not > 0: a deck may leave it at 0 as
    long as the slider never touches the disk (the legacy then divides by it, inf/NaN
    forces); the message says what to set."""
    if not youngs_modulus > 0.0:
        raise InputError(source[0], source[1],
                         "the slider penetrates the disk (bulk interference) but the impact "
                         f"elastic modulus is {youngs_modulus}; set it (Pa) in the contact menu",
                         field="eyoung")


@dataclass
class ImpactResult:
    force: float = 0.0          #: fcont (N), pushes the slider away from the disk
    pitch_moment: float = 0.0   #: fsctx (N m)
    roll_moment: float = 0.0    #: fscty (N m)
    max_pressure: float = 0.0   #: f_maximp (kPa, as the legacy reports it)
    n_contact: int = 0


_FLOG_A = float(np.float32(1.57079633))
_FLOG_B = float(np.float32(20.79441542))


def _flog_legacy(v):
    """Legacy AGM logarithm (single-precision constants), vectorised."""
    if isinstance(v, (float, np.floating)) and v != 0.0 and math.isfinite(v):
        # scalar fast path (same IEEE operations, no numpy overhead: the time loop calls
        # this ~16 times per cell and 100 cells per contact node)
        t = 0.37252903e-8 / float(v)
        an = (t + 1.0) / 2.0
        gn = math.sqrt(t) if t >= 0.0 else math.nan
        for _ in range(25):
            if not abs(an - gn) > 1e-8:
                break
            an, gn = (an + gn) / 2, (math.sqrt(an * gn) if an * gn >= 0.0 else math.nan)
        if an != 0.0:
            return _FLOG_A / an - _FLOG_B
    v = np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = 0.37252903e-8 / v
        an = (t + 1.0) / 2.0
        gn = np.sqrt(t)
        for _ in range(25):
            if np.all(~(np.abs(an - gn) > 1e-8)):
                break
            an, gn = (an + gn) / 2, np.sqrt(an * gn)
        return float(np.float32(1.57079633)) / an - float(np.float32(20.79441542))


def cell_coefficients(x1, y1, x2, y2, log=np.log):
    """Integrals of the bilinear shape functions times 1/r over a rectangle.

    The rectangle has corners (x1, y1) - (x2, y2) relative to the field point;
    returns the four corner coefficients in the legacy corner order
    (x1,y1), (x2,y1), (x2,y2), (x1,y2).
    """
    def r(a, b):
        return np.sqrt(a * a + b * b)

    if log is np.log:
        from scipy.special import xlogy

        def alog(a, v):   # a * log(v), with the limit 0 where a = 0 (v may be 0 there)
            return xlogy(a, v)

        def s(a, b):      # b + sqrt(a^2 + b^2) without cancellation for b < 0
            rr = r(a, b)
            return b + rr if b >= 0 else a * a / (rr - b)
    else:
        def alog(a, v):
            return a * log(v)

        def s(a, b):      # the legacy evaluates the sum as written
            return b + r(a, b)

    def t1(a, b):
        return alog(a, s(a, b)) + alog(b, s(b, a))

    def t2(a, b):
        return (2 * b * r(a, b) + 2 * alog(a * a, s(a, b))) / 4

    def t3(a, b):
        return (2 * a * r(a, b) + 2 * alog(b * b, s(b, a))) / 4

    def t4(a, b):
        return r(a, b) ** 3 / 3

    with np.errstate(divide="ignore", invalid="ignore"):
        T1 = t1(x1, y1) - t1(x1, y2) - t1(x2, y1) + t1(x2, y2)
        T2 = t2(x1, y1) - t2(x1, y2) - t2(x2, y1) + t2(x2, y2)
        T3 = t3(x1, y1) - t3(x1, y2) - t3(x2, y1) + t3(x2, y2)
        T4 = t4(x1, y1) - t4(x1, y2) - t4(x2, y1) + t4(x2, y2)
    area = (x2 - x1) * (y2 - y1)
    c1 = (T1 * x2 * y2 - T2 * y2 - T3 * x2 + T4) / area
    c2 = (-T1 * x1 * y2 + T2 * y2 + T3 * x1 - T4) / area
    c3 = (T1 * x1 * y1 - T2 * y1 - T3 * x1 + T4) / area
    c4 = (-T1 * x2 * y1 + T2 * y1 + T3 * x2 - T4) / area
    return c1, c2, c3, c4


@dataclass
class BulkImpactModel:
    """Impact force model; keeps the legacy's persistent compliance storage as state."""
    youngs_modulus: float     #: eycrash (Pa)
    poisson: float            #: f_nu
    profile: NumericsProfile
    #: (file, line) of the deck's elastic-modulus field, for the error message when it is 0
    source: tuple = (None, None)
    _compliance: np.ndarray = field(default=None, repr=False)

    def __post_init__(self):
        self._compliance = np.zeros((MAX_CONTACT, MAX_CONTACT))

    # -------------------------------------------------------------- sampling
    @staticmethod
    def coarse_grid(x, y, h, hm, xl):
        """Coarse 10x10 sample: coordinates (mm), minimum interference heights (mm)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        dxr = (x[-1] - x[0]) / (NRED - 1)
        dyr = (y[-1] - y[0]) / (NRED - 1)
        # the legacy builds the coarse coordinates by repeated addition
        xr = np.cumsum(np.concatenate([[x[0] + dxr * 1e-6], np.full(NRED - 1, dxr)]))
        yr = np.cumsum(np.concatenate([[y[0] + dyr * 1e-6], np.full(NRED - 1, dyr)]))
        xr[-1] -= 2 * dxr * 1e-6
        yr[-1] -= 2 * dyr * 1e-6
        ix = np.searchsorted(x, xr, side="left")   # first fine index with x >= point
        iy = np.searchsorted(y, yr, side="left")
        ix = np.append(ix, ix[-1])
        iy = np.append(iy, iy[-1])
        hred = np.empty((NRED, NRED))
        h = np.asarray(h)
        for i in range(NRED):
            for j in range(NRED):
                blk = h[ix[i]:ix[i + 1] + 1, iy[j]:iy[j + 1] + 1]
                hred[i, j] = min(10.0e9, blk.min()) * hm * 1e3
        return xr * xl * 1e3, yr * xl * 1e3, dxr * xl * 1e3, dyr * xl * 1e3, hred

    # -------------------------------------------------------------- model
    def __call__(self, *, x, y, h, hm, xl, yl, xg, yg, clearance=None) -> ImpactResult:
        """Impact force of the grid clearance ``h`` (``clearance``, the whole film the
        time loop holds, is not used: the model samples ``h``)."""
        xr, yr, dx, dy, hred = self.coarse_grid(x, y, h, hm, xl)
        nodes = [(i, j) for i in range(NRED) for j in range(NRED) if hred[i, j] < 0.0]
        res = ImpactResult()
        if not nodes:
            return res
        require_impact_modulus(self.youngs_modulus, self.source)
        legacy = self.profile.impact_model_defects
        index = -np.ones((NRED, NRED), dtype=int)
        for k, (i, j) in enumerate(nodes):
            index[i, j] = k
        nc = len(nodes)
        if legacy:
            C = self._compliance  # persistent, never reset (as the legacy's static array)
            const = -(1 - 2 * self.poisson) * (1 + self.poisson) / (
                2 * self.youngs_modulus * 1e-3 * float(np.float32(3.142)))
            offsets = range(-NRAD + 1, 1)      # lower-left corner offsets -9..0: cells span -9..+1
            log = _flog_legacy
        else:
            C = np.zeros((nc, nc))
            # interference (negative) = -(1 - nu^2)/(pi E) * integral(p / r): E in kPa, lengths mm
            const = -(1 - self.poisson ** 2) / (np.pi * self.youngs_modulus * 1e-3)
            offsets = range(-NRAD, NRAD)
            log = np.log
        corner_di = (0, 1, 1, 0)
        corner_dj = (0, 0, 1, 1)
        for (i, j) in nodes:
            row = index[i, j]
            for oi in offsets:
                for oj in offsets:
                    # corner grid indices (0-based) and vertex coordinates
                    ci = [i + oi + d for d in corner_di]
                    cj = [j + oj + d for d in corner_dj]
                    vx = [xr[0] + c * dx for c in ci]
                    vy = [yr[0] + c * dy for c in cj]
                    coef = cell_coefficients(vx[0] - xr[i], vy[0] - yr[j], vx[2] - xr[i],
                                             vy[2] - yr[j], log=log)
                    if legacy:
                        # all four coefficients go to the LAST corner's column, only if
                        # it is a contact node inside the grid (the crash-fixed build)
                        a, b = ci[3], cj[3]
                        if 0 <= a < NRED and 0 <= b < NRED and index[a, b] >= 0:
                            for m in range(4):
                                C[row, index[a, b]] += coef[m] * const
                    else:
                        for m in range(4):
                            a, b = ci[m], cj[m]
                            if 0 <= a < NRED and 0 <= b < NRED and index[a, b] >= 0:
                                C[row, index[a, b]] += coef[m] * const
        disp = np.array([hred[i, j] for (i, j) in nodes])
        if legacy:
            # active set on the persistent storage, shifted in place as the legacy does;
            # the pressures of a pass are not shifted, so the entry moved into a removed
            # slot is skipped and later tests read the pressure of the original index
            bmap = list(nodes)
            while True:
                p = gauss_jordan_inverse_legacy(C[:nc, :nc], reset_pivot=True) @ disp[:nc]
                changed = False
                k = 0
                while k < nc:
                    if p[k] < 0.0:
                        changed = True
                        C[:nc, k:nc - 1] = C[:nc, k + 1:nc]
                        disp[k:nc - 1] = disp[k + 1:nc]
                        del bmap[k]
                        C[k:nc - 1, :nc] = C[k + 1:nc, :nc]
                        nc -= 1
                    k += 1
                if not changed:
                    break
            p = p[:nc]
            kept = bmap[:nc]
        else:
            active = list(range(nc))
            while True:
                p = np.linalg.solve(C[np.ix_(active, active)], disp[active])
                neg = p < 0.0
                if not neg.any():
                    break
                active = [a for a, n in zip(active, neg) if not n]
                if not active:
                    p = np.zeros(0)
                    break
            kept = [nodes[a] for a in active]
        fct = dx * dy * p * 1e-3
        res.force = float(fct.sum())
        res.max_pressure = float(max(0.0, p.max())) if p.size else 0.0
        res.n_contact = len(kept)
        xk = np.array([xr[i] for i, _ in kept])
        yk = np.array([yr[j] for _, j in kept])
        if legacy:
            res.pitch_moment = float(-(fct * (xk - xg * xl * 1e3)).sum() * 1e-3)
            res.roll_moment = float(-(fct * (yk - (0.5 * yl + yg) * xl)).sum() * 1e-3)
        else:
            # corrected: the moments of a force that pushes the slider away from the disk have
            # the sign of the air bearing's f (x_f - x_g) L and the asperity contact's txr (the
            # legacy's fsctx/fscty carry the opposite sign), about the pivot
            res.pitch_moment = float((fct * (xk - xg * xl * 1e3)).sum() * 1e-3)
            res.roll_moment = float((fct * (yk - (0.5 * yl + yg) * xl * 1e3)).sum() * 1e-3)
        return res
