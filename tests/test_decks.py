"""Decks: dynluls.def (6.4) and dynamics.def (v5.1) readers, writers, Case, units.

Specs: legacy-inputs.md section 1 (+ 0, 8-11), dynamics-def-v51.md.
"""
from __future__ import annotations

import logging
import math
import shutil
from pathlib import Path

import pytest

from cml_dluls import units
from cml_dluls.case import read_case
from cml_dluls.errors import InputError
from cml_dluls.io.deck import (GAP_FROM_COORDS, describe_fields, fields_lost_in_51, fields_lost_in_64,
                               find_deck, format_dynamics_def, format_dynluls_def, held_view,
                               parse_dynamics_def, parse_dynluls_def, read_deck, read_dynamics_def,
                               read_dynluls_def)

from conftest import LEGACY_CASES, ORACLE

DECKS_64 = sorted(ORACLE.glob("*/dynluls.def")) + sorted(LEGACY_CASES.glob("*/dynluls.def"))
STEADY = ORACLE / "steady-98" / "dynluls.def"
V51 = ORACLE / "steady-98-v51" / "dynamics.def"


def _ids(paths):
    return [f"{p.parent.parent.name}/{p.parent.name}" for p in paths]


def _lines(path):
    return Path(path).read_text().splitlines()


def _text(lines):
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- 6.4 round trip
def test_there_are_decks_to_test():
    assert len(DECKS_64) >= 13


@pytest.mark.parametrize("path", DECKS_64, ids=_ids(DECKS_64))
def test_every_shared_deck_parses_and_round_trips(path):
    deck = read_dynluls_def(path)
    again = parse_dynluls_def(format_dynluls_def(deck))
    assert again == deck
    # and the values are the file's own numbers (spot checks against the text)
    lines = _lines(path)
    assert deck.problem.xl == float(lines[2].split()[0])
    assert deck.grid.nx == int(lines[20].split()[3])


@pytest.mark.parametrize("path", DECKS_64, ids=_ids(DECKS_64))
def test_writer_reproduces_the_shared_decks_text(path):
    """The writer uses the shared decks' headers and %.6E numbers, so the text is identical."""
    assert format_dynluls_def(read_dynluls_def(path)) == Path(path).read_text()


def test_steady98_fields_by_hand():
    d = read_dynluls_def(STEADY)
    assert (d.problem.xl, d.problem.yl, d.problem.f0) == (8.5e-4, 8.235294e-1, 8.0e-4)
    assert (d.problem.ra, d.problem.ra_if, d.problem.ra_of) == (2.7e-2, 1.5e-2, 4.7e-2)
    assert d.actuator.skeID == 5.5 and d.initial.hsID == -1.089230e-05
    assert d.solution.iqpo == 5 and isinstance(d.solution.iqpo, int)
    assert d.grid.xnt == [] and d.grid.dxr == [1.0]
    assert d.track.nfx == 1
    assert d.luls.toutp == [0.1, 0.2, 0.3, 0.4]
    assert d.suspension.i_suspsize == 62 and d.suspension.i_doftab == 7
    assert [(e.dofcu, e.dofcd, e.constat, e.gap) for e in d.suspension.elements] == [
        (8, 9, 1, 0.0), (10, 11, 0, 0.06), (12, 13, 0, 0.06)]
    assert d.suspension.susp_nb_2 == 0.25 and d.suspension.susp_M_damp == 7.533211e1
    assert [(p.theta, p.z) for p in d.ramp.points] == [(0.0, -0.1), (1.0, -0.1)]
    assert d.support.supp_opt == -1
    assert len(d.hub.disk_intf) == 1 and d.hub.disk_intf[0].hub_dof == 1
    assert d.source.dialect == "6.4"
    assert d.line_of("solution.iqpo") == 18 and d.line_of("suspension.i_suspsize") == 81


def test_every_field_is_documented():
    rows = describe_fields()
    assert len(rows) > 150
    missing = [p for p, unit, doc in rows if not doc]
    assert missing == []


