"""`cml-dluls compare` (cli.md): rows joined on time, per-column relative deviation."""
from __future__ import annotations

import math
import re
import shutil

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.cli import main
from cml_dluls.compare import column_deviation, compare_dirs, compare_tables, join_on_time
from cml_dluls.io.tables import read_table


def _run(capsys, *argv):
    rc = main(["compare", *map(str, argv)])
    out = capsys.readouterr().out.strip().splitlines()
    return rc, out


def _copy(src, dst):
    shutil.copytree(src, dst)
    for p in dst.iterdir():
        p.chmod(0o644)
    dst.chmod(0o755)
    return dst


@pytest.mark.parametrize("ref", sorted(ORACLE.glob("*/expected-*")),
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_reference_equals_itself(ref):
    cmp = compare_dirs(ref, ref, rtol=0.0, atol=0.0)
    assert cmp.ok and cmp.max_relative.deviation == 0.0
    assert all(f.unmatched_reference == 0 and f.matched == f.reference_rows for f in cmp.files)


def test_self_comparison_reports_zero(capsys):
    ref = ORACLE / "shock-steady" / "expected-corrected"
    rc, out = _run(capsys, ref, ref)
    assert rc == 0
    assert out[-1] == "max relative deviation 0 in fhhist.dat column 2"
    # one line per file and per compared column (t is the join key)
    assert any(l.startswith("fhhist.dat: 3201 rows compared") for l in out)
    assert sum("cestatii.dat column" in l for l in out) == 9


def test_legacy_against_corrected_fails_at_the_first_differing_column(capsys):
    case = ORACLE / "shock-disk"
    res, ref = case / "expected-legacy", case / "expected-corrected"
    rc, out = _run(capsys, res, ref)
    assert rc == 1
    # independent check: fhhist rows carry identical times in both builds here
    a, b = read_table(res / "fhhist.dat"), read_table(ref / "fhhist.dat")
    assert np.array_equal(a[:, 0], b[:, 0])
    dev = np.max(np.abs(a[:, 1] - b[:, 1])) / np.max(np.abs(b[:, 1]))
    assert dev > 1e-6
    line = next(l for l in out if "fhhist.dat column 2 (fh)" in l)
    assert float(re.search(r"relative deviation (\S+)", line).group(1)) == pytest.approx(dev, rel=1e-5)
    assert line.endswith("FAIL")
    assert out[-2].startswith("first difference outside tolerance: fhhist.dat column 2 (fh)")
    assert out[-1].startswith("max relative deviation ")


def test_one_perturbed_value_against_rtol(tmp_path, capsys):
    ref = ORACLE / "load" / "expected-corrected"
    res = _copy(ref, tmp_path / "res")
    path = res / "fhhist.dat"
    lines = path.read_text().splitlines()
    data = read_table(ref / "fhhist.dat")
    k = int(np.argmax(np.abs(data[:, 2])))          # the largest pitch value
    toks = lines[k].split()
    toks[2] = repr(float(toks[2]) * (1 + 1e-3))
    lines[k] = "   ".join(toks)
    path.write_text("\n".join(lines) + "\n")
    rc, out = _run(capsys, res, ref, "--rtol", "1e-4")
    assert rc == 1
    m = re.fullmatch(r"max relative deviation (\S+) in fhhist.dat column 3", out[-1])
    assert m and float(m.group(1)) == pytest.approx(1e-3, rel=1e-6)
    rc, out = _run(capsys, res, ref, "--rtol", "1e-2")
    assert rc == 0
    # --files limits the comparison; --until before the perturbed row passes at 1e-4
    rc, _ = _run(capsys, res, ref, "--rtol", "1e-4", "--files", "wload.dat", "slider")
    assert rc == 0
    rc, _ = _run(capsys, res, ref, "--rtol", "1e-4", "--until", data[k - 1, 0])
    assert rc == 0


def test_join_on_time_across_write_schedules():
    # group A: coarse rows (t = 0 included); group B: no t = 0 row, fine
    # sub-steps of dt/10 inside the crash interval (0.2, 0.3]
    dt = 1e-7
    coarse = np.arange(0, 6) * dt
    fine = np.concatenate([np.arange(1, 3) * dt, 2 * dt + np.arange(1, 11) * dt / 10,
                           np.arange(4, 6) * dt])
    ia, ib = join_on_time(coarse, fine, 0.1 * dt / 10)
    assert np.allclose(coarse[ia], fine[ib], rtol=0, atol=1e-18)
    assert set(np.round(fine[ib] / dt, 6)) == {1, 2, 3, 4, 5}
    # printed times (9 significant digits) still join
    ia, ib = join_on_time(np.array([3.63e-5 + 4e-15]), np.array([3.63e-5]), 1e-9)
    assert ia.size == 1


def test_fine_stepped_reference_against_coarse_result():
    t_ref = np.array([1, 2, 2.1, 2.2, 2.3, 3]) * 1e-7
    ref = np.column_stack([t_ref, np.array([1.0, 2.0, 5.0, 6.0, 7.0, 3.0])])
    res = np.column_stack([np.array([1, 2, 3]) * 1e-7 + 1e-16, np.array([1.0, 2.0, 3.0])])
    fc = compare_tables("slider.dat", res, ref, rtol=1e-9, atol=0.0)
    assert fc.matched == 3 and fc.unmatched_reference == 3
    assert fc.ok
    fc = compare_tables("slider.dat", res[:2], ref, rtol=1e-9, atol=0.0)
    assert not fc.ok and "ends at" in fc.problem       # a truncated result never passes


def test_nan_and_zero_columns():
    nan = math.nan
    assert column_deviation(np.array([1.0, nan]), np.array([1.0, nan])) == ("relative", 0.0)
    assert column_deviation(np.array([1.0, 2.0]), np.array([1.0, nan]))[1] == math.inf
    assert column_deviation(np.array([1.0, nan]), np.array([1.0, 2.0]))[1] == math.inf
    assert column_deviation(np.array([0.0, 1e-13]), np.array([0.0, -0.0])) == ("absolute", 1e-13)
    assert column_deviation(np.array([1.0, 2.5]), np.array([1.0, 2.0])) == ("relative", 0.25)
    # a reference column of pure round-off (|b| <= atol) is judged absolutely
    kind, dev = column_deviation(np.array([3e-15, 1e-16]), np.array([1e-15, 2e-15]), atol=1e-12)
    assert kind == "absolute" and dev == pytest.approx(2e-15, rel=1e-12)
    assert column_deviation(np.array([3e-15]), np.array([1e-15]))[0] == "relative"
    t = np.array([0.0, 1e-7])
    ref = np.column_stack([t, [0.0, 0.0]])
    assert compare_tables("imf.dat", np.column_stack([t, [0.0, 1e-13]]), ref, 1e-6, 1e-12).ok
    assert not compare_tables("imf.dat", np.column_stack([t, [0.0, 1e-11]]), ref, 1e-6, 1e-12).ok


def test_nan_reference_rows_match_only_nan(tmp_path, capsys):
    ref = ORACLE / "unload" / "expected-legacy"
    assert "NaN" in (ref / "fhhist.dat").read_text()
    rc, out = _run(capsys, ref, ref, "--files", "fhhist", "cestatii")
    assert rc == 0
    res = tmp_path / "res"
    res.mkdir()
    text = (ref / "fhhist.dat").read_text().replace("NaN", "0.1E+00", 1)
    (res / "fhhist.dat").write_text(text)
    rc, out = _run(capsys, res, ref, "--files", "fhhist")
    assert rc == 1 and any("relative deviation inf" in l for l in out)
    # the report names the NaN: how many on each side and from which time
    fh = read_table(ref / "fhhist.dat")
    bad = np.flatnonzero(np.isnan(fh[:, 1]))
    line = next(l for l in out if "column 2 (" in l)
    assert f"{bad.size} NaN in the reference from t = {fh[bad[0], 0]:.9g} s" in line
    assert f"{bad.size - 1} NaN in the result" in line


def test_partial_last_line_is_reported(tmp_path, capsys):
    ref = ORACLE / "shock-steady" / "expected-corrected"
    res = tmp_path / "res"
    res.mkdir()
    lines = (ref / "fhhist.dat").read_text().splitlines(keepends=True)
    cut = lines[-1].split()
    (res / "fhhist.dat").write_text("".join(lines[:-1]) + " ".join(cut[:3]) + "\n")
    rc, out = _run(capsys, res, ref, "--files", "fhhist")
    head = next(l for l in out if l.startswith("fhhist.dat:"))
    assert f"the result's last line {len(lines)} is partial, left out" in head
    # the shortened result ends before the reference, so it fails
    assert rc == 1


def test_missing_files_and_directories(tmp_path, capsys):
    ref = ORACLE / "load" / "expected-corrected"
    res = _copy(ref, tmp_path / "res")
    (res / "beam.dat").unlink()
    rc, out = _run(capsys, res, ref)
    assert rc == 1 and any(l.startswith("beam.dat") and "missing" in l for l in out)
    assert main(["compare", str(tmp_path / "nope"), str(ref)]) == 2
    assert main(["compare", str(res), str(ref), "--files", "attitude"]) == 2
    capsys.readouterr()


def test_field_files_compared_elementwise(tmp_path):
    ref = ORACLE / "flying" / "expected-corrected"
    res = _copy(ref, tmp_path / "res")
    cmp = compare_dirs(res, ref, files=["topog", "x.dat"])
    assert cmp.ok and [f.file for f in cmp.files] == ["topog.dat", "x.dat"]
    (res / "x.dat").write_text((ref / "y.dat").read_text())
    assert not compare_dirs(res, ref, files=["x"]).ok
