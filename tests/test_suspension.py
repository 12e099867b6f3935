"""Suspension dynamics (issues 4/5): Newmark-beta in both profiles, contact
elements with impact/release, static deflection, initial state, and the
oracle's gram-load state (legacy-numerics.md section 9, PATCHES.md C1)."""
from __future__ import annotations

import math
import types
from dataclasses import replace

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.errors import InputError
from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED
from cml_dluls.numerics.gauss_jordan import gauss_jordan_inverse_legacy
from cml_dluls.structure.linalg import solve_static
from cml_dluls.structure.shock import (G_SINGLE, ShockParams, normalised_direction,
                                       shock_acceleration, suspension_shock_components)
from cml_dluls.structure.suspension import NewmarkSolver, SuspensionModel, slider_loads_from_forces
from cml_dluls.structure.suspension_params import (ContactElementSpec, InitialAttitude, LulsMode,
                                                   NewmarkParams, SliderDofMap, SliderLoads,
                                                   SuspensionParams)


# ---------------------------------------------------------------- helpers
def run_newmark(m, k, u0, v0, dt, nsteps, *, beta=0.25, gamma=0.5, alpha_m=0.0, alpha_k=0.0,
                drops=False, consistent_a0=True):
    """Free vibration of M u'' + C u' + K u = 0 with the package's NewmarkSolver."""
    m = np.atleast_2d(np.asarray(m, float))
    k = np.atleast_2d(np.asarray(k, float))
    solver = NewmarkSolver(m, m.shape[0], NewmarkParams(beta, gamma, alpha_m, alpha_k), drops)
    fac = solver.factor(k, dt)
    u = np.atleast_1d(np.asarray(u0, float))
    v = np.atleast_1d(np.asarray(v0, float))
    c = alpha_m * m + alpha_k * k
    a = np.linalg.solve(m, -k @ u - c @ v) if consistent_a0 else np.zeros_like(u)
    us, vs = [u], [v]
    zero = np.zeros_like(u)
    for _ in range(nsteps):
        u, v, a, _f = solver.step(k, fac, u, v, a, zero, dt)
        us.append(u)
        vs.append(v)
    return np.array(us), np.array(vs)


def toy_matrices(*, random_k: bool = False):
    """A made-up 8-DOF HGA: 0-5 slider ux..rotz, 6 load beam z, 7 tab z (mm, kg, mN)."""
    n = 8
    k = np.zeros((n, n))

    def spring(i, j, kk):
        k[i, i] += kk
        if j is not None:
            k[j, j] += kk
            k[i, j] -= kk
            k[j, i] -= kk

    spring(0, None, 2000.0)
    spring(1, None, 2000.0)
    spring(6, None, 20.0)      # load-beam hinge
    spring(2, 6, 30.0)         # flexure slider z - beam
    spring(7, 6, 2000.0)       # tab - beam
    spring(3, None, 0.8)
    spring(4, None, 0.8)
    spring(5, None, 100.0)
    if random_k:
        rng = np.random.default_rng(7)
        b = rng.normal(size=(n, n))
        k = k + 5.0 * (b @ b.T)
    mass = np.diag([0.58e-6, 0.58e-6, 0.58e-6, 2.6e-8, 3.75e-8, 5.9e-8, 0.5e-6, 0.2e-6])
    coords = np.zeros((n, 3))
    coords[:, 0] = [18, 18, 18, 18, 18, 18, 17.5, 20]
    dof_type = np.array([1, 2, 3, 4, 5, 6, 3, 3])
    return types.SimpleNamespace(mass=mass, stiffness=k, coords=coords, dof_type=dof_type)


def toy_params(*, dt=1e-6, limiter_gap=0.5, preload=2.0, mode=LulsMode.FLYING_SHOCK, ramp=None,
               alpha_m=100.0, alpha_k=1e-6, cp00=0.0, cr00=0.0):
    return SuspensionParams(
        dofs=SliderDofMap(0, 1, 2, 3, 4, 5, 7),
        elements=(ContactElementSpec(6, 2, True, 0.0, preload),       # dimple: beam above slider
                  ContactElementSpec(2, 6, False, limiter_gap, 0.0)),  # limiter
        newmark=NewmarkParams.from_deck(0.25, 0.25, alpha_m, alpha_k), dt=dt, fine_factor=10,
        gram_load_kg=0.8e-3, pitch_static=cp00, roll_static=cr00, mode=mode, ramp=ramp,
        slider_length=0.85e-3)


