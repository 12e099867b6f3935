"""Steady flying attitude of a CML Air case (rail.dat + run.dat), docs/numerics.md §18.2.1.

Method (the dissertation's inverse problem, chapter 4): Newton's method on the coupled
system of the Reynolds residual R(P, theta) = 0 and the force/moment balance
g(P, theta) = (f - f0, xf - xfs, yf - yfs) = 0, theta = (hmin, hx0, hy) (CML Air's
variables: trailing-edge-centre height in hm units, hx0 = -pitch L/hm, hy = roll L/hm).
Each step factorises the Reynolds Jacobian J once; J^-1 R and the three columns
J^-1 dR/dtheta (three extra back-substitutions) give the bordered-system step and the
exact air-bearing stiffness K = dg/dtheta of the discrete problem (plus the explicit
theta-dependence of IMF, shear and suspension-torque terms, by differences at fixed P).
Chord steps reuse the factors while they cut the merit ak/akmax + err/emax fourfold; a
step is halved (up to 10 times) until the merit decreases and the trial attitude does
not crash.  Converged when CML Air's err = (|df| + |dxf| + |dyf|) / f0 < emax/10 and
CML Air's Reynolds measure ak < akmax/10 (tighter than CML Air's own criterion).
:func:`solve_attitude_nested` is the CML Air-style alternative (Reynolds solve per
attitude, forward-difference Jacobian, Broyden updates, step halvings), kept as the
benchmark reference and a cross-check.

With ``iadpt`` the grid is adapted as CML Air does (:func:`adaptive_steady`, the
adaptation itself in :mod:`.grid`).

Decision: the search path is not CML Air's (docs/numerics.md §18.1 item 16: only the
converged answer matters, unique to within emax); the answer is converged to emax/10.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import InputError, NumericalError, log
from ...geometry.cmlair import cmlair_node_recess
from ...geometry.recess import point_recess
from ..steady_types import SteadyState, cmlair_stiffness, stiffness_si
from .grid import LEVELS_PER_ADAPTATION, cmlair_adapt
from .problem import CMLAirProblem, cmlair_problem

__all__ = ["AttitudeSolution", "solve_attitude", "solve_attitude_nested", "adaptive_steady",
           "steady_from_run_dat"]


@dataclass
class AttitudeSolution:
    theta: np.ndarray
    p: np.ndarray
    forces: object
    jac: np.ndarray       # d(f, xf, yf)/d(hmin, hx0, hy) (CML Air units)
    error: float
    iterations: int
    ak: float


class _Coupled:
    """Newton on the coupled system R(P, theta) = 0, g(P, theta) = 0 (bordered system).

    R the Reynolds residual (interior nodes), g = (f - f0, xf - xfs, yf - yfs) the load
    balance.  With a = J^-1 R and B = J^-1 dR/dtheta (one factorisation of the
    Reynolds Jacobian J, four back-substitutions), the Newton step is
    dtheta = -(G_theta - G_P B)^-1 (g - G_P a), dP = -a - B dtheta, where G_P v is
    evaluated as g(P + v) - g(P) (the forces are affine in P) and G_theta at fixed P
    by differences of the explicit terms (IMF, shear, suspension torques).
    K = G_theta - G_P B is the exact stiffness of the discrete problem.
    """

    EPS_THETA = 1.0e-6

    def __init__(self, prob: "CMLAirProblem"):
        self.prob = prob
        self.s = prob.solver
        self.lu = None

    def balance(self, p, theta):
        fr = self.prob.forces(p, theta)
        f0, xfs, yfs, _, _ = self.prob.targets(theta)
        return fr, np.array([fr.f - f0, fr.xf - xfs, fr.yf - yfs])

    def state(self, p, theta, want_jac=True):
        hn = self.s.plane(*theta)
        ak, rn = self.s._assemble(p, hn, want_jac)
        fr, g = self.balance(p, theta)
        return ak, rn, fr, g

    def g_p(self, p, theta, g, v):
        """G_P v for v (n,) on the interior (forces affine in P)."""
        q = p.copy()
        q[1:-1, 1:-1] += v.reshape(self.s.my, self.s.mx).T
        return self.balance(q, theta)[1] - g

    def g_theta(self, p, theta, g):
        out = np.empty((3, 3))
        for k in range(3):
            th = np.array(theta, dtype=float)
            th[k] += self.EPS_THETA
            out[:, k] = (self.balance(p, th)[1] - g) / self.EPS_THETA
        return out

    def solve_j(self, rhs, refine=0):
        """J^-1 rhs with the current factors, plus ``refine`` refinement steps against
        the currently assembled J (for factors of a slightly earlier J)."""
        x = self.lu.solve(rhs)
        if refine:
            a = self.s._matrix()
            for _ in range(refine):
                x = x + self.lu.solve(rhs - a @ x)
        return x

    def stiffness(self, p, theta, g, refine=0):
        """(K, B): exact stiffness d g / d theta of the converged discrete problem."""
        s = self.s
        bcols = np.empty((3, s.mx * s.my))
        gpb = np.empty((3, 3))
        for k in range(3):
            bcols[k] = self.solve_j(s.dres[k].copy(), refine)
            gpb[:, k] = self.g_p(p, theta, g, bcols[k])
        return self.g_theta(p, theta, g) - gpb, bcols


def solve_attitude(prob: CMLAirProblem, theta0=None, p0=None, *, emax=None, final=True,
                   max_iter=60) -> AttitudeSolution:
    """Attitude balancing the load: Newton on the coupled Reynolds / balance system.

    ``p0`` the starting pressure (default: the steady pressure at ``theta0``).
    ``final``: converge the balance to emax/10 (and the Reynolds residual to
    akmax/10) and return the exact stiffness; otherwise stop at CML Air's criterion
    err < ``emax`` (the intermediate search before the second grid adaptation).
    A step is halved (up to 10 times) until the merit ak/akmax + err/emax decreases
    and the trial attitude does not crash; a failed search re-factorises.
    """
    s = prob.solver
    theta = np.array(prob.theta0 if theta0 is None else theta0, dtype=float)
    emax = prob.emax if emax is None else emax
    target = emax / 10.0 if final else emax
    tol = prob.akmax / 10.0 if final else prob.akmax
    theta = _uncrashed(prob, theta)
    if p0 is None:
        p0 = s.solve(theta, None, tol=tol).p
    p = np.array(p0, dtype=float)
    c = _Coupled(prob)
    ak, rn, fr, g = c.state(p, theta)
    err = float(np.abs(g).sum() / prob.f0)

    def merit(ak_, err_):
        return ak_ / prob.akmax + err_ / emax

    it = 0
    chord_ok = False       # the factors of an earlier Jacobian gave a good step
    # keep chord steps while they cut the merit by this factor: a factorisation costs
    # ~20 back-substitutions at 193^2, ~35 at 401^2 (SuperLU), so slower chord
    # convergence pays off on large grids
    chord_rate = 0.25 if s.mx * s.my < 60000 else 0.6
    while not (err < target and ak < tol):
        if it >= max_iter:
            raise NumericalError(f"steady: attitude not converged in {max_iter} iterations "
                                 f"(balance error {err:.3e}, Reynolds residual {ak:.3e})")
        it += 1
        # chord steps (factors of an earlier Jacobian) while they cut the merit fourfold
        # or more; otherwise factorise the current Jacobian
        chord = chord_ok and c.lu is not None
        if not chord:
            c.lu = s.factor()
        a = c.solve_j(s.res.copy())
        k_mat, bcols = c.stiffness(p, theta, g)
        rhs = -g + c.g_p(p, theta, g, a)
        try:
            dth = np.linalg.solve(k_mat, rhs)
        except np.linalg.LinAlgError:
            raise NumericalError("steady: singular air-bearing stiffness") from None
        dp = -a - bcols.T @ dth
        # keep the steps moderate: |dhmin| <= hmin / 2, slopes <= 5 (hm/L units)
        lim = max(1.0, abs(dth[0]) / (0.5 * max(theta[0], 0.2)), abs(dth[1]) / 5.0,
                  abs(dth[2]) / 5.0)
        lam = 1.0 / lim
        m0 = merit(ak, err)
        accepted = False
        inner = p[1:-1, 1:-1]
        d2 = dp.reshape(s.my, s.mx).T
        neg = inner + lam * d2 < 0.2 * inner
        if neg.any():
            lam = min(lam, float(np.min(-0.8 * inner[neg] / d2[neg])))
        for _ in range(11):
            th_t = theta + lam * dth
            if not s.crash(s.plane(*th_t)):
                p_t = p.copy()
                p_t[1:-1, 1:-1] = inner + lam * d2
                # assembled with the Jacobian: if accepted, nothing is re-assembled
                ak_t, rn_t, fr_t, g_t = c.state(p_t, th_t)
                err_t = float(np.abs(g_t).sum() / prob.f0)
                if np.isfinite(ak_t) and merit(ak_t, err_t) < m0:
                    accepted = True
                    break
            lam *= 0.5
        if not accepted:
            c.state(p, theta)          # the solver's arrays back at the current iterate
            if chord:
                chord_ok = False
                it -= 1
                continue
            raise NumericalError(f"steady: line search failed (balance error {err:.3e}, "
                                 f"Reynolds residual {ak:.3e})")
        chord_ok = merit(ak_t, err_t) < chord_rate * m0
        theta, p = th_t, p_t
        ak, rn, fr, g = ak_t, rn_t, fr_t, g_t
        err = err_t
        log.info("steady: iteration %d  hmin %.6g  hx0 %.6g  hy %.6g  error %.3e  ak %.2e"
                 "  step %.3g%s", it, theta[0], theta[1], theta[2], err, ak, lam,
                 " (chord)" if chord else "")
    jac = None
    if final:
        # exact stiffness at the answer: factors of the last iterate's Jacobian,
        # refined against the Jacobian assembled at the answer
        if c.lu is None:
            c.lu = s.factor()
        jac, _ = c.stiffness(p, theta, g, refine=3)
    return AttitudeSolution(theta, p, fr, jac, err, it, ak)


def _uncrashed(prob: CMLAirProblem, theta):
    """``fullmult``: a start that crashes the slider is raised by 0.2 hm until clear."""
    theta = np.array(theta, dtype=float)
    for _ in range(200):
        if not prob.solver.crash(prob.solver.plane(*theta)):
            break
        theta[0] += 0.2
    return theta


def solve_attitude_nested(prob: CMLAirProblem, theta0=None, p0=None, *, emax=None,
                          max_iter=50) -> AttitudeSolution:
    """Reference path (benchmarks, cross-checks): CML Air's style of attitude search.

    Every attitude evaluation is a Reynolds solve converged to akmax/10; the Jacobian
    d g / d theta is formed by forward differences with steps 0.05 signed toward the
    error (``calc_deriv``), updated by Broyden's rank-one formula after each accepted
    step; a step that does not reduce err is halved twice, then the Jacobian is
    re-formed (``inverse``).  Stops at err < emax/10 like :func:`solve_attitude`.
    """
    s = prob.solver
    theta = _uncrashed(prob, prob.theta0 if theta0 is None else theta0)
    emax = prob.emax if emax is None else emax
    tol = prob.akmax / 10.0
    c = _Coupled(prob)

    def evaluate(th, guess):
        sol = s.solve(th, guess, tol=tol)
        return sol.p, c.balance(sol.p, th)[1], sol.ak

    def fd_jacobian(th, p, g):
        jac = np.empty((3, 3))
        signs = (1.0 if g[0] > 0 else -1.0, 1.0 if g[1] > 0 else -1.0,
                 -1.0 if g[2] > 0 else 1.0)
        for k in range(3):
            h = 0.05 * signs[k]
            t2 = th.copy()
            t2[k] += h
            while s.crash(s.plane(*t2)):
                h /= 2.0
                t2[k] = th[k] + h
            jac[:, k] = (evaluate(t2, p)[1] - g) / h
        return jac

    p, g, ak = evaluate(theta, p0)
    jac = fd_jacobian(theta, p, g)
    err = float(np.abs(g).sum() / prob.f0)
    it = 0
    while err >= emax / 10.0:
        if it >= max_iter:
            raise NumericalError(f"steady (nested): not converged (error {err:.3e})")
        it += 1
        step = -np.linalg.solve(jac, g)
        ok = False
        for _ in range(3):
            t2 = theta + step
            if not s.crash(s.plane(*t2)):
                p2, g2, ak2 = evaluate(t2, p)
                e2 = float(np.abs(g2).sum() / prob.f0)
                if e2 < err:
                    ok = True
                    break
            step = step / 2.0
        if not ok:
            jac = fd_jacobian(theta, p, g)
            continue
        jac = jac + np.outer((g2 - g) - jac @ step, step) / float(step @ step)
        theta, p, g, ak, err = t2, p2, g2, ak2, e2
    return AttitudeSolution(theta, p, c.balance(p, theta)[0], jac, err, it, ak)


def _min_clearance(prob: CMLAirProblem, theta):
    """Minimum spacing over nodes (sampled 1e-8 inside at the edges), POIs and rail
    bounding-box centres (``inverse.f90``), in hm units, and its location (x/L, y/L)."""
    g = prob.geom
    h = cmlair_node_recess(g, prob.x, prob.y) + prob.solver.plane(*theta)
    k = int(np.argmin(h))
    i, j = np.unravel_index(k, h.shape)
    best, bx, by = float(h[i, j]), float(prob.x[i]), float(prob.y[j])
    pts_x = list(g.poi_x) + list((g.bbox[:, 0] + g.bbox[:, 1]) / 2.0)
    pts_y = list(g.poi_y) + list((g.bbox[:, 2] + g.bbox[:, 3]) / 2.0)
    if pts_x:
        px = np.array(pts_x)
        py = np.array(pts_y)
        hp = point_recess(g, px, py) + theta[0] + theta[1] * (px - 1.0) - theta[2] * (py - g.yl / 2)
        m = int(np.argmin(hp))
        if hp[m] < best:
            best, bx, by = float(hp[m]), float(px[m]), float(py[m])
    return best, bx, by


def _poi_spacing(prob, theta):
    g = prob.geom
    out = []
    for px, py in zip(g.poi_x, g.poi_y):
        r = float(point_recess(g, np.array([px]), np.array([py]))[0])
        h = r + theta[0] + theta[1] * (px - 1.0) - theta[2] * (py - g.yl / 2)
        out.append({"x_m": px * g.xl, "y_m": py * g.xl, "spacing_m": h * prob.hm})
    return out


def _state_from(prob: CMLAirProblem, sol: AttitudeSolution, source: str) -> SteadyState:
    hm, xl = prob.hm, prob.xl
    th = sol.theta
    mn, mx_, my_ = _min_clearance(prob, th)
    fr = sol.forces
    s = cmlair_stiffness(sol.jac, xl, hm, prob.fp.xf0, prob.fp.yf0)
    return SteadyState(
        fh_tec_m=th[0] * hm, pitch_rad=-th[1] * hm / xl, roll_rad=th[2] * hm / xl,
        min_clearance_m=mn * hm, min_x_m=mx_ * xl, min_y_m=my_ * xl,
        force_pos_n=fr.fpos * 9.81, force_neg_n=fr.fneg * 9.81, force_imf_n=fr.fimf * 9.81,
        shear_x_n=fr.shear_x * 9.81, shear_y_n=fr.shear_y * 9.81, error=sol.error,
        stiffness=s, stiffness_si=stiffness_si(s),
        grid={"nx": int(prob.x.size), "ny": int(prob.y.size), "adaptive": bool(prob.adaptive)},
        iterations=sol.iterations, reynolds_residual=float(sol.ak), source=source,
        x=prob.x, y=prob.y, p=sol.p, poi=_poi_spacing(prob, th))


def adaptive_steady(rail, run, *, nx=None, ny=None, user_geometry=(), old_grid=None,
                    case_index=(0, 0, 0)):
    """CML Air's adaptive sequence (``initCasePreAdapt``, ``approximateFHAdapt``, final
    search; docs/numerics.md §18.1 item 18 and §18.2.1 step 3).  Returns
    ``(problem, solution)`` on the final grid."""
    prob = cmlair_problem(rail, run, nx=nx, ny=ny, user_geometry=user_geometry,
                          old_grid=old_grid, case_index=case_index)
    theta = prob.theta0.copy()
    for _ in range(200):          # ``fullmult``: raise a crashed start by 0.2 hm
        if not prob.solver.crash(prob.solver.plane(*theta)):
            break
        theta[0] += 0.2
    # 1. pressure at the initial attitude on the initial grid, adapt
    sol = prob.solver.solve(theta, None, tol=prob.akmax)
    x, y, p = cmlair_adapt(prob.x, prob.y, sol.p, run, prob.geom,
                           prob.solver.plane(*theta), prob.faces, call_index=1)
    log.info("steady: grid adapted at the initial attitude")
    # 2. search to 4 emax on the adapted grid, adapt again
    prob = cmlair_problem(rail, run, x=x, y=y, user_geometry=user_geometry,
                          case_index=case_index)
    prob.adaptive = True
    first = solve_attitude(prob, theta, p, emax=4.0 * run.emax, final=False)
    x, y, p = cmlair_adapt(prob.x, prob.y, first.p, run, prob.geom,
                           prob.solver.plane(*first.theta), prob.faces,
                           call_index=LEVELS_PER_ADAPTATION + 1)
    log.info("steady: grid adapted at the approximate fly height")
    # 3. final search on the final grid
    prob = cmlair_problem(rail, run, x=x, y=y, user_geometry=user_geometry,
                          case_index=case_index)
    prob.adaptive = True
    final = solve_attitude(prob, first.theta, p)
    return prob, final


def steady_from_run_dat(rail, run, *, nx=None, ny=None, uniform=False, user_geometry=(),
                        old_grid=None, case_index=(0, 0, 0)) -> SteadyState:
    """Steady attitude of a CML Air case (docs/numerics.md §18.2.1).

    ``user_geometry``, ``old_grid``: the user-defined geometries and the x.dat / y.dat
    values of ``ioldgrid = 1`` (:func:`~.problem.cmlair_problem`).

    Decisions: only the first radius / rpm / altitude of the run.dat is solved
    (``case_index`` selects another; CML Air loops over all of them and writes one
    result block each); sensitivity runs are not done; ``isolv = 2`` (geometry only) is
    refused (use ``cml-dluls geometry``).  ``isolv = 0`` (fixed attitude in CML Air) is
    solved as a flying-attitude problem too: ``steady`` always balances the load.
    """
    where = run.path or "run.dat"
    if run.isolv == 2:
        raise InputError(where, None, "isolv = 2 is a geometry-only run: use "
                         "'cml-dluls geometry'", "isolv")
    if len(run.radii) * len(run.rpms) * len(run.altitudes) > 1 and case_index == (0, 0, 0):
        log.warning("steady: run.dat lists %d radii, %d rpms, %d altitudes; solving the "
                    "first of each", len(run.radii), len(run.rpms), len(run.altitudes))
    adaptive = (run.iadpt != 0) and not uniform
    if adaptive:
        prob, sol = adaptive_steady(rail, run, nx=nx, ny=ny, user_geometry=user_geometry,
                                    old_grid=old_grid, case_index=case_index)
    else:
        prob = cmlair_problem(rail, run, nx=nx, ny=ny, uniform=uniform,
                              user_geometry=user_geometry, old_grid=old_grid,
                              case_index=case_index)
        sol = solve_attitude(prob)
    return _state_from(prob, sol, "run.dat")
