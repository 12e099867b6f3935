"""`cml-dluls run` under faults: signals in set-up and in the time loop, output paths that
cannot be written, a full disk, divergence, absurd time steps, the --tf step count.

Every case runs a few steps of a copy of the oracle's flying case (../shared/oracle/flying).
"""
from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import ORACLE, complete_rows
from cml_dluls.cli import main
from cml_dluls.errors import NumericalError
from cml_dluls.io.deck import read_deck, set_path
from cml_dluls.io.deck.registry import DIALECTS
from cml_dluls.io.outputs import OutputOptions, OutputSet
from cml_dluls.io.tables import read_table
from cml_dluls.simulation.controller import steps_to
from cml_dluls.simulation.stepper import DIVERGED_CLEARANCE_M, Stepper

INPUTS = ("dynluls.def", "rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat")
#: outputs of an earlier run that a run stopped before its first step must leave alone
EARLIER = {"fhhist.dat": " 0.1E-06 earlier\n", "hfloor.dat": " 0.1E-06 earlier\n",
           "hpoint.dat": " 0.1E-06 earlier\n", "presf_ABS.dat": " earlier\n", "topog.dat": " earlier\n"}


def _flying(d: Path, **deck_values) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    for f in INPUTS:
        shutil.copy2(ORACLE / "flying" / f, d / f)
    if deck_values:
        deck = read_deck(d)
        for k, v in deck_values.items():
            set_path(deck, k.replace("__", "."), v)
        DIALECTS[deck.source.dialect].write(deck, d / "dynluls.def")
    return d


def _earlier(d: Path) -> dict[str, bytes]:
    for name, text in EARLIER.items():
        (d / name).write_text(text)
    return {name: (d / name).read_bytes() for name in EARLIER}


def _cli(argv, capsys):
    capsys.readouterr()
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return rc, err