# ---------------------------------------------------------------- Newmark
def test_newmark_sdof_textbook_matches_analytic_period_and_energy():
    m, k = 2.0, 50.0
    w = math.sqrt(k / m)
    dt = 0.01
    n = 2000
    us, vs = run_newmark(m, k, 1.0, 0.0, dt, n)
    t = np.arange(n + 1) * dt
    # average acceleration: discrete frequency 2/dt atan(w dt/2), amplitude kept exactly
    wd = 2.0 / dt * math.atan(w * dt / 2.0)
    assert np.max(np.abs(us[:, 0] - np.cos(wd * t))) < 1e-9
    # against the exact solution: phase error bounded by the known (w dt)^2/12 period elongation
    err = np.max(np.abs(us[:, 0] - np.cos(w * t)))
    bound = (w * dt) ** 2 / 12.0 * w * t[-1] * 1.05
    assert err < bound and err > 0.1 * bound
    energy = 0.5 * m * vs[:, 0] ** 2 + 0.5 * k * us[:, 0] ** 2
    assert np.max(np.abs(energy / energy[0] - 1.0)) < 1e-11


def test_newmark_sdof_rayleigh_damping_second_order():
    m, k, am, ak = 1.0, 400.0, 2.0, 1e-3
    w = 20.0
    zeta = am / (2 * w) + ak * w / 2
    wdd = w * math.sqrt(1 - zeta ** 2)
    t_end = 2.0

    def err(dt):
        n = int(round(t_end / dt))
        us, _ = run_newmark(m, k, 1.0, 0.0, dt, n, alpha_m=am, alpha_k=ak)
        t = np.arange(n + 1) * dt
        exact = np.exp(-zeta * w * t) * (np.cos(wdd * t) + zeta * w / wdd * np.sin(wdd * t))
        return np.max(np.abs(us[:, 0] - exact))

    e1, e2 = err(2e-3), err(1e-3)
    assert e1 < 2e-3
    assert 3.5 < e1 / e2 < 4.5     # second-order convergence


def test_newmark_two_dof_modal_solution_and_energy():
    m = np.diag([1.0, 2.0])
    k = np.array([[300.0, -100.0], [-100.0, 100.0]])
    lam, phi = np.linalg.eigh(np.linalg.inv(np.sqrt(m)) @ k @ np.linalg.inv(np.sqrt(m)))
    modes = np.linalg.inv(np.sqrt(m)) @ phi
    u0 = np.array([0.01, -0.02])
    q0 = np.linalg.solve(modes, u0)
    t_end = 3.0

    def run(dt):
        n = int(round(t_end / dt))
        us, vs = run_newmark(m, k, u0, [0.0, 0.0], dt, n)
        t = np.arange(n + 1) * dt
        exact = (modes @ (q0[:, None] * np.cos(np.sqrt(lam)[:, None] * t[None, :]))).T
        energy = 0.5 * np.einsum("ti,ij,tj->t", vs, m, vs) + 0.5 * np.einsum("ti,ij,tj->t", us, k, us)
        return np.max(np.abs(us - exact)), energy

    e1, en = run(2e-3)
    e2, _ = run(1e-3)
    assert e1 < 1e-3 * np.abs(u0).max() * 10
    assert 3.5 < e1 / e2 < 4.5
    assert np.max(np.abs(en / en[0] - 1.0)) < 1e-10


def test_legacy_newmark_drops_acceleration_term():
    m, k, dt = 2.0, 50.0, 0.01
    ul, vl = run_newmark(m, k, 1.0, 0.3, dt, 200, drops=True)
    ut, vt = run_newmark(m, k, 1.0, 0.3, dt, 200, drops=False)
    # defect 1: u_{n+1} = u_n + dt v_n exactly, at every step
    assert np.array_equal(ul[1:, 0], ul[:-1, 0] + dt * vl[:-1, 0])
    assert not np.allclose(ut[1:, 0], ut[:-1, 0] + dt * vt[:-1, 0])
    # so the legacy no longer conserves energy (the scheme becomes explicit-like)
    e = 0.5 * m * vl[:, 0] ** 2 + 0.5 * k * ul[:, 0] ** 2
    assert np.max(np.abs(e / e[0] - 1.0)) > 1e-2
    assert np.max(np.abs(ul - ut)) > 1e-2


