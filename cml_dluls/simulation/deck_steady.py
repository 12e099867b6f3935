"""Steady flying attitude of a dynamics deck (docs/numerics.md §18.2.2).

The dynamic code's air bearing, on the grid its run would use, balanced against the
reduced FE suspension (static condensation onto the slider's vertical and angular
DOFs, :class:`DeckBalance`), with the slider loads of the time loop at a steady state
(:meth:`~.stepper.Stepper.steady_loads`); forward-difference Jacobian of the balance,
Broyden updates, a trust region on the attitude steps (:func:`steady_from_deck`).

:func:`with_start` sets the start of a run: the deck's initial attitude (``start =
"deck"``, the model as built) or steady flight (``start = "steady"``): the balance on
the run's own grid, the suspension in the static equilibrium that goes with it, all
velocities and accelerations zero.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional

import numpy as np
import scipy.linalg as sla

from ..airbearing.fv.bearing_fv import FVAirBearing
from ..airbearing.fv.clearance import Attitude
from ..airbearing.steady_types import SteadyState, stiffness_si
from ..airbearing.interface import AirBearingState
from ..case import read_case
from ..errors import InputError, NumericalError, log
from ..profiles import NumericsProfile
from ..structure.suspension_params import InitialState, SliderLoads
from .setup import Model, build_model
from .state import ForceSet, SliderAttitude
from .stepper import Stepper

__all__ = ["DeckBalance", "DeckEquilibrium", "STEP_CAP", "STARTS", "deck_equilibrium",
           "steady_from_deck", "with_start"]

#: the starts of a run: the deck's initial attitude, steady flight
STARTS = ("deck", "steady")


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
        _closed, _ffac, kk, f = susp.static_system(vact=0.0, aact=0.0)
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


#: factor on the Newton Reynolds tolerance once the balance stalls above its acceptance,
#: i.e. after STALL_FAILS consecutive failed steps
STALL_TIGHTENING = 1.0e-2
STALL_FAILS = 2


def _tighter(ab: FVAirBearing) -> FVAirBearing:
    """The finite-volume air bearing ``ab`` with a Newton tolerance STALL_TIGHTENING times
    smaller (same grid, geometry, operating point)."""
    s = ab.settings
    return FVAirBearing(ab.x, ab.y, ab.hxy, ab.faces, ab.conditions,
                        replace(s, newton_tol_factor=s.newton_tol_factor * STALL_TIGHTENING),
                        omega0=ab.omega0, zg=ab.zg, igp1=ab.igp1)


@dataclass
class DeckEquilibrium:
    """The balance of a deck (:func:`deck_equilibrium`): the model it was solved on, the
    attitude ``th`` (zc, hx0, hy in hm units), the air bearing there (``bearing``: pressure,
    clearance, forces), the slider loads and forces, the error (relative to the gram load)
    and the iteration count; ``evaluate(th, p_guess)`` the balance at another attitude
    (None on a crash, else (air bearing, scaled residual, loads, forces))."""

    model: Model
    balance: DeckBalance
    th: np.ndarray
    bearing: AirBearingState
    residual: np.ndarray
    loads: SliderLoads
    forces: ForceSet
    error: float
    iterations: int
    evaluate: object

    def attitude(self) -> Attitude:
        """The air-bearing attitude of the balance."""
        th, xg = self.th, self.model.xg
        return Attitude(th[0] + th[1] * (1.0 - xg), th[1], th[2])

    def suspension_u(self) -> np.ndarray:
        """Every suspension DOF and contact multiplier (n + nocele) in the static
        equilibrium of the balance (the prescribed slider DOFs of the attitude, the others
        by static condensation under the same loads)."""
        return self.balance.residual(self.th, self.loads)[1]


def deck_equilibrium(case, profile: NumericsProfile, *, max_iter=40,
                     start=None, air_bearing: str = "fv", fe_mesh=None) -> DeckEquilibrium:
    """The balance of :func:`steady_from_deck` for a read case (its iteration, see there);
    ``air_bearing`` the film balanced (``"fe"``: the FE film, whose loads, and hence the
    Jacobian of the balance, are the FE film's own)."""
    model = build_model(case, profile, air_bearing=air_bearing, solver="newton", fe_mesh=fe_mesh)
    if model.omega == 0.0:
        raise InputError(case.deck_path, None, "steady flying needs a spinning disk (rpm > 0)",
                         "rpm")
    bal = DeckBalance(model)
    stepper = Stepper(model, sink=None)
    bearing = [model.bearing]          # [0]: replaced by a tighter solve at a stall
    xg = model.xg
    hm, xl = model.hm, model.xl
    gram = model.susp.static.gram_force
    scale = np.array([gram, gram * xl * 1e3, gram * xl * 1e3])   # mN, mN mm

    def evaluate(th, p_guess):
        ab = bearing[0]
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
    fails = 0                          # consecutive failed steps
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
            fails += 1
            if fails >= STALL_FAILS and bearing[0] is model.bearing and air_bearing == "fv":
                # the loads' noise from the Reynolds tolerance is above the stall acceptance
                # (coarse grids): solve Reynolds STALL_TIGHTENING times tighter from here on
                bearing[0] = _tighter(model.bearing)
                e = evaluate(th, st.p)
                st, r, loads, forces = e
                err = float(np.abs(r).sum())
                log.info("steady (deck): stalled at error %.3e; Reynolds tolerance x %.0e",
                         err, STALL_TIGHTENING)
            trust = max(0.25, 0.5 * trust)
            jac = jacobian(th, st, r)
            continue
        fails = 0
        trust = min(16.0, 2.0 * trust) if (lam == 1.0 and lim > 1.0) else trust
        s_ = t2 - th
        st2, r2, loads2, forces2 = e
        jac = jac + np.outer((r2 - r) - jac @ s_, s_) / float(s_ @ s_)   # Broyden
        th, st, r, loads, forces = t2, st2, r2, loads2, forces2
        err = float(np.abs(r).sum())
        log.info("steady (deck): iteration %d  zc %.6g  hx0 %.6g  hy %.6g  error %.3e",
                 it, th[0], th[1], th[2], err)
    return DeckEquilibrium(model=model, balance=bal, th=th, bearing=st, residual=r, loads=loads,
                           forces=forces, error=err, iterations=it, evaluate=evaluate)


def steady_from_deck(d, *, nx=None, ny=None, uniform=False, profile="corrected",
                     max_iter=40, start=None, air_bearing: str = "fv",
                     fe_mesh=None) -> SteadyState:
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
    are limited by a trust region that grows while full steps are accepted.  Where
    ``STALL_FAILS`` steps in a row fail above the stall acceptance (error 1e-4), the loads'
    noise from the Newton Reynolds tolerance is the cause (coarse grids: example3's
    66 x 66): the Reynolds solves are then made ``STALL_TIGHTENING`` times tighter for the
    rest of the solve.

    ``air_bearing``: ``"fv"`` (the run's grid) or ``"fe"`` (the FE film of ``run
    --air-bearing fe`` on its mesh, the grid kept for the clearance report); ``fe_mesh``
    that mesh's options (None: the time loop's default).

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
    eq = deck_equilibrium(case, prof, max_iter=max_iter, start=start, air_bearing=air_bearing,
                          fe_mesh=fe_mesh)
    return steady_state(eq, adaptive=bool(case.deck.grid.iadapt))


