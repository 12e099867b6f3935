"""Error-controlled time steps (``--time-step adaptive``, docs/numerics.md §19).

Fast tests: the Zienkiewicz-Xie estimate against the exact local error of a one-DOF
oscillator, the controller's factor, and short runs of the flying oracle case (66 x 66
grid) with a half-sine shock added: steps land on the pulse's start and end, rows lie
on the deck's grid, a rejected attempt is undone exactly, the steady start stays at its
steady solve, the legacy profile refuses adaptive steps.  The acceptance comparisons
against fixed steps over whole oracle runs are marked slow.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.errors import InputError
from cml_dluls.io.tables import read_table
from cml_dluls.simulation.step_control import (GROW_MAX, SAFETY, StepController,
                                               shock_breakpoints, zx_local_error)

T_ST, T_SH = 2.0e-6, 3.0e-6


@pytest.mark.parametrize("beta", [0.25, 0.3025])
def test_zx_estimate_matches_true_local_error_of_an_oscillator(beta):
    # exact solution cos(omega t); the Newmark local error is (beta - 1/6) dt^3 x''' + O(dt^4)
    # with x'''(0) = 0 for this start, so compare at a phase with x''' != 0: start at t0
    omega = 2 * math.pi * 1.0e4
    for wdt in (0.02, 0.01):
        dt = wdt / omega
        t0 = 0.3 / omega
        x0, v0 = math.cos(omega * t0), -omega * math.sin(omega * t0)
        a0 = -omega ** 2 * x0
        ut = x0 + dt * v0 + 0.5 * (1 - 2 * beta) * dt * dt * a0
        a1 = -omega ** 2 * ut / (1 + beta * dt * dt * omega ** 2)
        u1 = ut + beta * dt * dt * a1
        true = u1 - math.cos(omega * (t0 + dt))
        est = float(zx_local_error(beta, dt, np.array([a0]), np.array([a1]))[0])
        assert est == pytest.approx(true, rel=0.05), (wdt, est, true)


def test_zx_estimate_is_third_order():
    e1 = abs(float(zx_local_error(0.25, 1e-6, np.array([0.0]), np.array([2.0]))[0]))
    # a1 - a0 ~ dt for a smooth solution, so e ~ dt^3: halve dt and the jump
    e2 = abs(float(zx_local_error(0.25, 5e-7, np.array([0.0]), np.array([1.0]))[0]))
    assert e1 / e2 == pytest.approx(8.0)


def test_controller_factor_and_limits():
    c = StepController(tol=1e-3, dt_ref=1e-7, dt_min=1e-9, dt_max=1.6e-6)
    # e = tol / 8: factor SAFETY * 2 = 1.8, quantised down onto the ladder 2^(k/4)
    assert c.next_dt(1.25e-4, 1e-7, True) == pytest.approx(1e-7 * 2 ** 0.75)
    assert c.next_dt(0.0, 1e-7, True) == pytest.approx(1e-7 * GROW_MAX)
    assert c.next_dt(1e-3 * 1000, 1e-7, False) <= 1e-7 * SAFETY * 0.1 * 1.0001 + 1e-7 * 0.2
    assert c.next_dt(0.0, 1.6e-6, True) == pytest.approx(1.6e-6)     # dt_max
    assert c.quantise(1e-12) == pytest.approx(1e-9)                  # dt_min
    assert c.accept(1e-3, 1e-7) and not c.accept(1.1e-3, 1e-7)


def test_shock_breakpoints_of_a_half_sine():
    from cml_dluls.structure.shock import ShockParams
    sp = ShockParams(1, (0, 0, 1), T_ST, T_SH, 100.0, 1.0)
    assert shock_breakpoints(sp, 1e-3) == [T_ST, T_ST + T_SH]
    assert shock_breakpoints(sp, 3e-6) == [T_ST]


def test_legacy_profile_refuses_adaptive_steps(shared, tmp_path, case_copy):
    from cml_dluls.cli import main
    d = case_copy(shared / "oracle" / "flying")
    for prof in ("legacy", "oracle-corrected"):
        assert main(["run", str(d), "--profile", prof, "--time-step", "adaptive", "--quiet",
                     "--tf", "1e-6"]) == 2
    assert main(["run", str(d), "--tol", "1e-3", "--quiet", "--tf", "1e-6"]) == 2
    assert not (d / "fhhist.dat").exists()


@pytest.fixture(scope="module")
def shocked_flying(tmp_path_factory):
    """The flying oracle case with a 2 us..5 us half-sine of 300 G."""
    from conftest import ORACLE
    src = ORACLE / "flying"
    d = tmp_path_factory.mktemp("adaptive") / "flying-shock"
    d.mkdir()
    for f in src.iterdir():
        if f.is_file():
            (d / f.name).write_bytes(f.read_bytes())
    lines = (d / "dynluls.def").read_text().splitlines(keepends=True)
    k = next(i for i, ln in enumerate(lines) if ln.startswith("shk_mod"))
    lines[k + 1] = (f"1  0.000000E+00  0.000000E+00  1.000000E+00  {T_ST:.6E}  {T_SH:.6E}  "
                    f"3.000000E+02  1.000000E+00\n")
    (d / "dynluls.def").write_text("".join(lines))
    return d


@pytest.fixture(scope="module")
def adaptive_run(shocked_flying):
    from cml_dluls.simulation.controller import run_case
    out = shocked_flying.parent / "run-adaptive"
    out.mkdir()
    for f in shocked_flying.iterdir():
        (out / f.name).write_bytes(f.read_bytes())
    res = run_case(out, tf=6.0e-6, time_step="adaptive", start="steady")
    return out, res


def test_steps_land_on_the_pulse_start_and_end(adaptive_run):
    out, res = adaptive_run
    ts = read_table(out / "timestep.dat")
    assert ts.shape[1] == 6 and ts.shape[0] == res.stats["accepted_steps"]
    for b in (T_ST, T_ST + T_SH):
        assert np.min(np.abs(ts[:, 0] - b)) <= 1e-9 * b, b
    assert np.all(np.diff(ts[:, 0]) > 0)
    assert np.allclose(np.cumsum(ts[:, 1]), ts[:, 0], rtol=1e-9)


def test_output_rows_on_the_deck_grid(adaptive_run):
    from conftest import complete_rows
    out, _ = adaptive_run
    rows = complete_rows(out)
    n = 60                                   # steps_to(6 us, 0.1 us)
    t_grid = np.cumsum(np.full(n, 1.0e-7))
    for stem in ("fhhist", "slider", "wload", "cestatii", "disk_atd", "actuator"):
        tab = rows[stem]
        t = tab[:, 0]
        assert tab.shape[0] >= n, stem
        assert np.allclose(t[-n:], t_grid, rtol=0, atol=1e-15), stem
    fh = rows["fhhist"]
    assert np.all(np.isfinite(fh)) and fh[:, 1].min() > 0


def test_adaptive_steps_are_larger_than_the_deck_dt_before_the_pulse(adaptive_run):
    out, _ = adaptive_run
    ts = read_table(out / "timestep.dat")
    before = ts[ts[:, 0] < T_ST * (1 - 1e-9)]
    assert before[:, 1].max() > 1.0e-7 * 1.5        # steady flight: the step grows


def test_rejected_attempt_is_undone_exactly(shocked_flying):
    """A step taken, undone by the loop's restore and retaken gives the same state."""
    from cml_dluls.case import read_case
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation.adaptive import AdaptiveLoop, Recorder
    from cml_dluls.simulation.deck_steady import with_start
    from cml_dluls.simulation.setup import build_model
    from cml_dluls.simulation.stepper import Stepper
    case = read_case(shocked_flying)
    m = with_start(case, build_model(case, NumericsProfile.from_name("corrected"), tf=2e-6),
                   "steady")
    rec = Recorder()
    s = Stepper(m, rec)
    st = s.initial()
    loop = AdaptiveLoop(m, s, rec, np.array([1e-7, 2e-7]), tol=1e-3, dt_max=1.6e-6,
                        dt_min=1e-9, breakpoints=[])
    # the Newton coupling of a variable step converges to 0.1 tol on the fly-height scale
    scales, limit = s.newton.step_test
    assert limit == pytest.approx(1e-4)
    assert np.allclose(scales, loop.norm.s_h_mm * 1e-3 / m.hm)
    saved = loop._save(st)
    a = s.coarse_step(st, dt=4e-7, crash_substeps=4)
    ref = (a.t, a.attitude, a.susp.u.copy(), a.p.copy())
    st2 = loop._restore(saved)
    assert st2.t == 0.0 and st2.step == 0
    b = s.coarse_step(st2, dt=4e-7, crash_substeps=4)
    assert b.t == ref[0] and b.attitude == ref[1]
    assert np.array_equal(b.susp.u, ref[2]) and np.array_equal(b.p, ref[3])


