"""The legacy Reynolds iteration (``reynolds.f: reyneq``, ``acmdn``, ``acmup``; §6.5-§6.6).

Picard outer loop with lagged coefficients; inside, ADI line sweeps with block
corrections, switching to one additive-correction multigrid V-cycle (2x2 aggregation,
4 coarse levels) whenever a sweep reduces the residual by less than half.  Counts and
stopping rules are the legacy ones:

* outer loop: coefficients from the current P, residual R; return when the call has
  evaluated the coefficients more than once and (R < akmax or more than 100 times);
* inner loop: ADI sweep; ratio ≤ 0.5 → another sweep; otherwise V-cycle
  (2 sweeps per coarse level going down, 16/16/2 going up) + one fine sweep that clips
  P < 0 to 0.05; stop the inner loop when R ≤ akmax or after 100 passes.

One ADI sweep = x-line Gauss-Seidel (rows ascending), x block correction (one
unknown per column), y-line Gauss-Seidel (columns ascending), y block correction.
The same sweep routine serves every level: on level 0 the unknown is P with the
fixed boundary P = 1, on coarse levels the correction with zero boundary values.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from .discretisation import coefficients, residual_norm

NITMAX = 100
CLIP_VALUE = 0.05
N_COARSE_LEVELS = 4
#: ADI sweeps per coarse level on the way down, and on the way up for levels 3, 2, 1.
SWEEPS_DOWN = 2
SWEEPS_UP = (16, 16, 2)


@njit(cache=True, error_model="numpy")
def tridag(a, b, c, d, n, beta, gamma):
    """Thomas algorithm without pivoting (``math_utility.f: tridag``); solution in ``d``.

    ``beta``, ``gamma``: work vectors of length ≥ n.
    """
    beta[0] = b[0]
    gamma[0] = d[0] / beta[0]
    for i in range(1, n):
        beta[i] = b[i] - a[i] * c[i - 1] / beta[i - 1]
        gamma[i] = (d[i] - a[i] * gamma[i - 1]) / beta[i]
    d[n - 1] = gamma[n - 1]
    for i in range(n - 2, -1, -1):
        d[i] = gamma[i] - c[i] * d[i + 1] / beta[i]


def sweep_work(nx: int, ny: int) -> np.ndarray:
    """Work vectors of :func:`adi_sweep` (10 rows of length max(nx, ny))."""
    return np.zeros((10, max(nx, ny)))


def sweep_factor_arrays(nx: int, ny: int) -> tuple:
    """Arrays of :func:`sweep_factors` for a level of (nx − 2) x (ny − 2) unknowns."""
    return np.zeros((2, nx - 2, ny - 2)), np.zeros((6, max(nx, ny)))


@njit(cache=True, error_model="numpy")
def sweep_factors(aw, ae, as_, an, ap, lf, bf):
    """Coefficient-only parts of the ADI sweep, computed once per set of coefficients.

    The Thomas pivots β of every x line (``lf[0]``) and y line (``lf[1]``), and the
    block-correction systems: ``bf[0:3]`` = (a, β, c) of the x block correction (one
    unknown per column), ``bf[3:6]`` those of the y block correction.  They do not
    depend on the iterate, so the sweeps reuse them; each value is formed with the
    operations and operands of ``tridag`` (same bits).
    """
    mx, my = ap.shape
    bx = lf[0]
    by = lf[1]
    for l in range(my):
        beta = ap[0, l]
        bx[0, l] = beta
        for k in range(1, mx):
            beta = ap[k, l] - (-aw[k, l]) * (-ae[k - 1, l]) / beta
            bx[k, l] = beta
    for k in range(mx):
        beta = ap[k, 0]
        by[k, 0] = beta
        for l in range(1, my):
            beta = ap[k, l] - (-as_[k, l]) * (-an[k, l - 1]) / beta
            by[k, l] = beta
    xa = bf[0]
    xb = bf[1]
    xc = bf[2]
    ya = bf[3]
    yb = bf[4]
    yc = bf[5]
    # x block correction: sums per column over its nodes (l ascending)
    for k in range(mx):
        xa[k] = 0.0
        xb[k] = 0.0
        xc[k] = 0.0
    for l in range(my):
        for k in range(mx):
            xa[k] = xa[k] - aw[k, l]
            v = xb[k] + ap[k, l]
            if l != 0:
                v = v - as_[k, l]
            if l != my - 1:
                v = v - an[k, l]
            xb[k] = v
            xc[k] = xc[k] - ae[k, l]
    xa[0] = 0.0
    xc[mx - 1] = 0.0
    # y block correction: sums per row over its nodes (k ascending)
    for l in range(my):
        ya[l] = 0.0
        yb[l] = 0.0
        yc[l] = 0.0
    for k in range(mx):
        for l in range(my):
            ya[l] = ya[l] - as_[k, l]
            v = yb[l] + ap[k, l]
            if k != 0:
                v = v - aw[k, l]
            if k != mx - 1:
                v = v - ae[k, l]
            yb[l] = v
            yc[l] = yc[l] - an[k, l]
    ya[0] = 0.0
    yc[my - 1] = 0.0
    # pivots of the two block systems (b replaced by β in place)
    for k in range(1, mx):
        xb[k] = xb[k] - xa[k] * xc[k - 1] / xb[k - 1]
    for l in range(1, my):
        yb[l] = yb[l] - ya[l] * yc[l - 1] / yb[l - 1]


@njit(cache=True, error_model="numpy")
def adi_sweep(aw, ae, as_, an, ap, b, u, clip, fine, sw, lf, bf):
    """One ADI sweep on a level (x lines, x block correction, y lines, y block correction).

    ``u`` has shape ``(mx+2, my+2)`` with boundary values; with ``clip`` every value < 0
    is set to 0.05 after the final y block correction.  ``fine`` selects the level-0
    arithmetic (right-hand side b + neighbour terms, boundary links added) against the
    coarse-level one (neighbour terms + b, zero boundary corrections), so that every
    sum is formed in the legacy order.  ``sw``: :func:`sweep_work`; ``lf``, ``bf``: the
    pivots and block systems of :func:`sweep_factors` for these coefficients.

    Each tridiagonal solve is ``tridag``'s forward and back substitution with the
    precomputed pivots; the block-correction sums of all columns (rows) are accumulated
    side by side, each still over its own nodes in the legacy order: the same values.
    """
    mx, my = ap.shape
    td = sw[3]
    gamma = sw[5]
    sd = sw[9]
    bx = lf[0]
    by = lf[1]
    # x-line Gauss-Seidel, rows ascending
    for l in range(my):
        j = l + 1
        for k in range(mx):
            i = k + 1
            if fine:
                td[k] = b[k, l] + as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1]
            else:
                td[k] = as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1] + b[k, l]
        if fine:
            td[0] = td[0] + aw[0, l] * u[0, j]
            td[mx - 1] = td[mx - 1] + ae[mx - 1, l] * u[mx + 1, j]
        g = td[0] / bx[0, l]
        gamma[0] = g
        for k in range(1, mx):
            g = (td[k] - (-aw[k, l]) * g) / bx[k, l]
            gamma[k] = g
        v = gamma[mx - 1]
        u[mx, j] = v
        for k in range(mx - 2, -1, -1):
            v = gamma[k] - (-ae[k, l]) * v / bx[k, l]
            u[k + 1, j] = v
    # x block correction: one correction per column
    for k in range(mx):
        sd[k] = 0.0
    for l in range(my):
        j = l + 1
        for k in range(mx):
            i = k + 1
            sd[k] = (sd[k] + b[k, l] + aw[k, l] * u[i - 1, j] + ae[k, l] * u[i + 1, j]
                     + as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1] - ap[k, l] * u[i, j])
    _block_solve(bf[0], bf[1], bf[2], sd, gamma, mx)
    for k in range(mx):
        for l in range(my):
            u[k + 1, l + 1] += sd[k]
    # y-line Gauss-Seidel, columns ascending
    for k in range(mx):
        i = k + 1
        for l in range(my):
            j = l + 1
            if fine:
                td[l] = b[k, l] + aw[k, l] * u[i - 1, j] + ae[k, l] * u[i + 1, j]
            else:
                td[l] = aw[k, l] * u[i - 1, j] + ae[k, l] * u[i + 1, j] + b[k, l]
        if fine:
            td[0] = td[0] + as_[k, 0] * u[i, 0]
            td[my - 1] = td[my - 1] + an[k, my - 1] * u[i, my + 1]
        g = td[0] / by[k, 0]
        gamma[0] = g
        for l in range(1, my):
            g = (td[l] - (-as_[k, l]) * g) / by[k, l]
            gamma[l] = g
        v = gamma[my - 1]
        u[i, my] = v
        for l in range(my - 2, -1, -1):
            v = gamma[l] - (-an[k, l]) * v / by[k, l]
            u[i, l + 1] = v
    # y block correction: one correction per row
    for l in range(my):
        sd[l] = 0.0
    for k in range(mx):
        i = k + 1
        for l in range(my):
            j = l + 1
            sd[l] = (sd[l] + b[k, l] + aw[k, l] * u[i - 1, j] + ae[k, l] * u[i + 1, j]
                     + as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1] - ap[k, l] * u[i, j])
    _block_solve(bf[3], bf[4], bf[5], sd, gamma, my)
    for l in range(my):
        for k in range(mx):
            v = u[k + 1, l + 1] + sd[l]
            if clip and v < 0.0:
                v = CLIP_VALUE
            u[k + 1, l + 1] = v


@njit(cache=True, error_model="numpy")
def _block_solve(a, beta, c, d, gamma, n):
    """``tridag`` with precomputed pivots ``beta``; solution in ``d``."""
    gamma[0] = d[0] / beta[0]
    for i in range(1, n):
        gamma[i] = (d[i] - a[i] * gamma[i - 1]) / beta[i]
    d[n - 1] = gamma[n - 1]
    for i in range(n - 2, -1, -1):
        d[i] = gamma[i] - c[i] * d[i + 1] / beta[i]


@njit(cache=True, error_model="numpy")
def restrict(aw, ae, as_, an, ap, b, u, caw, cae, cas, can, cap, cb):
    """Additive-correction coarse operator on 2x2 aggregates and the restricted residual.

    Coarse unknown (kc, lc) aggregates the fine interior unknowns 2kc, 2kc+1 in each
    direction; the coarse RHS is the sum of the 4 fine residuals at the current ``u``,
    summed term by term in the legacy order (4 b, 4 a_P·u, then W, E, S, N links of the
    two fine nodes of the left column, then of the right column).
    """
    mcx, mcy = cap.shape
    for lc in range(mcy):
        l1 = 2 * lc
        l2 = l1 + 1
        for kc in range(mcx):
            k1 = 2 * kc
            k2 = k1 + 1
            cap[kc, lc] = (ap[k1, l1] + ap[k2, l1] + ap[k1, l2] + ap[k2, l2]
                           - ae[k1, l1] - ae[k1, l2] - aw[k2, l1] - aw[k2, l2]
                           - as_[k1, l2] - as_[k2, l2] - an[k1, l1] - an[k2, l1])
            caw[kc, lc] = aw[k1, l1] + aw[k1, l2]
            cae[kc, lc] = ae[k2, l1] + ae[k2, l2]
            cas[kc, lc] = as_[k1, l1] + as_[k2, l1]
            can[kc, lc] = an[k1, l2] + an[k2, l2]
            r = b[k1, l1] + b[k2, l1] + b[k1, l2] + b[k2, l2]
            r = (r - ap[k1, l1] * u[k1 + 1, l1 + 1] - ap[k2, l1] * u[k2 + 1, l1 + 1]
                 - ap[k1, l2] * u[k1 + 1, l2 + 1] - ap[k2, l2] * u[k2 + 1, l2 + 1])
            for k in (k1, k2):
                i = k + 1
                r = (r + aw[k, l1] * u[i - 1, l1 + 1] + aw[k, l2] * u[i - 1, l2 + 1]
                     + ae[k, l1] * u[i + 1, l1 + 1] + ae[k, l2] * u[i + 1, l2 + 1]
                     + as_[k, l1] * u[i, l1] + as_[k, l2] * u[i, l2]
                     + an[k, l1] * u[i, l1 + 2] + an[k, l2] * u[i, l2 + 2])
            cb[kc, lc] = r


@njit(cache=True, error_model="numpy")
def prolong_add(uc, u):
    """Add the coarse correction to the 4 fine unknowns of each aggregate (injection)."""
    mcx = uc.shape[0] - 2
    mcy = uc.shape[1] - 2
    for lc in range(mcy):
        for kc in range(mcx):
            v = uc[kc + 1, lc + 1]
            i = 2 * kc + 1
            j = 2 * lc + 1
            u[i, j] += v
            u[i + 1, j] += v
            u[i, j + 1] += v
            u[i + 1, j + 1] += v


@njit(cache=True, error_model="numpy")
def v_cycle(aw, ae, as_, an, ap, b, p, levels, sw, lf, bf):
    """One additive-correction V-cycle followed by the fine sweep with the 0.05 clip.

    ``levels`` is a tuple of per-level work arrays (aw, ae, as, an, ap, b, du, pivots,
    block systems) for the 4 coarse levels, preallocated by :func:`make_levels`; ``lf``,
    ``bf`` the :func:`sweep_factors` of the fine coefficients.
    """
    # level 1 from level 0
    l1, l2, l3, l4 = levels
    restrict(aw, ae, as_, an, ap, b, p, l1[0], l1[1], l1[2], l1[3], l1[4], l1[5])
    l1[6][:, :] = 0.0
    sweep_factors(l1[0], l1[1], l1[2], l1[3], l1[4], l1[7], l1[8])
    for _ in range(SWEEPS_DOWN):
        adi_sweep(l1[0], l1[1], l1[2], l1[3], l1[4], l1[5], l1[6], False, False, sw,
                  l1[7], l1[8])
    restrict(l1[0], l1[1], l1[2], l1[3], l1[4], l1[5], l1[6],
             l2[0], l2[1], l2[2], l2[3], l2[4], l2[5])
    l2[6][:, :] = 0.0
    sweep_factors(l2[0], l2[1], l2[2], l2[3], l2[4], l2[7], l2[8])
    for _ in range(SWEEPS_DOWN):
        adi_sweep(l2[0], l2[1], l2[2], l2[3], l2[4], l2[5], l2[6], False, False, sw,
                  l2[7], l2[8])
    restrict(l2[0], l2[1], l2[2], l2[3], l2[4], l2[5], l2[6],
             l3[0], l3[1], l3[2], l3[3], l3[4], l3[5])
    l3[6][:, :] = 0.0
    sweep_factors(l3[0], l3[1], l3[2], l3[3], l3[4], l3[7], l3[8])
    for _ in range(SWEEPS_DOWN):
        adi_sweep(l3[0], l3[1], l3[2], l3[3], l3[4], l3[5], l3[6], False, False, sw,
                  l3[7], l3[8])
    restrict(l3[0], l3[1], l3[2], l3[3], l3[4], l3[5], l3[6],
             l4[0], l4[1], l4[2], l4[3], l4[4], l4[5])
    l4[6][:, :] = 0.0
    sweep_factors(l4[0], l4[1], l4[2], l4[3], l4[4], l4[7], l4[8])
    for _ in range(SWEEPS_DOWN):
        adi_sweep(l4[0], l4[1], l4[2], l4[3], l4[4], l4[5], l4[6], False, False, sw,
                  l4[7], l4[8])
    # back up: 16 sweeps on level 3, 16 on level 2, 2 on level 1
    prolong_add(l4[6], l3[6])
    for _ in range(SWEEPS_UP[0]):
        adi_sweep(l3[0], l3[1], l3[2], l3[3], l3[4], l3[5], l3[6], False, False, sw,
                  l3[7], l3[8])
    prolong_add(l3[6], l2[6])
    for _ in range(SWEEPS_UP[1]):
        adi_sweep(l2[0], l2[1], l2[2], l2[3], l2[4], l2[5], l2[6], False, False, sw,
                  l2[7], l2[8])
    prolong_add(l2[6], l1[6])
    for _ in range(SWEEPS_UP[2]):
        adi_sweep(l1[0], l1[1], l1[2], l1[3], l1[4], l1[5], l1[6], False, False, sw,
                  l1[7], l1[8])
    prolong_add(l1[6], p)
    adi_sweep(aw, ae, as_, an, ap, b, p, True, True, sw, lf, bf)


def make_levels(nx: int, ny: int):
    """Work arrays of the 4 coarse levels: sizes n_{l+1} = 2 + (n_l − 2)//2 (§6.6)."""
    levels = []
    mx, my = nx - 2, ny - 2
    for _ in range(N_COARSE_LEVELS):
        if mx % 2 or my % 2:
            raise ValueError("the legacy multigrid needs grids of the form 16n+2 "
                             f"(got {nx} x {ny})")
        mx //= 2
        my //= 2
        arrs = (tuple(np.zeros((mx, my)) for _ in range(6)) + (np.zeros((mx + 2, my + 2)),)
                + sweep_factor_arrays(mx + 2, my + 2))
        levels.append(arrs)
    return tuple(levels)


