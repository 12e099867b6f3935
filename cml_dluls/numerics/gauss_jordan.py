"""The legacy Gauss-Jordan inverse (``math_utility.f: inverse``, docs/numerics.md §14).

One routine serves the static suspension solves
(:func:`cml_dluls.structure.linalg.solve_static`) and the impact solve
(:class:`cml_dluls.contact.impact.BulkImpactModel`) where the profile reproduces the
legacy arithmetic.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["gauss_jordan_inverse_legacy"]


@njit(cache=True, error_model="numpy")
def gauss_jordan_inverse_legacy(a: np.ndarray, reset_pivot: bool = False) -> np.ndarray:
    """Inverse by the legacy Gauss-Jordan elimination with its pivot rule.

    Pivot search for step i: scan rows i..N (outer) and **all** columns 1..N
    (inner) and take an element whenever ``|value| > big``, where ``big`` is
    then set to the element **with its sign** (after a negative pick the very
    next scanned element is taken; docs/numerics.md §14, switch
    ``gauss_jordan_signed_pivot``).  If nothing qualifies (rows i..N all zero or
    NaN), the previous step's pivot position is reused, or with ``reset_pivot``
    the diagonal (i, i).  Rows i and i_br are swapped in the matrix and the
    inverse, columns i and i_bc in the matrix only; the pivot row is normalised,
    every other row eliminated (full rows); at the end the rows of the inverse
    are swapped back in reverse order.
    """
    n = a.shape[0]
    m = a.copy()
    inv = np.eye(n)
    bclist = np.zeros(n, dtype=np.int64)
    br = 0
    bc = 0
    for i in range(n):
        big = 0.0
        if reset_pivot:
            br = i
            bc = i
        for j in range(i, n):
            for k in range(n):
                if abs(m[j, k]) > big:
                    big = m[j, k]
                    br = j
                    bc = k
        bclist[i] = bc
        if br != i:
            for j in range(n):
                tmp = m[i, j]
                m[i, j] = m[br, j]
                m[br, j] = tmp
                tmp = inv[i, j]
                inv[i, j] = inv[br, j]
                inv[br, j] = tmp
        if bc != i:
            for j in range(n):
                tmp = m[j, i]
                m[j, i] = m[j, bc]
                m[j, bc] = tmp
        piv = m[i, i]
        for j in range(n):
            m[i, j] = m[i, j] / piv
            inv[i, j] = inv[i, j] / piv
        for j in range(n):
            if j != i:
                fac = m[j, i]
                for k in range(n):
                    m[j, k] = m[j, k] - fac * m[i, k]
                    inv[j, k] = inv[j, k] - fac * inv[i, k]
    for i in range(n - 1, -1, -1):
        c = bclist[i]
        if c != i:
            for j in range(n):
                tmp = inv[i, j]
                inv[i, j] = inv[c, j]
                inv[c, j] = tmp
    return inv
