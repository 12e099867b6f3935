"""The variable-step loop (``--time-step adaptive``, docs/numerics.md §19).

:class:`AdaptiveLoop` advances a :class:`~.state.RunState` by accepted steps of the
:class:`~.stepper.Stepper` (``coarse_step(st, dt)``): each attempt is measured by the
:class:`~.step_control.ErrorNorm` of its Zienkiewicz-Xie estimate, a rejected attempt
is undone (the run state, the operating point of the air bearing, the disk) and
redone with the controller's smaller step.  Steps land on the breakpoints
(:func:`~.step_control.breakpoints`) and on the last output time; a step with a
contact-element or ramp status change or a crash is accepted only at the contact step
size (the deck's dt / dtfac; a crash interval is split into sub-steps no longer than
that).  The stepper writes into a recorder; the real output sink receives the rows
of the output grid from the dense output (:mod:`.dense_output`), and every accepted
step one ``timestep.dat`` row.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional

import numpy as np

from ..errors import InputError, NumericalError
from .dense_output import DenseStep, min_clearance_at, susp_rates
from .setup import AIR_BEARINGS
from .state import MinClearance, RunState, SliderAttitude
from .step_control import (DEFAULT_DT_MAX_FACTOR, DEFAULT_TOL, DT_MIN_FACTOR, LADDER, SHRINK_MIN,
                           ErrorNorm, StepController, breakpoints)
from .stepper import MAX_COUPLING_ITERATIONS, CrashInStep

#: coupling passes of an accepted step from which the next step does not grow (a step whose
#: coupling iteration reaches MAX_COUPLING_ITERATIONS passes is rejected)
PASSES_NO_GROWTH = 8
#: accepted steps after which the coupling ceiling rises by one rung of the ladder
CAP_RAISE_STEPS = 24
LADDER_RUNG = 2.0 ** (1.0 / LADDER)
#: the Newton coupling of a step is converged when its last change of zc, hx0 and hy, each
#: over the fly-height scale of the error norm, is below this fraction of the tolerance
#: (a looser coupling makes the accelerations, hence the error estimate, noisy: more
#: rejected steps, not fewer passes)
COUPLING_TOL_FRACTION = 0.1
#: the variable-step loop keeps the coupling's stiffness over steps within this factor of the
#: step it was evaluated at (the ladder moves the step by 2^(1/4) per rung; a kept stiffness
#: that stops contracting is refreshed by the coupling itself): on shock-steady 46 instead of
#: 99 stiffness evaluations for the same number of coupling passes
STIFFNESS_DT_RATIO = 4.0


__all__ = ["Recorder", "AdaptiveLoop", "AdaptiveSettings", "output_times", "check_time_step",
           "ADAPTIVE_PROFILES"]


class Recorder:
    """The stepper's sink during an attempt: keeps what the output rows need."""

    def __init__(self):
        self.reset()

    def reset(self):
        self.events = []
        self.mc = MinClearance()
        self.fine = None
        self.disktop = None

    def group_a(self, st, mc, fine):
        self.mc, self.fine = mc, fine

    def group_b(self, st, events):
        self.events.extend(events)

    def actuator(self, act):
        pass

    def disk_atd(self, st):
        pass

    def disktop_snapshot(self, t, dt, hfloor):
        self.disktop = (t, dt, hfloor)


def output_times(dt_out: float, tf: float, n: Optional[int] = None) -> np.ndarray:
    """The output grid: t accumulated as the fixed-step loop does (t += dt) until the
    first time past ``tf`` (the loop ``IF (t .LE. tf)``), or ``n`` steps."""
    ts = []
    t = 0.0
    while True:
        t = t + dt_out
        ts.append(t)
        if n is not None:
            if len(ts) >= n:
                break
        elif not t <= tf:
            break
    return np.array(ts)


@dataclasses.dataclass
class _Saved:
    st: RunState
    conditions: object
    disk: Optional[tuple]
    disk_now: object
    last_hfloor: object
    counts: dict


