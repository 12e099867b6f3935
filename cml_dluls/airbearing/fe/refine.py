"""Adaptive mesh refinement of the FE air bearing (dissertation section 4.4.4).

Six element refinement criteria (indicators η_K ≥ 0, larger = refine first), each
evaluated from a solution on the current mesh.  h_K is the element diameter (longest
edge), ℓ_E an edge length, [[·]] the jump across an interior edge E (outline edges
carry no jump: P = 1 is imposed there), q = ΛPH − k∇P the mass flux of the Reynolds
equation ∇·q = 0 (k = Q(PH)·H², :mod:`.reynolds`):

``pressure``             variation of P over the element, max − min of the nodal values
                         (≈ h_K·|∇P|, a first-derivative feature indicator);
``clearance``            relative clearance variation h_K·|∇H| / H̄ (geometric);
``pressure_gradient``    jump of the pressure gradient across the element's edges,
                         η_K² = ½ Σ_E ℓ_E² |[[∇P]]|² (for linear elements only the normal
                         derivative jumps; the standard gradient-jump / interpolation-
                         error indicator, ≈ h²|∇²P|);
``flux_jump``            jump of the normal Reynolds flux, η_K² = ½ Σ_E ℓ_E² [[q·n]]²,
                         q evaluated at the edge mid-point from each side with that
                         side's own clearance trace (the element's linear H), flow factor
                         and ∇P (the edge term of the standard residual estimator);
``streamwise_clearance`` h_K·|b̂·∇H| / H̄, b̂ the streamline direction of ΛH;
``residual``             element-interior strong residual, η_K = h_K·‖R‖_{L²(K)},
                         R = Λ·∇(PH) − ∇·(k∇P) = ΛH·∇P + PΛ·∇H − ∇k·∇P (∆P = 0 on
                         linear elements; ∇k from the flow-factor derivative), by the
                         element's 3-point Gauss rule (the interior term of the standard
                         residual estimator).

The jump and residual indicators are the two halves of the standard a-posteriori
residual estimator; neither is normalised by k (no criterion is weighted differently
from its name).

Marking (the same for every criterion, :func:`mark_bulk`): Dörfler's bulk strategy, the
smallest set of elements with Σ η² ≥ θ·Σ η² (θ = ``theta``, default 0.5), at least
``min_fraction`` of the elements (so a criterion concentrated on a few wall elements
still adds nodes each pass); elements smaller than :data:`H_MIN` are not marked.
``Marking("fraction")`` (the fixed fraction with the largest η) is the alternative, for
checking that a ranking does not hinge on the marking.  Marked elements are limited to
``factor`` (¼) of their area and Triangle re-meshes the whole mesh with those limits
(:func:`~.mesh.refine_marked`: Delaunay refinement keeps it conforming to the rail/wall
lines and the 28° quality bound keeps it graded).  The solution and attitude are carried
over as the next starting iterate (:func:`~.mesh.prolong`, greedy element walk).  When
the film does not converge on a refined mesh (the SUPG undershoot of a coarse element
next to newly refined ones pins a node at the Newton floor P_FLOOR), the elements around
the pinned nodes are refined and the solve repeated (:func:`_solve_with_repair`).

The dissertation's own forms of the six criteria (eqs. 4.59-4.64) are the second criterion
set, ``forms="dissertation"`` of :func:`indicator` (:mod:`.indicators`).  :func:`adapt`
refines for the inverse problem (the attitude carrying a load), :func:`adapt_forward` for
the forward problem at a fixed attitude (the dissertation's Fig. 4.38 experiment,
benchmarks/bench_fe_dissertation.py; rankings in BENCHMARKS.md, FE refinement).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from ..fv.clearance import Attitude
from .bearing_fe import FEBearing, FESolution, bearing_numbers_at
from .inverse import InverseResult, LoadTarget, solve_attitude_newton
from .mesh import FEMesh, prolong, refine_marked
from ...errors import NumericalError
from .indicators import CRITERIA, Edges, dissertation_indicator, edge_geometry
from .reynolds import GAUSS_B, GAUSS_B_INV, P_FLOOR, qn_and_derivative

#: the two criterion sets of :func:`indicator`
FORMS = ("standard", "dissertation")
#: (criterion, set) for the steady inverse problem (``steady --air-bearing fe``): on TFC3 from
#: a dense-edge start mesh it reaches 2 % / 1 % of the converged attitude with the fewest
#: nodes (BENCHMARKS.md, FE air bearing)
STEADY_CRITERION = ("clearance", "standard")
#: (criterion, set) for forward solves at a given attitude (the time loop's film): eq. 4.61;
#: in the Fig. 4.38 experiment it is first on both flying-td sliders with both markings and
#: second/third on TFC3, the best worst-case rank of the six (BENCHMARKS.md, FE refinement)
FORWARD_CRITERION = ("pressure_gradient", "dissertation")


def _jump_indicator(ed: Edges, outward: np.ndarray) -> np.ndarray:
    """η_K = sqrt(½ Σ_E ℓ_E² [[v·n]]²) from each side's outward normal component (M, 3)
    (outward normals of the two sides are opposite, so the jump is their sum)."""
    jump = np.zeros_like(outward)
    jump[ed.e, ed.k] = outward[ed.e, ed.k] + outward[ed.nbe, ed.nbk]
    return np.sqrt(0.5 * (ed.ell ** 2 * jump ** 2).sum(1))


def element_diameter(m: FEMesh) -> np.ndarray:
    """h_K: the longest edge of each element."""
    p = m.nodes[m.tris]
    d = p[:, [1, 2, 0]] - p[:, [2, 0, 1]]
    return np.sqrt((d ** 2).sum(-1)).max(1)


def indicator(b: FEBearing, sol: FESolution, criterion: str,
              forms: str = "standard") -> np.ndarray:
    """Element indicator η (M,) of ``criterion``: ``forms`` ``"standard"`` the
    a-posteriori forms of the module docstring, ``"dissertation"`` eqs. 4.59-4.64
    (:func:`.indicators.dissertation_indicator`)."""
    if criterion not in CRITERIA:
        raise ValueError(f"unknown refinement criterion {criterion!r} ({', '.join(CRITERIA)})")
    if forms == "dissertation":
        return dissertation_indicator(b, sol, criterion)
    if forms != "standard":
        raise ValueError(f"unknown criterion set {forms!r} ({', '.join(FORMS)})")
    s = b.solver
    m = b.mesh
    P = sol.p
    pe = P[m.tris]
    gp = np.einsum("ej,ejd->ed", pe, s.grad)                 # ∇P (M, 2)
    gh = sol.clearance.grad                                  # ∇H (M, 2)
    hq = sol.clearance.hq
    hbar = hq.mean(1)
    he = element_diameter(m)
    if criterion == "pressure":
        return pe.max(1) - pe.min(1)
    if criterion == "clearance":
        return np.sqrt((gh ** 2).sum(1)) * he / hbar
    if criterion == "streamwise_clearance":
        bvec = np.einsum("eqd,eq->ed", s.lam_q, hq) / 3.0
        bn = np.sqrt((bvec ** 2).sum(1))
        bhat = bvec / np.where(bn > 0, bn, 1.0)[:, None]
        return np.abs((bhat * gh).sum(1)) * he / hbar
    if criterion == "pressure_gradient":
        ed = edge_geometry(m)
        return _jump_indicator(ed, np.einsum("ed,ekd->ek", gp, ed.n))
    if criterion == "flux_jump":
        ed = edge_geometry(m)
        hn = hq @ GAUSS_B_INV.T                              # element-linear H at its nodes
        pmid = 0.5 * (pe[:, [1, 2, 0]] + pe[:, [2, 0, 1]])   # P at the edge mid-points
        hmid = 0.5 * (hn[:, [1, 2, 0]] + hn[:, [2, 0, 1]])   # this side's H trace there
        qn, _ = qn_and_derivative(b.flow, pmid * hmid)
        k = qn * hmid * hmid
        lam = bearing_numbers_at(ed.mid, b.conditions)       # (M, 3, 2), continuous
        q = lam * (pmid * hmid)[..., None] - k[..., None] * gp[:, None, :]
        return _jump_indicator(ed, (q * ed.n).sum(-1))
    # residual: strong interior residual at the Gauss points
    pq = pe @ GAUSS_B.T
    qn, dqn = qn_and_derivative(b.flow, pq * hq)
    d_ph = hq[..., None] * gp[:, None, :] + pq[..., None] * gh[:, None, :]   # ∇(PH) (M, 3, 2)
    # k = Q(PH) H²: ∇k = Q'(PH) H² ∇(PH) + 2 Q H ∇H
    gk = (dqn * hq * hq)[..., None] * d_ph + (2.0 * qn * hq)[..., None] * gh[:, None, :]
    r = (np.einsum("eqd,eqd->eq", s.lam_q, d_ph)
         - np.einsum("eqd,ed->eq", gk, gp))
    return he * np.sqrt((s.area[:, None] / 3.0 * r * r).sum(1))


def mark(eta: np.ndarray, fraction: float) -> np.ndarray:
    """The ``fraction`` of elements with the largest indicator (fixed-fraction marking)."""
    k = max(1, int(round(fraction * eta.size)))
    thr = np.partition(eta, eta.size - k)[eta.size - k]
    return eta >= thr


def mark_bulk(eta: np.ndarray, theta: float = 0.5, min_fraction: float = 0.0,
              refinable: Optional[np.ndarray] = None) -> np.ndarray:
    """Dörfler bulk marking: the smallest set of the largest indicators whose Σ η² reaches
    ``theta`` · Σ η², and at least ``min_fraction`` of the elements; only ``refinable``
    elements (default all) take part (sums and count)."""
    eta = np.asarray(eta, float)
    idx = np.arange(eta.size) if refinable is None else np.nonzero(refinable)[0]
    out = np.zeros(eta.size, bool)
    if idx.size == 0:
        return out
    e2 = eta[idx] ** 2
    order = np.argsort(e2)[::-1]
    c = np.cumsum(e2[order])
    total = c[-1]
    k = int(np.searchsorted(c, theta * total) + 1) if total > 0 else idx.size
    k = min(idx.size, max(k, int(np.ceil(min_fraction * eta.size)), 1))
    out[idx[order[:k]]] = True
    return out


@dataclass(frozen=True)
class Marking:
    """Marking strategy of :func:`adapt`: ``"bulk"`` (Dörfler, ``theta``, at least
    ``min_fraction``) or ``"fraction"`` (the ``fraction`` largest)."""

    strategy: str = "bulk"
    theta: float = 0.5
    min_fraction: float = 0.05
    fraction: float = 0.25

    def __call__(self, eta: np.ndarray, refinable: Optional[np.ndarray] = None) -> np.ndarray:
        if self.strategy == "bulk":
            return mark_bulk(eta, self.theta, self.min_fraction, refinable)
        if self.strategy == "fraction":
            e = np.asarray(eta, float)
            if refinable is not None:
                e = np.where(refinable, e, -np.inf)
            return mark(e, self.fraction) & (True if refinable is None else refinable)
        raise ValueError(f"unknown marking strategy {self.strategy!r}")


@dataclass
class AdaptStep:
    n_nodes: int
    theta: np.ndarray
    forces: object
    result: InverseResult
    marked: int = 0


@dataclass
class AdaptiveRun:
    steps: list = field(default_factory=list)
    bearing: Optional[FEBearing] = None


#: the smallest element diameter :func:`adapt` refines (normalised by L; 0.85 um on a
#: 0.85 mm slider): the outline and rail-edge pressure layers of a high-bearing-number
#: film are thinner than any affordable mesh (k/|ΛH| ~ 1e-4 L) and a first-derivative
#: indicator stays O(ΔP) there however small the element, so without a floor every
#: marking pass would be spent on them (observed with the pressure criterion)
H_MIN = 1.0e-3
#: repairs of a mesh on which the film does not converge (see :func:`adapt`)
MAX_REPAIRS = 3


def _solve_with_repair(make_bearing, mesh, target, att, p_guess, tol, prev_mesh, prev_p):
    """Inverse solve on ``mesh``; when it fails because the SUPG undershoot of a coarse
    element pins nodes at the Newton floor P_FLOOR (a non-physical near-vacuum), the
    elements around those nodes are refined (area/4) and the solve repeated, up to
    MAX_REPAIRS times.  Returns (bearing, result, mesh)."""
    for _ in range(MAX_REPAIRS + 1):
        b = make_bearing(mesh)
        guess = prolong(prev_mesh, prev_p, mesh) if prev_mesh is not None else p_guess
        try:
            return b, solve_attitude_newton(b, target, att, guess, tol=tol), mesh
        except NumericalError:
            s = b.solve(att, guess)
            floor = np.nonzero(s.p <= 1.5 * P_FLOOR)[0]
            if s.stats.converged or floor.size == 0:
                raise
            mesh = refine_marked(mesh, np.isin(mesh.tris, floor).any(1), 0.25)
    raise NumericalError("FE adaptive refinement: the film does not converge on the "
                         f"refined mesh after {MAX_REPAIRS} local repairs")


def adapt(make_bearing: Callable[[FEMesh], FEBearing], mesh: FEMesh, target: LoadTarget,
          start: Attitude, criterion: str, *, max_nodes: int = 40000,
          fraction: Optional[float] = None, factor: float = 0.25, max_steps: int = 12,
          tol: float = 1e-6, marking: Optional[Marking] = None,
          h_min: float = H_MIN, forms: str = "standard") -> AdaptiveRun:
    """Solve the inverse problem, refine by ``criterion``, repeat up to ``max_nodes``.

    ``forms`` the criterion set of :func:`indicator`; ``marking`` the marking strategy
    (default Dörfler bulk, :class:`Marking`);
    ``fraction`` (legacy keyword) selects fixed-fraction marking of that fraction.
    Elements with a diameter below ``h_min`` are not marked (:data:`H_MIN`).  A mesh on
    which the film does not converge is repaired locally (:func:`_solve_with_repair`)."""
    if marking is None:
        marking = Marking("fraction", fraction=fraction) if fraction is not None else Marking()
    if criterion not in CRITERIA:
        raise ValueError(f"unknown refinement criterion {criterion!r} ({', '.join(CRITERIA)})")
    run = AdaptiveRun()
    att = start
    prev_mesh = None
    prev_p = None
    for _ in range(max_steps):
        b, res, mesh = _solve_with_repair(make_bearing, mesh, target, att, None, tol,
                                          prev_mesh, prev_p)
        run.steps.append(AdaptStep(mesh.n_nodes, res.theta, res.solution.forces, res))
        run.bearing = b
        att = Attitude(*res.theta)
        if mesh.n_nodes >= max_nodes:
            break
        eta = indicator(b, res.solution, criterion, forms)
        marked = marking(eta, element_diameter(mesh) > h_min)
        if not marked.any():
            break
        run.steps[-1].marked = int(marked.sum())
        prev_mesh, prev_p = mesh, res.solution.p
        mesh = refine_marked(mesh, marked, factor)
    return run


@dataclass
class ForwardStep:
    """One mesh of :func:`adapt_forward`: its node count, the load vector
    ∫(P − 1)(1, x, y − yl/2) dA of its solution, and the number of marked elements."""

    n_nodes: int
    load: np.ndarray
    solution: FESolution
    marked: int = 0


def _forward_solve(make_bearing, mesh, att, prev_mesh, prev_p):
    """Forward solve on ``mesh``, with the local repair of :func:`_solve_with_repair`
    when nodes pin at P_FLOOR.  Returns (bearing, solution, mesh)."""
    for _ in range(MAX_REPAIRS + 1):
        b = make_bearing(mesh)
        guess = prolong(prev_mesh, prev_p, mesh) if prev_mesh is not None else None
        s = b.solve(att, guess)
        if s.stats.converged:
            return b, s, mesh
        floor = np.nonzero(s.p <= 1.5 * P_FLOOR)[0]
        if floor.size == 0:
            break
        mesh = refine_marked(mesh, np.isin(mesh.tris, floor).any(1), 0.25)
    raise NumericalError("FE refinement: the film does not converge on the refined mesh "
                         f"({mesh.n_nodes} nodes)")


def adapt_forward(make_bearing: Callable[[FEMesh], FEBearing], mesh: FEMesh, att: Attitude,
                  criterion: str, *, forms: str = "standard", max_nodes: int = 40000,
                  factor: float = 0.25, max_steps: int = 15,
                  marking: Optional[Marking] = None, h_min: float = H_MIN,
                  on_step: Optional[Callable[[ForwardStep], None]] = None) -> list:
    """Forward problem at the fixed attitude ``att``: solve, mark by ``criterion`` of the
    set ``forms`` (:func:`indicator`), refine the marked elements to ``factor`` of their
    area, repeat until ``max_nodes``; returns the :class:`ForwardStep` list (one per mesh).
    Marking and the element-size floor ``h_min`` as in :func:`adapt`; ``on_step`` is called
    with each step as soon as its mesh is solved (and marked)."""
    marking = marking or Marking()
    steps = []
    prev_mesh = prev_p = None
    for _ in range(max_steps):
        b, s, mesh = _forward_solve(make_bearing, mesh, att, prev_mesh, prev_p)
        steps.append(ForwardStep(mesh.n_nodes, b.load_vector(s.p), s))
        if mesh.n_nodes < max_nodes:
            marked = marking(indicator(b, s, criterion, forms), element_diameter(mesh) > h_min)
            steps[-1].marked = int(marked.sum())
        if on_step is not None:
            on_step(steps[-1])
        if mesh.n_nodes >= max_nodes or not steps[-1].marked:
            break
        prev_mesh, prev_p = mesh, s.p
        mesh = refine_marked(mesh, marked, factor)
    return steps