# ---------------------------------------------------------------- static / initial
@pytest.mark.parametrize("profile", [CORRECTED, LEGACY])
def test_static_deflection_equals_constrained_inverse(profile):
    mats = toy_matrices(random_k=True)
    params = toy_params()
    model = SuspensionModel(mats, params, profile)
    k = mats.stiffness
    # dimple closed with gap 0 ties DOF 2 (slider z) to DOF 6 (beam): u = T q
    t = np.zeros((8, 7))
    for i, j in enumerate([0, 1, 2, 3, 4, 5, 2, 6]):
        t[i, j] = 1.0
    g = G_SINGLE if profile.single_precision_literals else 9.81
    f = np.zeros(8)
    f[2] = 0.8e-3 * g * 1e3
    q = np.linalg.solve(t.T @ k @ t, t.T @ f)
    u = t @ q
    s = model.static
    np.testing.assert_allclose(s.u[:8], u, rtol=1e-9, atol=1e-12 * np.abs(u).max())
    assert s.zslider0 == pytest.approx(u[2], rel=1e-9)
    assert s.ztab0 == pytest.approx(u[7], rel=1e-9)
    # the dimple carries the part of the gram load not taken by the slider's own springs
    assert s.dimple_force == pytest.approx(f[2] - (k @ u)[2], rel=1e-6)


def test_gauss_jordan_legacy_inverts_and_takes_signed_pivot():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(6, 6)) + 6 * np.eye(6)
    np.testing.assert_allclose(gauss_jordan_inverse_legacy(a) @ a, np.eye(6), atol=1e-12)
    # defect 17: after a negative pick the next scanned element is taken, even a zero:
    # here the scan of step 1 picks 1, 2, -5 (big = -5) and then the last element 0
    # (|0| > -5): a zero pivot -> inf/nan, although the matrix is regular
    b = np.array([[1.0, 2.0], [-5.0, 0.0]])
    assert not np.all(np.isfinite(gauss_jordan_inverse_legacy(b)))
    np.testing.assert_allclose(solve_static(b, np.array([1.0, 1.0]), CORRECTED), [-0.2, 0.6])


@pytest.mark.parametrize("profile", [CORRECTED, LEGACY])
def test_initial_state_is_an_equilibrium_of_the_dynamics(profile):
    """susp_0 with the slider at its static position + constant gram reaction on uz
    must stay at rest (9.3 + 9.5 consistency); dimple force = gram load + preload."""
    model = SuspensionModel(toy_matrices(), toy_params(), profile)
    init = model.initial_state(InitialAttitude(0.0, 0.0, 0.0))
    st0 = init.state
    assert init.zc == pytest.approx(0.0, abs=1e-9) and init.hx0 == pytest.approx(0.0, abs=1e-9)
    f = model.contact_forces(st0)
    assert f[0] == pytest.approx(model.static.gram_force + 2.0, rel=1e-9)
    assert f[1] == 0.0
    loads = SliderLoads(fz=model.static.gram_force)
    st = st0
    for _ in range(200):
        st, ev = model.advance(st, model.solve(st, loads))
        assert ev == []
    scale = np.abs(st0.u[:8]).max()
    assert np.max(np.abs(st.u[:8] - st0.u[:8])) < 1e-10 * scale
    assert model.contact_forces(st)[0] == pytest.approx(f[0], rel=1e-6)


def test_initial_state_prescribes_slider_attitude():
    params = toy_params(cp00=2.5e-3, cr00=-1e-4)
    model = SuspensionModel(toy_matrices(), params, CORRECTED)
    att = InitialAttitude(zc=5.0, hx0=-7.5, hy=0.9, xdisp=1e-3, ydisp=-2e-3, zang=1e-5)
    init = model.initial_state(att)
    d = model.slider_displacements(init.state)
    hm, xl = 1e-8, 0.85e-3
    np.testing.assert_allclose(d, [1e-3, -2e-3, 5.0 * 1e3 * hm, -0.9 * hm / xl + 1e-4,
                                   7.5 * hm / xl - 2.5e-3, 1e-5], rtol=1e-9, atol=1e-15)
    assert (init.zc, init.hx0, init.hy) == pytest.approx((5.0, -7.5, 0.9), rel=1e-9)


