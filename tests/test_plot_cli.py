"""``cml-dluls plot`` (spec/cli.md): headless PNG output, row range, exit statuses."""
from __future__ import annotations

import shutil
import struct

import pytest

from cml_dluls.cli import main

from conftest import ORACLE

CASE = ORACLE / "shock-disk" / "expected-legacy"


def png_size(path):
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_plot_writes_png(tmp_path, capsys):
    out = tmp_path / "shock.png"
    rc = main(["plot", str(CASE), "--what", "displaceSHOCK", "--range", "1", "200",
               "--out", str(out), "--dpi", "72"])
    assert rc == 0
    w, h = png_size(out)
    assert w >= 800 and h >= 600
    assert str(out) in capsys.readouterr().out


def test_plot_default_output_is_in_the_run_directory(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy2(CASE / "cestatii.dat", run / "cestatii.dat")
    assert main(["plot", str(run), "--what", "cestat", "--dpi", "72"]) == 0
    assert png_size(run / "cestat.png")[0] >= 800


def test_plot_comment_goes_to_displaceLUL_only(tmp_path):
    out = tmp_path / "a.png"
    assert main(["plot", str(CASE), "--what", "displaceLUL", "--comment", "run 1",
                 "--out", str(out), "--dpi", "72"]) == 0
    assert main(["plot", str(CASE), "--what", "force", "--comment", "x",
                 "--out", str(out)]) == 2


def test_plot_missing_file_exit_2(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    shutil.copy2(CASE / "fhhist.dat", run / "fhhist.dat")
    rc = main(["plot", str(run), "--what", "displaceLUL", "--out", str(tmp_path / "x.png")])
    assert rc == 2
    err = capsys.readouterr().err
    assert err.startswith("error: lultab.dat") and "not found" in err
    assert "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


def test_plot_empty_file_exit_2(tmp_path, capsys):
    run = tmp_path / "run"
    run.mkdir()
    (run / "actuator.dat").write_text("")
    assert main(["plot", str(run), "--what", "actmot"]) == 2
    assert "error: actuator.dat: output file is empty" in capsys.readouterr().err


def test_plot_bad_range_exit_2(capsys, tmp_path):
    rc = main(["plot", str(CASE), "--what", "force", "--range", "300", "5000",
               "--out", str(tmp_path / "x.png")])
    assert rc == 2
    assert "wload.dat" in capsys.readouterr().err


def test_plot_missing_directory_exit_2(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "nope"), "--what", "force"]) == 2
    assert "run directory not found" in capsys.readouterr().err


def test_plot_unknown_figure_is_a_usage_error():
    with pytest.raises(SystemExit) as exc:
        main(["plot", str(CASE), "--what", "nosuch"])
    assert exc.value.code == 2


def test_plot_bad_dpi_exit_2(capsys):
    assert main(["plot", str(CASE), "--what", "force", "--dpi", "0"]) == 2
    assert "--dpi" in capsys.readouterr().err
