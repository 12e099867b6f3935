"""``steady --air-bearing fe`` entry point: TFC3 on a coarse adaptive FE mesh."""
import json
from dataclasses import replace

import numpy as np
import pytest

from cml_dluls.airbearing.fe.steady_fe import flow_model, steady_fe_from_run_dat
from cml_dluls.errors import InputError
from cml_dluls.io.rail import read_rail
from cml_dluls.io.rundat import read_run_dat
from cml_dluls.units import G_LOAD

from conftest import SLIDERS
from test_steady import read_result

TFC3 = SLIDERS / "tfc-TFC3"
#: CML Air's steady answer for TFC3 (its result.dat): FH (nm), pitch (urad), roll (urad)
CMLAIR_FH_NM, CMLAIR_PITCH_URAD, CMLAIR_ROLL_URAD, _, _ = read_result(
    TFC3 / "cmlair" / "result.dat")
#: the coarse FE mesh (7 400 nodes, no refinement pass) is within 10 % of CML Air's fine
#: finite-volume answer; the benchmark shows convergence with refinement
COARSE_RTOL = 0.10
#: roll bound (rad): CML Air's roll is a few urad, within the coarse mesh's error
ROLL_BOUND = 10e-6


def _check(s, load_kg):
    assert s.fh_tec_m == pytest.approx(CMLAIR_FH_NM * 1e-9, rel=COARSE_RTOL)
    assert s.pitch_rad == pytest.approx(CMLAIR_PITCH_URAD * 1e-6, rel=COARSE_RTOL)
    assert abs(CMLAIR_ROLL_URAD * 1e-6) < ROLL_BOUND and abs(s.roll_rad) < ROLL_BOUND
    assert s.error < 1e-5
    # the converged air force carries the run.dat load (1e-4: ten times the bound on the
    # solver's convergence error just above)
    assert s.force_pos_n + s.force_neg_n == pytest.approx(load_kg * G_LOAD, rel=1e-4)
    assert 0 < s.min_clearance_m < s.fh_tec_m
    assert s.stiffness[0, 0] > 0          # CML layout: positive height stiffness (g/nm)
    json.dumps(s.as_json())


def test_tfc3_steady_on_the_coarse_fe_mesh_from_a_nearby_start():
    run = replace(read_run_dat(TFC3 / "run.dat"), hm=7.0e-9, pitch=1.2e-4)
    _check(steady_fe_from_run_dat(read_rail(TFC3 / "rail.dat"), run, max_nodes=5000), run.load)


@pytest.mark.slow
def test_tfc3_steady_from_the_run_dat_start():
    """run.dat starts at 5 nm, where the coarse mesh has no converged film: the start is
    raised by 0.2 h_m until it has (CML Air's fullmult rule)."""
    run = read_run_dat(TFC3 / "run.dat")
    _check(steady_fe_from_run_dat(read_rail(TFC3 / "rail.dat"), run, max_nodes=5000), run.load)


def test_unsupported_slip_model_is_an_input_error():
    with pytest.raises(InputError):
        flow_model(7, 6.8e-8)
    assert flow_model(1, 6.8e-8).t1 == pytest.approx(6 * 6.8)
