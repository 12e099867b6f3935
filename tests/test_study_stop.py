"""A threshold study decided by contact ends each run at its first contact: the run's rows
up to that step are those of the full run, and the study file chooses the stop."""
from __future__ import annotations

import pytest

from cml_dluls.errors import InputError
from cml_dluls.simulation.controller import run_case
from cml_dluls.studies.criterion import Criterion
from cml_dluls.studies.definition import read_study
from cml_dluls.studies.metrics import METRICS, first_contact, run_metrics

from conftest import REPO as ROOT


@pytest.fixture
def flying(shared, case_copy):
    return case_copy(shared / "oracle" / "flying")


def test_a_run_stops_at_its_first_contact_with_the_full_runs_rows(flying):
    full = run_case(flying, "corrected", tf=3e-6, out=flying / "full")
    stop = run_case(flying, "corrected", tf=3e-6, out=flying / "stop", stop_when=first_contact())
    assert full.stats["stopped"] is None
    assert stop.stats["stopped"] == "contact"
    assert stop.stats["steps"] < full.stats["steps"]
    # the decision is the full run's own: it touches the disk too
    assert run_metrics(full)["contact"] and run_metrics(stop)["contact"]
    for name in ("fhhist.dat", "slider.dat", "cestatii.dat"):
        a = (flying / "full" / name).read_text().splitlines()
        b = (flying / "stop" / name).read_text().splitlines()
        assert b and a[:len(b)] == b, name
    # the stopping row is a contact row: clearance <= 0 there, none before it
    rows = [ln.split() for ln in (flying / "stop" / "fhhist.dat").read_text().splitlines()]
    clr = [float(r[5]) for r in rows]
    assert clr[-1] <= 0.0 and all(c > 0.0 for c in clr[:-1])


def test_no_stop_before_the_metrics_window(flying):
    r = run_case(flying, "corrected", tf=1e-6, out=flying / "o", stop_when=first_contact(1.0))
    assert r.stats["stopped"] is None


def test_criteria_a_contact_decides():
    names = METRICS
    assert Criterion("contact", names).decided_by_contact()
    assert Criterion("contact or min_clearance < 2e-9", names).decided_by_contact()
    assert not Criterion("contact and fh_max > 1e-8", names).decided_by_contact()
    assert not Criterion("min_clearance < 2e-9", names).decided_by_contact()
    assert not Criterion("not contact", names).decided_by_contact()


def _study(tmp_path, criterion, extra=""):
    f = tmp_path / "s.toml"
    base = (ROOT / "example3").as_posix()
    f.write_text(f'base = "{base}"\n{extra}[parameters]\n"shock.pulse_width" = [2e-4]\n'
                 f'[threshold]\nparameter = "shock.amplitude"\nlow = 50.0\nhigh = 400.0\n'
                 f'criterion = "{criterion}"\n')
    return f


def test_study_file_chooses_the_stop(tmp_path):
    assert read_study(_study(tmp_path, "contact")).stop_at_contact
    assert read_study(_study(tmp_path, "contact")).run_options()["stop_at_contact"] is True
    assert not read_study(_study(tmp_path, "contact", "stop_at_contact = false\n")).stop_at_contact
    s = read_study(_study(tmp_path, "min_clearance < 2e-9"))
    assert not s.stop_at_contact and "stop_at_contact" not in s.run_options()
    with pytest.raises(InputError) as e:
        read_study(_study(tmp_path, "min_clearance < 2e-9", "stop_at_contact = true\n"))
    assert e.value.line == 2 and "stop_at_contact" in str(e.value)
    with pytest.raises(InputError) as e:
        read_study(_study(tmp_path, "contact", "stop_at_contact = 1\n"))
    assert e.value.line == 2
