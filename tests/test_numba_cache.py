"""``cml-dluls cache`` and io.numba_cache: only numba's cache files under __pycache__ go."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import cml_dluls
from cml_dluls.cli import main
from cml_dluls.commands import cache as cache_cmd
from cml_dluls.io.numba_cache import clear_numba_cache, numba_cache_files


def _tree(root):
    pc = root / "pkg" / "sub" / "__pycache__"
    pc.mkdir(parents=True)
    for name in ("k.f-1.py311.nbi", "k.f-1.py311.1.nbc", "mod.cpython-311.pyc"):
        (pc / name).write_bytes(b"x")
    (root / "pkg" / "data.nbi").write_bytes(b"x")       # not under __pycache__: kept
    return pc


def test_clear_numba_cache_removes_only_cache_files(tmp_path):
    pc = _tree(tmp_path)
    assert [f.name for f in numba_cache_files(tmp_path)] == ["k.f-1.py311.1.nbc",
                                                             "k.f-1.py311.nbi"]
    assert clear_numba_cache(tmp_path) == (2, [])
    assert sorted(f.name for f in pc.iterdir()) == ["mod.cpython-311.pyc"]
    assert (tmp_path / "pkg" / "data.nbi").is_file()
    assert clear_numba_cache(tmp_path) == (0, [])


def test_cache_command(tmp_path, monkeypatch, capsys):
    _tree(tmp_path)
    monkeypatch.setattr(cache_cmd, "package_root", lambda: tmp_path)
    assert main(["cache"]) == 0
    assert capsys.readouterr().out.startswith("2 numba cache files under")
    assert main(["cache", "--clear"]) == 0
    assert capsys.readouterr().out.startswith("removed 2 numba cache files under")
    assert numba_cache_files(tmp_path) == []


_PROBE = """
import builtins, os, pathlib
calls = []
def spy(name, f):
    def g(*a, **k):
        calls.append((name, str(a[0]) if a else ""))
        return f(*a, **k)
    return g
for name in ("unlink", "write_text", "write_bytes", "mkdir", "touch", "rename", "replace",
             "read_text", "read_bytes", "glob", "rglob"):
    setattr(pathlib.Path, name, spy(name, getattr(pathlib.Path, name)))
for name in ("remove", "unlink", "rename", "replace", "mkdir", "makedirs"):
    setattr(os, name, spy(name, getattr(os, name)))
_open = builtins.open
def open_(file, mode="r", *a, **k):
    if any(c in mode for c in "wax+"):
        calls.append(("open", str(file)))
    return _open(file, mode, *a, **k)
builtins.open = open_
import cml_dluls, cml_dluls.airbearing, cml_dluls.simulation, cml_dluls.cli
assert not calls, calls
"""


def test_importing_the_package_touches_no_file(tmp_path):
    # importing writes, removes or reads (through pathlib) no file: no cache housekeeping
    root = Path(cml_dluls.__file__).resolve().parent
    subprocess.run([sys.executable, "-c", _PROBE], check=True, cwd=tmp_path,
                   env={**os.environ, "PYTHONPATH": str(root.parent),
                        "PYTHONDONTWRITEBYTECODE": "1"})
