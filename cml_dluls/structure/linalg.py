"""Dense linear algebra of the suspension: the static solves and the Newmark block
factorisation.

Sections of ``docs/numerics.md``: 9.2, 9.3 (static solves, by the legacy Gauss-Jordan
inverse of :mod:`cml_dluls.numerics.gauss_jordan` with the switch
``gauss_jordan_signed_pivot``, section 14), 9.4 (block factorisation of the augmented
Newmark matrix).

The dynamic solves use LAPACK (``scipy.linalg.lu_factor``, partial
pivoting) instead of the legacy's Doolittle LU without pivoting: the results
agree to round-off, and the factor of the constant structural block is reused
for every step (the legacy refactorises the contact blocks every step).
"""
from __future__ import annotations

import warnings

import numpy as np
import scipy.linalg as sla
from numba import njit

from ..errors import NumericalError
from ..numerics.gauss_jordan import gauss_jordan_inverse_legacy
from ..profiles import NumericsProfile

__all__ = ["matvec_sequential", "solve_static", "BlockFactor"]


@njit(cache=True, error_model="numpy")
def matvec_sequential(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y_i = sum_k a_ik x_k accumulated in index order (``math_utility.f: mult``)."""
    n = a.shape[0]
    y = np.empty(n)
    for i in range(n):
        s = 0.0
        for k in range(a.shape[1]):
            s = s + a[i, k] * x[k]
        y[i] = s
    return y


def solve_static(a: np.ndarray, f: np.ndarray, profile: NumericsProfile) -> np.ndarray:
    """Solve a static suspension system ``a x = f`` (sections 9.2, 9.3).

    Legacy (``profile.gauss_jordan_signed_pivot``): explicit inverse by
    :func:`gauss_jordan_inverse_legacy` times f in index order, bit for bit
    the legacy arithmetic.  Corrected: LAPACK ``gesv`` (partial pivoting).
    """
    a = np.ascontiguousarray(a, dtype=float)
    f = np.ascontiguousarray(f, dtype=float)
    if profile.gauss_jordan_signed_pivot:
        return matvec_sequential(gauss_jordan_inverse_legacy(a), f)
    try:
        return np.linalg.solve(a, f)
    except np.linalg.LinAlgError as exc:
        raise NumericalError(f"singular static suspension system ({exc}): is every DOF "
                             "grounded with the dimple closed, are the closed contact "
                             "elements independent?") from exc


class BlockFactor:
    """Factors of the augmented Newmark matrix ``[[A11, A12], [A21, A22]]``.

    A11 (structural, n x n) is factored once per time-step size and shared
    (``a11_lu``); per contact/ramp status only the small Schur complement
    ``S = A22 - A21 A11^-1 A12`` ((N - n) square) is formed and factored
    (section 9.4).  :meth:`solve` returns the solution of the full system.
    """

    def __init__(self, a_full: np.ndarray, n: int, a11_lu):
        self.n = n
        self.N = a_full.shape[0]
        self.a11_lu = a11_lu
        if self.N > n:
            a12 = a_full[:n, n:]
            self.a21 = np.ascontiguousarray(a_full[n:, :n])
            self.w = sla.lu_solve(a11_lu, a12)
            s = a_full[n:, n:] - self.a21 @ self.w
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", sla.LinAlgWarning)
                self.s_lu = sla.lu_factor(s, check_finite=False)
            if not np.all(np.diag(self.s_lu[0]) != 0.0):
                # e.g. two closed elements constraining the same DOF pair (a dimple and
                # a limiter both closed): dependent constraints, no unique multipliers
                raise NumericalError("singular contact constraint set (dependent closed "
                                     "contact elements / ramp constraint)")
        else:
            self.a21 = None
            self.w = None
            self.s_lu = None

    def solve(self, f: np.ndarray) -> np.ndarray:
        n = self.n
        y = sla.lu_solve(self.a11_lu, f[:n], check_finite=False)
        if self.s_lu is None:
            return y
        a2 = sla.lu_solve(self.s_lu, f[n:] - self.a21 @ y, check_finite=False)
        out = np.empty(self.N)
        out[:n] = y - self.w @ a2
        out[n:] = a2
        return out