class AdaptiveLoop:
    """Accepted steps from the t = 0 state until the last output time."""

    def __init__(self, model, stepper, sink, times: np.ndarray, *, tol: float, dt_max: float,
                 dt_min: float, breakpoints, timestep_writer=None):
        m = model
        self.m, self.stepper, self.sink = m, stepper, sink
        self.times = np.asarray(times, float)
        self.k_next = 0                       # index of the next output time
        self.t_end = float(self.times[-1])
        self.bps = sorted(set([b for b in breakpoints if b < self.t_end] + [self.t_end]))
        self.ctrl = StepController(tol=float(tol), dt_ref=m.dt, dt_min=dt_min, dt_max=dt_max)
        self.norm = ErrorNorm.for_model(m)
        if stepper.newton is not None:
            stepper.newton.step_test = (self.norm.attitude_scales(m), COUPLING_TOL_FRACTION * float(tol))
            stepper.newton.stiffness_dt_ratio = STIFFNESS_DT_RATIO
        self.contact_dt = m.dt / float(max(1, m.dtfac))
        self.dt = self.ctrl.quantise(m.dt)
        self.recorder = Recorder()
        self.timestep_writer = timestep_writer
        self.accepted = 0
        self.rejected = 0
        #: rejected attempts by cause
        self.causes = {"error": 0, "coupling": 0, "status": 0, "failure": 0}
        #: step ceiling from the last coupling failure (one ladder rung below the failed
        #: step), raised by a rung every CAP_RAISE_STEPS accepted steps
        self.cap = math.inf
        #: suspension accelerations before the last accepted step (None after a status change)
        self.a_prev = None
        self._since_cap = 0
        self.last_mc = MinClearance()
        self.done = False

    # ------------------------------------------------------------ save / restore
    def _save(self, st: RunState) -> _Saved:
        s = self.stepper
        m = self.m
        disk = None
        if m.disk is not None:
            pl = m.disk.plate
            disk = (pl.w.copy(), pl.v.copy(), pl.a.copy(), m.disk.prv, m.disk.cur, m.disk.f0)
        copy = dataclasses.replace(st, p=st.p.copy(),
                                   spa=None if st.spa is None else st.spa.copy())
        return _Saved(copy, m.bearing.conditions, disk, s.disk_now, s.last_hfloor, dict(s.counts))

    def _restore(self, sv: _Saved) -> RunState:
        s, m = self.stepper, self.m
        if m.bearing.conditions != sv.conditions:
            m.bearing.set_conditions(sv.conditions)
        if sv.disk is not None:
            pl = m.disk.plate
            pl.w, pl.v, pl.a = sv.disk[0].copy(), sv.disk[1].copy(), sv.disk[2].copy()
            m.disk.prv, m.disk.cur, m.disk.f0 = sv.disk[3:]
        s.disk_now, s.last_hfloor = sv.disk_now, sv.last_hfloor
        return dataclasses.replace(sv.st, p=sv.st.p.copy(),
                                   spa=None if sv.st.spa is None else sv.st.spa.copy())

    def _predicted(self, st: RunState, dt: float) -> RunState:
        """The state with the coupling iteration's first attitude moved along the
        suspension's velocity and acceleration (u + dt v + dt^2/2 a of the slider DOFs):
        a start closer to the new level than the old attitude, for fewer passes (the
        fixed-point coupling; the Newton coupling predicts from the last levels itself)."""
        if st.step == 0 or self.stepper.newton is not None:
            return st                  # the Newton coupling extrapolates its own first iterate
        v, a = susp_rates(self.m, st.susp.v), susp_rates(self.m, st.susp.a)
        d = dt * v + 0.5 * dt * dt * a
        att = st.attitude
        pred = SliderAttitude(att.zc + float(d[0]), att.hx0 + float(d[1]), att.hy + float(d[2]))
        return dataclasses.replace(st, attitude=pred)

    # ------------------------------------------------------------ one accepted step
    def _limited(self, t: float, dt: float) -> float:
        """dt shortened to land on the next breakpoint; when the step would leave less than
        a quarter step before it, the remainder is split into two equal steps.  The result
        never exceeds ``dt``, so a rejected step is always redone smaller."""
        for b in self.bps:
            if b > t * (1.0 + 1e-14) + 1e-18:
                if t + dt >= b:
                    return b - t
                if t + 1.25 * dt >= b:
                    return 0.5 * (b - t)
                break
        return dt

    def step(self, st: RunState) -> RunState:
        """One accepted step; writes the output rows it passes and its timestep row."""
        s, m = self.stepper, self.m
        real_sink = s.sink
        s.sink = self.recorder
        rejected_here = 0
        try:
            while True:
                proposed = self.dt
                dt = self._limited(st.t, proposed)
                saved = self._save(st)
                self.recorder.reset()
                # a crash is accepted only at the contact step, in one sub-step; a larger
                # step stops at the crash (CrashInStep) and is redone smaller
                nsub = 1 if dt <= self.contact_dt * (1.0 + 1e-9) else 0
                at_min = dt <= self.ctrl.dt_min * (1.0 + 1e-12)
                try:
                    new = s.coarse_step(self._predicted(st, dt), dt=dt, crash_substeps=nsub)
                except CrashInStep:
                    st = self._restore(saved)
                    rejected_here += 1
                    self.causes["status"] += 1
                    self.dt = max(self.contact_dt, self.ctrl.quantise(dt * 0.25))
                    continue
                except NumericalError:
                    if at_min:
                        raise
                    st = self._restore(saved)
                    rejected_here += 1
                    self.causes["failure"] += 1
                    self.dt = self.ctrl.quantise(dt * SHRINK_MIN)
                    continue
                n = m.susp.n
                a0 = saved.st.susp.a if saved.st.step > 0 or saved.st.trial is None \
                    else saved.st.trial.a
                att = new.attitude
                err = self.norm(dt, a0[:n], new.susp.a[:n], self.a_prev,
                                fh=att.hmin(m.xg) * m.hm, pitch=att.hx0 * m.hm / m.xl)
                passes = s.counts["passes"] - saved.counts["passes"]
                crash = new.fine_intervals > saved.st.fine_intervals
                event = bool(self.recorder.events) or crash
                if event:
                    if dt > self.contact_dt * (1.0 + 1e-9):
                        st = self._restore(saved)
                        rejected_here += 1
                        self.causes["status"] += 1
                        self.dt = max(self.contact_dt, self.ctrl.quantise(dt * 0.25))
                        continue
                elif not at_min and (passes >= MAX_COUPLING_ITERATIONS
                                     or not self.ctrl.accept(err, dt)):
                    st = self._restore(saved)
                    rejected_here += 1
                    if passes >= MAX_COUPLING_ITERATIONS:
                        self.causes["coupling"] += 1
                        self.cap = self.ctrl.quantise(dt / LADDER_RUNG)
                        self._since_cap = 0
                        self.dt = min(self.cap, self.ctrl.next_dt(err, dt, False))
                    else:
                        self.causes["error"] += 1
                        self.dt = self.ctrl.next_dt(err, dt, False)
                    continue
                break
        finally:
            s.sink = real_sink
        self.rejected += rejected_here
        self.accepted += 1
        self.a_prev = None if event else np.array(a0[:m.susp.n], dtype=float)
        reyn = s.counts["reynolds"] - saved.counts["reynolds"]
        nxt = self.ctrl.next_dt(0.0 if event else err, dt, True)
        if dt < proposed:                    # shortened onto a breakpoint
            nxt = max(nxt, self.ctrl.quantise(proposed))
        if not event and passes >= PASSES_NO_GROWTH:
            # the coupling iteration nears its pass limit: no growth (fewer rejections)
            nxt = min(nxt, self.ctrl.quantise(dt))
        elif math.isfinite(self.cap):
            self._since_cap += 1
            if self._since_cap >= CAP_RAISE_STEPS:
                self.cap = self.cap * LADDER_RUNG
                self._since_cap = 0
        self.dt = min(nxt, max(self.cap, self.ctrl.dt_min))
        if crash:
            # while the film stays crashed every step is a crash step: propose the contact
            # step again instead of a grown step that would stop at the crash and be redone
            self.dt = min(self.dt, self.contact_dt)
        if self.timestep_writer is not None:
            self.timestep_writer.write(new.t, dt, err, float(passes), float(reyn),
                                       float(rejected_here))
        self._write_rows(saved.st, new)
        if self.recorder.disktop is not None:
            real_sink.disktop_snapshot(*self.recorder.disktop)
        if new.t >= self.t_end * (1.0 - 1e-12):
            self.done = True
        return new

    # ------------------------------------------------------------ dense output
    def _write_rows(self, prev: RunState, new: RunState) -> None:
        """Rows at every output time in (prev.t, new.t], in the order of a coarse step's
        commit: group B, disk, actuator, group A."""
        events = list(self.recorder.events)
        mc_prev, mc_new = self.last_mc, self.recorder.mc
        sink = self.stepper.sink
        t_hi = new.t * (1.0 + 1e-12)
        dense = None
        while self.k_next < self.times.size and self.times[self.k_next] <= t_hi:
            tk = float(self.times[self.k_next])
            if dense is None:
                dense = DenseStep(self.m, prev, new)
            sk = dense.at(tk, self.k_next + 1)
            frac = 1.0 if new.t == prev.t else (tk - prev.t) / (new.t - prev.t)
            mc = min_clearance_at(mc_prev, mc_new, frac)
            sink.group_b(sk, events)
            events = []
            sink.disk_atd(sk)
            sink.actuator(sk.act)
            sink.group_a(sk, mc, self.recorder.fine)
            self.k_next += 1
        self.last_mc = mc_new


