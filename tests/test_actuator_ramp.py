"""Actuator kinematics (adv_actuator, calc_bearing_number geometry), spindle
speed, ramp profile and the tab-ramp impact/release conditions
(legacy-numerics.md sections 7.1, 7.2, 9.6, 9.7; issues 4/5)."""
from __future__ import annotations

import math
import types
from dataclasses import replace

import numpy as np
import pytest

from cml_dluls.errors import InputError, NumericalError
from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED
from cml_dluls.structure.actuator import (TWOPI, ActuatorParams, actuator_geometry,
                                          actuator_induced_velocity, actuator_log_row,
                                          advance_actuator, disk_relative_velocity, effective_skew,
                                          initial_actuator_state, spindle_speed)
from cml_dluls.structure.ramp import DiskRampLimiter, RampProfile, ramp_height
from cml_dluls.structure.suspension import SuspensionModel
from cml_dluls.structure.suspension_params import (ContactElementSpec, InitialAttitude, LulsMode,
                                                   NewmarkParams, SliderDofMap, SliderLoads,
                                                   SuspensionParams)

XACT = 0.0135


# ---------------------------------------------------------------- actuator
def act(**kw):
    base = dict(iact=1, xact=XACT, dact0=0.0, vact0=0.0, skew_idema_deg=5.5, ra0=0.027,
                ra_inner=0.015, ra_outer=0.047, rpm=10000.0)
    base.update(kw)
    return ActuatorParams(**base)


def march(p, t_end, dt, profile=CORRECTED):
    s = initial_actuator_state(p, profile)
    rows = [s]
    n = int(round(t_end / dt))
    for k in range(1, n + 1):
        s = advance_actuator(p, s, k * dt, dt)
        rows.append(s)
    return rows


def test_constant_acceleration_profile_closed_form():
    a0, v0, d0 = 2.0e3, -1.0, 1e-3
    p = act(dact0=d0, vact0=v0, accel_table=[[0.0, a0], [1e-3, a0]])
    rows = march(p, 1.5e-3, 1e-6)
    for s in rows[1:1000:97]:
        t = s.t
        assert s.aact == pytest.approx(a0)
        assert s.vact == pytest.approx(v0 + a0 * t, rel=1e-12, abs=1e-12)
        assert s.dact == pytest.approx(d0 + v0 * t + 0.5 * a0 * t * t, rel=1e-12, abs=1e-15)
    # after the profile: constant velocity, continuous angle
    t1 = 1e-3
    s = rows[-1]
    assert s.aact == 0.0
    assert s.vact == pytest.approx(v0 + a0 * t1, rel=1e-12)
    assert s.dact == pytest.approx(d0 + v0 * t1 + 0.5 * a0 * t1 ** 2 + (v0 + a0 * t1) * (s.t - t1),
                                   rel=1e-10)


def test_linear_acceleration_segments_integrate_analytically():
    # a(t): 0 -> 4e3 over [0, 1 ms], then 4e3 -> -4e3 over [1, 2 ms]
    p = act(vact0=0.5, accel_table=[[0.0, 0.0], [1e-3, 4e3], [2e-3, -4e3]])
    rows = march(p, 2e-3, 1e-6)

    def exact(t):
        if t <= 1e-3:
            m = 4e6
            return m * t, 0.5 + m * t ** 2 / 2, 0.5 * t + m * t ** 3 / 6
        m = -8e6
        v1, d1 = 0.5 + 4e6 * 1e-6 / 2, 0.5e-3 + 4e6 * 1e-9 / 6
        tau = t - 1e-3
        return 4e3 + m * tau, v1 + 4e3 * tau + m * tau ** 2 / 2, d1 + v1 * tau + 4e3 * tau ** 2 / 2 + m * tau ** 3 / 6

    for s in rows[1::131]:
        a, v, d = exact(s.t)
        assert s.aact == pytest.approx(a, rel=1e-9, abs=1e-6)
        assert s.vact == pytest.approx(v, rel=1e-10)
        assert s.dact == pytest.approx(d, rel=1e-9)


