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


def _cache_state(root):
    return {p: p.stat().st_mtime_ns for p in root.rglob("__pycache__/*")
            if p.suffix in (".nbi", ".nbc", ".stamp")}


def test_importing_the_package_touches_no_cache_file(tmp_path):
    root = Path(cml_dluls.__file__).resolve().parent
    before = _cache_state(root)
    subprocess.run([sys.executable, "-c", "import cml_dluls.airbearing, cml_dluls.simulation"],
                   check=True, cwd=tmp_path,
                   env={**os.environ, "PYTHONPATH": str(root.parent)})
    assert _cache_state(root) == before