#: the profiles that run error-controlled steps (the legacy and oracle profiles keep the
#: deck's fixed step: their outputs are the reference builds')
ADAPTIVE_PROFILES = ("corrected",)

#: time rule of the FV squeeze term under variable steps (second order; backward Euler's
#: first-order error grows with the step and the estimate on the structure does not see it)
VARIABLE_STEP_TIME_RULE = "bdf2"
#: ... and under the deck's fixed step (the legacy's backward Euler)
FIXED_STEP_TIME_RULE = "euler"


def check_time_step(time_step: str, profile, air_bearing: str, tol, dt_max, output_dt) -> None:
    """InputError (exit 2) for an unknown mode or air bearing, a profile the variable-step
    loop does not support, or a non-positive tolerance / step bound."""
    if time_step not in ("fixed", "adaptive"):
        raise InputError("--time-step", None, f"must be 'fixed' or 'adaptive', got {time_step!r}")
    if time_step == "fixed":
        for name, v in (("--tol", tol), ("--dt-max", dt_max), ("--output-dt", output_dt)):
            if v is not None:
                raise InputError(name, None, f"{name} needs --time-step adaptive")
        return
    base = str(profile.name).split("+")[0]
    if base not in ADAPTIVE_PROFILES:
        raise InputError("--time-step", None, f"adaptive time steps need the corrected profile; "
                                              f"the {base} profile runs the deck's fixed dt")
    if air_bearing not in AIR_BEARINGS:
        raise InputError("--air-bearing", None, f"unknown air bearing {air_bearing!r}")
    for name, v in (("--tol", tol), ("--dt-max", dt_max), ("--output-dt", output_dt)):
        if v is not None and not (math.isfinite(float(v)) and float(v) > 0.0):
            raise InputError(name, None, f"must be a finite number > 0, got {v!r}")