# --------------------------------------------------------------------------- 6.4 reading rules
def test_values_continue_on_the_next_record_and_extra_values_are_ignored():
    lines = _lines(STEADY)
    # line 3 split over two records, the second with two extra values: the READ takes
    # both records and drops the extras; the header after it keeps its role
    split = lines[:2] + ["8.5e-4 0.8235294", "0.5 0.0 0.2705882 99 99"] + lines[3:]
    d = parse_dynluls_def(_text(split))
    assert (d.problem.xl, d.problem.yl, d.problem.xg, d.problem.zg) == (8.5e-4, 0.8235294, 0.5, 0.2705882)
    assert d.problem.f0 == 8.0e-4
    assert d.line_of("problem.zg") == 4 and d.line_of("problem.f0") == 6


def test_integer_slot_rejects_a_real():
    lines = _lines(STEADY)
    lines[17] = "5.0  1.000000E-06  1.000000E-04  1"
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == 18 and e.value.file == "dynluls.def" and "iqpo" in str(e.value)


@pytest.mark.parametrize("line_no,new,field", [
    (18, "6  1.0E-06  1.0E-04  1", "iqpo"),
    (18, "5  1.0E-06  1.0E-04  0", "idisc"),
    (21, "1  0  2  98  98  1  1", "ioldgrid"),
    (21, "1  0  0  98  98  50  1", "nsx"),
    (75, "3  0  1.0  2.0  3.0  4.0", "luls_opt"),
    (12, "2  1.345E-02  0.0  0.0  5.5", "iact"),
    (69, "3  1.0E+11  1.0E+10  0.3  0.3", "icmod"),
])
def test_unknown_option_values_name_the_line(line_no, new, field):
    lines = _lines(STEADY)
    lines[line_no - 1] = new
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == line_no, str(e.value)
    assert field in str(e.value)


def test_count_limits_and_counts_past_the_end():
    lines = _lines(STEADY)
    assert lines[84] == "3  14  9  8  15"
    lines[84] = "10  14  9  8  15"
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == 85 and "i_nocele" in str(e.value)
    lines[84] = "3  14  9  8  15"
    k = lines.index("nap") + 1
    lines[k] = "100000"
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == k + 1 and "nap" in str(e.value)


def _rich_deck_lines():
    """steady-98 with one row of every optional list (written by hand below)."""
    lines = _lines(STEADY)
    i = lines.index("nf_wave nf_zone nf_asper")
    assert lines[i + 1] == "0  0  0"
    lines[i + 1] = "1  1  1"
    lines.insert(i + 3, "0  2.0E-09  30.0  1.0E-03  0.0  0.0  0.0  0.02  0.03")      # wave
    lines.insert(i + 5, "0.02  1.0E-09  0.025  2.0E-09  0.03  1.0E-09")             # zone
    lines.insert(i + 7, "1  5.0E-09  0.0  1.0E-04  0.0  2.0E-05  2.0E-05")          # asperity
    lines.insert(i + 8, "1.0E-05  2.0E-05  3.0E-05")                                # tout
    j = lines.index("ns_wave ns_asper")
    lines[j + 1] = "1  1"
    lines.insert(j + 3, "0  1.0E-09  0.0  1.0E-04  0.0  0.0  0.0")
    lines.insert(j + 5, "2  3.0E-09  10.0  4.0E-04  3.0E-04  1.0E-05  1.0E-05")
    k = lines.index("ncz")
    lines[k + 1] = "1"
    lines.insert(k + 3, "3.0E-10  1.0E+12  1.0E-08  0.0  0.05  0.0")
    return lines


def test_every_count_controlled_list_by_hand():
    d = parse_dynluls_def(_text(_rich_deck_lines()))
    w = d.topography.waves[0]
    assert (w.fmag, w.fang, w.fxwlth, w.fras, w.frae) == (2.0e-9, 30.0, 1.0e-3, 0.02, 0.03)
    assert d.topography.zones[0].fht2 == 2.0e-9
    assert d.topography.asperities[0].fatype == 1.0 and d.topography.asperities[0].faxdm == 2.0e-5
    assert d.topography.tout == [1.0e-5, 2.0e-5, 3.0e-5]
    assert d.roughness.waves[0].sxwlth == 1.0e-4
    assert d.roughness.asperities[0].saang == 10.0
    assert d.contact.zones[0].rcte == 0.05
    assert d.suspension.i_suspsize == 62            # nothing after the lists shifted
    assert parse_dynluls_def(format_dynluls_def(d)) == d


