"""The FE air bearing behind :class:`~cml_dluls.airbearing.interface.AirBearing`.

:class:`FEAirBearing` lets the time loop (and ``steady``) use the SUPG finite-element
solver instead of the finite-volume one (``--air-bearing fe``).  The rest of the
simulator works on the FV grid (contact, IMF, outputs), so the adapter wraps the
:class:`~cml_dluls.airbearing.fv.bearing_fv.FVAirBearing` of the case:

* ``x``, ``y``, :meth:`clearance` (crash test, contact models), the operating point
  (:attr:`conditions`) and the bearing numbers (:attr:`numbers`) are those of the FV
  bearing; :meth:`set_conditions` moves both solvers to the new operating point;
* the pressure is solved on the FE mesh of the rail geometry (:mod:`.mesh`); the state's
  ``p`` is that solution interpolated to the grid nodes (outputs), the FE nodal solution
  rides along in :attr:`FEAirBearingState.fe` and is what the next step starts from;
* forces are the FE element integrals (:meth:`FEBearing.forces`);
* :meth:`step` is the trapezoidal rule (dissertation section 5.3), not backward Euler.

Limitations: the disk floor (``floor``) enters the grid clearance only, not
the FE film; the old-grid inserted point (``igp1``) has no meaning on the mesh.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..bearing import BearingConditions, BearingNumbers
from ..fv.bearing_fv import FVAirBearing
from ..interface import AirBearing, AirBearingState
from ..types import Attitude, Clearance
from .bearing_fe import FEBearing, FESolution
from .mesh import FEMesh, MeshOptions, locate, mesh_slider


@dataclass
class FEAirBearingState(AirBearingState):
    """An :class:`AirBearingState` with the FE solution it came from."""

    fe: Optional[FESolution] = None


class FEAirBearing(AirBearing):
    """FE pressure on a conforming mesh, FV grid for everything else (module docstring)."""

    def __init__(self, fv: FVAirBearing, geom, mesh: Optional[FEMesh] = None, *,
                 mesh_options: MeshOptions = MeshOptions(edge_h=0.005, h_max=0.025),
                 method: str = "trapezoidal", linear_solver: str = "direct"):
        self.fv = fv
        self.x, self.y = fv.x, fv.y
        self.mesh = mesh if mesh is not None else mesh_slider(geom, mesh_options)
        self.fe = FEBearing(self.mesh, geom, fv.conditions, fv.settings.flow,
                            linear_solver=linear_solver)
        self.method = method
        X, Y = np.meshgrid(self.x, self.y, indexing="ij")
        pts = np.stack([X.ravel(), Y.ravel()], axis=1)
        self._elem, bary = locate(self.mesh, pts)
        bary = np.clip(bary, 0.0, 1.0)
        self._bary = bary / bary.sum(1, keepdims=True)
        self._last: Optional[FESolution] = None

    # the operating point is the FV bearing's (AirBearing interface)
    @property
    def conditions(self) -> BearingConditions:
        return self.fv.conditions

    @property
    def numbers(self) -> BearingNumbers:
        return self.fv.numbers

    def set_conditions(self, conditions: BearingConditions) -> BearingNumbers:
        self.fe.set_conditions(conditions)
        return self.fv.set_conditions(conditions)

    # ------------------------------------------------------------------
    def to_grid(self, p_nodes: np.ndarray) -> np.ndarray:
        """Nodal FE values interpolated to the FV grid (nx, ny)."""
        v = (p_nodes[self.mesh.tris[self._elem]] * self._bary).sum(1)
        return v.reshape(self.x.size, self.y.size)

    def clearance(self, attitude: Attitude, floor=None) -> Clearance:
        return self.fv.clearance(attitude, floor)

    def forces(self, p, clearance: Clearance, previous=None):
        """Grid forces of a grid pressure (FV integration; the FE states carry their own
        FE forces)."""
        return self.fv.forces(p, clearance, previous)

    def _state(self, attitude, sol: FESolution, clr: Clearance, dt=None) -> FEAirBearingState:
        self._last = sol
        return FEAirBearingState(attitude, self.to_grid(sol.p), clr, sol.forces,
                                 sol.stats.residual, sol.stats.iterations, dt, fe=sol)

    def solve_steady(self, attitude: Attitude, p_guess=None, *, floor=None,
                     clearance: Optional[Clearance] = None) -> FEAirBearingState:
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        guess = self._last.p if self._last is not None else None
        sol = self.fe.solve(attitude, guess)
        return self._state(attitude, sol, clr)

    def step(self, attitude: Attitude, dt: float, previous: AirBearingState, p_guess=None, *,
             floor=None, clearance: Optional[Clearance] = None) -> FEAirBearingState:
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        prev = getattr(previous, "fe", None)
        if prev is None:            # a grid state (e.g. the FV steady start): re-solve
            prev = self.fe.solve(previous.attitude)
        if not self.disk_moving:
            return FEAirBearingState(attitude, previous.p.copy(), clr,
                                     self.forces(previous.p, clr, previous.forces),
                                     previous.residual, 0, dt, fe=prev)
        sol = self.fe.step(attitude, dt, prev, self.fv.omega0, method=self.method)
        return self._state(attitude, sol, clr, dt)

    def force_sensitivity(self, state: AirBearingState, previous: AirBearingState):
        """Algorithmic stiffness of the FE time step (:meth:`FEBearing.load_stiffness`, the
        trapezoidal or Euler step's derivative with the old level held fixed) in N and N·m
        per unit of (hmin, hx0, hy); None for a state without its FE step."""
        sol = getattr(state, "fe", None)
        if sol is None or sol.step_terms is None or not self.disk_moving:
            return None
        c = self.conditions
        k = self.fe.load_stiffness(sol)
        return k * np.array([c.p0 * c.xl ** 2, c.p0 * c.xl ** 3, c.p0 * c.xl ** 3])[:, None]