def test_nap_0_or_1_freezes_the_actuator():
    for table in ([], [[0.0, 5e3]]):
        p = act(vact0=-2.0, dact0=1e-3, accel_table=table)
        rows = march(p, 1e-4, 1e-6)
        assert all(s.dact == 1e-3 and s.vact == -2.0 and s.aact == 0.0 for s in rows)


def test_spindle_speed_profile_and_validation():
    p = act(rpm=7200.0, speed_table=[[0.0, 7200.0], [1e-3, 3600.0], [2e-3, 3600.0]])
    w0 = TWOPI * 7200 / 60
    assert spindle_speed(p, 0.0, 0.0) == pytest.approx(w0)
    assert spindle_speed(p, 0.5e-3, 0.0) == pytest.approx(0.75 * w0, rel=1e-12)
    assert spindle_speed(p, 5e-3, 0.0) == pytest.approx(0.5 * w0, rel=1e-12)
    assert spindle_speed(act(), 1.0, 123.0) == 123.0      # nsp = 0: unchanged
    with pytest.raises(InputError, match="t = 0"):
        act(rpm=7200.0, speed_table=[[1e-4, 7200.0]])
    with pytest.raises(InputError, match="rpm"):
        act(rpm=7200.0, speed_table=[[0.0, 5400.0]])


def test_rotary_actuator_geometry():
    p = act()
    ske0 = TWOPI * (-5.5) / 360.0
    ra, ske = actuator_geometry(p, 0.0)
    assert ra == pytest.approx(0.027, rel=1e-14) and ske == pytest.approx(ske0, rel=1e-14)
    # the slider stays on the circle of radius xact about the pivot (r_ref, xact cos ske0)
    raref = 0.027 + XACT * math.sin(ske0)
    for dact in (-0.05, -0.01, 0.02):
        ra, ske = actuator_geometry(p, dact)
        ang = ske - dact - ske0
        x, y = ra * math.cos(ang), ra * math.sin(ang)
        assert math.hypot(x - raref, y - XACT * math.cos(ske0)) == pytest.approx(XACT, rel=1e-12)
    # negative dact moves the slider outward: dra/ddact = -xact cos ske0
    h = 1e-7
    dra = (actuator_geometry(p, h)[0] - actuator_geometry(p, -h)[0]) / (2 * h)
    assert dra == pytest.approx(-XACT * math.cos(ske0), rel=1e-6)
    with pytest.raises(NumericalError, match="outer"):
        actuator_geometry(act(ra_outer=0.0275), -0.1)
    assert actuator_geometry(act(iact=0), 0.3) == (0.027, ske0)


def test_actuator_induced_velocity_reference_vs_current_skew():
    p = act()
    ske = 0.3
    ul = actuator_induced_velocity(p, -10.0, ske, LEGACY)
    uc = actuator_induced_velocity(p, -10.0, ske, CORRECTED)
    assert ul == pytest.approx((-10 * XACT * math.sin(p.ske_init), -10 * XACT * math.cos(p.ske_init)))
    assert uc == pytest.approx((-10 * XACT * math.sin(ske), -10 * XACT * math.cos(ske)))
    ux, uy = disk_relative_velocity(np.array([1e-4]), np.array([-2e-4]), 1000.0, 0.027, ske, *uc)
    assert ux[0] == pytest.approx(1000 * (0.027 * math.cos(ske) + 2e-4) - uc[0])
    assert uy[0] == pytest.approx(1000 * (0.027 * math.sin(ske) + 1e-4) + uc[1])
    eff = effective_skew(1000.0, 0.027, ske, *uc)
    assert eff == pytest.approx(math.atan2(27 * math.sin(ske) + uc[1], 27 * math.cos(ske) - uc[0]))


def test_actuator_log_matches_legacy_unload_case_row0():
    """legacy-cases/unload actuator.dat t = 0: ra, vact*xact, ske(deg), skeeft(deg), rpm."""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import actuator_params_from_deck
    case = LEGACY_CASES / "unload"
    p = actuator_params_from_deck(read_dynluls_def(case / "dynluls.def"))
    row = actuator_log_row(p, initial_actuator_state(p, LEGACY))
    ref = read_table(case / "expected-legacy" / "actuator.dat")[0]
    np.testing.assert_allclose(row, ref, rtol=5e-9, atol=1e-12)


