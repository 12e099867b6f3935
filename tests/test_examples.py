"""The shipped examples: inputs valid, and reproducible from tools/make_examples.py."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = ["example1", "example2", "example3", "example4"]
#: files the generator writes without floating-point reductions: compared byte for byte
EXACT_FILES = ("rail.dat", "dynamics.def", "coords.txt")
#: the Guyan-reduced suspension matrices, printed with every digit of a double
MATRIX_FILES = ("mass.txt", "stiffness.txt")
#: tolerance on the reduced matrices, relative to sqrt(|a_ii a_jj|) (the bound of a_ij of a
#: positive definite matrix, and unit-free although the DOFs mix metres and radians).  The
#: reduction is a Cholesky solve and two matrix products whose summation order changes with
#: the BLAS build and its thread count: that moves entries by up to about 1e-12 of that
#: scale.  1e-9 lies far above it and far below any change of the model itself (a
#: parameter changed in its 6th digit moves the matrices by 1e-6).
MATRIX_RTOL = 1e-9
#: tolerance of the example decks' Rayleigh damping against the damping computed from the
#: hga model's accurate first mode: the decks carry 2 % damping to about 3e-5 (see
#: make_examples.EXAMPLE_RAYLEIGH), i.e. a damping ratio of 0.02 to within 1e-6
RAYLEIGH_RTOL = 1e-4


def _make_examples():
    sys.path.insert(0, str(REPO / "tools"))
    try:
        import make_examples
    finally:
        sys.path.pop(0)
    return make_examples


@pytest.mark.parametrize("name", EXAMPLES)
def test_example_inputs_validate(name):
    r = subprocess.run([sys.executable, "-m", "cml_dluls", "validate", str(REPO / name)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "valid" in r.stdout


def _assert_matrix_close(got_path: Path, ref_path: Path):
    got, ref = np.loadtxt(got_path), np.loadtxt(ref_path)
    assert got.shape == ref.shape, (got_path.name, got.shape, ref.shape)
    d = np.sqrt(np.abs(np.diag(ref)))
    scale = np.outer(d, d)
    err = np.abs(got - ref) / scale
    i, j = np.unravel_index(np.argmax(err), err.shape)
    assert err[i, j] <= MATRIX_RTOL, (
        f"{ref_path}: entry ({i + 1}, {j + 1}) is {got[i, j]!r}, committed {ref[i, j]!r}: "
        f"{err[i, j]:.2e} of sqrt(|a_ii a_jj|) > {MATRIX_RTOL}")


@pytest.mark.parametrize("threads", ["1", "2"])
def test_examples_are_what_the_generator_writes(tmp_path, threads):
    """The generator run with 1 and with 2 BLAS threads (the summation order of the
    matrix products differs) writes the committed examples."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS=threads, OMP_NUM_THREADS=threads,
               MKL_NUM_THREADS=threads)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH")) if p)
    script = ("import sys; from pathlib import Path; sys.path.insert(0, sys.argv[1]); "
              "import make_examples; make_examples.ROOT = Path(sys.argv[2]); "
              "make_examples.main(sys.argv[3:])")
    r = subprocess.run([sys.executable, "-c", script, str(REPO / "tools"), str(tmp_path),
                        *EXAMPLES], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    for name in EXAMPLES:
        for f in EXACT_FILES:
            assert (tmp_path / name / f).read_text() == (REPO / name / f).read_text(), (name, f)
        for f in MATRIX_FILES:
            _assert_matrix_close(tmp_path / name / f, REPO / name / f)


def test_example_damping_is_two_percent_at_the_first_mode():
    from cml_dluls.suspension_models.hga import HgaParameters, build_fe_model, rayleigh

    make_examples = _make_examples()
    p = HgaParameters()
    f1 = make_examples.first_frequency(build_fe_model(p))
    alpha, beta = rayleigh(p.damping_ratio, f1, p.damping_f2)
    assert make_examples.EXAMPLE_RAYLEIGH == pytest.approx((alpha, beta), rel=RAYLEIGH_RTOL)
