"""Fortran list-directed input rules (legacy-inputs.md section 0)."""
import math

import pytest

from cml_dluls.errors import InputError
from cml_dluls.io.listdirected import ListDirectedFile, parse_fortran_float


def _f(text):
    return ListDirectedFile("deck.def", text=text)


@pytest.mark.parametrize("tok,val", [
    ("1.0D-3", 1e-3), ("1.d3", 1e3), (".5", 0.5), ("1.", 1.0), ("-2", -2.0),
    ("0.100000000-100", 1e-101), ("-0.286214003E-02", -0.286214003e-2), ("+3E+2", 300.0),
])
def test_fortran_reals(tok, val):
    assert parse_fortran_float(tok) == pytest.approx(val, rel=1e-15)


def test_nan_and_bad_tokens():
    assert math.isnan(parse_fortran_float("NaN"))
    for bad in ("abc", "1.0.0", "", "1e", "--1"):
        with pytest.raises(ValueError):
            parse_fortran_float(bad)


def test_values_continue_on_next_record_and_rest_is_discarded():
    f = _f("header\n1 2\n3 99 98\n4\n")
    f.skip()
    assert f.read([("a", int), ("b", float), ("c", float)]) == [1, 2.0, 3.0]
    assert f.line_no == 4          # the rest of line 3 was discarded
    assert f.read(["d"]) == [4.0]


def test_commas_repeat_counts_and_slash():
    f = _f("1, 2,3\n2*7 5\n1 /\n")
    assert f.read(["a", "b", "c"]) == [1.0, 2.0, 3.0]
    assert f.read(["a", "b", "c"]) == [7.0, 7.0, 5.0]
    assert f.read(["a", "b"], defaults=[0.0, -1.0]) == [1.0, -1.0]


def test_integer_slot_rejects_real_and_names_line_and_field():
    f = _f("head\n1.0 2\n")
    f.skip()
    with pytest.raises(InputError) as err:
        f.read([("nx", int), ("ny", int)])
    assert err.value.line == 2 and err.value.field == "nx"
    assert "deck.def:2" in str(err.value)


def test_end_of_file_names_the_missing_field():
    f = _f("head\n1\n")
    f.skip()
    with pytest.raises(InputError) as err:
        f.read(["a", "b"])
    assert err.value.field == "b" and err.value.line == 3


def test_empty_read_consumes_one_record():
    f = _f("\n\nx\n")
    assert f.read([]) == []
    f.skip()
    assert f.skip() == "x"
    with pytest.raises(InputError):
        f.skip()