# ---------------------------------------------------------------- ramp table
def test_ramp_interpolation_hold_and_extrapolation():
    r = RampProfile.from_table([0.0, 0.01, 0.03], [0.1, 0.3, 0.0])
    assert ramp_height(r, -0.005, 1.0, held=9.9) == pytest.approx(1.2)
    assert ramp_height(r, -0.02, 1.0, held=9.9) == pytest.approx(1.15)
    assert ramp_height(r, -0.01, 1.0, held=9.9) == pytest.approx(1.3)
    assert ramp_height(r, -0.05, 1.0, held=9.9) == 9.9          # beyond the table: held
    assert ramp_height(r, 0.01, 1.0, held=9.9) == pytest.approx(0.9)  # before: first segment
    assert r.on_table(-0.03) and not r.on_table(-0.0300001)


def test_ramp_table_validation():
    with pytest.raises(InputError, match="at least 2"):
        RampProfile.from_table([0.0], [0.1])
    with pytest.raises(InputError, match="increase") as e:
        RampProfile.from_table([0.0, 0.02, 0.01], [0.0, 0.1, 0.2], line=40)
    assert e.value.line == 42 and e.value.field == "f_rloc1"
    with pytest.raises(InputError, match="increase"):
        RampProfile.from_table([0.0, 0.0], [0.0, 0.1])
    r = RampProfile.from_table([0.0, 0.01], [0.0, 0.1])
    with pytest.raises(InputError, match="off the ramp"):
        r.check_initial_on_ramp(-0.02)
    r.check_initial_on_ramp(-0.005)


def test_disk_ramp_limiter():
    top = DiskRampLimiter(1, 1e-4)
    both = DiskRampLimiter(2, 1e-4)
    assert top.target(5e-5) is None and top.target(2e-4) == 1e-4 and top.target(-2e-4) is None
    assert both.target(-2e-4) == -1e-4
    assert DiskRampLimiter(0, 0.0).target(1.0) is None
    with pytest.raises(InputError):
        DiskRampLimiter(3, 0.0)


# ---------------------------------------------------------------- tab on the ramp (toy HGA)
def toy_model(profile, mode, theta, z, dt=1e-6):
    n = 8
    k = np.zeros((n, n))

    def spring(i, j, kk):
        k[i, i] += kk
        if j is not None:
            k[j, j] += kk
            k[i, j] -= kk
            k[j, i] -= kk

    for i, j, kk in ((0, None, 2000.0), (1, None, 2000.0), (6, None, 20.0), (2, 6, 30.0),
                     (7, 6, 2000.0), (3, None, 0.8), (4, None, 0.8), (5, None, 100.0)):
        spring(i, j, kk)
    mats = types.SimpleNamespace(
        mass=np.diag([0.58e-6, 0.58e-6, 0.58e-6, 2.6e-8, 3.75e-8, 5.9e-8, 0.5e-6, 0.2e-6]),
        stiffness=k, coords=np.column_stack([[18.0] * 6 + [17.5, 20.0], np.zeros(8), np.zeros(8)]),
        dof_type=np.array([1, 2, 3, 4, 5, 6, 3, 3]))
    params = SuspensionParams(
        dofs=SliderDofMap(0, 1, 2, 3, 4, 5, 7),
        elements=(ContactElementSpec(6, 2, True, 0.0, 2.0), ContactElementSpec(2, 6, False, 0.5, 0.0)),
        newmark=NewmarkParams.from_deck(0.25, 0.25, 100.0, 1e-6), dt=dt, fine_factor=10,
        gram_load_kg=0.8e-3, mode=mode, ramp=RampProfile.from_table(theta, z),
        slider_length=0.85e-3)
    return SuspensionModel(mats, params, profile)


