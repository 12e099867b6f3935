"""``cml-dluls steady``: CML Air's steady problem (rail.dat + run.dat) and the deck balance.

Fast set: the pieces checked independently (air, slip table, face sampling, snapping,
the analytic Jacobians against finite differences, the exact stiffness against
differences of converged solutions), a coarse uniform TFC3 solve against CML Air's
193 x 193 answer with a loose bound (not an acceptance check), the CLI, and a small
deck.  Slow set (``-m slow``): the acceptance comparisons of issue 3.
"""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import ORACLE, SLIDERS

from cml_dluls.airbearing.cmlair.air import CMLFlow, cmlair_air
from cml_dluls.airbearing.cmlair.faces import cmlair_faces
from cml_dluls.airbearing.cmlair.grid import cmlair_controls, snap_nonnested
from cml_dluls.airbearing.cmlair.problem import cmlair_problem
from cml_dluls.airbearing.cmlair.steady import solve_attitude
from cml_dluls.api import steady
from cml_dluls.errors import InputError
from cml_dluls.io.rail import read_rail
from cml_dluls.io.rundat import read_run_dat

TFC3 = SLIDERS / "tfc-TFC3"
UNIFORM_193 = TFC3 / "cmlair" / "variants" / "uniform-193"


def read_result(path):
    """NOMINAL HM (nm), PITCH (urad), ROLL (urad), MIN. HEIGHT (nm) and the stiffness
    matrix of a CML Air result.dat."""
    text = path.read_text()
    lines = text.splitlines()
    k = next(i for i, ln in enumerate(lines) if "NOMINAL HM(NM)" in ln)
    err, fh, pitch, roll = (float(v) for v in lines[k + 1].split())
    mn = float(re.search(r"MIN\. HEIGHT =\s*([-0-9.Ee+]+)", text).group(1))
    stiff = None
    if "STIFFNESS MATRIX" in text:
        s = next(i for i, ln in enumerate(lines) if "STIFFNESS MATRIX" in ln)
        stiff = np.array([[float(v) for v in lines[s + 1 + r].split()[-3:]] for r in range(3)])
    return fh, pitch, roll, mn, stiff


@pytest.fixture(scope="module")
def tfc3():
    return read_rail(TFC3 / "rail.dat"), read_run_dat(UNIFORM_193 / "run.dat")


# ------------------------------------------------------------------ air, slip, faces
def test_standard_air_matches_the_shared_readme_values():
    # README of the slider data: CML Air used mu ~ 1.837e-5 Pa s, lambda ~ 68.6 nm at 25 C
    run = read_run_dat(TFC3 / "run.dat")
    air = cmlair_air(run, 0.0)
    assert air.p0 == pytest.approx(101325.0, rel=1e-12)
    assert air.mu == pytest.approx(1.837e-5, rel=1e-3)
    assert air.mfp == pytest.approx(68.6e-9, rel=2e-3)
    # hand evaluation of setAlt's formulas
    tk = 298.15
    assert air.mu == pytest.approx(1.458e-6 * tk ** 1.5 / (tk + 110.4), rel=1e-6)
    assert air.mfp == pytest.approx(8.31432 * tk / (math.sqrt(2) * math.pi * 3.65e-10 ** 2
                                                    * 6.02213e23 * 101325.0), rel=1e-12)
    # with use_standard_air = 0 the run.dat line is used
    run0 = read_run_dat(TFC3 / "cmlair" / "variants" / "run-dat-air-parameters" / "run.dat")
    a0 = cmlair_air(run0, 0.0)
    assert (a0.p0, a0.mfp, a0.mu) == (run0.p0, run0.mean_free_path, run0.viscosity)


