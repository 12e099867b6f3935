"""Shared conditions of the FE air-bearing tests: a 0.85 x 0.70 mm slider at 27 mm,
10 000 rpm, skew 5.5 deg, standard air, Fukui-Kaneko database flow factors."""
from __future__ import annotations

import math

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.flow_factors import FlowModel

XL = 8.5e-4
YL = 7.0e-4 / 8.5e-4
HM = 1.0e-8
COND = BearingConditions(omega=2 * math.pi * 10000 / 60, ra=0.027, ske=-0.096, xg=0.5, yl=YL,
                         xl=XL, amu=1.84e-5, p0=101325.0, hm=HM)
FK = FlowModel.from_mean_free_path(5, 6.86e-8, HM)


def flat_bearings(mesh_size: float):
    """(FV, FE) air bearings of a flat slider under COND: a 65 x 53 FV grid and an FE
    rectangle mesh of ``mesh_size`` (maximum element area, units of L^2)."""
    import numpy as np

    from cml_dluls.airbearing.fe import mesh as M
    from cml_dluls.airbearing.fe.air_bearing import FEAirBearing
    from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
    from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings
    from _fv_geometry import flat_recess
    x = np.linspace(0, 1, 65)
    y = np.linspace(0, YL, 53)
    hxy, faces = flat_recess(x.size, y.size)
    fv = FVAirBearing(x, y, hxy, faces, COND, ReynoldsSettings(FK))
    return fv, FEAirBearing(fv, None, M.rectangle_mesh(YL, mesh_size))
