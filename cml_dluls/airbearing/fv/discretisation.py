"""Patankar finite-volume coefficients of the generalised Reynolds equation (docs/numerics.md §6.1-§6.4).

Array conventions (0-based, ``i`` = x index, ``j`` = y index, all arrays ``(nx, ny)``):

* nodes: ``p``, ``h`` (node clearance), ``bx``, ``by`` (bearing numbers Λx, Λy);
* west faces (constant x, at x_{i-1/2}) of the CV of node ``i``: ``hyd`` (min height),
  ``hyu`` (max height), ``eta`` (fraction of the face at the min height); valid for
  ``i = 1..nx-1`` (``nx-1`` = east face of the last interior column), ``j = 1..ny-2``;
* south faces (constant y, at y_{j-1/2}) of the CV of node ``j``: ``hxl``/``hxr``/``zta``,
  valid for ``i = 1..nx-2``, ``j = 1..ny-1``.

This is the legacy ``hydnew/hyunew/eta`` and ``hxlnew/hxrnew/zta`` layout shifted to
0-based indices.  Coefficients are returned in Patankar's positive form, for every
interior node (arrays ``(nx-2, ny-2)``):

    a_P p_P = a_W p_W + a_E p_E + a_S p_S + a_N p_N + b

with a_P including the net outflow ΔF (signed, §6.2) and, for a transient step, the
backward-Euler term c·H_new (b = c·H_old·P_old, c = Δx Δy σ/(Δt ω0), §6.4).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ..flow_factors import flow_qn_batch

#: ``idisc`` codes (legacy numbering, §6.2)
POWER_LAW, CENTRAL, UPWIND, HYBRID, EXPONENTIAL = 1, 2, 3, 4, 5


@njit(cache=True, error_model="numpy")
def scheme_da(d, pe, idisc, exp_limit):
    """D·A(|Pe|) of the convection scheme ``idisc`` (§6.2 table).

    ``exp_limit``: for the exponential scheme at Pe = 0 return the limit D (the legacy
    divides 0/0 and gets NaN: switch ``exponential_scheme_pe0_nan``).
    """
    ape = abs(pe)
    if idisc == 1:
        return max(0.0, d * (1.0 - 0.1 * ape) ** 5)
    elif idisc == 2:
        return d * (1.0 - 0.5 * ape)
    elif idisc == 3:
        return d
    elif idisc == 4:
        return max(0.0, d * (1.0 - 0.5 * ape))
    else:
        if exp_limit and ape == 0.0:
            return d
        return d * ape / (np.exp(ape) - 1.0)


@njit(cache=True, error_model="numpy")
def face_range(nx, ny, along):
    """Index ranges (i0, i1, j0, j1) of the faces of the interior CVs: x faces
    (``along == 0``) i = 1..nx-1, j = 1..ny-2; y faces i = 1..nx-2, j = 1..ny-1."""
    if along == 0:
        return 1, nx, 1, ny - 1
    return 1, nx - 1, 1, ny


@njit(cache=True, error_model="numpy")
def face_geometry(lam, coord, phi, hlo, along, i, j):
    """(Λ_a + Λ_b, δ, φ, h_lo) of the face stored at (i, j): the sum of the bearing numbers
    of its two nodes (west/south node first), their distance, the fraction of the face at
    the min height and that height."""
    if along == 0:
        la = lam[i - 1, j]
        delta = coord[i] - coord[i - 1]
    else:
        la = lam[i, j - 1]
        delta = coord[j] - coord[j - 1]
    return la + lam[i, j], delta, phi[i, j], hlo[i, j]


@njit(cache=True, error_model="numpy")
def node_balance(cw, ce, cs, cn, fw, fe, fs, fn, xmxp, ymyp, transient, sq, hn, ho, po):
    """(a_P, b) of a node from its neighbour coefficients and face fluxes F̄ (w, e, s, n).

    a_P = a_W + a_E + a_S + a_N − ΔyF̄w + ΔyF̄e − ΔxF̄s + ΔxF̄n (the legacy order), plus
    c·H_new with c = ΔxΔy·σ/Δt/ω0 for a transient step (``hn``, ``ho``, ``po`` = H_new,
    H_old, P_old of the node; b = c·H_old·P_old, else 0).  Shared by the coefficients and
    the Newton residual, so both form the same bits.
    """
    apv = cw + ce + cs + cn - ymyp * fw + ymyp * fe - xmxp * fs + xmxp * fn
    bb = 0.0
    if transient:
        amult = xmxp * ymyp * sq[0] / sq[1] / sq[2]
        bb = amult * ho * po
        apv = apv + amult * hn
    return apv, bb


@njit(cache=True, error_model="numpy")
def face_flow_arguments(p, hlo, hhi, phi, along, buf):
    """Flow-factor arguments P_f h of every face (:func:`face_range`), in face order.

    P_f is the arithmetic mean of the two node pressures; the max-height sub-face is
    left out when its fraction phi is exactly 1.  Returns the count written to ``buf``.
    Faces are visited row by row of the (nx, ny) arrays (j fastest: contiguous memory);
    every face is independent, so the order only has to match that of the consumers.
    Shared by the coefficient evaluation and the Newton assembly, so both evaluate the
    flow factors at the same arguments in the same order.
    """
    nx, ny = p.shape
    i0, i1, j0, j1 = face_range(nx, ny, along)
    m = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            if along == 0:
                pa = p[i - 1, j]
            else:
                pa = p[i, j - 1]
            pf = (pa + p[i, j]) / 2.0
            buf[m] = pf * hlo[i, j]
            m += 1
            if phi[i, j] != 1.0:
                buf[m] = pf * hhi[i, j]
                m += 1
    return m


@njit(cache=True, error_model="numpy")
def face_coefficients(p, hlo, hhi, phi, lam, coord, along, idisc, exp_limit, flow, buf,
                      cup, cdn, fbar):
    """Per-face coefficients of the x faces (``along == 0``) or the y faces (``along == 1``).

    The face between nodes (i−1, j) and (i, j) (x) or (i, j−1) and (i, j) (y) is stored
    at (i, j).  Each face is evaluated once and serves both nodes: the legacy evaluates
    it from each side, with the same operands in commuted order (P_a + P_b, Λ_a + Λ_b),
    so the values are bit-for-bit those of the per-node evaluation.  For one two-height
    face (§6.2), with D = Q(P_f h)·P_f h·h²/δ, F = h·(Λ_a + Λ_b)/2:

    * ``cup`` = φ(D⁻A⁻ + max(F⁻, 0)) + (1 − φ)(D⁺A⁺ + max(F⁺, 0)) (coefficient of the
      west/south neighbour, per unit face length),
    * ``cdn`` the same with max(−F, 0) (east/north neighbour),
    * ``fbar`` = φF⁻ + (1 − φ)F⁺;

    when φ is exactly 1 the max-height sub-face is not evaluated.  ``buf`` (≥ 2·nx·ny)
    holds the flow-factor arguments P_f·h, evaluated in one :func:`flow_qn_batch`.
    """
    nx, ny = p.shape
    i0, i1, j0, j1 = face_range(nx, ny, along)
    m = face_flow_arguments(p, hlo, hhi, phi, along, buf)
    flow_qn_batch(buf, m, *flow)
    m = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            ls, delta, w, h1 = face_geometry(lam, coord, phi, hlo, along, i, j)
            d = buf[m] * h1 * h1 / delta
            m += 1
            f1 = h1 * ls / 2.0
            da1 = scheme_da(d, f1 / d, idisc, exp_limit)
            da2 = 0.0
            f2 = 0.0
            if w != 1.0:
                h2 = hhi[i, j]
                d = buf[m] * h2 * h2 / delta
                m += 1
                f2 = h2 * ls / 2.0
                da2 = scheme_da(d, f2 / d, idisc, exp_limit)
            cup[i, j] = w * (da1 + max(f1, 0.0)) + (1.0 - w) * (da2 + max(f2, 0.0))
            cdn[i, j] = w * (da1 + max(-f1, 0.0)) + (1.0 - w) * (da2 + max(-f2, 0.0))
            fbar[i, j] = w * f1 + (1.0 - w) * f2


@njit(cache=True, error_model="numpy")
def coefficients(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit,
                 flow, transient, sq, h_new, h_old, p_old,
                 aw, ae, as_, an, ap, b, work):
    """Fill the interior coefficient arrays (positive Patankar form) in place.

    ``flow`` is :meth:`FlowModel.params`; ``transient`` switches the squeeze term on with
    ``sq = (σ, Δt, ω0)``: c = ΔxΔy·σ/Δt/ω0 (in that order of operations), a_P += c·H_new,
    b = c·H_old·P_old; otherwise b = 0.  a_P is summed in the legacy order
    a_W + a_E + a_S + a_N − ΔyF̄w + ΔyF̄e − ΔxF̄s + ΔxF̄n.  ``work`` is
    :meth:`Coefficients.face_work` (face coefficients, see :func:`face_coefficients`).
    """
    nx = x.size
    ny = y.size
    buf, cupx, cdnx, fbx, cupy, cdny, fby = work
    face_coefficients(p, hyd, hyu, eta, bx, x, 0, idisc, exp_limit, flow, buf, cupx, cdnx, fbx)
    face_coefficients(p, hxl, hxr, zta, by, y, 1, idisc, exp_limit, flow, buf, cupy, cdny, fby)
    for i in range(1, nx - 1):
        xmxp = (x[i + 1] - x[i - 1]) / 2.0
        for j in range(1, ny - 1):
            ymyp = (y[j + 1] - y[j - 1]) / 2.0
            cw = ymyp * cupx[i, j]
            ce = ymyp * cdnx[i + 1, j]
            cs = xmxp * cupy[i, j]
            cn = xmxp * cdny[i, j + 1]
            k, l = i - 1, j - 1
            aw[k, l] = cw
            ae[k, l] = ce
            as_[k, l] = cs
            an[k, l] = cn
            ap[k, l], b[k, l] = node_balance(
                cw, ce, cs, cn, fbx[i, j], fbx[i + 1, j], fby[i, j], fby[i, j + 1], xmxp, ymyp,
                transient, sq, h_new[i, j], h_old[i, j], p_old[i, j])


@njit(cache=True, error_model="numpy")
def residual_norm(aw, ae, as_, an, ap, b, u):
    """Legacy residual R = Σ|a_P u_P − Σ a_nb u_nb − b| / Σ|a_P u_P| (§6.6).

    ``u`` is ``(mx+2, my+2)`` including the boundary values; coefficients ``(mx, my)``.
    """
    mx, my = ap.shape
    akd = 0.0
    akn = 0.0
    for l in range(my):
        for k in range(mx):
            i = k + 1
            j = l + 1
            # legacy association: (a·P_W + b·P + c·P_E) − d with the boundary links moved
            # into d (a = −a_W, c = −a_E, d = b + a_S P_S + a_N P_N [+ boundary terms])
            d = b[k, l] + as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1]
            lo = -aw[k, l]
            hi = -ae[k, l]
            if k == 0:
                d = d + aw[k, l] * u[i - 1, j]
                lo = 0.0
            elif k == mx - 1:
                d = d + ae[k, l] * u[i + 1, j]
                hi = 0.0
            r = lo * u[i - 1, j] + ap[k, l] * u[i, j] + hi * u[i + 1, j] - d
            akd += abs(r)
            akn += abs(ap[k, l] * u[i, j])
    return akd / akn


class Coefficients:
    """Interior coefficient arrays (positive Patankar form), each ``(nx-2, ny-2)``."""

    __slots__ = ("aw", "ae", "as_", "an", "ap", "b", "work")

    def __init__(self, nx: int, ny: int):
        shape = (nx - 2, ny - 2)
        self.aw = np.empty(shape)
        self.ae = np.empty(shape)
        self.as_ = np.empty(shape)
        self.an = np.empty(shape)
        self.ap = np.empty(shape)
        self.b = np.empty(shape)
        self.work = face_work(nx, ny)

    def face_work(self):
        """Work arrays of :func:`coefficients`: flow buffer and the six face arrays."""
        return self.work

    def arrays(self):
        return self.aw, self.ae, self.as_, self.an, self.ap, self.b


def face_work(nx: int, ny: int) -> tuple:
    """Flow-argument buffer (2·nx·ny) and cup, cdn, F̄ of the x and of the y faces (nx, ny)."""
    return (np.empty(2 * nx * ny),) + tuple(np.zeros((nx, ny)) for _ in range(6))