def test_tout_line_only_with_waves_or_asperities():
    lines = _lines(STEADY)
    i = lines.index("nf_wave nf_zone nf_asper")
    lines[i + 1] = "0  1  0"                       # a zone alone: no tout line
    lines.insert(i + 4, "0.02  1.0E-09  0.025  2.0E-09  0.03  1.0E-09")
    d = parse_dynluls_def(_text(lines))
    assert len(d.topography.zones) == 1 and d.topography.tout == [0.0, 0.0, 0.0]
    assert d.suspension.i_suspsize == 62


def test_grid_sections_and_zero_trip_lines():
    lines = _lines(STEADY)
    i = lines.index("iadapt isymmetry ioldgrid nx ny nsx nsy")
    lines[i + 1] = "1  0  0  98  98  3  1"
    lines[i + 3] = "2.0E-04  6.0E-04"      # xnt(2..3)
    lines[i + 5] = "20  70"                # nxt(2..3)
    lines[i + 7] = "1.0  1.1  0.9"         # dxr(1..3)
    d = parse_dynluls_def(_text(lines))
    assert d.grid.xnt == [2.0e-4, 6.0e-4] and d.grid.nxt == [20, 70] and d.grid.dxr == [1.0, 1.1, 0.9]
    assert d.grid.ynt == [] and d.grid.dyr == [1.0]
    assert parse_dynluls_def(format_dynluls_def(d)) == d
    lines[i + 5] = "70  20"
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == i + 6


def test_deleted_header_line_is_reported():
    lines = _lines(ORACLE / "flying" / "dynluls.def")
    del lines[9]
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.file == "dynluls.def" and e.value.line == 12 and "iact" in str(e.value)


def test_truncated_file_names_the_end():
    lines = _lines(STEADY)[:60]
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == 61 and "end of file" in str(e.value)


@pytest.mark.parametrize("edit,field", [
    (("1  2  3  4  5  6  7", "1  2  3  5  4  6  7"), "i_dofrotx"),
    (("1  2  3  4  5  6  7", "1  2  3  4  5  6  63"), "i_doftab"),
    (("8  9  1  0.000000E+00", "8  99  1  0.000000E+00"), "i_dofcd"),
])
def test_dof_numbers_are_checked_against_the_suspension_size(edit, field):
    text = STEADY.read_text().replace(*edit)
    with pytest.raises(InputError) as e:
        parse_dynluls_def(text)
    assert field in str(e.value) and e.value.line is not None


def test_start_stop_first_row_must_match_rpm():
    lines = _lines(STEADY)
    k = lines.index("nsp")
    lines[k + 1] = "1"
    lines.insert(k + 3, "0.0  9000.0")
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == k + 4 and "rpm" in str(e.value)


# --------------------------------------------------------------------------- v5.1
def test_v51_example_equals_steady98_for_every_field_v51_holds():
    d51 = read_dynamics_def(V51)
    d64 = read_dynluls_def(STEADY)
    assert held_view(d51) == held_view(d64)
    assert d51.source.dialect == "5.1"
    # by hand, from the text of the two files
    assert d51.suspension.susp_nb_1 == 0.25 and d51.suspension.susp_nb_2 == 0.25   # gamma 0.5 in the file
    assert [e.gap for e in d51.suspension.elements] == [0.0, 0.06, 0.06]
    assert [e.preload for e in d51.suspension.elements] == [0.0, 0.0, 0.0]
    assert d51.contact.zones == [] and d51.contact.eyoung == 1.0e11
    assert (d51.shock.sx, d51.shock.sy, d51.shock.sz) == (0.0, 0.0, 1.0)
    assert d51.air.p00 == 1.01325e5 and d51.suspension.cp00 == 2.5e-3
    assert d51.problem.ra_of == math.inf and d51.support.supp_opt == -1
    assert d51.line_of("solution.iqpo") == 19


def test_convert_steady98_to_v51_gives_the_worked_example_text():
    assert format_dynamics_def(read_dynluls_def(STEADY)) == V51.read_text()