def test_slip_models_follow_cmlair_codes():
    hm = 5e-9
    fk_table = CMLFlow.from_run(3, 68.6e-9, hm)          # run.dat 3 -> FK table (code 5)
    fk_full = CMLFlow.from_run(4, 68.6e-9, hm)
    pn = np.geomspace(0.05, 2000.0, 400)
    assert fk_table.iqpo == 5
    # linear interpolation in CML Air's tables: worst near z = 0.01 (log singularity)
    assert np.allclose(fk_table.q(pn), fk_full.q(pn), rtol=1e-4)
    assert not np.array_equal(fk_table.q(pn), fk_full.q(pn))
    first = CMLFlow.from_run(1, 68.6e-9, hm)
    al = 68.6e-9 / hm
    # first order: Q = 1 + 6 a / pn (no 1.25 factor, unlike the dynamic code)
    assert np.allclose(first.q(pn), 1.0 + 6.0 * al / pn, rtol=1e-14)
    second = CMLFlow.from_run(2, 68.6e-9, hm)
    assert np.allclose(second.q(pn), 1.0 + 6.0 * al / pn + 6.0 * al * al / pn ** 2, rtol=1e-14)
    # FK flow exceeds first-order slip at moderate Knudsen numbers and tends to 1
    assert fk_full.q(np.array([1e5]))[0] == pytest.approx(1.0, rel=1e-3)
    with pytest.raises(ValueError):
        CMLFlow.from_run(7, 68.6e-9, hm)


def test_face_sampling_is_ave_height(tfc3):
    from cml_dluls.geometry.cmlair import cmlair_uniform_grid
    from cml_dluls.geometry.rails import CMLAIR_OPTIONS, prepare_geometry
    from cml_dluls.geometry.recess import point_recess
    rail, run = tfc3
    geom = prepare_geometry(rail, hm=5e-9, options=CMLAIR_OPTIONS)
    x = cmlair_uniform_grid(41)
    y = cmlair_uniform_grid(37, geom.yl)
    f = cmlair_faces(geom, x, y)
    rng = np.random.default_rng(3)
    for i, j in zip(rng.integers(1, 41, 40), rng.integers(0, 37, 40)):
        # x face between nodes i-1 and i: 10 mid-point samples over the CV height of row j
        lo = y[0] if j == 0 else (y[j - 1] + y[j]) / 2
        hi = y[-1] if j == 36 else (y[j] + y[j + 1]) / 2
        ys = lo + (hi - lo) / 10 * (np.arange(10) + 0.5)
        r = point_recess(geom, np.full(10, (x[i - 1] + x[i]) / 2), ys)
        assert f.xmax[i, j] == r.max() and f.xmin[i, j] == r.min()
        assert f.xmean[i, j] == pytest.approx(r.mean(), rel=1e-13, abs=1e-12)
        c = 0.5 if r.max() - r.min() <= 1e-5 else (r.mean() - r.min()) / (r.max() - r.min())
        assert f.xc[i, j] == pytest.approx(c, rel=1e-9, abs=1e-9)   # summation order
    for i, j in zip(rng.integers(0, 41, 40), rng.integers(1, 37, 40)):
        lo = x[0] if i == 0 else (x[i - 1] + x[i]) / 2
        hi = x[-1] if i == 40 else (x[i] + x[i + 1]) / 2
        xs = lo + (hi - lo) / 20 * (np.arange(20) + 0.5)
        r = point_recess(geom, xs, np.full(20, (y[j - 1] + y[j]) / 2))
        assert f.ymax[i, j] == r.max() and f.ymin[i, j] == r.min()
        assert f.ymean[i, j] == pytest.approx(r.mean(), rel=1e-13, abs=1e-12)
    # some faces straddle a step (0 < c < 1), flat faces have c = 0.5
    assert ((f.xc[1:] > 0.0) & (f.xc[1:] < 1.0) & (f.xc[1:] != 0.5)).any()


def test_snap_moves_nearest_nodes_onto_controls():
    grid = np.linspace(0.0, 1.0, 41)
    controls = np.array([0.0, 0.1234, 0.5, 0.777, 1.0])
    g = snap_nonnested(grid, controls, 1.0)
    for c in controls:
        assert np.min(np.abs(g - c)) == 0.0
    assert np.all(np.diff(g) > 0)
    assert g[0] == 0.0 and g[-1] == 1.0
    # a node that was already exactly on a control stays put
    assert g[20] == 0.5


def test_controls_are_rail_vertices(tfc3):
    from cml_dluls.geometry.rails import CMLAIR_OPTIONS, prepare_geometry
    rail, _ = tfc3
    geom = prepare_geometry(rail, hm=5e-9, options=CMLAIR_OPTIONS)
    cx, cy = cmlair_controls(geom)
    assert cx[0] == 0.0 and cx[-1] == 1.0 and cy[-1] == pytest.approx(geom.yl)
    assert np.all(np.diff(cx) > 1e-3) and np.all(np.diff(cy) > 1e-3)
    xs = np.concatenate([geom.xr[k, :geom.npts[k]] for k in range(geom.n_rails)])
    inside = xs[(xs > 0) & (xs < 1)]
    # every interior rail x vertex is within the de-duplication distance of a control
    assert np.all(np.min(np.abs(inside[:, None] - cx[None, :]), axis=1) <= 1e-3 + 1e-15)


