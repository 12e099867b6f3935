"""The dissertation's six element refinement indicators (section 4.4.4, eqs. 4.59-4.64).

Written as the dissertation defines them, on one converged FE solution; T_i element i,
P the dimensionless pressure p/p0, H the clearance (units of h_m), Λ the bearing-number
vector, R the strong residual of the steady Reynolds equation:

``pressure``             θ = ∫_T |P| dA                                     (4.59)
``clearance``            θ = 1 / ∫_T H dA                                   (4.60)
``pressure_gradient``    θ = ∫_T |∇P| dA                                    (4.61)
``flux_jump``            θ = Σ_E |ℓ_E [[∇P]]·n_E| over the element's edges  (4.62)
``streamwise_clearance`` θ = ∫_T |Λ·∇H| / |Λ| dA                            (4.63)
``residual``             θ = ∫_T |R| dA,  R = Λ·∇(PH) − ∇·(k∇P)             (4.64)

No further normalisation: 4.59, 4.61, 4.63 and 4.64 are integrals and scale with the
element area; 4.60 is the reciprocal of one, so it grows as an element shrinks.  The
integrals use the element's 3-point Gauss rule (H and Λ sampled there as in the
assembly, :mod:`.reynolds`); ∇P and ∇H are element constants (linear P, linear fit of
the Gauss-point heights).  In 4.62 ℓ_E is the edge length and [[∇P]]·n the jump of the
normal derivative across an interior edge; outline edges carry no jump (P = 1 is
imposed there).  In 4.64 k = Q(PH)·H² and, with ∆P = 0 on linear elements,
∇·(k∇P) = ∇k·∇P with ∇k from the flow-factor derivative.

These are the ``"dissertation"`` criterion set of :func:`.refine.indicator`; the
``"standard"`` set holds the a-posteriori forms of the same six names (:mod:`.refine`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .reynolds import GAUSS_B, qn_and_derivative

CRITERIA = ("pressure", "clearance", "pressure_gradient", "flux_jump",
            "streamwise_clearance", "residual")


@dataclass
class Edges:
    """Per element-local edge k (opposite local node k): length ``ell`` (M, 3), outward
    unit normal ``n`` (M, 3, 2), mid-point ``mid`` (M, 3, 2), and the interior pairs
    (element ``e``, local ``k``) ↔ (neighbour ``nbe``, its local ``nbk``)."""

    ell: np.ndarray
    n: np.ndarray
    mid: np.ndarray
    e: np.ndarray
    k: np.ndarray
    nbe: np.ndarray
    nbk: np.ndarray


def edge_geometry(m) -> Edges:
    a = m.nodes[m.tris[:, [1, 2, 0]]]
    c = m.nodes[m.tris[:, [2, 0, 1]]]
    t = c - a
    ell = np.sqrt((t ** 2).sum(-1))
    n = np.stack([t[..., 1], -t[..., 0]], -1) / ell[..., None]       # outward for CCW
    nb = m.neighbors
    e, k = np.nonzero(nb >= 0)
    nbe = nb[e, k]
    nbk = np.argmax(nb[nbe] == e[:, None], axis=1)
    return Edges(ell, n, 0.5 * (a + c), e, k, nbe, nbk)


def edge_normal_jump(m, grad_p: np.ndarray) -> np.ndarray:
    """(M, 3) |ℓ_E [[∇P]]·n| on the element edge opposite each local node (0 on the
    outline); ``grad_p`` (M, 2) the element gradients."""
    ed = edge_geometry(m)
    out = np.zeros(m.tris.shape)
    d = grad_p[ed.e] - grad_p[ed.nbe]
    out[ed.e, ed.k] = np.abs(ed.ell[ed.e, ed.k] * (d * ed.n[ed.e, ed.k]).sum(1))
    return out


def strong_residual(b, sol) -> np.ndarray:
    """(M, 3) strong residual Λ·∇(PH) − ∇k·∇P of the steady Reynolds equation at the
    Gauss points of each element."""
    s = b.solver
    pe = sol.p[b.mesh.tris]
    gp = np.einsum("ej,ejd->ed", pe, s.grad)
    gh = sol.clearance.grad
    hq = sol.clearance.hq
    pq = pe @ GAUSS_B.T
    qn, dqn = qn_and_derivative(b.flow, pq * hq)
    d_ph = hq[..., None] * gp[:, None, :] + pq[..., None] * gh[:, None, :]
    gk = (dqn * hq * hq)[..., None] * d_ph + (2.0 * qn * hq)[..., None] * gh[:, None, :]
    return np.einsum("eqd,eqd->eq", s.lam_q, d_ph) - np.einsum("eqd,ed->eq", gk, gp)


def dissertation_indicator(b, sol, criterion: str) -> np.ndarray:
    """Element indicator θ (M,) of ``criterion`` by eqs. 4.59-4.64 (module docstring)."""
    if criterion not in CRITERIA:
        raise ValueError(f"unknown refinement criterion {criterion!r} ({', '.join(CRITERIA)})")
    s = b.solver
    m = b.mesh
    w = s.area[:, None] / 3.0                                # Gauss weights (M, 1)
    pe = sol.p[m.tris]
    if criterion == "pressure":
        return (w * np.abs(pe @ GAUSS_B.T)).sum(1)
    if criterion == "clearance":
        return 1.0 / (w * sol.clearance.hq).sum(1)
    gp = np.einsum("ej,ejd->ed", pe, s.grad)
    if criterion == "pressure_gradient":
        return s.area * np.sqrt((gp ** 2).sum(1))
    if criterion == "flux_jump":
        return edge_normal_jump(m, gp).sum(1)
    if criterion == "streamwise_clearance":
        lam = s.lam_q
        ln = np.sqrt((lam ** 2).sum(-1))
        lgh = np.einsum("eqd,ed->eq", lam, sol.clearance.grad)
        return (w * np.abs(lgh) / np.where(ln > 0, ln, 1.0)).sum(1)
    return (w * np.abs(strong_residual(b, sol))).sum(1)
