"""CML Air's steady finite-volume Reynolds equation, solved by Newton's method.

docs/numerics.md §18.1 items 3-7, 13-15 and §18.2.1 steps 4-8.  The
discrete equations are those of ``reynolds.f90: GetReynoldsVariables`` (steady,
finest level); the solver is not CML Air's FAS multigrid (§18.1 item 14: any
well-converged solver is acceptable) but Newton on the same residual with a sparse
direct solve.

Per face between nodes a (west/south) and b (east/north), P_f = (P_a + P_b)/2 and
s = plane height at the face = mean of the two nodal plane heights:

* one conductance D = f2p P_f [c Q(P_f h+) h+^3 + (1 - c) Q(P_f h-) h-^3] Delta/delta,
  h+ = max recess + s, h- = max(2e-10, min recess + s), c = fraction at max recess;
* convective flux F = (U_a + U_b)/4 (mean recess + s) Delta;
* one Peclet number F/D per face and CML Air's scheme code (0 upwind, 1 hybrid,
  3 central, anything else power law).

With g = D A(|F|/D) the flux leaving a across the face is
Phi = max(F, 0) P_a - max(-F, 0) P_b + g (P_a - P_b) and the residual of a node is
the sum of its outgoing fluxes, R = 0 being CML Air's ``ap P = sum a_nb P_nb + su``
(``ap`` with max(dF, 0), ``su`` = max(-dF, 0) P; the same fixed point, §18.1 item 7).  P = 1
on every edge.

:func:`assemble` returns R, the Jacobian dR/dP (values in the CSC slots of the 5-point
pattern) and dR/d(hmin, hx0, hy), from which the attitude derivatives of the
converged pressure follow by three linear solves with the converged Jacobian.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit, prange
from scipy.sparse.linalg import LinearOperator, gmres, splu

from ...errors import NumericalError
from .air import flow_q_deriv

__all__ = ["H_MIN_CLAMP", "pattern", "assemble", "CMLReynolds", "ReynoldsSolution"]

#: lower clamp of the minimum face spacing (hm units), ``GetReynoldsVariables``
H_MIN_CLAMP = 2.0e-10
#: CML Air resets a non-positive pressure on the finest level to this value
P_RESET = 0.05


def pattern(mx: int, my: int):
    """CSC structure of the 5-point operator on mx x my interior nodes.

    Returns ``(indices, indptr, slots)``; ``slots[row, k]`` is the data position of
    row ``row``'s entry for its W, E, S, N neighbour (k = 0..3) or itself (4), -1 if
    the neighbour is a boundary node.  Rows are ``(i-1) + (j-1) mx``.
    """
    n = mx * my
    k, l = np.meshgrid(np.arange(mx), np.arange(my), indexing="ij")
    k = k.ravel()
    l = l.ravel()
    r = k + l * mx
    rows, cols, which = [], [], []
    for s, (dk, dl) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1), (0, 0))):
        kk, ll = k + dk, l + dl
        ok = (kk >= 0) & (kk < mx) & (ll >= 0) & (ll < my)
        rows.append(r[ok])
        cols.append(kk[ok] + ll[ok] * mx)
        which.append(np.full(ok.sum(), s))
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    which = np.concatenate(which)
    order = np.lexsort((rows, cols))       # CSC: by column, then row
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.add.at(indptr, cols + 1, 1)
    indptr = np.cumsum(indptr)
    slots = np.full((n, 5), -1, dtype=np.int64)
    slots[rows[order], which[order]] = np.arange(rows.size)
    return rows[order].astype(np.int32), indptr.astype(np.int32), slots


@njit(cache=True, error_model="numpy")
def _scheme(q, idisc):
    """CML Air's A(|Pe|) and dA/d|Pe| (``GetReynoldsVariables``)."""
    if idisc == 0:
        return 1.0, 0.0
    if idisc == 1:
        a = 1.0 - 0.5 * q
        if a > 0.0:
            return a, -0.5
        return 0.0, 0.0
    if idisc == 3:
        return 1.0 - 0.5 * q, -0.5
    u = 1.0 - 0.1 * q
    a = u ** 5
    if a > 0.0:
        return a, -0.5 * u ** 4
    return 0.0, 0.0


