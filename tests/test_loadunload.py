"""Load/unload through the time loop (issue 5), short runs (the fast set).

Expected values come from the deck (ramp slope, actuator speed, lever arm) or from the
oracle's legacy builds (../shared/oracle), never from the code under test.  The
structure-level versions of the ramp/actuator checks are in tests/test_actuator_ramp.py;
the long oracle runs in tests/test_oracle_lul.py (``@pytest.mark.slow``).
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.case import read_case
from cml_dluls.io.deck import RampPoint, write_dynluls_def
from cml_dluls.io.results import read_results
from cml_dluls.simulation import run
from cml_dluls.simulation.loadunload import landing_time, lift_off_time, ramp_events
from test_simulation import assert_matches

LUL_FILES = ("fhhist.dat", "slider.dat", "cestatii.dat", "wload.dat", "lultab.dat",
             "actuator.dat", "beam.dat")


def _lultab(out):
    return read_results(out, files=["lultab.dat"])["lultab.dat"]


def _col(tab, k):
    """Column k (1-based, as legacy-outputs.md numbers them) of a result table."""
    return np.asarray(tab.column(k), float)


# ---------------------------------------------------------------- oracle, first steps
@pytest.mark.parametrize("profile,ref", [("oracle-corrected", "expected-corrected"),
                                         ("legacy", "expected-legacy")])
def test_load_case_first_step_both_profiles(profile, ref, tmp_path):
    """The v1 load case (tab on the ramp, loading from zeros) up to its compare-until
    (1e-7 s): every load/unload file as the oracle build at rtol 5e-3."""
    c = ORACLE / "load"
    out = tmp_path / profile
    run(c, profile=profile, tf=3e-7, out=out)
    assert_matches(out, c / ref, 5e-3, until=1e-7, files=LUL_FILES)


# ---------------------------------------------------------------- ramp kinematics e2e
def test_tab_on_ramp_follows_the_actuator_through_the_loop(tmp_path):
    """Load case, constant 8 rad/s, 12.5 mm/rad ramp: the ramp height under the tab moves
    at vact * slope (= vact xact (dz/ds), the tab's arc speed times the linear slope), the
    actuator log shows vact * xact, and the tab, while on the ramp, sits on it and moves
    with it."""
    c = ORACLE / "load"
    deck = read_case(c).deck
    out = tmp_path / "load"
    run(c, profile="corrected", tf=3.0e-6, out=out)
    lt = _lultab(out)
    act = read_results(out, files=["actuator.dat"])["actuator.dat"]
    vact, xact = float(deck.actuator.vact), float(deck.actuator.xact)
    p = deck.ramp.points
    slope = (p[2].z - p[1].z) / (p[2].theta - p[1].theta)          # mm/rad
    slope_lin = slope / (xact * 1e3)                                 # mm per mm of arc
    v_expect = -vact * (xact * 1e3) * slope_lin                      # mm/s, -dact decreases
    np.testing.assert_allclose(_col(act, 3), vact * xact, rtol=1e-12)
    # ramp-profile velocity (col 7) from the second row on (the first has no previous level)
    np.testing.assert_allclose(_col(lt, 7)[1:], v_expect, rtol=1e-9)
    # the ramp height column moves by v dt per step, the actuator angle by vact dt
    dt = float(deck.problem.dt)
    np.testing.assert_allclose(np.diff(_col(lt, 6)), v_expect * dt, rtol=1e-6)
    np.testing.assert_allclose(np.diff(_col(lt, 5)), vact * dt, rtol=1e-6)
    on = _col(lt, 2) == 1
    assert on[-10:].all(), "the tab should be pressed onto the ramp after the first bounce"
    # on the ramp the tab is held at the ramp height (clearance within the 1e-6 mm contact
    # tolerance plus one step of ramp travel) and moves with it
    gap = _col(lt, 3)[on] - _col(lt, 6)[on]
    assert np.all(np.abs(gap) <= abs(v_expect) * dt + 1e-6)
    v_tab = np.diff(_col(lt, 3)[-10:]) / dt
    np.testing.assert_allclose(v_tab.mean(), v_expect, rtol=0.02)


def test_ramp_force_zero_off_the_ramp_nonnegative_on_it(tmp_path):
    """Unload with the ramp moved to 0.33 um below the tab's start position (-1.068 um
    relative to ztab0, the oracle's first lultab row): the tab meets it within a few steps
    (and then bounces on it, as a 2.5 m/s ramp makes it).  Off the ramp the logged force is exactly 0, on it it is >= 0; the first
    on-ramp row comes when the ramp has reached the tab (impact condition, 1e-6 mm)."""
    c = ORACLE / "unload"
    case = read_case(c)
    d = tmp_path / "unload"
    d.mkdir()
    for f in c.iterdir():
        if f.is_file() and f.suffix == ".dat" or f.name == "dynluls.def":
            (d / f.name).write_bytes(f.read_bytes())
    deck = case.deck
    z0 = -1.4e-3
    deck.ramp.points = [RampPoint(-1.0, z0), RampPoint(0.0, z0),
                        RampPoint(0.01, z0 + 3.1), RampPoint(1.0, z0 + 3.1)]
    write_dynluls_def(deck, d / "dynluls.def")
    run(d, profile="corrected", tf=0.7e-6, out=d)
    lt = _lultab(d)
    status, tab, force, ramp = _col(lt, 2), _col(lt, 3), _col(lt, 4), _col(lt, 6)
    assert status[0] == 0 and status.sum() > 5
    assert np.all(force[status == 0] == 0.0)
    assert np.all(force[status == 1] >= 0.0) and force.max() > 1.0   # mN: lifting the tab
    k = int(np.argmax(status == 1))
    # the ramp (lagged one step) had reached the tab when the contact was detected
    assert ramp[k - 1] - tab[k - 1] >= -1e-6 - 1e-9 or ramp[k] - tab[k] >= -1e-6
    ev = ramp_events(lt.t, status)
    assert ev[0][1:] == (0, 1)


def test_release_rows_have_zero_force_and_match_the_oracle(tmp_path):
    """The v1 load case bounces on the ramp in its first steps (on, off, off, on, off,
    on, ...): the release condition fires when the multiplier would turn tensile, so every
    off row logs force 0; the status sequence is the oracle's (corrected build)."""
    c = ORACLE / "load"
    out = tmp_path / "load"
    run(c, profile="oracle-corrected", tf=7e-7, out=out)
    lt = _lultab(out)
    ref = _lultab(c / "expected-corrected")
    n = len(lt.t)
    np.testing.assert_array_equal(_col(lt, 2), _col(ref, 2)[:n])
    assert (np.diff(_col(lt, 2)) < 0).any(), "no release in the window"
    assert np.all(_col(lt, 4)[_col(lt, 2) == 0] == 0.0)


# ---------------------------------------------------------------- event helpers
def test_lift_off_and_landing_time_definitions():
    t = np.arange(10) * 1e-6
    fh = np.array([8, 9, 20, 60, 99, 101, 300, 90, 500, 900]) * 1e-9
    assert lift_off_time(t, fh) == pytest.approx(5e-6)
    assert lift_off_time(t, fh * 0.5) == pytest.approx(6e-6)
    assert lift_off_time(t, np.full(10, 8e-9)) is None
    fh = np.array([4000, 900, 50, 9.9, 8.0, 6.0, 8.3, 8.1, 8.2, 8.25]) * 1e-9
    # within 20 % of 8.25 nm: [6.6, 9.9]; 6.0 at row 5 breaks it, so landing is row 6
    assert landing_time(t, fh, 8.25e-9) == pytest.approx(6e-6)
    assert landing_time(t, np.append(fh[:-1], 20e-9), 8.25e-9) is None
    assert ramp_events(t, [1, 1, 0, 0, 1, 1, 1, 0, 0, 0]) == [(2e-6, 1, 0), (4e-6, 0, 1),
                                                               (7e-6, 1, 0)]


# ---------------------------------------------------------------- bad ramp tables
def _example_with_ramp(tmp_path, rows, nrp=None, dact=None):
    """example1 (v5.1 deck) with its ramp rows replaced; returns (dir, line of nrp)."""
    from pathlib import Path
    src = Path(__file__).resolve().parents[1] / "example1"
    d = tmp_path / "ex"
    d.mkdir()
    for f in ("rail.dat", "mass.txt", "stiffness.txt", "coords.txt"):
        (d / f).write_bytes((src / f).read_bytes())
    lines = (src / "dynamics.def").read_text().splitlines()
    k = next(i for i, s in enumerate(lines) if s.strip() == "nrp")
    n_old = int(lines[k + 1].split()[0])
    new = lines[:k + 1] + [str(len(rows) if nrp is None else nrp), lines[k + 2]]
    new += [f"{a:.6E}  {b:.6E}" for a, b in rows] + lines[k + 3 + n_old:]
    if dact is not None:
        j = next(i for i, s in enumerate(new) if s.startswith("iact"))
        v = new[j + 1].split()
        v[2] = f"{dact:.6E}"
        new[j + 1] = "  ".join(v)
    (d / "dynamics.def").write_text("\n".join(new) + "\n")
    return d, k + 2       # 1-based line of the nrp value


def _cli(capsys, *args):
    """The CLI in-process (as ``cml-dluls ARGS``): (exit code, last stderr line)."""
    from cml_dluls.cli import main
    capsys.readouterr()
    rc = main(list(args))
    err = capsys.readouterr().err.strip().splitlines()
    return rc, err[-1] if err else ""


@pytest.mark.parametrize("rows,what", [
    ([(-1.0, -0.03), (0.01, 0.47), (0.005, 0.5), (1.0, 0.97)], "increasing"),
    ([(-1.0, -0.03), (0.01, 0.47), (0.01, 0.5), (1.0, 0.97)], "increasing"),
    ([(-1.0, -0.03)], "at least 2"),
])
def test_bad_ramp_table_is_an_input_error_with_file_and_line(tmp_path, capsys, rows, what):
    d, nrp_line = _example_with_ramp(tmp_path, rows)
    for cmd in ("validate", "run"):
        rc, err = _cli(capsys, cmd, str(d))
        assert rc == 2, (cmd, err)
        assert err.startswith("error: ") and "dynamics.def:" in err, err
        assert what in err, err
        line = int(err.split("dynamics.def:")[1].split(":")[0])
        assert nrp_line <= line <= nrp_line + 1 + len(rows), err


def test_load_tab_off_the_ramp_at_t0_is_an_input_error(tmp_path, capsys):
    # -dact = 2.8 mrad, but the table ends at 2 mrad: the tab is off the ramp at t = 0
    d, _ = _example_with_ramp(tmp_path, [(-1.0, -0.03), (0.002, 0.07)])
    rc, err = _cli(capsys, "run", str(d))
    assert rc == 2, err
    assert err.startswith("error: ") and "dynamics.def:" in err and "off the ramp" in err, err