def test_steady_start_stays_at_its_steady_solve(adaptive_run):
    # before the pulse the slider flies at the steady solve of t = 0 (the first fhhist row)
    out, _ = adaptive_run
    fh = read_table(out / "fhhist.dat")
    pre = fh[fh[:, 0] < T_ST]
    assert np.allclose(pre[:, 1], pre[0, 1], rtol=5e-4)
    assert np.allclose(pre[:, 2], pre[0, 2], rtol=5e-4)


def test_timestep_figure(adaptive_run, tmp_path):
    from cml_dluls.cli import main
    out, _ = adaptive_run
    png = tmp_path / "ts.png"
    assert main(["plot", str(out), "--what", "timestep", "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000


@pytest.mark.slow
@pytest.mark.parametrize("case,tf", [("shock-steady", 3.2e-4)])
def test_adaptive_matches_fixed_step_shock(shared, tmp_path, case_copy, case, tf):
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / case)
    ref = read_table(shared / "oracle" / case / "expected-corrected" / "fhhist.dat")
    run_case(d, out=tmp_path / "a", time_step="adaptive")
    fh = read_table(tmp_path / "a" / "fhhist.dat")
    assert fh[:, 1].min() == pytest.approx(ref[:, 1].min(), rel=0.01)
    assert fh[:, 2].min() == pytest.approx(ref[:, 2].min(), rel=0.01)
    assert fh[:, 2].max() == pytest.approx(ref[:, 2].max(), rel=0.01)
    assert abs(fh[:, 5].min() - ref[:, 5].min()) <= max(0.01 * abs(ref[:, 5].min()), 1e-11)


def test_study_engine_passes_time_step_and_tol():
    from cml_dluls.studies.definition import run_accepts
    assert run_accepts("time_step") and run_accepts("tol")


def test_time_step_options_are_checked():
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation.adaptive import check_time_step
    corr = NumericsProfile.from_name("corrected")
    check_time_step("adaptive", corr, "fv", 1e-4, 1e-6, None)
    check_time_step("adaptive", corr, "fe", None, None, None)
    for args in (("sometimes", corr, "fv", None, None, None),
                 ("adaptive", NumericsProfile.from_name("legacy"), "fv", None, None, None),
                 ("adaptive", corr, "fem", None, None, None),
                 ("adaptive", corr, "fv", -1.0, None, None),
                 ("fixed", corr, "fv", None, 1e-6, None)):
        with pytest.raises(InputError):
            check_time_step(*args)


def _opening_time(d):
    ce = read_table(d / "cestatii.dat")
    k = np.flatnonzero((ce[:-1, 1] == 1) & (ce[1:, 1] == 0))
    return ce[k[0] + 1, 0] if k.size else None


def _last_50us(tab):
    return tab[tab[:, 0] >= tab[-1, 0] - 50e-6]


@pytest.mark.slow
def test_adaptive_dimple_opening_shock_steady(shared, case_copy):
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "shock-steady")
    run_case(d, time_step="adaptive")
    ref = _opening_time(shared / "oracle" / "shock-steady" / "expected-corrected")
    assert abs(_opening_time(d) - ref) <= 1e-6


