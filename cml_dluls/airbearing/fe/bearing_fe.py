"""Finite-element air bearing: geometry sampling, forces and the steady solve on one mesh.

:class:`FEBearing` ties a :class:`~.mesh.FEMesh` to the slider geometry
(:func:`cml_dluls.geometry.recess.point_recess` at the Gauss points and nodes), the
operating point (:class:`~cml_dluls.airbearing.bearing.BearingConditions`, the same
bearing-number formula as the FV solver: Λx is affine in y and Λy affine in x, so they
are reconstructed exactly from :func:`calc_bearing_number` at two x and two y values) and
the shared flow-factor model.  The clearance plane is that of the FV solver
(docs/numerics.md §3): H = recess + hmin − hx0·(1 − x) + hy·(y − yl/2) (+ optional floor).

Forces follow ``calc_ABS_force`` (docs/numerics.md §8.1) with the element integrals
instead of the midpoint rule: f = p0 L² ∫(P − 1) dA (N), centres xf (from the leading
edge) and yf (from the centre line) in units of L, positive/negative parts in kgf as
:class:`~cml_dluls.airbearing.forces.ABSForces` holds them.  The integrand is quadratic
on each element and the 3-point Gauss rule integrates it exactly.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ...geometry.rails import SliderGeometry
from ...geometry.recess import point_recess
from ..bearing import BearingConditions, calc_bearing_number, squeeze_number
from ..flow_factors import FlowModel
from ..forces import G_LEGACY, ABSForces, shear_moments
from ..types import Attitude
from ..fv.solver_newton import NewtonStats
from .mesh import FEMesh
from .reynolds import GAUSS_B, FEClearance, FEReynolds


def bearing_numbers_at(points: np.ndarray, c: BearingConditions) -> np.ndarray:
    """(…, 2) bearing numbers (Λx, Λy) at points (…, 2) from :func:`calc_bearing_number`.

    Λx depends on y only and Λy on x only (rigid rotation + actuator velocity,
    docs/numerics.md §7.1), so two nodes per direction determine them exactly."""
    bn = calc_bearing_number(np.array([0.0, 1.0]), np.array([0.0, 1.0]), c)
    bx0, bx1 = bn.bx[0, 0], bn.bx[0, 1]
    by0, by1 = bn.by[0, 0], bn.by[1, 0]
    x = points[..., 0]
    y = points[..., 1]
    return np.stack([bx0 + (bx1 - bx0) * y, by0 + (by1 - by0) * x], axis=-1)


@dataclass
class FESolution:
    """One steady FE solution: nodal pressure P, clearance, forces, Newton statistics."""

    attitude: Attitude
    p: np.ndarray
    clearance: FEClearance
    forces: ABSForces
    stats: NewtonStats
    #: (sq, old_q) of the time step that produced it (None: steady)
    step_terms: Optional[tuple] = None
    #: the old-level residual of a trapezoidal step (None otherwise)
    extra: Optional[np.ndarray] = None
    #: the film's floor term (Gauss points, nodes) and crash clamp (below, to) it was solved
    #: with (None: smooth disk, no clamp)
    floor: Optional[tuple] = None
    clamp: Optional[tuple] = None


class FEBearing:
    """Steady FE air bearing on a fixed mesh (see module docstring).

    ``recess_fn`` an optional callable (x, y → recess in units of h_m) instead of the
    slider geometry's; ``hold_floor`` the Reynolds solver's active set at its pressure
    floor (:meth:`.reynolds.FEReynolds.solve`); ``zg`` the pivot's height above the air-bearing
    surface (units of L), the lever of the shear force's pitch and roll moments."""

    def __init__(self, mesh: FEMesh, geom: Optional[SliderGeometry], conditions: BearingConditions,
                 flow: FlowModel, *, supg: bool = True, linear_solver: str = "direct",
                 recess_fn: Optional[Callable] = None, hold_floor: bool = False,
                 zg: float = 0.0):
        self.mesh = mesh
        self.geom = geom
        self.conditions = conditions
        self.flow = flow
        c = conditions
        self.yl = c.yl
        self.zg = float(zg)
        lam_q = None
        self.solver = None
        xq = None
        # the Gauss points: the same as the solver computes (kept in one place)
        p = mesh.nodes[mesh.tris]
        xq = np.einsum("qj,ejd->eqd", GAUSS_B, p)
        lam_q = bearing_numbers_at(xq, c)
        self.solver = FEReynolds(mesh, flow, lam_q, supg=supg, linear_solver=linear_solver,
                                 hold_floor=hold_floor)
        if recess_fn is None:
            if geom is None:
                recess_fn = lambda x, y: np.zeros(np.broadcast(x, y).shape)  # noqa: E731
            else:
                recess_fn = lambda x, y: point_recess(geom, x, y)  # noqa: E731
        self.recess_q = recess_fn(xq[..., 0], xq[..., 1])
        self.recess_nodes = recess_fn(mesh.nodes[:, 0], mesh.nodes[:, 1])
        self.xq = xq

    def set_conditions(self, conditions: BearingConditions) -> None:
        """New operating point (disk speed, actuator motion): new bearing numbers."""
        self.conditions = conditions
        s = self.solver
        s.lam_q = bearing_numbers_at(self.xq, conditions)
        s.lam_n = np.einsum("eqd,eid->eqi", s.lam_q, s.grad)

    # ------------------------------------------------------------------
    def plane(self, att: Attitude, x, y):
        return (att.hmin - att.hx0 * (1.0 - x)) + att.hy * (y - 0.5 * self.yl)

    def clearance(self, att: Attitude, floor=None) -> FEClearance:
        """Film clearance for ``att``; ``floor`` optional ``(at Gauss points (M, 3), at
        nodes (N,))`` of hfloor − hsad (units of h_m), added to the recess and the plane as
        the FV clearance adds it at its nodes (docs/numerics.md §4.5)."""
        pq = self.plane(att, self.xq[..., 0], self.xq[..., 1])
        hn = self.recess_nodes + self.plane(att, self.mesh.nodes[:, 0], self.mesh.nodes[:, 1])
        if floor is None:
            return self.solver.clearance_from_recess(self.recess_q, pq, hn)
        fq, fn = floor
        return self.solver.clearance_from_recess(self.recess_q + fq, pq, hn + fn)

    def clamp_crashed(self, clr: FEClearance, below: float, to: float) -> FEClearance:
        """Every Gauss-point and nodal clearance below ``below`` set to ``to`` (units of
        h_m): the FE film of a crashed step, as the FV clamp removes the film where the
        slider touches the disk (docs/numerics.md §12.3)."""
        hq = np.where(clr.hq < below, to, clr.hq)
        hn = np.where(clr.h_nodes < below, to, clr.h_nodes)
        return self.solver.clearance_from_recess(hq, np.zeros_like(hq), hn)

    def film(self, att: Attitude, floor=None, clamp=None) -> FEClearance:
        """:meth:`clearance` with ``floor``, clamped by ``clamp`` = (below, to) if given."""
        clr = self.clearance(att, floor)
        return clr if clamp is None else self.clamp_crashed(clr, *clamp)

    def solve(self, att: Attitude, p_guess: Optional[np.ndarray] = None, tol: float = 1e-10,
              *, floor=None, clamp=None) -> FESolution:
        clr = self.film(att, floor, clamp)
        P, st = self.solver.solve(clr, p_guess, tol=tol)
        return FESolution(att, P, clr, self.forces(P, clr), st, floor=floor, clamp=clamp)

    def forces(self, P: np.ndarray, clr: FEClearance) -> ABSForces:
        """Force, centres, positive/negative parts, Couette shear and its moments about the
        pivot at height ``zg`` (docs/numerics.md §8.1)."""
        c = self.conditions
        w = self.solver.w[:, None]
        pq = P[self.mesh.tris] @ GAUSS_B.T
        a = (pq - 1.0) * w
        xq = self.xq[..., 0]
        yr = self.xq[..., 1] - 0.5 * c.yl
        p0xl = c.p0 * c.xl * c.xl / G_LEGACY
        fl = float(a.sum())
        pos = a > 0
        ap = np.where(pos, a, 0.0)
        an = np.where(pos, 0.0, a)
        fp = max(float(ap.sum()), 1e-14)
        fn = min(float(an.sum()), -1e-14)
        f = fl * p0xl * G_LEGACY
        flx = fl if fl != 0.0 else 1e-300
        # Couette shear with the dissertation's (corrected) lever y − yl/2 and μ = amu
        bn = calc_bearing_number(np.array([0.0]), np.array([0.0]), c)
        ssk, csk = np.sin(bn.ske), np.cos(bn.ske)
        tau = c.amu * c.omega * bn.ra / (np.maximum(clr.hq, 1e-12) * c.hm) * w * c.xl * c.xl
        fshear = float(tau.sum())
        zshear = float((tau * (csk * yr * c.xl + ssk * (xq - 0.5) * c.xl)).sum())
        tshear, rshear = shear_moments(fshear, csk, ssk, self.zg, c.xl)
        return ABSForces(tshear=tshear, rshear=rshear, f=f, xf=float((a * xq).sum()) / flx, yf=float((a * yr).sum()) / flx,
                         fp=fp * p0xl, xp=float((ap * xq).sum()) / fp,
                         yp=float((ap * yr).sum()) / fp, fn=fn * p0xl,
                         xn=float((an * xq).sum()) / fn, yn=float((an * yr).sum()) / fn,
                         fl=fl, fshear=fshear, zshear=zshear)

    def load_vector(self, P: np.ndarray) -> np.ndarray:
        """(F, M_pitch, M_roll) dimensionless integrals ∫(P−1)(1, x, y − yl/2) dA."""
        w = self.solver.w[:, None]
        a = (P[self.mesh.tris] @ GAUSS_B.T - 1.0) * w
        return np.array([a.sum(), (a * self.xq[..., 0]).sum(),
                         (a * (self.xq[..., 1] - 0.5 * self.yl)).sum()])

    def load_gradient(self) -> np.ndarray:
        """(3, N) derivative of :meth:`load_vector` with respect to the nodal P."""
        w = self.solver.w[:, None]
        out = np.zeros((3, self.mesh.n_nodes))
        for k, fac in enumerate((np.ones_like(self.xq[..., 0]), self.xq[..., 0],
                                 self.xq[..., 1] - 0.5 * self.yl)):
            contrib = (w * fac) @ GAUSS_B                  # (M, 3): Σ_q w f_q B[q, j]
            out[k] = np.bincount(self.mesh.tris.ravel(), weights=contrib.ravel(),
                                 minlength=self.mesh.n_nodes)
        return out

    def attitude_derivative_of_residual(self, P, att: Attitude, eps: float = 1e-4,
                                        sq: float = 0.0, old_q=None, floor=None,
                                        clamp=None) -> np.ndarray:
        """(N, 3) ∂R/∂(hmin, hx0, hy) at fixed P (central differences of the residual in
        the clearance: the residual is smooth in H); ``sq``/``old_q`` the time-step terms,
        ``floor``/``clamp`` those of the film (:meth:`film`)."""
        out = np.zeros((self.mesh.n_nodes, 3))
        base = np.array([att.hmin, att.hx0, att.hy])
        for k in range(3):
            d = np.zeros(3)
            d[k] = eps
            rp, _ = self.solver.assemble(P, self.film(Attitude(*(base + d)), floor, clamp), sq,
                                         old_q, jac=False)
            rm, _ = self.solver.assemble(P, self.film(Attitude(*(base - d)), floor, clamp), sq,
                                         old_q, jac=False)
            out[:, k] = (rp - rm) / (2 * eps)
        return out

    def load_stiffness(self, sol: FESolution) -> np.ndarray:
        """3×3 d(load_vector)/d(hmin, hx0, hy) from three extra linear solves.

        For a solution of :meth:`step` this is the *algorithmic* stiffness of the time
        step (section 5.3.11): the derivative of the step's load with respect to the
        attitude at the new level, the old level held fixed (the squeeze term included)."""
        sq, old_q = (sol.step_terms if sol.step_terms is not None else (0.0, None))
        dr = self.attitude_derivative_of_residual(sol.p, sol.attitude, sq=sq, old_q=old_q,
                                                  floor=sol.floor, clamp=sol.clamp)
        dp = self.solver.sensitivities(sol.p, sol.clearance, dr, sq, old_q)
        return self.load_gradient() @ dp

    def damping(self, sol: FESolution, omega0: float) -> np.ndarray:
        """3×3 d(load_vector)/d(θ̇) (1/s → s) of the linearised air bearing at a steady
        solution (section 5.3.10): the squeeze term (σ/ω0)·P·∂H/∂θ·θ̇ as a right-hand
        side, three extra solves with the steady Jacobian."""
        sig = self.squeeze_number(omega0) / omega0
        dhq = self._dh_dtheta_q()
        P = sol.p
        pq = P[self.mesh.tris] @ GAUSS_B.T
        base, _ = self.solver.assemble(P, sol.clearance, 0.0, None, jac=False)
        rhs = np.zeros((self.mesh.n_nodes, 3))
        for k in range(3):
            old = pq * sol.clearance.hq - pq * dhq[k]
            r, _ = self.solver.assemble(P, sol.clearance, sig, old, jac=False)
            rhs[:, k] = r - base
        dp = self.solver.sensitivities(P, sol.clearance, rhs)
        return self.load_gradient() @ dp

    def _dh_dtheta_q(self):
        x = self.xq[..., 0]
        y = self.xq[..., 1]
        return (np.ones_like(x), -(1.0 - x), y - 0.5 * self.yl)

    def squeeze_number(self, omega0: float) -> float:
        """σ of :func:`~cml_dluls.airbearing.bearing.squeeze_number` at this operating point."""
        c = self.conditions
        return squeeze_number(c.amu, omega0, c.xl, c.p0, c.hm)

    def step(self, att: Attitude, dt: float, previous: FESolution, omega0: float,
             p_guess: Optional[np.ndarray] = None, method: str = "trapezoidal",
             tol: float = 1e-10, *, floor=None, clamp=None) -> FESolution:
        """One time step of length ``dt`` (s) from ``previous`` (section 5.3).

        ``method``: ``"trapezoidal"`` (the dissertation's rule: the spatial residual
        averaged over the two levels, second order) or ``"euler"`` (backward Euler, as
        the FV solver).  The squeeze term is σ/ω0·∂(PH)/∂t with σ of
        :meth:`squeeze_number`.  ``floor``/``clamp``: the new level's film (:meth:`film`).

        A step whose film is clamped at either level (``clamp`` here or ``previous.clamp``,
        a crashed step) is a backward-Euler step whatever ``method``: the clamp changes the
        clearance discontinuously, and the residual of a clamped old level, which the
        trapezoidal rule carries into the new level as the old rate, is no rate of the
        film; carried over, it puts a spurious load on the slider when the film is released
        (docs/numerics.md §20).  Backward Euler uses only the old PH."""
        if method not in ("trapezoidal", "euler"):
            raise ValueError(f"unknown time rule {method!r}")
        if clamp is not None or previous.clamp is not None:
            method = "euler"
        clr = self.film(att, floor, clamp)
        sig = self.squeeze_number(omega0) / omega0
        pq_old = previous.p[self.mesh.tris] @ GAUSS_B.T
        old_q = pq_old * previous.clearance.hq
        if method == "trapezoidal":
            sq = 2.0 * sig / dt
            extra, _ = self.solver.assemble(previous.p, previous.clearance, jac=False)
        else:
            sq = sig / dt
            extra = None
        P, st = self.solver.solve(clr, previous.p if p_guess is None else p_guess, sq=sq,
                                  old_q=old_q, extra=extra, tol=tol)
        out = FESolution(att, P, clr, self.forces(P, clr), st, floor=floor, clamp=clamp)
        out.step_terms = (sq, old_q)
        out.extra = extra
        return out
