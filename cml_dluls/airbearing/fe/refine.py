"""Adaptive mesh refinement of the FE air bearing (dissertation section 4.4.4).

Six element refinement criteria (indicators η_e, larger = refine first), each evaluated
from a solution on the current mesh:

``pressure``            variation of P over the element, max − min of the nodal values;
``clearance``           relative clearance variation |∇H| h_e / H̄;
``pressure_gradient``   gradient-recovery (Zienkiewicz–Zhu) error h_e·|∇P_e − ∇P*|, ∇P*
                        the area-weighted nodal average of the element gradients
                        interpolated to the element centroid;
``flux_jump``           jumps of the normal mass flux q·n, q = ΛPH − k∇P, across the
                        element's interior edges: sqrt(Σ_edges ℓ·[[q·n]]²);
``streamwise_clearance`` |b̂·∇H| h_e / H̄ with b̂ the streamline direction (ΛH);
``residual``            strong element residual h_e·sqrt(A_e)·|Λ·∇(PH)|/k̄.

Marking: the fixed fraction ``fraction`` of elements with the largest η (Dörfler-style
bulk marking by count); marked elements are limited to ``factor`` of their area and
Triangle re-meshes (:func:`~.mesh.refine_marked`).  The solution is carried over by
:func:`~.mesh.prolong` (greedy element walk) as the next starting iterate.

Decision (recorded): the dissertation's exact formulas of the six criteria were not
available; the definitions above are the standard ones matching the criteria's names.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..fv.clearance import Attitude
from .bearing_fe import FEBearing, FESolution, bearing_numbers_at
from .inverse import InverseResult, LoadTarget, solve_attitude_newton
from .mesh import FEMesh, prolong, refine_marked
from .reynolds import GAUSS_B, qn_and_derivative

CRITERIA = ("pressure", "clearance", "pressure_gradient", "flux_jump",
            "streamwise_clearance", "residual")


def _h_e(b: FEBearing) -> np.ndarray:
    return np.sqrt(2.0 * b.solver.area)


def indicator(b: FEBearing, sol: FESolution, criterion: str) -> np.ndarray:
    """Element indicator η (M,) of ``criterion`` (see module docstring)."""
    if criterion not in CRITERIA:
        raise ValueError(f"unknown refinement criterion {criterion!r} ({', '.join(CRITERIA)})")
    s = b.solver
    m = b.mesh
    P = sol.p
    pe = P[m.tris]
    gp = np.einsum("ej,ejd->ed", pe, s.grad)
    he = _h_e(b)
    hq = sol.clearance.hq
    hbar = hq.mean(1)
    if criterion == "pressure":
        return pe.max(1) - pe.min(1)
    if criterion == "clearance":
        return np.sqrt((sol.clearance.grad ** 2).sum(1)) * he / hbar
    if criterion == "pressure_gradient":
        w = s.area[:, None] * np.ones((1, 3))
        num = np.zeros((m.n_nodes, 2))
        den = np.bincount(m.tris.ravel(), weights=w.ravel(), minlength=m.n_nodes)
        for d in range(2):
            num[:, d] = np.bincount(m.tris.ravel(), weights=(w * gp[:, d:d + 1]).ravel(),
                                    minlength=m.n_nodes)
        gstar = num / den[:, None]
        gc = gstar[m.tris].mean(1)
        return he * np.sqrt(((gp - gc) ** 2).sum(1))
    if criterion == "streamwise_clearance":
        bvec = np.einsum("eqd,eq->ed", s.lam_q, hq) / 3.0
        bn = np.sqrt((bvec ** 2).sum(1))
        bhat = bvec / np.where(bn > 0, bn, 1.0)[:, None]
        return np.abs((bhat * sol.clearance.grad).sum(1)) * he / hbar
    qn, _ = qn_and_derivative(b.flow, (pe @ GAUSS_B.T) * hq)
    kbar = (qn * hq * hq).mean(1)
    if criterion == "residual":
        pq = pe @ GAUSS_B.T
        lgp = np.einsum("eqd,ed->eq", s.lam_q, gp)
        lgh = np.einsum("eqd,ed->eq", s.lam_q, sol.clearance.grad)
        r = np.abs(hq * lgp + pq * lgh).mean(1)
        return he * np.sqrt(s.area) * r / kbar
    # flux jump: flux at the edge mid-points from each side
    return _flux_jump(b, P, sol, gp, kbar)


def _flux_jump(b: FEBearing, P, sol, gp, kbar):
    s = b.solver
    m = b.mesh
    tris = m.tris
    nodes = m.nodes
    pm = m.edge_midpoints()                                # (M, 3, 2), edge opposite i
    # per element, flux at its edge mid-points: q = Λ P H − k ∇P (element-constant H̄,
    # k̄ and ∇P; P and Λ at the mid-point)
    pe = P[tris]
    pmid = 0.5 * (pe[:, [1, 2, 0]] + pe[:, [2, 0, 1]])
    lam = bearing_numbers_at(pm, b.conditions)             # (M, 3, 2) Λ at the mid-points
    hbar = sol.clearance.hq.mean(1)
    q = (lam * (pmid * hbar[:, None])[..., None]
         - kbar[:, None, None] * gp[:, None, :])            # (M, 3, 2)
    a = nodes[tris[:, [1, 2, 0]]]
    c = nodes[tris[:, [2, 0, 1]]]
    t = c - a
    ell = np.sqrt((t ** 2).sum(-1))
    n = np.stack([t[..., 1], -t[..., 0]], -1) / ell[..., None]    # outward for CCW
    qn = (q * n).sum(-1)                                   # (M, 3)
    nb = m.neighbors
    jump = np.zeros_like(qn)
    inner = nb >= 0
    # the neighbour's flux through the same edge: find its local edge index
    e_idx, loc = np.nonzero(inner)
    nbe = nb[e_idx, loc]
    match = (nb[nbe] == e_idx[:, None])
    lj = np.argmax(match, axis=1)
    jump[e_idx, loc] = qn[e_idx, loc] + qn[nbe, lj]        # outward normals are opposite
    return np.sqrt((ell * jump ** 2).sum(1))


def mark(eta: np.ndarray, fraction: float) -> np.ndarray:
    """The ``fraction`` of elements with the largest indicator."""
    k = max(1, int(round(fraction * eta.size)))
    thr = np.partition(eta, eta.size - k)[eta.size - k]
    return eta >= thr


@dataclass
class AdaptStep:
    n_nodes: int
    theta: np.ndarray
    forces: object
    result: InverseResult


@dataclass
class AdaptiveRun:
    steps: list = field(default_factory=list)
    bearing: Optional[FEBearing] = None


def adapt(make_bearing: Callable[[FEMesh], FEBearing], mesh: FEMesh, target: LoadTarget,
          start: Attitude, criterion: str, *, max_nodes: int = 40000, fraction: float = 0.25,
          factor: float = 0.25, max_steps: int = 12, tol: float = 1e-6) -> AdaptiveRun:
    """Solve the inverse problem, refine by ``criterion``, repeat up to ``max_nodes``."""
    run = AdaptiveRun()
    att = start
    p_guess = None
    prev_mesh = None
    for _ in range(max_steps):
        b = make_bearing(mesh)
        if prev_mesh is not None:
            p_guess = prolong(prev_mesh, run.steps[-1].result.solution.p, mesh)
        res = solve_attitude_newton(b, target, att, p_guess, tol=tol)
        run.steps.append(AdaptStep(mesh.n_nodes, res.theta, res.solution.forces, res))
        run.bearing = b
        att = Attitude(*res.theta)
        if mesh.n_nodes >= max_nodes:
            break
        eta = indicator(b, res.solution, criterion)
        prev_mesh = mesh
        mesh = refine_marked(mesh, mark(eta, fraction), factor)
    return run
