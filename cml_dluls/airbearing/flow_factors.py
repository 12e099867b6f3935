"""Poiseuille flow factors of the generalised Reynolds equation (docs/numerics.md §6.3).

The legacy routine ``reynolds.f: flow`` returns ``qn = Q(D) * pn`` for the face
argument ``pn = P_f * H`` (dimensionless pressure times dimensionless spacing), so
the diffusion conductance of a face is ``qn * H**2 / delta``.  The same
convention is kept here: every function returns ``qn`` (not ``Q``).

Models (``iqpo``):

=====  ==============================================================
0      continuum ``qn = pn``
1      first-order slip ``pn + 6a`` (``a`` already carries the 1.25 factor)
2      second-order slip ``pn + 6a + 6a^2/pn``
3      asymptotic Fukui-Kaneko polynomial
4      full Fukui-Kaneko series / asymptotic formula
5      Fukui-Kaneko table of 801 log-spaced points (``create_dbase``)
=====  ==============================================================

:class:`FlowModel` bundles the constants set in ``init.f: initws`` (``al``,
``d0``, ``t1..t4``) and, for ``iqpo = 5``, the table built as the legacy does
(by repeated multiplication of ``z`` by ``10**0.005``).  The numba kernels take
the model as a plain tuple of arrays/scalars (see :meth:`FlowModel.params`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

#: Constants of ``init.f: initws`` (§6.3).
GAMMA_E = 0.57721566490153286
SQRT_PI = 1.77245385090551603
PIT = 1.023326708
D0_NUM = 0.8862269254527
NTER = 11
#: Size of the Fukui-Kaneko table and its log spacing (``create_dbase``).
FK_TABLE_SIZE = 801
FK_Z_START = 0.01
#: bucket of the index look-up table: the bit pattern of pn shifted by this (sign,
#: exponent and the 7 leading mantissa bits; a bucket spans at most 2**-7 = 0.78 %
#: relative, less than the 1.16 % between two table indices)
LUT_SHIFT = 45


def _fk_series_coefficients() -> tuple[np.ndarray, np.ndarray]:
    """a_i, b_i of the FK small-z series, i = 1..11 (stored 0-based)."""
    a = np.zeros(NTER)
    b = np.zeros(NTER)
    a[0] = 0.0
    a[1] = -1.0
    b[0] = -SQRT_PI
    b[1] = 1.5 * (1.0 - GAMMA_E)
    for i in range(3, NTER + 1):
        xi = float(i)
        aij = xi * (xi - 1.0) * (xi - 2.0)
        a[i - 1] = (-2.0 * a[i - 3]) / aij
        b[i - 1] = (-2.0 * b[i - 3] - (3.0 * xi * xi - 6.0 * xi + 2.0) * a[i - 1]) / aij
    return a, b


FK_A, FK_B = _fk_series_coefficients()


@njit(cache=True, error_model="numpy")
def fk_full_qn(pn, d0, fa, fb):
    """Full Fukui-Kaneko ``qn`` (iqpo = 4) at ``pn``; ``fa, fb`` the series coefficients."""
    z = d0 * pn
    if z >= 1.1:
        v = 1.889881575 * z ** 0.66666666666666666
        v1 = 12.0 * v
        v2 = 24.0 * v * v1
        v3 = 36.0 * v * v2
        v4 = 48.0 * v * v3
        v5 = 60.0 * v * v4
        ev = PIT * np.exp(-v)
        ff0 = ev * (1.0 - 1.0 / v1 + 25.0 / v2 - 1225.0 / v3 + 89425.0 / v4 - 7263025.0 / v5)
        f1 = ev * np.sqrt(v / 3.0) * (1.0 + 5.0 / v1 - 35.0 / v2 + 665.0 / v3
                                      + 9625.0 / v4 - 9284275.0 / v5)
        f2 = ev * (v / 3.0) * (1.0 + 17.0 / v1 - 35.0 / v2 + 1925.0 / v3
                               - 175175.0 / v4 + 22247225.0 / v5)
    else:
        ff0 = 0.0
        f1 = 0.0
        f2 = 0.0
        alz = np.log(z)
        for i in range(NTER, 0, -1):
            xi = float(i)
            aij = 1.0 / (1.0 + xi)
            ai = fa[i - 1]
            bi = fb[i - 1]
            if i == 1:
                # the legacy omits the final multiplication by z for i = 1
                ff0 = (alz * xi + 1.0) * ai + bi * xi + ff0
            else:
                ff0 = ((alz * xi + 1.0) * ai + bi * xi + ff0) * z
            f1 = (ai * alz + bi + f1) * z
            f2 = (aij * ((alz - aij) * ai + bi) + f2) * z
        ff0 = -0.5 * ff0
        f1 = 0.5 * (f1 + 1.0)
        f2 = SQRT_PI / 4.0 - 0.5 * (f2 + 1.0) * z
    c11 = (8.0 - z * z * z * (SQRT_PI / 12.0 - z / 16.0) - 2.0 * z * (4.0 + z * z) * ff0
           - (16.0 + z * z * (8.0 + z * z / 8.0)) * f1 - z * (16.0 + z * z) * f2)
    c22 = 1.0 - 2.0 * f1
    c12 = (2.0 - (SQRT_PI / 2.0) * z + z * z / 4.0 - 2.0 * z * ff0
           - (4.0 + z * z / 2.0) * f1 - 2.0 * z * f2)
    dl = c11 * c22 - c12 * c12
    q2 = (SQRT_PI / dl) * (c11 - z * z * (c12 / 6.0 - z * z * c22 / 144.0))
    return (-1.0 / z + q2) * (6.0 / z) * pn


@njit(cache=True, error_model="numpy")
def _qn_asymptotic(pn, t1, t2, t3, t4):
    """iqpo 3 (and the table's upper branch): pn + t1 + t2/pn − t3/pn² − t4/pn³."""
    r1 = t2 / pn
    s1 = t3 / (pn * pn)
    u1 = t4 / (pn * pn * pn)
    return pn + t1 + r1 - s1 - u1


@njit(cache=True, error_model="numpy")
def _table_index(z0):
    """The legacy table index ``dint(200 log10|z0| + 401)`` (1-based; truncation toward zero)."""
    return int(200.0 * np.log10(abs(z0)) + 401.0)


@njit(cache=True, error_model="numpy", inline="always")
def _lut_index(pn, bits, z0, zdat):
    """:func:`_table_index` of ``z0 = d0 pn`` through the bucket table that
    :func:`build_index_lut` appends to ``zdat`` (no logarithm): the bucket of ``pn`` by
    its sign, exponent and 7 leading mantissa bits (``bits`` = its IEEE-754 bit pattern)
    holds the index at the bucket's start and the smallest ``pn`` of the bucket with the
    next index (at most one index step per bucket).  Below the buckets the index is < 1,
    above them ≥ 801; zero, negative and non-finite arguments take the logarithm."""
    idx = (bits >> LUT_SHIFT) - int(zdat[FK_TABLE_SIZE])
    nb = int(zdat[FK_TABLE_SIZE + 1])
    if idx >= 0 and idx < nb:
        loc = int(zdat[FK_TABLE_SIZE + 2 + idx])
        if pn >= zdat[FK_TABLE_SIZE + 2 + nb + idx]:
            loc += 1
        return loc
    if idx < 0 and pn > 0.0:
        return 0
    if idx >= nb and pn < np.inf:
        return FK_TABLE_SIZE
    return _table_index(z0)


@njit(cache=True, error_model="numpy")
def _qn_table(pn, t1, t2, t3, t4, d0, zdat, qndat):
    """iqpo 5: linear interpolation in the FK table, asymptotic / log branches outside."""
    z0 = d0 * pn
    # dint: truncation toward zero; the legacy index is 1-based
    loc = _table_index(z0)
    return _qn_table_at(loc, pn, z0, t1, t2, t3, t4, zdat, qndat)


@njit(cache=True, error_model="numpy", inline="always")
def _qn_table_at(loc, pn, z0, t1, t2, t3, t4, zdat, qndat):
    """:func:`_qn_table` once the table index ``loc`` of ``z0 = d0 pn`` is known."""
    if loc >= FK_TABLE_SIZE:
        return _qn_asymptotic(pn, t1, t2, t3, t4)
    if loc < 1:
        return -pn * 6.0 / SQRT_PI * np.log(z0) / z0
    z1 = zdat[loc - 1]
    qn1 = qndat[loc - 1]
    z2 = zdat[loc]
    qn2 = qndat[loc]
    return (qn2 - qn1) * (z0 - z1) / (z2 - z1) + qn1


@njit(cache=True, error_model="numpy")
def flow_qn(pn, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    """``qn = Q*pn`` of ``reynolds.f: flow`` for one face argument ``pn`` (§6.3).

    Scalar form; hot loops use :func:`flow_qn_batch` (same arithmetic), because this
    function, with the full FK series inlined, is too large to be inlined in turn.
    """
    if iqpo == 0:
        return pn
    elif iqpo == 1:
        return pn + t1
    elif iqpo == 2:
        r1 = t2 / pn
        return pn + t1 + r1
    elif iqpo == 3:
        return _qn_asymptotic(pn, t1, t2, t3, t4)
    elif iqpo == 4:
        return fk_full_qn(pn, d0, fa, fb)
    else:
        return _qn_table(pn, t1, t2, t3, t4, d0, zdat, qndat)


@njit(cache=True, error_model="numpy")
def flow_qn_batch(pn, n, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    """In place ``pn[k] <- flow_qn(pn[k])`` for ``k < n`` (one loop per model).

    Bit-for-bit the scalar :func:`flow_qn`; dispatching on ``iqpo`` once per batch keeps
    every loop body small (the scalar dispatcher called per face costs ~4x more).
    """
    if iqpo == 0:
        return
    elif iqpo == 1:
        for k in range(n):
            pn[k] = pn[k] + t1
    elif iqpo == 2:
        for k in range(n):
            v = pn[k]
            r1 = t2 / v
            pn[k] = v + t1 + r1
    elif iqpo == 3:
        for k in range(n):
            pn[k] = _qn_asymptotic(pn[k], t1, t2, t3, t4)
    elif iqpo == 4:
        for k in range(n):
            pn[k] = fk_full_qn(pn[k], d0, fa, fb)
    elif zdat.size > FK_TABLE_SIZE:
        bits = pn.view(np.int64)
        for k in range(n):
            v = pn[k]
            z0 = d0 * v
            pn[k] = _qn_table_at(_lut_index(v, bits[k], z0, zdat), v, z0, t1, t2, t3, t4,
                                 zdat, qndat)
    else:
        for k in range(n):
            pn[k] = _qn_table(pn[k], t1, t2, t3, t4, d0, zdat, qndat)


@njit(cache=True, error_model="numpy")
def _flow_qn_array(pn, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    out = np.empty(pn.size)
    flat = pn.ravel()
    for k in range(flat.size):
        out[k] = flow_qn(flat[k], iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat)
    return out


def build_fk_table(d0: float) -> tuple[np.ndarray, np.ndarray]:
    """``create_dbase``: z_k (repeated multiplication by 10**0.005) and full-FK qn(z_k/d0)."""
    zdat = np.empty(FK_TABLE_SIZE)
    z = FK_Z_START
    dz = 10.0 ** 0.005
    for k in range(FK_TABLE_SIZE):  # 801 scalar steps, once per run: the rounding must accumulate
        zdat[k] = z
        z = z * dz
    qndat = _flow_qn_array(zdat / d0, 4, 0.0, 0.0, 0.0, 0.0, d0, FK_A, FK_B,
                           np.zeros(1), np.zeros(1))
    return zdat, qndat


@njit(cache=True)
def _float_of_bits(b):
    a = np.empty(1, dtype=np.int64)
    a[0] = b
    return a.view(np.float64)[0]


@njit(cache=True)
def _bits_of_float(v):
    a = np.empty(1)
    a[0] = v
    return a.view(np.int64)[0]


@njit(cache=True, error_model="numpy")
def _build_index_lut(d0, b_lo, nb, out, check_ulps):
    """Fill ``out`` (2 + 2 nb) with the bucket table of :func:`_lut_index`; False if the
    index is not a monotone step function of pn on the buckets (then no table is used)."""
    out[0] = b_lo
    out[1] = nb
    if _table_index(d0 * _float_of_bits((b_lo << LUT_SHIFT) - 1)) >= 1:
        return False
    if _table_index(d0 * _float_of_bits((b_lo + nb) << LUT_SHIFT)) < FK_TABLE_SIZE:
        return False
    for k in range(nb):
        lo_b = (b_lo + k) << LUT_SHIFT
        end_b = ((b_lo + k + 1) << LUT_SHIFT) - 1
        base = _table_index(d0 * _float_of_bits(lo_b))
        top = _table_index(d0 * _float_of_bits(end_b))
        out[2 + k] = base
        if top == base:
            out[2 + nb + k] = np.inf
            continue
        if top != base + 1:
            return False
        a, b = lo_b, end_b                    # index(a) = base, index(b) = base + 1
        while b - a > 1:
            mid = a + (b - a) // 2
            if _table_index(d0 * _float_of_bits(mid)) > base:
                b = mid
            else:
                a = mid
        out[2 + nb + k] = _float_of_bits(b)
        # monotone around the step (the logarithm is accurate to a few ulps)
        for d in range(1, check_ulps + 1):
            if b - d >= lo_b and _table_index(d0 * _float_of_bits(b - d)) != base:
                return False
            if b + d <= end_b and _table_index(d0 * _float_of_bits(b + d)) != base + 1:
                return False
    return True


def build_index_lut(d0: float, check_ulps: int = 64):
    """Bucket table of the FK table index for ``d0`` (see :func:`_lut_index`), or None
    when the index does not step monotonically (then the kernels take the logarithm)."""
    b_lo = int(_bits_of_float(0.005 / d0)) >> LUT_SHIFT
    b_hi = (int(_bits_of_float(200.0 / d0)) >> LUT_SHIFT) + 1
    nb = b_hi - b_lo
    out = np.empty(2 + 2 * nb)
    if not _build_index_lut(float(d0), b_lo, nb, out, check_ulps):
        return None
    return out


@dataclass(frozen=True)
class FlowModel:
    """Flow-factor model and its constants as ``init.f: initws`` sets them (§2.2, §6.3).

    ``al`` is the mean free path over h_m **before** the 1.25 factor of ``iqpo = 1``;
    :meth:`from_mean_free_path` applies it.
    """

    iqpo: int
    al: float
    d0: float
    t1: float = 0.0
    t2: float = 0.0
    t3: float = 0.0
    t4: float = 0.0
    zdat: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)
    qndat: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)

    @classmethod
    def from_mean_free_path(cls, iqpo: int, mfp: float, hm: float = 1.0e-8) -> "FlowModel":
        """Constants for model ``iqpo`` from the mean free path ``mfp`` (m) and h_m (m)."""
        if iqpo not in (0, 1, 2, 3, 4, 5):
            raise ValueError(f"iqpo must be 0..5, got {iqpo}")
        al = mfp / hm
        if iqpo == 1:
            al = 1.25 * al
        d0 = D0_NUM / al
        t1 = t2 = t3 = t4 = 0.0
        if iqpo == 1:
            t1 = 6.0 * al
        elif iqpo == 2:
            t1 = 6.0 * al
            t2 = 6.0 * al * al
        elif iqpo in (3, 5):
            t1 = 6.81971863421 * al
            t2 = 8.31137590768 * al * al
            t3 = 0.0
            t4 = -10.9086332458 * al * al * al * al
        zdat = np.zeros(1)
        qndat = np.zeros(1)
        if iqpo == 5:
            zdat, qndat = build_fk_table(d0)
        return cls(iqpo, al, d0, t1, t2, t3, t4, zdat, qndat)

    def params(self) -> tuple:
        """Arguments for the numba kernels: (iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat).

        For the FK table (iqpo 5) ``zdat`` carries, after its 801 entries, the bucket
        table of the index (:func:`build_index_lut`) that the batch kernels use instead
        of the logarithm (the same index, hence the same bits); the scalar kernels and
        every table access read only the first 801 entries.
        """
        return (int(self.iqpo), float(self.t1), float(self.t2), float(self.t3), float(self.t4),
                float(self.d0), FK_A, FK_B, self._kernel_zdat(), self.qndat)

    def _kernel_zdat(self) -> np.ndarray:
        z = self.__dict__.get("_zdat_lut")
        if z is None:
            z = self.zdat
            if self.iqpo == 5 and z.size == FK_TABLE_SIZE:
                lut = build_index_lut(self.d0)
                if lut is not None:
                    z = np.concatenate([z, lut])
            object.__setattr__(self, "_zdat_lut", z)
        return z

    def qn(self, pn) -> np.ndarray:
        """Vectorised ``qn = Q*pn`` for an array of face arguments ``pn = P_f*H``."""
        pn = np.asarray(pn, dtype=float)
        return _flow_qn_array(pn, *self.params()).reshape(pn.shape)

    def q(self, pn) -> np.ndarray:
        """Flow factor Q relative to continuum (``qn/pn``)."""
        pn = np.asarray(pn, dtype=float)
        return self.qn(pn) / pn


@njit(cache=True, error_model="numpy")
def _dqn_asymptotic(pn, t2, t3, t4):
    return 1.0 - t2 / (pn * pn) + 2.0 * t3 / (pn * pn * pn) + 3.0 * t4 / (pn * pn * pn * pn)


@njit(cache=True, error_model="numpy")
def _qn_table_deriv(pn, t1, t2, t3, t4, d0, zdat, qndat):
    z0 = d0 * pn
    return _qn_table_deriv_at(_table_index(z0), pn, z0, t1, t2, t3, t4, d0, zdat, qndat)


@njit(cache=True, error_model="numpy", inline="always")
def _qn_table_deriv_at(loc, pn, z0, t1, t2, t3, t4, d0, zdat, qndat):
    """:func:`_qn_table_deriv` once the table index ``loc`` of ``z0 = d0 pn`` is known."""
    if loc >= FK_TABLE_SIZE:
        q = pn + t1 + t2 / pn - t3 / (pn * pn) - t4 / (pn * pn * pn)
        return q, _dqn_asymptotic(pn, t2, t3, t4)
    if loc < 1:
        q = -pn * 6.0 / SQRT_PI * np.log(z0) / z0
        return q, -6.0 / (SQRT_PI * d0) / pn
    z1 = zdat[loc - 1]
    qn1 = qndat[loc - 1]
    z2 = zdat[loc]
    qn2 = qndat[loc]
    # the value in flow_qn's order of operations (the residual with or without the
    # Jacobian is then the same to the last bit)
    return (qn2 - qn1) * (z0 - z1) / (z2 - z1) + qn1, (qn2 - qn1) / (z2 - z1) * d0


@njit(cache=True, error_model="numpy")
def _fk_full_deriv(pn, d0, fa, fb):
    q = fk_full_qn(pn, d0, fa, fb)
    h = 1.0e-6 * abs(pn)
    return q, (fk_full_qn(pn + h, d0, fa, fb) - fk_full_qn(pn - h, d0, fa, fb)) / (2.0 * h)


@njit(cache=True, error_model="numpy")
def flow_qn_deriv(pn, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    """(qn, d qn/d pn) of :func:`flow_qn`; analytic except iqpo 4 (central difference)."""
    if iqpo == 0:
        return pn, 1.0
    elif iqpo == 1:
        return pn + t1, 1.0
    elif iqpo == 2:
        return pn + t1 + t2 / pn, 1.0 - t2 / (pn * pn)
    elif iqpo == 3:
        return _qn_asymptotic(pn, t1, t2, t3, t4), _dqn_asymptotic(pn, t2, t3, t4)
    elif iqpo == 4:
        return _fk_full_deriv(pn, d0, fa, fb)
    else:
        return _qn_table_deriv(pn, t1, t2, t3, t4, d0, zdat, qndat)


@njit(cache=True, error_model="numpy")
def flow_qn_deriv_batch(pn, dq, n, iqpo, t1, t2, t3, t4, d0, fa, fb, zdat, qndat):
    """In place ``pn[k], dq[k] <- flow_qn_deriv(pn[k])`` for ``k < n`` (one loop per model)."""
    if iqpo == 0:
        for k in range(n):
            dq[k] = 1.0
    elif iqpo == 1:
        for k in range(n):
            pn[k] = pn[k] + t1
            dq[k] = 1.0
    elif iqpo == 2:
        for k in range(n):
            v = pn[k]
            pn[k] = v + t1 + t2 / v
            dq[k] = 1.0 - t2 / (v * v)
    elif iqpo == 3:
        for k in range(n):
            v = pn[k]
            pn[k] = _qn_asymptotic(v, t1, t2, t3, t4)
            dq[k] = _dqn_asymptotic(v, t2, t3, t4)
    elif iqpo == 4:
        for k in range(n):
            pn[k], dq[k] = _fk_full_deriv(pn[k], d0, fa, fb)
    elif zdat.size > FK_TABLE_SIZE:
        bits = pn.view(np.int64)
        for k in range(n):
            v = pn[k]
            z0 = d0 * v
            pn[k], dq[k] = _qn_table_deriv_at(_lut_index(v, bits[k], z0, zdat), v, z0, t1, t2,
                                              t3, t4, d0, zdat, qndat)
    else:
        for k in range(n):
            pn[k], dq[k] = _qn_table_deriv(pn[k], t1, t2, t3, t4, d0, zdat, qndat)