@njit(cache=True, error_model="numpy")
def reyneq_legacy(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                  transient, sq, h_new, h_old, p_old, akmax, levels,
                  aw, ae, as_, an, ap, b, work, sw, lf, bf):
    """The legacy ``reyneq`` iteration on ``p`` (in place).

    ``work``: face work arrays of :func:`~.discretisation.coefficients`; ``sw``:
    :func:`sweep_work`; ``lf``, ``bf``: :func:`sweep_factor_arrays` of the fine level.

    Returns (R, number of coefficient evaluations, number of inner passes).
    """
    nreyneq = 0
    total_inner = 0
    while True:
        nreyneq += 1
        coefficients(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                     transient, sq, h_new, h_old, p_old, aw, ae, as_, an, ap, b, work)
        ak = residual_norm(aw, ae, as_, an, ap, b, p)
        sweep_factors(aw, ae, as_, an, ap, lf, bf)
        if nreyneq > 1 and (ak < akmax or nreyneq > NITMAX):
            return ak, nreyneq, total_inner
        rakpre = ak
        kint = 0
        while True:
            kint += 1
            total_inner += 1
            adi_sweep(aw, ae, as_, an, ap, b, p, False, True, sw, lf, bf)
            rak = residual_norm(aw, ae, as_, an, ap, b, p)
            ratio = rak / rakpre
            rakpre = rak
            if ratio <= 0.5:
                continue
            v_cycle(aw, ae, as_, an, ap, b, p, levels, sw, lf, bf)
            rak = residual_norm(aw, ae, as_, an, ap, b, p)
            rakpre = rak
            if rak > akmax and kint < NITMAX:
                continue
            break