@pytest.mark.parametrize("path", DECKS_64, ids=_ids(DECKS_64))
def test_convert_to_v51_and_back_keeps_every_field_v51_holds(path):
    d = read_dynluls_def(path)
    d51 = parse_dynamics_def(format_dynamics_def(d))
    back = parse_dynluls_def(format_dynluls_def(d51))
    a, b = held_view(back), held_view(d)
    if b["actuator.motion"] == "profile":
        # an acceleration profile is a 6.4 addition: reported as lost, v5.1 turns at constant vact
        assert any("actuator motion" in x for x in fields_lost_in_51(d))
        assert a.pop("actuator.motion") == "constant" and b.pop("actuator.motion") == "profile"
    assert a == b
    for f in ("xl", "yl", "xg", "yg", "zg", "f0", "halt", "rpm", "dt", "tf", "ra"):
        assert getattr(back.problem, f) == getattr(d.problem, f)
    for name in ("actuator", "initial", "solution", "luls", "imf"):
        if name == "imf":
            assert (back.imf.imf_opt, back.imf.ahc, back.imf.bhc) == (d.imf.imf_opt, d.imf.ahc, d.imf.bhc)
        else:
            assert getattr(back, name) == getattr(d, name)
    assert back.suspension.elements == d.suspension.elements
    assert back.ramp.points == d.ramp.points
    assert (back.suspension.susp_nb_1, back.suspension.susp_nb_2) == (d.suspension.susp_nb_1,
                                                                      d.suspension.susp_nb_2)


def test_v51_round_trip_is_exact():
    d = read_dynamics_def(V51)
    assert parse_dynamics_def(format_dynamics_def(d)) == d


def test_v51_optional_lines_default_and_are_logged(caplog):
    lines = _lines(V51)
    i = lines.index("beta  gamma")
    del lines[i:i + 4]                                      # Newmark and damping lines
    j = lines.index("*** Air")
    del lines[j:]
    with caplog.at_level(logging.INFO, logger="cml_dluls.deck"):
        d = parse_dynamics_def(_text(lines))
    assert (d.suspension.susp_nb_1, d.suspension.susp_nb_2) == (0.25, 0.25)
    assert (d.suspension.susp_M_damp, d.suspension.susp_K_damp) == (0.0, 0.0)
    assert (d.air.p00, d.air.al0, d.air.amu0) == (1.01325e5, 6.35e-8, 1.806e-5)
    assert len(d.source.defaults) == 3
    assert "beta" in caplog.text and "Air" in caplog.text


def test_v51_damping_without_newmark_line():
    lines = _lines(V51)
    i = lines.index("beta  gamma")
    del lines[i:i + 2]
    d = parse_dynamics_def(_text(lines))
    assert d.suspension.susp_M_damp == 7.533211e1 and d.suspension.susp_nb_2 == 0.25


def test_v51_contact_row_without_gap_uses_the_coordinates():
    text = V51.read_text().replace("10  11  0  0.000000E+00  6.000000E-02", "10  11  0  1.5")
    d = parse_dynamics_def(text)
    e = d.suspension.elements[1]
    assert e.gap == GAP_FROM_COORDS and e.preload == 1.5 and units.contact_gap_from_coords(e.gap)
    assert parse_dynamics_def(format_dynamics_def(d)) == d
    assert parse_dynluls_def(format_dynluls_def(d)).suspension.elements == d.suspension.elements


def test_v51_header_names_are_checked():
    lines = _lines(V51)
    i = lines.index("f0(kg)  xf0/xl  yf0/xl")
    lines[i] = "rpm  xf0/xl  yf0/xl"
    with pytest.raises(InputError) as e:
        parse_dynamics_def(_text(lines))
    assert e.value.line == i + 1 and "f0" in str(e.value)
    lines[i] = "the gram load and the load point"          # free text is accepted
    assert parse_dynamics_def(_text(lines)).problem.f0 == 8.0e-4
    lines[i] = "F0(KG)  XF0/xl  yf0"                         # case and units ignored
    assert parse_dynamics_def(_text(lines)).problem.f0 == 8.0e-4


def test_v51_missing_title_is_reported():
    lines = _lines(V51)
    i = lines.index("*** Solution control")
    del lines[i]
    with pytest.raises(InputError) as e:
        parse_dynamics_def(_text(lines))
    assert e.value.file == "dynamics.def" and e.value.line is not None


