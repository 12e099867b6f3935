"""Fast Reynolds solver: Newton's method on the same discrete equations, sparse direct solve.

The discrete system is exactly the legacy one (docs/numerics.md §6.2-§6.4): R(P) = A(P)·P − b with the
coefficients evaluated at the current P (the lagged-coefficient fixed point of the
legacy Picard loop is the root of R).  Newton's Jacobian, with P_f the mean of the two
nodal pressures across a face and a_P = Σa_nb + ΔF (+ squeeze):

    ∂R_P/∂P_nb = −a_nb + ½·a_nb'·(P_P − P_nb),
    ∂R_P/∂P_P  = Σ_nb [a_nb + ½·a_nb'·(P_P − P_nb)] + ΔF (+ c·H_new),

where a_nb' = d a_nb/dP_f (derivative of the flow factor, analytic except the full FK
series, times that of the scheme function D·A(|F|/D); both piecewise smooth).  Face
quantities are computed once per face.
Each step solves J·δ = −R with SuperLU (``scipy.sparse.linalg.splu``), whose factors are
reused as long as they contract (chord steps, :class:`NewtonSolver`); a backtracking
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

from ..flow_factors import flow_qn_batch, flow_qn_deriv_batch
from .discretisation import (Coefficients, coefficients, face_flow_arguments, face_geometry,
                             face_range, node_balance)

MAX_NEWTON = 60
MAX_BACKTRACK = 8
POSITIVITY_FRACTION = 0.2
#: keep the factors after a fresh Newton step that reduced the residual by this ratio
FRESH_RATIO = 0.1
#: keep them after a chord step that reduced the residual by this ratio
CHORD_RATIO = 1.0 / 3.0
#: positivity-limited Newton steps: try the step with only the offending nodes clipped
PROJECTED_STEP = True
#: Anderson acceleration of the chord steps: number of previous steps mixed (0 = off)
ANDERSON_DEPTH = 4


@dataclass
class NewtonStats:
    """Outcome of a Newton solve of the Reynolds equation (this FV solver and the FE one).

    ``residual`` in the solver's own norm (FV: the legacy residual; FE: max |R|);
    ``picard_steps`` the FV solver's Picard steps, ``linear_solves`` the FE solver's
    Jacobian solves, ``pinned`` the FE nodes held at its pressure floor."""
    iterations: int
    residual: float
    converged: bool
    picard_steps: int = 0
    linear_solves: int = 0
    pinned: int = 0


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
def _scheme_g(d, f, idisc, exp_limit):
    """G(D) = D·A(|F|/D) and dG/dD for the scheme ``idisc``."""
    af = abs(f)
    pe = af / d
    if idisc == 1:
        u = 1.0 - 0.1 * pe
        if u <= 0.0 or d * u ** 5 <= 0.0:
            return 0.0, 0.0
        u4 = u * u * u * u
        return d * u4 * u, u4 * u + 0.5 * u4 * pe
    elif idisc == 2:
        return d * (1.0 - 0.5 * pe), 1.0
    elif idisc == 3:
        return d, 1.0
    elif idisc == 4:
        g = d * (1.0 - 0.5 * pe)
        if g <= 0.0:
            return 0.0, 0.0
        return g, 1.0
    else:
        if pe == 0.0:
            if exp_limit:
                return d, 1.0
            return d * pe / (np.exp(pe) - 1.0), 1.0
        em = np.expm1(pe)
        return d * pe / (np.exp(pe) - 1.0), pe * pe * np.exp(pe) / (em * em)


@njit(cache=True, error_model="numpy")
def _faces(p, hlo, hhi, phi, lam, coord, along, idisc, exp_limit, flow, want_jac, buf, dbuf,
           g_out, dg_out, fp_out, fm_out, f_out):
    """Face quantities once per face (x faces if ``along == 0``, else y faces).

    G = φG⁻ + (1 − φ)G⁺, dG/dP_f, max(F, 0) and max(−F, 0) means, mean flux F̄; the
    face between nodes (i−1, j) and (i, j) is stored at (i, j) (x) / (i, j−1), (i, j) (y).
    The flow factors and their derivatives are evaluated in one batch (``buf``, ``dbuf``
    ≥ 2·nx·ny, :func:`flow_qn_deriv_batch`); without ``want_jac`` the derivatives are
    not evaluated (``dg_out`` is left untouched).
    """
    nx, ny = p.shape
    i0, i1, j0, j1 = face_range(nx, ny, along)
    m = face_flow_arguments(p, hlo, hhi, phi, along, buf)
    if want_jac:
        flow_qn_deriv_batch(buf, dbuf, m, *flow)
    else:
        flow_qn_batch(buf, m, *flow)
    m = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            ls, delta, w, h = face_geometry(lam, coord, phi, hlo, along, i, j)
            g1, dg = _scheme_g(buf[m] * h * h / delta, h * ls / 2.0, idisc, exp_limit)
            f1 = h * ls / 2.0
            dg1 = 0.0
            if want_jac:
                dg1 = dg * dbuf[m] * h * h * h / delta
            m += 1
            g2 = 0.0
            dg2 = 0.0
            f2 = 0.0
            if w != 1.0:
                h = hhi[i, j]
                g2, dg = _scheme_g(buf[m] * h * h / delta, h * ls / 2.0, idisc, exp_limit)
                f2 = h * ls / 2.0
                if want_jac:
                    dg2 = dg * dbuf[m] * h * h * h / delta
                m += 1
            g_out[i, j] = w * g1 + (1.0 - w) * g2
            if want_jac:
                dg_out[i, j] = w * dg1 + (1.0 - w) * dg2
            fp_out[i, j] = w * max(f1, 0.0) + (1.0 - w) * max(f2, 0.0)
            fm_out[i, j] = w * max(-f1, 0.0) + (1.0 - w) * max(-f2, 0.0)
            f_out[i, j] = w * f1 + (1.0 - w) * f2


@njit(cache=True, error_model="numpy")
def assemble(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
             transient, sq, h_new, h_old, p_old, slots, data, res, want_jac, work):
    """Residual R (and Jacobian values into ``data`` if ``want_jac``); returns legacy norm.

    ``work`` (:func:`newton_work`) holds the flow buffers, 10 (nx, ny) arrays for the
    face quantities and the a_P·P of the nodes.
    """
    nx = x.size
    ny = y.size
    mx = nx - 2
    buf, dbuf, gx, dgx, fpx, fmx, fx, gy, dgy, fpy, fmy, fy, apu = work
    _faces(p, hyd, hyu, eta, bx, x, 0, idisc, exp_limit, flow, want_jac, buf, dbuf,
           gx, dgx, fpx, fmx, fx)
    _faces(p, hxl, hxr, zta, by, y, 1, idisc, exp_limit, flow, want_jac, buf, dbuf,
           gy, dgy, fpy, fmy, fy)
    # nodes row by row of the (nx, ny) arrays (contiguous); the norm's sums afterwards in
    # the legacy order (j outer, i inner = ascending row of ``res``)
    for i in range(1, nx - 1):
        xmxp = (x[i + 1] - x[i - 1]) / 2.0
        for j in range(1, ny - 1):
            ymyp = (y[j + 1] - y[j - 1]) / 2.0
            cw = ymyp * (gx[i, j] + fpx[i, j])
            ce = ymyp * (gx[i + 1, j] + fmx[i + 1, j])
            cs = xmxp * (gy[i, j] + fpy[i, j])
            cn = xmxp * (gy[i, j + 1] + fmy[i, j + 1])
            ap, bb = node_balance(cw, ce, cs, cn, fx[i, j], fx[i + 1, j], fy[i, j],
                                  fy[i, j + 1], xmxp, ymyp, transient, sq, h_new[i, j],
                                  h_old[i, j], p_old[i, j])
            pc = p[i, j]
            r = (ap * pc - cw * p[i - 1, j] - ce * p[i + 1, j] - cs * p[i, j - 1]
                 - cn * p[i, j + 1] - bb)
            row = (i - 1) + (j - 1) * mx
            res[row] = r
            apu[row] = ap * pc
            if want_jac:
                tw = 0.5 * ymyp * dgx[i, j] * (pc - p[i - 1, j])
                te = 0.5 * ymyp * dgx[i + 1, j] * (pc - p[i + 1, j])
                ts = 0.5 * xmxp * dgy[i, j] * (pc - p[i, j - 1])
                tn = 0.5 * xmxp * dgy[i, j + 1] * (pc - p[i, j + 1])
                if slots[row, 0] >= 0:
                    data[slots[row, 0]] = -cw + tw
                if slots[row, 1] >= 0:
                    data[slots[row, 1]] = -ce + te
                if slots[row, 2] >= 0:
                    data[slots[row, 2]] = -cs + ts
                if slots[row, 3] >= 0:
                    data[slots[row, 3]] = -cn + tn
                data[slots[row, 4]] = ap + tw + te + ts + tn
    akd = 0.0
    akn = 0.0
    for row in range(res.size):
        akd += abs(res[row])
        akn += abs(apu[row])
    return akd / akn


@njit(cache=True, error_model="numpy")
def assemble_picard(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                    transient, sq, h_new, h_old, p_old, slots, data, rhs,
                    aw, ae, as_, an, ap, b, cwork):
    """Lagged-coefficient matrix A(P) and right-hand side (b plus boundary terms).

    ``aw .. b``, ``cwork``: coefficient and face work arrays (:class:`Coefficients`).
    """
    coefficients(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                 transient, sq, h_new, h_old, p_old, aw, ae, as_, an, ap, b, cwork)
    mx, my = ap.shape
    for l in range(my):
        for k in range(mx):
            i = k + 1
            j = l + 1
            row = k + l * mx
            bb = b[k, l]
            if k == 0:
                bb += aw[k, l] * p[i - 1, j]
            else:
                data[slots[row, 0]] = -aw[k, l]
            if k == mx - 1:
                bb += ae[k, l] * p[i + 1, j]
            else:
                data[slots[row, 1]] = -ae[k, l]
            if l == 0:
                bb += as_[k, l] * p[i, j - 1]
            else:
                data[slots[row, 2]] = -as_[k, l]
            if l == my - 1:
                bb += an[k, l] * p[i, j + 1]
            else:
                data[slots[row, 3]] = -an[k, l]
            data[slots[row, 4]] = ap[k, l]
            rhs[row] = bb


@njit(cache=True)
def _gram(df, f, m):
    """Normal equations of min ‖f − ΔF·γ‖₂ over the ``m`` rows of ``df`` (serial dots:
    threaded BLAS dots are pathological on the shared machine)."""
    g = np.empty((m, m))
    r = np.empty(m)
    n = f.size
    for a in range(m):
        for b in range(a, m):
            acc = 0.0
            for k in range(n):
                acc += df[a, k] * df[b, k]
            g[a, b] = acc
            g[b, a] = acc
        acc = 0.0
        for k in range(n):
            acc += df[a, k] * f[k]
        r[a] = acc
    return g, r


@njit(cache=True)
def _anderson_step(f, dp, df, gamma, m, out):
    """Anderson (type II) step f − Σ γ_a (ΔP_a + ΔF_a) into ``out``."""
    n = f.size
    for k in range(n):
        v = f[k]
        for a in range(m):
            v -= gamma[a] * (dp[a, k] + df[a, k])
        out[k] = v


@njit(cache=True, error_model="numpy")
def _positivity(p, step, frac):
    """Positivity test of the step ``step`` (interior order k + l·mx) from ``p``: whether
    some P_P + δ_P < frac·P_P, and the smallest (frac − 1)·P_P / δ_P over those nodes
    (NaN if one is NaN, as ``np.min``)."""
    mx = p.shape[0] - 2
    my = p.shape[1] - 2
    found = False
    low = np.inf
    nan = False
    for l in range(my):
        for k in range(mx):
            pv = p[k + 1, l + 1]
            dv = step[k + l * mx]
            if pv + dv < frac * pv:
                found = True
                c = ((frac - 1.0) * pv) / dv
                if c != c:
                    nan = True
                elif c < low:
                    low = c
    return found, (np.nan if nan else low)


@njit(cache=True, error_model="numpy")
def _fill_trial(trial, p, step, lam, frac, projected):
    """Interior of ``trial`` = P + λ·δ, or with ``projected`` max(P + δ, frac·P)
    (``np.maximum``: NaN if either is NaN)."""
    mx = p.shape[0] - 2
    my = p.shape[1] - 2
    for k in range(mx):
        for l in range(my):
            pv = p[k + 1, l + 1]
            dv = step[k + l * mx]
            if projected:
                a = pv + dv
                b = frac * pv
                if a != a:
                    v = a
                elif b != b:
                    v = b
                else:
                    v = a if a >= b else b
            else:
                v = pv + lam * dv
            trial[k + 1, l + 1] = v


def newton_work(nx: int, ny: int) -> tuple:
    """Work arrays of :func:`assemble`: two flow buffers (2·nx·ny), 10 face arrays and
    the a_P·P of the interior nodes ((nx − 2)·(ny − 2))."""
    return ((np.empty(2 * nx * ny), np.empty(2 * nx * ny))
            + tuple(np.zeros((nx, ny)) for _ in range(10)) + (np.zeros((nx - 2) * (ny - 2)),))


class NewtonSolver:
    """Reusable Newton solver for one grid size (keeps the sparsity pattern and work arrays).

    Modified (chord) Newton: the LU factors of a Jacobian (SuperLU, minimum-degree ordering
    of AᵀA+A) are kept across iterations, calls, coupling passes and time steps, and
    refreshed only when the contraction stalls: after a fresh factorisation the factors
    are kept if the step reduced the residual ≥ 10×; a chord step with them must reduce it
    ≥ 3× (``CHORD_RATIO``), else the next iteration refactorises.  A chord step needs only
    the residual at the trial point (no Jacobian values); the Jacobian is assembled at the
    current iterate when a factorisation is due.  A new call starts with the factors of
    the previous call (warm start from a nearby attitude or time level).

    Within a call the chord iterates are Anderson-mixed (depth ``ANDERSON_DEPTH``: the
    step minimises the linearised preconditioned residual over the last few steps; an
    accelerated step that would break positivity or raise the residual falls back to the
    plain chord step).  A Newton step that would take some P below 20 % of its value first
    tries clipping only those nodes (``PROJECTED_STEP``) before the whole step is
    shortened.  None of this changes the discrete equations or the stopping test
    (legacy residual norm < ``tol``), only the path to the root.
    """

    def __init__(self, nx: int, ny: int):
        self.nx, self.ny = nx, ny
        self.mx, self.my = nx - 2, ny - 2
        self.indices, self.indptr, self.slots = _pattern(self.mx, self.my)
        self.data = np.zeros(self.indices.size)
        self.data_picard = np.zeros(self.indices.size)
        self.res = np.zeros(self.mx * self.my)
        self.res_new = np.zeros(self.mx * self.my)
        self.work = newton_work(nx, ny)
        self.coeffs = Coefficients(nx, ny)
        #: LU factors of the last Jacobian, reused (chord step) by the next call
        self.lu = None
        #: number of factorisations so far (benchmark statistics)
        self.factorisations = 0

    def _matrix(self, data=None):
        n = self.mx * self.my
        return sp.csc_matrix((self.data if data is None else data, self.indices, self.indptr),
                             shape=(n, n))

    def _factor(self, data):
        self.factorisations += 1
        return splu(self._matrix(data), permc_spec="MMD_AT_PLUS_A")

    def _picard(self, args, target):
        """Exact solve of the lagged linear system A(P)·P' = b into ``target`` interior
        (values ≤ 0 set to 0.05, as the legacy clip)."""
        mx, my = self.mx, self.my
        rhs = np.empty(mx * my)
        c = self.coeffs
        assemble_picard(*args, self.data_picard, rhs, *c.arrays(), c.face_work())
        sol = self._factor(self.data_picard).solve(rhs)
        s2 = sol.reshape(my, mx).T
        target[1:-1, 1:-1] = np.where(s2 > 0.0, s2, 0.05)

    def solve(self, x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
              transient, sq, h_new, h_old, p_old, tol, max_iter=MAX_NEWTON):
        """Newton iteration on ``p`` (in place; boundary values are kept). Returns stats."""
        args = (x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow,
                transient, sq, h_new, h_old, p_old, self.slots)
        mx, my = self.mx, self.my
        trial = p.copy()
        targs = (x, y, trial) + args[3:]
        work = self.work
        lu = self.lu
        # warm start: try the factors of the previous call first (a chord step); a step
        # that does not reduce the residual refactorises
        chord = lu is not None
        have_jac = not chord
        ak = assemble(*args, self.data, self.res, have_jac, work)
        picard = 0
        it = 0
        # from the ambient start (P = 1) Newton's first step overshoots; a Picard step
        # (exact solve with the lagged coefficients) gives a good first iterate
        force_picard = bool(np.all(p[1:-1, 1:-1] == 1.0))
        n = mx * my
        hist_p = np.empty((ANDERSON_DEPTH, n))
        hist_f = np.empty((ANDERSON_DEPTH, n))
        n_hist = 0
        f_prev = pv_prev = None
        while it < max_iter:
            if (ak < tol and it > 0) or not np.isfinite(ak):
                break
            it += 1
            if force_picard:
                force_picard = False
                picard += 1
                self._picard(args, p)
                ak = assemble(*args, self.data, self.res, True, work)
                have_jac = True
                continue
            fresh = not chord
            if fresh:
                if not have_jac:
                    ak = assemble(*args, self.data, self.res, True, work)
                    have_jac = True
                lu = self.lu = None      # the stale factors go before the new ones are made
                lu = self._factor(self.data)
            delta = -lu.solve(self.res)
            interior = p[1:-1, 1:-1]
            step = delta
            if fresh:
                n_hist = 0
                f_prev = None
            elif ANDERSON_DEPTH > 0:
                # Anderson mixing of the chord iterates of this call (same factors)
                pv = interior.T.ravel()
                if f_prev is not None:
                    slot = n_hist % ANDERSON_DEPTH
                    hist_p[slot] = pv - pv_prev
                    hist_f[slot] = delta - f_prev
                    n_hist += 1
                pv_prev, f_prev = pv, delta
                m = min(n_hist, ANDERSON_DEPTH)
                if m > 0:
                    g, r = _gram(hist_f, delta, m)
                    g[np.diag_indices(m)] *= 1.0 + 1.0e-10
                    try:
                        gamma = np.linalg.solve(g, r)
                    except np.linalg.LinAlgError:
                        gamma = None
                    if gamma is not None and np.all(np.isfinite(gamma)):
                        step = np.empty_like(delta)
                        _anderson_step(delta, hist_p, hist_f, gamma, m, step)
            accepted = False
            lam = 1.0
            while True:
                # positivity: keep every P above a fraction of its current value
                lam = 1.0
                found, low = _positivity(p, step, POSITIVITY_FRACTION)
                if found:
                    lam = min(1.0, float(low))
                if lam < 1.0 and step is delta and PROJECTED_STEP:
                    # a few nodes would lose more than 80 %: clip those nodes only
                    # (projected step) instead of shortening the whole step
                    _fill_trial(trial, p, step, 1.0, POSITIVITY_FRACTION, True)
                    ak_new = assemble(*targs, self.data_picard, self.res_new, False, work)
                    if ak_new < ak or ak_new < tol:
                        accepted = True
                        lam = 1.0 if ak_new < 0.5 * ak else lam
                        break
                if step is delta or lam == 1.0:
                    for _ in range(MAX_BACKTRACK):
                        _fill_trial(trial, p, step, lam, POSITIVITY_FRACTION, False)
                        ak_new = assemble(*targs, self.data_picard, self.res_new, False, work)
                        if ak_new < ak or ak_new < tol:
                            accepted = True
                            break
                        if chord:
                            break
                        lam *= 0.5
                if accepted or step is delta:
                    break
                step = delta           # the accelerated step failed: plain chord step
            if not accepted and chord:
                chord = False          # stale factors: refactorise and retry this iteration
                it -= 1
                continue
            if not accepted:
                # Picard step: exact solve of the lagged linear system
                picard += 1
                self._picard(args, trial)
                ak_new = assemble(*targs, self.data_picard, self.res_new, False, work)
            self.lu = lu
            ratio = ak_new / ak if ak > 0 else 0.0
            chord = accepted and lam == 1.0 and ((fresh and ratio < FRESH_RATIO)
                                                 or (not fresh and ratio < CHORD_RATIO))
            p[1:-1, 1:-1] = trial[1:-1, 1:-1]
            self.res, self.res_new = self.res_new, self.res
            have_jac = False
            ak = ak_new
        return NewtonStats(it, ak, bool(ak < tol), picard_steps=picard)
