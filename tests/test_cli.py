"""CLI contract: exit statuses and error lines (docs/cli.md); what the commands say."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

from conftest import FILEPROC_SAMPLES, ORACLE, SLIDERS


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "cml_dluls", *args], capture_output=True,
                          text=True, cwd=cwd)


def test_help_lists_every_command():
    out = _cli("--help").stdout
    for name in ("run", "steady", "geometry", "validate", "compare", "convert", "plot",
                 "fileproc", "hga"):
        assert name in out


def test_unknown_command_is_a_usage_error():
    r = _cli("fly-me")
    assert r.returncode == 2 and "Traceback" not in r.stderr


# ------------------------------------------------------------------ first and everyday use
EXAMPLE1 = Path(__file__).resolve().parents[1] / "example1"


def test_geometry_says_what_it_wrote(tmp_path):
    r = _cli("geometry", str(SLIDERS / "tfc-TFC3"), "--uniform", "--nx", "33", "--ny", "33",
             "--out", str(tmp_path / "g.dat"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"wrote {tmp_path / 'g.dat'} (33 x 33 nodes")


def test_geometry_in_a_deck_folder_does_not_blame_a_run_dat(tmp_path):
    d = tmp_path / "deck"
    shutil.copytree(EXAMPLE1, d)
    r = _cli("geometry", str(d), "--out", str(tmp_path / "g.dat"))
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert r.stderr.startswith("error: deck: has no run.dat") and "--uniform --nx N --ny N" in r.stderr
    assert "dynamics.def is a dynamics deck" in r.stderr
    r = _cli("geometry", str(d), "--uniform", "--out", str(tmp_path / "g.dat"))
    assert r.returncode == 2 and "give --nx N and --ny N" in r.stderr


def test_fileproc_quiet_prints_nothing(tmp_path):
    r = _cli("fileproc", "12", "--dir", str(FILEPROC_SAMPLES / "ansys-printout"), "--out",
             str(tmp_path), "--quiet")
    assert r.returncode == 0, r.stderr
    assert r.stdout == "" and (tmp_path / "mass.txt").is_file()
    r = _cli("fileproc", "12", "--dir", str(FILEPROC_SAMPLES / "ansys-printout"), "--out",
             str(tmp_path))
    assert r.returncode == 0 and "wrote" in r.stdout


def test_plot_on_a_folder_without_outputs_is_one_line(tmp_path):
    shutil.copytree(EXAMPLE1, tmp_path / "deck")
    r = _cli("plot", str(tmp_path / "deck"), "--what", "displaceLUL")
    assert r.returncode == 2
    assert r.stderr.strip() == ("error: deck: no output files of a run here: run `cml-dluls run DIR` "
                                "first, or give the --out folder of the run")


def test_plot_warns_about_nan_rows(tmp_path):
    r = _cli("plot", str(ORACLE / "unload" / "expected-legacy"), "--what", "displaceLUL",
             "--out", str(tmp_path / "a.png"), "--dpi", "30")
    assert r.returncode == 0, r.stderr
    warn = [ln for ln in r.stderr.splitlines() if ln.startswith("warning: fhhist.dat:")]
    assert len(warn) == 1 and "row(s) with NaN/Inf values, the first at row" in warn[0]
    assert " ms)" in warn[0] and "gaps" in warn[0]


def test_steady_json_gives_the_units_of_the_si_stiffness():
    r = _cli("steady", str(SLIDERS / "tfc-TFC3"), "--json", "--uniform", "--nx", "33", "--ny", "33")
    assert r.returncode == 0, r.stderr
    st = json.loads(r.stdout)["stiffness"]
    assert st["si_units"] == [["N/m", "N/rad", "N/rad"], ["N m/m", "N m/rad", "N m/rad"],
                              ["N m/m", "N m/rad", "N m/rad"]]
    assert len(st["si"]) == 3 and all(len(row) == 3 for row in st["si"])


def test_progress_line_fits_the_terminal(monkeypatch):
    import io
    from types import SimpleNamespace

    from cml_dluls.simulation.controller import Progress

    model = SimpleNamespace(tf=6e-4, dt=2e-7, xg=0.5, hm=1e-8)
    st = SimpleNamespace(t=1.234e-4, step=617, attitude=SimpleNamespace(hmin=lambda xg: 5.85))
    p = Progress(model, True, stream=io.StringIO())
    for width in (200, 100, 80, 60, 40):
        line = p.line(st, p.start + 10.0, width)
        assert len(line) == width - 1, width
        assert "FH   58.500 nm" in line and "t =    123.40 us" in line
    assert "[" in p.line(st, p.start + 10.0, 80) and "steps/s" in p.line(st, p.start + 10.0, 200)
    monkeypatch.setenv("COLUMNS", "80")
    p.update(st, force=True)
    written = p.stream.getvalue()
    assert written.startswith("\r") and len(written) == 80
