"""Fast Reynolds solver: Newton's method on the same discrete equations, sparse direct solve.

The discrete system is exactly the legacy one (§6.2-§6.4): R(P) = A(P)·P − b with the
coefficients evaluated at the current P (the lagged-coefficient fixed point of the
legacy Picard loop is the root of R).  Newton's Jacobian, with P_f the mean of the two
nodal pressures across a face and a_P = Σa_nb + ΔF (+ squeeze):

    ∂R_P/∂P_nb = −a_nb + ½·a_nb'·(P_P − P_nb),
    ∂R_P/∂P_P  = Σ_nb [a_nb + ½·a_nb'·(P_P − P_nb)] + ΔF (+ c·H_new),

where a_nb' = d a_nb/dP_f is taken by a central difference in P_f (it contains the
derivative of the flow factor and of the scheme function; both are piecewise smooth).
Each step solves J·δ = −R with SuperLU (``scipy.sparse.linalg.splu``); a backtracking
line search keeps P positive and the legacy residual norm decreasing.  Convergence is
measured with the legacy norm (Σ|R| / Σ|a_P P|) against ``tol``.

If a Newton step cannot reduce the residual, a Picard step (exact solve of the linear
system with the lagged coefficients) is taken instead, so the iteration falls back to
the legacy fixed-point iteration with exact inner solves.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit
from scipy.sparse.linalg import splu

from .discretisation import face_coef, node_faces

#: relative step of the central difference for a_nb'
FD_REL = 1.0e-6
MAX_NEWTON = 60
MAX_BACKTRACK = 8
POSITIVITY_FRACTION = 0.2


@dataclass
class NewtonStats:
    iterations: int
    residual: float
    picard_steps: int


def _pattern(mx: int, my: int):
    """CSC pattern of the 5-point Jacobian and, per row, the data slot of W, E, S, N, P."""
    n = mx * my
    idx = np.arange(n).reshape(my, mx).T  # idx[k, l] = k + l*mx
    rows = []
    cols = []
    slots = np.full((n, 5), -1, dtype=np.int64)
    entries = []
    k, l = np.meshgrid(np.arange(mx), np.arange(my), indexing="ij")
    k = k.ravel()
    l = l.ravel()
    r = idx[k, l]
    for s, (dk, dl) in enumerate(((-1, 0), (1, 0), (0, -1), (0, 1), (0, 0))):
        kk = k + dk
        ll = l + dl
        ok = (kk >= 0) & (kk < mx) & (ll >= 0) & (ll < my)
        rows.append(r[ok])
        cols.append(idx[kk[ok], ll[ok]])
        entries.append((s, r[ok]))
    rows = np.concatenate(rows)
    cols = np.concatenate(cols)
    tag = np.arange(rows.size) + 1.0
    m = sp.coo_matrix((tag, (rows, cols)), shape=(n, n)).tocsc()
    where = np.empty(rows.size, dtype=np.int64)
    where[(m.data - 1).astype(np.int64)] = np.arange(m.data.size)
    start = 0
    for s, rr in entries:
        slots[rr, s] = where[start:start + rr.size]
        start += rr.size
    return m.indices.astype(np.int32), m.indptr.astype(np.int32), slots


@njit(cache=True, error_model="numpy")
def _face_derivative(pf, hmin, hmax, phi, ls, delta, low, idisc, exp_limit, flow):
    h = FD_REL * max(abs(pf), 1e-3)
    cp, _ = face_coef(pf + h, hmin, hmax, phi, ls, delta, low, idisc, exp_limit, flow)
    cm, _ = face_coef(pf - h, hmin, hmax, phi, ls, delta, low, idisc, exp_limit, flow)
    return (cp - cm) / (2.0 * h)


@njit(cache=True, error_model="numpy")
def assemble(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
             transient, sq, h_new, h_old, p_old, slots, data, res, want_jac):
    """Residual R (and Jacobian values into ``data`` if ``want_jac``); returns legacy norm."""
    nx = x.size
    ny = y.size
    mx = nx - 2
    akd = 0.0
    akn = 0.0
    for j in range(1, ny - 1):
        ymyp = (y[j + 1] - y[j - 1]) / 2.0
        for i in range(1, nx - 1):
            xmxp = (x[i + 1] - x[i - 1]) / 2.0
            cw, ce, cs, cn, dflux, area = node_faces(i, j, x, y, p, hyd, hyu, eta, hxl, hxr,
                                                     zta, bx, by, idisc, exp_limit, flow)
            pc = p[i, j]
            ap = cw + ce + cs + cn + dflux
            bb = 0.0
            if transient:
                amult = area * sq
                bb = amult * h_old[i, j] * p_old[i, j]
                ap = ap + amult * h_new[i, j]
            r = (ap * pc - cw * p[i - 1, j] - ce * p[i + 1, j] - cs * p[i, j - 1]
                 - cn * p[i, j + 1] - bb)
            row = (i - 1) + (j - 1) * mx
            res[row] = r
            akd += abs(r)
            akn += abs(ap * pc)
            if want_jac:
                dw = ymyp * _face_derivative((p[i - 1, j] + pc) / 2.0, hyd[i, j], hyu[i, j],
                                             eta[i, j], bx[i - 1, j] + bx[i, j],
                                             x[i] - x[i - 1], True, idisc, exp_limit, flow)
                de = ymyp * _face_derivative((p[i + 1, j] + pc) / 2.0, hyd[i + 1, j],
                                             hyu[i + 1, j], eta[i + 1, j],
                                             bx[i + 1, j] + bx[i, j], x[i + 1] - x[i],
                                             False, idisc, exp_limit, flow)
                ds = xmxp * _face_derivative((p[i, j - 1] + pc) / 2.0, hxl[i, j], hxr[i, j],
                                             zta[i, j], by[i, j - 1] + by[i, j],
                                             y[j] - y[j - 1], True, idisc, exp_limit, flow)
                dn = xmxp * _face_derivative((p[i, j + 1] + pc) / 2.0, hxl[i, j + 1],
                                             hxr[i, j + 1], zta[i, j + 1],
                                             by[i, j + 1] + by[i, j], y[j + 1] - y[j],
                                             False, idisc, exp_limit, flow)
                tw = 0.5 * dw * (pc - p[i - 1, j])
                te = 0.5 * de * (pc - p[i + 1, j])
                ts = 0.5 * ds * (pc - p[i, j - 1])
                tn = 0.5 * dn * (pc - p[i, j + 1])
                if slots[row, 0] >= 0:
                    data[slots[row, 0]] = -cw + tw
                if slots[row, 1] >= 0:
                    data[slots[row, 1]] = -ce + te
                if slots[row, 2] >= 0:
                    data[slots[row, 2]] = -cs + ts
                if slots[row, 3] >= 0:
                    data[slots[row, 3]] = -cn + tn
                data[slots[row, 4]] = ap + tw + te + ts + tn
    return akd / akn


@njit(cache=True, error_model="numpy")
def assemble_picard(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                    transient, sq, h_new, h_old, p_old, slots, data, rhs):
    """Lagged-coefficient matrix A(P) and right-hand side (b plus boundary terms)."""
    nx = x.size
    ny = y.size
    mx = nx - 2
    my = ny - 2
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            cw, ce, cs, cn, dflux, area = node_faces(i, j, x, y, p, hyd, hyu, eta, hxl, hxr,
                                                     zta, bx, by, idisc, exp_limit, flow)
            ap = cw + ce + cs + cn + dflux
            bb = 0.0
            if transient:
                amult = area * sq
                bb = amult * h_old[i, j] * p_old[i, j]
                ap = ap + amult * h_new[i, j]
            row = (i - 1) + (j - 1) * mx
            if i == 1:
                bb += cw * p[i - 1, j]
            else:
                data[slots[row, 0]] = -cw
            if i == mx:
                bb += ce * p[i + 1, j]
            else:
                data[slots[row, 1]] = -ce
            if j == 1:
                bb += cs * p[i, j - 1]
            else:
                data[slots[row, 2]] = -cs
            if j == my:
                bb += cn * p[i, j + 1]
            else:
                data[slots[row, 3]] = -cn
            data[slots[row, 4]] = ap
            rhs[row] = bb


class NewtonSolver:
    """Reusable Newton solver for one grid size (keeps the sparsity pattern)."""

    def __init__(self, nx: int, ny: int):
        self.nx, self.ny = nx, ny
        self.mx, self.my = nx - 2, ny - 2
        self.indices, self.indptr, self.slots = _pattern(self.mx, self.my)
        self.data = np.zeros(self.indices.size)
        self.res = np.zeros(self.mx * self.my)

    def _matrix(self):
        n = self.mx * self.my
        return sp.csc_matrix((self.data, self.indices, self.indptr), shape=(n, n))

    def solve(self, x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
              transient, sq, h_new, h_old, p_old, tol, max_iter=MAX_NEWTON):
        """Newton iteration on ``p`` (in place; boundary values are kept). Returns stats."""
        args = (x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                transient, sq, h_new, h_old, p_old, self.slots)
        mx, my = self.mx, self.my
        trial = p.copy()
        targs = (x, y, trial) + args[3:]
        ak = assemble(*args, self.data, self.res, True)
        picard = 0
        it = 0
        while it < max_iter:
            if ak < tol and it > 0:
                break
            if not np.isfinite(ak):
                break
            it += 1
            lu = splu(self._matrix(), permc_spec="MMD_AT_PLUS_A")
            delta = -lu.solve(self.res)
            d2 = delta.reshape(my, mx).T
            interior = p[1:-1, 1:-1]
            # positivity: keep every P above a fraction of its current value
            lam = 1.0
            neg = interior + d2 < POSITIVITY_FRACTION * interior
            if neg.any():
                lam = float(np.min(((POSITIVITY_FRACTION - 1.0) * interior[neg]) / d2[neg]))
                lam = min(1.0, lam)
            accepted = False
            res_new = np.empty_like(self.res)
            data_new = np.empty_like(self.data)
            for _ in range(MAX_BACKTRACK):
                trial[1:-1, 1:-1] = interior + lam * d2
                ak_new = assemble(*targs, data_new, res_new, True)
                if ak_new < ak or ak_new < tol:
                    accepted = True
                    break
                lam *= 0.5
            if not accepted:
                # Picard step: exact solve of the lagged linear system
                picard += 1
                rhs = np.empty(mx * my)
                assemble_picard(*args, self.data, rhs)
                sol = splu(self._matrix(), permc_spec="MMD_AT_PLUS_A").solve(rhs)
                trial[1:-1, 1:-1] = np.where(sol.reshape(my, mx).T > 0.0,
                                             sol.reshape(my, mx).T, 0.05)
                ak_new = assemble(*targs, data_new, res_new, True)
            p[1:-1, 1:-1] = trial[1:-1, 1:-1]
            self.data, data_new = data_new, self.data
            self.res, res_new = res_new, self.res
            ak = ak_new
        return NewtonStats(it, ak, picard)