def test_v51_xf0_must_equal_xg():
    text = V51.read_text().replace("8.000000E-04  5.000000E-01  0.000000E+00",
                                   "8.000000E-04  4.000000E-01  0.000000E+00")
    with pytest.raises(InputError) as e:
        parse_dynamics_def(text)
    assert e.value.line == 6 and "xf0" in str(e.value)


def test_v51_asperity_zone_maps_to_one_whole_disk_zone():
    text = V51.read_text().replace("0  0.000000E+00  3.000000E-10  1.000000E+12  1.000000E-08",
                                   "1  2.0E-09  4.0E-10  2.0E+12  1.0E-08")
    d = parse_dynamics_def(text)
    assert d.contact.icmod == 1
    z = d.contact.zones[0]
    assert (z.rsikm, z.ceta, z.rasper, z.gldht, z.rcts, z.rcte) == (4.0e-10, 2.0e12, 1.0e-8, 2.0e-9, 0.0, math.inf)
    assert parse_dynamics_def(format_dynamics_def(d)) == d


def test_lost_fields_are_listed():
    lost = fields_lost_in_51(read_dynluls_def(ORACLE / "load-landing" / "dynluls.def"))
    text = "\n".join(lost)
    assert "ra_if" in text and "frcoe" in text and "actuator motion" in text
    assert "line 9" in text


# --------------------------------------------------------------------------- finding the deck
def test_read_deck_prefers_dynamics_def(tmp_path, caplog):
    shutil.copy(STEADY, tmp_path / "dynluls.def")
    assert find_deck(tmp_path)[1] == "6.4"
    shutil.copy(V51, tmp_path / "dynamics.def")
    with caplog.at_level(logging.WARNING):
        d = read_deck(tmp_path)
    assert d.source.dialect == "5.1" and "both" in caplog.text


def test_read_deck_without_a_deck(tmp_path):
    with pytest.raises(InputError) as e:
        read_deck(tmp_path)
    assert "dynamics.def" in str(e.value) and "dynluls.def" in str(e.value)


# --------------------------------------------------------------------------- units
def test_units_by_hand():
    assert units.HM == 1e-8
    assert units.skew_internal_deg(5.5) == -5.5
    assert units.skew_internal_rad(90.0) == pytest.approx(-math.pi / 2, rel=1e-15)
    assert units.roll_internal(-1.0e-5) == 1.0e-5 and units.roll_static_internal(0.01) == -0.01
    assert units.shock_amplitude_internal(150.0) == -150.0
    from cml_dluls.profiles import CORRECTED
    from cml_dluls.structure.shock import ShockParams, shock_acceleration
    half_sine = ShockParams(1, t_start=0.0, t_shock=1.0, amplitude_g=100.0)
    assert shock_acceleration(half_sine, 1.0 / 6.0, CORRECTED)[0] == pytest.approx(-490.5)
    assert units.height_nd(8.254895e-09) == pytest.approx(0.8254895)
    assert units.m_to_mm(7.132584e-07) == pytest.approx(7.132584e-04)
    assert units.ms_to_s(0.1) == 1.0e-4
    assert units.deg_to_rad(180.0) == pytest.approx(math.pi)
    assert units.hz_to_rad_s(1.0) == pytest.approx(2 * math.pi)
    assert units.rpm_to_rad_s(60.0) == pytest.approx(2 * math.pi)
    assert units.gram_load_n(8.0e-4) == pytest.approx(7.848e-3)
    assert units.gram_load_mn(8.0e-4) == pytest.approx(7.848)
    assert units.half_width_nd(2.0e-5, 1.0e-3) == pytest.approx(1.0e-2)
    assert units.newmark_gamma(0.25) == 0.5
    assert units.deg_to_rad_literal_pi(180.0) == 3.14159265358979


# --------------------------------------------------------------------------- Case
CASE_DIRS = sorted(p.parent for p in DECKS_64) + [V51.parent]


@pytest.mark.parametrize("d", CASE_DIRS, ids=[f"{p.parent.name}/{p.name}" for p in CASE_DIRS])
def test_read_case_on_every_shared_case(d):
    c = read_case(d)
    assert c.suspension.n == c.deck.suspension.i_suspsize
    assert c.dialect == ("5.1" if d.name.endswith("v51") else "6.4")
    assert (c.grid is not None) == (c.deck.grid.ioldgrid == 1)
    if c.grid is not None:
        assert len(c.grid[0]) == c.deck.grid.nx