def steady_state(eq: DeckEquilibrium, *, adaptive: bool) -> SteadyState:
    """The :class:`SteadyState` report of a balance, with the air-bearing stiffness at the
    answer (forward differences, CML Air layout)."""
    model, th, st, loads, forces = eq.model, eq.th, eq.bearing, eq.loads, eq.forces
    ab, xg, hm, xl = model.bearing, model.xg, model.hm, model.xl
    jab = np.empty((3, 3))
    base = np.array([loads.fz, loads.m_pitch, loads.m_roll])
    for k, h in enumerate((0.01, 0.05, 0.05)):
        t2 = th.copy()
        t2[k] += h
        l2 = eq.evaluate(t2, st.p)[2]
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
    grid = {"nx": int(ab.x.size), "ny": int(ab.y.size), "adaptive": adaptive}
    mesh = getattr(ab, "mesh", None)
    if mesh is not None:
        grid.update(fe_nodes=int(mesh.n_nodes), fe_elements=int(mesh.n_elements))
    return SteadyState(
        fh_tec_m=att.hmin * hm, pitch_rad=-att.hx0 * hm / xl, roll_rad=-att.hy * hm / xl,
        min_clearance_m=float(h[i, j]) * hm, min_x_m=float(ab.x[i]) * xl,
        min_y_m=float(ab.y[j]) * xl, force_pos_n=a.fp * 9.81, force_neg_n=a.fn * 9.81,
        force_imf_n=float(forces.imf.force), shear_x_n=a.fshear, shear_y_n=0.0, error=eq.error,
        stiffness=stiff,
        stiffness_si=stiffness_si(stiff),
        grid=grid,
        iterations=eq.iterations, reynolds_residual=float(st.residual),
        source="deck" if mesh is None else "deck (FE)",
        x=ab.x, y=ab.y, p=st.p)


