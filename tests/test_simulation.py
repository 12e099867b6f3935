"""Tests of the coupled time loop (issue 4): short oracle runs, profiles, exit codes.

Expected values come from the oracle's legacy builds (../shared/oracle), never from
the code under test.  The long versions of the oracle comparisons are in
tests/test_oracle_run.py (``@pytest.mark.slow``).
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ORACLE, compare_until
from cml_dluls.cli import main
from cml_dluls.compare import compare_dirs
from cml_dluls.io.results import read_results
from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED
from cml_dluls.simulation import run
from cml_dluls.simulation.stepper import not_converged, relative_changes
from cml_dluls.simulation.state import SliderAttitude

ACCEPTANCE_FILES = ("fhhist.dat", "slider.dat", "cestatii.dat", "wload.dat")
#: a closed contact element's spacing is round-off of two ~1 mm DOF values (~1e-15 mm):
#: its last bit depends on the order of floating-point operations, not on the physics
ROUNDOFF_MM = 1.0e-12


def assert_matches(result, reference, rtol, until=None, files=ACCEPTANCE_FILES):
    """compare_dirs must pass, except for columns whose reference is pure round-off
    (|value| < 1e-12 in its unit, e.g. a closed dimple's spacing), which must then
    agree to that absolute level."""
    cmp = compare_dirs(result, reference, rtol=rtol, files=files, until=until)
    bad = []
    for f in cmp.files:
        assert f.problem is None, (f.file, f.problem)
        assert f.matched > 0, f.file
        for c in f.columns:
            if c.ok:
                continue
            ref = read_results(reference, files=[f.file])[f.file]
            col = ref.column(c.column)
            if until is not None:
                col = col[ref.t <= until * (1 + 1e-9)]
            if np.nanmax(np.abs(col)) < ROUNDOFF_MM:
                mine = read_results(result, files=[f.file])[f.file]
                assert np.nanmax(np.abs(mine.column(c.column))) < ROUNDOFF_MM, (f.file, c.name)
                continue
            bad.append(f"{c.file} column {c.column} ({c.name}): {c.deviation:.3g} > {c.tolerance:g}")
    assert not bad, "; ".join(bad)
    return cmp


# ---------------------------------------------------------------- coupling test semantics
def test_relative_changes_legacy_nan_converged_inf_not():
    a = SliderAttitude(5.0, 1.0, 0.0)
    e = relative_changes(a, SliderAttitude(5.0, 1.0, 0.0), legacy=True)
    assert np.isnan(e[2]) and not not_converged(e, 1e-4)       # 0/0 = NaN counts as converged
    e = relative_changes(a, SliderAttitude(5.0, 1.0, 1e-3), legacy=True)
    assert e[2] == pytest.approx(1.0) and not_converged(e, 1e-4)
    e = relative_changes(SliderAttitude(5.0, 1.0, 1e-3), SliderAttitude(5.0, 1.0, 0.0), legacy=True)
    assert np.isinf(e[2]) and not_converged(e, 1e-4)


def test_relative_changes_corrected_nan_is_not_converged():
    a = SliderAttitude(5.0, 1.0, 0.0)
    assert not not_converged(relative_changes(a, a, legacy=False), 1e-4)
    nan = SliderAttitude(float("nan"), 1.0, 0.0)
    assert not_converged(relative_changes(a, nan, legacy=False), 1e-4)
    assert not not_converged(relative_changes(a, nan, legacy=True), 1e-4)   # defect 2


# ---------------------------------------------------------------- short oracle runs
@pytest.fixture(scope="module")
def flying_legacy(tmp_path_factory):
    d = tmp_path_factory.mktemp("flying-legacy")
    res = run(ORACLE / "flying", profile="legacy", tf=5.0e-7, out=d)
    return d, res


def test_flying_legacy_short_matches_oracle(flying_legacy):
    """Acceptance 1 (short): the legacy profile reproduces expected-legacy to 1e-3 until the
    first event, and in fact to 1e-6 through the first fine-stepped interval (0.4-0.5 us:
    crash, impact model, film clamp, sub-step rows)."""
    d, res = flying_legacy
    assert_matches(d, ORACLE / "flying" / "expected-legacy", 1e-3, until=4e-7)
    cmp = compare_dirs(d, ORACLE / "flying" / "expected-legacy", rtol=1e-6, until=5e-7)
    assert cmp.ok, [(c.file, c.name, c.deviation) for f in cmp.files for c in f.columns if not c.ok]
    assert res.stats["fine_intervals"] == 1 and res.stats["fine_steps"] == 10


def test_flying_write_schedules(flying_legacy):
    """Group A: t = 0 row + one per coarse interval; group B: no t = 0 row, one per sub-step;
    group C: t = 0 row and one per (sub-)step (legacy-outputs.md section 0)."""
    d, res = flying_legacy
    n_a = len(res["fhhist"])
    assert n_a == 6 and res["fhhist"].t[0] == 0.0
    assert len(res["slider"]) == 4 + 10 and res["slider"].t[0] == pytest.approx(1e-7)
    assert len(res["actuator"]) == 1 + 4 + 10
    for stem in ("hpoint", "hfloor", "wload", "cpressures", "contact", "impact", "imf", "electro",
                 "disk_atd"):
        assert len(res[stem]) == n_a, stem
    for stem in ("cestatii", "lultab", "beam"):
        assert len(res[stem]) == len(res["slider"]), stem
    # sub-step rows are dt/dtfac apart; the group A row closes the interval
    ts = res["slider"].t
    assert np.allclose(np.diff(ts[4:]), 1e-8) and res["fhhist"].t[-1] == pytest.approx(5e-7)
    assert (d / "x.dat").is_file() and (d / "presf_ABS.dat").is_file()


def test_flying_oracle_corrected_short_matches_oracle(tmp_path):
    """The oracle's corrected build (legacy + Newmark fix) through the first fine interval."""
    res = run(ORACLE / "flying", profile=ORACLE_CORRECTED, tf=5.0e-7, out=tmp_path,
              solver="legacy")
    assert_matches(tmp_path, ORACLE / "flying" / "expected-corrected", 1e-3, until=5e-7)
    assert res.stats["fine_intervals"] == 1


#: cases whose compare-until is the first step or a few steps (fast), with the acceptance
#: tolerance of their issue (4: flying 1e-3, shocks 5e-3; 5: load/unload 5e-3; 6: shock-disk 5e-3)
SHORT_CASES = [("flying", 1e-3), ("steady-98", 1e-3), ("shock-halfsine", 5e-3),
               ("shock-disk", 5e-3), ("unload", 5e-3), ("load", 5e-3), ("load-landing", 5e-3)]


@pytest.mark.parametrize("case,rtol", SHORT_CASES)
def test_corrected_differs_from_the_oracle_build_by_the_shear_fix_alone(case, rtol, tmp_path):
    """expected-corrected is legacy + the Newmark fix; the corrected profile also fixes the
    rest of section 16.  Of those fixes only the shear fix (defect 9: deck viscosity
    instead of 1.85e-5, lever y - yl/2 instead of y - 0.5) moves these histories beyond the
    acceptance tolerance: with that switch set back, and the oracle build's fixed-point
    coupling (switch coupling_fixed_point: Newton removes the fixed point's O(emax) coupling
    error, see tests/test_coupling_newton.py), every other corrected fix follows the oracle
    until the first event, and without it the yaw (slider.dat rotz) departs."""
    t = compare_until(ORACLE / case)
    ref = ORACLE / case / "expected-corrected"
    run(ORACLE / case, profile=CORRECTED.with_(shear_hardcoded=True, coupling_fixed_point=True),
        tf=t + 2e-7, out=tmp_path / "shear-legacy")
    assert_matches(tmp_path / "shear-legacy", ref, rtol, until=t)
    run(ORACLE / case, profile=CORRECTED, tf=t + 2e-7, out=tmp_path / "corrected")
    cmp = compare_dirs(tmp_path / "corrected", ref, rtol=rtol, files=["slider.dat"], until=t)
    rotz = [c for c in cmp.files[0].columns if c.name == "rotz"][0]
    assert rotz.deviation > 0.1


def test_cli_run_corrected_default(tmp_path, capsys):
    """`cml-dluls run --tf` with the default (corrected) profile: exit 0, valid files, and the
    fly height within 1 % of the oracle's corrected build."""
    rc = main(["run", str(ORACLE / "flying"), "--tf", "3e-7", "--out", str(tmp_path), "--quiet"])
    assert rc == 0
    res = read_results(tmp_path)
    fh = res["fhhist"]["fh"]
    t = res["fhhist"].t
    assert t[-1] > 3e-7 - 1e-12 and np.all(np.isfinite(fh))
    ref = read_results(ORACLE / "flying" / "expected-corrected").until(t[-1] + 1e-12)
    assert np.allclose(ref["fhhist"].t, t)
    assert np.allclose(fh, ref["fhhist"]["fh"], rtol=1e-2)


def test_cli_missing_directory_is_input_error(tmp_path, capsys):
    rc = main(["run", str(tmp_path / "nope"), "--quiet"])
    assert rc == 2
    assert capsys.readouterr().err.startswith("error: ")


# ---------------------------------------------------------------- acceptance 4: dimple
def _dimple_case(d):
    """A small case made from the flying deck: no disk rotation (no air bearing), slider
    10 um above the disk, no gram load, dimple preload 1 mN, 34 x 34 grid, and a 4000 G
    half-sine shock along -z (suspension pulled away from the disk) for 10 us from 2 us."""
    import shutil
    src = ORACLE / "flying"
    d.mkdir()
    for name in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(src / name, d / name)
    s = (src / "dynluls.def").read_text()
    reps = [("8.000000E-04  0.000000E+00  0.000000E+00", "0.000000E+00  0.000000E+00  0.000000E+00"),
            ("0.000000E+00  1.000000E+04  1.000000E-07  2.000000E-04",
             "0.000000E+00  0.000000E+00  1.000000E-07  4.000000E-05"),
            ("7.000000E-09  1.200000E-04  0.000000E+00", "1.000000E-05  1.000000E-04  0.000000E+00"),
            ("1  0  0  66  66  1  1", "0  0  0  34  34  1  1"),
            ("8  9  1  0.000000E+00  0.000000E+00", "8  9  1  0.000000E+00  1.000000E+00"),
            ("0  0.000000E+00  0.000000E+00  1.000000E+00  0.000000E+00  0.000000E+00  0.000000E+00  "
             "1.000000E+00",
             "1  0.000000E+00  0.000000E+00  -1.000000E+00  2.000000E-06  1.000000E-05  4.000000E+03  "
             "1.000000E+00")]
    for a, b in reps:
        assert s.count(a) == 1, a
        s = s.replace(a, b)
    (d / "dynluls.def").write_text(s)
    return d


class _Recorder:
    """Sink that records the raw dimple multiplier force and status after every step."""

    def __init__(self, model):
        self.m = model
        self.rows = []

    def group_b(self, st, events):
        s = self.m.susp
        self.rows.append((st.t, st.susp.closed[0], float(st.susp.u[s.n] / st.susp.ffac),
                          float(s.contact_gaps(st.susp)[0]), tuple(events)))

    def group_a(self, *a):
        pass

    def actuator(self, *a):
        pass

    def disk_atd(self, *a):
        pass


@pytest.mark.parametrize("profile", ["corrected", "legacy"])
def test_dimple_opens_and_closes_under_a_strong_shock(tmp_path, profile):
    """Acceptance 4: the dimple separates during the pulse and closes again afterwards; the
    closing is triggered by the penetration test (gap <= -1e-8 mm), the impact condition
    then makes the penetration decay, and the raw contact force stays above the release
    threshold (-1e-3 mN) while the element is closed.  cestatii.dat shows the changes."""
    from cml_dluls.case import read_case
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation.setup import build_model
    from cml_dluls.simulation.stepper import Stepper

    d = _dimple_case(tmp_path / "dimple")
    prof = NumericsProfile.from_name(profile)
    model = build_model(read_case(d), prof)
    rec = _Recorder(model)
    stepper = Stepper(model, rec)
    st = stepper.initial()
    while st.t <= model.tf:
        st = stepper.coarse_step(st)
    t, closed, force, gap = (np.array([r[i] for r in rec.rows]) for i in range(4))
    closed = closed.astype(bool)
    flips = np.nonzero(closed[1:] != closed[:-1])[0] + 1
    assert closed[0] and len(flips) >= 2, flips
    k_open, k_close = flips[0], flips[1]
    assert not closed[k_open] and closed[k_close]
    assert 2e-6 < t[k_open] < t[k_close]
    # opening: released when the multiplier went below -f_fac/1000 (-1e-3 mN); the
    # multiplier is then zeroed
    assert force[k_open] == 0.0
    # closing: the penetration test of section 9.7 fired
    assert gap[k_close] <= -1e-8
    # the impact condition and the constraint pull the penetration back towards 0
    assert abs(gap[-1]) < 1e-3 * abs(gap[k_close])
    # while closed the contact force stays above the release threshold
    assert np.all(force[closed] >= -1e-3)
    # the same in the written file (both profiles write it the same way)
    run(d, profile=prof, out=tmp_path / "out")
    ce = read_results(tmp_path / "out")["cestatii"]
    status = ce.column(2)
    assert np.array_equal(status.astype(bool), closed)
    assert np.all(ce.column(4) >= 0.0)


# ---------------------------------------------------------------- short versions of the slow set
@pytest.mark.parametrize("profile,ref", [("legacy", "expected-legacy"),
                                         ("oracle-corrected", "expected-corrected")])
def test_shock_halfsine_short(tmp_path, profile, ref):
    """Acceptance 2 (short): shock-halfsine until its first event (4e-7 s), rtol 5e-3."""
    run(ORACLE / "shock-halfsine", profile=profile, tf=4.0e-7, out=tmp_path)
    assert_matches(tmp_path, ORACLE / "shock-halfsine" / ref, 5e-3, until=4e-7)


def test_steady_98_short(tmp_path):
    """Acceptance 1 (short): the 98 x 98 case until its first event (4e-7 s)."""
    run(ORACLE / "steady-98", profile="oracle-corrected", tf=4.0e-7, out=tmp_path)
    assert_matches(tmp_path, ORACLE / "steady-98" / "expected-corrected", 1e-3, until=4e-7)


def test_legacy_case_shock_short(tmp_path):
    """Acceptance 3 (short): the unpatched public build's disk-less shock case, 10 steps."""
    from conftest import LEGACY_CASES
    run(LEGACY_CASES / "shock", profile="legacy", tf=5.0e-7, out=tmp_path)
    assert_matches(tmp_path, LEGACY_CASES / "shock" / "expected-legacy", 1e-3, until=5e-7,
                   files=("fhhist.dat", "slider.dat"))
