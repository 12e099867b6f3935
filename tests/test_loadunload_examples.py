"""example1 (load at 8 rad/s) and example2 (unload at 4 rad/s) end to end (issue 5
acceptance 3), ``@pytest.mark.slow`` (about 5-6 minutes each on 2 cores).

The loaded fly height is compared with the steady attitude of the same slider, suspension
and radius from the steady solver (``cml-dluls steady``, a different code path from the
time loop): for example2 its own deck, for example1 its deck turned into a flying one
(start at 58 nm / 60 urad, no ramp), since a load deck starts with the slider hanging
micrometres up.
"""
from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from cml_dluls.simulation.deck_steady import steady_from_deck
from cml_dluls.case import read_case
from cml_dluls.io.deck import write_dynamics_def
from cml_dluls.io.results import read_results
from cml_dluls.simulation import run
from cml_dluls.simulation.loadunload import landing_time, lift_off_time, ramp_events

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
INPUTS = ("rail.dat", "dynamics.def", "mass.txt", "stiffness.txt", "coords.txt")


def _copy(name, tmp_path) -> Path:
    d = tmp_path / name
    d.mkdir()
    for f in INPUTS:
        shutil.copy2(REPO / name / f, d / f)
    return d


def _steady_fh(d: Path) -> float:
    return float(steady_from_deck(d).fh_tec_m)


def _flying_copy(d: Path, tmp_path) -> Path:
    """The load deck as a flying (unload-mode) deck at 58 nm / 60 urad, actuator at rest."""
    f = tmp_path / "flying"
    f.mkdir()
    for n in INPUTS[:1] + INPUTS[2:]:
        shutil.copy2(d / n, f / n)
    deck = read_case(d).deck
    deck.luls.luls_opt = 2
    deck.actuator.vact, deck.actuator.dact = 0.0, 0.0
    deck.initial.hm, deck.initial.hp = 58e-9, 60e-6
    write_dynamics_def(deck, f / "dynamics.def")
    return f


def test_example1_tab_leaves_the_ramp_and_the_slider_flies(tmp_path):
    d = _copy("example1", tmp_path)
    run(d, profile="corrected", out=d)
    res = read_results(d, files=["fhhist.dat", "lultab.dat"])
    lt, fh = res["lultab.dat"], res["fhhist.dat"]
    status = np.asarray(lt.column(2))
    assert status[0] == 1 and status[-1] == 0
    assert ramp_events(lt.t, status)[-1][1:] == (1, 0)
    ref = _steady_fh(_flying_copy(d, tmp_path))
    h = np.asarray(fh.column(2), float)
    assert abs(h[-1] - ref) <= 0.2 * ref, (h[-1], ref)
    assert landing_time(fh.t, h, ref) is not None


def test_example2_tab_reaches_the_ramp_and_the_slider_leaves(tmp_path):
    d = _copy("example2", tmp_path)
    run(d, profile="corrected", out=d)
    res = read_results(d, files=["fhhist.dat", "lultab.dat"])
    lt, fh = res["lultab.dat"], res["fhhist.dat"]
    status = np.asarray(lt.column(2))
    ev = ramp_events(lt.t, status)
    assert status[0] == 0 and ev and ev[0][1:] == (0, 1)
    t_on = ev[0][0]
    t, h = np.asarray(fh.t, float), np.asarray(fh.column(2), float)
    ref = _steady_fh(d)
    # flying at the loaded fly height when the tab reaches the ramp
    h_on = h[np.searchsorted(t, t_on) - 1]
    assert abs(h_on - ref) <= 0.2 * ref, (h_on, ref)
    # then lifted off the disk (FH beyond 100 nm) before tf
    after = t > t_on
    assert lift_off_time(t[after], h[after]) is not None
    assert h[-1] > 2.0 * ref