@pytest.mark.slow
def test_adaptive_steady_98_settles_as_fixed(shared, case_copy, tmp_path):
    """Settled FH and pitch (mean of the last 50 us) of the adaptive run within 0.05 % of the
    corrected fixed-step run of the same deck (the oracle build lacks the shear fix, which
    moves the settled fly height by 0.4 %)."""
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "steady-98")
    run_case(d, out=tmp_path / "fixed")
    ref = read_table(tmp_path / "fixed" / "fhhist.dat")
    run_case(d, time_step="adaptive")
    fh = read_table(d / "fhhist.dat")
    for col in (1, 2):
        assert _last_50us(fh)[:, col].mean() == pytest.approx(_last_50us(ref)[:, col].mean(),
                                                              rel=5e-4)


@pytest.mark.slow
@pytest.mark.parametrize("case,what", [
    ("unload-liftoff", "lift_off"),
    ("load-landing", "landing")])
def test_adaptive_load_unload_times(shared, case_copy, case, what):
    from cml_dluls.simulation.controller import run_case
    from cml_dluls.simulation.loadunload import landing_time, lift_off_time
    d = case_copy(shared / "oracle" / case)
    ref = read_table(shared / "oracle" / case / "expected-corrected" / "fhhist.dat")
    run_case(d, time_step="adaptive")
    fh = read_table(d / "fhhist.dat")
    if what == "lift_off":
        t_ref, t = lift_off_time(ref[:, 0], ref[:, 1]), lift_off_time(fh[:, 0], fh[:, 1])
    else:
        t_ref = landing_time(ref[:, 0], ref[:, 1], float(ref[-1, 1]))
        t = landing_time(fh[:, 0], fh[:, 1], float(fh[-1, 1]))
    assert abs(t - t_ref) <= 1e-6