# ------------------------------------------------------------------ Jacobians
@pytest.fixture(scope="module")
def small(tfc3):
    rail, run = tfc3
    return cmlair_problem(rail, run, nx=33, ny=33, uniform=True)


def test_reynolds_jacobian_matches_finite_differences(small):
    s = small.solver
    theta = np.array([1.3, -20.0, -0.5])
    sol = s.solve(theta, None, tol=1e-6)
    p = sol.p.copy()
    p[1:-1, 1:-1] *= 1.0 + 0.01 * np.sin(np.arange(p[1:-1, 1:-1].size)).reshape(p[1:-1, 1:-1].shape)
    hn = s.plane(*theta)
    s._assemble(p, hn)
    jac = s._matrix().toarray()
    dres = s.dres.copy()
    r0 = s.res.copy()
    rng = np.random.default_rng(0)
    for col in rng.integers(0, s.mx * s.my, 12):
        i, j = col % s.mx + 1, col // s.mx + 1
        h = 1e-6 * p[i, j]
        q = p.copy()
        q[i, j] += h
        s._assemble(q, hn, want_jac=False)
        fd = (s.res - r0) / h
        assert np.allclose(jac[:, col], fd, rtol=1e-4, atol=1e-6 * np.abs(jac[:, col]).max())
    for k in range(3):
        th = theta.copy()
        h = 1e-6
        th[k] += h
        s._assemble(p, s.plane(*th), want_jac=False)
        fd = (s.res - r0) / h
        assert np.allclose(dres[k], fd, rtol=1e-4, atol=1e-5 * np.abs(dres[k]).max())


def test_exact_stiffness_matches_differences_of_converged_solutions(small):
    sol = solve_attitude(small)
    jac = sol.jac
    s = small.solver
    for k, h in enumerate((1e-4, 1e-3, 1e-3)):
        f = []
        for sgn in (1, -1):
            th = sol.theta.copy()
            th[k] += sgn * h
            p = s.solve(th, sol.p, tol=1e-12).p
            f.append(small.forces(p, th).vector())
        fd = (f[0] - f[1]) / (2 * h)
        assert np.allclose(jac[:, k], fd, rtol=2e-4, atol=1e-7 * np.abs(jac).max())
    # the answer balances the load to emax / 10
    assert sol.error < small.emax / 10


# ------------------------------------------------------------------ CML Air answers
def test_coarse_uniform_tfc3_near_cmlair_193():
    # NOT an acceptance check (97 x 97 vs CML Air's 193 x 193): a loose CI guard
    fh, pitch, roll, mn, _ = read_result(UNIFORM_193 / "result.dat")
    st = steady(TFC3, nx=97, ny=97, uniform=True)
    assert st.fh_tec_m * 1e9 == pytest.approx(fh, rel=0.05)
    assert st.pitch_rad * 1e6 == pytest.approx(pitch, rel=0.03)
    assert abs(st.roll_rad * 1e6 - roll) < 1.0
    assert st.grid == {"nx": 97, "ny": 97, "adaptive": False}
    # load balance: positive + negative force = 0.8 g
    assert (st.force_pos_n + st.force_neg_n) / 9.81e-3 == pytest.approx(0.8, rel=1e-4)


def _uniform_case(tmp_path):
    d = tmp_path / "tfc3-uniform"
    d.mkdir()
    shutil.copy(TFC3 / "rail.dat", d / "rail.dat")
    shutil.copy(UNIFORM_193 / "run.dat", d / "run.dat")
    return d


