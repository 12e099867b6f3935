"""The squeeze term's time rule of the FV air bearing: backward Euler, and the variable-step
BDF2 of the variable-step loop (docs/numerics.md §19.7)."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from cml_dluls.airbearing.fv.bearing_fv import BDF2_MAX_RATIO, FVAirBearing
from cml_dluls.airbearing.fv.solver_newton import MAX_NEWTON
from cml_dluls.io.tables import read_table

RNG = np.random.default_rng(7)
SHAPE = (6, 5)


def _level(ph_fn, h_fn, t, dt, old_ph=None):
    """A stand-in for an accepted AirBearingState at time t: P = PH/H on the heights H(t)."""
    h = h_fn(t)
    clr = SimpleNamespace(h=h, crash=False)
    return SimpleNamespace(p=ph_fn(t) / h, clearance=clr, dt=dt, old_ph=old_ph)


def _rate(rule, dt, previous, ph_new):
    """d(PH)/dt at the new level as the solver forms it: (H P − H_old P_old)/Δt_eff."""
    dt_eff, h_old, p_old = FVAirBearing.time_terms(SimpleNamespace(time_rule=rule), dt, previous)
    return (ph_new - h_old * p_old) / dt_eff


# a film whose P·H is quadratic in time at every node, on heights that change too
A = 1.0 + RNG.random(SHAPE)
B = RNG.standard_normal(SHAPE) * 1e5
C = RNG.standard_normal(SHAPE) * 1e11


def ph(t):
    return A + B * t + C * t * t


def height(t):
    return 2.0 + 0.3 * np.sin(1e5 * t) * np.ones(SHAPE)


@pytest.mark.parametrize("dt_prev,dt", [(1e-7, 1e-7), (1.6e-6, 4e-7), (2e-7, 3.9e-7),
                                        (1e-6, 1e-8)])
def test_bdf2_is_exact_for_a_film_quadratic_in_time(dt_prev, dt):
    t0 = 3e-6
    t1 = t0 + dt_prev
    t2 = t1 + dt
    previous = _level(ph, height, t1, dt_prev, old_ph=ph(t0))
    exact = B + 2.0 * C * t2
    got = _rate("bdf2", dt, previous, ph(t2))
    assert np.allclose(got, exact, rtol=1e-6, atol=1e-9 * np.max(np.abs(exact)))
    # backward Euler is the mean rate over the step: off by C·dt here
    euler = _rate("euler", dt, previous, ph(t2))
    assert np.allclose(euler, B + C * (t1 + t2), rtol=1e-9)
    assert np.max(np.abs(euler - exact)) > 1e-3 * np.max(np.abs(exact))


def test_bdf2_vanishes_on_a_steady_film():
    const = lambda t: A.copy()                      # noqa: E731
    h = lambda t: np.full(SHAPE, 1.7)               # noqa: E731
    previous = _level(const, h, 1e-6, 4e-7, old_ph=A.copy())
    # zero up to round-off of the two terms, each of size PH/dt
    assert np.allclose(_rate("bdf2", 7e-7, previous, A), 0.0, atol=1e-12 * np.max(A) / 7e-7)


def test_bdf2_falls_back_to_backward_euler_without_history_or_after_a_large_growth():
    t1 = 2e-6
    euler_terms = (1e-7, height(t1), ph(t1) / height(t1))
    no_history = _level(ph, height, t1, 1e-7, old_ph=None)
    first_step = _level(ph, height, t1, None, old_ph=ph(t1 - 1e-7))
    grown = _level(ph, height, t1, 1e-7 / (1.01 * BDF2_MAX_RATIO), old_ph=ph(t1 - 1e-7))
    rule = SimpleNamespace(time_rule="bdf2")
    for prev in (no_history, first_step, grown):
        dt_eff, h_old, p_old = FVAirBearing.time_terms(rule, 1e-7, prev)
        assert dt_eff == euler_terms[0]
        assert h_old is prev.clearance.h and p_old is prev.p
    # the default rule of the bearing is backward Euler whatever the history
    full = _level(ph, height, t1, 1e-7, old_ph=ph(t1 - 1e-7))
    dt_eff, _, p_old = FVAirBearing.time_terms(SimpleNamespace(time_rule="euler"), 1e-7, full)
    assert dt_eff == 1e-7 and p_old is full.p


def test_variable_steps_through_the_start_up_crash_converge_every_reynolds_solve(shared,
                                                                                 case_copy):
    """steady-98 from the deck start touches the disk within the first microsecond; the
    two-step rule across the floored film would leave the Reynolds iteration at its limit
    (docs/numerics.md §19.7), backward Euler there converges."""
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "steady-98")
    run_case(d, tf=2.0e-6, time_step="adaptive")
    ts = read_table(d / "timestep.dat")
    assert len(ts) > 5 and np.min(ts[:, 1]) < 5e-8      # it did shrink the steps at the contact
    per_pass = ts[:, 4] / ts[:, 3]
    assert np.max(per_pass) < MAX_NEWTON


def test_a_fixed_step_run_after_a_variable_step_run_is_backward_euler(shared, tmp_path):
    """A model run with variable steps and then with the deck's fixed step gives the fixed
    rows of a fresh model: each run sets its own time rule.  The two-step rule carried into
    the fixed-step run moves fly height, pitch and roll by about 1e-4 of their size within
    20 steps; a reused model otherwise differs from a fresh one only by the solver's kept
    factorisations (about 1e-8)."""
    from cml_dluls.case import read_case
    from cml_dluls.profiles import CORRECTED
    from cml_dluls.simulation.adaptive import AdaptiveSettings
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.setup import build_model
    case = read_case(shared / "oracle" / "shock-steady")
    reused = build_model(case, CORRECTED)
    run_model(reused, tmp_path / "adaptive", max_steps=20,
              adaptive=AdaptiveSettings.for_model(reused))
    run_model(reused, tmp_path / "fixed-after", max_steps=20)
    run_model(build_model(case, CORRECTED), tmp_path / "fixed-fresh", max_steps=20)
    after = read_table(tmp_path / "fixed-after" / "fhhist.dat")[:, 1:4]
    fresh = read_table(tmp_path / "fixed-fresh" / "fhhist.dat")[:, 1:4]
    assert after.shape == fresh.shape
    assert np.max(np.abs(after - fresh) / np.max(np.abs(fresh), axis=0)) < 1e-6
