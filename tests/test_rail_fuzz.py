"""Fuzzing the rail.dat reader: mutated valid files raise only InputError, naming file and line.

Mutations (rail-dat.md section 3 records): delete, duplicate or truncate lines,
replace a number by text, change a count.  A file that still parses must also
prepare into a geometry (or fail with InputError) and evaluate at a few points.
"""
from __future__ import annotations

import re

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cml_dluls.errors import InputError
from cml_dluls.geometry.rails import prepare_geometry
from cml_dluls.geometry.recess import point_recess
from cml_dluls.io.rail import parse_rail_text

from conftest import SLIDERS

SOURCES = [(SLIDERS / "tfc-TFC3" / "rail.dat").read_text(),
           (SLIDERS / "flying-td-model-1" / "rail.dat").read_text()]
NUM = re.compile(r"[-+]?\d+\.?\d*(?:[eEdD][-+]?\d+)?")


@st.composite
def mutated(draw):
    lines = draw(st.sampled_from(SOURCES)).splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "duplicate", "truncate", "text", "count"]))
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "truncate":
            lines[i] = lines[i][:draw(st.integers(0, max(0, len(lines[i]) - 1)))]
        elif kind == "text":
            toks = list(NUM.finditer(lines[i]))
            if toks:
                m = toks[draw(st.integers(0, len(toks) - 1))]
                word = draw(st.sampled_from(["abc", "NaN", "1.0.0", "--", "1e", "*"]))
                lines[i] = lines[i][:m.start()] + word + lines[i][m.end():]
        else:
            # change an integer count (a line of integers only: counts, rail headers, sizes)
            cand = [k for k, ln in enumerate(lines) if ln.split() and all(re.fullmatch(r"-?\d+", t)
                                                                           for t in ln.split())]
            k = cand[draw(st.integers(0, len(cand) - 1))]
            toks = lines[k].split()
            j = draw(st.integers(0, len(toks) - 1))
            toks[j] = str(int(toks[j]) + draw(st.sampled_from([-3, -1, 1, 2, 50, -1000])))
            lines[k] = " ".join(toks)
        if not lines:
            break
    if draw(st.booleans()):
        lines = lines[:draw(st.integers(0, len(lines)))]
    return "\n".join(lines) + "\n"


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated())
def test_mutated_rail_files_raise_only_input_errors(text):
    try:
        rail = parse_rail_text(text, name="rail.dat")
    except InputError as e:
        assert e.file == "rail.dat"
        assert isinstance(e.line, int) and e.line >= 1
        assert str(e).startswith(f"rail.dat:{e.line}: ")
        return
    try:
        geom = prepare_geometry(rail)
    except InputError as e:
        assert e.file == "rail.dat" and isinstance(e.line, int)
        return
    with np.errstate(all="ignore"):
        r = point_recess(geom, np.array([0.1, 0.5, 0.95]), np.array([0.1, 0.4, 0.8]))
    assert r.shape == (3,)


RUN_SOURCES = [(SLIDERS / "tfc-TFC3" / "run.dat").read_text(errors="replace"),
               (SLIDERS / "flying-td-model-1" / "run.dat").read_text(errors="replace")]


@st.composite
def mutated_run(draw):
    lines = draw(st.sampled_from(RUN_SOURCES)).splitlines()
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "duplicate", "truncate", "text"]))
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "truncate":
            lines[i] = lines[i][:draw(st.integers(0, max(0, len(lines[i]) - 1)))]
        else:
            toks = list(NUM.finditer(lines[i]))
            if toks:
                m = toks[draw(st.integers(0, len(toks) - 1))]
                lines[i] = lines[i][:m.start()] + draw(st.sampled_from(["abc", "-7", "1.5"])) + \
                    lines[i][m.end():]
        if not lines:
            break
    return "\n".join(lines) + "\n"


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_run())
def test_mutated_run_dat_raise_only_input_errors(text):
    from cml_dluls.io.rundat import parse_run_dat_text
    try:
        parse_run_dat_text(text, name="run.dat")
    except InputError as e:
        assert e.file == "run.dat"
        assert isinstance(e.line, int) and e.line >= 1
        assert str(e).startswith(f"run.dat:{e.line}: ")
