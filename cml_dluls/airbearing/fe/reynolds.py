"""SUPG finite-element solution of the generalised Reynolds equation (dissertation ch. 4-5).

Dimensionless equation (the same scaling as the FV solver, ``docs/numerics.md`` §6):

    σ ∂(PH)/∂T + ∇·(Λ P H) − ∇·(Q P H³ ∇P) = 0,    P = 1 on the slider outline,

with P = p/p0, H = h/h_m, (x, y) in units of L, Λ = (Λx, Λy) the nodal bearing numbers
(6μuL/(p0h_m²)) and Q the Poiseuille flow factor of :mod:`..flow_factors`
(``qn = Q·(PH)``, so the diffusion coefficient is k = qn(PH)·H²).  Λ comes from a rigid
rotation of the disk, so ∇·Λ = 0 and ∇·(ΛPH) = Λ·∇(PH).

Discretisation: linear triangles (:mod:`.mesh`), interior 3-point Gauss rule (points at
barycentric (2/3, 1/6, 1/6), exact for quadratics and never on an element edge, so the
recess, discontinuous across rail edges, is sampled inside the element it belongs to).
Streamline-upwind Petrov–Galerkin test functions W_i = N_i + τ_e b_e·∇N_i with

* streamline velocity b = Λ H (the coefficient of ∇P in the advective form
  Λ·∇(PH) = ΛH·∇P + PΛ·∇H), evaluated at the element centroid (mean of the Gauss values);
* element length along the streamline h_e = 2|b| / Σ_i |b·∇N_i|;
* element Péclet number Pe = |b| h_e / (2 k_c), k_c the mean diffusion coefficient;
* τ_e = h_e / (2|b|) · (coth Pe − 1/Pe)  (the optimal 1-D upwinding).

The SUPG term multiplies the strong residual Λ·(H∇P + P∇H) (+ the squeeze term);
the diffusion part of the strong residual vanishes for linear elements.  ∇H inside an
element is the gradient of the linear fit of the three Gauss-point heights.

Assembly: the element residuals and Jacobians come from the compiled kernel of
:mod:`.assembly`, summed straight into the CSC matrix of the free nodes (the Newton
system) through a per-mesh map of the element entries; the array version of the same
terms (``_element_terms_numpy``) serves the discontinuity-capturing option.

Newton's method with the exact Jacobian (flow-factor and τ derivatives included) and a
backtracking line search on ‖R‖₂; linear solves by SuperLU (COLAMD ordering, computed
once per mesh: it depends only on the sparsity pattern) or by
ILU-preconditioned GMRES on the reverse-Cuthill–McKee ordered matrix (``linear_solver``;
the preconditioner is SuperLU's incomplete LU with drop tolerance 1e-5 and fill ≤ 3, in
the role of the dissertation's ILU(0); benchmarks/bench_fe_solvers.py measures both).

Decisions: streamline velocity b = ΛH and the coth-upwinding
as above (the dissertation's formula was not available; this is the standard SUPG choice
for the advective form of the Reynolds equation); P = 1 on the whole slider outline (as
the FV solver, ``docs/numerics.md`` §6.1).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit
from scipy.sparse.csgraph import reverse_cuthill_mckee

from ..flow_factors import FlowModel, flow_qn_deriv
from ..fv.solver_newton import NewtonStats
from .assembly import element_terms, scatter, scatter_map
from .mesh import FEMesh

#: barycentric coordinates of the interior 3-point Gauss rule, B[q, j] = N_j(point q)
GAUSS_B = np.array([[2 / 3, 1 / 6, 1 / 6], [1 / 6, 2 / 3, 1 / 6], [1 / 6, 1 / 6, 2 / 3]])
GAUSS_B_INV = np.linalg.inv(GAUSS_B)
#: lower bound of the Newton iterates (projected steps)
P_FLOOR = 1.0e-2
#: Newton gives up when ‖R‖ has not halved over this many iterations
STALL_WINDOW = 8


@njit(cache=True, error_model="numpy")
def _qn_deriv_array(pn, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    q = np.empty(pn.size)
    dq = np.empty(pn.size)
    flat = pn.ravel()
    for k in range(flat.size):
        a, b = flow_qn_deriv(flat[k], iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat)
        q[k] = a
        dq[k] = b
    return q, dq


def qn_and_derivative(flow: FlowModel, pn: np.ndarray):
    """Vectorised (qn, d qn/d pn) of the shared flow-factor model."""
    q, dq = _qn_deriv_array(np.ascontiguousarray(pn, float), *flow.params())
    return q.reshape(pn.shape), dq.reshape(pn.shape)


@dataclass
class FEClearance:
    """Film clearance (units of h_m) at the Gauss points ``hq`` (M, 3), its element
    gradient ``grad`` (M, 2), the nodal clearance ``h_nodes`` (N,) (for output/shear),
    and ``crash`` (some Gauss-point clearance ≤ 0)."""

    hq: np.ndarray
    grad: np.ndarray
    h_nodes: np.ndarray
    crash: bool = False

    @property
    def h(self) -> np.ndarray:
        return self.h_nodes


def _xi(pe):
    """(coth Pe − 1/Pe, its derivative), stable for small and large Pe."""
    pe = np.asarray(pe, float)
    small = pe < 1e-3
    big = pe > 30.0
    ps = np.where(small | big, 1.0, pe)
    xi = np.where(small, pe / 3.0, np.where(big, 1.0 - 1.0 / np.where(big, pe, 1.0),
                                             1.0 / np.tanh(ps) - 1.0 / ps))
    dxi = np.where(small, 1.0 / 3.0 - pe * pe / 15.0,
                   np.where(big, 1.0 / np.where(big, pe, 1.0) ** 2,
                            1.0 / ps ** 2 - 1.0 / np.sinh(ps) ** 2))
    return xi, dxi


class FEReynolds:
    """Holds the mesh data of one mesh; residual/Jacobian assembly and Newton solves.

    ``lam_q`` (M, 3, 2) the bearing numbers at the Gauss points.  ``supg`` False gives
    the plain Galerkin method (for checks).  ``linear_solver``: ``"direct"`` (SuperLU) or
    ``"gmres"`` (RCM + ILU-preconditioned GMRES).
    """

    def __init__(self, mesh: FEMesh, flow: FlowModel, lam_q: np.ndarray, *, supg: bool = True,
                 linear_solver: str = "direct", dc: float = 0.0, dc_eps: float = 1.0,
                 hold_floor: bool = False):
        if linear_solver not in ("direct", "gmres"):
            raise ValueError(f"unknown linear solver {linear_solver!r}")
        self.mesh = mesh
        self.flow = flow
        self.supg = supg
        self.dc = float(dc)
        self.dc_eps = float(dc_eps)
        self.linear_solver = linear_solver
        self.hold_floor = bool(hold_floor)
        nodes, tris = mesh.nodes, mesh.tris
        p = nodes[tris]                                   # (M, 3, 2)
        self.area = mesh.areas
        # gradients of the shape functions: ∇N_i = (y_j − y_k, x_k − x_j) / (2A)
        j = [1, 2, 0]
        k = [2, 0, 1]
        g = np.empty((tris.shape[0], 3, 2))
        g[:, :, 0] = (p[:, j, 1] - p[:, k, 1]) / (2 * self.area[:, None])
        g[:, :, 1] = (p[:, k, 0] - p[:, j, 0]) / (2 * self.area[:, None])
        self.grad = g
        self.gg = np.einsum("eid,ejd->eij", g, g)
        self.xq = np.einsum("qj,ejd->eqd", GAUSS_B, p)     # Gauss points (M, 3, 2)
        self.lam_q = np.asarray(lam_q, float)
        self.lam_n = np.einsum("eqd,eid->eqi", self.lam_q, g)   # Λ_q·∇N_i (M, 3, 3)
        self.w = self.area / 3.0
        self.free = np.nonzero(~mesh.boundary)[0]
        n = mesh.n_nodes
        self.n = n
        # where each element-matrix entry goes: the global CSR matrix and the CSC matrix
        # of the free-free block (the Newton system, Dirichlet rows and columns left out)
        self._csr = scatter_map(tris, np.arange(n), n)
        fidx = np.full(n, -1)
        fidx[self.free] = np.arange(self.free.size)
        self._csc_free = scatter_map(tris, fidx, self.free.size, by_column=True)
        self._no_old = np.zeros((1, 3))
        self._perm = None
        self._colamd = None
        self.trace = False

    # ------------------------------------------------------------------
    def clearance_from_recess(self, recess_q: np.ndarray, plane_q: np.ndarray,
                              h_nodes: np.ndarray) -> FEClearance:
        hq = recess_q + plane_q
        hhat = hq @ GAUSS_B_INV.T
        grad = np.einsum("ej,ejd->ed", hhat, self.grad)
        return FEClearance(hq, grad, h_nodes, bool((hq <= 0).any()))

    def _element_terms(self, P, clr: FEClearance, sq: float, old_q=None, jac=True):
        """Element residuals (M, 3) and Jacobians (M, 3, 3) (None unless ``jac``).

        The compiled kernel :func:`.assembly.element_terms`; with discontinuity capturing
        (``dc`` > 0) :meth:`_element_terms_numpy`."""
        if self.dc > 0.0:
            return self._element_terms_numpy(P, clr, sq, old_q, jac)
        c = np.ascontiguousarray
        old = c(old_q, float) if sq > 0.0 else self._no_old
        Re, Je = element_terms(c(P, float), self.mesh.tris, self.grad, self.gg, c(self.lam_q),
                               self.lam_n, self.w, GAUSS_B, c(clr.hq, float),
                               c(clr.grad, float), float(sq), old, bool(self.supg), bool(jac),
                               *self.flow.params())
        return Re, (Je if jac else None)

    def _element_terms_numpy(self, P, clr: FEClearance, sq: float, old_q=None, jac=True):
        """Element residuals (M, 3) and Jacobians (M, 3, 3), array operations over all
        elements (the discontinuity-capturing term included).

        ``sq`` ≥ 0 adds the squeeze term sq·(P H − old_q) at the Gauss points (``old_q``
        (M, 3) the previous-level PH, or the explicit part of the time rule)."""
        t = self.mesh.tris
        pn_ = P[t]                                        # (M, 3)
        pq = pn_ @ GAUSS_B.T                              # (M, 3)
        hq = clr.hq
        gp = np.einsum("ej,ejd->ed", pn_, self.grad)      # ∇P (M, 2)
        qn, dqn = qn_and_derivative(self.flow, pq * hq)
        kq = qn * hq * hq
        dkq = dqn * hq ** 3
        w = self.w[:, None]
        dg = np.einsum("eid,ed->ei", self.grad, gp)       # ∇N_i·∇P
        ln = self.lam_n                                   # Λ_q·∇N_i  (e, q, i)
        phq = pq * hq
        R = w * (kq.sum(1)[:, None] * dg - np.einsum("eq,eqi->ei", phq, ln))
        if sq > 0.0:
            sres = sq * (phq - old_q)                     # (M, 3)
            R += w * np.einsum("eq,qi->ei", sres, GAUSS_B)
        Jm = None
        if jac:
            Jm = (w[:, :, None] * (kq.sum(1)[:, None, None] * self.gg
                                   + np.einsum("eq,qj,ei->eij", dkq, GAUSS_B, dg)
                                   - np.einsum("qj,eq,eqi->eij", GAUSS_B, hq, ln)))
            if sq > 0.0:
                Jm += w[:, :, None] * sq * np.einsum("qi,eq,qj->eij", GAUSS_B, hq, GAUSS_B)
        if self.supg:
            b = np.einsum("eqd,eq->ed", self.lam_q, hq) / 3.0       # streamline velocity
            bn = np.einsum("ed,eid->ei", b, self.grad)              # b·∇N_i
            bmag = np.sqrt((b * b).sum(1))
            sabs = np.abs(bn).sum(1)
            ok = (bmag > 0) & (sabs > 0)
            he = np.where(ok, 2.0 * bmag / np.where(ok, sabs, 1.0), 0.0)
            kc = kq.mean(1)
            pe = np.where(ok, bmag * he / (2.0 * kc), 0.0)
            xi, dxi = _xi(pe)
            fac = np.where(ok, he / (2.0 * np.where(ok, bmag, 1.0)), 0.0)
            tau = fac * xi
            lgp = np.einsum("eqd,ed->eq", self.lam_q, gp)            # Λ_q·∇P
            lgh = np.einsum("eqd,ed->eq", self.lam_q, clr.grad)      # Λ_q·∇H
            rq = hq * lgp + pq * lgh
            if sq > 0.0:
                rq = rq + sres
            rs = rq.sum(1)
            R += (w[:, 0] * tau * rs)[:, None] * bn
            if jac or self.dc > 0.0:
                drq = hq[:, :, None] * ln + lgh[:, :, None] * GAUSS_B[None]   # (e, q, j)
                if sq > 0.0:
                    drq = drq + sq * hq[:, :, None] * GAUSS_B[None]
                drs = drq.sum(1)                                            # (e, j)
            if self.dc > 0.0:
                self._discontinuity_capturing(R, Jm, rs, drs, gp, dg, he, ok, jac)
            if jac:
                dtau_dk = fac * dxi * (-pe / kc)
                dkc = np.einsum("eq,qj->ej", dkq, GAUSS_B) / 3.0
                dtau = dtau_dk[:, None] * dkc                              # (e, j)
                Jm += w[:, :, None] * bn[:, :, None] * (tau[:, None, None] * drs[:, None, :]
                                                       + rs[:, None, None] * dtau[:, None, :])
        return R, Jm

    def _discontinuity_capturing(self, R, Jm, rs, drs, gp, dg, he, ok, jac):
        """Add the isotropic discontinuity-capturing diffusion κ_dc ∫ ∇N_i·∇P dA to the
        element residuals ``R`` (and its exact derivative to ``Jm``), in place.

        κ_dc = ½ c h_e |r̄| / |∇P|_ε (c = ``dc``; h_e the SUPG streamline length; r̄ the
        mean strong residual of the SUPG term over the Gauss points; |r̄| smoothed as
        sqrt(r̄² + δ²) and |∇P|_ε = sqrt(|∇P|² + ε²), ε = ``dc_eps``, so κ_dc stays finite
        where P is flat).  It vanishes with the residual, so the scheme stays consistent;
        it adds diffusion only where the discrete solution leaves the equation, which is
        where SUPG over- and undershoots next to clearance steps (Hughes-Mallet /
        Codina type).  The dissertation's own form was not available; this is the
        standard residual-based choice."""
        rbar = rs / 3.0
        delta = 1e-12 * (np.abs(rbar).max() + 1e-300)
        rho = np.sqrt(rbar * rbar + delta * delta)
        g2 = (gp * gp).sum(1) + self.dc_eps ** 2
        g = np.sqrt(g2)
        kap = np.where(ok, 0.5 * self.dc * he * rho / g, 0.0)
        a = self.area
        R += (a * kap)[:, None] * dg
        if jac:
            # dκ/dP_j = κ (r̄ dr̄_j / ρ² − (∇P·∇N_j) / |∇P|_ε²)
            dk = kap[:, None] * ((rbar / (rho * rho))[:, None] * drs / 3.0 - dg / g2[:, None])
            Jm += a[:, None, None] * (kap[:, None, None] * self.gg
                                      + dg[:, :, None] * dk[:, None, :])

    def assemble(self, P, clr: FEClearance, sq: float = 0.0, old_q=None, jac=True, extra=None):
        """Global residual (N,) and Jacobian (CSR, N × N) (Dirichlet rows not removed).

        ``extra`` (N,) a constant vector added to the residual (the old-level half of the
        trapezoidal rule)."""
        R, Je = self._residual(P, clr, sq, old_q, jac, extra)
        if not jac:
            return R, None
        return R, self._matrix(Je, self._csr, sp.csr_matrix, self.n)

    def _assemble_free(self, P, clr: FEClearance, sq: float = 0.0, old_q=None, extra=None):
        """Global residual (N,) and the CSC Jacobian of the free nodes (the Newton system,
        rows and columns in the order of :attr:`free`), summed directly into its storage."""
        R, Je = self._residual(P, clr, sq, old_q, True, extra)
        return R, self._matrix(Je, self._csc_free, sp.csc_matrix, self.free.size)

    def _residual(self, P, clr, sq, old_q, jac, extra):
        Re, Je = self._element_terms(P, clr, sq, old_q, jac)
        R = np.bincount(self.mesh.tris.ravel(), weights=Re.ravel(), minlength=self.n)
        if extra is not None:
            R = R + extra
        return R, Je

    @staticmethod
    def _matrix(Je, layout, kind, n):
        pos, indices, indptr = layout
        data = scatter(np.ascontiguousarray(Je), pos, indices.size)
        return kind((data, indices, indptr), shape=(n, n))

    # ------------------------------------------------------------------
    def _factor_free(self, A: sp.csc_matrix):
        """Solve function of the SuperLU factors of the free-node system ``A`` (the
        pattern of :meth:`_assemble_free`).

        The COLAMD column ordering depends only on the sparsity pattern, fixed by the
        mesh: it is taken from the first factorisation and then applied to the columns
        before a factorisation in the natural order (the same ordering and pivoting, the
        same factors, without recomputing the ordering)."""
        if self._colamd is None:
            lu = spla.splu(A, permc_spec="COLAMD")
            inv = np.empty_like(lu.perm_c)
            inv[lu.perm_c] = np.arange(inv.size)
            self._colamd = inv
            return lu.solve
        cols = self._colamd
        lu = spla.splu(A[:, cols], permc_spec="NATURAL")

        def solve(b):
            y = lu.solve(b)
            x = np.empty_like(y)
            x[cols] = y
            return x
        return solve

    def _solve_linear(self, A: sp.spmatrix, b: np.ndarray, free: bool = False) -> np.ndarray:
        """Solution of A x = b; ``free``: A is the whole free-node system."""
        if self.linear_solver == "direct":
            if free:
                return self._factor_free(A)(b)
            return spla.splu(A.tocsc(), permc_spec="COLAMD").solve(b)
        A = A.tocsr()
        if self._perm is None or self._perm.size != A.shape[0]:
            self._perm = reverse_cuthill_mckee(A, symmetric_mode=False)
        pr = self._perm
        Ap = A[pr][:, pr].tocsc()
        ilu = spla.spilu(Ap, drop_tol=1e-5, fill_factor=3)
        M = spla.LinearOperator(Ap.shape, ilu.solve)
        x, info = spla.gmres(Ap, b[pr], M=M, rtol=1e-10, atol=0.0, restart=60, maxiter=20)
        out = np.empty_like(x)
        out[pr] = x
        return out

    def solve(self, clr: FEClearance, p0: Optional[np.ndarray] = None, *, sq: float = 0.0,
              old_q=None, extra=None, tol: float = 1e-10,
              max_iter: int = 60) -> tuple[np.ndarray, NewtonStats]:
        """Newton with backtracking line search; returns (P (N,), stats).

        Converged when ‖R_free‖∞ ≤ tol·scale (scale: one element's convective plus
        squeeze residual at P ~ 1), or a full step below 1e-10 / any step below 1e-13 in
        max |δP| (round-off level).  ``p0`` the starting iterate (default ambient); its outline
        values are replaced by 1.

        The iterates stay above P_FLOOR.  With :attr:`hold_floor` a node at the floor whose
        Newton step points further down is held there and its equation left out (an active
        set, as for a cavitating film): the iteration converges on the other nodes instead
        of stalling where a coarse mesh's SUPG undershoot asks for a pressure below the
        floor; the stats count the held nodes (``pinned``) and ``residual`` is that of the
        other free nodes.  Without it such a solve stalls and is reported as not
        converged (what the refinement loop's local repair looks for)."""
        P = np.ones(self.n) if p0 is None else np.array(p0, float)
        P[self.mesh.boundary] = 1.0
        f = self.free
        R, Jf = self._assemble_free(P, clr, sq, old_q, extra=extra)
        r = R[f]
        held = np.zeros(f.size, bool)
        norm = np.linalg.norm(r)
        # residual scale: the size of one element's convective (Λ P H ∇N ~ Λ H h) and
        # squeeze (sq P H A) terms at P ~ 1
        am = float(self.area.mean())
        hbar = float(np.abs(clr.hq).mean())
        scale = max(hbar * (np.abs(self.lam_q).max() * np.sqrt(am) + sq * am), 1e-300)
        it = 0
        solves = 0
        converged = False
        hist = []
        Rn = R                     # the residual at the current iterate P
        while it < max_iter:
            it += 1
            d = -self._solve_linear(Jf, r, free=True)
            solves += 1
            if self.hold_floor:
                held = (P[f] <= P_FLOOR * (1.0 + 1e-12)) & (d < 0.0)
                if held.any():
                    keep = ~held
                    d = np.zeros(f.size)
                    d[keep] = -self._solve_linear(Jf[keep][:, keep], r[keep])
                    solves += 1
                norm = np.linalg.norm(r[~held])
            # projected step: P stays above P_FLOOR (a non-physical near-vacuum iterate
            # would stall the line search; the converged P is far above the floor)
            alpha = 1.0
            while True:
                Pn = P.copy()
                Pn[f] = np.maximum(P[f] + alpha * d, P_FLOOR)
                Rn, _ = self.assemble(Pn, clr, sq, old_q, jac=False, extra=extra)
                nn = np.linalg.norm(Rn[f][~held])
                if nn <= (1.0 - 1e-4 * alpha) * norm or alpha < 1.0 / 64:
                    break
                alpha *= 0.5
            P = Pn
            step = alpha * np.abs(d).max()
            norm = nn
            if self.trace:
                print(f"newton {it}: |R| = {nn:.3e} alpha = {alpha:.3g} |dP| = {step:.3e} "
                      f"held {int(held.sum())}")
            if np.abs(Rn[f][~held]).max() < tol * scale or step < 1e-13 \
                    or (alpha == 1.0 and step < 1e-10):
                converged = True
                break
            hist.append(norm)
            if len(hist) > STALL_WINDOW and norm > 0.5 * hist[-1 - STALL_WINDOW]:
                break          # stalled (e.g. pinned at P_FLOOR): report not converged
            R, Jf = self._assemble_free(P, clr, sq, old_q, extra=extra)
            r = R[f]
        rfin = Rn[f][~held]
        return P, NewtonStats(it, float(np.abs(rfin).max()) if rfin.size else 0.0, converged,
                              linear_solves=solves, pinned=int(held.sum()))

    def sensitivities(self, P, clr: FEClearance, dR_dq: np.ndarray, sq: float = 0.0,
                      old_q=None) -> np.ndarray:
        """dP/dq for columns of ∂R/∂q (N, k) at the solution: k extra linear solves with
        the Jacobian (the three attitude sensitivities of the inverse problem)."""
        _, A = self._assemble_free(P, clr, sq, old_q)
        f = self.free
        out = np.zeros((self.n, dR_dq.shape[1]))
        out[f] = -self._factor_free(A)(np.ascontiguousarray(dR_dq[f]))
        return out
