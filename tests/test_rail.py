"""rail.dat, run.dat, x.dat/y.dat and shock_data.dat readers and writers.

Specs: shared/spec/rail-dat.md sections 1, 3, 7; legacy-inputs.md sections 2, 4, 5.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.errors import InputError
from cml_dluls.io.grid_files import read_grid_file, read_grid_files, write_grid_files
from cml_dluls.io.rail import format_rail, parse_rail_text, read_rail, write_rail
from cml_dluls.io.rundat import format_run_dat, read_run_dat, write_run_dat
from cml_dluls.io.shock_data import read_shock_data, write_shock_data

from conftest import ORACLE, SHARED, SLIDERS

RAIL_FILES = sorted(list(SLIDERS.glob("*/rail.dat")) + list(ORACLE.glob("*/rail.dat")))
RUN_FILES = sorted(SLIDERS.rglob("run.dat"))
TFC3 = SLIDERS / "tfc-TFC3"


def _ids(paths):
    return [str(p.relative_to(SHARED)) for p in paths]


# ---------------------------------------------------------------- rail.dat
def test_the_shared_data_has_rail_and_run_files():
    assert len(RAIL_FILES) >= 14
    assert len(RUN_FILES) >= 19


@pytest.mark.parametrize("path", RAIL_FILES, ids=_ids(RAIL_FILES))
def test_every_rail_file_parses_and_round_trips(path, tmp_path):
    rail = read_rail(path)
    assert rail.title.startswith("CML")
    assert len(rail.rails) > 0
    out = tmp_path / "rail.dat"
    write_rail(rail, out)
    again = read_rail(out)
    assert again == rail
    # writing is deterministic: a second round trip gives the same text
    assert format_rail(again) == out.read_text()


def test_tfc3_values_as_in_the_file():
    rail = read_rail(TFC3 / "rail.dat")
    assert (rail.length, rail.width, rail.thickness) == (8.5e-4, 7.0e-4, 2.3e-4)
    assert len(rail.rails) == 8 and len(rail.walls) == 4
    r0 = rail.rails[0]
    assert r0.n_points == 40 and r0.kind == 1 and not r0.is_ramp
    assert (r0.x[0], r0.y[0], r0.wall[0]) == (0.0, 3.5e-5, 3)
    assert r0.recess == [1.0e-7]
    assert [w.n_points for w in rail.walls] == [5, 7, 9, 7]
    assert rail.walls[2].recess[-1] == 1.6e-6
    assert (rail.taper_length, rail.taper_angle, rail.base_recess) == (0.0, 0.0, 1.6e-6)
    assert (rail.crown, rail.camber, rail.twist) == (1.5e-8, 5.0e-9, 0.0)
    assert rail.poi_x == [8.3e-4, 8.2e-4, 8.1e-4, 7.0e-4]
    assert rail.poi_y == [3.5e-4, 3.5e-4, 3.5e-4, 4.0e-5]
    assert rail.format_version == "4.26"


def test_flying_td_has_a_ramp_rail():
    rail = read_rail(SLIDERS / "flying-td-model-1" / "rail.dat")
    assert len(rail.rails) == 23 and len(rail.walls) == 28
    assert rail.rails[0].is_ramp and rail.rails[0].recess == [1.524e-6, 1.524e-6, 2.54e-5]


MINI = """CML Version 7.0  RAIL.DAT  4.26
REPORT BUGS TO INFO@CML.ME.BERKELEY.EDU
1.0E-3 8.0E-4 2.0E-4
 1 1
 4 1
 2.0E-4 1.0E-4 1
 8.0E-4 1.0E-4 1
 8.0E-4 7.0E-4 1
 2.0E-4 7.0E-4 1
 0.0
 2
 0.0 1.0E-5
 0.0 1.0E-6
 0.0 0.0 2.0E-6
 0.0 0.0 0.0
 9.0E-4 9.0E-4 9.0E-4 9.0E-4 5.0E-4
 4.0E-4 4.0E-4 4.0E-4 4.0E-4 4.0E-4
