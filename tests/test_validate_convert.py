"""`cml-dluls validate` and `cml-dluls convert` through the real CLI (subprocesses)."""
from __future__ import annotations

import subprocess
import sys

from cml_dluls.io.deck import held_view, read_dynamics_def, read_dynluls_def

from conftest import ORACLE


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "cml_dluls", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120)


def test_validate_flying_prints_the_summary(case_copy):
    d = case_copy(ORACLE / "flying")
    r = _cli("validate", str(d))
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "dynluls.def" in out and "6.4" in out            # dialect
    assert "0.85 x 0.7 mm" in out and "8 rails" in out      # slider
    assert "66 x 66" in out                                  # grid
    assert "62 DOFs" in out                                  # suspension size
    assert "iqpo 5" in out and "luls_opt 0" in out           # options
    assert out.rstrip().endswith("valid")
    assert len(out.splitlines()) <= 24                       # one screen


def test_validate_current_directory_is_the_default(case_copy):
    d = case_copy(ORACLE / "steady-98-v51")
    r = _cli("validate", cwd=d)
    assert r.returncode == 0, r.stderr
    assert "dynamics.def" in r.stdout and "v5.1" in r.stdout and "mass.txt" in r.stdout


def test_validate_deck_with_line_10_deleted(case_copy):
    d = case_copy(ORACLE / "flying")
    lines = (d / "dynluls.def").read_text().splitlines(keepends=True)
    del lines[9]
    (d / "dynluls.def").write_text("".join(lines))
    r = _cli("validate", str(d))
    assert r.returncode == 2
    assert r.stderr.startswith("error: dynluls.def:")
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    line = int(r.stderr.split(":")[2])
    assert line >= 10


def test_validate_bad_suspension_names_the_deck_line(case_copy):
    d = case_copy(ORACLE / "flying")
    text = (d / "dynluls.def").read_text()
    (d / "dynluls.def").write_text(text.replace("62  10  2.500000E-03", "61  10  2.500000E-03"))
    r = _cli("validate", str(d))
    assert r.returncode == 2 and r.stderr.startswith("error: dynluls.def:81:")
    assert "i_suspsize" in r.stderr and "Traceback" not in r.stderr


def test_validate_missing_directory():
    r = _cli("validate", "/nonexistent/run/dir")
    assert r.returncode == 2 and r.stderr.startswith("error:") and "Traceback" not in r.stderr


def test_convert_both_ways(tmp_path):
    src = ORACLE / "unload" / "dynluls.def"
    r = _cli("convert", str(src), str(tmp_path / "dynamics.def"))
    assert r.returncode == 0, r.stderr
    assert "cannot hold" in r.stdout and "ra_if" in r.stdout and "line 9" in r.stdout
    r = _cli("convert", str(tmp_path / "dynamics.def"), str(tmp_path / "dynluls.def"))
    assert r.returncode == 0, r.stderr
    a = read_dynluls_def(src)
    b = read_dynluls_def(tmp_path / "dynluls.def")
    c = read_dynamics_def(tmp_path / "dynamics.def")
    assert held_view(a) == held_view(b) == held_view(c)
    assert b.actuator == a.actuator and b.ramp.points == a.ramp.points
    assert b.suspension.elements == a.suspension.elements


def test_convert_v51_example_to_64_and_into_a_directory(tmp_path):
    r = _cli("convert", str(ORACLE / "steady-98-v51"), str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "dynluls.def").is_file()
    assert "every value of the input is held" in r.stdout
    # the 6.4 fields v5.1 has no place for are named with the defaults written
    assert "written with their defaults" in r.stdout
    assert "ra_of = inf" in r.stdout and "i_dofflx = 0" in r.stdout and "disk_opt = 0" in r.stdout
    assert held_view(read_dynluls_def(tmp_path / "dynluls.def")) == held_view(
        read_dynluls_def(ORACLE / "steady-98" / "dynluls.def"))


def test_convert_bad_input_exits_2(tmp_path):
    bad = tmp_path / "dynluls.def"
    bad.write_text("title\nheader\n8.5e-4 abc\n")
    r = _cli("convert", str(bad), str(tmp_path / "dynamics.def"))
    assert r.returncode == 2 and r.stderr.startswith("error: dynluls.def:3:")
    assert not (tmp_path / "dynamics.def").exists()


def test_convert_to_a_new_name_without_def_makes_a_directory(tmp_path):
    r = _cli("convert", str(ORACLE / "steady-98-v51"), "newname", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "newname").is_dir() and (tmp_path / "newname" / "dynluls.def").is_file()
    assert "wrote newname/dynluls.def" in r.stdout
    # a name ending in .def is a file, in the other dialect of the input
    r = _cli("convert", str(ORACLE / "steady-98-v51"), "mine.def", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "mine.def").is_file()
    assert held_view(read_dynluls_def(tmp_path / "mine.def")) == held_view(
        read_dynluls_def(tmp_path / "newname" / "dynluls.def"))
    # 6.4 -> v5.1 names the v5.1-only disk menu it writes with defaults
    r = _cli("convert", "mine.def", "back", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "back" / "dynamics.def").is_file()
    assert "disk51: idmod = 0" in r.stdout
