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
from functools import lru_cache

import numpy as np

from ..structure.shock import shock_acceleration
from .state import MinClearance, RunState, SliderAttitude

__all__ = ["lerp_plan", "DenseStep", "min_clearance_at", "susp_rates"]


def _hermite_weights(t0: float, t1: float, t: float) -> tuple:
    """(h00, h10 h, h01, h11 h): the weights of y0, v0, y1, v1 of the cubic Hermite
    interpolant of (y, dy/dt) at t0, t1, evaluated at t."""
    h = t1 - t0
    s = (t - t0) / h
    s2, s3 = s * s, s * s * s
    h00 = 2 * s3 - 3 * s2 + 1
    h10 = s3 - 2 * s2 + s
    h01 = -2 * s3 + 3 * s2
    h11 = s3 - s2
    return h00, h10 * h, h01, h11 * h


@lru_cache(maxsize=None)
def _init_fields(cls) -> tuple:
    """Names of the fields of the dataclass ``cls`` that its ``__init__`` takes."""
    return tuple(f.name for f in dataclasses.fields(cls) if f.init)


class _Constant:
    """The plan of a value that does not change with s (it is b itself)."""

    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def __call__(self, s):
        return self.value


def lerp_plan(a, b):
    """(1 - s) a + s b as a function of s, for floats and equal-shape float arrays, field by
    field for dataclasses; anything else (ints, bools, tuples, None, mismatched shapes) is
    b.  The work that does not depend on s (type dispatch, field lists, the differences
    b - a) is done once."""
    if a is None or b is None:
        return _Constant(b)
    if isinstance(b, bool) or isinstance(b, (int, np.integer)) and not isinstance(b, float):
        return _Constant(b)
    if isinstance(b, (float, np.floating)) and isinstance(a, (float, int, np.floating)):
        fa = float(a)
        d = float(b) - fa
        return lambda s: fa + s * d
    if isinstance(b, np.ndarray):
        if isinstance(a, np.ndarray) and a.shape == b.shape and b.dtype.kind == "f":
            d = b - a
            return lambda s: a + s * d
        return _Constant(b)
    if dataclasses.is_dataclass(b) and type(a) is type(b):
        return _dataclass_plan(a, b)
    return _Constant(b)


def _dataclass_plan(a, b):
    """lerp_plan of two instances of one dataclass: a new instance, field by field (the
    fields equal to b's own are passed as they are)."""
    cls = type(b)
    fixed, floats, subs = {}, [], []
    for name in _init_fields(cls):
        x, y = getattr(a, name), getattr(b, name)
        if type(y) is float and type(x) is float:
            floats.append((name, x, y - x))
            continue
        plan = lerp_plan(x, y)
        if isinstance(plan, _Constant):
            fixed[name] = plan.value
        else:
            subs.append((name, plan))

    def at(s):
        kw = dict(fixed)
        for name, x, d in floats:
            kw[name] = x + s * d
        for name, plan in subs:
            kw[name] = plan(s)
        return cls(**kw)
    return at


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


def _fields_of(obj) -> dict:
    """The ``__init__`` arguments that rebuild the dataclass instance ``obj``."""
    return {name: getattr(obj, name) for name in _init_fields(type(obj))}


class DenseStep:
    """The dense output of one accepted step from ``prev`` to ``new``: :meth:`at` gives
    the state at a time in [prev.t, new.t].  The parts of the interpolants that do not
    depend on the output time (end values, differences, field lists) are formed once."""

    def __init__(self, m, prev: RunState, new: RunState):
        self.m, self.prev, self.new = m, prev, new
        n = m.susp.n
        s0, s1 = prev.susp, new.susp
        self._u = lerp_plan(s0.u, s1.u)
        self._u_ends = (s0.u[:n], s1.u[:n], s0.v[:n], s1.v[:n])
        self._n = n
        self._susp_fields = _fields_of(s1)
        self._susp_plans = tuple((name, lerp_plan(getattr(s0, name), getattr(s1, name)))
                                 for name in ("v", "a", "ramp_u", "ramp_v", "ramp_a"))
        # the attitude: Hermite of the suspension part (Python floats: the same operations
        # as on the 3-vectors), plus the disk part linear in time
        a0 = np.array([prev.attitude.zc, prev.attitude.hx0, prev.attitude.hy])
        a1 = np.array([new.attitude.zc, new.attitude.hx0, new.attitude.hy])
        q0, q1 = _susp_attitude(m, s0.u), _susp_attitude(m, s1.u)
        r0, r1 = susp_rates(m, s0.v), susp_rates(m, s1.v)
        e0, e1 = a0 - q0, a1 - q1
        self._att = tuple(zip(q0.tolist(), r0.tolist(), q1.tolist(), r1.tolist(),
                              e0.tolist(), (e1 - e0).tolist()))
        self._trial = None
        if prev.trial is not None and new.trial is not None:
            self._trial = (_fields_of(new.trial), lerp_plan(prev.trial.fldz, new.trial.fldz))
        self._fields = _fields_of(new)
        self._plans = tuple((name, lerp_plan(getattr(prev, name), getattr(new, name)))
                            for name in ("p", "act", "dfx", "forces", "disk"))

    def at(self, t: float, step: int) -> RunState:
        """The state at ``t``, numbered ``step`` (the output row's index)."""
        m, prev, new = self.m, self.prev, self.new
        t0, t1 = prev.t, new.t
        s = 0.0 if t1 == t0 else (t - t0) / (t1 - t0)
        w00, w10, w01, w11 = _hermite_weights(t0, t1, t)
        y0, y1, v0, v1 = self._u_ends
        u = self._u(s)
        u[:self._n] = w00 * y0 + w10 * v0 + w01 * y1 + w11 * v1
        kw = dict(self._susp_fields)
        kw["u"] = u
        for name, plan in self._susp_plans:
            kw[name] = plan(s)
        susp = type(new.susp)(**kw)
        att = [w00 * q0 + w10 * r0 + w01 * q1 + w11 * r1 + (e0 + s * de)
               for q0, r0, q1, r1, e0, de in self._att]
        trial = new.trial
        if self._trial is not None:
            kw = dict(self._trial[0])
            kw["fldz"] = self._trial[1](s)
            trial = type(trial)(**kw)
        acc, _ = shock_acceleration(m.shock, t, m.profile, 0)
        kw = dict(self._fields)
        for name, plan in self._plans:
            kw[name] = plan(s)
        kw.update(t=t, step=step, attitude=SliderAttitude(float(att[0]), float(att[1]),
                                                          float(att[2])),
                  susp=susp, trial=trial, acc_val=0.0 if acc == 0.0 else acc)
        return type(new)(**kw)


def min_clearance_at(prev: MinClearance, new: MinClearance, s: float) -> MinClearance:
    """The minimum clearance, linear in time; its node is that of the step's end."""
    if not (prev.value < 1.0e30 and new.value < 1.0e30):
        return new
    return MinClearance(prev.value + s * (new.value - prev.value), new.i, new.j)