@dataclasses.dataclass
class AdaptiveSettings:
    """Tolerance, step bounds and output grid of a variable-step run."""

    tol: float
    dt_max: float
    dt_min: float
    output_dt: float
    writer: Optional[object] = None
    _loop: Optional[AdaptiveLoop] = None

    @classmethod
    def for_model(cls, m, *, tol=None, dt_max=None, output_dt=None) -> "AdaptiveSettings":
        """The settings of a variable-step run of model ``m`` (defaults of §19)."""
        dt_out = m.dt if output_dt is None else float(output_dt)
        return cls(tol=DEFAULT_TOL if tol is None else float(tol),
                   dt_max=DEFAULT_DT_MAX_FACTOR * m.dt if dt_max is None else float(dt_max),
                   dt_min=DT_MIN_FACTOR * m.dt, output_dt=dt_out)

    def loop(self, m, stepper, sink, out_dir, max_rows=None) -> AdaptiveLoop:
        """The loop of a run writing ``timestep.dat`` into ``out_dir``."""
        from ..io.outputs import TIMESTEP_FILE, TimeHistoryWriter
        from pathlib import Path
        self.writer = TimeHistoryWriter(Path(out_dir) / TIMESTEP_FILE.filename, TIMESTEP_FILE)
        times = output_times(self.output_dt, m.tf, max_rows)
        self._loop = AdaptiveLoop(m, stepper, sink, times, tol=self.tol, dt_max=self.dt_max,
                                  dt_min=min(self.dt_min, self.dt_max),
                                  breakpoints=breakpoints(m, float(times[-1])),
                                  timestep_writer=self.writer)
        return self._loop

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()

    def stats(self) -> dict:
        lp = self._loop
        if lp is None:
            return {}
        return {"accepted_steps": lp.accepted, "rejected_steps": lp.rejected,
                "rejected_by": dict(lp.causes),
                "time_step": "adaptive"}