def run_ramp(profile, mode, theta, z, vact, t_end, fz=None, dt=1e-6):
    model = toy_model(profile, mode, theta, z, dt)
    ap = act(vact0=vact, accel_table=[[0.0, 0.0], [1.0, 0.0]])
    ast = initial_actuator_state(ap, profile)
    st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0), vact=vact, dact=ast.dact).state
    loads = SliderLoads(fz=model.static.gram_force if fz is None else fz)
    recs, t = [], 0.0
    for _ in range(int(round(t_end / dt))):
        # the step uses the actuator state of t_n (legacy-numerics 7.2)
        trial = model.solve(st, loads, vact=ast.vact, aact=ast.aact, dact=ast.dact)
        new, ev = model.advance(st, trial)
        t += dt
        ast = advance_actuator(ap, ast, t, dt)
        recs.append((t, st, trial, new, ev))
        st = new
    return model, recs


@pytest.mark.parametrize("profile", [CORRECTED, LEGACY])
def test_tab_on_flat_ramp_moves_with_the_actuator(profile):
    """Load run, constant angular velocity, constant-slope ramp: the tab follows
    at the tab's linear speed times the ramp slope, v = vact xact (dz/ds)."""
    slope_theta = 5.0                       # mm/rad
    slope_lin = slope_theta / XACT          # mm per m of tab travel along the arc
    vact = -1.0
    model, recs = run_ramp(profile, LulsMode.LOAD, [0.0, 1.0], [0.2, 0.2 + slope_theta], vact, 3e-3, fz=0.0)
    assert all(new.ramp_on for *_, new, _ in recs) and not any(ev for *_, ev in recs)
    v_expect = -vact * XACT * slope_lin     # -dact grows at |vact|: the tab rises
    v_tab = np.array([new.v[7] for *_, new, _ in recs[-200:]])
    np.testing.assert_allclose(v_tab, v_expect, rtol=1e-6)
    forces = np.array([model.ramp_force(new) for *_, new, _ in recs])
    assert forces.min() >= 0.0 and forces[-1] > 1.0    # compression, tab pressed on the ramp


def test_ramp_release_when_force_would_become_tensile():
    """A smooth ramp descending below the tab's free position: the contact force
    decreases, the release condition fires once, the tab then stays off the ramp."""
    th = np.concatenate(([0.0], np.linspace(0.01, 0.05, 201), [1.0]))
    z = np.where(th < 0.01, 0.2, np.where(th > 0.05, -1.0,
                                           0.2 - 1.2 * (1 - np.cos(np.pi * (th - 0.01) / 0.04)) / 2))
    model, recs = run_ramp(CORRECTED, LulsMode.LOAD, th, z, -10.0, 4e-3, fz=0.0)
    ramp_events = [(t, e) for t, *_, ev in recs for e in ev if e.kind == "ramp"]
    assert len(ramp_events) == 1 and ramp_events[0][1].closed is False
    t_rel = ramp_events[0][0]
    m_tab = model.mass_aug[7, :8].sum()
    for t, prev, trial, new, ev in recs:
        if t < t_rel:
            assert new.ramp_on and model.ramp_force(new) >= 0.0
            assert trial.u[-1] >= -new.ffac / 1e3     # never tensile beyond 1e-3 mN while on
        elif t == t_rel:
            assert trial.u[-1] < -new.ffac / 1e3      # the solve asked for tension
            assert new.u[-1] == 0.0 and not new.ramp_on
            assert new.v[7] == trial.v[7] + trial.dt * prev.u[-1] / (2.0 * m_tab) / new.ffac
            assert new.a[7] == trial.a[7] - trial.u[-1] / m_tab / new.ffac
        else:
            assert not new.ramp_on
            assert new.u[7] - new.ramp_u > 0.0        # the ramp has gone below the tab
            # the open row drives u_r + alpha_k v_r to 0 (time constant alpha_k = 1 us);
            # only u_r is reset at the release (as coded), so the logged force dies out
            if t > t_rel + 50e-6:
                assert model.ramp_force(new) < 1e-9
    # released near the tab's free position (no gram load on the hanging slider: u_tab ~ 0)
    tab_rel = [model.tab_displacement(new) for t, *_, new, _ in recs if t == t_rel][0]
    assert tab_rel == pytest.approx(-model.static.ztab0, abs=0.02)


