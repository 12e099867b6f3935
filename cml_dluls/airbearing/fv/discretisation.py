"""Patankar finite-volume coefficients of the generalised Reynolds equation (§6.1-§6.4).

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

from ..flow_factors import flow_qn

#: ``idisc`` codes (legacy numbering, §6.2)
POWER_LAW, CENTRAL, UPWIND, HYBRID, EXPONENTIAL = 1, 2, 3, 4, 5


@njit(cache=True, error_model="numpy")
def scheme_da(d, pe, idisc, exp_limit):
    """D·A(|Pe|) of the convection scheme ``idisc`` (§6.2 table).

    ``exp_limit``: for the exponential scheme at Pe = 0 return the limit D (the legacy
    divides 0/0 and gets NaN, §16 item 18).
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
def face_da(pf, h, lam_sum, delta, idisc, exp_limit, iqpo, t1, t2, t3, t4, d0, fa, fb,
            zdat, qndat):
    """(D·A, F) of one sub-face of height ``h`` at face pressure ``pf``.

    D = Q(P_f h)·P_f h·h²/δ, F = h·(Λ_a + Λ_b)/2, Pe = F/D.
    """
    qn = flow_qn(pf * h, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat)
    d = qn * h * h / delta
    f = h * lam_sum / 2.0
    return scheme_da(d, f / d, idisc, exp_limit), f


@njit(cache=True, error_model="numpy")
def face_coef(pf, hmin, hmax, phi, lam_sum, delta, upstream_low, idisc, exp_limit, flow):
    """Neighbour coefficient (per unit face length) and mean flux of one two-height face.

    c = φ(D⁻A⁻ + max(±F⁻, 0)) + (1 − φ)(D⁺A⁺ + max(±F⁺, 0)), F̄ = φF⁻ + (1 − φ)F⁺, with
    ``+F`` for a west/south neighbour (``upstream_low`` true) and ``−F`` for east/north.
    When φ is exactly 1 the max-height sub-face is not evaluated (§6.2).
    """
    iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat = flow
    da1, f1 = face_da(pf, hmin, lam_sum, delta, idisc, exp_limit, iqpo, t1, t2, t3, t4, d0,
                      fa, fb, zdat, qndat)
    da2 = 0.0
    f2 = 0.0
    if phi != 1.0:
        da2, f2 = face_da(pf, hmax, lam_sum, delta, idisc, exp_limit, iqpo, t1, t2, t3, t4,
                          d0, fa, fb, zdat, qndat)
    if upstream_low:
        c = phi * (da1 + max(f1, 0.0)) + (1.0 - phi) * (da2 + max(f2, 0.0))
    else:
        c = phi * (da1 + max(-f1, 0.0)) + (1.0 - phi) * (da2 + max(-f2, 0.0))
    return c, phi * f1 + (1.0 - phi) * f2


@njit(cache=True, error_model="numpy")
def node_faces(i, j, x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow):
    """a_W, a_E, a_S, a_N, the face fluxes ΔyF̄w, ΔyF̄e, ΔxF̄s, ΔxF̄n, and Δx, Δy of node (i, j)."""
    dyp = y[j + 1] - y[j]
    dym = y[j] - y[j - 1]
    ymyp = (y[j + 1] - y[j - 1]) / 2.0
    dxp = x[i + 1] - x[i]
    dxm = x[i] - x[i - 1]
    xmxp = (x[i + 1] - x[i - 1]) / 2.0
    pc = p[i, j]
    cw, fw = face_coef((p[i - 1, j] + pc) / 2.0, hyd[i, j], hyu[i, j], eta[i, j],
                       bx[i - 1, j] + bx[i, j], dxm, True, idisc, exp_limit, flow)
    ce, fe = face_coef((p[i + 1, j] + pc) / 2.0, hyd[i + 1, j], hyu[i + 1, j], eta[i + 1, j],
                       bx[i + 1, j] + bx[i, j], dxp, False, idisc, exp_limit, flow)
    cs, fs = face_coef((p[i, j - 1] + pc) / 2.0, hxl[i, j], hxr[i, j], zta[i, j],
                       by[i, j - 1] + by[i, j], dym, True, idisc, exp_limit, flow)
    cn, fn = face_coef((p[i, j + 1] + pc) / 2.0, hxl[i, j + 1], hxr[i, j + 1], zta[i, j + 1],
                       by[i, j + 1] + by[i, j], dyp, False, idisc, exp_limit, flow)
    return ymyp * cw, ymyp * ce, xmxp * cs, xmxp * cn, ymyp * fw, ymyp * fe, xmxp * fs, \
        xmxp * fn, xmxp, ymyp


@njit(cache=True, error_model="numpy")
def coefficients(x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit,
                 flow, transient, sq, h_new, h_old, p_old,
                 aw, ae, as_, an, ap, b):
    """Fill the interior coefficient arrays (positive Patankar form) in place.

    ``flow`` is :meth:`FlowModel.params`; ``transient`` switches the squeeze term on with
    ``sq = (σ, Δt, ω0)``: c = ΔxΔy·σ/Δt/ω0 (in that order of operations), a_P += c·H_new,
    b = c·H_old·P_old; otherwise b = 0.  a_P is summed in the legacy order
    a_W + a_E + a_S + a_N − ΔyF̄w + ΔyF̄e − ΔxF̄s + ΔxF̄n.
    """
    nx = x.size
    ny = y.size
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            cw, ce, cs, cn, fw, fe, fs, fn, xmxp, ymyp = node_faces(
                i, j, x, y, p, hyd, hyu, eta, hxl, hxr, zta, bx, by, idisc, exp_limit, flow)
            k, l = i - 1, j - 1
            aw[k, l] = cw
            ae[k, l] = ce
            as_[k, l] = cs
            an[k, l] = cn
            apv = cw + ce + cs + cn - fw + fe - fs + fn
            if transient:
                amult = xmxp * ymyp * sq[0] / sq[1] / sq[2]
                b[k, l] = amult * h_old[i, j] * p_old[i, j]
                apv = apv + amult * h_new[i, j]
            else:
                b[k, l] = 0.0
            ap[k, l] = apv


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

    __slots__ = ("aw", "ae", "as_", "an", "ap", "b")

    def __init__(self, nx: int, ny: int):
        shape = (nx - 2, ny - 2)
        self.aw = np.empty(shape)
        self.ae = np.empty(shape)
        self.as_ = np.empty(shape)
        self.an = np.empty(shape)
        self.ap = np.empty(shape)
        self.b = np.empty(shape)

    def arrays(self):
        return self.aw, self.ae, self.as_, self.an, self.ap, self.b
