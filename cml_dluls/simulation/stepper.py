"""One step of the coupled slider / air-bearing / suspension system.

docs/numerics.md §12 (``dynamics.f: dynamic_solver``, ``dynamic_solver_contact``):

* :meth:`Stepper.initial` -- §12.1, t = 0: forces on the steady pressure,
  one suspension solve (its acceleration discarded), the t = 0 log rows;
* :meth:`Stepper.coarse_step` -- §12.2: the coupling iteration
  (fixed point, at most 12 passes, relative-change test on zc, hx0, hy), then
  the commit (impact/release conditions, actuator, logs);
* :meth:`Stepper.fine_steps` -- §12.3: ``dtfac`` sub-steps after a crash
  (or a diverging iteration), with the impact model, the film clamp and the
  predictor solve of each sub-step.

The stepper reads only the :class:`~.setup.Model` (internal units) and talks to the air
bearing through :class:`~cml_dluls.airbearing.interface.AirBearing` alone.

What lags one step, as in the legacy (docs/numerics.md §17 item 2): the actuator angle,
radius and skew and the bearing numbers (updated after the step), dfx, the IMF
spacing ``spa``; the air bearing of a step starts from the previous accepted
level (h, pold) and from the latest pressure iterate.

Disk floor and slider roughness (docs/numerics.md §4.5, :mod:`cml_dluls.geometry.topography`):
every film clearance adds hfloor − hsad evaluated at the state's time and travel
(``st.t``, ``st.dfx``) and the current radius and skew, i.e. at the OLD time level
during a step (``get_toth`` runs before ``t = t + dt``, dfx advances after the step);
the clearance after a fine sub-step's commit sees the new t with the old dfx, as the
legacy's ``gethx``/``get_toth`` there.  The IMF spacing, the POI floor (hfloor.dat)
use the new level (after the dfx advance).

The stepper writes nothing itself: it hands rows to a ``sink``
(:class:`~.controller.OutputWriter`) at the points where the legacy writes them.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..airbearing.fv.clearance import clamp_crashed
from ..airbearing.interface import AirBearingState
from ..airbearing.types import Clearance
from ..contact.asperity import AsperityResult, asperity_contact
from ..contact.impact import ImpactResult
from ..contact.surface_forces import SurfaceForce, electrostatic_force, intermolecular_force
from ..errors import NumericalError
from ..structure.actuator import actuator_kinematics_at, advance_actuator
from ..structure.shock import (shock_acceleration, slider_drive_angle,
                               suspension_shock_components)
from ..structure.suspension import slider_loads_from_forces
from .coupling_newton import NewtonCoupling
from .disk_coupling import ZERO_READING, disk_step
from .setup import Model
from .state import FineMaxima, ForceSet, MinClearance, RunState, SliderAttitude

__all__ = ["Stepper", "MAX_COUPLING_ITERATIONS", "relative_changes", "not_converged",
           "CrashInStep"]


class CrashInStep(Exception):
    """A crash inside a variable step whose crash sub-steps are 0 (the loop redoes the
    step smaller, docs/numerics.md §19.5)."""

#: at most 12 coupling passes per step (docs/numerics.md §12.2 f, §15)
MAX_COUPLING_ITERATIONS = 12
#: divergence test from the 11th pass (docs/numerics.md §12.2 e)
DIVERGENCE_TEST_FROM = 10
#: ... and, in the coarse loop, only after 2 ms (docs/numerics.md §12.2 e, §16 item 3)
DIVERGENCE_TEST_AFTER_S = 2.0e-3
#: over-relaxation of a diverging fine-step iteration (docs/numerics.md §12.3 item 2)
OVER_RELAXATION = 1.5
#: a fly height beyond this (m), or a pitch / roll beyond DIVERGED_ANGLE_RAD, is reported as
#: divergence (exit 3); physical runs stay far inside (load/unload: a few um, a few mrad)
DIVERGED_FH_M = 1.0e-4
DIVERGED_ANGLE_RAD = 0.05
#: a minimum clearance below -DIVERGED_CLEARANCE_M (m) puts the slider far inside the disk:
#: divergence.  Contact keeps the interference of physical runs within some tens of nm
#: (the oracle cases reach -55 nm at most); a shock the contact model cannot stop goes to
#: microns
DIVERGED_CLEARANCE_M = 2.5e-7
#: a fly height (the slider plane at the trailing edge) below -DIVERGED_DEPTH_FACTOR times the
#: deepest rail recess (and below -DIVERGED_CLEARANCE_M) is divergence: the whole air-bearing
#: surface is inside the disk
DIVERGED_DEPTH_FACTOR = 3.0


def relative_changes(pre: SliderAttitude, new: SliderAttitude, legacy: bool) -> np.ndarray:
    """Coupling error measures e1..e3 = |Δzc/zc|, |Δhx0/hx0|, |Δhy/hy|
    (docs/numerics.md §12.2 d).

    Legacy (docs/numerics.md, switch `coupling_relative_convergence`): IEEE arithmetic,
    0/0 = NaN, which :func:`not_converged` counts as converged, x/0 = inf.
    Corrected: an unchanged value is converged (0 change, also for an exactly zero
    value), a change of a zero value is not (inf), and a NaN attitude is never
    "converged"; the relative test itself is kept so that the iteration counts, and
    hence the O(emax) coupling error, stay those of the reference builds.
    """
    a = np.array([pre.zc, pre.hx0, pre.hy])
    b = np.array([new.zc, new.hx0, new.hy])
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.abs((a - b) / b)
    if not legacy:
        e = np.where(a == b, 0.0, e)
        e = np.where(np.isnan(e), np.inf, e)
    return e


def not_converged(e: np.ndarray, emax: float) -> bool:
    """Any e_m > emax (NaN compares false, i.e. counts as converged, as in the legacy)."""
    return bool(np.any(e > emax))


def _diverging(e: np.ndarray, e_pre: np.ndarray, emax: float) -> bool:
    return bool(np.any((e > e_pre) & (e > emax)))


class Stepper:
    """Advances a :class:`RunState` of a :class:`Model`; rows go to ``sink``."""

    def __init__(self, model: Model, sink):
        self.m = model
        self.sink = sink
        self.profile = model.profile
        self.legacy_conv = model.profile.coupling_relative_convergence
        self.imf_on = model.surface.imf
        self.actuator_moves = (model.actuator.nap != 0 or model.actuator.nsp != 0)
        g = model.grid
        self.x, self.y = g.x, g.y
        self.igp1 = bool(getattr(g, "igp1", 0))
        # the disk under the slider of the current (sub-)step (docs/numerics.md §11; zeros
        # without disk)
        self.disk = model.disk
        self.disk_now = ZERO_READING
        # disk topography / slider roughness (None: no floor term at all)
        self.topo = model.topography
        #: hfloor of the last clearance evaluation (disktop.dat, disktop1..3.dat)
        self.last_hfloor = None
        #: minimum clearance of the last step (the one its fhhist.dat row shows)
        self.last_min_clearance = MinClearance()
        # step counters for the timing breakdown of the benchmark
        self.timers = {"air_bearing": 0.0, "suspension": 0.0, "contact": 0.0}
        #: suspension solves (coupling passes) and Reynolds iterations so far
        self.counts = {"passes": 0, "reynolds": 0}
        deepest = float(np.max(model.hxy)) * model.hm if np.size(model.hxy) else 0.0
        self.fh_floor = -max(DIVERGED_DEPTH_FACTOR * deepest, DIVERGED_CLEARANCE_M)
        #: the variable-step loop (:mod:`.adaptive`): the step of the current coarse_step, the
        #: sub-steps of a crash interval and the matrix step of the suspension solves (None:
        #: the deck's dt, dtfac and matrices)
        self._step_dt = None
        self._crash_nsub = None
        self._matrix_dt = None
        # Newton coupling of the coarse steps (docs/numerics.md, switch `coupling_fixed_point`)
        self.newton = (None if model.profile.coupling_fixed_point
                       else NewtonCoupling(self, lambda a, b: relative_changes(a, b, self.legacy_conv),
                                           lambda e: not_converged(e, model.emax)))

    # ------------------------------------------------------------------ helpers
    def _floor(self, t: float, dfx: float):
        """hfloor − hsad at the nodes for time ``t`` and travel ``dfx`` (docs/numerics.md
        §4.5), or None."""
        if self.topo is None:
            return None
        b = self.m.bearing.numbers
        hf = self.topo.node_floor(t, dfx, b.ra / self.m.xl, b.ske)
        self.last_hfloor = hf
        return self.m.bearing.film_floor(self.topo, hf, t, dfx, b.ra / self.m.xl, b.ske)

    def _clearance(self, att: SliderAttitude, st) -> Clearance:
        return self.m.bearing.clearance(att.for_bearing(self.m.xg), self._floor(st.t, st.dfx))

    def _disktop_snapshot(self, t: float, dt: float) -> None:
        """``disktop``: after a converged (sub-)step, at its old time level
        (docs/file-formats.md §7.2)."""
        if self.topo is None or not self.topo.disk_analytic or self.last_hfloor is None:
            return
        write = getattr(self.sink, "disktop_snapshot", None)
        if write is not None:
            write(t, dt, self.last_hfloor)

    def _shock(self, t_new: float, pivot: int = 0):
        """acc_val at the new time level and the suspension body accelerations
        (docs/numerics.md §10)."""
        m = self.m
        acc, _ = shock_acceleration(m.shock, t_new, self.profile, pivot)
        if acc == 0.0:
            acc = 0.0   # the legacy assigns 0.0d0 outside the pulse (prints -0.0 in disk_atd)
        phi = self._phi()
        comps = suspension_shock_components(acc, m.shock_dir, phi, m.luls_opt, self.profile)
        return acc, comps

    def _asperity(self, clr: Clearance) -> AsperityResult:
        m = self.m
        if m.asperity is None:
            return AsperityResult()
        b = m.bearing.numbers
        return asperity_contact(m.asperity, x=self.x, y=self.y, h=clr.h, hxl=clr.hxl, hxr=clr.hxr,
                                hyu=clr.hyu, hyd=clr.hyd, xl=m.xl, hm=m.hm, xg=m.xg, yg=m.yg,
                                zg=m.zg, yl=m.yl, skew=b.ske, radius=b.ra,
                                disk_moving=m.bearing.disk_moving, p0=m.conditions.p0,
                                igp1=self.igp1, profile=self.profile)

    def _impact(self, clr: Clearance) -> ImpactResult:
        import time
        m = self.m
        t0 = time.perf_counter()
        r = m.impact(x=self.x, y=self.y, h=clr.h, hm=m.hm, xl=m.xl, yl=m.yl, xg=m.xg, yg=m.yg,
                     clearance=clr)
        self.timers["contact"] += time.perf_counter() - t0
        return r

    def _surface(self, st: RunState, clr: Clearance, prev_elec: SurfaceForce):
        """IMF (``calc_ABS_force`` with imf_opt = 1, lagged spacing) and electrostatic force."""
        m = self.m
        sf = m.surface
        imf = SurfaceForce()
        if self.imf_on:
            spa = st.spa if st.spa is not None else np.zeros((self.x.size, self.y.size))
            imf, spa = intermolecular_force(x=self.x, y=self.y, spacing=spa, xl=m.xl, yl=m.yl,
                                            xg=m.xg, yg=m.yg, hamaker_a=sf.hamaker_a,
                                            hamaker_b=sf.hamaker_b, igp1=self.igp1,
                                            profile=self.profile)
            st.spa = spa
        if not m.bearing.disk_moving:
            elec = prev_elec   # the legacy returns before zeroing when omega = 0
        else:
            elec = electrostatic_force(x=self.x, y=self.y, h=clr.h, hm=m.hm, xl=m.xl, yl=m.yl,
                                       xg=m.xg, yg=m.yg, potential=sf.potential,
                                       disk_moving=True, igp1=self.igp1)
        return imf, elec

    def _loads(self, f: ForceSet):
        a, asp, imp, imf, el = f.abs, f.asperity, f.impact, f.imf, f.elec
        return slider_loads_from_forces(
            f=a.f, xf=a.xf, yf=a.yf, xg=self.m.xg, yg=self.m.yg, xl=self.m.xl,
            ske=self.m.bearing.numbers.ske, fcr=asp.force, fcont=imp.force, fvdw=imf.force,
            felecst=el.force, txr=asp.pitch_moment, tyr=asp.roll_moment,
            fsctx=imp.pitch_moment, fscty=imp.roll_moment, tshear=a.tshear, rshear=a.rshear,
            yfvdw=imf.pitch_moment, xfvdw=imf.roll_moment, telecst=el.pitch_moment,
            relecst=el.roll_moment, fshear=a.fshear, zshear=a.zshear, tzr=asp.yaw_moment,
            frcoe=self.m.friction)

    def _solve_bearing(self, st: RunState, att: SliderAttitude, clr: Clearance, dt: float,
                       p_guess: np.ndarray) -> AirBearingState:
        import time
        t0 = time.perf_counter()
        ab = self.m.bearing.step(att.for_bearing(self.m.xg), dt, st.accepted, p_guess,
                                 clearance=clr)
        self.timers["air_bearing"] += time.perf_counter() - t0
        self.counts["reynolds"] += int(ab.iterations or 0)
        return ab

    def _solve_susp(self, st_susp, forces: ForceSet, act, shock, fine: bool, dt=None):
        import time
        t0 = time.perf_counter()
        tr = self.m.susp.solve(st_susp, self._loads(forces), vact=act.vact, aact=act.aact,
                               dact=act.dact, shock=shock, fine=fine, dt=dt,
                               matrix_dt=self._matrix_dt)
        self.timers["suspension"] += time.perf_counter() - t0
        self.counts["passes"] += 1
        return tr

    def _attitude_from(self, trial) -> SliderAttitude:
        # docs/numerics.md §9.5 item 7 / 11: zc = zc_susp - w_trn/hm, hx0 = hx0_susp + Dw_x L/hm,
        # hy = hy_susp + Dw_y L/hm (all zero without a disk model)
        d, m = self.disk_now, self.m
        return SliderAttitude(trial.zc_susp - (d.w / m.hm), trial.hx0_susp + (d.slope_x * m.xl / m.hm),
                              trial.hy_susp + (d.slope_y * m.xl / m.hm))

    def _check(self, att: SliderAttitude, where: str, t: float, step: int) -> None:
        """NaN / divergence detection: never write silent NaN rows (exit 3).

        ``t`` and ``step`` name the step being computed (the new time level)."""
        fh = att.hmin(self.m.xg) * self.m.hm
        if not att.finite():
            raise NumericalError(f"non-finite slider attitude ({where})", time=t, step=step)
        if abs(fh) > DIVERGED_FH_M:
            raise NumericalError(f"solution diverged: fly height {fh:.3e} m ({where})",
                                 time=t, step=step)
        if fh < self.fh_floor:
            raise NumericalError(f"solution diverged: fly height {fh:.3e} m, below {self.fh_floor:.3e} m "
                                 f"(3 x the deepest rail recess): the slider is inside the disk ({where})",
                                 time=t, step=step)
        m = self.m
        for name, v in (("pitch", att.hx0 * m.hm / m.xl), ("roll", att.hy * m.hm / m.xl)):
            if abs(v) > DIVERGED_ANGLE_RAD:
                raise NumericalError(f"solution diverged: {name} {abs(v):.3e} rad ({where})",
                                     time=t, step=step)

    def _check_clearance(self, mc: MinClearance, where: str, t: float, step: int) -> None:
        """A minimum clearance far inside the disk is divergence (exit 3)."""
        c = mc.value * self.m.hm
        if c < -DIVERGED_CLEARANCE_M:
            raise NumericalError(f"solution diverged: minimum clearance {c * 1e9:.4g} nm, below "
                                 f"-{DIVERGED_CLEARANCE_M * 1e9:.0f} nm: the slider is far inside the disk "
                                 f"({where})", time=t, step=step)

    @staticmethod
    def _advance_clock(t: float, dt: float, step: int) -> float:
        """t + dt, or a NumericalError when dt no longer changes t (the run would never end)."""
        t_new = t + dt
        if not t_new > t:
            raise NumericalError(f"the time step {dt:.3e} s no longer advances the clock at "
                                 f"t = {t:.9g} s", time=t, step=step)
        return t_new

    def _spa(self, st: RunState, att: SliderAttitude) -> None:
        """st.spa for the IMF of the next evaluation (docs/numerics.md §12.4: new time level)."""
        if self.imf_on:
            st.spa = self._spacing(att, st.t, st.dfx)

    def _spacing(self, att: SliderAttitude, t: float, dfx: float) -> np.ndarray:
        """spa(i, j) = nominal node spacing (m) + floor + 0.12 nm at time ``t``, travel ``dfx``."""
        m = self.m
        plane = (att.hmin(m.xg) - att.hx0 * (1.0 - self.x[:, None])
                 + att.hy * (self.y[None, :] - 0.5 * m.yl))
        if self.topo is None or not self.topo.disk.active:
            return (m.hxy + plane) * m.hm + 0.12e-9
        b = m.bearing.numbers
        hf = self.topo.node_floor(t, dfx, b.ra / m.xl, b.ske)
        return ((m.hxy + plane) * m.hm + m.hm * hf) + 0.12e-9

    def steady_loads(self, att: SliderAttitude, clr: Clearance, ab: AirBearingState):
        """Suspension loads and :class:`ForceSet` of the slider held at ``att`` (the steady
        solver of a deck): air bearing ``ab``, asperity contact, IMF with the attitude's own
        spacing at t = 0 (the time loop lags it one step; at a steady state the two
        coincide), electrostatic force; no bulk impact (a steady attitude must not crash)."""
        from types import SimpleNamespace
        holder = SimpleNamespace(spa=self._spacing(att, 0.0, 0.0) if self.imf_on else None)
        imf, elec = self._surface(holder, clr, SurfaceForce())
        forces = ForceSet(ab.forces, self._asperity(clr), ImpactResult(), imf, elec)
        return self._loads(forces), forces

    def _actuator_lag(self, st: RunState, t_new: float, dt: float):
        """A variable step (docs/numerics.md §19.7) loads the suspension with the actuator
        of max(t_new − dt_deck, 0), the fixed-step loop's one-step lag, for every step (a
        step shorter than dt_deck takes the actuator back from t_n), so that the tab's ramp
        target stays continuous in time when the steps shrink.  Sets ``st.act`` to those
        values and returns the state to put back before the actuator advances, or None."""
        m = self.m
        if self._step_dt is None or not self.actuator_moves or m.actuator.nap <= 1:
            return None
        ev = actuator_kinematics_at(m.actuator, st.act, max(t_new - m.dt, 0.0), dt)
        if ev is None:
            return None
        dact, vact, aact = ev
        kept = st.act
        st.act = replace(kept, dact=dact, vact=vact, aact=aact)
        return kept

    def _after_step_actuator(self, st: RunState, dt: float) -> None:
        """``adv_actuator`` at the new time, its log row, then the bearing numbers if needed."""
        m = self.m
        act = advance_actuator(m.actuator, st.act, st.t, dt)
        self.sink.actuator(act)
        if act.omega != 0.0 and self.actuator_moves:
            bn = m.bearing.move(act.omega, act.dact, act.vact)
            act = replace(act, ra=bn.ra, ske=bn.ske,
                          skeeft=bn.skeeft if bn.skeeft is not None else act.skeeft)
        st.act = act
        st.dfx = st.dfx + st.act.ra * dt * st.act.omega / m.xl

    def _min_clearance(self, clr: Clearance) -> MinClearance:
        h = clr.h
        k = int(np.argmin(h)) if np.all(np.isfinite(h)) else -1
        if k < 0:
            finite = np.where(np.isfinite(h), h, np.inf)
            k = int(np.argmin(finite))
            if not finite.flat[k] < 1.0e30:
                return MinClearance()
        i, j = divmod(k, h.shape[1])
        return MinClearance(float(h[i, j]), i, j)

    # ------------------------------------------------------------------ §12.1
    def initial(self) -> RunState:
        """docs/numerics.md §12.1: state and log rows at t = 0."""
        m = self.m
        clr0 = m.bearing.clearance(m.attitude0, self._floor(0.0, 0.0))
        ab0 = AirBearingState(m.attitude0, m.p0_steady.copy(), clr0,
                              m.bearing.forces(m.p0_steady, clr0), m.initial_residual, 0)
        st = RunState(t=0.0, step=0, attitude=SliderAttitude(m.attitude0.zc(m.xg), m.attitude0.hx0,
                                                            m.attitude0.hy),
                      susp=m.init.state, trial=None, accepted=ab0, p=ab0.p, act=m.actuator0,
                      dfx=0.0, forces=ForceSet(ab0.forces))
        imf, elec = self._surface(st, clr0, SurfaceForce())
        st.forces = ForceSet(ab0.forces, self._asperity(clr0), ImpactResult(), imf, elec)
        acc, comps = 0.0, suspension_shock_components(0.0, m.shock_dir, self._phi(), m.luls_opt,
                                                       self.profile)
        trial = self._solve_susp(st.susp, st.forces, st.act, comps, fine=False, dt=m.dt)
        st.trial = trial   # its acceleration is discarded: the committed state stays susp_0's
        st.acc_val = acc
        st.attitude = self._attitude_from(trial)
        self._check(st.attitude, "t = 0 suspension solve", 0.0, 0)
        self._spa(st, st.attitude)
        mc = self._min_clearance(clr0)
        self._check_clearance(mc, "t = 0 clearance", 0.0, 0)
        self.last_min_clearance = mc
        self.sink.group_a(st, mc, None)
        # adv_actuator at t = 0 (actuator row t = 0), disk row t = 0
        act = advance_actuator(m.actuator, st.act, 0.0, m.dt)
        self.sink.actuator(act)
        st.act = act
        self.sink.disk_atd(st)
        return st

    def _phi(self) -> float:
        m = self.m
        d = m.drive
        return slider_drive_angle(m.bearing.numbers.ra, d.xact, d.len_c2c, d.base_ang,
                                  self.profile)

    # ------------------------------------------------------------------ §12.2
    def coarse_step(self, st: RunState, dt=None, crash_substeps=None) -> RunState:
        """docs/numerics.md §12.2: one coarse step t_n -> t_n + dt (fine-stepped on a crash).

        ``dt`` (default the deck's): a step of that size with its own suspension matrix
        (docs/numerics.md §19); a crash then takes ``crash_substeps`` sub-steps of it."""
        m = self.m
        self._step_dt, self._crash_nsub = dt, crash_substeps
        self._matrix_dt = None if dt is None else float(dt)
        dt = m.dt if dt is None else float(dt)
        t_new = self._advance_clock(st.t, dt, st.step + 1)
        acc, comps = self._shock(t_new)
        st.acc_val = acc
        if self.disk is not None:
            self.disk_now = disk_step(self.disk, st, t_new, dt, acc, m.bearing.numbers)
        lagged = self._actuator_lag(st, t_new, dt)
        e = np.full(3, 1.0e4)
        att = st.attitude
        p_iter = st.p
        ab = None
        trial = None
        clr = None
        forces = None
        first = 1
        if self.newton is not None and m.bearing.disk_moving:
            nc = self.newton.step(st, t_new, dt, comps)
            if nc.fine:
                return self.fine_steps(st, nc.att, nc.p)
            att, p_iter, ab, trial, clr, forces = nc.att, nc.p, nc.ab, nc.trial, nc.clr, nc.forces
            first = MAX_COUPLING_ITERATIONS + 1 if nc.converged else 1
        for k in range(first, MAX_COUPLING_ITERATIONS + 1):
            clr = self._clearance(att, st)
            if clr.crash:
                return self.fine_steps(st, att, p_iter)
            pre, e_pre = att, e
            if m.bearing.disk_moving:
                ab = self._solve_bearing(st, att, clr, dt, p_iter)
            else:
                ab = AirBearingState(att.for_bearing(m.xg), p_iter, clr,
                                     m.bearing.forces(p_iter, clr, st.forces.abs), 0.0, 0, dt)
            p_iter = ab.p
            imf, elec = self._surface(st, clr, st.forces.elec)
            forces = ForceSet(ab.forces, self._asperity(clr), ImpactResult(), imf, elec)
            st.forces = forces
            trial = self._solve_susp(st.susp, forces, st.act, comps, fine=False)
            att = self._attitude_from(trial)
            self._check(att, "coupling iteration", t_new, st.step + 1)
            e = relative_changes(pre, att, self.legacy_conv)
            if k > DIVERGENCE_TEST_FROM and _diverging(e, e_pre, m.emax) and st.t > DIVERGENCE_TEST_AFTER_S:
                return self.fine_steps(st, att, p_iter)
            if not not_converged(e, m.emax):
                break
        self._check(att, "coupling iteration", t_new, st.step + 1)
        if not np.isfinite(ab.forces.f):
            raise NumericalError("non-finite air-bearing force", time=t_new, step=st.step + 1)
        mc = self._min_clearance(clr)
        self._check_clearance(mc, "coupling iteration", t_new, st.step + 1)
        self._disktop_snapshot(st.t, dt)
        # ---- commit (docs/numerics.md §12.2 item 5)
        st.t = t_new
        st.step += 1
        st.susp, events = m.susp.advance(st.susp, trial)
        st.trial = trial
        st.attitude = att
        st.disk = self.disk_now
        self.sink.group_b(st, events)
        self.sink.disk_atd(st)
        st.accepted = ab
        st.p = ab.p
        if lagged is not None:
            st.act = lagged
        self._after_step_actuator(st, dt)
        self._spa(st, att)
        self.last_min_clearance = mc
        self.sink.group_a(st, mc, None)
        return st

    # ------------------------------------------------------------------ §12.3
    def fine_steps(self, st: RunState, att: SliderAttitude, p_iter: np.ndarray) -> RunState:
        """docs/numerics.md §12.3: ``dtfac`` sub-steps of dt/dtfac from attitude ``att``."""
        m = self.m
        if self._crash_nsub == 0:
            raise CrashInStep()
        nsub = m.dtfac if self._crash_nsub is None else int(self._crash_nsub)
        dtf = (m.dt if self._step_dt is None else self._step_dt) / float(nsub)
        if self._step_dt is not None:
            self._matrix_dt = dtf
        maxima = FineMaxima()
        mc = MinClearance()
        legacy = self.legacy_conv
        single = self.profile.single_precision_literals
        st.fine_intervals += 1
        p = p_iter
        for ksub in range(1, nsub + 1):
            self._advance_clock(st.t, dtf, st.step + 1)
            e = np.full(3, 1.0e4)
            clr = self._clearance(att, st)
            crash = clr.crash
            impact = self._impact(clr) if crash else ImpactResult()
            acc, comps = self._shock(st.t + dtf)
            st.acc_val = acc
            if self.disk is not None:
                self.disk_now = self.disk.fine(ksub, nsub, m.bearing.numbers.ske)
                st.disk = self.disk_now
            trial = None
            ab = None
            for k in range(1, MAX_COUPLING_ITERATIONS + 1):
                pre, e_pre = att, e
                asp = self._asperity(clr)
                used = clamp_crashed(clr, m.hm) if crash else clr
                ab = self._solve_bearing(st, att, used, dtf, p)
                p = ab.p
                imf, elec = self._surface(st, used, st.forces.elec)
                forces = ForceSet(ab.forces, asp, impact, imf, elec)
                st.forces = forces
                trial = self._solve_susp(st.susp, forces, st.act, comps, fine=True)
                att = self._attitude_from(trial)
                self._check(att, "fine sub-step iteration", st.t + dtf, st.step + 1)
                clr = self._clearance(att, st)
                crash = clr.crash
                impact = self._impact(clr) if crash else ImpactResult()
                e = relative_changes(pre, att, legacy)
                if k > DIVERGENCE_TEST_FROM and _diverging(e, e_pre, m.emax):
                    r = OVER_RELAXATION
                    att = SliderAttitude(r * att.zc + (1.0 - r) * pre.zc,
                                         r * att.hx0 + (1.0 - r) * pre.hx0,
                                         r * att.hy + (1.0 - r) * pre.hy)
                if not not_converged(e, m.emax):
                    break
            self._check(att, "fine sub-step iteration", st.t + dtf, st.step + 1)
            self._disktop_snapshot(st.t, dtf)
            # ---- commit of the sub-step (docs/numerics.md §12.3 item 3)
            st.t = st.t + dtf
            st.fine_steps += 1
            st.susp, events = m.susp.advance(st.susp, trial)
            st.trial = trial
            self.sink.group_b(st, events)
            asp = self._asperity(clr)
            used = clamp_crashed(clr, m.hm, single_precision=single) if crash else clr
            ab = self._solve_bearing(st, att, used, dtf, p)
            p = ab.p
            imf, elec = self._surface(st, used, st.forces.elec)
            forces = ForceSet(ab.forces, asp, impact, imf, elec)
            st.forces = forces
            st.accepted = ab
            st.p = p
            # predictor solve for the next sub-step (not committed)
            pred = self._solve_susp(st.susp, forces, st.act, comps, fine=True)
            att = self._attitude_from(pred)
            st.attitude = att
            if asp.force > maxima.contact[0]:
                maxima = replace(maxima, contact=(asp.force, asp.pitch_moment, asp.roll_moment,
                                                  asp.area_ratio))
            if impact.force > maxima.impact[0]:
                maxima = replace(maxima, impact=(impact.force, impact.pitch_moment,
                                                 impact.roll_moment, 0.0))
            clr = self._clearance(att, st)
            mc = self._running_min(mc, clr)
            self._after_step_actuator(st, dtf)
            if not np.isfinite(ab.forces.f):
                raise NumericalError("non-finite air-bearing force", time=st.t, step=st.step + 1)
        self._check(att, "fine sub-step predictor", st.t, st.step + 1)
        self._check_clearance(mc, "fine sub-steps", st.t, st.step + 1)
        st.step += 1
        self._spa(st, att)
        self.last_min_clearance = mc
        self.sink.group_a(st, mc, maxima)
        self.sink.disk_atd(st)
        return st

    def _running_min(self, mc: MinClearance, clr: Clearance) -> MinClearance:
        """Running minimum over node heights, south faces (i = 2..nx-1, j = 2..ny) and
        west faces (i = 2..nx, j = 2..ny-1), in the legacy scan order (docs/numerics.md
        §12.3 item 3)."""
        cands = []
        h = clr.h
        k = int(np.argmin(h))
        cands.append((h.flat[k], divmod(k, h.shape[1])))
        s = clr.hxl[1:-1, 1:]
        k = int(np.argmin(s))
        i, j = divmod(k, s.shape[1])
        cands.append((s[i, j], (i + 1, j + 1)))
        w = clr.hyd[1:, 1:-1]
        k = int(np.argmin(w))
        i, j = divmod(k, w.shape[1])
        cands.append((w[i, j], (i + 1, j + 1)))
        for v, (i, j) in cands:
            if v < mc.value:
                mc = MinClearance(float(v), int(i), int(j))
        return mc