@pytest.mark.parametrize("profile", [CORRECTED, ORACLE_CORRECTED, LEGACY])
def test_unload_tab_meets_the_ramp_impact_condition(profile):
    model, recs = run_ramp(profile, LulsMode.UNLOAD, [0.0, 0.005, 0.02, 1.0],
                           [-0.05, -0.05, 0.3, 0.3], -10.0, 1.0e-3)
    first = next((r for r in recs if r[4]), None)
    assert first is not None
    t, prev, trial, new, ev = first
    assert ev[0].kind == "ramp" and ev[0].closed
    # the ramp reaches the tab (at its static position, relative 0) at -dact = 0.00714 rad,
    # i.e. t = 0.714 ms with |vact| = 10 rad/s; one step of actuator lag, one of detection
    assert 0.710e-3 < t < 0.720e-3
    assert trial.u[7] - trial.ramp_u <= -1e-6
    m_tab = model.mass_aug[7, :8].sum()
    assert new.v[7] == prev.ramp_v
    assert new.a[7] == prev.ramp_a
    assert new.u[-1] == trial.u[-1] - m_tab * (trial.a[7] - prev.ramp_a)
    assert new.ramp_on
    # before the contact the ramp multiplier is inactive and the force zero
    for *_, n_, ev_ in recs[: recs.index(first)]:
        assert not n_.ramp_on and n_.u[-1] == 0.0 and model.ramp_force(n_) == 0.0


def test_legacy_unload_actuator_and_ramp_histories():
    """legacy-cases/unload, the coarse steps before the first fine step (267 us):
    actuator.dat (t, ra, vact xact, aact xact, skew, effective skew, rpm) and the
    ramp-target columns of lultab.dat (dact, u_r - ztab0, v_r, a_r), which depend
    only on the actuator, the ramp table and ztab0 -- with the legacy's time
    semantics: t accumulated by t += dt, the solve uses dact of t_n, the
    geometry (ra, skew) is updated after the actuator row is written."""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import actuator_params_from_deck, suspension_params_from_deck
    from cml_dluls.structure.ramp import ramp_target_step
    d = LEGACY_CASES / "unload"
    deck = read_dynluls_def(d / "dynluls.def")
    prm = suspension_params_from_deck(deck)
    model = SuspensionModel(read_suspension(d, size=deck.suspension.i_suspsize), prm, LEGACY)
    ap = actuator_params_from_deck(deck)
    lul = read_table(d / "expected-legacy" / "lultab.dat")
    actd = read_table(d / "expected-legacy" / "actuator.dat")
    dt = deck.problem.dt
    z0 = model.static.ztab0
    ast = initial_actuator_state(ap, LEGACY)
    ru, rv, ra_ = z0 + prm.ramp.z[0], 0.0, 0.0
    rows, arows, t = [], [actuator_log_row(ap, ast)], 0.0
    for _ in range(5300):
        ru, rv, ra_ = ramp_target_step(prm.ramp, ast.dact, z0, ru, rv, dt)
        t = t + dt
        rows.append((t, ast.dact, ru - z0, rv, ra_))
        ast = advance_actuator(ap, ast, t, dt)
        arows.append(actuator_log_row(ap, ast))
        ra, ske = actuator_geometry(ap, ast.dact)
        uax, uay = actuator_induced_velocity(ap, ast.vact, ske, LEGACY)
        ast = replace(ast, ra=ra, ske=ske, skeeft=effective_skew(ast.omega, ra, ske, uax, uay))
    rows, arows = np.array(rows), np.array(arows)
    n = len(rows)
    np.testing.assert_allclose(rows[:, 0], lul[:n, 0], rtol=1e-12)
    np.testing.assert_allclose(rows[:, 1], lul[:n, 4], rtol=5e-9, atol=1e-18)
    np.testing.assert_allclose(rows[:, 2], lul[:n, 5], rtol=5e-9, atol=1e-15)
    np.testing.assert_allclose(rows[:, 3], lul[:n, 6], rtol=5e-9, atol=1e-8)
    np.testing.assert_allclose(rows[:, 4], lul[:n, 7], rtol=5e-9, atol=1e-6)
    # the ramp corner at -dact = 6 mrad: one step of -v/dt deceleration, as logged
    assert rows[:, 4].min() == pytest.approx(-7.0e9, rel=1e-6)
    np.testing.assert_allclose(arows, actd[:n + 1], rtol=5e-9, atol=1e-15)


