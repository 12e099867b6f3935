"""Flow-factor models iqpo 0-5 and the Fukui-Kaneko table (legacy-numerics.md §6.3).

Expected values come from the spec's formulas, evaluated here independently.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.airbearing.flow_factors import FK_TABLE_SIZE, FlowModel

MFP = 63.5e-9
HM = 1.0e-8
SQRT_PI = 1.77245385090551603


def asymptotic_qn(pn, a):
    """iqpo 3 (spec constants): pn + t1 + t2/pn - t3/pn^2 - t4/pn^3."""
    t1 = 6.81971863421 * a
    t2 = 8.31137590768 * a * a
    t4 = -10.9086332458 * a ** 4
    return pn + t1 + t2 / pn - t4 / pn ** 3


def test_simple_models_by_hand():
    a = MFP / HM
    pn = np.array([0.3, 1.0, 7.5, 120.0])
    np.testing.assert_allclose(FlowModel.from_mean_free_path(0, MFP).qn(pn), pn, rtol=0)
    # first-order slip carries the 1.25 factor: 6 * 1.25 a = 7.5 a
    m1 = FlowModel.from_mean_free_path(1, MFP)
    np.testing.assert_allclose(m1.qn(pn), pn + 7.5 * a, rtol=1e-15)
    assert m1.d0 == pytest.approx(0.8862269254527 / (1.25 * a), rel=1e-15)
    m2 = FlowModel.from_mean_free_path(2, MFP)
    np.testing.assert_allclose(m2.qn(pn), pn + 6 * a + 6 * a * a / pn, rtol=1e-15)
    m3 = FlowModel.from_mean_free_path(3, MFP)
    np.testing.assert_allclose(m3.qn(pn), asymptotic_qn(pn, a), rtol=1e-14)
    with pytest.raises(ValueError):
        FlowModel.from_mean_free_path(6, MFP)


def test_full_fk_tends_to_asymptotic_and_continuum():
    """Large inverse Knudsen number: the full FK model approaches its asymptotic series
    (iqpo 3) and Q -> 1 (continuum)."""
    m4 = FlowModel.from_mean_free_path(4, MFP)
    a = MFP / HM
    for z in (300.0, 1.0e3, 1.0e4):
        pn = z / m4.d0
        assert m4.qn(pn) == pytest.approx(asymptotic_qn(pn, a), rel=1e-6)
    q = m4.q(np.array([1e4, 1e5, 1e6]) / m4.d0)
    assert np.all(np.abs(q - 1.0) < [1e-3, 1e-4, 1e-5])


def test_full_fk_monotone_on_each_branch():
    """Q(D) decreases with the inverse Knudsen number on both branches (z < 1.1 series,
    z >= 1.1 asymptotic formula); the legacy switch at z = 1.1 has a small jump."""
    m4 = FlowModel.from_mean_free_path(4, MFP)
    for lo, hi in ((0.01, 1.0999), (1.1, 1.0e4)):
        z = np.geomspace(lo, hi, 400)
        q = m4.q(z / m4.d0)
        assert np.all(np.diff(q) < 0)
    # the jump at the switch is below 0.5 %
    q_lo, q_hi = m4.q(np.array([1.0999999, 1.1]) / m4.d0)
    assert abs(q_lo - q_hi) / q_hi < 5e-3


def test_fk_table_built_by_repeated_multiplication():
    m5 = FlowModel.from_mean_free_path(5, MFP)
    m4 = FlowModel.from_mean_free_path(4, MFP)
    assert m5.zdat.size == FK_TABLE_SIZE == 801
    # z_{k+1} = z_k * 10**0.005 as a running product (cumprod multiplies in sequence)
    expected = np.cumprod(np.concatenate([[0.01], np.full(800, 10.0 ** 0.005)]))
    np.testing.assert_array_equal(m5.zdat, expected)
    assert m5.zdat[-1] == pytest.approx(100.0, rel=1e-12)
    # stored values: the full FK qn at pn = z_k / d0
    np.testing.assert_array_equal(m5.qndat, m4.qn(m5.zdat / m5.d0))


def test_fk_table_lookup_branches():
    m5 = FlowModel.from_mean_free_path(5, MFP)
    d0 = m5.d0
    a = MFP / HM
    # linear interpolation in z between two table nodes (k = 300 and 301, 0-based)
    z1, z2 = m5.zdat[300], m5.zdat[301]
    q1, q2 = m5.qndat[300], m5.qndat[301]
    for w in (0.25, 0.5, 0.9):
        z0 = z1 + w * (z2 - z1)
        assert m5.qn(z0 / d0) == pytest.approx(q1 + (q2 - q1) * (z0 - z1) / (z2 - z1),
                                                rel=1e-13)
    # below the table (index < 1): free-molecular limit -pn*6*ln(z0)/(sqrt(pi) z0)
    z0 = 0.009
    pn = z0 / d0
    assert m5.qn(pn) == pytest.approx(-pn * 6.0 / SQRT_PI * math.log(z0) / z0, rel=1e-14)
    # at and above the last entry (index >= 801): the asymptotic polynomial
    for z0 in (100.0 * 1.0000001, 500.0):
        pn = z0 / d0
        assert m5.qn(pn) == pytest.approx(asymptotic_qn(pn, a), rel=1e-14)
    # the table reproduces the full model between its nodes to ~1e-5
    m4 = FlowModel.from_mean_free_path(4, MFP)
    z = np.geomspace(0.0101, 99.0, 997)
    z = z[np.abs(z - 1.1) > 0.02]        # away from the FK branch switch
    err = np.abs(m5.qn(z / d0) / m4.qn(z / d0) - 1.0)
    assert err.max() < 3e-5


def test_vectorised_shape_kept():
    m5 = FlowModel.from_mean_free_path(5, MFP)
    pn = np.linspace(0.01, 50.0, 12).reshape(3, 4)
    out = m5.qn(pn)
    assert out.shape == (3, 4)
    assert out[1, 2] == m5.qn(np.array([pn[1, 2]]))[0]


@pytest.mark.parametrize("mfp,hm", [(MFP, HM), (65.0e-9, 8.254895e-9), (40.0e-9, 1.0e-8)])
def test_fk_table_index_without_logarithm(mfp, hm):
    """The batch kernels find the FK table index through a bucket table, not the
    logarithm: they must give the logarithm's index, hence the same bits, everywhere --
    random arguments over nine decades, every argument within 40 ulps of an index step,
    and the special values (which take the logarithm)."""
    from cml_dluls.airbearing.flow_factors import flow_qn_batch, flow_qn_deriv_batch
    m5 = FlowModel.from_mean_free_path(5, mfp, hm)
    par = m5.params()
    assert par[8].size > FK_TABLE_SIZE                  # the table is in use
    np.testing.assert_array_equal(par[8][:FK_TABLE_SIZE], m5.zdat)
    plain = par[:8] + (m5.zdat, m5.qndat)               # the logarithm
    rng = np.random.default_rng(3)
    pn = np.exp(rng.uniform(math.log(1e-4), math.log(1e5), 100000)) / m5.d0
    lut = par[8][FK_TABLE_SIZE:]
    nb = int(lut[1])
    steps = lut[2 + nb:][np.isfinite(lut[2 + nb:])]
    assert steps.size > 790                             # one per table index
    near = (steps.view(np.int64)[:, None] + np.arange(-40, 41)[None, :]).ravel().view(np.float64)
    pn = np.concatenate([pn, near, [0.0, -0.0, -1.0, np.inf, np.nan, 1e-310, 1e300]])
    q, q0 = pn.copy(), pn.copy()
    flow_qn_batch(q, q.size, *par)
    flow_qn_batch(q0, q0.size, *plain)
    np.testing.assert_array_equal(q, q0)
    q, dq, q0, dq0 = pn.copy(), np.empty_like(pn), pn.copy(), np.empty_like(pn)
    flow_qn_deriv_batch(q, dq, q.size, *par)
    flow_qn_deriv_batch(q0, dq0, q0.size, *plain)
    np.testing.assert_array_equal(q, q0)
    np.testing.assert_array_equal(dq, dq0)