def test_adaptive_steps_load_the_suspension_with_the_fixed_step_actuator_lag(shared, case_copy,
                                                                              tmp_path):
    """On the ramp the tab follows the actuator: a variable step loads the suspension with the
    actuator of t_new - dt_deck, as the fixed-step loop's one-step lag does, not with that of
    the step's start (a lag of the whole step puts the descending slider 8.6 nm higher at
    40 us with 1.6 us steps; with the fixed-step lag the difference is 2 nm of 3.9 um)."""
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "load-landing")
    run_case(d, out=tmp_path / "fixed", tf=4.0e-5)
    res = run_case(d, out=tmp_path / "adaptive", tf=4.0e-5, time_step="adaptive")
    fixed = read_table(tmp_path / "fixed" / "fhhist.dat")
    ad = read_table(tmp_path / "adaptive" / "fhhist.dat")
    assert res.stats["accepted_steps"] < 60                 # steps far above dt_deck
    assert abs(ad[-1, 1] - fixed[-1, 1]) < 4.0e-9           # FH of about 4 um; 8.6 nm with a whole-step lag


def test_adaptive_tab_leaves_the_ramp_once_with_the_ramp_target_of_the_reference(shared,
                                                                                case_copy):
    """load-landing to 240 us with variable steps: the tab leaves the ramp once, within 1 us of
    the reference build's release, and the ramp target's velocity in lultab.dat stays within
    1 mm/s of the reference's (about 270 mm/s at the release).  A lag of the actuator that
    drops from dt_deck to zero when the step shrinks at the release makes that velocity jump
    tenfold and throws the tab back onto the ramp (docs/numerics.md §19.7)."""
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "load-landing")
    run_case(d, tf=2.4e-4, time_step="adaptive")
    ad = read_table(d / "lultab.dat")
    ref = read_table(shared / "oracle" / "load-landing" / "expected-corrected" / "lultab.dat")
    ref = ref[: len(ad)]
    assert np.allclose(ad[:, 0], ref[:, 0], rtol=0, atol=1e-12)

    def changes(tab):
        k = np.nonzero(np.diff(tab[:, 1]))[0]
        return tab[k + 1, 0], tab[k + 1, 1]

    t_ad, s_ad = changes(ad)
    t_ref, s_ref = changes(ref)
    assert len(t_ref) == 1 and s_ref[0] == 0            # the reference: one release
    assert len(t_ad) == 1 and s_ad[0] == 0
    assert abs(t_ad[0] - t_ref[0]) <= 1e-6
    assert np.max(np.abs(ad[:, 6] - ref[:, 6])) < 1.0


def test_a_persisting_crash_is_stepped_at_the_contact_step_without_retries(shared, case_copy):
    """steady-98 from the deck's attitude touches the disk within the first microsecond and
    stays crashed for several contact steps: the step after a crash step is proposed at the
    contact step again (a grown step would stop at the crash and be redone), so only the first
    step of the crash has rejected attempts."""
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "steady-98")
    run_case(d, tf=2.0e-6, time_step="adaptive")
    ts = read_table(d / "timestep.dat")
    contact = ts[:, 1] <= 1.0e-8 * (1.0 + 1e-9)          # dt_deck / i_dtfac of the deck
    runs = np.flatnonzero(contact[1:] & contact[:-1]) + 1
    assert runs.size >= 4                                 # a crash over several contact steps
    assert np.all(ts[runs, 5] == 0)


@pytest.mark.slow
def test_steady_98_from_the_deck_start_settles_at_its_steady_solve(shared, case_copy):
    """The corrected profile's own steady solve is where its dynamics settle: steady-98 from
    the deck's attitude, run with variable steps to 17 ms (the HGA's 2.5 kHz pitch mode,
    damped by about 1.2 %, needs that long to fall below 0.1 % in a 50-us mean), ends with
    the last-50-us means of fly height, pitch and roll within 0.1 % of ``steady`` of the deck."""
    from cml_dluls.api import steady
    from cml_dluls.simulation.controller import run_case
    d = case_copy(shared / "oracle" / "steady-98")
    st = steady(d)
    run_case(d, tf=1.7e-2, time_step="adaptive")
    last = _last_50us(read_table(d / "fhhist.dat"))
    assert last[:, 1].mean() == pytest.approx(st.fh_tec_m, rel=1e-3)
    assert last[:, 2].mean() == pytest.approx(st.pitch_rad, rel=1e-3)
    assert last[:, 3].mean() == pytest.approx(st.roll_rad, rel=1e-3)
