"""The shipped examples: inputs valid, and reproducible from tools/make_examples.py."""
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = ["example1", "example2", "example3", "example4"]


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_inputs_validate(name):
    r = subprocess.run([sys.executable, "-m", "cml_dluls", "validate", str(REPO / name)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "valid" in r.stdout


def test_examples_are_what_the_generator_writes(tmp_path):
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import make_examples
    finally:
        sys.path.pop(0)
    make_examples.ROOT = tmp_path
    make_examples.main(EXAMPLES)
    for name in EXAMPLES:
        for f in ("rail.dat", "dynamics.def", "mass.txt", "stiffness.txt", "coords.txt"):
            assert (tmp_path / name / f).read_text() == (REPO / name / f).read_text(), (name, f)
