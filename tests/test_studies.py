"""Pieces of the design studies without a cluster: bisection, criteria, study-file lines,
metrics, the results tables."""
from __future__ import annotations

import numpy as np
import pytest

from cml_dluls.errors import InputError
from cml_dluls.io.results import Results, Table
from cml_dluls.io.study_file import parse_study_text
from cml_dluls.io.study_results import ResultsAppender, read_table_rows, write_table
from cml_dluls.studies.bisection import bisect_state
from cml_dluls.studies.criterion import Criterion, CriterionError
from cml_dluls.studies.metrics import METRICS, run_metrics


def _drive(low, high, rtol, threshold):
    outcomes, order = {}, []
    while True:
        st = bisect_state(low, high, rtol, outcomes)
        if st.done:
            return st, order
        for v in st.needed:
            order.append(v)
            outcomes[v] = v >= threshold


def test_bisection_runs_low_and_high_first_then_halves_to_rtol():
    st, order = _drive(50.0, 1000.0, 0.05, 333.0)
    assert order[:2] == [50.0, 1000.0] and order[2] == 525.0
    assert st.safe < 333.0 <= st.unsafe and st.unsafe - st.safe <= 0.05 * st.unsafe
    assert st.tried == order and st.note == ""
    st2, order2 = _drive(50.0, 1000.0, 0.05, 333.0)
    assert order2 == order                       # deterministic


def test_bisection_reports_a_wrong_bracket_without_searching():
    st, order = _drive(50.0, 1000.0, 0.05, 10.0)
    assert order == [50.0, 1000.0] and st.safe is None and st.unsafe == 50.0
    assert "wrong bracket" in st.note
    st, order = _drive(50.0, 1000.0, 0.05, 5000.0)
    assert order == [50.0, 1000.0] and st.safe == 1000.0 and st.unsafe is None


def test_bisection_stops_at_a_failed_run():
    st = bisect_state(0.0, 8.0, 0.01, {0.0: False, 8.0: True, 4.0: None})
    assert st.done and (st.safe, st.unsafe) == (0.0, 8.0) and "failed" in st.note


def test_criteria():
    c = Criterion("min_clearance < 2e-9 or contact", METRICS)
    assert c({"min_clearance": 1e-9, "contact": False})
    assert not c({"min_clearance": 3e-9, "contact": False})
    assert c({"min_clearance": None, "contact": True})
    assert not Criterion("lift_off_time < 1e-3", METRICS)({"lift_off_time": None})
    assert Criterion("abs(roll_min) > 1e-6", METRICS)({"roll_min": -2e-6})
    for bad in ("__import__('os')", "contact.real", "min_clearence < 1", "contact and"):
        with pytest.raises(CriterionError):
            Criterion(bad, METRICS)


def test_study_file_lines_of_keys():
    text = ('# a study\nbase = "."\n\n[parameters]\n"shock.pulse_width" = [\n  1e-4,\n  2e-4,\n]\n'
            'shock.start = [0.0]  # a dotted bare key\n[threshold]\nlow = 1.0\n')
    st = parse_study_text(text, "s.toml")
    assert st.tables["parameters"] == {"shock.pulse_width": [1e-4, 2e-4], "shock.start": [0.0]}
    assert st.line("", "base") == 2
    assert st.line("parameters", "shock.pulse_width") == 5
    assert st.line("parameters", "shock.start") == 9
    assert st.line("threshold", "low") == 11 and st.line("threshold") == 10
    with pytest.raises(InputError) as e:
        parse_study_text('base = "."\nx = = 1\n', "s.toml")
    assert e.value.line == 2


def _table(name, cols, rows):
    return Table(name, tuple(cols), np.array(rows, dtype=float))


def test_metrics_from_the_output_tables():
    res = Results(None, "5.1")
    res.tables["fhhist"] = _table("fhhist", ("t", "fh", "pitch", "roll", "zc", "clearance", "x", "y"),
                                  [[0.0, 5e-8, 1e-4, 1e-6, 0, 4e-8, 0, 0],
                                   [1e-6, 3e-8, 2e-4, -1e-6, 0, 0.0, 0, 0],
                                   [2e-6, 4e-8, 1.5e-4, 0.0, 0, 2e-8, 0, 0]])
    res.tables["contact"] = _table("contact", ("t", "f", "pm", "rm", "ar"),
                                   [[0, 0, 0, 0, 0], [1e-6, 0, 0, 0, 0], [2e-6, 0, 0, 0, 0]])
    res.tables["cestatii"] = _table("cestatii", ("t", "status1", "spacing1", "force1"),
                                    [[0, 1, 0.0, 1.0], [1e-6, 0, 2e-3, 0.0], [2e-6, 1, 0.0, 1.0]])
    m = run_metrics(res)
    assert m["min_clearance"] == 0.0 and m["contact"] is True        # the clearance reached 0
    assert (m["fh_min"], m["fh_max"]) == (3e-8, 5e-8)
    assert (m["pitch_min"], m["pitch_max"]) == (1e-4, 2e-4)
    assert m["dimple_max_separation"] == pytest.approx(2e-6)
    assert m["max_asperity_force"] == 0.0 and m["max_impact_force"] is None
    assert m["lift_off_time"] is None and m["landing_time"] is None
    late = run_metrics(res, metrics_from=2e-6)
    assert late["min_clearance"] == 2e-8 and late["contact"] is False
    assert late["dimple_max_separation"] == 0.0


def test_results_table_round_trip_and_a_torn_last_row(tmp_path):
    cols = ["id", "a", "contact", "status", "message"]
    rows = [{"id": "00e1", "a": 0.1 + 0.2, "contact": True, "status": "ok", "message": None},
            {"id": "7", "a": None, "contact": False, "status": "input-error", "message": "x.def:3: bad, \"q\""}]
    p = tmp_path / "results.csv"
    with ResultsAppender(p, cols) as app:
        for r in rows:
            app.append(r)
    with open(p, "a") as fh:
        fh.write("deadbeef,1.0,tr")               # a row cut by a kill
    back = read_table_rows(p, cols, text_columns=("id", "status", "message"))
    assert back == rows
    with ResultsAppender(p, cols) as app:         # appending drops the torn row first
        app.append(rows[0])
    assert read_table_rows(p, cols, text_columns=("id", "status", "message")) == rows + rows[:1]
    write_table(p, cols, rows[::-1])
    assert read_table_rows(p, cols, text_columns=("id", "status", "message")) == rows[::-1]
    with pytest.raises(InputError):
        read_table_rows(p, cols[:-1])