"""


def _err(text) -> InputError:
    with pytest.raises(InputError) as ei:
        parse_rail_text(text)
    e = ei.value
    assert e.file == "rail.dat" and isinstance(e.line, int) and e.line >= 1
    assert str(e).startswith(f"rail.dat:{e.line}:")
    return e


def _lines(text):
    return text.splitlines()


def _join(lines):
    return "\n".join(lines) + "\n"


def test_mini_file_reads_and_keeps_five_pois():
    rail = parse_rail_text(MINI)
    assert len(rail.poi_x) == 5 and rail.poi_y[-1] == 4.0e-4
    assert rail.walls[0].distance == [0.0, 1.0e-5]


def test_title_must_start_with_cml():
    lines = _lines(MINI)
    lines[0] = "RAIL.DAT version 3"
    e = _err(_join(lines))
    assert e.line == 1 and "3.0 and earlier" in e.message


def test_vertex_count_too_large_is_an_error():
    lines = _lines(MINI)
    lines[4] = " 5 1"
    e = _err(_join(lines))
    assert e.line == 10  # the recess line read as a fifth vertex


def test_vertex_count_too_small_is_an_error():
    lines = _lines(MINI)
    lines[4] = " 3 1"
    e = _err(_join(lines))
    assert e.line == 9   # the fourth vertex read as the step recess


def test_rail_count_mismatch_is_an_error():
    lines = _lines(MINI)
    lines[3] = " 2 1"
    e = _err(_join(lines))
    assert e.line == 11


def test_wall_size_mismatch_is_an_error():
    lines = _lines(MINI)
    lines[10] = " 3"
    e = _err(_join(lines))
    assert e.line in (11, 12, 13)


def test_number_replaced_by_text_names_line_and_field():
    lines = _lines(MINI)
    lines[6] = " 8.0E-4 abc 1"
    e = _err(_join(lines))
    assert e.line == 7 and e.field == "y"


def test_real_in_an_integer_slot_is_an_error():
    lines = _lines(MINI)
    lines[5] = " 2.0E-4 1.0E-4 1.0"
    e = _err(_join(lines))
    assert e.line == 6 and e.field == "iwall"


def test_non_finite_values_are_rejected():
    lines = _lines(MINI)
    lines[13] = " 0.0 0.0 NaN"
    e = _err(_join(lines))
    assert e.line == 14 and e.field == "d_base"


def test_too_few_pois_and_mismatched_poi_y():
    lines = _lines(MINI)
    lines[15] = " 9.0E-4 9.0E-4 9.0E-4"
    assert _err(_join(lines)).line == 16
    lines = _lines(MINI)
    lines[16] = " 4.0E-4 4.0E-4 4.0E-4 4.0E-4 4.0E-4 4.0E-4"
    assert _err(_join(lines)).line == 17


def test_truncated_file_names_the_missing_record():
    lines = _lines(MINI)[:14]
    e = _err(_join(lines))
    assert e.line == 15 and "end of file" in e.message


def test_a_ramp_needs_three_recesses_on_one_line():
    text = MINI.replace(" 4 1\n", " 4 0\n", 1)
    e = _err(text)
    assert e.line == 10


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as ei:
        read_rail(tmp_path / "rail.dat")
    assert "not found" in str(ei.value)


def test_values_written_are_exact(tmp_path):
    rail = parse_rail_text(MINI)
    rail.crown = 1.0 / 3.0 * 1e-8
    rail.rails[0].x[0] = math.pi * 1e-4
    write_rail(rail, tmp_path / "r.dat")
    back = read_rail(tmp_path / "r.dat")
    assert back.crown == rail.crown and back.rails[0].x[0] == rail.rails[0].x[0]


# ---------------------------------------------------------------- run.dat
@pytest.mark.parametrize("path", RUN_FILES, ids=_ids(RUN_FILES))
def test_every_run_dat_parses_and_round_trips(path, tmp_path):
    rd = read_run_dat(path)
    assert rd.hm > 0 and rd.nx >= 33 and len(rd.radii) == len(rd.skews) >= 1
    out = tmp_path / "run.dat"
    write_run_dat(rd, out)
    assert read_run_dat(out) == rd


def test_tfc3_run_dat_values():
    rd = read_run_dat(TFC3 / "run.dat")
    assert (rd.istiff, rd.isolv, rd.ioldgrid, rd.iadpt, rd.isave) == (1, 1, 0, 1, 1)
    assert (rd.hm, rd.pitch, rd.roll) == (5.0e-9, 1.0e-4, 0.0)
    assert rd.radii == [0.027] and rd.skews == [5.5] and rd.rpms == [10000.0]
    assert rd.altitudes == [0.0] and rd.radii_sort == 0
    assert (rd.p0, rd.mean_free_path, rd.viscosity) == (1.0135e5, 5.53e-8, 1.806e-5)
    assert (rd.load, rd.load_x, rd.load_y) == (8.0e-4, 6.3e-5, 0.0)
    assert (rd.psa, rd.rsa, rd.use_stiffness) == (0.0, 0.0, 0)
    assert (rd.pitch_torque, rd.roll_torque, rd.emax) == (0.32, 0.0, 1.0e-4)
    assert (rd.pitch_stiffness, rd.roll_stiffness) == (1.745e-5, 1.745e-5)
    assert (rd.nx, rd.ny, rd.nsx, rd.nsy, rd.isymm) == (193, 193, 1, 1, 0)
    assert rd.dxr == [1.0] and rd.xnt == [] and rd.nyt == []
    assert (rd.ischeme, rd.imodel, rd.akmax, rd.accommodation, rd.mg_nest) == (2, 3, 1.0e-7, 1.0, 4)
    assert (rd.icmodel, rd.hamaker_a, rd.elecpot) == (0, 1.0e-19, 0.0)
    assert rd.iwscale == 1 and rd.sbl_params is None
    assert rd.use_standard_air is True and rd.use_imf is False
    assert rd.temperature == 25.0 and rd.humidity == 50.0 and rd.do_humidity is False
    assert rd.comments.startswith('"PTorque value changed')


def test_use_standard_air_off_variant():
    rd = read_run_dat(TFC3 / "cmlair" / "variants" / "run-dat-air-parameters" / "run.dat")
    assert rd.use_standard_air is False


def test_flying_td_sbl_block_and_imf():
    rd = read_run_dat(SLIDERS / "flying-td-model-1" / "run.dat")
    assert rd.sbl_params == {"g_lube_thick(m)": 1.0e-9, "g_air_diam(m)": 0.3e-9,
                             "if_mod_fh": 1.0, "if_eff_area": 1.0, "size": 122.0}
    assert rd.use_imf is True
    stock = read_run_dat(SLIDERS / "flying-td-model-1" / "cmlair" / "run.dat")
    assert stock.sbl_params is None
    stock.sbl_params = rd.sbl_params
    assert stock == rd


def test_run_dat_optional_columns_follow_the_label_words(tmp_path):
    rd = read_run_dat(TFC3 / "run.dat")
    rd.psa = rd.rsa = rd.use_stiffness = None
    rd.pitch_stiffness = rd.roll_stiffness = None
    rd.accommodation = rd.mg_nest = None
    rd.hamaker_a = rd.hamaker_b = None
    rd.elecpot = None
    rd.radii_sort = None
    text = format_run_dat(rd)
    (tmp_path / "run.dat").write_text(text)
    back = read_run_dat(tmp_path / "run.dat")
    assert back == rd and back.psa is None and back.mg_nest is None


def test_run_dat_errors_name_file_and_line(tmp_path):
    lines = (TFC3 / "run.dat").read_text(errors="replace").splitlines()
    bad = list(lines)
    bad[4] = " 0 x 0 0 1"
    (tmp_path / "run.dat").write_text("\n".join(bad) + "\n")
    with pytest.raises(InputError) as ei:
        read_run_dat(tmp_path / "run.dat")
    assert ei.value.line == 5 and ei.value.field == "isolv"
    bad = list(lines)
    bad[12] = "   2.7000E-002  2.8E-002"     # two radii for irad = 1
    (tmp_path / "run.dat").write_text("\n".join(bad) + "\n")
    with pytest.raises(InputError) as ei:
        read_run_dat(tmp_path / "run.dat")
    assert ei.value.line == 13
    (tmp_path / "run.dat").write_text("\n".join(lines[:30]) + "\n")
    with pytest.raises(InputError) as ei:
        read_run_dat(tmp_path / "run.dat")
    assert "end of file" in str(ei.value) and ei.value.line == 31


# ---------------------------------------------------------------- x.dat / y.dat
def test_grid_files_read_and_rewrite_byte_for_byte(tmp_path):
    src = ORACLE / "flying" / "expected-legacy"
    x, y = read_grid_files(src, 66, 66)
    assert x[0] == 0.0 and x[-1] == 1.0 and y[-1] == 0.8235294
    assert np.all(np.diff(x) > 0) and np.all(np.diff(y) > 0)
    write_grid_files(tmp_path, x, y)
    assert (tmp_path / "x.dat").read_bytes() == (src / "x.dat").read_bytes()
    assert (tmp_path / "y.dat").read_bytes() == (src / "y.dat").read_bytes()


def test_grid_file_size_rules(tmp_path):
    (tmp_path / "x.dat").write_text("0.0 0.5\n 1.0\n")
    assert list(read_grid_file(tmp_path / "x.dat", 3)) == [0.0, 0.5, 1.0]
    assert list(read_grid_file(tmp_path / "x.dat", 2)) == [0.0, 0.5]   # extra ignored (legacy)
    with pytest.raises(InputError) as ei:
        read_grid_file(tmp_path / "x.dat", 2, allow_extra=False)
    assert ei.value.line == 2
    with pytest.raises(InputError) as ei:
        read_grid_file(tmp_path / "x.dat", 4)
    assert "only 3" in str(ei.value)
    (tmp_path / "x.dat").write_text("0.0 zz 1.0\n")
    with pytest.raises(InputError) as ei:
        read_grid_file(tmp_path / "x.dat", 3)
    assert ei.value.line == 1 and ei.value.field == "x[2]"


def test_grid_files_exact_style_round_trips(tmp_path):
    x = np.cumsum(np.full(17, 1.0 / 16.0)) - 1.0 / 16.0
    y = x * 0.7
    write_grid_files(tmp_path, x, y, style="exact")
    bx, by = read_grid_files(tmp_path, 17, 17)
    assert np.array_equal(bx, x) and np.array_equal(by, y)


# ---------------------------------------------------------------- shock_data.dat
def test_shock_data_round_trip_and_errors(tmp_path):
    p = tmp_path / "shock_data.dat"
    p.write_text("0.0 0.0\n1.0E-4  -9.81D2  extra\n\n2.0e-4 0.0\n")
    t = read_shock_data(p)
    assert list(t.t) == [0.0, 1e-4, 2e-4] and list(t.a) == [0.0, -981.0, 0.0]
    write_shock_data(t, tmp_path / "s2.dat")
    assert read_shock_data(tmp_path / "s2.dat") == t
    for text, line, fld in (("0.0 0.0\n1e-4\n", 2, "a"), ("0.0 0.0\nx 1\n", 2, "t"),
                            ("1.0 0.0\n0.5 1\n", 2, "t"), ("\n\n", 1, "t")):
        p.write_text(text)
        with pytest.raises(InputError) as ei:
            read_shock_data(p)
        assert (ei.value.line, ei.value.field) == (line, fld)
        assert str(ei.value).startswith(f"shock_data.dat:{line}:")


def test_blank_lines_before_value_records_are_skipped():
    lines = _lines(MINI)
    lines.insert(4, "")           # before the rail header
    lines.insert(11, "   ")       # before the wall sizes
    rail = parse_rail_text(_join(lines))
    assert rail == parse_rail_text(MINI)
    lines = _lines(MINI)
    lines.insert(6, "")           # inside the vertex block: still the next vertex
    assert parse_rail_text(_join(lines)) == parse_rail_text(MINI)
