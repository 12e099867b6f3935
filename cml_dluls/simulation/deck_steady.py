"""Steady flying attitude of a dynamics deck (docs/numerics.md §18.2.2).

The dynamic code's air bearing, on the grid its run would use, balanced against the
reduced FE suspension (static condensation onto the slider's vertical and angular
DOFs, :class:`DeckBalance`), with the slider loads of the time loop at a steady state
(:meth:`~.stepper.Stepper.steady_loads`); forward-difference Jacobian of the balance,
Broyden updates, a trust region on the attitude steps (:func:`steady_from_deck`).
"""
from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from ..airbearing.fv.clearance import Attitude
from ..airbearing.steady_types import SteadyState, stiffness_si
from ..case import read_case
from ..errors import InputError, NumericalError, log
from ..profiles import NumericsProfile
from ..structure.shock import suspension_body_accelerations
from .setup import build_model
from .state import SliderAttitude
from .stepper import Stepper

__all__ = ["DeckBalance", "STEP_CAP", "steady_from_deck"]


class DeckBalance:
    """Static balance of the air bearing against the reduced FE suspension of a deck.

    The dissertation's equation 2.3 at rest: K u = f_c + f_ab(u), with K the augmented
    suspension stiffness (contact elements in their deck status, ramp off), f_c the
    contact-element gaps and preloads, and f_ab the air-bearing loads on the slider
    DOFs (``slider_loads_from_forces``, as the time loop applies them).  The gram load
    is not an applied force: it is the spring force of the deflected suspension
    (attitudes are measured from the gram-load static state, docs/numerics.md §9.2).  The
    unknowns are the slider's vertical position at the pivot ``zc`` and the slopes
    ``hx0``, ``hy`` (hm units, the air-bearing attitude of docs/numerics.md §3); the other
    suspension DOFs (in-plane slider DOFs included) follow by static condensation.
    """

    def __init__(self, model):
        self.m = model
        susp = model.susp
        p = susp.params
        self.p = p
        d = p.dofs
        n, nc = susp.n, susp.nc
        closed = tuple(e.closed for e in p.elements)
        ffac = susp.ffac_coarse
        kk = susp.stiffness(closed, False, ffac)[:n + nc, :n + nc]
        f = np.zeros(n + nc)
        for i, e in enumerate(p.elements):
            if closed[i]:
                f[n + i] = susp.gaps[i] / ffac
            f[e.upper] -= e.preload
            f[e.lower] += e.preload
        g = suspension_body_accelerations(susp.dof_type, susp.coords, 0.0, 0.0)
        f[:n] += susp.mass_aug[:n, :n] @ g
        self.presc = np.array([d.uz, d.rotx, d.roty])
        self.free = np.array([i for i in range(n + nc) if i not in set(self.presc.tolist())])
        self.kk, self.fc = kk, f
        self.lu = sla.lu_factor(kk[np.ix_(self.free, self.free)])
        self.load_dofs = (d.ux, d.uy, d.uz, d.rotx, d.roty, d.rotz)

    def u_presc(self, th):
        """Prescribed (uz mm, rotx rad, roty rad) for the attitude (zc, hx0, hy)."""
        s, p = self.m.susp.static, self.p
        hm, xl = p.height_scale, p.slider_length
        zc, hx0, hy = th
        return np.array([s.zslider0 + zc * 1e3 * hm,
                         -hy * hm / xl + s.rslider0 - p.roll_static,
                         -hx0 * hm / xl + s.pslider0 - p.pitch_static])

    def residual(self, th, loads):
        """Out-of-balance force at the prescribed DOFs (mN, mN mm) and the full u."""
        up = self.u_presc(th)
        fa = np.zeros_like(self.fc)
        for dof, v in zip(self.load_dofs, (loads.fx, loads.fy, loads.fz, loads.m_roll,
                                           loads.m_pitch, loads.m_yaw)):
            fa[dof] += v
        rhs = self.fc + fa
        uf = sla.lu_solve(self.lu, rhs[self.free] - self.kk[np.ix_(self.free, self.presc)] @ up)
        u = np.zeros_like(rhs)
        u[self.free] = uf
        u[self.presc] = up
        r = self.kk[self.presc] @ u - rhs[self.presc]
        return r, u


