"""Suspension matrix files (legacy-inputs.md section 3): reader, writer, errors."""
from __future__ import annotations

import re

import numpy as np
import pytest

from cml_dluls.errors import InputError
from cml_dluls.io.suspension_files import (
    FILE_SETS, SuspensionMatrices, detect_file_set, read_suspension, write_suspension)

from conftest import LEGACY_CASES, ORACLE


def _cases():
    out = []
    for root in (ORACLE, LEGACY_CASES):
        for d in sorted(root.iterdir()):
            if d.is_dir() and any((d / f).exists() for s in FILE_SETS.values() for f in s):
                out.append(d)
    return out


def _deck_size(d):
    """The suspension size written in the case's deck (independent of the reader)."""
    if (d / "dynluls.def").exists():
        lines = (d / "dynluls.def").read_text().splitlines()
        i = next(k for k, l in enumerate(lines) if l.lower().startswith("i_suspsize"))
    else:
        lines = (d / "dynamics.def").read_text().splitlines()
        i = next(k for k, l in enumerate(lines) if l.lower().startswith("suspsz"))
    return int(lines[i + 1].split()[0])


CASES = _cases()


def test_every_shared_case_is_found():
    names = {d.name for d in CASES}
    assert {"flying", "steady-98-v51", "load", "shock", "unload"} <= names
    assert len(CASES) >= 14


@pytest.mark.parametrize("case", CASES, ids=lambda d: f"{d.parent.name}/{d.name}")
def test_reads_every_shared_case(case):
    s = read_suspension(case, size=_deck_size(case))
    m_name, k_name, c_name = FILE_SETS[s.names]
    assert s.n == _deck_size(case)
    np.testing.assert_array_equal(s.stiffness, np.loadtxt(case / k_name))
    np.testing.assert_array_equal(s.mass, np.loadtxt(case / m_name))
    c = np.loadtxt(case / c_name)
    np.testing.assert_array_equal(s.coords, c[:, :3])
    np.testing.assert_array_equal(s.dof_type, c[:, 3].astype(int))
    assert s.dof_type.dtype.kind == "i"
    # size inferred from the coordinates file gives the same model
    s2 = read_suspension(case)
    assert s2.n == s.n and s2.names == s.names


def test_names_detected():
    assert detect_file_set(ORACLE / "steady-98-v51") == "v51"
    assert detect_file_set(ORACLE / "flying") == "v64"


@pytest.mark.parametrize("names", ["v51", "v64", "both"])
def test_write_read_round_trip_bit_exact(tmp_path, names):
    src = read_suspension(ORACLE / "flying")
    paths = write_suspension(tmp_path, src, names=names)
    assert len(paths) == (6 if names == "both" else 3)
    for key in (("v51", "v64") if names == "both" else (names,)):
        back = read_suspension(tmp_path, names=key)
        np.testing.assert_array_equal(back.mass, src.mass)
        np.testing.assert_array_equal(back.stiffness, src.stiffness)
        np.testing.assert_array_equal(back.coords, src.coords)
        np.testing.assert_array_equal(back.dof_type, src.dof_type)
        ctext = (tmp_path / FILE_SETS[key][2]).read_text().splitlines()
        # type is an integer literal (a list-directed INTEGER read of "3.0" fails)
        assert all(re.fullmatch(r"-?\d+", line.split()[3]) for line in ctext)
        assert "D" not in (tmp_path / FILE_SETS[key][1]).read_text()


def _write_set(d, k, m, c, names="v64"):
    mn, kn, cn = FILE_SETS[names]
    (d / kn).write_text(k)
    (d / mn).write_text(m)
    (d / cn).write_text(c)


K2 = "2.0 -1.0\n-1.0 2.0\n"
M2 = "1.0 0.1\n0.1 1.0\n"
C2 = "0 0 0 3\n1 0 0 3\n"


def test_list_directed_rows_split_over_lines_and_d_exponents(tmp_path):
    _write_set(tmp_path, "2.0D0,\n -1.0\n-1.0 2.0\n", M2, "0 0 0\n 3\n1. 0 0 3\n")
    s = read_suspension(tmp_path, size=2)
    np.testing.assert_array_equal(s.stiffness, [[2, -1], [-1, 2]])
    np.testing.assert_array_equal(s.dof_type, [3, 3])


def test_error_missing_file(tmp_path):
    (tmp_path / "susp_K.dat").write_text(K2)
    (tmp_path / "susp_M.dat").write_text(M2)
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path)
    assert e.value.file == "susp_cords.dat" and "missing" in str(e.value)
    with pytest.raises(InputError):
        read_suspension(tmp_path / "nothing-here")


def test_error_wrong_matrix_size_too_small_file(tmp_path):
    _write_set(tmp_path, K2, M2, C2)
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path, size=3)
    assert e.value.file == "susp_K.dat" and "wrong matrix size" in str(e.value)


def test_error_wrong_matrix_size_too_large_file(tmp_path):
    _write_set(tmp_path, K2, M2, C2)
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path, size=1)
    assert e.value.file == "susp_K.dat" and e.value.line == 1
    assert "more than 1 values" in str(e.value)


def test_error_extra_rows(tmp_path):
    _write_set(tmp_path, K2, M2 + "0.5 0.5\n", C2)
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path, size=2)
    assert e.value.file == "susp_M.dat" and e.value.line == 3


def test_error_non_numeric(tmp_path):
    _write_set(tmp_path, "2.0 -1.0\n-1.0 abc\n", M2, C2)
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path)
    assert e.value.file == "susp_K.dat" and e.value.line == 2 and e.value.field == "K(2,2)"


def test_error_real_dof_type(tmp_path):
    _write_set(tmp_path, K2, M2, "0 0 0 3\n1 0 0 3.0\n")
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path)
    assert e.value.file == "susp_cords.dat" and e.value.line == 2 and e.value.field == "type(2)"


def test_error_non_symmetric_mass(tmp_path):
    _write_set(tmp_path, K2, "1.0 0.1\n0.2 1.0\n", C2, names="v51")
    with pytest.raises(InputError) as e:
        read_suspension(tmp_path)
    assert e.value.file == "mass.txt" and "not symmetric" in str(e.value)


def test_non_symmetric_stiffness_is_accepted(tmp_path):
    _write_set(tmp_path, "2.0 -1.0\n-1.1 2.0\n", M2, C2)
    assert read_suspension(tmp_path).stiffness[1, 0] == -1.1


def test_failed_write_keeps_previous_files(tmp_path):
    good = SuspensionMatrices(np.eye(2), 2 * np.eye(2), np.zeros((2, 3)), [3, 3])
    write_suspension(tmp_path, good, names="v64")
    before = (tmp_path / "susp_K.dat").read_text()
    bad = SuspensionMatrices(np.eye(2), np.array([[np.nan, 0], [0, 1]]), np.zeros((2, 3)), [3, 3])
    with pytest.raises(ValueError):
        write_suspension(tmp_path, bad, names="v64")
    assert (tmp_path / "susp_K.dat").read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(FILE_SETS["v64"])


def test_both_sets_present_and_different_warns(tmp_path, caplog):
    _write_set(tmp_path, K2, M2, C2, names="v64")
    _write_set(tmp_path, "3.0 -1.0\n-1.0 3.0\n", M2, C2, names="v51")
    with caplog.at_level("WARNING", logger="cml_dluls"):
        s = read_suspension(tmp_path)
    assert s.names == "v64" and s.stiffness[0, 0] == 2.0
    assert "differ" in caplog.text
    assert read_suspension(tmp_path, names="v51").stiffness[0, 0] == 3.0