def test_model_input_validation():
    mats = toy_matrices()
    with pytest.raises(InputError, match="i_doftab"):
        SuspensionModel(mats, replace(toy_params(), dofs=SliderDofMap(0, 1, 2, 3, 4, 5, 8)), CORRECTED)
    with pytest.raises(InputError, match="ramp"):
        SuspensionModel(mats, toy_params(mode=LulsMode.UNLOAD), CORRECTED)
    bad = replace(toy_params(), elements=(ContactElementSpec(2, 2, True, 0.0),))
    with pytest.raises(InputError, match="upper and lower"):
        SuspensionModel(mats, bad, CORRECTED)


# ---------------------------------------------------------------- dynamics with contact
def _shock_run(profile, *, g=2000.0, t_sh=1e-3, tend=1.5e-3, dt=1e-6):
    model = SuspensionModel(toy_matrices(), toy_params(dt=dt), profile)
    st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
    loads = SliderLoads(fz=model.static.gram_force)
    sp = ShockParams(2, (0.0, 0.0, 1.0), 1e-4, t_sh, g)
    d = normalised_direction(sp.direction, profile)
    t = 0.0
    records = []
    for _ in range(int(round(tend / dt))):
        acc, _ = shock_acceleration(sp, t + dt, profile)
        trial = model.solve(st, loads, shock=suspension_shock_components(acc, d, 0.0, 0, profile))
        new, ev = model.advance(st, trial)
        t += dt
        records.append((t, st, trial, new, ev))
        st = new
    return model, records


@pytest.mark.parametrize("profile", [CORRECTED, ORACLE_CORRECTED, LEGACY])
def test_dimple_opens_and_closes_under_strong_shock(profile):
    model, recs = _shock_run(profile)
    events = [(t, e) for t, _, _, _, ev in recs for e in ev if e.kind == "contact" and e.index == 0]
    opens = [t for t, e in events if not e.closed]
    closes = [t for t, e in events if e.closed]
    assert opens and closes and closes[0] > opens[0]
    # the square pulse starts at 100 us; the dimple cannot open before
    assert opens[0] > 1e-4
    n = model.n
    md, mu = model.mass_aug[2, :8].sum(), model.mass_aug[6, :8].sum()
    for t, prev, trial, new, ev in recs:
        assert np.all(np.isfinite(new.u))
        for e in ev:
            if e.kind == "contact" and e.index == 0 and e.closed:
                # impact condition (9.7): u_c -= m_d m_u/(m_d + m_u) (a_cu - a_cd), applied once
                expect = trial.u[n] - md * mu / (md + mu) * (trial.a[6] - trial.a[2])
                assert new.u[n] == expect
                assert prev.closed[0] is False
            if e.kind == "contact" and e.index == 0 and not e.closed:
                assert trial.u[n] < -new.ffac / 1e3 and new.u[n] == 0.0
        if new.closed[0]:
            # compression while closed (release threshold -1e-3 mN)
            assert model.contact_forces(new)[0] >= 0.0
            assert new.u[n] / new.ffac >= -1e-3
        else:
            # open: the gap is open (or it closes at this very step).  The multiplier is
            # not forced to 0 after the release step (only u_c is reset, as coded; its
            # rate keeps driving it), so its logged force is not checked here.
            assert model.contact_gaps(new)[0] > -1e-8 or any(
                e.kind == "contact" and e.index == 0 for e in ev)


def test_closed_dimple_keeps_gap_closed_corrected():
    model, recs = _shock_run(CORRECTED, g=1000.0, t_sh=3e-4, tend=8e-4)
    assert all(new.closed[0] for *_, new, _ in recs)
    gaps = np.array([model.contact_gaps(new)[0] for *_, new, _ in recs])
    forces = np.array([model.contact_forces(new)[0] for *_, new, _ in recs])
    assert np.max(np.abs(gaps)) < 1e-12
    # the shock (-z, 1000 G) unloads the dimple but not below zero
    assert forces.min() < 0.6 * forces[0] and forces.min() > 0.0


def test_legacy_suspension_update_is_u_plus_dt_v_for_all_dofs():
    model = SuspensionModel(toy_matrices(), toy_params(), LEGACY)
    st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
    loads = SliderLoads(fz=model.static.gram_force + 1.0, m_pitch=1e-3)
    for _ in range(5):
        trial = model.solve(st, loads)
        assert np.array_equal(trial.u, st.u + st.v * trial.dt + 0.0)
        st, _ = model.advance(st, trial)
    model_c = SuspensionModel(toy_matrices(), toy_params(), CORRECTED)
    st_c = model_c.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
    trial_c = model_c.solve(st_c, loads)
    assert not np.array_equal(trial_c.u, st_c.u)


