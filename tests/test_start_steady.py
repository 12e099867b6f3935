"""``run --start steady``: a run that begins in steady flight.

The start is the deck's steady balance (``cml-dluls steady DIR``) on the run's grid, with
every suspension DOF in the static equilibrium that goes with it and zero velocities and
accelerations.  Criterion: over the first 20 us (no shock yet) the run's own fhhist.dat
stays within 0.5 % of the steady solve's fly height and within 1 % of its pitch.

Fast: example3 without its shock (20 steps of 1 us: the whole 20 us), the oracle
shock-steady deck over 2 us (20 steps of 0.1 us); slow: shock-steady over the full 20 us
before its pulse (200 steps on the 98 x 98 grid).
"""
from __future__ import annotations

import inspect
import logging
import shutil

import numpy as np
import pytest

from conftest import ORACLE, REPO

import cml_dluls
from cml_dluls.errors import InputError

SHOCK_STEADY = ORACLE / "shock-steady"
FH_TOL, PITCH_TOL = 0.005, 0.01
START_UP = 20.0e-6


def _start_up(out, st, until):
    """Largest relative FH and pitch departures from the steady solve in fhhist.dat rows
    with t <= until."""
    a = np.loadtxt(out / "fhhist.dat")
    a = a[a[:, 0] <= until * (1.0 + 1e-9)]
    assert len(a) > 1
    fh = np.abs(a[:, 1] / st.fh_tec_m - 1.0).max()
    pitch = np.abs(a[:, 2] / st.pitch_rad - 1.0).max()
    return fh, pitch, a


def _example3_without_shock(tmp_path):
    d = tmp_path / "example3"
    d.mkdir()
    for name in ("dynamics.def", "rail.dat", "mass.txt", "stiffness.txt", "coords.txt"):
        shutil.copy2(REPO / "example3" / name, d / name)
    deck = (d / "dynamics.def").read_text()
    row = "1  1.000000E-04  2.000000E-04  1.250000E+02  1.000000E+00"
    assert deck.count(row) == 1
    (d / "dynamics.def").write_text(deck.replace(row, "0" + row[1:]))
    return d


def test_example3_without_shock_starts_at_rest(tmp_path, caplog):
    d = _example3_without_shock(tmp_path)
    st = cml_dluls.steady(d)
    with caplog.at_level(logging.INFO, logger="cml_dluls"):
        cml_dluls.run(d, tf=START_UP, out=tmp_path / "steady", start="steady")
    assert "start: steady flight" in caplog.text
    fh, pitch, a = _start_up(tmp_path / "steady", st, START_UP)
    print(f"example3 --start steady: FH {fh:.2e}, pitch {pitch:.2e}")
    assert a[-1, 0] == pytest.approx(START_UP)
    assert fh < FH_TOL and pitch < PITCH_TOL
    # the t = 0 row is the steady attitude itself
    assert a[0, 1] == pytest.approx(st.fh_tec_m, rel=1e-5)
    assert a[0, 2] == pytest.approx(st.pitch_rad, rel=1e-5)
    # the deck's own start is far from rest (the start-up transient the option removes)
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="cml_dluls"):
        cml_dluls.run(d, tf=3e-6, out=tmp_path / "deck")
    assert "start: the deck's initial attitude" in caplog.text
    fh_deck, _, _ = _start_up(tmp_path / "deck", st, 3e-6)
    assert fh_deck > 10 * FH_TOL


def test_shock_steady_short_run_starts_at_rest(tmp_path):
    st = cml_dluls.steady(SHOCK_STEADY)
    cml_dluls.run(SHOCK_STEADY, tf=2e-6, out=tmp_path, start="steady")
    fh, pitch, a = _start_up(tmp_path, st, 2e-6)
    print(f"shock-steady --start steady, 2 us: FH {fh:.2e}, pitch {pitch:.2e}")
    assert len(a) >= 20
    assert fh < FH_TOL and pitch < PITCH_TOL
    assert a[0, 1] == pytest.approx(st.fh_tec_m, rel=1e-5)


@pytest.mark.slow
def test_shock_steady_starts_at_rest_until_its_pulse(tmp_path):
    """The pulse of shock-steady starts at 20 us: the 200 steps before it are steady flight."""
    st = cml_dluls.steady(SHOCK_STEADY)
    cml_dluls.run(SHOCK_STEADY, tf=START_UP, out=tmp_path, start="steady")
    fh, pitch, a = _start_up(tmp_path, st, START_UP)
    print(f"shock-steady --start steady, 20 us: FH {fh:.2e}, pitch {pitch:.2e}")
    assert a[-1, 0] == pytest.approx(START_UP)
    assert fh < FH_TOL and pitch < PITCH_TOL


def test_start_is_an_option_of_run_case_the_api_and_the_cli():
    from cml_dluls.cli import build_parser
    from cml_dluls.simulation.controller import run_case
    assert inspect.signature(run_case).parameters["start"].default == "deck"
    assert inspect.signature(cml_dluls.run).parameters["start"].default == "deck"
    parser = build_parser()
    assert parser.parse_args(["run", "d"]).start == "deck"
    assert parser.parse_args(["run", "d", "--start", "steady"]).start == "steady"
    with pytest.raises(SystemExit):
        parser.parse_args(["run", "d", "--start", "rest"])


def test_unknown_start_and_load_decks_are_refused(tmp_path):
    with pytest.raises(InputError, match="unknown start"):
        cml_dluls.run(SHOCK_STEADY, tf=1e-7, out=tmp_path / "a", start="rest")
    with pytest.raises(InputError, match="luls_opt"):
        cml_dluls.run(ORACLE / "load", tf=1e-7, out=tmp_path / "b", start="steady")


def test_steady_start_state_is_the_static_equilibrium_at_rest():
    """Velocities and accelerations zero; the suspension DOFs solve the static system of the
    balance (the air-bearing loads of the balance included) at every free DOF."""
    from cml_dluls.case import read_case
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation.deck_steady import deck_equilibrium, with_start
    from cml_dluls.simulation.setup import build_model
    case = read_case(SHOCK_STEADY)
    prof = NumericsProfile.from_name("corrected")
    model = with_start(case, build_model(case, prof), "steady")
    s = model.init.state
    assert not s.v.any() and not s.a.any()
    eq = deck_equilibrium(case, prof)
    bal = eq.balance
    assert np.array_equal(s.u[:bal.kk.shape[0]], eq.suspension_u())
    assert (model.init.zc, model.init.hx0, model.init.hy) == tuple(float(v) for v in eq.th)
    # K u = f_c + f_ab at the free DOFs (exactly, by condensation) and at the prescribed
    # ones within the balance's error
    loads = eq.loads
    fa = np.zeros_like(bal.fc)
    for dof, v in zip(bal.load_dofs, (loads.fx, loads.fy, loads.fz, loads.m_roll,
                                      loads.m_pitch, loads.m_yaw)):
        fa[dof] += v
    r = bal.kk @ s.u[:bal.kk.shape[0]] - (bal.fc + fa)
    gram = model.susp.static.gram_force
    assert np.abs(r[bal.free]).max() < 1e-9 * gram
    assert np.abs(r[bal.presc]).max() < 1e-4 * gram * 1e3 * model.xl
