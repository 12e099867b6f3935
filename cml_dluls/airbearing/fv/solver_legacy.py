"""The legacy Reynolds iteration (``reynolds.f: reyneq``, ``acmdn``, ``acmup``; docs/numerics.md §6.5-§6.6).

Picard outer loop with lagged coefficients; inside, ADI line sweeps with block
corrections, switching to one additive-correction multigrid V-cycle (2x2 aggregation,
4 coarse levels) whenever a sweep reduces the residual by less than half.  Counts and
stopping rules are the legacy ones:

* outer loop: coefficients from the current P, residual R; return when the call has
  evaluated the coefficients more than once and (R < akmax or more than 100 times);
* inner loop: ADI sweep; ratio ≤ 0.5 → another sweep; otherwise V-cycle
  (2 sweeps per coarse level going down, 16/16/2 going up) + one fine sweep that clips
  P < 0 to 0.05 (switch ``reynolds_clip_post_multigrid``); stop the inner loop when
  R ≤ akmax or after 100 passes.

One ADI sweep = x-line Gauss-Seidel (rows ascending), x block correction (one
unknown per column), y-line Gauss-Seidel (columns ascending), y block correction.
The y half is the x half's kernels applied to transposed views of the arrays (no copy:
the same memory, visited in the legacy order; only the block-correction sums name their
terms in the physical W, E, S, N order), inlined so that the small coarse levels pay no
call overhead.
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


@njit(cache=True, error_model="numpy", inline="always")
def _line_pivots(lo, hi, ap, piv):
    """Thomas pivots β of every line along the first axis (``tridag``'s forward pass).

    Line ``l`` is ``ap[:, l]`` with the links ``lo`` (to node k − 1) and ``hi`` (to
    k + 1).  The x lines pass the arrays as they are, the y lines their transposed views
    (``as_.T``, ``an.T``, ...: no copy, the same operands in the same order).
    """
    mx, my = ap.shape
    for l in range(my):
        beta = ap[0, l]
        piv[0, l] = beta
        for k in range(1, mx):
            beta = ap[k, l] - (-lo[k, l]) * (-hi[k - 1, l]) / beta
            piv[k, l] = beta


@njit(cache=True, error_model="numpy", inline="always")
def _block_system(lo, hi, s, n, ap, a, bb, c):
    """Block-correction system of the lines along the first axis, pivots in ``bb``.

    One unknown per position k along the lines: the sums over the lines l ascending
    of the node coefficients (``lo``/``hi`` the links along the line, ``s``/``n`` across
    it, the latter left out at the first and last line).  Transposed views give the
    other direction (see :func:`_line_pivots`).
    """
    mx, my = ap.shape
    for k in range(mx):
        a[k] = 0.0
        bb[k] = 0.0
        c[k] = 0.0
    for l in range(my):
        for k in range(mx):
            a[k] = a[k] - lo[k, l]
            v = bb[k] + ap[k, l]
            if l != 0:
                v = v - s[k, l]
            if l != my - 1:
                v = v - n[k, l]
            bb[k] = v
            c[k] = c[k] - hi[k, l]
    a[0] = 0.0
    c[mx - 1] = 0.0
    for k in range(1, mx):
        bb[k] = bb[k] - a[k] * c[k - 1] / bb[k - 1]


@njit(cache=True, error_model="numpy")
def sweep_factors(aw, ae, as_, an, ap, lf, bf):
    """Coefficient-only parts of the ADI sweep, computed once per set of coefficients.

    The Thomas pivots β of every x line (``lf[0]``) and y line (``lf[1]``), and the
    block-correction systems: ``bf[0:3]`` = (a, β, c) of the x block correction (one
    unknown per column), ``bf[3:6]`` those of the y block correction (one per row).  They
    do not depend on the iterate, so the sweeps reuse them; each value is formed with
    the operations and operands of ``tridag`` (same bits).  The y direction is the x
    one on the transposed views.
    """
    _line_pivots(aw, ae, ap, lf[0])
    _line_pivots(as_.T, an.T, ap.T, lf[1].T)
    _block_system(aw, ae, as_, an, ap, bf[0], bf[1], bf[2])
    _block_system(as_.T, an.T, aw.T, ae.T, ap.T, bf[3], bf[4], bf[5])


@njit(cache=True, error_model="numpy", inline="always")
def _block_term(lo, hi, s, n, ap, b, u, sd, k, l, cross_first):
    """Add node (k, l)'s residual b + a_W u_W + a_E u_E + a_S u_S + a_N u_N − a_P u_P to
    the block-correction sum ``sd[k]`` of the lines along the first axis.  The terms are
    summed left to right in the legacy order W, E, S, N of the *physical* directions: for
    the x correction those are (``lo``, ``hi``, ``s``, ``n``), for the y correction, which
    passes the transposed views, (``s``, ``n``, ``lo``, ``hi``) (``cross_first``)."""
    i = k + 1
    j = l + 1
    r = sd[k] + b[k, l]
    tw = lo[k, l] * u[i - 1, j]
    te = hi[k, l] * u[i + 1, j]
    ts = s[k, l] * u[i, j - 1]
    tn = n[k, l] * u[i, j + 1]
    if cross_first:
        r = r + ts + tn + tw + te
    else:
        r = r + tw + te + ts + tn
    sd[k] = r - ap[k, l] * u[i, j]


@njit(cache=True, error_model="numpy", inline="always")
def _lines_and_block(lo, hi, s, n, ap, b, u, piv, fine, gamma, a, beta, c, sd, cross_first,
                     clip):
    """Gauss-Seidel over the lines along the first axis (lines ascending), then their block
    correction: one correction per position k.

    Each line is solved exactly (``tridag`` with the pivots ``piv`` of
    :func:`_line_pivots`) with its neighbour lines' current values moved to the
    right-hand side: b + s·u_south + n·u_north (``fine``; boundary links lo·u_0 and
    hi·u_end added), or s·u_south + n·u_north + b on the coarse levels: the legacy order
    of each sum.  The x lines pass the arrays as they are, the y lines the transposed
    views (``u.T`` is the same memory, so the iterate is updated in place and in the
    legacy order).

    The block correction's right-hand side at k is the sum over the lines l ascending of
    the node residuals (:func:`_block_term`) at the swept iterate; ``a``, ``beta``,
    ``c``: its system (:func:`_block_system`); the correction is added to every node of
    its position (``clip``: values < 0 set to 0.05).

    The right-hand side of each line is formed inside its forward substitution, and the
    block-correction sum of line l − 2 (whose neighbours are final by then) is
    accumulated there too, so that both run in the shadow of the substitution's chain of
    divisions; every value and every sum is the one of separate passes (the same bits).
    """
    mx, my = b.shape
    for k in range(mx):
        sd[k] = 0.0
    for l in range(my):
        j = l + 1
        if fine:
            t = b[0, l] + s[0, l] * u[1, j - 1] + n[0, l] * u[1, j + 1]
            t = t + lo[0, l] * u[0, j]
            if mx == 1:
                t = t + hi[0, l] * u[2, j]
        else:
            t = s[0, l] * u[1, j - 1] + n[0, l] * u[1, j + 1] + b[0, l]
        g = t / piv[0, l]
        gamma[0] = g
        if l >= 2:
            _block_term(lo, hi, s, n, ap, b, u, sd, 0, l - 2, cross_first)
        for k in range(1, mx):
            i = k + 1
            if fine:
                t = b[k, l] + s[k, l] * u[i, j - 1] + n[k, l] * u[i, j + 1]
                if k == mx - 1:
                    t = t + hi[mx - 1, l] * u[mx + 1, j]
            else:
                t = s[k, l] * u[i, j - 1] + n[k, l] * u[i, j + 1] + b[k, l]
            g = (t - (-lo[k, l]) * g) / piv[k, l]
            gamma[k] = g
            if l >= 2:
                _block_term(lo, hi, s, n, ap, b, u, sd, k, l - 2, cross_first)
        v = gamma[mx - 1]
        u[mx, j] = v
        for k in range(mx - 2, -1, -1):
            v = gamma[k] - (-hi[k, l]) * v / piv[k, l]
            u[k + 1, j] = v
    for l in range(max(my - 2, 0), my):
        for k in range(mx):
            _block_term(lo, hi, s, n, ap, b, u, sd, k, l, cross_first)
    _block_solve(a, beta, c, sd, gamma, mx)
    for k in range(mx):
        for l in range(my):
            v = u[k + 1, l + 1] + sd[k]
            if clip and v < 0.0:
                v = CLIP_VALUE
            u[k + 1, l + 1] = v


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
    side by side, each still over its own nodes in the legacy order: the same values
    (:func:`_lines_and_block`).
    """
    gamma = sw[5]
    sd = sw[9]
    # x lines (rows ascending), then the x block correction (one unknown per column)
    _lines_and_block(aw, ae, as_, an, ap, b, u, lf[0], fine, gamma, bf[0], bf[1], bf[2], sd,
                     False, False)
    # y lines (columns ascending) and the y block correction (one unknown per row): the
    # same on the transposed views
    _lines_and_block(as_.T, an.T, aw.T, ae.T, ap.T, b.T, u.T, lf[1].T, fine, gamma, bf[3],
                     bf[4], bf[5], sd, True, clip)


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
def _smooth(lev, n, sw):
    """``n`` coarse-level ADI sweeps on level ``lev`` (its correction ``lev[6]``)."""
    for _ in range(n):
        adi_sweep(lev[0], lev[1], lev[2], lev[3], lev[4], lev[5], lev[6], False, False, sw,
                  lev[7], lev[8])


@njit(cache=True, error_model="numpy")
def _coarsen(aw, ae, as_, an, ap, b, u, lev, sw):
    """Going down: restrict (``aw`` .. ``b``, ``u``) onto level ``lev``, start its
    correction at 0, factor its sweeps and smooth it ``SWEEPS_DOWN`` times."""
    restrict(aw, ae, as_, an, ap, b, u, lev[0], lev[1], lev[2], lev[3], lev[4], lev[5])
    lev[6][:, :] = 0.0
    sweep_factors(lev[0], lev[1], lev[2], lev[3], lev[4], lev[7], lev[8])
    _smooth(lev, SWEEPS_DOWN, sw)


@njit(cache=True, error_model="numpy")
def v_cycle(aw, ae, as_, an, ap, b, p, levels, sw, lf, bf, clip):
    """One additive-correction V-cycle followed by the fine sweep (with ``clip``: the
    legacy's P < 0 -> 0.05 clip after its final y block correction).

    ``levels`` is a tuple of per-level work arrays (aw, ae, as, an, ap, b, du, pivots,
    block systems) for the 4 coarse levels, preallocated by :func:`make_levels`; ``lf``,
    ``bf`` the :func:`sweep_factors` of the fine coefficients.  Down: level 1 from level
    0, then each level from the one above (2 sweeps each); up: 16 sweeps on level 3, 16
    on level 2, 2 on level 1, each after adding the correction of the level below.
    """
    l1, l2, l3, l4 = levels
    _coarsen(aw, ae, as_, an, ap, b, p, l1, sw)
    _coarsen(l1[0], l1[1], l1[2], l1[3], l1[4], l1[5], l1[6], l2, sw)
    _coarsen(l2[0], l2[1], l2[2], l2[3], l2[4], l2[5], l2[6], l3, sw)
    _coarsen(l3[0], l3[1], l3[2], l3[3], l3[4], l3[5], l3[6], l4, sw)
    prolong_add(l4[6], l3[6])
    _smooth(l3, SWEEPS_UP[0], sw)
    prolong_add(l3[6], l2[6])
    _smooth(l2, SWEEPS_UP[1], sw)
    prolong_add(l2[6], l1[6])
    _smooth(l1, SWEEPS_UP[2], sw)
    prolong_add(levels[0][6], p)
    adi_sweep(aw, ae, as_, an, ap, b, p, clip, True, sw, lf, bf)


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
                  transient, sq, h_new, h_old, p_old, akmax, clip, levels,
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
            v_cycle(aw, ae, as_, an, ap, b, p, levels, sw, lf, bf, clip)
            rak = residual_norm(aw, ae, as_, an, ap, b, p)
            rakpre = rak
            if rak > akmax and kint < NITMAX:
                continue
            break