@njit(cache=True, error_model="numpy")
def _face(pa, pb, ha_plane, hb_plane, hmax, hmin, hmean, c, ua, ub, cross, delta,
          f2p, idisc, flow):
    """Flux Phi from a to b and dPhi/dPa, dPhi/dPb, dPhi/ds; also g and F."""
    iqpo, t1, t2, t3, t4, d0, beta, gamma, table = flow
    pf = (pa + pb) / 2.0
    s = (ha_plane + hb_plane) / 2.0
    hp = hmax + s
    q1, dq1 = flow_q_deriv(pf * hp, iqpo, t1, t2, t3, t4, d0, beta, gamma, table)
    hq = hmin + s
    clamped = hq < H_MIN_CLAMP
    if clamped:
        hq = H_MIN_CLAMP
    q2, dq2 = flow_q_deriv(pf * hq, iqpo, t1, t2, t3, t4, d0, beta, gamma, table)
    hp3 = hp * hp * hp
    hq3 = hq * hq * hq
    k = f2p * cross / delta
    w = c * q1 * hp3 + (1.0 - c) * q2 * hq3
    d = k * pf * w
    # dD/dPf and dD/ds
    d_pf = k * (w + pf * (c * dq1 * hp * hp3 + (1.0 - c) * dq2 * hq * hq3))
    ws = c * (dq1 * pf * hp3 + 3.0 * q1 * hp * hp)
    if not clamped:
        ws += (1.0 - c) * (dq2 * pf * hq3 + 3.0 * q2 * hq * hq)
    d_s = k * pf * ws
    ubar = (ua + ub) / 4.0
    f = ubar * (hmean + s) * cross
    f_s = ubar * cross
    af = abs(f)
    pe = af / d
    a, da = _scheme(pe, idisc)
    g = d * a
    g_d = a - pe * da
    g_f = da * (1.0 if f > 0.0 else -1.0)
    fp = f if f > 0.0 else 0.0
    fm = -f if f < 0.0 else 0.0
    dp = pa - pb
    phi = fp * pa - fm * pb + g * dp
    dphi_a = fp + g + dp * g_d * d_pf * 0.5
    dphi_b = -fm - g + dp * g_d * d_pf * 0.5
    pup = pa if f > 0.0 else pb
    dphi_s = f_s * pup + dp * (g_d * d_s + g_f * f_s)
    return phi, dphi_a, dphi_b, dphi_s, g, f


@njit(cache=True, parallel=True, error_model="numpy")
def _all_faces(x, y, p, hn, xmax, xmin, xmean, xc, ymax, ymin, ymean, yc, bx, by, f2p,
               idisc, flow, fx, fy):
    """Face fluxes and derivatives, in parallel: ``fx[k, i, j]`` for the x-face between
    (i-1, j) and (i, j), ``fy[k, i, j]`` for the y-face between (i, j-1) and (i, j);
    k = phi, dphi/dPa, dphi/dPb, dphi/ds, g, F."""
    nx = x.size
    ny = y.size
    for j in prange(1, ny - 1):
        cross = (y[j + 1] - y[j - 1]) / 2.0
        for i in range(1, nx):
            r = _face(p[i - 1, j], p[i, j], hn[i - 1, j], hn[i, j], xmax[i, j], xmin[i, j],
                      xmean[i, j], xc[i, j], bx[i - 1, j], bx[i, j], cross, x[i] - x[i - 1],
                      f2p, idisc, flow)
            for k in range(6):
                fx[k, i, j] = r[k]
    for i in prange(1, nx - 1):
        cross = (x[i + 1] - x[i - 1]) / 2.0
        for j in range(1, ny):
            r = _face(p[i, j - 1], p[i, j], hn[i, j - 1], hn[i, j], ymax[i, j], ymin[i, j],
                      ymean[i, j], yc[i, j], by[i, j - 1], by[i, j], cross, y[j] - y[j - 1],
                      f2p, idisc, flow)
            for k in range(6):
                fy[k, i, j] = r[k]