@pytest.mark.slow
def test_acceptance3_uniform_193_matches_cmlair(tmp_path):
    fh, pitch, roll, mn, stiff = read_result(UNIFORM_193 / "result.dat")
    st = steady(_uniform_case(tmp_path))
    assert st.grid["nx"] == 193 and not st.grid["adaptive"]
    assert st.fh_tec_m * 1e9 == pytest.approx(fh, rel=0.01)
    assert st.pitch_rad * 1e6 == pytest.approx(pitch, rel=0.01)
    assert abs(st.roll_rad * 1e6 - roll) < 1.0
    assert st.min_clearance_m * 1e9 == pytest.approx(mn, rel=0.01)
    # CML Air's stiffness is a forward difference with a 0.25 nm step: within 10 %
    assert np.allclose(st.stiffness[:2, :2], stiff[:2, :2], rtol=0.1)


@pytest.mark.slow
def test_acceptance3_shipped_adaptive_193_matches_cmlair():
    fh, pitch, roll, mn, stiff = read_result(TFC3 / "cmlair" / "result.dat")
    st = steady(TFC3)
    assert st.grid["adaptive"]
    assert st.fh_tec_m * 1e9 == pytest.approx(fh, rel=0.02)
    assert st.pitch_rad * 1e6 == pytest.approx(pitch, rel=0.02)
    assert abs(st.roll_rad * 1e6 - roll) < 1.0
    # the adapted grid is CML Air's x.dat / y.dat
    xs = np.array((TFC3 / "cmlair" / "x.dat").read_text().split(), float)
    ys = np.array((TFC3 / "cmlair" / "y.dat").read_text().split(), float)
    assert np.abs(st.x - xs).max() < 1e-4 and np.abs(st.y - ys).max() < 1e-4


@pytest.mark.slow
@pytest.mark.parametrize("model", ["flying-td-model-1", "flying-td-model-2a", "flying-td-model-2b"])
def test_acceptance3_flying_td_match_cmlair(model, tmp_path):
    src = SLIDERS / model
    d = tmp_path / model
    d.mkdir()
    shutil.copy(src / "rail.dat", d / "rail.dat")
    shutil.copy(src / "cmlair" / "run.dat", d / "run.dat")   # the run.dat CML Air was given
    run = read_run_dat(d / "run.dat")
    assert run.use_imf                                          # IMF on, as run.dat says
    fh, pitch, roll, mn, _ = read_result(src / "cmlair" / "result.dat")
    st = steady(d)
    assert st.force_imf_n < 0.0
    assert st.fh_tec_m * 1e9 == pytest.approx(fh, rel=0.02)
    assert st.pitch_rad * 1e6 == pytest.approx(pitch, rel=0.02)
    assert abs(st.roll_rad * 1e6 - roll) < 1.0
    assert st.min_clearance_m * 1e9 == pytest.approx(mn, rel=0.02)


# ------------------------------------------------------------------ dynamics decks
#: The corrected dynamics of the 0.8 g decks end in a lightly damped pitch oscillation: two
#: modes, maxima ~200 us apart (steady-98 reference: 134, 285, 410 us; the port's 1.2 ms
#: continuation of flying: 409, 625, 809, 1010, 1199 us) beating with a ~400 us period.
#: "The settled end" is the equilibrium this oscillation swings about, i.e. the mean over
#: whole periods: the last 400 us (acceptance 4's decision, see the issue note).
SETTLE_WINDOW = 400e-6


@pytest.mark.slow
def test_acceptance4_steady98_deck_balance_matches_settled_dynamics():
    a = np.loadtxt(ORACLE / "steady-98" / "expected-corrected" / "fhhist.dat")
    sel = a[:, 0] >= a[-1, 0] - SETTLE_WINDOW
    fh, pitch, roll = a[sel, 1].mean(), a[sel, 2].mean(), a[sel, 3].mean()
    st = steady(ORACLE / "steady-98", profile="oracle-corrected")   # the reference's build
    assert st.source == "deck" and st.grid["nx"] == 98
    print(f"steady-98: FH {st.fh_tec_m / fh - 1:+.2e}, pitch {st.pitch_rad / pitch - 1:+.2e}, "
          f"roll {1e6 * (st.roll_rad - roll):+.3f} urad")
    assert st.fh_tec_m == pytest.approx(fh, rel=0.005)
    assert st.pitch_rad == pytest.approx(pitch, rel=0.005)
    assert abs(st.roll_rad - roll) < 0.1e-6
    assert st.min_clearance_m == pytest.approx(a[sel, 5].mean(), rel=0.01)


