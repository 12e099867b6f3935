"""Transient FE air bearing coupled to a rigid slider on its suspension (ch. 5.3-5.4).

Generalised coordinates are the air-bearing attitude θ = (hmin, hx0, hy) (units of h_m,
``docs/numerics.md`` §3).  The rigid slider of mass m and pitch/roll inertias Ip, Ir (about the pivot
(xg, yl/2)) has the physical coordinates z = h_m(hmin − hx0(1 − xg)) (spacing at the
pivot), pitch α = −hx0·h_m/L and IDEMA roll β = −hy·h_m/L, so its mass matrix in θ is
M = Tᵀ diag(m, Ip, Ir) T with T = ∂(z, α, β)/∂θ.  Generalised forces from virtual work:

    Q = p0 L² h_m (L0, −(L0 − L1), L2)            air bearing (load vector L of P)
      − F0 h_m (1, −(1 − xc), yc)                   gram load at (xc, yc)
      − kp (α − psa) ∂α/∂θ − kr (β − rsa) ∂β/∂θ     suspension pitch/roll springs.

Q = 0 is exactly the :class:`~.inverse.LoadTarget` balance with the same springs.

Time integration (:func:`simulate`): the air bearing by the trapezoidal rule
(:meth:`FEBearing.step`), the slider by the trapezoidal (average-acceleration Newmark)
rule; each step is a Newton iteration on θ^{n+1} whose Jacobian 4M/Δt² − ∂Q/∂θ uses the
algorithmic stiffness of the air-bearing step (three extra solves, dissertation section 5.3.11).

Linearised model (:func:`linear_modes`): the FE air bearing linearised about the steady
state, (σ/ω0)·M_P·δṖ + J·δP + R_θ·δθ + D_θ·δθ̇ = 0, coupled to M·δθ̈ = A·L_P·δP + S·δθ;
the complex eigenvalues nearest to the quasi-static estimate (and to extra ``shifts``)
are found by shift-invert Arnoldi on the (N + 6)-dimensional first-order system.  Besides
the lightly damped slider modes the film has its own ladder of modes (ζ ≈ 0.4 on TFC3);
when the quasi-static estimate falls among them (TFC3 pitch) the slider mode is the least
damped eigenvalue of a scan (benchmarks/bench_fe_vibration.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ...errors import NumericalError
from ..fv.clearance import Attitude
from .bearing_fe import FEBearing, FESolution
from .inverse import LoadTarget
from .reynolds import GAUSS_B


@dataclass(frozen=True)
class RigidSlider:
    """Slider mass (kg), inertias (kg m²), pivot ``xg`` (units of L), gram load ``f0`` (N)
    at (``xc``, ``yc``) (yc from the centre line), pitch/roll springs (N m/rad) with their
    static angles; ``dofs`` which of (hmin, hx0, hy) move (the others are held)."""

    mass: float
    ip: float
    ir: float
    xg: float
    f0: float
    xc: float
    yc: float = 0.0
    kp: float = 0.0
    kr: float = 0.0
    psa: float = 0.0
    rsa: float = 0.0
    dofs: tuple = (True, True, True)
    pitch_torque: float = 0.0   #: constant suspension torques (N m), LoadTarget signs
    roll_torque: float = 0.0

    def tmap(self, hm: float, xl: float) -> np.ndarray:
        return hm * np.array([[1.0, -(1.0 - self.xg), 0.0],
                              [0.0, -1.0 / xl, 0.0],
                              [0.0, 0.0, -1.0 / xl]])

    def mass_matrix(self, hm, xl):
        t = self.tmap(hm, xl)
        return t.T @ np.diag([self.mass, self.ip, self.ir]) @ t

    def target(self) -> LoadTarget:
        """The static balance Q = 0 as a :class:`LoadTarget`."""
        return LoadTarget(self.f0, self.xc, self.yc, self.pitch_torque, self.roll_torque,
                          self.kp, self.kr, self.psa, self.rsa)

    def spring(self, hm, xl):
        """(S, q0): spring part of Q = S θ + q0 (S constant)."""
        da = np.array([0.0, -hm / xl, 0.0])
        db = np.array([0.0, 0.0, -hm / xl])
        s = -self.kp * np.outer(da, da) - self.kr * np.outer(db, db)
        q0 = ((self.kp * self.psa + self.pitch_torque) * da
              + (self.kr * self.rsa + self.roll_torque) * db)
        return s, q0


def _air_matrix(b: FEBearing) -> np.ndarray:
    c = b.conditions
    return c.p0 * c.xl * c.xl * c.hm * np.array([[1.0, 0.0, 0.0], [-1.0, 1.0, 0.0],
                                                  [0.0, 0.0, 1.0]])


def generalized_force(b: FEBearing, s: RigidSlider, theta, lv) -> np.ndarray:
    c = b.conditions
    sm, q0 = s.spring(c.hm, c.xl)
    load = -s.f0 * c.hm * np.array([1.0, -(1.0 - s.xc), s.yc])
    return _air_matrix(b) @ lv + load + sm @ theta + q0


@dataclass
class Trajectory:
    t: np.ndarray
    theta: np.ndarray
    force: np.ndarray
    newton: list = field(default_factory=list)


def simulate(b: FEBearing, s: RigidSlider, start: FESolution, theta0: np.ndarray, dt: float,
             nsteps: int, omega0: float, method: str = "trapezoidal", tol: float = 1e-10,
             max_newton: int = 12) -> Trajectory:
    """Free motion from the attitude ``theta0`` (at rest) with the air film of ``start``
    (e.g. the steady pressure of the unperturbed state)."""
    c = b.conditions
    M = s.mass_matrix(c.hm, c.xl)
    mask = np.array(s.dofs, bool)
    A = _air_matrix(b)
    sm, _ = s.spring(c.hm, c.xl)
    th = np.array(theta0, float)
    v = np.zeros(3)
    # initial acceleration from the film of ``start`` at the perturbed attitude (P frozen)
    lv = b.load_vector(start.p)
    q = generalized_force(b, s, th, lv)
    a = np.zeros(3)
    a[mask] = np.linalg.solve(M[np.ix_(mask, mask)], q[mask])
    prev = start
    ts, ths, fs, its = [0.0], [th.copy()], [start.forces.f], []
    for n in range(nsteps):
        pred = th + dt * v + 0.25 * dt * dt * a            # a^{n+1} = a^n guess
        x = np.where(mask, pred, th)
        sol = None
        for k in range(max_newton):
            sol = b.step(Attitude(*x), dt, prev, omega0, p_guess=None if sol is None else sol.p,
                         method=method, tol=tol)
            if not sol.stats.converged:
                raise NumericalError("FE transient: Reynolds step did not converge",
                                     time=(n + 1) * dt, step=n + 1)
            lv = b.load_vector(sol.p)
            an = 4.0 / (dt * dt) * (x - th - dt * v) - a
            g = M @ an - generalized_force(b, s, x, lv)
            scale = max(np.abs(M @ a).max(), s.f0 * c.hm)
            if np.abs(g[mask]).max() < 1e-9 * scale:
                break
            K = 4.0 / (dt * dt) * M - (A @ b.load_stiffness(sol) + sm)
            dx = np.zeros(3)
            dx[mask] = -np.linalg.solve(K[np.ix_(mask, mask)], g[mask])
            x = x + dx
        else:
            raise NumericalError("FE transient: slider Newton did not converge",
                                 time=(n + 1) * dt, step=n + 1)
        its.append(k)
        an = 4.0 / (dt * dt) * (x - th - dt * v) - a
        an[~mask] = 0.0
        v = v + 0.5 * dt * (a + an)
        a = an
        th = x
        prev = sol
        ts.append((n + 1) * dt)
        ths.append(th.copy())
        fs.append(sol.forces.f)
    return Trajectory(np.array(ts), np.array(ths), np.array(fs), its)


def linear_modes(b: FEBearing, s: RigidSlider, sol: FESolution, omega0: float, k: int = 4,
                 shifts=()):
    """Eigenvalues λ (1/s) of the linearised air-bearing/slider system nearest to the
    quasi-static estimates i·ω (ω² the eigenvalues of M⁻¹K_static).

    Returns (slider modes, one per estimate, ω estimates (rad/s), all eigenvalues found
    with Im λ > 0); ``shifts`` extra frequencies (rad/s) to search around."""
    c = b.conditions
    solver = b.solver
    f = solver.free
    nf = f.size
    mask = np.array(s.dofs, bool)
    nd = int(mask.sum())
    M = s.mass_matrix(c.hm, c.xl)[np.ix_(mask, mask)]
    A = _air_matrix(b)
    sm, _ = s.spring(c.hm, c.xl)
    sig = b.squeeze_number(omega0) / omega0
    P = sol.p
    clr = sol.clearance
    _, J = solver.assemble(P, clr)
    Jf = J[f][:, f]
    # mass matrix of the squeeze term per unit sq: ∂/∂P of sq(PH − old) (Galerkin + SUPG)
    pq = P[b.mesh.tris] @ GAUSS_B.T
    _, Js = solver.assemble(P, clr, 1.0, pq * clr.hq)
    MP = (Js - solver.assemble(P, clr, 0.0, None)[1])[f][:, f] * sig
    Rth = b.attitude_derivative_of_residual(P, sol.attitude)[f][:, mask]
    dhq = b._dh_dtheta_q()
    D = np.zeros((nf, 3))
    r0, _ = solver.assemble(P, clr, 0.0, None, jac=False)
    for j in range(3):
        r, _ = solver.assemble(P, clr, sig, pq * clr.hq - pq * dhq[j], jac=False)
        D[:, j] = (r - r0)[f]
    D = D[:, mask]
    LP = (A @ b.load_gradient()[:, f])[mask]
    S = sm[np.ix_(mask, mask)]
    Z = sp.csr_matrix
    Amat = sp.bmat([[-Jf, Z(-Rth), Z(-D)],
                    [None, Z((nd, nd)), sp.identity(nd)],
                    [Z(LP), Z(S), Z((nd, nd))]], format="csc")
    Bmat = sp.bmat([[MP, None, None], [None, sp.identity(nd), None],
                    [None, None, Z(M)]], format="csc")
    # quasi-static estimate
    Kst = -(A @ b.load_stiffness(sol) + sm)[np.ix_(mask, mask)]
    w2 = np.linalg.eigvals(np.linalg.solve(M, Kst))
    out = []
    for w in list(np.sqrt(np.abs(w2.real))) + list(shifts):
        shift = 1j * w
        lu = spla.splu((Amat - shift * Bmat).astype(complex).tocsc())
        op = spla.LinearOperator(Amat.shape, matvec=lambda x: lu.solve(Bmat @ x),
                                 dtype=complex)
        nu = spla.eigs(op, k=min(k, Amat.shape[0] - 2), which="LM",
                       return_eigenvectors=False)
        lam = shift + 1.0 / nu
        out.extend(lam[np.argsort(np.abs(lam - shift))][:2])
    lam = np.array(out)
    lam = lam[np.imag(lam) > 0]
    lam = np.unique(np.round(lam, 6))
    w = np.sqrt(np.abs(w2.real))
    # the slider modes: for each quasi-static estimate the nearest eigenvalue (the others
    # are the heavily damped modes of the air film itself)
    slider = np.array([lam[np.argmin(np.abs(lam - 1j * wk))] for wk in w])
    return slider, w, lam


def dominant_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """Frequency (Hz) of an oscillating record from the mean spacing of its upward
    zero crossings about the final mean (linear interpolation between samples)."""
    y = y - np.mean(y[len(y) // 2:])
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if up.size < 2:
        raise ValueError("fewer than two upward zero crossings")
    tc = t[up] - y[up] * (t[up + 1] - t[up]) / (y[up + 1] - y[up])
    return 1.0 / float(np.mean(np.diff(tc)))