@njit(cache=True, error_model="numpy")
def _scatter(x, y, yl, p, fx, fy, slots, data, res, dres, want_jac):
    """Residuals (sum of outgoing face fluxes), Jacobian and dR/dtheta from the faces.

    Each face adds to the row ``ra`` of its west/south node and ``rb`` of its east/north
    node (-1 for a boundary node) through one inner function, which numba inlines at
    each call site (a separate njit helper taking the arrays costs ~10x here: reference
    counting of its array arguments on every call).

    Returns (ak, |R|_2): CML Air's mean nodal relative residual and the Euclidean norm.
    """
    nx = x.size
    ny = y.size
    mx = nx - 2
    res[:] = 0.0
    if want_jac:
        data[:] = 0.0
        dres[:, :] = 0.0
    ap = np.zeros(res.size)
    dfl = np.zeros(res.size)

    def add_face(fk, i, j, ra, rb, e_slot, w_slot, th1, yc_):
        # e_slot/w_slot: the other node's Jacobian slot in ra's / rb's row
        phi = fk[0, i, j]
        da = fk[1, i, j]
        db = fk[2, i, j]
        ds = fk[3, i, j]
        g = fk[4, i, j]
        f = fk[5, i, j]
        if ra >= 0:
            res[ra] += phi
            ap[ra] += g + (-f if f < 0.0 else 0.0)
            dfl[ra] += f
            if want_jac:
                data[slots[ra, 4]] += da
                if rb >= 0:
                    data[slots[ra, e_slot]] += db
                dres[0, ra] += ds
                dres[1, ra] += ds * th1
                dres[2, ra] += ds * yc_
        if rb >= 0:
            res[rb] -= phi
            ap[rb] += g + (f if f > 0.0 else 0.0)
            dfl[rb] -= f
            if want_jac:
                data[slots[rb, 4]] -= db
                if ra >= 0:
                    data[slots[rb, w_slot]] -= da
                dres[0, rb] -= ds
                dres[1, rb] -= ds * th1
                dres[2, rb] -= ds * yc_

    for j in range(1, ny - 1):
        yc_ = -(y[j] - yl / 2.0)
        for i in range(1, nx):
            ra = (i - 2) + (j - 1) * mx if i - 1 >= 1 else -1
            rb = (i - 1) + (j - 1) * mx if i <= nx - 2 else -1
            add_face(fx, i, j, ra, rb, 1, 0, (x[i - 1] + x[i]) / 2.0 - 1.0, yc_)
    for i in range(1, nx - 1):
        th1 = x[i] - 1.0
        for j in range(1, ny):
            ra = (i - 1) + (j - 2) * mx if j - 1 >= 1 else -1
            rb = (i - 1) + (j - 1) * mx if j <= ny - 2 else -1
            add_face(fy, i, j, ra, rb, 3, 2, th1, -((y[j - 1] + y[j]) / 2.0 - yl / 2.0))
    ak = 0.0
    rn = 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            r = (i - 1) + (j - 1) * mx
            a_p = ap[r] + (dfl[r] if dfl[r] > 0.0 else 0.0)
            ak += abs(res[r]) / (a_p * p[i, j])
            rn += res[r] * res[r]
    return ak / res.size, np.sqrt(rn)


def assemble(x, y, yl, p, hn, xmax, xmin, xmean, xc, ymax, ymin, ymean, yc, bx, by,
             f2p, idisc, flow, slots, data, res, dres, want_jac, work=None):
    """Residual ``res`` (interior rows), Jacobian values ``data`` and dR/dtheta ``dres``.

    ``hn`` the plane heights at the nodes, theta = (hmin, hx0, hy) with
    hn = hmin + hx0 (x - 1) - hy (y - yl/2).  Returns (ak, |R|_2), ak being CML Air's
    convergence measure: the mean over interior nodes of |r| / (a_P P).
    ``work``: two (6, nx, ny) arrays for the face quantities (allocated if None).
    """
    if work is None:
        work = (np.zeros((6, x.size, y.size)), np.zeros((6, x.size, y.size)))
    fx, fy = work
    _all_faces(x, y, p, hn, xmax, xmin, xmean, xc, ymax, ymin, ymean, yc, bx, by, f2p,
               idisc, flow, fx, fy)
    return _scatter(x, y, yl, p, fx, fy, slots, data, res, dres, want_jac)