def test_factorisation_cached_per_status():
    model, recs = _shock_run(CORRECTED, tend=6e-4)
    statuses = {(new.closed, new.ramp_on) for *_, new, _ in recs} | {
        (prev.closed, prev.ramp_on) for _, prev, *_ in recs}
    assert len(model._factors) <= len(statuses)
    assert len(model.solver._a11) == 1   # one structural factor for the coarse dt


def test_fine_step_rescales_multipliers_corrected_only():
    for profile, same in ((ORACLE_CORRECTED, True), (CORRECTED, False)):
        model = SuspensionModel(toy_matrices(), toy_params(), profile)
        st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
        f0 = model.contact_forces(st)[0]
        trial = model.solve(st, SliderLoads(fz=model.static.gram_force), fine=True)
        new, _ = model.advance(st, trial)
        assert (new.ffac == st.ffac) is same
        assert trial.dt == pytest.approx(1e-7)
        assert model.contact_forces(new)[0] == pytest.approx(f0, rel=1e-6)


def test_slider_loads_conversion():
    ld = slider_loads_from_forces(f=0.01, xf=0.6, yf=0.1, xg=0.5, yg=0.0, xl=1e-3, ske=0.1,
                                  fcr=0.002, frcoe=0.3, fshear=1e-4, txr=1e-7, zshear=2e-8)
    assert ld.fz == pytest.approx(12.0)
    assert ld.m_pitch == pytest.approx(-(0.01 * 0.1 * 1e-3 + 1e-7) * 1e6)
    assert ld.m_roll == pytest.approx(-(0.01 * 0.1 * 1e-3) * 1e6)
    assert ld.fx == pytest.approx((1e-4 + 0.002 * 0.3) * math.cos(0.1) * 1e3)
    assert ld.fy == pytest.approx((1e-4 + 0.002 * 0.3) * math.sin(0.1) * 1e3)
    assert ld.m_yaw == pytest.approx(2e-8 * 1e6)


# ---------------------------------------------------------------- oracle
def _oracle_model(profile):
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.structure.from_deck import initial_attitude_from_deck, suspension_params_from_deck
    case = ORACLE / "steady-98"
    deck = read_dynluls_def(case / "dynluls.def")
    mats = read_suspension(case, size=deck.suspension.i_suspsize)
    model = SuspensionModel(mats, suspension_params_from_deck(deck), profile)
    return deck, model, model.initial_state(initial_attitude_from_deck(deck))


def _first_rows(name, build, n=1):
    from cml_dluls.io.tables import read_table
    return read_table(ORACLE / "steady-98" / f"expected-{build}" / name)[:n]


@pytest.mark.parametrize("profile,build", [(LEGACY, "legacy"), (ORACLE_CORRECTED, "corrected")])
def test_oracle_static_deflection_ztab0(profile, build):
    _, model, _ = _oracle_model(profile)
    lul = _first_rows("lultab.dat", build)[0]
    # shock run: ramp target 0, lultab column 6 = f_ulul - ztab0 = -ztab0
    assert -lul[5] == pytest.approx(model.static.ztab0, abs=5.1e-9)   # E16.9: 9 digits


def test_oracle_legacy_initial_state_matches_first_rows():
    """Legacy step 1 keeps u_1 = u_0 + dt v_0 = u_0 (v_0 = 0): the first output rows are
    the susp_0 state (dimple preload force, limiter gaps, tab, beam, slider DOFs)."""
    deck, model, init = _oracle_model(LEGACY)
    st = init.state
    ce = _first_rows("cestatii.dat", "legacy")[0]
    sl = _first_rows("slider.dat", "legacy")[0]
    lul = _first_rows("lultab.dat", "legacy")[0]
    beam = _first_rows("beam.dat", "legacy")[0]
    gaps, forces = model.contact_gaps(st), model.contact_forces(st)
    assert int(ce[1]) == 1 and int(ce[4]) == 0 and int(ce[7]) == 0
    assert forces[0] == pytest.approx(ce[3], rel=2e-9)          # dimple preload force 8.150 mN
    assert gaps[0] == pytest.approx(ce[2], abs=1e-20)           # 1.44e-15: Gauss-Jordan round-off
    np.testing.assert_allclose(gaps[1:], [ce[5], ce[8]], rtol=2e-9)
    np.testing.assert_allclose(model.slider_displacements(st), sl[2:], rtol=2e-9, atol=1e-20)
    assert model.tab_displacement(st) == pytest.approx(lul[2], rel=2e-8)
    np.testing.assert_allclose(model.beam_displacements(st), beam[1:], rtol=2e-9)


