"""``steady --air-bearing fe`` entry point: TFC3 on a coarse adaptive FE mesh."""
import json
from dataclasses import replace

import numpy as np
import pytest

from cml_dluls.airbearing.fe.steady_fe import flow_model, steady_fe_from_run_dat
from cml_dluls.errors import InputError
from cml_dluls.io.rail import read_rail
from cml_dluls.io.rundat import read_run_dat

from conftest import SLIDERS


def _check(s):
    # CML Air (cmlair/result.dat): 6.8718 nm, 117.28 urad, -2.17 urad.  The coarse FE
    # mesh (7 400 nodes, no refinement pass) is within 10 %; the benchmark shows
    # convergence with refinement.
    assert s.fh_tec_m == pytest.approx(6.8718e-9, rel=0.10)
    assert s.pitch_rad == pytest.approx(117.28e-6, rel=0.10)
    assert abs(s.roll_rad) < 10e-6
    assert s.error < 1e-5
    assert s.force_pos_n + s.force_neg_n == pytest.approx(0.8e-3 * 9.81, rel=1e-4)
    assert 0 < s.min_clearance_m < s.fh_tec_m
    assert s.stiffness[0, 0] > 0          # CML layout: positive height stiffness (g/nm)
    json.dumps(s.as_json())


def test_tfc3_steady_on_the_coarse_fe_mesh_from_a_nearby_start():
    d = SLIDERS / "tfc-TFC3"
    run = replace(read_run_dat(d / "run.dat"), hm=7.0e-9, pitch=1.2e-4)
    _check(steady_fe_from_run_dat(read_rail(d / "rail.dat"), run, max_nodes=5000))


@pytest.mark.slow
def test_tfc3_steady_from_the_run_dat_start():
    """run.dat starts at 5 nm, where the coarse mesh has no converged film: the start is
    raised by 0.2 h_m until it has (CML Air's fullmult rule)."""
    d = SLIDERS / "tfc-TFC3"
    _check(steady_fe_from_run_dat(read_rail(d / "rail.dat"), read_run_dat(d / "run.dat"),
                                  max_nodes=5000))


def test_unsupported_slip_model_is_an_input_error():
    with pytest.raises(InputError):
        flow_model(7, 6.8e-8)
    assert flow_model(1, 6.8e-8).t1 == pytest.approx(6 * 6.8)
