"""Pressure-adaptive air-bearing grid (``docs/numerics.md`` §5.4).

The legacy program re-grids exactly once, at pre-processing, from the steady
pressure on the initial (sectioned and snapped) grid.  The algorithm, as coded
in the public Fortran (``grid.f: adaptive, adpt_grid, interp, interp1``):

1. a gradient measure per grid line (``ipmax = 1``: the largest centred
   difference over the interior rows; otherwise 0.001 plus the sum of the
   half centred differences), floor 0.001, divided by the line spacing;
2. dynamic range limited to ``difmax``;
3. resampled linearly onto 1001 uniform points;
4. smoothed with ``exp(-|xi_k - xi_m| * decay)`` (a plain sum, no quadrature
   weights, kept in both profiles (``docs/numerics.md`` §16.29) because the scaling of step 6
   removes the constant factor and the dissertation gives no other rule);
5. (x only) a taper density spike ``C * axt * exp(-|xi - xt| * 100)``;
6. scaled to ``n - 1`` nodes; cumulative node count;
7. node positions from the quadratic of each linear-density segment;
8. (x only, taper present) the taper loop, raising ``axt`` by 4 per round
   until the pressure rise at the taper is resolved (up to 8 rounds);
9. the pressure is interpolated bilinearly onto the new grid (initial guess
   of the next steady solve).

All loops are written in the Fortran's order (numba) so that the sums round
exactly as the legacy ones: the legacy ``x.dat``/``y.dat`` are reproduced to
1e-9.  Pressure arrays are indexed ``p[i, j]`` with ``i`` along x (length) and
``j`` along y (width), ``shape == (nx, ny)``.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import NumericalError
from ..profiles import CORRECTED, NumericsProfile

log = logging.getLogger("cml_dluls.geometry.adaptive")

#: number of uniform resampling points of the density (``ngrad`` in the Fortran)
NGRAD = 1001
#: exponential decay rate of the taper density spike (``dxt``)
TAPER_DECAY = 100.0
#: initial taper amplitude and its increment per taper round (``axt``)
TAPER_AXT0 = 2.0
TAPER_AXT_STEP = 4.0
#: maximum number of counted taper rounds
TAPER_MAX_ROUNDS = 8
#: safety cap on *uncounted* taper rounds in the legacy profile (``adaptive_taper_round_quirk`` can loop forever)
TAPER_MAX_UNCOUNTED = 10000


# ---------------------------------------------------------------------------
# kernels (1-based logic transcribed to 0-based indices; loop orders kept)
# ---------------------------------------------------------------------------
@njit(cache=True)
def _gradient_lines(coord, p, ipmax):
    """Gradient measure per line i of ``p[i, :]`` at ``coord[i]`` (``docs/numerics.md`` §5.4 step 1)
    and its running maximum.

    The x lines pass ``p``, the y lines ``p.T`` (a view: the same values, differenced
    and summed in the legacy order of the y loop).
    """
    n, m = p.shape
    dn = np.empty(n)
    dmax = 0.001
    for i in range(n):
        d = 0.001
        for j in range(1, m - 1):
            if ipmax == 1:
                if i == n - 1:
                    v = abs(p[i, j] - p[i - 1, j])
                elif i == 0:
                    v = abs(p[i + 1, j] - p[i, j])
                else:
                    v = abs(p[i + 1, j] - p[i - 1, j])
                d = max(d, v)
            else:
                if i == n - 1:
                    d = d + abs(p[i, j] - p[i - 1, j])
                elif i == 0:
                    d = d + abs(p[i + 1, j] - p[i, j])
                else:
                    d = d + abs(p[i + 1, j] - p[i - 1, j]) / 2.0
        if i == n - 1:
            d = d / (coord[i] - coord[i - 1])
        elif i == 0:
            d = d / (coord[i + 1] - coord[i])
        else:
            d = d / (coord[i + 1] - coord[i - 1])
        dn[i] = d
        if dmax < d:
            dmax = d
    return dn, dmax


@njit(cache=True)
def _bracket(x, xn):
    """Index ix (0-based) and weight cox of each new point in the old grid (``interp1``).

    End points use the first / last interval with weights 1 / 0; interior points
    the interval ``x[ix] <= xn < x[ix+1]``, searched forward from the previous one.
    """
    n = x.shape[0]
    m = xn.shape[0]
    ixn = np.zeros(m, dtype=np.int64)
    cox = np.zeros(m)
    ixn[0] = 0
    ixn[m - 1] = n - 2
    for i in range(1, m - 1):
        ix = ixn[i - 1]
        while not (x[ix] <= xn[i] and x[ix + 1] > xn[i]):
            ix += 1
            if ix >= n - 1:
                return ixn, cox, i  # not bracketed: report the failing point
        ixn[i] = ix
        cox[i] = (x[ix + 1] - xn[i]) / (x[ix + 1] - x[ix])
    cox[0] = 1.0
    cox[m - 1] = 0.0
    return ixn, cox, -1


@njit(cache=True)
def _interp2(ixn, cox, jyn, coy, p):
    """Bilinear interpolation of ``p`` with precomputed brackets (``grid.f: interp``)."""
    m = ixn.shape[0]
    k = jyn.shape[0]
    pn = np.empty((m, k))
    for i in range(m):
        for j in range(k):
            pn[i, j] = (cox[i] * (p[ixn[i], jyn[j]] * coy[j]
                                  + p[ixn[i], jyn[j] + 1] * (1.0 - coy[j]))
                        + (1.0 - cox[i]) * (p[ixn[i] + 1, jyn[j]] * coy[j]
                                            + p[ixn[i] + 1, jyn[j] + 1] * (1.0 - coy[j])))
    return pn


@njit(cache=True)
def _adpt_axis(xi, dnp, nxp, length, dec, xt, axt, dxt):
    """New node positions from a sampled density (``grid.f: adpt_grid``), steps 4-7.

    ``xi``: the uniform sample points, ``dnp``: the density there; returns
    ``nxp`` positions with ``xp[0] = 0`` and ``xp[-1] = length``.
    """
    n = xi.shape[0]
    dx = np.empty(n)
    for k in range(n - 1):
        dx[k] = xi[k + 1] - xi[k]
    dn = np.empty(n)
    for k in range(n):
        s = 0.0
        for j in range(n):
            s = s + dnp[j] * np.exp(-abs(xi[k] - xi[j]) * dec)
        dn[k] = s
    const = 0.0
    for k in range(n - 1):
        const = const + dx[k] * (dn[k] + dn[k + 1]) / 2.0
    for k in range(n):
        dn[k] = dn[k] + const * axt * np.exp(-abs(xi[k] - xt) * dxt)
    const = 0.0
    for k in range(n - 1):
        const = const + dx[k] * (dn[k] + dn[k + 1]) / 2.0
    const = float(nxp - 1) / const
    for k in range(n):
        dn[k] = dn[k] * const
    cn = np.empty(n)
    cn[0] = 1.0
    for k in range(1, n):
        cn[k] = cn[k - 1] + dx[k - 1] * (dn[k - 1] + dn[k]) / 2.0
    xp = np.zeros(nxp)
    for k in range(n - 1):
        a = (dn[k + 1] - dn[k]) / 2.0 / dx[k]
        b = (xi[k + 1] * dn[k] - xi[k] * dn[k + 1]) / 2.0 / dx[k]
        c = cn[k] - xi[k] * ((2.0 * xi[k + 1] - xi[k]) * dn[k] - xi[k] * dn[k + 1]) / 2.0 / dx[k]
        jlo = int(cn[k] + 1.0)
        jhi = int(cn[k + 1])
        for jj in range(jlo, jhi + 1):  # 1-based node number J
            if jj < 1 or jj > nxp:
                continue
            fj = float(jj)
            if abs(a) > abs(b):
                xp[jj - 1] = (np.sqrt(b * b - a * (c - fj)) - b) / a
            else:
                xp[jj - 1] = (fj - c) / (np.sqrt(b * b - a * (c - fj)) + b)
    xp[0] = 0.0
    xp[nxp - 1] = length
    return xp


# ---------------------------------------------------------------------------
# public functions
# ---------------------------------------------------------------------------
def gradient_density(x: np.ndarray, y: np.ndarray, p: np.ndarray, ipmax: int,
                     difmax: float) -> tuple[np.ndarray, np.ndarray]:
    """Per-line gradient measures ``dnx`` (length nx) and ``dny`` (ny), steps 1-2 of ``docs/numerics.md`` §5.4."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    p = np.ascontiguousarray(p, dtype=np.float64)
    dnx, dnxx = _gradient_lines(x, p, int(ipmax))
    dny, dnyx = _gradient_lines(y, p.T, int(ipmax))
    dnx = np.maximum(dnx, dnxx / difmax)
    dny = np.maximum(dny, dnyx / difmax)
    return dnx, dny


