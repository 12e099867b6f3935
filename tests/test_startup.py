"""Start-up and memory of ``cml-dluls run``: the command imports only what it uses, and
its peak memory does not grow with the run's length."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from cml_dluls.io.results import read_results

from conftest import ORACLE, REPO

FLYING = ORACLE / "flying"
DT = 1e-7                      # flying's dynluls.def: dt = 0.1 us

#: modules the run command of a finite-volume deck never needs
FORBIDDEN_PACKAGES = ("matplotlib", "dask", "distributed", "pandas", "mfiles_py")
FORBIDDEN_SCIPY = ("scipy.optimize", "scipy.integrate", "scipy.interpolate", "scipy.special",
                   "scipy.signal", "scipy.spatial", "scipy.io", "scipy.stats", "scipy.fft")
FORBIDDEN_OURS = ("cml_dluls.suspension_models", "cml_dluls.studies", "cml_dluls.compare",
                  "cml_dluls.airbearing.fe", "cml_dluls.airbearing.cmlair")

_PROBE = """
import json, sys
from cml_dluls.cli import main
rc = main(sys.argv[1:])
print(json.dumps({"rc": rc, "modules": sorted(sys.modules)}))
"""


def _inputs(dst):
    dst.mkdir()
    for f in FLYING.iterdir():
        if f.is_file():
            (dst / f.name).write_bytes(f.read_bytes())
    return dst


def _env():
    return {**os.environ, "PYTHONPATH": str(REPO)}


def test_run_imports_only_what_it_uses(tmp_path):
    d = _inputs(tmp_path / "flying")
    r = subprocess.run([sys.executable, "-c", _PROBE, "run", str(d), "--tf", str(DT), "--quiet",
                        "--out", str(tmp_path / "out")],
                       capture_output=True, text=True, env=_env(), cwd=tmp_path, timeout=900)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["rc"] == 0
    mods = got["modules"]
    assert "cml_dluls.simulation.controller" in mods     # the probe did run the command
    assert (tmp_path / "out" / "fhhist.dat").is_file()

    def under(prefix):
        return [m for m in mods if m == prefix or m.startswith(prefix + ".")]
    bad = [m for p in FORBIDDEN_PACKAGES + FORBIDDEN_SCIPY + FORBIDDEN_OURS for m in under(p)]
    other_commands = [m for m in under("cml_dluls.commands")
                      if m not in ("cml_dluls.commands", "cml_dluls.commands.run")]
    assert bad == [] and other_commands == []


def test_help_imports_no_command(tmp_path):
    probe = _PROBE.replace("rc = main(sys.argv[1:])",
                           "try:\n    main(['--help'])\nexcept SystemExit as e:\n    rc = e.code")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                       env=_env(), cwd=tmp_path, timeout=300)
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["rc"] == 0
    assert "sweep" in r.stdout and "fileproc" in r.stdout
    assert [m for m in got["modules"] if m.startswith("cml_dluls.commands.")] == []
    assert "numba" not in got["modules"] and "scipy" not in got["modules"]


def test_results_of_a_run_are_read_on_first_use():
    ref = FLYING / "expected-corrected"
    eager = read_results(ref)
    lazy = read_results(ref, lazy=True)
    assert lazy.tables == {}                               # nothing read yet
    assert lazy.files() == eager.files() and "fhhist" in lazy
    assert (lazy["fhhist"].data == eager["fhhist"].data).all()
    assert list(lazy.tables) == ["fhhist"]
    cut = lazy.until(1e-6)
    assert len(cut["fhhist"]) == 11                        # t = 0 .. 1 us, dt = 0.1 us


_HWM_PROBE = """
import sys
from cml_dluls.cli import main
rc = main(sys.argv[1:])
with open("/proc/self/status") as f:
    hwm = [line.split()[1] for line in f if line.startswith("VmHWM:")][0]
print(rc, hwm)
"""


def _peak_rss_mib(d, out, steps) -> float:
    """Peak resident memory (MiB) of one ``cml-dluls run`` process of ``steps`` steps: the
    high-water mark of the process's own memory after exec (/proc/self/status VmHWM; the
    rusage maxrss of a child would start at the size of this test process)."""
    r = subprocess.run([sys.executable, "-c", _HWM_PROBE, "run", str(d), "--quiet",
                        "--tf", repr(steps * DT), "--out", str(out)],
                       env=_env(), capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, r.stderr
    rc, hwm_kib = r.stdout.split()[-2:]
    assert rc == "0", r.stderr
    return int(hwm_kib) / 1024.0


def _rss_growth(tmp_path, short, long, repeats=3):
    """Growth of the peak memory from ``short`` to ``long`` steps: the least peak of
    ``repeats`` processes each (the peak of identical runs varies by a few MiB with where
    the loader and the allocator place things; a growth with the run's length does not)."""
    d = _inputs(tmp_path / "flying")
    _peak_rss_mib(d, tmp_path / "warm", 1)                 # numba cache compiled, files cached
    a = min(_peak_rss_mib(d, tmp_path / f"a{k}", short) for k in range(repeats))
    b = min(_peak_rss_mib(d, tmp_path / f"b{k}", long) for k in range(repeats))
    print(f"least peak RSS of {repeats} runs: {short} steps {a:.1f} MiB, {long} steps {b:.1f} MiB")
    return b - a


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux /proc")
def test_peak_memory_does_not_grow_with_the_run_length_short(tmp_path):
    assert _rss_growth(tmp_path, 100, 400) < 4.0


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs Linux /proc")
def test_peak_memory_does_not_grow_with_the_run_length(tmp_path):
    assert _rss_growth(tmp_path, 200, 2000) < 3.0
