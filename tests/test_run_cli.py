"""`cml-dluls run` failure modes: divergence -> exit 3 naming the step; SIGINT -> exit 130
with every output file parseable to its last line (more faults: tests/test_run_faults.py)."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from conftest import ORACLE, complete_rows
from cml_dluls.cli import main
from cml_dluls.io.tables import read_table


def _copy_inputs(src, dst):
    """The case's input files (its expected outputs live in sub-directories)."""
    dst.mkdir(exist_ok=True)
    for f in src.iterdir():
        if f.is_file():
            shutil.copy2(f, dst / f.name)
    return dst


def test_diverging_suspension_exits_3_naming_the_step(tmp_path, capsys, monkeypatch):
    """Negative stiffness and a tiny mass: the suspension runs away within the first step
    (the reader's definiteness check, which rejects such a K as input, is switched off)."""
    from cml_dluls.io import suspension_files
    monkeypatch.setattr(suspension_files, "check_definiteness", lambda *a, **k: None)
    d = _copy_inputs(ORACLE / "flying", tmp_path / "div")
    k = np.loadtxt(ORACLE / "flying" / "susp_K.dat")
    m = np.loadtxt(ORACLE / "flying" / "susp_M.dat")
    np.savetxt(d / "susp_K.dat", -k)
    np.savetxt(d / "susp_M.dat", m * 1e-6)
    rc = main(["run", str(d), "--tf", "2e-6", "--quiet"])
    err = capsys.readouterr().err
    assert rc == 3
    assert "numerical failure" in err and "step 1" in err and "t = " in err
    # no silent NaN rows: every written row is finite
    for name in ("fhhist.dat", "slider.dat", "wload.dat"):
        p = d / name
        if p.stat().st_size:
            assert np.all(np.isfinite(read_table(p))), name


def test_sigint_flushes_outputs_and_exits_130(tmp_path):
    """A real SIGINT during a run: exit 130, every output file parseable to its last line,
    group A files all ending at the same (last completed) step."""
    d = _copy_inputs(ORACLE / "flying", tmp_path / "int")
    env = dict(os.environ)
    proc = subprocess.Popen([sys.executable, "-m", "cml_dluls", "run", str(d), "--quiet",
                             "--profile", "legacy"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    fh = d / "fhhist.dat"
    deadline = time.time() + 240
    while time.time() < deadline:
        if fh.is_file() and fh.read_text().count("\n") >= 2:
            break
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.stderr.read().decode()
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    assert proc.returncode == 130, err.decode()
    rows = complete_rows(d)
    t_last = rows["fhhist"][-1, 0]
    for stem in ("hpoint", "hfloor", "wload", "cpressures", "contact", "impact", "imf", "electro"):
        assert rows[stem][-1, 0] == t_last, stem
    assert t_last > 0.0


def test_disk_reaction_flag_is_refused_with_the_legacy_profile(tmp_path):
    """--disk-reaction reaches the loop: the legacy disk is one-way coupled, so it is an input error."""
    import shutil
    import subprocess
    import sys

    from conftest import ORACLE
    src = ORACLE / "shock-disk"
    for f in ("dynluls.def", "rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(src / f, tmp_path / f)
    r = subprocess.run([sys.executable, "-m", "cml_dluls", "run", str(tmp_path), "--profile", "legacy",
                        "--disk-reaction", "--tf", "1e-7", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 2
    assert "disk_reaction" in r.stderr and "Traceback" not in r.stderr


def test_fe_air_bearing_runs_in_the_time_loop(tmp_path):
    """--air-bearing fe: the SUPG film drives the loop; early attitude close to the FV oracle."""
    import shutil
    import subprocess
    import sys

    import numpy as np

    from conftest import ORACLE
    from cml_dluls.io.tables import read_table
    src = ORACLE / "flying"
    for f in ("dynluls.def", "rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(src / f, tmp_path / f)
    r = subprocess.run([sys.executable, "-m", "cml_dluls", "run", str(tmp_path), "--air-bearing", "fe",
                        "--tf", "2e-7", "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = read_table(tmp_path / "fhhist.dat")
    ref = read_table(src / "expected-corrected" / "fhhist.dat")
    n = got.shape[0]
    assert n >= 3 and np.allclose(got[:, 0], ref[:n, 0])
    # fly height and pitch of the first rows within 2 % of the FV reference
    assert np.allclose(got[:, 1], ref[:n, 1], rtol=2e-2)
    assert np.allclose(got[:, 2], ref[:n, 2], rtol=2e-2)