@pytest.mark.parametrize("profile,build", [(LEGACY, "legacy"), (ORACLE_CORRECTED, "corrected")])
def test_oracle_first_step_suspension_load(profile, build):
    """fldz (slider.dat column 2) of the first step from the initial state and the
    step's air-bearing force (wload.dat row t = dt): legacy 9.5 step 4."""
    deck, model, init = _oracle_model(profile)
    w = _first_rows("wload.dat", build, 2)[1]
    sl = _first_rows("slider.dat", build)[0]
    p = deck.problem
    loads = slider_loads_from_forces(f=w[1], xf=w[2], yf=w[3], xg=p.xg, yg=p.yg, xl=p.xl,
                                     ske=-math.radians(deck.actuator.skeID))
    trial = model.solve(init.state, loads)
    # wload prints 9 digits of an 8.8 mN force; fldz is 0.3-0.6 mN after cancellation
    assert trial.fldz == pytest.approx(sl[1], rel=5e-8)


@pytest.mark.parametrize("case", ["flying", "shock", "unload"])
def test_legacy_cases_initial_state_and_first_load(case):
    """Unpatched-public-build toy cases (legacy-cases/, 8 DOFs, dt = 5e-8): the first
    rows are the susp_0 state (legacy update u_1 = u_0), fldz the first-step RHS."""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import (actuator_params_from_deck, initial_attitude_from_deck,
                                               suspension_params_from_deck)
    d = LEGACY_CASES / case
    deck = read_dynluls_def(d / "dynluls.def")
    model = SuspensionModel(read_suspension(d, size=deck.suspension.i_suspsize),
                            suspension_params_from_deck(deck), LEGACY)
    ap = actuator_params_from_deck(deck)
    init = model.initial_state(initial_attitude_from_deck(deck), vact=ap.vact0, dact=ap.dact0)
    st = init.state
    ref = {name: read_table(d / "expected-legacy" / name)[:2]
           for name in ("cestatii.dat", "slider.dat", "lultab.dat", "wload.dat")}
    ce, sl, lul = ref["cestatii.dat"][0], ref["slider.dat"][0], ref["lultab.dat"][0]
    assert model.contact_forces(st)[0] == pytest.approx(ce[3], rel=2e-9)      # 9.8486 mN
    np.testing.assert_allclose(model.contact_gaps(st), [ce[2], ce[5]], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(model.slider_displacements(st), sl[2:], rtol=2e-9, atol=1e-15)
    assert model.tab_displacement(st) == pytest.approx(lul[2], rel=2e-8, abs=1e-15)
    assert int(lul[1]) == int(st.ramp_on)
    assert st.ramp_u - model.static.ztab0 == pytest.approx(lul[5], rel=6e-9, abs=1e-15)
    w = ref["wload.dat"][1]
    p = deck.problem
    loads = slider_loads_from_forces(f=w[1], xf=w[2], yf=w[3], xg=p.xg, yg=p.yg, xl=p.xl,
                                     ske=-math.radians(deck.actuator.skeID))
    trial = model.solve(st, loads, vact=ap.vact0, dact=ap.dact0)
    # ~8 mN force printed with 9 digits against a 0.5-1.6 mN RHS
    assert trial.fldz == pytest.approx(sl[1], rel=5e-8)


@pytest.mark.parametrize("case", ["flying", "unload"])
def test_legacy_cases_first_steps_reproduced(case):
    """Three legacy steps driven by the reference air-bearing force (wload.dat): slider z,
    dimple force, tab and fldz match the unpatched build to its 9 printed digits.  (The
    toy model's z DOFs are decoupled from pitch/in-plane, so the unlogged shear loads do
    not enter these columns.)"""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import (actuator_params_from_deck, initial_attitude_from_deck,
                                               suspension_params_from_deck)
    d = LEGACY_CASES / case
    deck = read_dynluls_def(d / "dynluls.def")
    model = SuspensionModel(read_suspension(d, size=deck.suspension.i_suspsize),
                            suspension_params_from_deck(deck), LEGACY)
    ap = actuator_params_from_deck(deck)
    st = model.initial_state(initial_attitude_from_deck(deck), vact=ap.vact0, dact=ap.dact0).state
    ref = {name: read_table(d / "expected-legacy" / name)[:4]
           for name in ("cestatii.dat", "slider.dat", "lultab.dat", "wload.dat")}
    p = deck.problem
    for k in range(3):
        w = ref["wload.dat"][k + 1]
        loads = slider_loads_from_forces(f=w[1], xf=w[2], yf=w[3], xg=p.xg, yg=p.yg, xl=p.xl,
                                         ske=-math.radians(deck.actuator.skeID))
        trial = model.solve(st, loads, vact=ap.vact0, dact=ap.dact0)
        st, ev = model.advance(st, trial)
        assert ev == []
        sl, ce, lul = ref["slider.dat"][k], ref["cestatii.dat"][k], ref["lultab.dat"][k]
        assert model.slider_displacements(st)[2] == pytest.approx(sl[4], rel=2e-9)
        assert model.contact_forces(st)[0] == pytest.approx(ce[3], rel=2e-9)
        assert model.tab_displacement(st) == pytest.approx(lul[2], rel=2e-9)
        # fldz is a small difference of ~10 mN terms: absolute tolerance of the inputs' digits
        assert trial.fldz == pytest.approx(sl[1], abs=2e-8)


def test_v51_deck_gives_the_same_suspension_state():
    """steady-98-v51 is steady-98 written as a v5.1 deck (with v5.1 file names): the
    structure builders see the same parameters, static deflection and initial state."""
    from cml_dluls import read_case
    from cml_dluls.structure.from_deck import initial_attitude_from_deck, suspension_params_from_deck
    states = []
    for name in ("steady-98", "steady-98-v51"):
        case = read_case(ORACLE / name)
        params = suspension_params_from_deck(case.deck)
        model = SuspensionModel(case.suspension, params, LEGACY)
        init = model.initial_state(initial_attitude_from_deck(case.deck))
        states.append((params, model.static.u, init.state.u, init.zc))
    (p1, s1, u1, z1), (p2, s2, u2, z2) = states
    assert p2.output_dofs is None            # v5.1 has no beam.dat DOFs
    assert replace(p1, output_dofs=None) == p2
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_array_equal(u1, u2)
    assert z1 == z2


def test_multiplier_scale_is_a_change_of_variables():
    """Corrected profile: f_fac = 10/dt_f^2 on fine sub-steps (defect 3 fixed) with the
    multipliers rescaled on every coarse/fine switch.  Without a status change the
    physics must not depend on the scale: same displacements and contact forces as with
    the legacy's unscaled f_fac, through coarse -> fine -> coarse transitions."""
    runs = []
    for prof in (CORRECTED, CORRECTED.with_(fine_step_ffac_unscaled=True)):
        model = SuspensionModel(toy_matrices(), toy_params(), prof)
        st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
        hist = []
        for k in range(60):
            fine = 20 <= k < 40
            pulse = 3.0 if 10 <= k < 30 else 0.0
            loads = SliderLoads(fz=model.static.gram_force + pulse, m_pitch=1e-2 * pulse)
            st, ev = model.advance(st, model.solve(st, loads, fine=fine))
            assert ev == []
            hist.append(np.concatenate([st.u[:8], model.contact_forces(st)]))
        runs.append(np.array(hist))
    np.testing.assert_allclose(runs[0], runs[1], rtol=1e-9, atol=1e-14)
    assert np.ptp(runs[0][:, 8]) > 0.1      # the dimple force did respond


def test_dependent_closed_elements_raise_numerical_error():
    from cml_dluls.errors import NumericalError
    p = toy_params(limiter_gap=0.0)
    p = replace(p, elements=(p.elements[0], replace(p.elements[1], closed=True)))
    model = SuspensionModel(toy_matrices(), p, CORRECTED)
    with pytest.raises(NumericalError, match="singular"):
        st = model.initial_state(InitialAttitude(0.0, 0.0, 0.0)).state
        model.solve(st, SliderLoads())