def with_start(case, model: Model, start: str = "deck") -> Model:
    """The model of a run that starts from ``start`` and the run-log line that says so.

    ``"deck"``: ``model`` itself (the deck's initial attitude, ``susp_0`` of
    docs/numerics.md §9.3, the steady pressure at t = 0 of §12.1).  ``"steady"``: steady
    flight, the balance of :func:`deck_equilibrium` in the run's profile (its switches,
    the Newton Reynolds solver of ``cml-dluls steady``; the time loop keeps the run's
    solver), on the grid of the run: the balance is built exactly as the run (the grid
    adapted once at the deck's initial attitude), so it is the equilibrium of the very
    discretisation the time loop integrates, and the run's outputs stay on the grid of a
    deck start.  Every suspension DOF and contact multiplier takes its value in the static
    equilibrium of the balance (the six slider DOFs included, so the deck's ``xdisp``,
    ``ydisp``, ``yaw`` are replaced), velocities and accelerations are zero, the pressure
    at t = 0 is the balance's.  The shock, actuator and disk start as with the deck start
    (a shock from t = 0 then acts on steady flight).  The balance is the smooth-disk
    problem of ``cml-dluls steady`` with the actuator at rest: a deck with disk
    topography or an actuator moving at t = 0 starts from it and leaves it at once.

    With the FE air bearing the balance is that of the FE film on the run's mesh, and
    the run's bearing is solved once more at the balance's attitude (its pressure and
    forces at t = 0 are then the FE ones).

    Refused: load/unload decks (``luls_opt`` 1, 2: the slider does not fly steadily at
    t = 0, InputError).
    """
    if start not in STARTS:
        raise InputError(None, None, f"unknown start {start!r} ({', '.join(STARTS)})", "start")
    att = model.attitude0
    if start == "deck":
        log.info("start: the deck's initial attitude (FH %.6g nm, pitch %.6g urad, "
                 "roll %.6g urad)", att.hmin * model.hm * 1e9,
                 -att.hx0 * model.hm / model.xl * 1e6, -att.hy * model.hm / model.xl * 1e6)
        return model
    deck = case.deck
    if model.luls_opt != 0:
        raise InputError(case.deck_path, deck.line_of("luls.luls_opt"),
                         f"start = 'steady' needs a flying or shock deck (luls_opt = 0, found "
                         f"{model.luls_opt}): a load/unload run does not start in steady flight",
                         "luls_opt")
    eq = deck_equilibrium(case, model.profile, air_bearing=model.air_bearing,
                          fe_mesh=model.fe_mesh)
    g, gs = model.grid, eq.model.grid
    if not (np.array_equal(g.x, gs.x) and np.array_equal(g.y, gs.y)):
        raise NumericalError("start = 'steady': the steady balance's grid differs from the run's")
    susp = model.susp
    n, nc = susp.n, susp.nc
    u = np.zeros(susp.N)
    u[:n + nc] = eq.suspension_u()
    state = replace(model.init.state, u=u, v=np.zeros(susp.N), a=np.zeros(susp.N))
    th = eq.th
    init = InitialState(state, zc=float(th[0]), hx0=float(th[1]), hy=float(th[2]))
    att = eq.attitude()
    log.info("start: steady flight (deck balance, %d iterations, error %.2e): FH %.6g nm, "
             "pitch %.6g urad, roll %.6g urad on the run's %d x %d grid; suspension in its "
             "static equilibrium, velocities and accelerations zero", eq.iterations, eq.error,
             att.hmin * model.hm * 1e9, -att.hx0 * model.hm / model.xl * 1e6,
             -att.hy * model.hm / model.xl * 1e6, g.x.size, g.y.size)
    p0 = eq.bearing.p.copy()
    if model.air_bearing != "fv":
        p0 = model.bearing.solve_steady(att, clearance=model.bearing.clearance(att)).p
    return replace(model, init=init, attitude0=att, p0_steady=p0,
                   initial_residual=float(eq.bearing.residual))
