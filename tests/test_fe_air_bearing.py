"""FEAirBearing: the FE solver behind the AirBearing interface of the time loop."""

import numpy as np
import pytest

from cml_dluls.airbearing.fe.air_bearing import FEAirBearingState
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.airbearing.interface import AirBearing


from _fe_conditions import COND, XL, YL, flat_bearings
ATT = Attitude(3.0, -8.5, 0.0)


@pytest.fixture(scope="module")
def bearings():
    return flat_bearings(0.02)


def test_interface_and_grid_pressure(bearings):
    fv, fe = bearings
    assert isinstance(fe, AirBearing)
    s = fe.solve_steady(ATT)
    assert isinstance(s, FEAirBearingState) and s.fe is not None
    assert s.p.shape == (fv.x.size, fv.y.size)
    assert np.allclose(s.p[0, :], 1.0) and np.allclose(s.p[:, -1], 1.0)
    # FE and FV on comparable resolutions agree to a few per cent on a flat slider
    ref = fv.solve_steady(ATT)
    assert s.forces.f == pytest.approx(ref.forces.f, rel=0.05)
    # pointwise away from the steep trailing-edge and side-edge drops (boundary layers
    # about one FE element wide at this resolution)
    inner = (fv.x[:, None] < 0.9) & (fv.y[None, :] > 0.1) & (fv.y[None, :] < YL - 0.1)
    assert np.abs(s.p - ref.p)[inner].max() < 0.05 * ref.p.max()


def test_step_from_steady_is_steady_and_conditions_propagate(bearings):
    fv, fe = bearings
    s = fe.solve_steady(ATT)
    st = fe.step(ATT, 1e-6, s)
    assert np.abs(st.fe.p - s.fe.p).max() < 1e-8
    from dataclasses import replace
    half = replace(COND, omega=0.5 * COND.omega)
    bn = fe.set_conditions(half)
    # Lambda_x = 6 mu u_x L / (p0 hm^2), largest at the side y = W where the disk velocity
    # u_x = omega (ra cos(ske) + W/2) is largest (docs/numerics.md §7.1)
    ux_max = half.omega * (half.ra * np.cos(half.ske) + 0.5 * YL * XL)
    assert bn.bx.max() == pytest.approx(6 * half.amu * ux_max * XL / (half.p0 * half.hm ** 2),
                                        rel=1e-12)
    assert fv.bearing is bn
    slow = fe.solve_steady(ATT)
    assert slow.forces.f < s.forces.f
    fe.set_conditions(COND)
