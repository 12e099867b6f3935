"""Error estimate and step-size controller of the variable-step loop (docs/numerics.md §19).

* :func:`zx_local_error` -- the Zienkiewicz-Xie (1991) a-posteriori estimate of the
  local displacement error of a Newmark step, e ≈ (β − 1/6) dt² (a_{n+1} − a_n);
* :class:`ErrorNorm` -- its scaled norm over the slider DOFs (fly height, pitch, roll
  in the natural scales of the flying slider) and the other structural suspension DOFs;
* :class:`StepController` -- the step factor (tol / e)^(1/3) with safety and
  growth / shrink limits, quantised onto a ladder of step sizes (few distinct
  suspension and disk factorisations), bounded by dt_min and dt_max;
* :func:`shock_breakpoints` -- the times a step must land on (pulse start, end and
  kinks, the user table's samples).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["zx_local_error", "ErrorNorm", "StepController", "shock_breakpoints", "breakpoints",
           "DEFAULT_TOL", "DEFAULT_DT_MAX_FACTOR", "DT_MIN_FACTOR"]

#: default tolerance of the scaled local error per step (docs/numerics.md §19.2)
DEFAULT_TOL = 1.0e-3
#: default dt_max as a multiple of the deck's dt
DEFAULT_DT_MAX_FACTOR = 16.0
#: dt_min as a fraction of the deck's dt (a step at dt_min is accepted whatever its error)
DT_MIN_FACTOR = 1.0 / 256.0
#: step sizes per octave of the ladder dt_ref 2^(k / LADDER)
LADDER = 4
#: controller constants: safety factor, largest growth, smallest shrink per step
SAFETY = 0.9
GROW_MAX = 2.0
SHRINK_MIN = 0.2
#: natural scales: fly height scale within [FH_SCALE_MIN, FH_SCALE_MAX] (m), pitch scale
#: within [PITCH_SCALE_MIN, PITCH_SCALE_MAX] (rad); the other suspension DOFs are measured
#: in SUSPENSION_SCALE times those: the slider DOFs drive the control, the others guard
#: against gross errors only (their high modes, excited by a tab landing on the ramp, are
#: resolved no better by the deck's fixed step, and the slider does not feel them)
FH_SCALE_MIN, FH_SCALE_MAX = 1.0e-9, 5.0e-8
PITCH_SCALE_MIN, PITCH_SCALE_MAX = 1.0e-5, 1.0e-3
SUSPENSION_SCALE = 1000.0


def zx_local_error(beta: float, dt: float, a0: np.ndarray, a1: np.ndarray) -> np.ndarray:
    """Zienkiewicz-Xie local displacement error of a Newmark step from a0 to a1:
    (β − 1/6) dt² (a1 − a0) (exact to leading order for a smooth solution)."""
    return (beta - 1.0 / 6.0) * dt * dt * (np.asarray(a1, float) - np.asarray(a0, float))


@dataclass(frozen=True)
class ErrorNorm:
    """Scaled norm of the local error: max of |e_z| / s_h, |e_pitch| / s_p,
    |e_roll| / s_p over the slider DOFs and of the RMS of the other structural DOFs (the
    lift tab excluded),
    each over its scale (translations s_h, rotations s_p, times SUSPENSION_SCALE).
    Suspension units: mm and rad."""

    beta: float
    uz: int
    rotx: int
    roty: int
    others_trans: np.ndarray
    others_rot: np.ndarray
    s_h_mm: float
    s_p: float

    @classmethod
    def for_model(cls, m) -> "ErrorNorm":
        susp = m.susp
        d = susp.params.dofs
        fh0 = abs(m.attitude0.hmin) * m.hm
        s_h = min(max(fh0, FH_SCALE_MIN), FH_SCALE_MAX)
        pitch0 = abs(m.attitude0.hx0) * m.hm / m.xl
        s_p = min(max(pitch0, PITCH_SCALE_MIN), PITCH_SCALE_MAX)
        # the tab DOF follows the ramp's prescribed motion while on it: its acceleration
        # jumps are the constraint's, not a truncation error
        skip = set(d.slider) | {d.tab}
        others = np.array([i for i in range(susp.n) if i not in skip], dtype=int)
        types = susp.dof_type[others] if others.size else np.zeros(0, dtype=int)
        return cls(beta=float(susp.params.newmark.beta), uz=d.uz, rotx=d.rotx, roty=d.roty,
                   others_trans=others[(types >= 1) & (types <= 3)],
                   others_rot=others[types >= 4], s_h_mm=s_h * 1e3, s_p=s_p)

    def attitude_scales(self, m) -> np.ndarray:
        """The scales of the slider attitude (zc, hx0, hy) in units of h_m: the fly-height
        scale for all three (hx0 and hy are the clearance changes across the slider's
        length that pitch and roll make, so a change of any of them by the scale moves the
        clearance somewhere under the slider by about the scale)."""
        s_z = self.s_h_mm * 1e-3 / m.hm
        return np.array([s_z, s_z, s_z])

    def __call__(self, dt: float, a0: np.ndarray, a1: np.ndarray,
                 a_prev: np.ndarray | None = None, fh: float = 0.0, pitch: float = 0.0) -> float:
        """The scaled error of a step from accelerations a0 to a1.  ``a_prev``: the
        acceleration before a0; the other suspension DOFs then use the two-step means
        (a1 + a0)/2 - (a0 + a_prev)/2 = (a1 - a_prev)/2 as the acceleration change, which
        removes the period-2 chatter of the non-dissipative rule (β = 1/4) on stiff,
        light DOFs (a displacement of nanometres with alternating accelerations) and equals
        a1 - a0 to leading order for a smooth solution.  ``fh`` (m) and ``pitch`` (rad): the
        slider's current fly height and pitch; a slider flying higher or steeper than at
        t = 0 (load/unload) is measured against those instead."""
        e = zx_local_error(self.beta, dt, a0, a1)
        s_h = max(self.s_h_mm, abs(fh) * 1e3)
        s_p = max(self.s_p, abs(pitch))
        parts = [abs(e[self.uz]) / s_h, abs(e[self.roty]) / s_p, abs(e[self.rotx]) / s_p]
        if a_prev is not None:
            e = zx_local_error(self.beta, dt, 0.5 * np.asarray(a_prev, float), 0.5 * np.asarray(a1, float))
        for idx, s in ((self.others_trans, self.s_h_mm), (self.others_rot, self.s_p)):
            if idx.size:
                parts.append(float(np.sqrt(np.mean((e[idx] / (SUSPENSION_SCALE * s)) ** 2))))
        r = max(parts)
        return r if math.isfinite(r) else math.inf


@dataclass
class StepController:
    """Step sizes on the ladder dt_ref 2^(k / LADDER) within [dt_min, dt_max]."""

    tol: float
    dt_ref: float
    dt_min: float
    dt_max: float

    def quantise(self, dt: float) -> float:
        """The largest ladder step <= dt, within [dt_min, dt_max]."""
        dt = min(max(dt, self.dt_min), self.dt_max)
        k = math.floor(LADDER * math.log2(dt / self.dt_ref) + 1e-9)
        q = self.dt_ref * 2.0 ** (k / LADDER)
        return min(max(q, self.dt_min), self.dt_max)

    def accept(self, err: float, dt: float) -> bool:
        return err <= self.tol or dt <= self.dt_min * (1.0 + 1e-12)

    def next_dt(self, err: float, dt: float, accepted: bool) -> float:
        """(tol / e)^(1/3) with the safety factor; at most GROW_MAX after an accepted
        step (not above 1 after a rejected one), at least SHRINK_MIN."""
        if err <= 0.0:
            fac = GROW_MAX
        elif not math.isfinite(err):
            fac = SHRINK_MIN
        else:
            fac = SAFETY * (self.tol / err) ** (1.0 / 3.0)
        fac = min(max(fac, SHRINK_MIN), GROW_MAX if accepted else SAFETY)
        return self.quantise(dt * fac)


def shock_breakpoints(sp, t_end: float) -> list[float]:
    """Times in (0, t_end] where the shock pulse has a kink: start and end of a half-sine
    or square pulse, the start of the sine and decaying sine, every sample of a user
    table (piecewise linear)."""
    pts: list[float] = []
    mod = getattr(sp, "shk_mod", 0)
    if mod in (1, 2):
        pts = [sp.t_start, sp.t_start + sp.t_shock]
    elif mod in (3, 4):
        pts = [sp.t_start]
    elif mod == 5 and sp.user_table is not None:
        pts = [float(v) for v in np.asarray(sp.user_table, float)[:, 0]]
    return sorted({float(p) for p in pts if 0.0 < p <= t_end})


def breakpoints(m, t_end: float) -> list[float]:
    """Every time a step of model ``m`` lands on: the shock's kinks and the samples of
    the actuator's acceleration and spindle-speed profiles."""
    pts = set(shock_breakpoints(m.shock, t_end))
    for tab in (m.actuator.accel_table, m.actuator.speed_table):
        if tab is not None and np.size(tab):
            pts.update(float(v) for v in np.asarray(tab, float).reshape(-1, 2)[:, 0])
    return sorted(p for p in pts if 0.0 < p <= t_end)
