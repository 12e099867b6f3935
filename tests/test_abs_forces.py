"""Air-bearing force integration (legacy-numerics.md §8.1) and bearing numbers (§7.1).

Expected values are computed by hand from the spec's formulas on small grids.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.airbearing.bearing import BearingConditions, calc_bearing_number
from cml_dluls.airbearing.forces import MU_SHEAR_LEGACY, abs_force, interior_index_maps
from cml_dluls.errors import NumericalError
from cml_dluls.profiles import CORRECTED, LEGACY

XL = 8.5e-4
YL = 0.8
P0 = 101325.0
OMEGA = 1000.0
RA = 0.027


def grid(nx=10, ny=8):
    x = np.linspace(0.0, 1.0, nx) ** 1.3           # non-uniform
    y = np.linspace(0.0, YL, ny)
    return x, y


def cell_weights(x, y):
    dx = (x[2:] - x[:-2]) / 2
    dy = (y[2:] - y[:-2]) / 2
    return np.outer(dx, dy)


def call(x, y, p, h=None, **kw):
    h = np.ones_like(p) if h is None else h
    args = dict(yl=YL, xl=XL, p0=P0, omega=OMEGA, ra=RA, ske=0.1, zg=0.0)
    args.update(kw)
    return abs_force(x, y, p, h, **args)


def test_uniform_overpressure():
    x, y = grid()
    p = np.full((x.size, y.size), 1.5)
    f = call(x, y, p)
    w = cell_weights(x, y)
    fl = 0.5 * w.sum()
    assert f.fl == pytest.approx(fl, rel=1e-14)
    # f = F_l * (p0 L^2 / 9.81) * 9.81  (N)
    assert f.f == pytest.approx(fl * P0 * XL * XL, rel=1e-14)
    xc = (w * x[1:-1, None]).sum() / w.sum()
    assert f.xf == pytest.approx(xc, rel=1e-14)
    assert f.yf == pytest.approx(((w * (y[None, 1:-1] - YL / 2)).sum()) / w.sum(), abs=1e-15)
    # no negative part: clamped to -1e-14 with centre 0.5
    assert f.fn == pytest.approx(-1e-14 * P0 * XL * XL / 9.81, rel=1e-14)
    assert f.xn == pytest.approx(0.5)
    assert f.fp == pytest.approx(fl * P0 * XL * XL / 9.81, rel=1e-14)   # kgf
    row = f.wload_row()
    assert row[3] == pytest.approx(f.f, rel=1e-14)                      # fp*9.81 = f here


def test_positive_negative_split_and_centres():
    x, y = grid(12, 9)
    p = np.ones((x.size, y.size))
    p[3, 4] = 3.0          # positive cell
    p[8, 2] = 0.5          # negative cell
    p[0, :] = 7.0          # boundary nodes are not integrated
    f = call(x, y, p)
    w = cell_weights(x, y)
    ap = 2.0 * w[2, 3]
    an = -0.5 * w[7, 1]
    s = P0 * XL * XL / 9.81
    assert f.fp == pytest.approx(ap * s, rel=1e-14)
    assert f.fn == pytest.approx(an * s, rel=1e-14)
    assert (f.xp, f.yp) == pytest.approx((x[3], y[4] - YL / 2), rel=1e-14)
    assert (f.xn, f.yn) == pytest.approx((x[8], y[2] - YL / 2), rel=1e-14)
    assert f.f == pytest.approx((ap + an) * P0 * XL * XL, rel=1e-13)
    assert f.xf == pytest.approx((ap * x[3] + an * x[8]) / (ap + an), rel=1e-13)
    assert f.pitch_torque(0.5, XL) == pytest.approx(f.f * (f.xf - 0.5) * XL)
    assert f.roll_torque(0.01, XL) == pytest.approx(f.f * (f.yf - 0.01) * XL)


def test_tiny_force_clamp():
    """|f| ≤ 1e-7 gf → f = ±9.81e-10 N and F_l recomputed from it."""
    x, y = grid()
    p = np.ones((x.size, y.size))
    p[4, 4] = 1.0 + 1e-9
    f = call(x, y, p)
    assert f.f == pytest.approx(9.81e-10, rel=1e-14)
    assert f.fl == pytest.approx(9.81e-10 / (P0 * XL * XL), rel=1e-12)
    p[4, 4] = 1.0 - 1e-9
    assert call(x, y, p).f == pytest.approx(-9.81e-10, rel=1e-14)


def test_zero_speed_returns_zero_and_keeps_centres():
    x, y = grid()
    p = np.full((x.size, y.size), 1.2)
    moving = call(x, y, p)
    stopped = call(x, y, p, omega=0.0, previous=moving)
    assert stopped.f == 0.0 and stopped.fp == 0.0 and stopped.fn == 0.0
    assert stopped.xf == moving.xf and stopped.xp == moving.xp


def test_shear_legacy_and_corrected():
    x, y = grid()
    p = np.ones((x.size, y.size))
    h = np.full((x.size, y.size), 2.0)
    ske = 0.2
    w = cell_weights(x, y)
    leg = call(x, y, p, h, ske=ske, zg=0.3, profile=LEGACY)
    assert MU_SHEAR_LEGACY == pytest.approx(1.85000008059433e-5, rel=1e-14)
    tau = MU_SHEAR_LEGACY * OMEGA * RA / 2.0 / 1e-8 * w * XL * XL
    assert leg.fshear == pytest.approx(tau.sum(), rel=1e-13)
    lever = math.cos(ske) * (y[None, 1:-1] - 0.5) * XL + math.sin(ske) * (x[1:-1, None] - 0.5) * XL
    assert leg.zshear == pytest.approx((tau * lever).sum(), rel=1e-12)
    assert leg.tshear == pytest.approx(leg.fshear * math.cos(ske) * 0.3 * XL, rel=1e-14)
    assert leg.rshear == pytest.approx(leg.fshear * math.sin(ske) * 0.3 * XL, rel=1e-14)
    cor = call(x, y, p, h, ske=ske, zg=0.3, amu=1.8e-5, profile=CORRECTED)
    assert cor.fshear == pytest.approx(tau.sum() * 1.8e-5 / MU_SHEAR_LEGACY, rel=1e-13)


def test_igp1_skips_the_inserted_point():
    """Old 16n+1 grids get a midpoint before the last node; the integration maps it out."""
    (ic, im, ip), _ = interior_index_maps(10, 8, igp1=True)
    np.testing.assert_array_equal(ic, np.arange(1, 8))
    np.testing.assert_array_equal(ip[-1], 9)
    np.testing.assert_array_equal(im[-1], 6)
    x, y = grid()
    p = np.full((x.size, y.size), 1.0)
    p[8, :] = 5.0                                      # the inserted column: ignored
    assert abs(call(x, y, p, igp1=True).f) < 1e-9


# ---------------------------------------------------------------- bearing numbers (§7.1)
def conditions(**kw):
    base = dict(omega=OMEGA, ra=RA, ske=-0.0959931, xg=0.55, yl=YL, xl=XL, amu=1.806e-5,
                p0=P0, hm=1e-8)
    base.update(kw)
    return BearingConditions(**base)


def test_bearing_numbers_without_actuator():
    x, y = grid()
    c = conditions()
    b = calc_bearing_number(x, y, c)
    i, j = 3, 5
    xs = (c.xg - x[i]) * XL
    yc = (YL / 2 - y[j]) * XL
    ux = OMEGA * (RA * math.cos(c.ske) - yc)
    uy = OMEGA * (RA * math.sin(c.ske) + xs)
    k = 6 * c.amu * XL / (P0 * 1e-16)
    assert b.bx[i, j] == pytest.approx(k * ux, rel=1e-14)
    assert b.by[i, j] == pytest.approx(k * uy, rel=1e-14)
    assert b.skeeft is None and b.ra == RA and b.ske == c.ske


def test_bearing_numbers_with_rotary_actuator():
    x, y = grid()
    ske0 = -0.0959931
    c = conditions(iact=1, xact=0.01345, dact=0.01, vact=-10.0, ra_init=RA, ske_init=ske0,
                   ra_if=0.015, ra_of=0.047)
    b = calc_bearing_number(x, y, c)
    dex = 0.01345 * math.sin(0.01 + ske0)
    dey = 0.01345 * (math.cos(ske0) - math.cos(0.01 + ske0))
    rr = RA + 0.01345 * math.sin(ske0)
    ske = math.atan(dey / (rr - dex)) + 0.01 + ske0
    ra = math.hypot(dey, rr - dex)
    assert b.ske == pytest.approx(ske, rel=1e-14) and b.ra == pytest.approx(ra, rel=1e-14)
    uax = -10.0 * 0.01345 * math.sin(ske0)           # reference skew (§7.1)
    uay = -10.0 * 0.01345 * math.cos(ske0)
    i, j = 7, 2
    ux = OMEGA * (ra * math.cos(ske) - (YL / 2 - y[j]) * XL) - uax
    uy = OMEGA * (ra * math.sin(ske) + (c.xg - x[i]) * XL) + uay
    k = 6 * c.amu * XL / (P0 * 1e-16)
    assert b.bx[i, j] == pytest.approx(k * ux, rel=1e-13)
    assert b.by[i, j] == pytest.approx(k * uy, rel=1e-13)
    assert b.skeeft == pytest.approx(math.atan2(OMEGA * ra * math.sin(ske) + uay,
                                                OMEGA * ra * math.cos(ske) - uax), rel=1e-14)


def test_bearing_numbers_radius_limits():
    x, y = grid()
    with pytest.raises(NumericalError, match="Inner flyable radius"):
        calc_bearing_number(x, y, conditions(iact=1, xact=0.01345, dact=1.0, ra_init=RA,
                                             ske_init=0.0, ra_if=0.026, ra_of=0.047))
    with pytest.raises(NumericalError, match="Outer flyable radius"):
        calc_bearing_number(x, y, conditions(iact=1, xact=0.01345, dact=-0.5, ra_init=RA,
                                             ske_init=0.0, ra_if=0.015, ra_of=0.0271))