def _one_error(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, err
    return lines[0]


def _deny_write(monkeypatch, *paths: Path) -> None:
    """Take the write permission of ``paths`` (also for root, whom chmod does not stop:
    the run's checks ask os.access)."""
    denied = {str(p) for p in paths}
    for p in paths:
        p.chmod(0o555 if p.is_dir() else 0o444)
    real = os.access

    def access(path, mode, *a, **k):
        if str(path) in denied and mode & os.W_OK:
            return False
        return real(path, mode, *a, **k)
    monkeypatch.setattr(os, "access", access)


# ---------------------------------------------------------------- signals
def _start(d: Path, *extra):
    return subprocess.Popen([sys.executable, "-m", "cml_dluls", "run", str(d), "--quiet", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=dict(os.environ))


def _finish(proc) -> tuple[int, str]:
    try:
        _, err = proc.communicate(timeout=180)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    return proc.returncode, err.decode()


def _handles_sigterm(pid: int) -> bool:
    """The command line has started (it catches SIGTERM from then on): /proc's SigCgt mask."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    except OSError:
        pass
    return False


@pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="needs /proc")
@pytest.mark.parametrize("sig,rc,says", [(signal.SIGINT, 130, "interrupted"),
                                         (signal.SIGTERM, 143, "terminated")])
def test_signal_in_setup_leaves_earlier_outputs(sig, rc, says, tmp_path):
    d = _flying(tmp_path / "run")
    before = _earlier(d)
    proc = _start(d, "--tf", "2e-7")
    deadline = time.time() + 60
    while not _handles_sigterm(proc.pid) and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    assert proc.poll() is None
    proc.send_signal(sig)
    code, err = _finish(proc)
    assert code == rc, err
    assert says in err and "Traceback" not in err
    assert {n: (d / n).read_bytes() for n in EARLIER} == before
    assert not (d / "slider.dat").exists()


@pytest.mark.parametrize("sig,rc,says", [(signal.SIGINT, 130, "interrupted"),
                                         (signal.SIGTERM, 143, "terminated")])
def test_signal_in_the_loop_keeps_complete_rows(sig, rc, says, tmp_path):
    d = _flying(tmp_path / "run")
    _earlier(d)
    proc = _start(d)
    fh = d / "fhhist.dat"
    deadline = time.time() + 240
    while time.time() < deadline and proc.poll() is None:
        if fh.is_file() and fh.read_text().count("\n") >= 3:
            break
        time.sleep(0.1)
    assert proc.poll() is None, proc.stderr.read().decode()
    proc.send_signal(sig)
    code, err = _finish(proc)
    assert code == rc, err
    assert says in err and "stopped after step" in err
    rows = complete_rows(d)
    t_last = rows["fhhist"][-1, 0]
    assert t_last > 0.0
    for stem in ("hpoint", "hfloor", "wload", "cpressures", "contact", "impact", "imf", "electro"):
        assert rows[stem][-1, 0] == t_last, stem
    # the end-of-run fields of the earlier run are not left beside the new rows
    assert not (d / "presf_ABS.dat").exists()


# ---------------------------------------------------------------- output paths
def test_out_is_a_file(tmp_path, capsys):
    d = _flying(tmp_path / "run")
    (tmp_path / "blocker").write_text("x")
    for out in (tmp_path / "blocker", tmp_path / "blocker" / "sub"):
        rc, err = _cli(["run", d, "--tf", "1e-7", "--quiet", "--out", out], capsys)
        assert rc == 2
        assert "blocker: is a file" in _one_error(err)


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc")
def test_out_cannot_be_created(tmp_path, capsys):
    d = _flying(tmp_path / "run")
    rc, err = _cli(["run", d, "--tf", "1e-7", "--quiet", "--out", "/proc/x/out"], capsys)
    assert rc == 2
    assert "/proc/x/out" in _one_error(err)


def test_out_read_only(tmp_path, capsys, monkeypatch):
    d = _flying(tmp_path / "run")
    out = tmp_path / "out"
    out.mkdir()
    _deny_write(monkeypatch, out)
    try:
        rc, err = _cli(["run", d, "--tf", "1e-7", "--quiet", "--out", out], capsys)
    finally:
        out.chmod(0o755)
    assert rc == 2
    assert "not writable" in _one_error(err)
    assert list(out.iterdir()) == []


def test_output_file_without_write_permission_truncates_nothing(tmp_path, capsys, monkeypatch):
    d = _flying(tmp_path / "run")
    before = _earlier(d)
    _deny_write(monkeypatch, d / "fhhist.dat")
    rc, err = _cli(["run", d, "--tf", "1e-7", "--quiet"], capsys)
    assert rc == 2
    assert "fhhist.dat: the output file is not writable" in _one_error(err)
    assert {n: (d / n).read_bytes() for n in EARLIER} == before
    assert not (d / "wload.dat").exists()


def test_not_enough_free_space_is_refused_before_writing(tmp_path, capsys, monkeypatch):
    d = _flying(tmp_path / "run")
    before = _earlier(d)
    real = shutil.disk_usage
    monkeypatch.setattr(shutil, "disk_usage", lambda p: real(p)._replace(free=1000))
    rc, err = _cli(["run", d, "--tf", "1e-7", "--quiet"], capsys)
    assert rc == 2
    assert "not enough free space" in _one_error(err)
    assert {n: (d / n).read_bytes() for n in EARLIER} == before


def test_full_disk_mid_run_keeps_complete_rows(tmp_path, capsys, monkeypatch):
    """The disk fills up after some rows: half a row reaches the file, then ENOSPC."""
    d = _flying(tmp_path / "run")
    real = os.write
    calls = {"n": 0}

    def write(fd, data):
        calls["n"] += 1
        if calls["n"] == 60:
            return real(fd, bytes(data[:max(1, len(data) // 2)]))
        if calls["n"] > 60:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data)
    monkeypatch.setattr(os, "write", write)
    rc, err = _cli(["run", d, "--tf", "5e-7", "--quiet"], capsys)
    monkeypatch.undo()
    assert rc == 3, err
    line = _one_error(err)
    assert "No space left on device" in line and "step" in line
    rows = complete_rows(d)
    assert len(rows["fhhist"]) >= 1


def test_commit_opens_every_file_before_truncating_any(tmp_path, monkeypatch):
    from cml_dluls.io.outputs import writers
    (tmp_path / "hpoint.dat").write_text("earlier\n")
    (tmp_path / "fhhist.dat").write_text("earlier\n")
    out = OutputSet(tmp_path, OutputOptions(luls_opt=0), staged=True)
    out["hpoint"].write(0.0, 1.0, 2.0, 3.0, 4.0)
    real = writers._open_for_writing

    def opener(path, truncate):
        if path.name == "fhhist.dat":
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real(path, truncate)
    monkeypatch.setattr(writers, "_open_for_writing", opener)
    with pytest.raises(PermissionError):
        out.commit()
    out.close()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fhhist.dat", "hpoint.dat"]
    assert (tmp_path / "hpoint.dat").read_text() == "earlier\n"


# ---------------------------------------------------------------- divergence, time steps
def test_huge_shock_is_divergence(tmp_path, capsys):
    """1e9 G for 1 us: the slider is driven microns into the disk within the first step."""
    d = _flying(tmp_path / "run", shock__shk_mod=1, shock__T_st=0.0, shock__T_sh=1e-6,
                shock__acc_amp=1e9)
    rc, err = _cli(["run", d, "--tf", "1e-6", "--quiet"], capsys)
    assert rc == 3
    line = _one_error(err)
    assert "numerical failure" in line and "step 1," in line and "t = " in line
    assert "inside the disk" in line
    rows = complete_rows(d)
    assert np.all(np.isfinite(rows["fhhist"]))
    assert rows["fhhist"][:, 5].min() > -DIVERGED_CLEARANCE_M


def test_absurd_time_steps_are_refused(tmp_path, capsys):
    d = _flying(tmp_path / "run", problem__dt=1e-30)
    t0 = time.perf_counter()
    rc, err = _cli(["run", d, "--quiet"], capsys)
    assert rc == 2 and "dt" in _one_error(err)
    d2 = _flying(tmp_path / "run2")
    rc, err = _cli(["run", d2, "--tf", "1e3", "--quiet"], capsys)
    assert rc == 2 and "--tf" in _one_error(err)
    assert time.perf_counter() - t0 < 60
    assert not (d2 / "fhhist.dat").exists()


def test_a_step_that_does_not_advance_the_clock_is_divergence():
    assert Stepper._advance_clock(1e-3, 1e-7, 3) == 1e-3 + 1e-7
    with pytest.raises(NumericalError, match="no longer advances the clock"):
        Stepper._advance_clock(1e-3, 1e-30, 3)


def test_tf_step_count():
    assert steps_to(2e-6, 1e-7) == 20
    assert steps_to(3e-7, 1e-7) == 3
    assert steps_to(2.05e-6, 1e-7) == 21
    assert steps_to(1e-8, 1e-7) == 1


def test_tf_override_runs_round_tf_over_dt_steps(tmp_path, capsys, monkeypatch):
    """--tf 2e-7 with dt 1e-7: two steps (the sum of the steps rounds below 2e-7); a cold
    kernel cache is announced first; stale outputs of other runs are removed."""
    from cml_dluls.commands import run as run_cmd
    monkeypatch.setattr(run_cmd, "_KERNEL_MODULES", ("no_such_kernels.py",))
    d = _flying(tmp_path / "run")
    for stale in ("press1.dat", "attitude.dat", "disktop.dat"):
        (d / stale).write_text("earlier\n")
    rc, err = _cli(["run", d, "--tf", "2e-7"], capsys)
    assert rc == 0, err
    assert err.startswith("compiling numba kernels (first run only, 1-3 min)")
    assert "step 2/2" in err and "done: 2 steps" in err and "with kernel compilation" in err
    assert "step 3" not in err
    assert len(read_table(d / "fhhist.dat")) == 3
    assert not any((d / s).exists() for s in ("press1.dat", "attitude.dat", "disktop.dat"))
    assert (d / "presf_ABS.dat").is_file() and (d / "topog.dat").is_file()


@pytest.mark.parametrize("sig,rc,says", [(signal.SIGINT, 130, "interrupted"),
                                         (signal.SIGTERM, 143, "terminated")])
def test_a_signal_a_library_turns_into_its_own_error_is_reported_as_the_signal(
        sig, rc, says, monkeypatch, capsys):
    """A library being imported when the signal arrives may replace the handler's exception
    by its own (numpy raises ImportError): the command line still exits with 128 + the
    signal's number and names it, without a traceback."""
    import cml_dluls.commands.validate as validate
    from cml_dluls.cli import main

    def run(args):
        try:
            os.kill(os.getpid(), sig)
            time.sleep(1.0)
        except BaseException as exc:
            raise ImportError("C extension failed to initialise") from exc
        return 0

    monkeypatch.setattr(validate, "run", run)
    assert main(["validate", "."]) == rc
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err and "ImportError" not in err