def _copy_inputs(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.iterdir():
        if f.is_file():
            shutil.copy2(f, dst / f.name)
    return dst


def _edit(path: Path, old: str, new: str):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_case_suspension_size_mismatch_names_the_deck_line(tmp_path):
    d = _copy_inputs(LEGACY_CASES / "flying", tmp_path / "c")
    _edit(d / "dynluls.def", "8  10  -8.170000E+00", "9  10  -8.170000E+00")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.file == "dynluls.def" and e.value.line == 81 and "i_suspsize" in str(e.value)


def test_case_missing_saved_grid_names_ioldgrid(tmp_path):
    d = _copy_inputs(ORACLE / "shock-steady", tmp_path / "c")
    (d / "y.dat").unlink()
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 21 and "y.dat" in str(e.value)


def test_case_rejects_support_system_without_disk(tmp_path):
    d = _copy_inputs(LEGACY_CASES / "flying", tmp_path / "c")
    lines = _lines(d / "dynluls.def")
    i = lines.index("supp_opt data_opt_supp")
    lines[i + 1] = "0  0"
    (d / "dynluls.def").write_text(_text(lines))
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == i + 2 and "supp_opt" in str(e.value)


def test_case_rejects_a_decreasing_ramp_for_unload(tmp_path):
    d = _copy_inputs(ORACLE / "unload", tmp_path / "c")
    _edit(d / "dynluls.def", "4.000000E-05  0.000000E+00\n", "-4.000000E-01  0.000000E+00\n")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert "ramp" in str(e.value) and e.value.line is not None


def test_case_rejects_a_load_that_starts_off_the_ramp(tmp_path):
    d = _copy_inputs(ORACLE / "load", tmp_path / "c")
    _edit(d / "dynluls.def", "1  1.345000E-02  -6.300000E-03", "1  1.345000E-02  -2.000000E+00")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 12 and "off the ramp" in str(e.value)


def test_case_rejects_width_in_metres(tmp_path):
    d = _copy_inputs(ORACLE / "flying", tmp_path / "c")
    _edit(d / "dynluls.def", "8.500000E-04  8.235294E-01", "8.500000E-04  7.000000E-04")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 3 and "width" in str(e.value)


def test_case_rejects_zero_shock_direction(tmp_path):
    d = _copy_inputs(ORACLE / "flying", tmp_path / "c")
    _edit(d / "dynluls.def", "0  0.000000E+00  0.000000E+00  1.000000E+00  0.000000E+00",
          "0  0.000000E+00  0.000000E+00  0.000000E+00  0.000000E+00")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 78 and "direction" in str(e.value)


def test_case_needs_the_type4_profile_file(tmp_path):
    d = _copy_inputs(ORACLE / "flying", tmp_path / "c")
    lines = _lines(d / "dynluls.def")
    i = lines.index("nf_wave nf_zone nf_asper")
    lines[i + 1] = "1  0  0"
    lines.insert(i + 3, "4  3  0.0  1.0E-03  0.0  0.0  0.0  0.02  0.03")
    lines.insert(i + 6, "1.0E-05  2.0E-05  3.0E-05")
    (d / "dynluls.def").write_text(_text(lines))
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == i + 4 and "w3.dat" in str(e.value)


def test_nan_values_are_rejected_inf_is_kept():
    text = STEADY.read_text()
    with pytest.raises(InputError) as e:
        parse_dynluls_def(text.replace("8.235294E-01", "NaN"))
    assert e.value.line == 3 and "yl" in str(e.value)
    d = parse_dynluls_def(text.replace("2.700000E-02  1.500000E-02  4.700000E-02",
                                       "2.700000E-02  1.500000E-02  Inf"))
    assert d.problem.ra_of == math.inf
    assert parse_dynluls_def(format_dynluls_def(d)) == d


def test_case_user_shock_table(tmp_path):
    d = _copy_inputs(ORACLE / "shock-disk", tmp_path / "c")
    _edit(d / "dynluls.def", "1  0.000000E+00  0.000000E+00  1.000000E+00  5.000000E-06",
          "5  0.000000E+00  0.000000E+00  1.000000E+00  5.000000E-06")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 78 and "shock_data.dat" in str(e.value)
    (d / "shock_data.dat").write_text("0.0 0.0\n1.0e-5 981.0\n2.0e-5 0.0\n")
    c = read_case(d)
    assert len(c.shock_table) == 3 and c.files["shock_data.dat"].name == "shock_data.dat"


def test_case_user_shock_without_disk_model_is_rejected(tmp_path):
    d = _copy_inputs(ORACLE / "shock-halfsine", tmp_path / "c")
    _edit(d / "dynluls.def", "1  0.000000E+00  0.000000E+00  1.000000E+00  5.000000E-06",
          "5  0.000000E+00  0.000000E+00  1.000000E+00  5.000000E-06")
    (d / "shock_data.dat").write_text("0.0 0.0\n1.0e-5 981.0\n")
    with pytest.raises(InputError) as e:
        read_case(d)
    assert e.value.line == 78 and "disk model" in str(e.value)


def test_v51_disk_station_dofs_are_checked():
    text = V51.read_text().replace("0  0  0\nzdof  rotx  roty\n", "1  12  2\nzdof  rotx  roty\n1 2 3\n4 5 13\n")
    with pytest.raises(InputError) as e:
        parse_dynamics_def(text)
    assert "roty" in str(e.value) and e.value.line == text.splitlines().index("4 5 13") + 1
    d = parse_dynamics_def(text.replace("4 5 13", "4 5 6"))
    assert [(s.zdof, s.rotx, s.roty) for s in d.disk51.stations] == [(1, 2, 3), (4, 5, 6)]
    assert any("disk51" in x for x in fields_lost_in_64(d))


def test_spindle_hub_housing_base_menus_by_hand():
    lines = _lines(STEADY)
    k = lines.index("K thrust")
    lines[k + 2] = "1.0  2.0  3.0"                          # K_fdb(8, 1..3)
    c = lines.index("C journal bottom")
    lines[c + 1] = "4.0, 5.0, 6.0"                          # C_fdb(1, 1..3), commas
    h = lines.index("no_crcm_node_hub")
    lines[h + 1] = "1"
    lines.insert(h + 3, "90  1 2 3  4 5 6  7 8 9")
    s = lines.index("no_crcm_node_hsng")
    lines[s + 1] = "2"
    lines.insert(s + 3, "0  11 12 13  14 15 16  17 18 19")
    lines.insert(s + 4, "180  21 22 23  24 25 26  27 28 29")
    b = lines.index("no_base_dofs base_ang(deg)")
    lines[b + 1] = "30  45.0"
    n = lines.index("no_base_intf_node")
    lines[n + 1] = "1"
    lines.insert(n + 3, "270  1 2 3  31 32 33")
    d = parse_dynluls_def(_text(lines))
    assert d.spindle.K_fdb[7] == [1.0, 2.0, 3.0] and d.spindle.K_fdb[6] == [0.0, 0.0, 0.0]
    assert d.spindle.C_fdb[0] == [4.0, 5.0, 6.0]
    assert (d.hub.nodes[0].ang, d.hub.nodes[0].tz) == (90, 9)
    assert [n.ang for n in d.housing.nodes] == [0, 180] and d.housing.nodes[1].ujy == 25
    assert (d.base.no_base_dofs, d.base.base_ang) == (30, 45.0)
    assert (d.base.nodes[0].ang, d.base.nodes[0].hz) == (270, 33)
    assert parse_dynluls_def(format_dynluls_def(d)) == d
    lines[h + 3] = "90  1 2 3  4 5 6  7 8 9.0"              # the row is INTEGER
    with pytest.raises(InputError) as e:
        parse_dynluls_def(_text(lines))
    assert e.value.line == h + 4 and "tz" in str(e.value)


def test_rich_deck_converts_with_its_6_4_additions_reported():
    d = parse_dynluls_def(_text(_rich_deck_lines()))
    lost = "\n".join(fields_lost_in_51(d))
    for name in ("topography.waves", "topography.zones", "topography.asperities", "topography.tout",
                 "roughness.waves", "roughness.asperities", "radial band"):
        assert name in lost
    d51 = parse_dynamics_def(format_dynamics_def(d))
    assert held_view(d51) == held_view(d)
    assert d51.topography.waves == [] and d51.roughness.asperities == []