@pytest.mark.slow
def test_acceptance4_flying_deck_balance_matches_the_continued_dynamics(tmp_path):
    """flying's reference (200 us) ends half-way through its first slow period.  The port's
    oracle-corrected run reproduces it over those 200 us (to 1e-6, checked here) and is
    continued to 1 ms; the mean over 200..1000 us (two 400 us periods) is the settled end."""
    from cml_dluls import run
    run(ORACLE / "flying", profile="oracle-corrected", tf=1.0e-3, out=tmp_path)
    a = np.loadtxt(tmp_path / "fhhist.dat")
    ref = np.loadtxt(ORACLE / "flying" / "expected-corrected" / "fhhist.dat")
    n = len(ref)
    assert np.allclose(a[:n, 0], ref[:, 0])
    dev = np.abs(a[:n, 1:4] - ref[:, 1:4]).max(axis=0) / np.abs(ref[:, 1:4]).max(axis=0)
    assert np.all(dev < 1e-6), dev
    sel = (a[:, 0] >= 200e-6) & (a[:, 0] <= 200e-6 + 2 * SETTLE_WINDOW)
    st = steady(ORACLE / "flying", profile="oracle-corrected")
    print(f"flying: FH {st.fh_tec_m / a[sel, 1].mean() - 1:+.2e}, "
          f"pitch {st.pitch_rad / a[sel, 2].mean() - 1:+.2e}")
    assert st.fh_tec_m == pytest.approx(a[sel, 1].mean(), rel=0.005)
    assert st.pitch_rad == pytest.approx(a[sel, 2].mean(), rel=0.005)
    assert abs(st.roll_rad - a[sel, 3].mean()) < 0.1e-6


def test_flying_deck_balance_near_dynamic_run():
    # fast guard on the 66 x 66 flying case: its 200 us reference ends half-way through the
    # first slow period (pitch still swings 87..90 urad), so the bound here is loose; the
    # settled comparison is the slow test above
    a = np.loadtxt(ORACLE / "flying" / "expected-corrected" / "fhhist.dat")
    sel = a[:, 0] >= 100e-6
    fh, pitch, roll = a[sel, 1].mean(), a[sel, 2].mean(), a[sel, 3].mean()
    st = steady(ORACLE / "flying", profile="oracle-corrected")
    assert st.source == "deck"
    assert st.fh_tec_m == pytest.approx(fh, rel=0.01)
    assert st.pitch_rad == pytest.approx(pitch, rel=0.03)
    assert abs(st.roll_rad - roll) < 1.0e-6
    # the air bearing carries the gram load (0.8 g) at the balance, within the
    # suspension's vertical-stiffness correction
    assert (st.force_pos_n + st.force_neg_n) / 9.81e-3 == pytest.approx(0.8, rel=0.05)


def test_deck_refuses_grid_options():
    with pytest.raises(InputError):
        steady(ORACLE / "flying", nx=65, ny=65)


# ------------------------------------------------------------------ CLI
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "cml_dluls.cli", "steady", *map(str, args)],
                          capture_output=True, text=True, timeout=600)


def test_cli_json_and_text(tmp_path):
    d = _uniform_case(tmp_path)
    r = _cli(d, "--json", "--uniform", "--nx", 33, "--ny", 33)
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    for key in ("fh_tec_m", "min_clearance_m", "min_x_m", "min_y_m", "pitch_rad", "roll_rad",
                "stiffness", "grid", "iterations"):
        assert key in obj
    assert obj["grid"]["nx"] == 33 and obj["grid"]["ny"] == 33
    assert 1e-9 < obj["fh_tec_m"] < 2e-8 and obj["pitch_rad"] > 0
    assert obj["min_clearance_m"] < obj["fh_tec_m"]
    r = _cli(d, "--uniform", "--nx", 33, "--ny", 33)
    assert r.returncode == 0
    assert "fly height at trailing-edge centre" in r.stdout and "stiffness" in r.stdout


def test_cli_errors(tmp_path):
    r = _cli(tmp_path / "missing")
    assert r.returncode == 2 and r.stderr.startswith("error: ")
    assert "Traceback" not in r.stderr
    d = _uniform_case(tmp_path)
    r = _cli(d, "--nx", 2)
    assert r.returncode == 2 and "--nx" in r.stderr
    bad = d / "run.dat"
    text = bad.read_text(encoding="latin-1")
    assert " 2 3 1.0000E-007" in text
    bad.write_text(text.replace(" 2 3 1.0000E-007", " 2 7 1.0000E-007"), encoding="latin-1")
    r = _cli(d, "--uniform", "--nx", 33, "--ny", 33)
    assert r.returncode == 2 and "run.dat" in r.stderr


