"""Dense output of the variable-step loop: the state at an output time between two
accepted steps (docs/numerics.md §19.6).

The structural suspension DOFs and the slider attitude are cubic Hermite interpolants
of displacement and velocity at both ends of the step (the attitude's disk part, whose
velocity the loop does not keep, is linear); every other float and array of the state
(forces, pressure, actuator, disk reading, travel) is linear in time; discrete values
(contact statuses, ramp status, grid indices of the minimum clearance) are those of the
step's end.  The shock acceleration is evaluated at the output time itself.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..structure.shock import shock_acceleration
from .state import MinClearance, RunState, SliderAttitude

__all__ = ["hermite", "lerp", "state_at", "min_clearance_at", "susp_rates"]


def hermite(t0: float, t1: float, y0, y1, v0, v1, t: float):
    """Cubic Hermite interpolant of (y, dy/dt) at t0, t1, evaluated at t."""
    h = t1 - t0
    s = (t - t0) / h
    s2, s3 = s * s, s * s * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    return h00 * y0 + h10 * h * v0 + h01 * y1 + h11 * h * v1


def lerp(a, b, s: float):
    """(1 - s) a + s b for floats and equal-shape float arrays, field by field for
    dataclasses; anything else (ints, bools, tuples, None, mismatched shapes) is b."""
    if a is None or b is None:
        return b
    if isinstance(b, bool) or isinstance(b, (int, np.integer)) and not isinstance(b, float):
        return b
    if isinstance(b, (float, np.floating)) and isinstance(a, (float, int, np.floating)):
        return float(a) + s * (float(b) - float(a))
    if isinstance(b, np.ndarray):
        if isinstance(a, np.ndarray) and a.shape == b.shape and b.dtype.kind == "f":
            return a + s * (b - a)
        return b
    if dataclasses.is_dataclass(b) and type(a) is type(b):
        changes = {}
        for f in dataclasses.fields(b):
            if not f.init:
                continue
            changes[f.name] = lerp(getattr(a, f.name), getattr(b, f.name), s)
        return dataclasses.replace(b, **changes)
    return b


def _susp_attitude(m, u):
    """(zc, hx0, hy) of the suspension displacements alone (no disk part)."""
    p, s = m.susp.params, m.susp.static
    d = p.dofs
    hm, xl = p.height_scale, p.slider_length
    return np.array([(u[d.uz] - s.zslider0) * 1e-3 / hm,
                     -(u[d.roty] - s.pslider0 + p.pitch_static) * xl / hm,
                     -(u[d.rotx] - s.rslider0 + p.roll_static) * xl / hm])


def susp_rates(m, v):
    p = m.susp.params
    d = p.dofs
    hm, xl = p.height_scale, p.slider_length
    return np.array([v[d.uz] * 1e-3 / hm, -v[d.roty] * xl / hm, -v[d.rotx] * xl / hm])


def state_at(m, prev: RunState, new: RunState, t: float, step: int) -> RunState:
    """The state at ``t`` in [prev.t, new.t], numbered ``step`` (the output row's index)."""
    t0, t1 = prev.t, new.t
    s = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
    n = m.susp.n
    s0, s1 = prev.susp, new.susp
    u = lerp(s0.u, s1.u, s)
    u[:n] = hermite(t0, t1, s0.u[:n], s1.u[:n], s0.v[:n], s1.v[:n], t)
    susp = dataclasses.replace(s1, u=u, v=lerp(s0.v, s1.v, s), a=lerp(s0.a, s1.a, s),
                               ramp_u=lerp(s0.ramp_u, s1.ramp_u, s),
                               ramp_v=lerp(s0.ramp_v, s1.ramp_v, s),
                               ramp_a=lerp(s0.ramp_a, s1.ramp_a, s))
    a0 = np.array([prev.attitude.zc, prev.attitude.hx0, prev.attitude.hy])
    a1 = np.array([new.attitude.zc, new.attitude.hx0, new.attitude.hy])
    q0, q1 = _susp_attitude(m, s0.u), _susp_attitude(m, s1.u)
    herm = hermite(t0, t1, q0, q1, susp_rates(m, s0.v), susp_rates(m, s1.v), t)
    att = herm + lerp(a0 - q0, a1 - q1, s)
    trial = new.trial
    if prev.trial is not None and trial is not None:
        trial = dataclasses.replace(trial, fldz=lerp(prev.trial.fldz, trial.fldz, s))
    acc, _ = shock_acceleration(m.shock, t, m.profile, 0)
    return dataclasses.replace(
        new, t=t, step=step, attitude=SliderAttitude(float(att[0]), float(att[1]), float(att[2])),
        susp=susp, trial=trial, p=lerp(prev.p, new.p, s), act=lerp(prev.act, new.act, s),
        dfx=lerp(prev.dfx, new.dfx, s), forces=lerp(prev.forces, new.forces, s),
        acc_val=0.0 if acc == 0.0 else acc, disk=lerp(prev.disk, new.disk, s))


def min_clearance_at(prev: MinClearance, new: MinClearance, s: float) -> MinClearance:
    """The minimum clearance, linear in time; its node is that of the step's end."""
    if not (prev.value < 1.0e30 and new.value < 1.0e30):
        return new
    return MinClearance(prev.value + s * (new.value - prev.value), new.i, new.j)
