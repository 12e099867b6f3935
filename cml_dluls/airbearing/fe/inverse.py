"""Steady inverse problem on an FE mesh: the attitude that carries a given load (ch. 4.4).

Unknown attitude θ = (hmin, hx0, hy) (the FV solver's variables, ``docs/numerics.md`` §3).  The balance is
the dimensionless load vector of :meth:`FEBearing.load_vector`,
L(P) = ∫(P − 1)(1, x, y − yl/2) dA, against targets derived from the suspension:

    g(θ) = ( L0 − F/(p0L²),  L1 − xc·L0 − Mp/(p0L³),  L2 − yc·L0 − Mr/(p0L³) ),

F the load (N) applied at (xc, yc) (xc from the leading edge, yc from the centre line,
units of L), Mp, Mr extra pitch/roll torques (N·m) about that point.

Method 1 (:func:`solve_attitude_newton`): Newton over forward solves; the stiffness
dL/dθ = (∂L/∂P)(dP/dθ) with dP/dθ = −J⁻¹ ∂R/∂θ from three extra linear solves at the
converged Reynolds Jacobian; Broyden rank-one updates between exact stiffness
evaluations (the exact one is re-formed when a Broyden step does not halve the error).

Method 2 (:func:`solve_attitude_coupled`): the fully linearised system in (P, θ),

    [ J     R_θ ] [δP]     [R]
    [ L_P   0   ] [δθ] = − [g],

an arrowhead (bordered) sparse matrix solved by SuperLU, with a backtracking line
search on a scaled merit; one forward solve at the start gives the initial P.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...errors import NumericalError
from ..fv.clearance import Attitude
from .bearing_fe import FEBearing, FESolution


@dataclass(frozen=True)
class LoadTarget:
    """Load ``force`` (N) at (``xc``, ``yc``) (units of L; yc from the centre line) and
    extra ``pitch_torque``/``roll_torque`` (N·m) about it.

    Optional suspension angular stiffnesses (CML Air's ``usestiff``): the torques become
    pitch_torque + kp·(psa − pitch) and roll_torque + kr·(rsa − roll) with
    pitch = −hx0·h_m/L and the IDEMA roll = −hy·h_m/L (:meth:`Attitude.from_physical`;
    CML Air's ``UpdateSuspensionTorques`` signs), so the balance depends on θ explicitly
    (:meth:`explicit_jacobian`); both springs restore (virtual work of the rigid slider)."""

    force: float
    xc: float
    yc: float = 0.0
    pitch_torque: float = 0.0
    roll_torque: float = 0.0
    pitch_stiffness: float = 0.0
    roll_stiffness: float = 0.0
    psa: float = 0.0
    rsa: float = 0.0

    def _torques(self, bearing: FEBearing, theta):
        c = bearing.conditions
        pitch = -theta[1] * c.hm / c.xl
        roll = -theta[2] * c.hm / c.xl
        return (self.pitch_torque + self.pitch_stiffness * (self.psa - pitch),
                self.roll_torque + self.roll_stiffness * (self.rsa - roll))

    def balance(self, bearing: FEBearing, lv: np.ndarray, theta=(0.0, 0.0, 0.0)) -> np.ndarray:
        c = bearing.conditions
        s2 = c.p0 * c.xl * c.xl
        s3 = s2 * c.xl
        tp, tr = self._torques(bearing, theta)
        return np.array([lv[0] - self.force / s2,
                         lv[1] - self.xc * lv[0] - tp / s3,
                         lv[2] - self.yc * lv[0] - tr / s3])

    def explicit_jacobian(self, bearing: FEBearing) -> np.ndarray:
        """∂g/∂θ at fixed pressure (the suspension stiffness terms)."""
        c = bearing.conditions
        s3 = c.p0 * c.xl ** 3
        k = np.zeros((3, 3))
        k[1, 1] = -self.pitch_stiffness * c.hm / c.xl / s3
        k[2, 2] = -self.roll_stiffness * c.hm / c.xl / s3
        return k

    def balance_matrix(self) -> np.ndarray:
        """d g / d L (constant)."""
        return np.array([[1.0, 0.0, 0.0], [-self.xc, 1.0, 0.0], [-self.yc, 0.0, 1.0]])

    def error(self, bearing: FEBearing, g: np.ndarray) -> float:
        """CML Air-style relative error Σ|g_i| / (F/(p0L²))."""
        c = bearing.conditions
        return float(np.abs(g).sum() / (self.force / (c.p0 * c.xl * c.xl)))


@dataclass
class InverseResult:
    solution: FESolution
    theta: np.ndarray
    error: float
    iterations: int
    forward_solves: int
    stiffness: np.ndarray          # d g / d θ at the answer


def _theta(att: Attitude) -> np.ndarray:
    return np.array([att.hmin, att.hx0, att.hy])


def solve_attitude_newton(bearing: FEBearing, target: LoadTarget, start: Attitude,
                          p_guess: Optional[np.ndarray] = None, tol: float = 1e-5,
                          max_iter: int = 40) -> InverseResult:
    """Method 1: Newton/Broyden over forward solves (see module docstring)."""
    th = _theta(start)
    # a start whose forward solve fails (crash, or a film too thin for the mesh) is
    # raised by 0.2 h_m until it solves, as CML Air's ``fullmult`` does for a crash
    nsolve = 0
    for _ in range(50):
        att0 = Attitude(*th)
        if not bearing.clearance(att0).crash:
            sol = bearing.solve(att0, p_guess)
            nsolve += 1
            if sol.stats.converged:
                break
        th[0] += 0.2
    else:
        raise NumericalError("FE inverse: no starting attitude with a converged film")
    g = target.balance(bearing, bearing.load_vector(sol.p), th)
    err = target.error(bearing, g)
    B = target.balance_matrix()
    E = target.explicit_jacobian(bearing)
    K = B @ bearing.load_stiffness(sol) + E
    exact = True
    it = 0
    while err > tol and it < max_iter:
        it += 1
        found = False
        while not found:
            step = -np.linalg.solve(K, g)
            # trust limit: at most half the spacing, 5 h_m-units of slope per step
            lim = np.array([0.5 * max(th[0], 0.2), 5.0, 5.0])
            step /= max(1.0, float(np.max(np.abs(step) / lim)))
            lam = 1.0
            for _ in range(10):
                tn = th + lam * step
                att = Attitude(*tn)
                if not bearing.clearance(att).crash:
                    sn = bearing.solve(att, sol.p)
                    nsolve += 1
                    gn = target.balance(bearing, bearing.load_vector(sn.p), tn)
                    en = target.error(bearing, gn)
                    if sn.stats.converged and en < err:
                        found = True
                        break
                lam *= 0.5
            if not found:
                if exact:
                    raise NumericalError(f"FE inverse: line search failed at error {err:.3e}")
                K = B @ bearing.load_stiffness(sol) + E        # stale Broyden matrix: re-form
                exact = True
        s = tn - th
        if en < 0.5 * err:
            K = K + np.outer(gn - g - K @ s, s) / float(s @ s)     # Broyden
            exact = False
        else:
            K = B @ bearing.load_stiffness(sn) + E                     # exact: 3 extra solves
            exact = True
        th, sol, g, err = tn, sn, gn, en
    if err > tol:
        raise NumericalError(f"FE inverse: not converged in {max_iter} iterations ({err:.3e})")
    return InverseResult(sol, th, err, it, nsolve, B @ bearing.load_stiffness(sol) + E)


def solve_attitude_coupled(bearing: FEBearing, target: LoadTarget, start: Attitude,
                           p_guess: Optional[np.ndarray] = None, tol: float = 1e-5,
                           max_iter: int = 40, trace: bool = False) -> InverseResult:
    """Method 2: Newton on the fully linearised arrowhead system in (P, θ)."""
    solver = bearing.solver
    f = solver.free
    nf = f.size
    B = target.balance_matrix()
    LP = B @ bearing.load_gradient()[:, f]                # (3, nf)
    sol = bearing.solve(start, p_guess)
    P = sol.p.copy()
    th = _theta(start)
    E = target.explicit_jacobian(bearing)
    g = target.balance(bearing, bearing.load_vector(P), th)
    err = target.error(bearing, g)
    gscale = target.force / (bearing.conditions.p0 * bearing.conditions.xl ** 2)

    clr = bearing.clearance(Attitude(*th))
    R, J = solver.assemble(P, clr)
    # merit: the larger of the diagonally scaled Reynolds residual (a pressure change) and
    # the relative load error, both dimensionless
    dscale = np.abs(J.diagonal()[f])
    dscale = np.where(dscale > 0, dscale, 1.0)

    def merit(Pv, clr, gv):
        r = solver.assemble(Pv, clr, jac=False)[0][f]
        return max(float(np.abs(r / dscale).max()), target.error(bearing, gv))

    it = 0
    while it < max_iter:
        r = R[f]
        rn = float(np.abs(r).max())
        if err <= tol and float(np.abs(r / dscale).max()) < 1e-10:
            break
        it += 1
        Rth = bearing.attitude_derivative_of_residual(P, Attitude(*th))[f]   # (nf, 3)
        A = sp.bmat([[J[f][:, f], sp.csr_matrix(Rth)],
                     [sp.csr_matrix(LP), sp.csr_matrix(E)]], format="csc")
        d = -spla.splu(A, permc_spec="COLAMD").solve(np.concatenate([r, g]))
        dP, dth = d[:nf], d[nf:]
        lim = np.array([0.5 * max(th[0], 0.2), 5.0, 5.0])
        sc = max(1.0, float(np.max(np.abs(dth) / lim)))
        m0 = merit(P, clr, g)
        lam = 1.0 / sc
        for _ in range(10):
            Pn = P.copy()
            Pn[f] = np.maximum(P[f] + lam * dP, 1e-2)
            tn = th + lam * dth
            cn = bearing.clearance(Attitude(*tn))
            gn = target.balance(bearing, bearing.load_vector(Pn), tn)
            if not cn.crash and merit(Pn, cn, gn) < m0:
                break
            lam *= 0.5
        else:
            raise NumericalError("FE inverse (coupled): line search failed")
        P, th, clr, g = Pn, tn, cn, gn
        err = target.error(bearing, g)
        if trace:
            print(f"coupled {it}: lam {lam:.3g} err {err:.3e} |R| {rn:.3e} theta {th}")
        R, J = solver.assemble(P, clr)
    att = Attitude(*th)
    clr = bearing.clearance(att)
    from ..fv.solver_newton import NewtonStats
    st = NewtonStats(it, float(np.abs(R[f]).max()), True, linear_solves=it)
    sol = FESolution(att, P, clr, bearing.forces(P, clr), st)
    if err > tol:
        raise NumericalError(f"FE inverse (coupled): not converged ({err:.3e})")
    return InverseResult(sol, th, err, it, 1, B @ bearing.load_stiffness(sol) + E)
