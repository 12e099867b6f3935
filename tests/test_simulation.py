"""Tests of the coupled time loop (issue 4): short oracle runs, profiles, exit codes.

Expected values come from the oracle's legacy builds (../shared/oracle), never from
the code under test.  The long versions of the oracle comparisons are in
tests/test_oracle_run.py (``@pytest.mark.slow``).
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ORACLE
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


def test_flying_corrected_profile_departs_only_by_the_shear_fix(tmp_path):
    """The corrected profile (defaults) differs from expected-corrected through the
    section-16 fixes; with the shear fix (defect 9) and the static-solve pivoting
    (defect 17) switched back it follows the oracle to 1e-3 until the first event."""
    prof = CORRECTED.with_(shear_hardcoded=True, gauss_jordan_signed_pivot=True)
    run(ORACLE / "flying", profile=prof, tf=4.0e-7, out=tmp_path)
    assert_matches(tmp_path, ORACLE / "flying" / "expected-corrected", 1e-3, until=4e-7)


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


def test_cli_fe_air_bearing_not_implemented(tmp_path, capsys):
    rc = main(["run", str(ORACLE / "flying"), "--air-bearing", "fe", "--out", str(tmp_path)])
    assert rc == 2
    assert "not implemented yet" in capsys.readouterr().err


def test_cli_missing_directory_is_input_error(tmp_path, capsys):
    rc = main(["run", str(tmp_path / "nope"), "--quiet"])
    assert rc == 2
    assert capsys.readouterr().err.startswith("error: ")