def test_coupled_and_nested_searches_agree(small):
    # two different algorithms (coupled Newton; CML Air-style nested quasi-Newton with
    # forward-difference Jacobian and Broyden updates) converge to the same attitude
    from cml_dluls.airbearing.cmlair.steady import solve_attitude_nested
    a = solve_attitude(small)
    b = solve_attitude_nested(small)
    assert b.error < small.emax / 10
    assert np.allclose(a.theta, b.theta, rtol=2e-5, atol=1e-5)


def test_suspension_stiffness_targets(tfc3):
    # usestiff = 1: the pitch/roll torques about the load point must equal
    # (PSA - pitch) Kp and (RSA - roll) Kr at the answer (UpdateSuspensionTorques)
    from dataclasses import replace
    rail, run = tfc3
    run = replace(run, use_stiffness=1, psa=0.0185, rsa=1.0e-4)
    prob = cmlair_problem(rail, run, nx=33, ny=33, uniform=True)
    sol = solve_attitude(prob)
    xl, hm = prob.xl, prob.hm
    pitch = -sol.theta[1] * hm / xl
    roll = sol.theta[2] * hm / xl
    tp = sol.forces.xf * xl * 9.81          # N m about the load point
    tr = sol.forces.yf * xl * 9.81
    assert tp == pytest.approx((0.0185 - pitch) * run.pitch_stiffness, rel=1e-5)
    assert tr == pytest.approx((1.0e-4 - roll) * run.roll_stiffness, rel=1e-4, abs=1e-13)
    assert sol.forces.f == pytest.approx(run.load, rel=1e-5)
    # a stiffer roll spring pulls the roll towards RSA
    run2 = replace(run, roll_stiffness=run.roll_stiffness * 100)
    sol2 = solve_attitude(cmlair_problem(rail, run2, nx=33, ny=33, uniform=True))
    assert abs(sol2.theta[2] * hm / xl - 1e-4) < abs(roll - 1e-4)


def test_cli_fe_air_bearing_options():
    # the FE air bearing (airbearing/fe/steady_fe.py) adapts its own
    # mesh: FV grid options are refused (exit 2); a deck's FE balance is in
    # tests/test_fe_timeloop.py
    r = _cli(TFC3, "--air-bearing", "fe", "--nx", 65, "--ny", 65)
    assert r.returncode == 2 and "FE air bearing" in r.stderr


def test_answer_independent_of_start_and_height_scale(tfc3):
    # CML Air's height unit is max(run.dat hm, 5 nm): a different start changes the unit
    # and the search path, not the converged attitude
    from dataclasses import replace
    from cml_dluls.airbearing.cmlair.steady import steady_from_run_dat
    rail, run = tfc3
    a = steady_from_run_dat(rail, run, nx=33, ny=33, uniform=True)
    b = steady_from_run_dat(rail, replace(run, hm=20e-9, pitch=200e-6, roll=10e-6),
                            nx=33, ny=33, uniform=True)
    assert b.fh_tec_m == pytest.approx(a.fh_tec_m, rel=1e-6)
    assert b.pitch_rad == pytest.approx(a.pitch_rad, rel=1e-6)
    assert b.roll_rad == pytest.approx(a.roll_rad, rel=1e-4, abs=1e-10)


def _old_grid_case(tmp_path, iadpt=0):
    d = tmp_path / "tfc3-oldgrid"
    d.mkdir()
    shutil.copy(TFC3 / "rail.dat", d / "rail.dat")
    text = (UNIFORM_193 / "run.dat").read_text(encoding="latin-1")
    assert " 1 1 0 0 1\n" in text
    (d / "run.dat").write_text(text.replace(" 1 1 0 0 1\n", f" 1 1 1 {iadpt} 1\n"),
                               encoding="latin-1")
    for f in ("x.dat", "y.dat"):
        shutil.copy(TFC3 / "cmlair" / f, d / f)
    return d