def uniform_samples(length: float = 1.0, n: int = NGRAD) -> np.ndarray:
    """The resampling points ``xi_k = (k-1) * (1/(n-1)) * length`` (``xtemp``/``ytemp``)."""
    base = np.arange(n, dtype=np.float64) * (1.0 / float(n - 1))
    return base * length if length != 1.0 else base


def interp1(x: np.ndarray, xn: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Linear resampling of ``f`` (on ``x``) onto ``xn`` as ``grid.f: interp1`` does it.

    The first and last new points take the first/last values exactly; every
    interior point ``xn[i]`` must satisfy ``x[0] <= xn[i] < x[-1]``.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    xn = np.ascontiguousarray(xn, dtype=np.float64)
    ixn, cox, bad = _bracket(x, xn)
    if bad >= 0:
        raise NumericalError(f"interpolation point {xn[bad]!r} outside the grid [{x[0]!r}, {x[-1]!r})")
    f = np.asarray(f, dtype=np.float64)
    return cox * f[ixn] + (1.0 - cox) * f[ixn + 1]


def interp2(x: np.ndarray, xn: np.ndarray, y: np.ndarray, yn: np.ndarray,
            p: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of ``p[i, j]`` from grid (x, y) onto (xn, yn) (``grid.f: interp``)."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    ixn, cox, bad = _bracket(x, np.ascontiguousarray(xn, dtype=np.float64))
    if bad >= 0:
        raise NumericalError(f"interpolation point x = {xn[bad]!r} outside the old grid")
    jyn, coy, bad = _bracket(y, np.ascontiguousarray(yn, dtype=np.float64))
    if bad >= 0:
        raise NumericalError(f"interpolation point y = {yn[bad]!r} outside the old grid")
    return _interp2(ixn, cox, jyn, coy, np.ascontiguousarray(p, dtype=np.float64))


def adapt_axis(xi: np.ndarray, density: np.ndarray, n: int, length: float, decay: float,
               xt: float = 0.0, axt: float = 0.0, dxt: float = TAPER_DECAY) -> np.ndarray:
    """``n`` node positions on [0, length] following the sampled ``density`` (``adpt_grid``).

    Steps 3-5 of ``docs/numerics.md`` §5.4: smoothing with ``exp(-|d| * decay)``, optional
    taper spike ``C * axt * exp(-|xi - xt| * dxt)``, scaling to ``n - 1``,
    inversion of the cumulative node count by the quadratic of each segment.
    """
    xi = np.ascontiguousarray(xi, dtype=np.float64)
    density = np.ascontiguousarray(density, dtype=np.float64)
    if xi.shape != density.shape:
        raise ValueError("density must be sampled on xi")
    return _adpt_axis(xi, density, int(n), float(length), float(decay), float(xt),
                      float(axt), float(dxt))


@dataclass(frozen=True)
class AdaptiveResult:
    """Output of :func:`adaptive_grid` (grid not yet snapped)."""
    x: np.ndarray          #: new x positions (unsnapped), x[0] = 0, x[-1] = 1
    y: np.ndarray          #: new y positions (unsnapped), y[0] = 0, y[-1] = yl
    p: np.ndarray          #: pressure interpolated onto (x, y): initial guess of the next solve
    axt: float             #: taper amplitude of the grid kept (0 without taper)
    taper_rounds: int      #: number of x grids built (1 without taper)


def adaptive_grid(x: np.ndarray, y: np.ndarray, p: np.ndarray, *, difmax: float, decay: float,
                  ipmax: int, yl: float, xt: float = 0.0,
                  profile: NumericsProfile = CORRECTED) -> AdaptiveResult:
    """One adaptive re-grid from the steady pressure ``p`` on (x, y) (``docs/numerics.md`` §5.4).

    ``xt`` is the normalised taper length (``rail.dat`` xt / xl); the taper
    loop (step 8) runs when ``xt > 1e-10``.  Grid sizes are unchanged.  The
    returned grid is *not* snapped: the caller applies :func:`~.grid.snap_grid`
    (``docs/numerics.md`` §5.4 step 8); the pressure is interpolated before snapping and not
    re-interpolated after, as in the legacy code.

    ``docs/numerics.md``, switch ``adaptive_taper_round_quirk``: when the taper
    index is below ``nx // 12`` the legacy loop does not count the round (it can
    loop for ever; here it raises :class:`NumericalError` after
    ``TAPER_MAX_UNCOUNTED`` such rounds); the corrected profile counts it.
    """
    quirk = bool(profile.adaptive_taper_round_quirk)
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    p = np.ascontiguousarray(p, dtype=np.float64)
    nx, ny = x.size, y.size
    if p.shape != (nx, ny):
        raise ValueError(f"pressure shape {p.shape} does not match the grid ({nx}, {ny})")
    dnx, dny = gradient_density(x, y, p, ipmax, difmax)
    xs = uniform_samples(1.0)
    ys = xs * yl
    dnx_s = interp1(x, xs, dnx)
    dny_s = interp1(y, ys, dny)
    yn = adapt_axis(ys, dny_s, ny, yl, decay, 0.0, 0.0, 0.0)
    if xt > 1e-10:
        axt = TAPER_AXT0
        enough = False
        rounds = 1          # the Fortran's iround (counted rounds)
        built = 0
        uncounted = 0
        ninc = nx // 12
        while not enough and rounds <= TAPER_MAX_ROUNDS:
            xn = adapt_axis(xs, dnx_s, nx, 1.0, decay, xt, axt, TAPER_DECAY)
            pn = interp2(x, xn, y, yn, p)
            built += 1
            # 1-based ind with xn(ind) < xt <= xn(ind+1)
            hits = np.nonzero((xn[:-1] < xt) & (xn[1:] >= xt))[0]
            if hits.size == 0:
                raise NumericalError(f"taper end xt = {xt!r} not inside the adaptive grid")
            ind = int(hits[0]) + 1
            if ind < ninc:
                uncounted += 1
                if quirk:
                    if uncounted > TAPER_MAX_UNCOUNTED:
                        raise NumericalError(
                            "adaptive taper loop does not terminate (taper index below nx/12; "
                            "legacy defect 19)")
                else:
                    rounds += 1
                axt += TAPER_AXT_STEP
                continue
            pmaxind = max(1.0, float(pn[ind, :].max()))            # P(ind+1, j), 1-based
            pmaxi = max(1.0, float(pn[ind - ninc + 1, :].max()))   # P(ind-ninc+2, j)
            if (pmaxi - 1.0) >= 0.2 * (pmaxind - 1.0):
                enough = True
            rounds += 1
            axt += TAPER_AXT_STEP
        axt -= TAPER_AXT_STEP
        log.debug("adaptive taper loop: %d grids, axt = %g", built, axt)
        return AdaptiveResult(xn, yn, pn, axt, built)
    xn = adapt_axis(xs, dnx_s, nx, 1.0, decay, 0.0, 0.0, TAPER_DECAY)
    pn = interp2(x, xn, y, yn, p)
    return AdaptiveResult(xn, yn, pn, 0.0, 1)
