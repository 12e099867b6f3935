"""``steady --air-bearing fe``: the CML Air steady problem (rail.dat + run.dat) on the FE
air bearing with adaptive refinement (dissertation ch. 4).

Returns the :class:`~cml_dluls.airbearing.steady_types.SteadyState` of the FV
``steady`` command so the command prints/serialises it unchanged
(:func:`cml_dluls.api.steady` calls :func:`steady_fe_from_run_dat` for
``air_bearing="fe"``).

Mapping of run.dat (docs/numerics.md §18.2.1) and decisions:

* air: CML Air's ``setAlt`` (:func:`~..cmlair.air.cmlair_air`, standard air by default);
* slip model ``imodel``: 3 → the Fukui–Kaneko table shared with the FV solver (``iqpo``
  5: the lulshock table, not CML Air's three linear tables; both interpolate the same
  FK function); 0 continuum; 1 first-order slip with CML Air's t1 = 6λ (no 1.25);
  2 second-order slip t1 = 6λ, t2 = 6λ²;
* geometry: CML Air's rail interpretation (``CMLAIR_OPTIONS``), height unit h_m = 10 nm;
* bearing numbers from radius, rpm and skew (internal skew = −IDEMA skew);
* load f0 = load·g at x = L/2 + load_x, y = W/2 + load_y; torques in µN m; with
  ``usestiff`` the pitch/roll springs of :class:`~.inverse.LoadTarget` (IDEMA angles);
* mesh: dense-edge start (edge 0.0075 L, interior 0.05 L), refinement by the
  ``criterion`` of :func:`steady_fe_from_run_dat` (default ``clearance``; marking and
  area limits of :func:`~.refine.adapt`) until ``max_nodes``, method 1 on each mesh;
* the CML-layout stiffness is converted from d(F, M_pitch, M_roll)/dθ of the FE
  solution with CML Air's ``stiffness`` formula (rows load g, torques µN m about the
  load point; columns nm, µrad, µrad).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from ...errors import InputError
from ..bearing import BearingConditions
from ..flow_factors import FlowModel, D0_NUM
from ..fv.clearance import Attitude
from ..steady_types import SteadyState, cmlair_stiffness, stiffness_si
from .bearing_fe import FEBearing
from .inverse import LoadTarget
from .mesh import MeshOptions, mesh_slider
from .refine import adapt

HM = 1.0e-8


def flow_model(imodel: int, mfp: float, where: str = "run.dat") -> FlowModel:
    """The shared flow-factor model for CML Air's ``imodel`` (module docstring)."""
    al = mfp / HM
    if imodel == 3:
        return FlowModel.from_mean_free_path(5, mfp, HM)
    if imodel == 0:
        return FlowModel.from_mean_free_path(0, mfp, HM)
    if imodel == 1:
        return FlowModel(1, al, D0_NUM / al, t1=6.0 * al)
    if imodel == 2:
        return FlowModel(2, al, D0_NUM / al, t1=6.0 * al, t2=6.0 * al * al)
    raise InputError(where, None, f"slip model {imodel} is not supported by the FE air "
                     "bearing (0, 1, 2, 3)", "imodel")


def steady_fe_from_run_dat(rail, run, *, case_index=(0, 0, 0), max_nodes: int = 40000,
                           criterion: str = "clearance",
                           mesh_options: Optional[MeshOptions] = None):
    """Steady attitude of a CML Air case on the adaptive FE air bearing.

    ``criterion``: the refinement criterion (``refine.CRITERIA``).  Default ``clearance``:
    on TFC3 it reaches 2 % of the grid-converged attitude with 15 500 nodes against the
    31 300 of the best FV grid, where ``flux_jump`` needs 37 000 (BENCHMARKS.md).
    """
    from ...geometry.rails import CMLAIR_OPTIONS, prepare_geometry
    from ..cmlair.air import cmlair_air

    where = run.path or "run.dat"
    ir, iw, ia = case_index
    air = cmlair_air(run, run.altitudes[ia])
    flow = flow_model(int(run.imodel), air.mfp, where)
    geom = prepare_geometry(rail, hm=HM, options=CMLAIR_OPTIONS)
    xl, yl = geom.xl, geom.yl
    cond = BearingConditions(omega=2 * math.pi * run.rpms[iw] / 60.0, ra=run.radii[ir],
                             ske=-math.radians(run.skews[ir]), xg=0.5, yl=yl, xl=xl,
                             amu=air.mu, p0=air.p0, hm=HM)
    stiff = bool(run.use_stiffness)
    target = LoadTarget(force=run.load * 9.81, xc=0.5 + run.load_x / xl, yc=run.load_y / xl,
                        pitch_torque=run.pitch_torque * 1e-6, roll_torque=run.roll_torque * 1e-6,
                        pitch_stiffness=(run.pitch_stiffness or 0.0) if stiff else 0.0,
                        roll_stiffness=(run.roll_stiffness or 0.0) if stiff else 0.0,
                        psa=run.psa or 0.0, rsa=run.rsa or 0.0)
    start = Attitude.from_physical(run.hm, run.pitch, run.roll, xl, HM)
    opts = mesh_options or MeshOptions(edge_h=0.0075, h_max=0.05)
    res = adapt(lambda m: FEBearing(m, geom, cond, flow), mesh_slider(geom, opts), target,
                start, criterion, max_nodes=max_nodes)
    b = res.bearing
    last = res.steps[-1].result
    sol = last.solution
    th = last.theta
    f = sol.forces
    # minimum clearance over the nodes
    k = int(np.argmin(sol.clearance.h_nodes))
    hmin_node = float(sol.clearance.h_nodes[k])
    mx, my = b.mesh.nodes[k]
    # CML Air's stiffness layout from d(F, xf-moment, yf-moment)/dθ in kg, kg L units
    # and CML's θ = (hmin, hx0, -hy)
    s2 = cond.p0 * xl * xl / 9.81
    dl = b.load_stiffness(sol)                      # d(L0, L1, L2)/dθ
    jac = np.empty((3, 3))
    jac[0] = dl[0] * s2
    jac[1] = (dl[1] - target.xc * dl[0]) * s2
    jac[2] = (dl[2] - target.yc * dl[0]) * s2
    jac[:, 2] *= -1.0
    s = cmlair_stiffness(jac, xl, HM, run.load_x / xl, run.load_y / xl)
    return SteadyState(
        fh_tec_m=th[0] * HM, pitch_rad=-th[1] * HM / xl, roll_rad=-th[2] * HM / xl,
        min_clearance_m=hmin_node * HM, min_x_m=float(mx) * xl, min_y_m=float(my) * xl,
        force_pos_n=f.fp * 9.81, force_neg_n=f.fn * 9.81, force_imf_n=0.0,
        shear_x_n=f.fshear, shear_y_n=0.0, error=last.error, stiffness=s,
        stiffness_si=stiffness_si(s),
        grid={"fe_nodes": int(b.mesh.n_nodes), "fe_elements": int(b.mesh.n_elements),
              "adaptive": True, "criterion": criterion},
        iterations=sum(st.result.iterations for st in res.steps),
        reynolds_residual=float(sol.stats.residual), source="run.dat (FE)",
        x=b.mesh.nodes[:, 0], y=b.mesh.nodes[:, 1], p=sol.p)
