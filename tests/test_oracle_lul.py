"""Load/unload oracle cases through the time loop, ``@pytest.mark.slow``.

Every case: both profiles against the oracle build they reproduce (``oracle-corrected`` ->
expected-corrected, ``legacy`` -> expected-legacy) with rtol 5e-3 up to the case README's
``compare-until`` (for the legacy build: the earlier of that and its own first fine-step
entry, ``compare-until-legacy``, as the v2 READMEs say).  Then, for the corrected profile,
the event times, each found by the same function in the run and in the oracle's
expected-corrected/ outputs, within 2 %: unload-liftoff's first ramp contact and its
lift-off (FH passes 100 nm), load-landing's ramp release and landing (FH first within
20 % of steady-98's corrected steady FH and staying there) and its final FH.  The short
versions are in tests/test_loadunload.py.
"""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ORACLE, compare_until
from cml_dluls.io.results import read_results
from cml_dluls.simulation import run
from cml_dluls.simulation.loadunload import landing_time, lift_off_time, ramp_events
from test_simulation import assert_matches

pytestmark = pytest.mark.slow

LUL_FILES = ("fhhist.dat", "slider.dat", "cestatii.dat", "wload.dat", "lultab.dat",
             "actuator.dat", "beam.dat")
CASES = ["unload", "unload-liftoff", "load", "load-landing"]
#: the oracle build the corrected profile's event times are compared with
EVENT_REFERENCE = "expected-corrected"
#: relative tolerance of an event time (and of load-landing's final FH) against the
#: reference run's: the oracle-corrected profile follows expected-corrected to 5e-3 up to
#: compare-until only; after the first contact the runs may drift apart by a few steps
EVENT_RTOL = 0.02


def _reference(case: str, *files: str):
    return read_results(ORACLE / case / EVENT_REFERENCE, files=files)


def steady_98_fh() -> float:
    """steady-98's corrected steady FH (m): the last fhhist.dat row of its reference run
    (oracle SUMMARY.md: the steady state is the last row), the landing reference of
    load-landing."""
    fh = _reference("steady-98", "fhhist.dat")["fhhist.dat"]
    return float(np.asarray(fh.column(2))[-1])


def _ramp_events(lultab, change=None):
    ev = ramp_events(lultab.t, lultab.column(2))
    if change is not None:
        ev = [e for e in ev if e[1:] == change]
    return ev


def _until(case, profile):
    t = compare_until(case)
    if profile == "legacy":
        t = min(t, compare_until(case, "compare-until-legacy"))
    return t


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("profile,ref", [("oracle-corrected", "expected-corrected"),
                                         ("legacy", "expected-legacy")])
def test_lul_case_until_first_event(case, profile, ref, tmp_path):
    c = ORACLE / case
    t = _until(c, profile)
    out = tmp_path / f"{case}-{profile}"
    run(c, profile=profile, tf=t + 2e-7, out=out)
    assert_matches(out, c / ref, 5e-3, until=t, files=LUL_FILES)


def test_unload_liftoff_time_corrected(tmp_path):
    """unload-liftoff: the first ramp contact and the lift-off (FH > 100 nm) of the
    corrected run at the times of the reference run's."""
    c = ORACLE / "unload-liftoff"
    ref = _reference("unload-liftoff", "fhhist.dat", "lultab.dat")
    ref_lift = lift_off_time(ref["fhhist.dat"].t, ref["fhhist.dat"].column(2))
    ref_ev = _ramp_events(ref["lultab.dat"])
    assert ref_lift is not None and ref_ev, "reference run has no lift-off or no ramp event"
    out = tmp_path / "ul"
    run(c, profile="oracle-corrected", tf=1.025 * ref_lift, out=out)
    res = read_results(out, files=["fhhist.dat", "lultab.dat"])
    fh = res["fhhist.dat"]
    t_lift = lift_off_time(fh.t, fh.column(2))
    assert t_lift is not None
    assert t_lift == pytest.approx(ref_lift, rel=EVENT_RTOL)
    ev = _ramp_events(res["lultab.dat"])
    assert ev and ev[0][1:] == ref_ev[0][1:]
    assert ev[0][0] == pytest.approx(ref_ev[0][0], rel=EVENT_RTOL)


def test_load_landing_time_corrected(tmp_path):
    """load-landing: the tab's last ramp release, the landing (FH within 20 % of
    steady-98's steady FH and staying there) and the final FH of the corrected run as in
    the reference run."""
    c = ORACLE / "load-landing"
    steady_fh = steady_98_fh()
    ref = _reference("load-landing", "fhhist.dat", "lultab.dat")
    ref_fh = ref["fhhist.dat"]
    ref_land = landing_time(ref_fh.t, ref_fh.column(2), steady_fh)
    ref_off = _ramp_events(ref["lultab.dat"], (1, 0))
    assert ref_land is not None and ref_off, "reference run has no landing or no ramp release"
    out = tmp_path / "ll"
    run(c, profile="oracle-corrected", out=out)
    res = read_results(out, files=["fhhist.dat", "lultab.dat"])
    fh = res["fhhist.dat"]
    t_land = landing_time(fh.t, fh.column(2), steady_fh)
    assert t_land is not None
    assert t_land == pytest.approx(ref_land, rel=EVENT_RTOL)
    off = _ramp_events(res["lultab.dat"], (1, 0))
    assert off and off[-1][0] == pytest.approx(ref_off[-1][0], rel=EVENT_RTOL)
    assert float(np.asarray(fh.column(2))[-1]) == pytest.approx(
        float(np.asarray(ref_fh.column(2))[-1]), rel=EVENT_RTOL)
