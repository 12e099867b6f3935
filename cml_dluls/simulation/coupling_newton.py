"""Newton coupling of the slider attitude with the time-stepped air bearing
(docs/numerics.md, switch `coupling_fixed_point`; the dissertation's section 5.3).

One coarse step looks for the attitude q = (zc, hx0, hy) of the new time level at which the
suspension's Newmark trial, loaded by the forces of the air-bearing step at q, returns q:

    G(q) = q − Φ(q) = 0,      Φ(q) = attitude of the suspension solve with loads L(q).

The fixed point of docs/numerics.md §12.2 iterates q ← Φ(q).  Newton uses

    G'(q) = I − S·K,          S = dΦ/dL (the Newmark trial is linear in the loads),
                              K = dL/dq (the algorithmic stiffness of the air-bearing step),

and q ← q + (I − S·K)⁻¹ (Φ(q) − q).  Each pass costs one air-bearing solve and one
suspension solve, as a fixed-point pass; the test is the fixed point's (relative changes of
zc, hx0, hy between q and Φ(q) against emax), and a converged step commits what a converged
fixed-point pass commits (the air bearing at q, the trial at Φ(q)).

* S (3×3, attitude in h_m per mN and mN·mm of F_z, M_pitch, M_roll) from unit-load solves of
  the reduced system, cached per step size, factor status (contacts, ramp) and f_fac.
* K from :meth:`~cml_dluls.airbearing.interface.AirBearing.force_sensitivity` (air-bearing
  force and moments only: the asperity, intermolecular, electrostatic and shear loads are
  left out of the Jacobian, not out of the residual).  It changes slowly from step to step,
  so it is kept (modified Newton) and refreshed when a pass does not converge after a
  Newton update, and when the step size changes.
* First iterate: the attitudes of the last three levels extrapolated quadratically to the
  new one (:data:`PREDICTOR_ORDER`), the pressure iterate linearly from the last two; a
  step then often converges at its first pass.
* A crash at the first iterate fine-steps the interval, as in the fixed point.  Fallback: a
  bearing without the stiffness, a Newton update that crashes, a pass with a fresh stiffness
  that does not halve the change, or no convergence within :data:`MAX_NEWTON_PASSES` returns
  unconverged, and the stepper continues with the fixed point from the last Φ(q).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np

from ..airbearing.interface import AirBearingState
from ..contact.impact import ImpactResult
from .state import ForceSet, SliderAttitude

__all__ = ["NewtonCoupling", "CouplingResult", "MAX_NEWTON_PASSES", "UNIT_LOAD"]

#: Newton passes (air-bearing solves) before the fixed point takes over
MAX_NEWTON_PASSES = 6
#: a pass with a fresh stiffness whose largest relative change exceeds this fraction of the
#: previous one is not contracting: the fixed point takes over
CONTRACTION = 0.5
#: a pass with a kept stiffness must reduce the largest relative change at least this much,
#: else the stiffness is refreshed (a kept stiffness that contracts this well costs fewer
#: air-bearing solves than a fresh evaluation)
KEPT_CONTRACTION = 0.2
#: start each step from the attitudes of the last steps extrapolated to the new level
PREDICTOR = True
#: degree of that extrapolation (2: through the last three levels)
PREDICTOR_ORDER = 2
#: ... and the pressure iterate linearly from the pressures of the last two levels
PRESSURE_PREDICTOR = True
#: weights of the extrapolation to t_{n+1} from q_n, q_{n-1}, ... (equal intervals)
_EXTRAPOLATION = {1: (2.0, -1.0), 2: (3.0, -3.0, 1.0)}
#: start each step from the linearly implicit predictor (:meth:`NewtonCoupling._linear_predictor`)
LINEAR_PREDICTOR = True
#: ... with the last step's load drift ((L_n − L_{n−1}) − K (q_n − q_{n−1})) · dt / dt_{n−1}
LOAD_DRIFT = True
#: secant (Broyden) updates of the kept Jacobian between passes
BROYDEN = True
#: a stiffness is kept for steps within this factor of the step it was evaluated at (the
#: squeeze term scales with 1/dt; a kept stiffness that stops converging is refreshed)
STIFFNESS_DT_RATIO = 1.5
#: the slider loads of the Jacobian: S has these columns, K these rows (the pressure acts
#: through the first three; the film shear through all six, its in-plane force moving the
#: slider's attitude through the gimbal)
LOADS = ("fz", "m_pitch", "m_roll", "fx", "fy", "m_yaw")
#: the stiffness includes the film shear's direct dependence on the clearance
SHEAR_STIFFNESS = True
#: central-difference step of that shear part (units of h_m)
SHEAR_DIFF_STEP = 1.0e-4
#: unit loads of the suspension sensitivity (mN, mN·mm; the trial is linear in them)
UNIT_LOAD = 100.0


def _vec(att: SliderAttitude) -> np.ndarray:
    """(zc, hx0, hy) of an attitude as an array."""
    return np.array([att.zc, att.hx0, att.hy])


@dataclass
class CouplingResult:
    """Outcome of :meth:`NewtonCoupling.step`: ``fine`` = a crash (fine-step from ``att`` with
    ``p``); ``converged`` = commit ``ab``, ``trial``, ``att`` (= Φ of the last pass), ``clr``,
    ``forces``; otherwise the fixed point continues from ``att``, ``p``."""

    converged: bool
    fine: bool
    att: SliderAttitude
    p: np.ndarray
    ab: Optional[AirBearingState] = None
    trial: object = None
    clr: object = None
    forces: Optional[ForceSet] = None
    e: Optional[np.ndarray] = None
    passes: int = 0


class NewtonCoupling:
    """Newton coupling for a :class:`~.stepper.Stepper` (module docstring).

    ``changes(pre, new)`` the coupling error measures and ``open_(e)`` the not-converged test
    of the stepper (the fixed point's).  ``stats`` counts steps, passes (air-bearing solves),
    stiffness evaluations, suspension sensitivities and fallbacks.
    """

    def __init__(self, stepper, changes: Callable, open_: Callable):
        self.stp = stepper
        self.changes = changes
        self.open_ = open_
        #: (scales of zc, hx0, hy in h_m, limit): the variable-step loop's test of a
        #: converged step, |Δq| / scale <= limit, in place of ``changes``/``open_``
        self.step_test: Optional[tuple] = None
        #: a kept stiffness serves steps within this factor of the step it was evaluated at
        self.stiffness_dt_ratio = STIFFNESS_DT_RATIO
        self.stiffness: Optional[np.ndarray] = None
        self.stiffness_dt: Optional[float] = None
        #: (key, 3×3 Jacobian of G) kept from pass to pass and step to step, secant-updated;
        #: re-formed as I − S·K when S or K changes
        self._jac: Optional[tuple] = None
        #: (t, q, L) of the last two levels, for the load drift of the linear predictor
        self._levels: list = []
        self._susp: dict = {}
        self._history: list = []
        self.stats = {"steps": 0, "passes": 0, "stiffness": 0, "suspension": 0,
                      "fallbacks": 0}

    # ------------------------------------------------------------------ sensitivities
    def suspension_sensitivity(self, st, trial, loads, comps) -> np.ndarray:
        """dΦ/dL (h_m per mN, mN·mm; columns :data:`LOADS`) of the Newmark trial of ``st``."""
        s = st.susp
        key = (tuple(s.closed), bool(s.ramp_on), float(trial.dt), float(trial.ffac))
        out = self._susp.get(key)
        if out is not None:
            return out
        base = np.array([trial.zc_susp, trial.hx0_susp, trial.hy_susp])
        out = np.zeros((3, len(LOADS)))
        for j, name in enumerate(LOADS):
            tr = self._trial(st, replace(loads, **{name: getattr(loads, name) + UNIT_LOAD}), comps)
            out[:, j] = (np.array([tr.zc_susp, tr.hx0_susp, tr.hy_susp]) - base) / UNIT_LOAD
        self._susp[key] = out
        self.stats["suspension"] += 1
        return out

    def _trial(self, st, loads, comps):
        """The Newmark trial of ``st`` under the slider loads ``loads`` (the step's matrix;
        not counted as a coupling pass)."""
        return self.stp.m.susp.solve(st.susp, loads, vact=st.act.vact, aact=st.act.aact,
                                     dact=st.act.dact, shock=comps, fine=False,
                                     matrix_dt=self.stp._matrix_dt)

    def shear_stiffness(self, st, ab: AirBearingState, att: SliderAttitude,
                        forces: ForceSet) -> np.ndarray:
        """dL/dq of the slider loads at the fixed pressure of ``ab``: the film's shear, which
        depends on the clearance directly (its moments about the pivot are a tenth of the
        pressure moments' stiffness at a few nanometres), by central differences of the
        load conversion along zc, hx0 and hy (the pressure integrals do not change)."""
        stp = self.stp
        keep = stp.last_hfloor
        out = np.zeros((len(LOADS), 3))
        q0 = _vec(att)
        for j in range(3):
            rows = []
            for sgn in (1.0, -1.0):
                q = q0.copy()
                q[j] += sgn * SHEAR_DIFF_STEP
                clr = stp._clearance(SliderAttitude(*q), st)
                if clr.crash:
                    stp.last_hfloor = keep
                    return out
                f = stp.m.bearing.forces(ab.p, clr, ab.forces)
                ld = stp._loads(replace(forces, abs=f))
                rows.append(np.array([getattr(ld, name) for name in LOADS]))
            out[:, j] = (rows[0] - rows[1]) / (2.0 * SHEAR_DIFF_STEP)
        stp.last_hfloor = keep
        return out

    def load_stiffness(self, ab: AirBearingState, previous: AirBearingState, st=None,
                       att: Optional[SliderAttitude] = None,
                       forces: Optional[ForceSet] = None) -> Optional[np.ndarray]:
        """dL/dq: d(L)/d(zc, hx0, hy) (rows :data:`LOADS`, mN and mN·mm per h_m) of the air
        bearing's step (None where the bearing does not provide its stiffness): the pressure
        part in the F_z, M_pitch, M_roll rows; with ``st``, ``att`` and ``forces`` (the pass's
        state, attitude and forces) the shear part in every row (:meth:`shear_stiffness`)."""
        m = self.stp.m
        a = m.bearing.force_sensitivity(ab, previous)
        if a is None:
            return None
        out = (self.shear_stiffness(st, ab, att, forces)
               if SHEAR_STIFFNESS and st is not None else np.zeros((len(LOADS), 3)))
        xg, yg, xl = m.xg, m.yg, m.xl
        # hmin = zc + hx0 (1 − xg): d(hmin, hx0, hy)/d(zc, hx0, hy)
        chain = np.array([[1.0, 1.0 - xg, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        # F_z = 1e3 F; M_pitch = −1e6 (M_x − xg L F); M_roll = −1e6 (M_y − yg L F)
        to_loads = np.array([[1.0e3, 0.0, 0.0], [1.0e6 * xg * xl, -1.0e6, 0.0],
                             [1.0e6 * yg * xl, 0.0, -1.0e6]])
        self.stats["stiffness"] += 1
        out[:3] += to_loads @ a @ chain
        return out

    def _linear_predictor(self, st, dt: float, comps) -> Optional[SliderAttitude]:
        """The first iterate of a linearly implicit step: the Newmark trial with the last
        level's loads L_n (plus their drift, :data:`LOAD_DRIFT`) gives Φ_0; with the loads
        linearised about the last attitude q_n, L ≈ L_n + K (q − q_n), the trial's attitude is
        Φ_0 + S K (q − q_n), whose fixed point q = q_n + (I − S K)⁻¹ (Φ_0 − q_n) follows the
        stiff air-bearing response through the step, which no extrapolation of past levels
        can (one suspension solve, no air-bearing solve).  Levels at or after ``st.t`` (a
        rejected and redone step) are dropped from the load history."""
        stp = self.stp
        loads = stp._loads(st.forces)
        qn = _vec(st.attitude)
        lv = np.array([getattr(loads, k) for k in LOADS])
        past = [h for h in self._levels if h[0] < st.t]
        self._levels = (past + [(st.t, qn, lv)])[-2:]
        if past and LOAD_DRIFT:
            # the load change of the last step that its attitude change does not explain
            # (the pressure's own evolution: squeeze, relaxation), per unit time, carried
            # over the new step
            t0, q0, l0 = past[-1]
            drift = ((lv - l0) - self.stiffness @ (qn - q0)) * (dt / (st.t - t0))
            loads = replace(loads, **{k: getattr(loads, k) + float(v)
                                      for k, v in zip(LOADS, drift)})
        trial = self._trial(st, loads, comps)
        sens = self.suspension_sensitivity(st, trial, loads, comps)
        g = _vec(stp._attitude_from(trial)) - qn
        try:
            dq = np.linalg.solve(np.eye(3) - sens @ self.stiffness, g)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(dq)):
            return None
        return SliderAttitude(*(qn + dq))

    def _predicted(self, st, dt: float):
        """First iterates: the attitudes of the last levels extrapolated to the new level by
        the polynomial through them (degree ``PREDICTOR_ORDER``; the exact weights of
        ``_EXTRAPOLATION`` for equal intervals, Lagrange weights of the actual times for
        the variable steps of the adaptive loop), the pressure iterate linearly from the
        last two pressures (``PRESSURE_PREDICTOR``).  Levels at or after ``st.t`` (those of
        a rejected and redone step) are dropped from the history."""
        q, p = st.attitude, st.p
        past = [h for h in self._history if h[0] < st.t]
        self._history = (past + [(st.t, q, p)])[-PREDICTOR_ORDER:] if PREDICTOR_ORDER else []
        order = min(PREDICTOR_ORDER, len(past))
        if order == 0:
            return q, p
        run = list(reversed(past))[:order]            # newest first
        times = [st.t] + [t0 for t0, _, _ in run]
        equal = all(abs(times[0] - t0 - k * dt) <= 1e-6 * dt for k, t0 in enumerate(times))
        pts = [q] + [qq for _, qq, _ in run]
        if equal:
            w = _EXTRAPOLATION[order]
        else:
            t_new = st.t + dt
            w = [float(np.prod([(t_new - tj) / (ti - tj) for j, tj in enumerate(times) if j != i]))
                 for i, ti in enumerate(times)]
        q1 = SliderAttitude(*(sum(c * getattr(a, f) for c, a in zip(w, pts))
                              for f in ("zc", "hx0", "hy")))
        t0, _, p0 = run[0]
        if PRESSURE_PREDICTOR and p0.shape == p.shape:
            if equal:
                p = np.maximum(2.0 * p - p0, 0.5 * p)
            else:
                p = np.maximum(p + (dt / (st.t - t0)) * (p - p0), 0.5 * p)
        return q1, p

    # ------------------------------------------------------------------ one step
    def step(self, st, t_new: float, dt: float, comps) -> CouplingResult:
        """The coupling iteration of one coarse step of length ``dt`` (module docstring)."""
        stp = self.stp
        self.stats["steps"] += 1
        if self.stiffness_dt is not None and not (
                self.stiffness_dt / self.stiffness_dt_ratio <= dt
                <= self.stiffness_dt * self.stiffness_dt_ratio):
            self.stiffness = None
        att, p = self._predicted(st, dt) if PREDICTOR else (st.attitude, st.p)
        if LINEAR_PREDICTOR and self.stiffness is not None and st.step > 0:
            lin = self._linear_predictor(st, dt, comps)
            if lin is not None:
                att = lin
        clr = stp._clearance(att, st)
        if clr.crash and att is not st.attitude:
            att = st.attitude                  # the extrapolation alone must not crash a step
            clr = stp._clearance(att, st)
        e_prev = None
        fresh = False
        q_last = g_last = None
        for k in range(1, MAX_NEWTON_PASSES + 1):
            if k > 1:
                clr = stp._clearance(att, st)
            if clr.crash and k == 1:
                return CouplingResult(False, True, att, p, passes=0)
            if clr.crash:
                break                          # a Newton update crashed: the fixed point decides
            ab = stp._solve_bearing(st, att, clr, dt, p)
            self.stats["passes"] += 1
            p = ab.p
            imf, elec = stp._surface(st, clr, st.forces.elec)
            forces = ForceSet(ab.forces, stp._asperity(clr), ImpactResult(), imf, elec)
            st.forces = forces
            loads = stp._loads(forces)
            trial = stp._solve_susp(st.susp, forces, st.act, comps, fine=False)
            new = stp._attitude_from(trial)
            stp._check(new, "coupling iteration", t_new, st.step + 1)
            q = _vec(att)
            g = _vec(new) - q                  # Φ(q) − q
            if self.step_test is None:
                e = self.changes(att, new)
                converged = not self.open_(e)
            else:
                scales, limit = self.step_test
                e = np.abs(g) / scales
                converged = not bool(np.any(e > limit))
            if converged:
                return CouplingResult(True, False, new, p, ab, trial, clr, forces, e, k)
            e_now = float(np.max(e))
            if k > 1 and not fresh:
                if not e_now < KEPT_CONTRACTION * e_prev:
                    self.stiffness = None      # a kept stiffness contracts too slowly: refresh
            elif k > 1 and not e_now < CONTRACTION * e_prev:
                break                          # a fresh one does not contract: fixed point
            e_prev = e_now
            if self.stiffness is None:
                t0 = time.perf_counter()
                self.stiffness = self.load_stiffness(ab, st.accepted, st, att, forces)
                stp.timers["air_bearing"] += time.perf_counter() - t0
                self.stiffness_dt = dt
                fresh = True
                if self.stiffness is None:
                    break
            sens = self.suspension_sensitivity(st, trial, loads, comps)
            key = (id(sens), id(self.stiffness))
            if fresh or self._jac is None or self._jac[0] != key:
                self._jac = (key, np.eye(3) - sens @ self.stiffness)
                q_last = None
            elif BROYDEN and q_last is not None:
                # secant (Broyden) update of the kept Jacobian of G(q) = q - Φ(q) from the
                # last two passes: the kept stiffness is off by the state's change since it
                # was evaluated, and the update removes that error along the steps taken
                sv, yv = q - q_last, g_last - g
                ss = float(sv @ sv)
                if ss > 0.0:
                    jac = self._jac[1]
                    self._jac = (key, jac + np.outer(yv - jac @ sv, sv) / ss)
            q_last, g_last = q, g
            jac = self._jac[1]
            try:
                dq = np.linalg.solve(jac, g)
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(dq)):
                break
            att = SliderAttitude(att.zc + dq[0], att.hx0 + dq[1], att.hy + dq[2])
        self.stats["fallbacks"] += 1
        return CouplingResult(False, False, new, p, ab, trial, clr, forces, e, k)
