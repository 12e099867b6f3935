"""The HGA builder's Rayleigh damping is matched at an accurately solved first mode, so the
suspension menu it prints is the same on any BLAS build and thread count."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import scipy.linalg

from cml_dluls.suspension_models.hga import build_hga, deck_values, first_frequency, rayleigh

SCRIPT = ("from cml_dluls.suspension_models.hga import build_hga, deck_values;"
          "d = deck_values(build_hga()); print(repr(d['rayleigh_alpha']), repr(d['rayleigh_beta']))")


def _printed(threads: int) -> list[float]:
    env = dict(os.environ, OPENBLAS_NUM_THREADS=str(threads), OMP_NUM_THREADS=str(threads),
               MKL_NUM_THREADS=str(threads))
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, env=env,
                         check=True).stdout.split()
    return [float(v) for v in out]


def test_first_frequency_solves_the_pencil():
    model = build_hga()
    f1 = first_frequency(model.fe.k, model.fe.m)
    # the residual of the eigenpair from the inverted pencil is round-off small
    n = model.fe.k.shape[0]
    mu, v = scipy.linalg.eigh(model.fe.m, model.fe.k, subset_by_index=(n - 1, n - 1))
    w2 = 1.0 / mu[0]
    r = model.fe.k @ v[:, 0] - w2 * (model.fe.m @ v[:, 0])
    assert np.linalg.norm(r) <= 1e-8 * np.linalg.norm(model.fe.k @ v[:, 0])
    assert abs(f1 - np.sqrt(w2) / (2 * np.pi)) <= 1e-9 * f1
    # the direct solve agrees to its own accuracy (about 1e-4 for the lowest mode)
    assert abs(f1 - model.full_freqs[0]) <= 1e-3 * f1


def test_damping_is_the_same_with_one_and_two_blas_threads():
    one, two = _printed(1), _printed(2)
    # about 1e-9 relative from the solve; the printed menu has 7 digits
    assert np.allclose(one, two, rtol=1e-8, atol=0.0)
    model = build_hga()
    d = deck_values(model)
    alpha, beta = rayleigh(model.params.damping_ratio,
                           first_frequency(model.fe.k, model.fe.m), model.params.damping_f2)
    assert (d["rayleigh_alpha"], d["rayleigh_beta"]) == (alpha, beta)