def test_old_grid_input_errors(tmp_path):
    d = _old_grid_case(tmp_path)
    (d / "y.dat").unlink()
    with pytest.raises(InputError, match="x.dat and y.dat"):
        steady(d)
    (d / "y.dat").write_text(" ".join(["0.5"] * 193))
    with pytest.raises(InputError):
        steady(d)


@pytest.mark.slow
def test_cmlair_final_grid_imported_reproduces_cmlair(tmp_path):
    # spec 2.1 step 3: on CML Air's own final x.dat / y.dat (ioldgrid 1, iadpt 0) the
    # solver alone is compared: expected < 0.1 % in FH and pitch
    fh, pitch, roll, mn, _ = read_result(TFC3 / "cmlair" / "result.dat")
    st = steady(_old_grid_case(tmp_path))
    assert not st.grid["adaptive"]
    assert st.fh_tec_m * 1e9 == pytest.approx(fh, rel=1e-3)
    assert st.pitch_rad * 1e6 == pytest.approx(pitch, rel=1e-3)
    assert abs(st.roll_rad * 1e6 - roll) < 0.1


def _imf_deck(tmp_path):
    import shutil
    src = ORACLE / "flying"
    for name in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(src / name, tmp_path / name)
    s = (src / "dynluls.def").read_text()
    row = "0  1.000000E-19  1.000000E-76  0.000000E+00"
    assert s.count(row) == 1
    (tmp_path / "dynluls.def").write_text(s.replace(row, "1" + row[1:]))
    return tmp_path


def test_deck_steady_with_intermolecular_force(tmp_path):
    """imf_opt = 1: the attractive IMF (A = 1e-19 J) pulls the slider down by about
    F_imf / k_z (the air bearing's vertical stiffness): a check of sign and size that
    does not use the IMF code's own numbers beyond its total force."""
    base = steady(ORACLE / "flying")
    st = steady(_imf_deck(tmp_path))
    assert base.force_imf_n == 0.0
    assert st.force_imf_n < -1e-4                      # attractive, N
    drop = base.fh_tec_m - st.fh_tec_m
    expected = -st.force_imf_n / base.stiffness_si[0, 0]
    assert drop > 0
    assert drop == pytest.approx(expected, rel=0.2)


@pytest.mark.slow
def test_deck_steady_with_imf_is_the_settled_corrected_dynamics(tmp_path):
    """The corrected time loop with imf_opt = 1 (lagged IMF spacing) run for 1 ms settles,
    over whole periods of its slow pitch mode, at the deck-steady attitude with IMF."""
    from cml_dluls import run
    (tmp_path / "deck").mkdir()
    d = _imf_deck(tmp_path / "deck")
    run(d, profile="corrected", tf=1.0e-3, out=tmp_path / "out")
    a = np.loadtxt(tmp_path / "out" / "fhhist.dat")
    sel = (a[:, 0] >= 200e-6) & (a[:, 0] <= 200e-6 + 2 * SETTLE_WINDOW)
    st = steady(d)
    assert st.fh_tec_m == pytest.approx(a[sel, 1].mean(), rel=0.005)
    assert st.pitch_rad == pytest.approx(a[sel, 2].mean(), rel=0.005)
    assert abs(st.roll_rad - a[sel, 3].mean()) < 0.1e-6


def test_deck_steady_from_far_starts_reaches_the_same_balance():
    """The trust-region steps reach the balance from starts far above it (2.5x the fly
    height, 2.8x the pitch) and from the other roll side; the grid stays the deck's, so
    the answer is the same; a start in contact is refused with a clear message."""
    from cml_dluls.simulation.deck_steady import steady_from_deck
    ref = steady_from_deck(ORACLE / "flying")
    for start in ((20e-9, 250e-6, 10e-6), (12e-9, 150e-6, -20e-6)):
        st = steady_from_deck(ORACLE / "flying", start=start)
        assert st.iterations <= 20, start
        assert st.fh_tec_m == pytest.approx(ref.fh_tec_m, rel=1e-4), start
        assert st.pitch_rad == pytest.approx(ref.pitch_rad, rel=1e-4), start
        assert abs(st.roll_rad - ref.roll_rad) < 1e-9, start
    from cml_dluls.errors import NumericalError
    with pytest.raises(NumericalError, match="start attitude crashes"):
        steady_from_deck(ORACLE / "flying", start=(5e-9, 50e-6, -20e-6))