@dataclass
class ReynoldsSolution:
    """Converged pressure ``p`` (P = p/p0, with the boundary), residual ``ak``, Newton
    iterations, and, when asked, ``dp`` (3, nx, ny) = dP/d(hmin, hx0, hy)."""

    p: np.ndarray
    ak: float
    iterations: int
    dp: np.ndarray | None = None


class CMLReynolds:
    """Steady Reynolds solver on one CML Air grid (faces, bearing numbers fixed).

    ``faces`` a :class:`~.faces.CMLFaces`; ``bx``, ``by`` CML Air's velocity arrays
    (``calc_bearing_number``); ``f2p`` = p0 hm^2 / (12 mu L^2); ``idisc`` CML Air's
    scheme code; ``flow`` a :class:`~.air.CMLFlow`.
    """

    def __init__(self, x, y, yl, faces, bx, by, f2p, idisc, flow):
        self.x = np.ascontiguousarray(x, dtype=float)
        self.y = np.ascontiguousarray(y, dtype=float)
        self.yl = float(yl)
        self.faces = faces
        self.bx = np.ascontiguousarray(bx, dtype=float)
        self.by = np.ascontiguousarray(by, dtype=float)
        self.f2p = float(f2p)
        self.idisc = int(idisc)
        self.flow = flow.params()
        nx, ny = self.x.size, self.y.size
        self.mx, self.my = nx - 2, ny - 2
        self.indices, self.indptr, self.slots = pattern(self.mx, self.my)
        n = self.mx * self.my
        self.data = np.zeros(self.indices.size)
        self.res = np.zeros(n)
        self.dres = np.zeros((3, n))
        self.factorizations = 0
        self.lu = None
        self.work = (np.zeros((6, nx, ny)), np.zeros((6, nx, ny)))

    def plane(self, hmin, hx0, hy):
        """hnew = hmin + hx0 (x - 1) - hy (y - yl/2) at the nodes (``gethx``)."""
        return (hmin + hx0 * (self.x[:, None] - 1.0)) - hy * (self.y[None, :] - self.yl / 2.0)

    def crash(self, hn) -> bool:
        """``checkCrash``: a face whose minimum spacing is below 2e-10 hm."""
        f = self.faces
        sx = (hn[1:, 1:-1] + hn[:-1, 1:-1]) * 0.5
        sy = (hn[1:-1, 1:] + hn[1:-1, :-1]) * 0.5
        return bool((f.xmin[1:, 1:-1] + sx < H_MIN_CLAMP).any()
                    or (f.ymin[1:-1, 1:] + sy < H_MIN_CLAMP).any())

    def _assemble(self, p, hn, want_jac=True):
        """Assemble at ``p``; returns (ak, |R|_2)."""
        f = self.faces
        return assemble(self.x, self.y, self.yl, p, hn, f.xmax, f.xmin, f.xmean, f.xc,
                        f.ymax, f.ymin, f.ymean, f.yc, self.bx, self.by, self.f2p,
                        self.idisc, self.flow, self.slots, self.data, self.res, self.dres,
                        want_jac, self.work)

    def _matrix(self):
        n = self.mx * self.my
        return sp.csc_matrix((self.data, self.indices, self.indptr), shape=(n, n))

    def factor(self):
        """SuperLU factors of the Jacobian last assembled."""
        self.factorizations += 1
        return splu(self._matrix(), permc_spec="MMD_AT_PLUS_A")

    def _krylov(self, rhs, lu, rtol):
        """Solve J d = rhs with the current J by GMRES preconditioned with the factors
        ``lu`` of an earlier Jacobian; None unless the true relative residual reaches
        ``rtol`` within 3 restarts of 20 iterations."""
        a = self._matrix()
        m = LinearOperator(a.shape, matvec=lu.solve, dtype=float)
        bn = float(np.sqrt(rhs @ rhs))
        if bn == 0.0:
            return np.zeros_like(rhs)
        d = lu.solve(rhs)
        for _ in range(3):
            r = rhs - a @ d
            if float(np.sqrt(r @ r)) <= rtol * bn:
                return d
            dd, _info = gmres(a, r, M=m, rtol=0.1 * rtol * bn / float(np.sqrt(r @ r)),
                              atol=0.0, restart=20, maxiter=1)
            d = d + dd
        r = rhs - a @ d
        return d if float(np.sqrt(r @ r)) <= rtol * bn else None

    def solve(self, attitude, p_guess=None, *, tol=1.0e-10, max_iter=50,
              sensitivities=False, lu=None, exact=True, krylov=False) -> ReynoldsSolution:
        """Steady P at ``attitude`` = (hmin, hx0, hy) (hm units / normalised slopes).

        Inexact Newton: each step solves J d = -R by GMRES preconditioned with the
        factors ``lu`` of an earlier Jacobian (of an earlier iterate or attitude on the
        same grid); the current Jacobian is factorised only when GMRES stalls or the
        step fails the line search.  A backtracking line search on |R|_2 keeps P
        positive.  Converged when CML Air's measure ak < ``tol``.  With
        ``sensitivities`` dP/dtheta = -J^-1 dR/dtheta with the converged Jacobian are
        returned too (relative accuracy 1e-10 if ``exact``, else 1e-5).
        Without ``krylov`` every step factorises the current Jacobian (faster when
        BLAS-heavy GMRES iterations cost more than a factorisation, as on a loaded
        2-core machine); ``lu`` is then only used for the sensitivities.
        """
        nx, ny, mx, my = self.x.size, self.y.size, self.mx, self.my
        hn = self.plane(*attitude)
        p = np.ones((nx, ny)) if p_guess is None else np.array(p_guess, dtype=float)
        p[0, :] = p[-1, :] = 1.0
        p[:, 0] = p[:, -1] = 1.0
        trial = p.copy()
        ak, rn = self._assemble(p, hn)
        it = 0
        fresh = False          # lu factors the Jacobian at the current p
        while True:
            if not np.isfinite(ak):
                raise NumericalError("steady Reynolds: non-finite residual")
            if ak < tol:
                break
            if it >= max_iter:
                if ak < 1e3 * tol:
                    break
                raise NumericalError(f"steady Reynolds: no convergence in {max_iter} Newton "
                                     f"iterations (residual {ak:.3e})")
            it += 1
            d = None
            if krylov and lu is not None and not fresh:
                d = self._krylov(-self.res, lu, 1.0e-4)
            if d is None:
                if not fresh:
                    lu = self.factor()
                    fresh = True
                d = lu.solve(-self.res)
            d2 = d.reshape(my, mx).T
            inner = p[1:-1, 1:-1]
            lam = 1.0
            neg = inner + d2 < 0.2 * inner
            if neg.any():
                lam = min(1.0, float(np.min(-0.8 * inner[neg] / d2[neg])))
            ok = False
            for _ in range(30):
                trial[1:-1, 1:-1] = inner + lam * d2
                _, rn_t = self._assemble(trial, hn, want_jac=False)
                if np.isfinite(rn_t) and rn_t < rn * (1.0 - 1e-4 * lam):
                    ok = True
                    break
                lam *= 0.5
            if not ok:
                self._assemble(p, hn)
                if fresh:
                    raise NumericalError("steady Reynolds: the Newton step does not reduce "
                                         f"the residual ({ak:.3e})")
                lu = self.factor()      # retry this iteration with exact factors
                fresh = True
                it -= 1
                continue
            p, trial = trial, p
            ak, rn = self._assemble(p, hn)
            fresh = False
        dp = None
        if sensitivities:
            dp = np.zeros((3, nx, ny))
            for k in range(3):
                rhs = -self.dres[k]
                v = None
                if lu is not None and not fresh:
                    v = self._krylov(rhs, lu, 1.0e-10 if exact else 1.0e-5)
                if v is None:
                    if not fresh:
                        lu = self.factor()
                        fresh = True
                    v = lu.solve(rhs)
                dp[k, 1:-1, 1:-1] = v.reshape(my, mx).T
        self.lu = lu
        return ReynoldsSolution(p, ak, it, dp)