def test_legacy_unload_case_ramp_and_contact_events_reproduced():
    """legacy-cases/unload (unpatched build) up to the first fine step (267 us), driven by
    the reference air-bearing force: every tab-ramp and contact status of lultab.dat /
    cestatii.dat at every step (tab meets the ramp at 97.3 us, bounces, dimple opens at
    111.35 us, ramp releases, limiter chatter at 262 us) and the z-chain values."""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import (actuator_params_from_deck, initial_attitude_from_deck,
                                               suspension_params_from_deck)
    d = LEGACY_CASES / "unload"
    deck = read_dynluls_def(d / "dynluls.def")
    model = SuspensionModel(read_suspension(d, size=deck.suspension.i_suspsize),
                            suspension_params_from_deck(deck), LEGACY)
    ap = actuator_params_from_deck(deck)
    ast = initial_actuator_state(ap, LEGACY)
    st = model.initial_state(initial_attitude_from_deck(deck), vact=ast.vact, dact=ast.dact).state
    ref = {n: read_table(d / "expected-legacy" / n) for n in ("wload.dat", "slider.dat",
                                                                 "cestatii.dat", "lultab.dat")}
    dt, t, n, out = deck.problem.dt, 0.0, 5300, []
    for k in range(n):
        trial = model.solve(st, SliderLoads(fz=ref["wload.dat"][k + 1][1] * 1e3), vact=ast.vact,
                            aact=ast.aact, dact=ast.dact)
        st, _ = model.advance(st, trial)
        t = t + dt
        ast = advance_actuator(ap, ast, t, dt)
        out.append((model.slider_displacements(st)[2], model.contact_forces(st)[0],
                    model.tab_displacement(st), model.ramp_force(st), float(st.ramp_on),
                    float(st.closed[0]), float(st.closed[1])))
    out = np.array(out)
    lul, ce, sl = ref["lultab.dat"][:n], ref["cestatii.dat"][:n], ref["slider.dat"][:n]
    np.testing.assert_array_equal(out[:, 4], lul[:, 1])
    np.testing.assert_array_equal(out[:, 5], ce[:, 1])
    np.testing.assert_array_equal(out[:, 6], ce[:, 4])
    assert out[:, 4].sum() > 1000 and out[:, 5].min() == 0 and out[:, 6].max() == 1
    np.testing.assert_allclose(out[:, 0], sl[:, 4], rtol=0, atol=5e-12)
    np.testing.assert_allclose(out[:, 1], ce[:, 3], rtol=1e-8, atol=2e-9)
    np.testing.assert_allclose(out[:, 2], lul[:, 2], rtol=0, atol=2e-10)
    # the ramp multiplier integrates the printed-digit noise of the force input: 1e-6 mN
    np.testing.assert_allclose(out[:, 3], lul[:, 3], rtol=1e-8, atol=2e-6)


def test_load_initial_state_tab_on_ramp_and_attitude_quirk():
    """Load run (9.3): the tab is prescribed at the ramp height for dact; the legacy forms
    zc/hx0/hy from the slider DOFs before they are solved (zero: zc = -zslider0/h_m,
    section 13, defect 16), the corrected profile from the solved configuration."""
    th, z = [0.0, 0.01], [0.2, 0.3]
    res = {}
    for prof in (LEGACY, CORRECTED):
        model = toy_model(prof, LulsMode.LOAD, th, z)
        init = model.initial_state(InitialAttitude(0.0, 0.0, 0.0), dact=-0.005)
        st, s = init.state, model.static
        assert st.ramp_on and st.ramp_u == st.u[7]
        assert model.tab_displacement(st) == pytest.approx(0.25, rel=1e-12)
        res[prof.name] = (init, model)
    init_l, model_l = res["legacy"]
    init_c, model_c = res["corrected"]
    assert init_l.zc == pytest.approx(-model_l.static.zslider0 * 1e-3 / 1e-8, rel=1e-12)
    uz = init_c.state.u[2]
    assert init_c.zc == pytest.approx((uz - model_c.static.zslider0) * 1e-3 / 1e-8, rel=1e-12)
    assert init_c.zc != pytest.approx(init_l.zc)
    with pytest.raises(InputError, match="off the ramp"):
        toy_model(CORRECTED, LulsMode.LOAD, th, z).initial_state(InitialAttitude(0, 0, 0), dact=-0.02)