#: initial trust-region size of a deck-steady attitude step (zc, hx0, hy in hm units)
STEP_CAP = np.array([0.3, 3.0, 3.0])


def steady_from_deck(d, *, nx=None, ny=None, uniform=False, profile="corrected",
                     max_iter=40, start=None) -> SteadyState:
    """Steady attitude of a dynamics deck (docs/numerics.md §18.2.2): lulshock's air bearing
    (its grid, adapted once at the deck's attitude; its discretisation) balanced
    against the reduced suspension (:class:`DeckBalance`).

    Decisions: the grid is the one the dynamic run would use (``--nx``,
    ``--ny``, ``--uniform`` are refused for a deck: they would change the problem the
    time loop solves); the slider loads are those of the time loop at a steady state:
    air bearing with shear, intermolecular force (``imf_opt = 1``, with the spacing of
    the attitude itself, which the time loop lags one step: at a steady state the two
    coincide), electrostatic force and asperity contact, through the same functions and
    profile switches as the time loop; the Jacobian of the balance is formed by forward
    differences of those loads (three warm-started steady solves), updated by Broyden's
    formula while the steps reduce the error, re-formed otherwise; the attitude steps
    are limited by a trust region that grows while full steps are accepted.

    ``start``: optional first guess (TEC fly height m, pitch rad, roll rad) of the
    balance; default the deck's initial attitude.  The grid is always adapted at the
    deck's initial attitude, as the time loop does, so the answer does not depend on
    ``start`` (only the iteration count does).
    """
    if nx is not None or ny is not None or uniform:
        raise InputError(d, None, "--nx/--ny/--uniform apply to rail.dat + run.dat cases; a "
                         "dynamics deck's grid is set by its grid-control menu", "nx")
    prof = NumericsProfile.from_name(profile) if isinstance(profile, str) else profile
    case = read_case(d)
    deck = case.deck
    model = build_model(case, prof, air_bearing="fv", solver="newton")
    if model.omega == 0.0:
        raise InputError(case.deck_path, None, "steady flying needs a spinning disk (rpm > 0)",
                         "rpm")
    bal = DeckBalance(model)
    stepper = Stepper(model, sink=None)
    ab = model.bearing
    xg = model.xg
    hm, xl = model.hm, model.xl
    gram = model.susp.static.gram_force
    scale = np.array([gram, gram * xl * 1e3, gram * xl * 1e3])   # mN, mN mm

    def evaluate(th, p_guess):
        att = Attitude(th[0] + th[1] * (1.0 - xg), th[1], th[2])
        clr = ab.clearance(att)
        if clr.crash:
            return None
        st = ab.solve_steady(att, p_guess, clearance=clr)
        loads, forces = stepper.steady_loads(SliderAttitude(*th), clr, st)
        r, u = bal.residual(th, loads)
        return st, r / scale, loads, forces

    def jacobian(th, st, r):
        jac = np.empty((3, 3))
        for k, h in enumerate((0.01, 0.05, 0.05)):
            t2 = np.array(th, dtype=float)
            t2[k] += h
            e = evaluate(t2, st.p)
            if e is None:
                t2[k] -= 2 * h
                e = evaluate(t2, st.p)
                h = -h
            jac[:, k] = (e[1] - r) / h
        return jac

    init = model.init
    th = np.array([init.zc, init.hx0, init.hy], dtype=float)
    if start is not None:
        fh0, pitch0, roll0 = (float(v) for v in start)
        hx0, hy = -pitch0 * xl / hm, -roll0 * xl / hm
        th = np.array([fh0 / hm - hx0 * (1.0 - xg), hx0, hy])
    e = evaluate(th, model.p0_steady)
    if e is None:
        what = "the start attitude" if start is not None else "the deck's initial attitude"
        raise NumericalError(f"steady: {what} crashes the slider (a clearance <= 0); "
                             "start higher")
    st, r, loads, forces = e
    jac = jacobian(th, st, r)
    err = float(np.abs(r).sum())
    it = 0
    # the balance error is limited by the Reynolds tolerance (deck akmax): stop at 1e-6
    # (relative to the gram load), accept a stall below 1e-4
    tol = 1.0e-6
    trust = 1.0
    while err > tol:
        if it >= max_iter:
            if err < 1.0e-4:
                break
            raise NumericalError(f"steady: deck balance not converged (error {err:.3e})")
        it += 1
        step = -np.linalg.solve(jac, r)
        # trust region on the attitude step (hm units): grows after full accepted steps,
        # shrinks on rejected ones, so that far starts do not crawl at a fixed cap
        lim = max(1.0, float(np.max(np.abs(step) / (trust * STEP_CAP))))
        step /= lim
        lam, ok = 1.0, False
        for _ in range(8):
            t2 = th + lam * step
            e = evaluate(t2, st.p)
            if e is not None and float(np.abs(e[1]).sum()) < err:
                ok = True
                break
            lam *= 0.5
        if not ok:
            if err < 1.0e-4:
                break            # at the noise floor of the Reynolds tolerance
            trust = max(0.25, 0.5 * trust)
            jac = jacobian(th, st, r)
            continue
        trust = min(16.0, 2.0 * trust) if (lam == 1.0 and lim > 1.0) else trust
        s_ = t2 - th
        st2, r2, loads2, forces2 = e
        jac = jac + np.outer((r2 - r) - jac @ s_, s_) / float(s_ @ s_)   # Broyden
        th, st, r, loads, forces = t2, st2, r2, loads2, forces2
        err = float(np.abs(r).sum())
        log.info("steady (deck): iteration %d  zc %.6g  hx0 %.6g  hy %.6g  error %.3e",
                 it, th[0], th[1], th[2], err)
    # air-bearing stiffness at the answer (forward differences, CML Air layout)
    jab = np.empty((3, 3))
    base = np.array([loads.fz, loads.m_pitch, loads.m_roll])
    for k, h in enumerate((0.01, 0.05, 0.05)):
        t2 = th.copy()
        t2[k] += h
        l2 = evaluate(t2, st.p)[2]
        jab[:, k] = (np.array([l2.fz, l2.m_pitch, l2.m_roll]) - base) / h
    stiff = np.empty((3, 3))
    # rows: load g, pitch torque uN m (= -m_pitch), roll torque uN m (= -m_roll, IDEMA y)
    rows = np.array([1.0 / 9.81, -1.0, -1.0])
    # columns: height nm (positive = closer), pitch urad, roll urad (IDEMA)
    cols = np.array([-1e-9 / hm, -1e-6 * xl / hm, -1e-6 * xl / hm])
    stiff = jab * rows[:, None] * cols[None, :]
    att = Attitude(th[0] + th[1] * (1.0 - xg), th[1], th[2])
    h = st.clearance.h
    i, j = np.unravel_index(int(np.argmin(h[1:-1, 1:-1])), h[1:-1, 1:-1].shape)
    i, j = i + 1, j + 1
    a = st.forces
    return SteadyState(
        fh_tec_m=att.hmin * hm, pitch_rad=-att.hx0 * hm / xl, roll_rad=-att.hy * hm / xl,
        min_clearance_m=float(h[i, j]) * hm, min_x_m=float(ab.x[i]) * xl,
        min_y_m=float(ab.y[j]) * xl, force_pos_n=a.fp * 9.81, force_neg_n=a.fn * 9.81,
        force_imf_n=float(forces.imf.force), shear_x_n=a.fshear, shear_y_n=0.0, error=err,
        stiffness=stiff,
        stiffness_si=stiffness_si(stiff),
        grid={"nx": int(ab.x.size), "ny": int(ab.y.size), "adaptive": bool(deck.grid.iadapt)},
        iterations=it, reynolds_residual=float(st.residual), source="deck",
        x=ab.x, y=ab.y, p=st.p)
