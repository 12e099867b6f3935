"""CLI contract: exit statuses and error lines (cli.md)."""
import subprocess
import sys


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