def _quadratic_target_steps(dt_prev_of):
    """Ramp targets of a tab pushed along a linear ramp by an actuator at constant angular
    acceleration (the ramp height is then quadratic in time) over steps that double and
    halve; ``dt_prev_of(k, dts)`` the previous step handed to ramp_target_step."""
    from cml_dluls.structure.ramp import ramp_target_step
    ramp = RampProfile(np.array([-1.0, 1.0]), np.array([-0.5, 0.5]))   # height = -dact/2 mm
    alpha = 1.0e5                                                       # rad/s^2
    dts = [1e-7, 2e-7, 4e-7, 1e-7, 1e-8, 3e-7, 5e-7]
    t = 0.0
    u, v = 0.0, 0.0
    out = []
    for k, dt in enumerate(dts):
        t += dt
        dact = 0.5 * alpha * t * t
        u, v, a = ramp_target_step(ramp, dact, 0.0, u, v, dt, dt_prev_of(k, dts))
        out.append(a)
    return np.array(out), -0.5 * alpha          # the exact acceleration of the height (mm/s^2)


def test_ramp_target_acceleration_over_changing_steps_is_the_divided_difference():
    """A target quadratic in time has one acceleration: the corrected divided difference over
    the two steps returns it at every step after the first two (whatever the steps), the
    legacy backward difference (switch ramp_backward_difference) is off wherever the step
    changes, and both agree where it does not."""
    a_div, exact = _quadratic_target_steps(lambda k, d: d[k - 1] if k else None)
    a_bwd, _ = _quadratic_target_steps(lambda k, d: None)
    np.testing.assert_allclose(a_div[2:], exact, rtol=1e-5)   # round-off of a 1e-8 s step
    assert max(abs(a_bwd[k] / exact - 1.0) for k in range(2, 7)) > 0.5
    # equal steps: the same number (the fixed-step runs do not change)
    from cml_dluls.structure.ramp import ramp_target_step
    ramp = RampProfile(np.array([-1.0, 1.0]), np.array([-0.5, 0.5]))
    r1 = ramp_target_step(ramp, 0.3, 0.0, 0.01, 2.0, 1e-7, 1e-7)
    r2 = ramp_target_step(ramp, 0.3, 0.0, 0.01, 2.0, 1e-7)
    assert r1 == r2


@pytest.mark.parametrize("profile", [CORRECTED, LEGACY, ORACLE_CORRECTED], ids=lambda p: p.name)
def test_suspension_solve_takes_the_ramp_step_of_the_committed_target(profile):
    """The suspension solve of a load model uses the committed target's own step (ramp_dt,
    set by advance) in the corrected profile and ignores it in legacy and oracle-corrected
    (switch ramp_backward_difference): a committed target formed over a ten times shorter
    step changes the corrected ramp acceleration by the divided difference's factor
    2 / (1 + 1/10) and leaves the legacy one as it is."""
    th = np.array([-1.0, 0.0, 0.04, 1.0])
    z = np.array([0.2, 0.2, -1.0, -1.0])
    dt = 1e-6
    model = toy_model(profile, LulsMode.LOAD, th, z, dt)
    st0 = model.initial_state(InitialAttitude(0.0, 0.0, 0.0), dact=-0.01).state
    loads = SliderLoads(fz=model.static.gram_force)
    tr0 = model.solve(st0, loads, dact=-0.01)
    st1, _ = model.advance(st0, tr0)
    assert st1.ramp_dt == tr0.dt == dt
    st = replace(st1, ramp_v=st1.ramp_v + 1.0)      # the target moved at 1 mm/s more before
    same = model.solve(st, loads, dact=-0.0102)
    short = model.solve(replace(st, ramp_dt=dt / 10.0), loads, dact=-0.0102)
    assert same.ramp_a != 0.0
    if profile.ramp_backward_difference:
        assert short.ramp_a == same.ramp_a
    else:
        assert short.ramp_a == pytest.approx(same.ramp_a * 2.0 / 1.1, rel=1e-9)
