"""Compiled element kernel and sparse scatter of the SUPG FE Reynolds solver (:mod:`.reynolds`).

:func:`element_terms` computes, element by element, the residuals (M, 3) and Jacobians
(M, 3, 3) of the discretisation documented in :mod:`.reynolds` (Galerkin diffusion and
convection, optional squeeze term, optional SUPG term with its exact τ derivative), the
same formulas as ``FEReynolds._element_terms_numpy`` without the discontinuity-capturing
term; the results agree with it to round-off (the order of the sums differs).

:func:`scatter_map` precomputes, once per mesh, where each element entry (e, i, j) lands in
the data array of a compressed sparse matrix (the global CSR matrix, or the CSC matrix of
the free-free block of the Dirichlet problem, −1 for an entry in a Dirichlet row or
column); :func:`scatter` then sums the element Jacobians into that array, so the sparse
matrix is built from (data, indices, indptr) without sorting or slicing.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..flow_factors import flow_qn_deriv_batch


@njit(cache=True, error_model="numpy")
def xi_value(pe):
    """coth Pe − 1/Pe with the small/large-Pe branches of ``reynolds._xi``."""
    if pe < 1e-3:
        return pe / 3.0
    if pe > 30.0:
        return 1.0 - 1.0 / pe
    return 1.0 / np.tanh(pe) - 1.0 / pe


@njit(cache=True, error_model="numpy")
def xi_derivative(pe):
    """d(coth Pe − 1/Pe)/dPe with the small/large-Pe branches of ``reynolds._xi``."""
    if pe < 1e-3:
        return 1.0 / 3.0 - pe * pe / 15.0
    if pe > 30.0:
        return 1.0 / pe ** 2
    return 1.0 / pe ** 2 - 1.0 / np.sinh(pe) ** 2


@njit(cache=True, error_model="numpy")
def element_terms(P, tris, grad, gg, lam_q, lam_n, w, B, hq, hgrad, sq, old_q, supg, jac,
                  iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    """Element residuals ``Re`` (M, 3) and, if ``jac``, Jacobians ``Je`` (M, 3, 3)
    (else an empty (0, 3, 3) array).

    ``grad`` (M, 3, 2) the shape-function gradients, ``gg`` (M, 3, 3) their dot products,
    ``lam_q`` (M, 3, 2) the Gauss-point bearing numbers, ``lam_n`` (M, 3, 3) Λ_q·∇N_i,
    ``w`` (M,) the Gauss weights, ``B`` (3, 3) the Gauss barycentric coordinates, ``hq``
    (M, 3) and ``hgrad`` (M, 2) the clearance; ``sq`` > 0 adds sq·(PH − old_q) (``old_q``
    (M, 3), ignored otherwise); the last ten arguments are ``FlowModel.params()``."""
    m = tris.shape[0]
    Re = np.zeros((m, 3))
    Je = np.zeros((m if jac else 0, 3, 3))
    # P at the Gauss points and the flow factor of all of them in one batch
    pq = np.empty(3 * m)
    qn = np.empty(3 * m)
    dq = np.empty(3 * m)
    for e in range(m):
        p0 = P[tris[e, 0]]
        p1 = P[tris[e, 1]]
        p2 = P[tris[e, 2]]
        for q in range(3):
            v = p0 * B[q, 0] + p1 * B[q, 1] + p2 * B[q, 2]
            pq[3 * e + q] = v
            qn[3 * e + q] = v * hq[e, q]
    flow_qn_deriv_batch(qn, dq, 3 * m, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat)
    use_sq = sq > 0.0
    pn = np.empty(3)
    h = np.empty(3)
    ph = np.empty(3)
    kq = np.empty(3)
    dkq = np.empty(3)
    dg = np.empty(3)
    sres = np.zeros(3)
    bn = np.empty(3)
    lgh = np.empty(3)
    dkb = np.empty(3)
    drs = np.empty(3)
    for e in range(m):
        for j in range(3):
            pn[j] = P[tris[e, j]]
        gpx = pn[0] * grad[e, 0, 0] + pn[1] * grad[e, 1, 0] + pn[2] * grad[e, 2, 0]
        gpy = pn[0] * grad[e, 0, 1] + pn[1] * grad[e, 1, 1] + pn[2] * grad[e, 2, 1]
        ksum = 0.0
        for q in range(3):
            hh = hq[e, q]
            h[q] = hh
            ph[q] = pq[3 * e + q] * hh
            kq[q] = qn[3 * e + q] * hh * hh
            dkq[q] = dq[3 * e + q] * hh ** 3
            ksum += kq[q]
            if use_sq:
                sres[q] = sq * (ph[q] - old_q[e, q])
        for i in range(3):
            dg[i] = grad[e, i, 0] * gpx + grad[e, i, 1] * gpy
        we = w[e]
        for i in range(3):
            conv = ph[0] * lam_n[e, 0, i] + ph[1] * lam_n[e, 1, i] + ph[2] * lam_n[e, 2, i]
            r = we * (ksum * dg[i] - conv)
            if use_sq:
                r += we * (sres[0] * B[0, i] + sres[1] * B[1, i] + sres[2] * B[2, i])
            Re[e, i] = r
        if jac:
            for j in range(3):
                dkb[j] = dkq[0] * B[0, j] + dkq[1] * B[1, j] + dkq[2] * B[2, j]
            for i in range(3):
                for j in range(3):
                    adv = 0.0
                    for q in range(3):
                        adv += B[q, j] * h[q] * lam_n[e, q, i]
                    v = ksum * gg[e, i, j] + dkb[j] * dg[i] - adv
                    if use_sq:
                        s = 0.0
                        for q in range(3):
                            s += B[q, i] * h[q] * B[q, j]
                        v += sq * s
                    Je[e, i, j] = we * v
        if not supg:
            continue
        # streamline velocity b = mean of Λ_q H_q, SUPG τ of the coth upwinding
        bx = (lam_q[e, 0, 0] * h[0] + lam_q[e, 1, 0] * h[1] + lam_q[e, 2, 0] * h[2]) / 3.0
        by = (lam_q[e, 0, 1] * h[0] + lam_q[e, 1, 1] * h[1] + lam_q[e, 2, 1] * h[2]) / 3.0
        sabs = 0.0
        for i in range(3):
            bn[i] = bx * grad[e, i, 0] + by * grad[e, i, 1]
            sabs += abs(bn[i])
        bmag = np.sqrt(bx * bx + by * by)
        kc = ksum / 3.0
        if bmag > 0.0 and sabs > 0.0:
            he = 2.0 * bmag / sabs
            pe = bmag * he / (2.0 * kc)
            fac = he / (2.0 * bmag)
        else:
            pe = 0.0
            fac = 0.0
        tau = fac * xi_value(pe)
        hgx = hgrad[e, 0]
        hgy = hgrad[e, 1]
        rs = 0.0
        for q in range(3):
            lgp = lam_q[e, q, 0] * gpx + lam_q[e, q, 1] * gpy
            lgh[q] = lam_q[e, q, 0] * hgx + lam_q[e, q, 1] * hgy
            rq = h[q] * lgp + pq[3 * e + q] * lgh[q]
            if use_sq:
                rq += sres[q]
            rs += rq
        c = we * tau * rs
        for i in range(3):
            Re[e, i] += c * bn[i]
        if jac:
            for j in range(3):
                s = 0.0
                for q in range(3):
                    s += h[q] * lam_n[e, q, j] + lgh[q] * B[q, j]
                    if use_sq:
                        s += sq * h[q] * B[q, j]
                drs[j] = s
            dtau_dk = fac * xi_derivative(pe) * (-pe / kc)
            for i in range(3):
                wb = we * bn[i]
                for j in range(3):
                    Je[e, i, j] += wb * (tau * drs[j] + rs * (dtau_dk * (dkb[j] / 3.0)))
    return Re, Je


@njit(cache=True)
def scatter(Je, pos, nnz):
    """Data array (nnz,) of the sparse matrix whose entry ``pos[k]`` sums the flattened
    element Jacobians ``Je.ravel()[k]`` (entries with ``pos[k] < 0`` dropped)."""
    data = np.zeros(nnz)
    flat = Je.ravel()
    for k in range(pos.size):
        p = pos[k]
        if p >= 0:
            data[p] += flat[k]
    return data


def scatter_map(tris: np.ndarray, index: np.ndarray, n: int, by_column: bool = False):
    """(pos (9M,), indices, indptr) of the n × n compressed sparse matrix that sums the
    element entries (e, i, j) at (row, column) = (index[tris[e, i]], index[tris[e, j]]):
    CSR, or CSC with ``by_column``; ``index`` (N,) the node's row/column number in the
    matrix, −1 for a node left out (its entries get ``pos`` −1).  The indices within each
    compressed row (column) are sorted."""
    rows = index[np.repeat(tris, 3, axis=1).ravel()]
    cols = index[np.tile(tris, (1, 3)).ravel()]
    valid = (rows >= 0) & (cols >= 0)
    a, b = (cols, rows) if by_column else (rows, cols)
    key = a[valid].astype(np.int64) * n + b[valid]
    order = np.argsort(key, kind="stable")
    ks = key[order]
    first = np.ones(ks.size, bool)
    first[1:] = ks[1:] != ks[:-1]
    sub = np.empty(ks.size, np.int64)
    sub[order] = np.cumsum(first) - 1
    pos = np.full(rows.size, -1, np.int64)
    pos[valid] = sub
    uk = ks[first]
    indptr = np.zeros(n + 1, np.int64)
    np.cumsum(np.bincount(uk // n, minlength=n), out=indptr[1:])
    return pos, (uk % n).astype(np.int32), indptr.astype(np.int32)
