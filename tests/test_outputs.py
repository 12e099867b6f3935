"""Legacy output writers, gfortran number formatting and the Results reader.

Reference texts: the oracle outputs of the patched gfortran builds
(../shared/oracle/*/expected-legacy/ and expected-corrected/), and the
renderings given in legacy-outputs.md section 0.  The byte-for-byte tests feed
the writers the numbers parsed from the oracle lines and require the same
text back.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from conftest import LEGACY_CASES, ORACLE
from cml_dluls.errors import InputError
from cml_dluls.io.fortran_format import (FortranFormat, format_e, format_e_array, format_i,
                                         fortran_format)
from cml_dluls.io.grid_files import write_grid_files
from cml_dluls.io.outputs import (FIELD_FILES, OutputOptions, OutputSet, TimeHistoryWriter,
                                  cestatii_spec, file_spec, files_for_options, write_disk_mesh,
                                  write_field, write_topog)
from cml_dluls.io.results import read_results, read_time_history
from cml_dluls.io.tables import read_table, read_wrapped_table

REF_DIRS = sorted(p for p in ORACLE.glob("*/expected-*")
                  if p.name in ("expected-legacy", "expected-corrected"))
ACCEPTANCE_FILES = ("fhhist", "slider", "cestatii", "lultab", "wload")


def _lines(path: Path) -> list[str]:
    text = path.read_text()
    assert text.endswith("\n")
    return text[:-1].split("\n")


# ----------------------------------------------------------------------------
# number formatting (spec section 0)
# ----------------------------------------------------------------------------

@pytest.mark.parametrize("value, text", [
    (1e-7, " 0.100000000E-06"),
    (-0.286214003e-2, "-0.286214003E-02"),
    (0.0, " 0.000000000E+00"),
    (-0.0, "-0.000000000E+00"),
    (math.nan, "             NaN"),
    (math.inf, "        Infinity"),
    (-math.inf, "       -Infinity"),
    (1e22, " 0.100000000E+23"),
    (1e-100, " 0.100000000E-99"),       # 0.1E-99: still two digits
    (1e-101, " 0.100000000-100"),       # three-digit exponent drops the E
    (-2.5e200, "-0.250000000+201"),
    (9.9999999995, " 0.100000000E+02"),  # rounding carries into the exponent
    # decimal ties are decided by the exact binary value (correct rounding):
    (0.1234567895, " 0.123456789E+00"),  # binary value 0.12345678949999...
    (0.1234567835, " 0.123456784E+00"),  # binary value 0.12345678350000...
    (5e-324, " 0.494065646-323"),
])
def test_e16_9_renderings(value, text):
    assert format_e(value, 16, 9) == text
    assert format_e_array([value], 16, 9) == [text]


def test_narrow_fields_drop_the_optional_zero_then_star_fill():
    # E15.9 (cestatii time column): positive values fill the field exactly
    assert format_e(1e-7, 15, 9) == "0.100000000E-06"
    # a negative value has no room for the leading zero (gfortran omits it)
    assert format_e(-1e-7, 15, 9) == "-.100000000E-06"
    assert format_e(-1e-7, 14, 9) == "*" * 14
    assert format_e(1e-320, 12, 6, 2) == "*" * 12  # E2 exponent cannot hold -319
    assert format_e(-0.5, 12, 6, 2) == "-.500000E+00"
    assert format_e(12.5, 12, 3) == "   0.125E+02"


def _e_by_decimal(x: float, w: int, d: int) -> str:
    """Independent Ew.d rendering: exact decimal value, rounded half-even to d digits."""
    from decimal import Decimal, ROUND_HALF_EVEN
    neg = math.copysign(1.0, x) < 0
    if x == 0:
        digits, exp = "0" * d, 0
    else:
        dec = abs(Decimal(x))
        exp = dec.adjusted() + 1                       # 0.ddd x 10^exp
        q = dec.scaleb(-exp).quantize(Decimal(1).scaleb(-d), rounding=ROUND_HALF_EVEN)
        if q >= 1:
            q, exp = q / 10, exp + 1
            q = q.quantize(Decimal(1).scaleb(-d), rounding=ROUND_HALF_EVEN)
        digits = str(q)[2:].ljust(d, "0")
    et = ("E%+03d" % exp) if abs(exp) <= 99 else ("%+04d" % exp)
    body = ("-" if neg else "") + "0." + digits + et
    return body.rjust(w)


@settings(max_examples=800, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, width=64))
def test_e16_9_matches_exact_decimal_rounding(x):
    assert format_e(x, 16, 9) == _e_by_decimal(x, 16, 9)
    assert format_e_array([x], 16, 9) == [_e_by_decimal(x, 16, 9)]
    assert fortran_format("(E16.9,3X,E16.9)").write([x, -x]) == (
        _e_by_decimal(x, 16, 9) + "   " + _e_by_decimal(-x, 16, 9))


def test_integer_descriptor():
    assert format_i(1, 1) == "1"
    assert format_i(0, 1) == "0"
    assert format_i(10, 1) == "*"
    assert format_i(-3, 6) == "    -3"


def test_array_formatting_equals_scalar_formatting():
    rng = np.random.default_rng(1)
    vals = np.concatenate([rng.standard_normal(500) * 10.0 ** rng.integers(-120, 120, 500),
                           [0.0, -0.0, np.nan, np.inf, -np.inf, 1e98, 9.99999999999e97,
                            -1e-98, 9.9999999996e-99, 1e99]])
    assert format_e_array(vals, 16, 9) == [format_e(v, 16, 9) for v in vals]
    f = fortran_format("(E16.9,9(3X,E16.9))")
    rows = vals[:500].reshape(50, 10)
    assert f.write_rows(rows) == [
        format_e(r[0], 16, 9) + "".join("   " + format_e(v, 16, 9) for v in r[1:]) for r in rows]


def test_rows_with_a_repeated_tail_keep_every_value_s_own_text(tmp_path):
    # consecutive rows that differ after the time only in the sign of a zero, a NaN or an
    # integer flag, and rows that repeat: every line as the exact decimal rendering gives it
    spec = file_spec("lultab")
    rows = [(1e-7, 1, 0.5, 0.0, 2.0, -3e-5, 1.0, 0.0),
            (2e-7, 1, 0.5, 0.0, 2.0, -3e-5, 1.0, 0.0),
            (3e-7, 1, 0.5, -0.0, 2.0, -3e-5, 1.0, 0.0),
            (4e-7, 0, 0.5, -0.0, 2.0, -3e-5, 1.0, 0.0),
            (5e-7, 0, 0.5, -0.0, 2.0, -3e-5, 1.0, math.nan),
            (6e-7, 0, 0.5, -0.0, 2.0, -3e-5, 1.0, math.nan),
            (7e-7, 0, 0.5, -0.0, 2.0, -3e-5, 1.0, 1e-101)]
    w = TimeHistoryWriter(tmp_path / "lultab.dat", spec)
    for r in rows:
        w.write(*r)
    w.close()

    def text(v):
        if math.isnan(v):
            return "             NaN"
        if v == 1e-101:
            return " 0.100000000-100"
        return _e_by_decimal(v, 16, 9)
    expected = [text(r[0]) + f"   {r[1]}" + "".join("   " + text(v) for v in r[2:]) for r in rows]
    assert (tmp_path / "lultab.dat").read_text().splitlines() == expected


def test_format_processing_stops_without_trailing_blanks_and_wraps():
    f = FortranFormat("(3(E16.9,3X))")
    assert f.write([1.0]) == " 0.100000000E+01"
    # reversion: a new record every 3 values, no trailing blanks anywhere
    text = f.write([1.0, 2.0, 3.0, 4.0])
    assert text == (" 0.100000000E+01    0.200000000E+01    0.300000000E+01\n"
                    " 0.400000000E+01")
    g = FortranFormat("(E12.6E2,3X,E12.6E2)")
    assert g.write([0.5, -1.0]) == "0.500000E+00   -.100000E+01"
    h = FortranFormat("(4(I6,3X))")
    assert h.write([1, 22, 333, 4444]) == "     1       22      333     4444"
    lit = FortranFormat("('t=',E12.6,', itns=',I2)")
    assert lit.write([1e-6, 3]) == "t=0.100000E-05, itns= 3"


# ----------------------------------------------------------------------------
# byte-for-byte reproduction of the oracle files
# ----------------------------------------------------------------------------

def _roundtrip_time_history(path: Path, tmp_path: Path, rowwise: bool = False) -> None:
    tab = read_time_history(path)
    out = tmp_path / path.name
    w = TimeHistoryWriter(out, tab.spec)
    if rowwise:
        for r in tab.data:
            w.write(*r)
    else:
        w.write_rows(tab.data)
    w.close()
    got, want = _lines(out), _lines(path)
    assert len(got) == len(want)
    bad = [k for k, (a, b) in enumerate(zip(got, want)) if a != b]
    assert not bad, f"{path}: line {bad[0] + 1}: {got[bad[0]]!r} != {want[bad[0]]!r}"


def test_the_oracle_reference_folders_are_found():
    # the oracle has 19 (the parametrised tests below would skip, not fail, on an empty list)
    assert len(REF_DIRS) >= 18, f"{ORACLE}: {len(REF_DIRS)} expected-legacy/-corrected folders"


@pytest.mark.parametrize("name", ACCEPTANCE_FILES)
@pytest.mark.parametrize("ref", REF_DIRS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_writers_reproduce_oracle_lines(ref, name, tmp_path):
    """Acceptance: every line of fhhist/slider/cestatii/lultab/wload, NaN rows included."""
    path = ref / f"{name}.dat"
    assert path.is_file()
    _roundtrip_time_history(path, tmp_path)


def test_nan_rows_are_part_of_the_acceptance_set():
    nan_files = [ref / f"{n}.dat" for ref in REF_DIRS for n in ACCEPTANCE_FILES
                 if "NaN" in (ref / f"{n}.dat").read_text()]
    assert len(nan_files) >= 16   # unload, steady-98, shock-steady, unload-liftoff legacy runs


def test_other_time_histories_reproduced_short(tmp_path):
    """Every other time-history file of one legacy and one corrected run (fast set)."""
    for ref in (ORACLE / "shock-disk" / "expected-legacy", ORACLE / "unload" / "expected-legacy",
                ORACLE / "steady-98" / "expected-corrected"):
        checked = 0
        for p in sorted(ref.glob("*.dat")):
            stem = p.stem
            if stem in FIELD_FILES or stem in ACCEPTANCE_FILES:
                continue
            _roundtrip_time_history(p, tmp_path)
            checked += 1
        assert checked >= 5, f"{ref}: only {checked} other time-history files found"


@pytest.mark.slow
def test_every_oracle_output_reproduced(tmp_path):
    """Every output file of every oracle build and of the unpatched legacy cases."""
    refs = sorted(ORACLE.glob("*/expected-*")) + sorted(LEGACY_CASES.glob("*/expected-legacy"))
    assert len(refs) >= 22
    for ref in refs:
        files = sorted(ref.glob("*.dat"))
        assert files, f"{ref}: no output files"
        for p in files:
            if p.stem in FIELD_FILES:
                rows = read_table(p)
                out = tmp_path / p.name
                write_field(out, rows, FIELD_FILES[p.stem])
                assert out.read_bytes() == p.read_bytes(), p
            else:
                _roundtrip_time_history(p, tmp_path)


def test_streaming_row_writes_reproduce_a_file(tmp_path):
    _roundtrip_time_history(ORACLE / "unload" / "expected-legacy" / "cestatii.dat", tmp_path,
                            rowwise=True)
    _roundtrip_time_history(ORACLE / "load" / "expected-corrected" / "lultab.dat", tmp_path,
                            rowwise=True)


def test_field_files_reproduced(tmp_path):
    for case in ("flying", "steady-98"):
        ref = ORACLE / case / "expected-corrected"
        x = read_table(ref / "x.dat")[0]
        y = read_table(ref / "y.dat")[0]
        write_grid_files(tmp_path, x, y)
        assert (tmp_path / "x.dat").read_bytes() == (ref / "x.dat").read_bytes()
        assert (tmp_path / "y.dat").read_bytes() == (ref / "y.dat").read_bytes()
        write_topog(tmp_path / "topog.dat", read_table(ref / "topog.dat"))
        assert (tmp_path / "topog.dat").read_bytes() == (ref / "topog.dat").read_bytes()
        for name in ("presf_ABS", "presf_cont"):
            write_field(tmp_path / f"{name}.dat", read_table(ref / f"{name}.dat"))
            assert (tmp_path / f"{name}.dat").read_bytes() == (ref / f"{name}.dat").read_bytes()
    # a NaN pressure field (unload legacy)
    ref = ORACLE / "unload" / "expected-legacy" / "presf_ABS.dat"
    write_field(tmp_path / "p.dat", read_table(ref))
    assert (tmp_path / "p.dat").read_bytes() == ref.read_bytes()


# ----------------------------------------------------------------------------
# the output set (spec section 3)
# ----------------------------------------------------------------------------

GROUP_A = {"hpoint", "hfloor", "fhhist", "wload", "cpressures", "contact", "impact", "imf",
           "electro"}
GROUP_B = {"slider", "cestatii", "lultab", "beam"}


def test_output_set_opens_the_files_of_the_options(tmp_path):
    d1 = tmp_path / "load"
    with OutputSet(d1, OutputOptions(luls_opt=1, n_contact_elements=3)) as out:
        assert set(out) == GROUP_A | GROUP_B | {"actuator"}
        assert set(out.groups["A"]) == GROUP_A and set(out.groups["B"]) == GROUP_B
        assert out.groups["C"] == ["actuator"]
    names = sorted(p.name for p in d1.iterdir())
    assert "disk_atd.dat" not in names and "press1.dat" not in names
    # opened but never written: the files exist and are empty
    assert all((d1 / n).stat().st_size == 0 for n in names)

    d2 = tmp_path / "shock"
    opts = OutputOptions(luls_opt=0, disk_opt=1, data_opt_disk=1, supp_opt=1, data_opt_supp=1,
                         outp_opt=2, n_disk_dofs=8, n_disk_intf_dofs=40, n_fdb_values=3)
    with OutputSet(d2, opts) as out:
        for s in ("disk_atd", "w_disk", "disk_intf", "w_FDB"):
            assert s in out and out[s].spec.group == "D"
        with pytest.raises(ValueError):
            out.write_pressure_snapshot(1, np.zeros((2, 2)))   # outp_opt = 2 only opens them
    for k in range(1, 5):
        assert (d2 / f"press{k}.dat").read_text() == ""

    d3 = tmp_path / "v51"
    with OutputSet(d3, OutputOptions(dialect="5.1", luls_opt=0)) as out:
        assert "attitude" in out and "shock" in out
        assert len(out["lultab"].spec.columns) == 6
        assert out["cpressures"].spec.units[1:] == ("atm", "atm")
        assert out["imf"].spec.units[1] == "mN"
        assert len(out["attitude"].spec.columns) == 19
    assert "shock" not in {s.stem for s in files_for_options(OutputOptions(dialect="5.1", luls_opt=2))}


def test_rows_are_flushed_as_written(tmp_path):
    out = OutputSet(tmp_path, OutputOptions(luls_opt=2))
    out["fhhist"].write(1e-7, 7e-9, 1.2e-4, -0.0, 5.8e-8, 2.5e-9, 8.397e-4, 3.47e-4)
    out.write_named("lultab", t=1e-7, ramp_status=1, tab_z=-1.06e-3, ramp_force=0.0,
                    dact=0.0, ramp_z=-1.0082, ramp_v=0.0, ramp_a=0.0)
    # read while the files are still open (an interrupted run)
    assert (tmp_path / "fhhist.dat").read_text() == (
        " 0.100000000E-06    0.700000000E-08    0.120000000E-03   -0.000000000E+00"
        "    0.580000000E-07    0.250000000E-08    0.839700000E-03    0.347000000E-03\n")
    assert (tmp_path / "lultab.dat").read_text().startswith(" 0.100000000E-06   1   -0.106000000E-02")
    with pytest.raises(ValueError):
        out["wload"].write(0.0, 1.0)
    with pytest.raises(KeyError):
        out.write_named("fhhist", t=0.0)
    with pytest.raises(KeyError):
        out["disk_atd"]          # luls_opt = 2: not written
    out.close()
    assert out["fhhist"].closed


def test_cestatii_layout_and_limit():
    spec = cestatii_spec(2)
    assert spec.names == ("t", "status1", "spacing1", "force1", "status2", "spacing2", "force2")
    assert spec.format.write([2e-7, 1, 1.2e-15, 8.12, 0, 0.061, 0.0]) == (
        "0.200000000E-06   1    0.120000000E-14    0.812000000E+01"
        "   0    0.610000000E-01    0.000000000E+00")
    with pytest.raises(ValueError):
        cestatii_spec(10)


def test_vector_files_wrap_and_read_back(tmp_path):
    opts = OutputOptions(luls_opt=0, disk_opt=1, supp_opt=1, data_opt_supp=1,
                         n_disk_intf_dofs=40, n_fdb_values=5)
    rows = np.arange(3 * 121, dtype=float).reshape(3, 121) * 0.125   # exact in 9 digits
    with OutputSet(tmp_path, opts) as out:
        for r in rows:
            out["disk_intf"].write(r[0], r[1:])
    lines = _lines(tmp_path / "disk_intf.dat")
    assert [len(l.split()) for l in lines] == [100, 21] * 3     # 100(E16.9,3X) wraps
    assert not any(l.endswith(" ") for l in lines)
    assert np.array_equal(read_wrapped_table(tmp_path / "disk_intf.dat", 100), rows)
    res = read_results(tmp_path)
    assert res["disk_intf"].data.shape == (3, 121)
    assert res["w_FDB"].data.shape[0] == 0                      # opened, never written


def test_disk_mesh_files(tmp_path):
    write_disk_mesh(tmp_path, [0.0345, 0.05], [0.0, 1.5707963], [[1, 2, 3, 4], [2, 3, 4, 5]])
    assert _lines(tmp_path / "disk_node.dat") == ["0.345000E-01   0.000000E+00",
                                                  "0.500000E-01   0.157080E+01"]
    assert _lines(tmp_path / "disk_elem.dat") == ["     1        2        3        4",
                                                  "     2        3        4        5"]


# ----------------------------------------------------------------------------
# Results
# ----------------------------------------------------------------------------

def test_results_by_file_and_column_name():
    ref = ORACLE / "shock-steady" / "expected-corrected"
    res = read_results(ref)
    assert res.dialect == "6.4"
    raw = read_table(ref / "fhhist.dat")
    assert np.array_equal(res["fhhist"]["fh"], raw[:, 1])
    assert np.array_equal(res["fhhist", "clearance"], raw[:, 5])
    assert np.array_equal(res["fhhist"].column(4), raw[:, 3])
    assert np.array_equal(res["fhhist"].t, raw[:, 0])
    ces = read_table(ref / "cestatii.dat")
    assert np.array_equal(res["cestatii"]["force1"], ces[:, 3])
    assert np.array_equal(res["lultab.dat"]["ramp_status"], read_table(ref / "lultab.dat")[:, 1])
    assert res["wload"].unit("fn") == "N"
    # groups A and B keep their own row counts
    assert len(res["fhhist"]) == 3201 and len(res["slider"]) == 3200
    assert res["fhhist"].t[0] == 0.0 and res["slider"].t[0] > 0.0
    assert res.field("x").shape == (1, 98)
    cut = res.until(1e-5)
    assert cut["fhhist"].t.max() <= 1e-5 and len(cut["fhhist"]) == 101
    with pytest.raises(KeyError):
        res["fhhist"]["nope"]
    with pytest.raises(KeyError):
        res["attitude"]


def test_results_v51_dialect(tmp_path):
    with OutputSet(tmp_path, OutputOptions(dialect="5.1", luls_opt=0)) as out:
        out["attitude"].write(*([1e-7] + [0.5] * 18))
        out["lultab"].write(1e-7, 1, 0.1, 0.2, 0.3, 0.4)
        out["shock"].write(1e-7, 200.0, 1e-3, 0.0, 0.0)
    res = read_results(tmp_path)
    assert res.dialect == "5.1"
    assert res["lultab"].columns == ("t", "ramp_status", "tab_z", "ramp_force", "dact", "ramp_z")
    assert res["attitude"]["uz"][0] == 0.5
    assert res["shock"]["acc"][0] == 200.0


def test_reader_errors(tmp_path):
    with pytest.raises(InputError):
        read_results(tmp_path / "missing")
    (tmp_path / "fhhist.dat").write_text(" 0.1E+00 0.2E+00\n 0.1E+00 x\n")
    with pytest.raises(InputError) as e:
        read_table(tmp_path / "fhhist.dat")
    assert e.value.line == 2
    (tmp_path / "lultab.dat").write_text(" 0.1 0.2 0.3\n")
    with pytest.raises(InputError):
        read_time_history(tmp_path / "lultab.dat")
    # an interrupted write leaves a short last line: dropped by the results reader
    (tmp_path / "wload.dat").write_text(" 0.1 1 2 3 4 5 6 7 8 9\n 0.2 1 2\n")
    assert read_time_history(tmp_path / "wload.dat").data.shape == (1, 10)
    # three-digit exponents without the letter
    (tmp_path / "beam.dat").write_text(" 0.1E+00 0.100000000-100 -0.5+101 NaN Infinity\n")
    row = read_table(tmp_path / "beam.dat")[0]
    assert row[1] == 1e-101 and row[2] == -0.5e101 and np.isnan(row[3]) and row[4] == np.inf


@pytest.mark.parametrize("case", sorted(p.name for p in ORACLE.iterdir()
                                        if (p / "expected-corrected").is_dir()))
def test_output_set_matches_the_oracle_file_set(case, tmp_path):
    """The files opened for each oracle deck are the time histories the legacy build wrote."""
    from cml_dluls.io.deck import read_deck
    opts = OutputOptions.from_deck(read_deck(ORACLE / case))
    with OutputSet(tmp_path, opts):
        pass
    want = {p.name for p in (ORACLE / case / "expected-corrected").glob("*.dat")
            if p.stem not in FIELD_FILES}
    assert {p.name for p in tmp_path.iterdir()} == want


def test_write_schedule_groups(tmp_path):
    """Spec section 0: which files get a row at t = 0, per coarse step, per fine sub-step."""
    opts = OutputOptions(luls_opt=0, disk_opt=1, data_opt_disk=1, supp_opt=1, data_opt_supp=1,
                         n_disk_dofs=4, n_disk_intf_dofs=1, n_fdb_values=2)
    with OutputSet(tmp_path, opts) as out:
        assert set(out.due("start")) == GROUP_A | {"actuator", "disk_atd"}
        assert set(out.due("coarse")) == set(out)
        assert set(out.due("substep")) == GROUP_B | {"actuator"}
        assert set(out.due("interval_end")) == GROUP_A | {"disk_atd", "w_disk"}
        with pytest.raises(ValueError):
            out.due("later")
    # the oracle agrees: group B has no t = 0 row and more rows than group A
    # when fine stepping occurred; group C has exactly one row more than B
    ref = ORACLE / "flying" / "expected-legacy"
    n = {s: len(read_table(ref / f"{s}.dat")) for s in ("fhhist", "slider", "actuator")}
    assert read_table(ref / "fhhist.dat")[0, 0] == 0.0 and read_table(ref / "slider.dat")[0, 0] > 0
    assert n["slider"] > n["fhhist"] and n["actuator"] == n["slider"] + 1
