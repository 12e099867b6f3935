"""The FE air bearing behind :class:`~cml_dluls.airbearing.interface.AirBearing`.

:class:`FEAirBearing` lets the time loop (and ``steady``) use the SUPG finite-element
solver instead of the finite-volume one (``--air-bearing fe``).  The outputs, the asperity
contact and the surface forces work on the FV grid, so the adapter wraps the
:class:`~cml_dluls.airbearing.fv.bearing_fv.FVAirBearing` of the case:

* ``x``, ``y``, the operating point (:attr:`conditions`) and the bearing numbers
  (:attr:`numbers`) are those of the FV bearing; :meth:`set_conditions` moves both solvers
  to the new operating point;
* :meth:`clearance` is the FV grid clearance (outputs, asperity contact, minimum
  clearance) carrying the FE film of the same attitude and floor
  (:class:`FEGridClearance`); the slider has crashed when either has a clearance ≤ 0;
* disk topography and slider roughness (:meth:`film_floor`): hfloor − hsad evaluated with
  the same functions (:meth:`~cml_dluls.geometry.topography.Topography.point_floor`,
  :meth:`~cml_dluls.geometry.topography.SliderSurface.roughness`) at the FE Gauss points
  and nodes, at the same time, travel, radius and skew as the FV grid's nodes;
* the pressure is solved on the FE mesh of the rail geometry (:mod:`.mesh`); the state's
  ``p`` is that solution interpolated to the grid nodes (outputs), the FE nodal solution
  rides along in :attr:`FEAirBearingState.fe` and is what the next step starts from;
* forces are the FE element integrals (:meth:`FEBearing.forces`);
* a node where the fixed mesh's SUPG undershoot asks for a pressure below the solver's
  floor is held at the floor (``hold_floor``, docs/numerics.md §20), so that a film
  squeezed beyond what the mesh resolves still converges;
* :meth:`step` is the trapezoidal rule (dissertation section 5.3), not backward Euler; a
  crashed step clamps the FE film as the FV clamp does (docs/numerics.md §12.3), and a step
  with a clamped film at either level is backward Euler (:meth:`FEBearing.step`,
  docs/numerics.md §20);
* :meth:`force_sensitivity` is the algorithmic stiffness of the FE step
  (:meth:`FEBearing.load_stiffness`), for a coupling that uses the film's stiffness.

The old-grid inserted point (``igp1``) has no meaning on the mesh.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..bearing import BearingConditions, BearingNumbers
from ..fv.bearing_fv import FVAirBearing
from ..fv.clearance import CLAMP_BELOW_M, CLAMP_TO_M
from ..interface import AirBearing, AirBearingState
from ..types import Attitude, Clearance
from .bearing_fe import FEBearing, FESolution
from .mesh import FEMesh, MeshOptions, locate, mesh_slider
from .reynolds import FEClearance

log = logging.getLogger("cml_dluls.fe")


@dataclass
class FEFloor:
    """hfloor − hsad (units of h_m) on the FV grid (nx, ny), at the FE Gauss points
    (M, 3) and at the FE nodes (N,), for one time, travel, radius and skew."""

    grid: np.ndarray
    q: np.ndarray
    nodes: np.ndarray

    @property
    def fe(self) -> tuple:
        return self.q, self.nodes


@dataclass
class FEGridClearance(Clearance):
    """The FV grid :class:`Clearance` with the FE film of the same attitude (``fe``) and
    the floor term it includes (``fe_floor``: (Gauss points, nodes) or None)."""

    fe: Optional[FEClearance] = None
    fe_floor: Optional[tuple] = None

    def copy(self) -> "FEGridClearance":
        return FEGridClearance(self.h.copy(), self.hyd.copy(), self.hyu.copy(),
                               self.eta.copy(), self.hxl.copy(), self.hxr.copy(),
                               self.zta.copy(), self.crash, self.crash_at, self.fe,
                               self.fe_floor)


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
                            linear_solver=linear_solver, hold_floor=True, zg=fv.zg)
        self.method = method
        X, Y = np.meshgrid(self.x, self.y, indexing="ij")
        pts = np.stack([X.ravel(), Y.ravel()], axis=1)
        self._elem, bary = locate(self.mesh, pts)
        bary = np.clip(bary, 0.0, 1.0)
        self._bary = bary / bary.sum(1, keepdims=True)
        self._last: Optional[FESolution] = None
        self._last_film: Optional[FEClearance] = None
        #: FE solves that ended without convergence (the run reports the count)
        self.unconverged = 0
        self._last_grid: Optional[np.ndarray] = None
        self._floor_key = None
        self._floor_val = None
        nq = self.fe.xq.shape[0] * self.fe.xq.shape[1]
        self._points = np.concatenate([self.fe.xq.reshape(nq, 2), self.mesh.nodes])
        self._nq = nq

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

    @property
    def omega0(self) -> float:
        return self.fv.omega0

    @property
    def node_areas(self) -> np.ndarray:
        """(N,) lumped nodal areas (units of L²): a third of every adjacent triangle."""
        m = self.mesh
        a = 0.5 * np.abs(m.signed_area2(m.nodes, m.tris))
        return np.bincount(m.tris.ravel(), weights=np.repeat(a / 3.0, 3),
                           minlength=m.n_nodes)

    def film_floor(self, topo, hfloor, t: float, dfx: float, ra: float, ske: float) -> FEFloor:
        """hfloor − hsad on the grid (``hfloor`` the grid's node floor) and at the FE points
        (module docstring); the FE part is kept for repeated calls at one time level."""
        key = (id(topo), t, dfx, ra, ske)
        if self._floor_key != key:
            xp, yp = self._points[:, 0], self._points[:, 1]
            f = topo.point_floor(xp, yp, t, dfx, ra, ske) - topo.slider.roughness(xp, yp)
            self._floor_key = key
            self._floor_val = (f[:self._nq].reshape(self.fe.xq.shape[:2]), f[self._nq:])
        q, n = self._floor_val
        return FEFloor(topo.film_term(hfloor), q, n)

    def clearance(self, attitude: Attitude, floor=None) -> FEGridClearance:
        """FV grid clearance with the FE film (:class:`FEGridClearance`); ``floor`` an
        :class:`FEFloor`, or a grid floor (nx, ny), which then enters the grid only."""
        fe_floor = floor.fe if isinstance(floor, FEFloor) else None
        grid_floor = floor.grid if isinstance(floor, FEFloor) else floor
        c = self.fv.clearance(attitude, grid_floor)
        fe = self.fe.clearance(attitude, fe_floor)
        crash_at = c.crash_at
        return FEGridClearance(c.h, c.hyd, c.hyu, c.eta, c.hxl, c.hxr, c.zta,
                               bool(c.crash or fe.crash), crash_at, fe, fe_floor)

    def _film_of(self, clr: Optional[Clearance]):
        """(floor, clamp) of the FE film that goes with the grid clearance ``clr``."""
        fl = getattr(clr, "fe_floor", None)
        fe = getattr(clr, "fe", None)
        clamp = None
        if fe is not None and fe.crash:
            hm = self.conditions.hm
            clamp = (CLAMP_BELOW_M / hm, CLAMP_TO_M / hm)
        return fl, clamp

    def forces(self, p, clearance: Clearance, previous=None):
        """Forces of a grid pressure: the FE forces when ``p`` is the grid image of the
        last FE solution (the steady pressure at t = 0), else the FV integration of ``p``.
        With the clearance of another attitude (the shear's direct clearance dependence at
        fixed pressure, for a coupling's stiffness) the FE solution's pressure is integrated
        on that clearance's FE film."""
        last = self._last
        if last is not None and self._last_grid is not None \
                and np.shape(p) == self._last_grid.shape and np.array_equal(p, self._last_grid):
            fe = getattr(clearance, "fe", None)
            if fe is None or fe is self._last_film:
                return last.forces
            _fl, clamp = self._film_of(clearance)
            film = fe if clamp is None else self.fe.clamp_crashed(fe, *clamp)
            return self.fe.forces(last.p, film)
        return self.fv.forces(p, clearance, previous)

    def _state(self, attitude, sol: FESolution, clr: Clearance, dt=None) -> FEAirBearingState:
        if not sol.stats.converged:
            self.unconverged += 1
            if self.unconverged == 1:
                c = self.conditions
                log.warning("FE film not converged at FH %.4g nm (residual %.3g, %d nodes held at "
                            "the pressure floor): the mesh (%d nodes) does not resolve the film "
                            "there, its pressure and forces are unreliable; refine it where the "
                            "film is thinnest (a finer --fe-mesh or an adapted mesh; the run "
                            "reports how many solves did not converge)",
                            attitude.hmin * c.hm * 1e9, sol.stats.residual, sol.stats.pinned,
                            self.mesh.n_nodes)
        self._last = sol
        self._last_film = getattr(clr, "fe", None)
        grid_p = self.to_grid(sol.p)
        self._last_grid = grid_p
        return FEAirBearingState(attitude, grid_p.copy(), clr, sol.forces,
                                 sol.stats.residual, sol.stats.iterations, dt, fe=sol)

    def solve_steady(self, attitude: Attitude, p_guess=None, *, floor=None,
                     clearance: Optional[Clearance] = None) -> FEAirBearingState:
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        guess = self._last.p if self._last is not None else None
        fl, clamp = self._film_of(clr)
        sol = self.fe.solve(attitude, guess, floor=fl, clamp=clamp)
        return self._state(attitude, sol, clr)

    def step(self, attitude: Attitude, dt: float, previous: AirBearingState, p_guess=None, *,
             floor=None, clearance: Optional[Clearance] = None) -> FEAirBearingState:
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        prev = getattr(previous, "fe", None)
        if prev is None:            # a grid state (e.g. the steady pressure at t = 0): re-solve
            pfl, pclamp = self._film_of(previous.clearance)
            prev = self.fe.solve(previous.attitude, floor=pfl, clamp=pclamp)
        if not self.disk_moving:
            return FEAirBearingState(attitude, previous.p.copy(), clr,
                                     self.forces(previous.p, clr, previous.forces),
                                     previous.residual, 0, dt, fe=prev)
        fl, clamp = self._film_of(clr)
        sol = self.fe.step(attitude, dt, prev, self.fv.omega0, method=self.method,
                           floor=fl, clamp=clamp)
        return self._state(attitude, sol, clr, dt)

    def force_sensitivity(self, state: AirBearingState, previous: AirBearingState = None):
        """3×3 derivative of (F, F·xF·L, F·yF·L) in N and N·m with respect to the attitude
        (hmin, hx0, hy) (units of h_m) at a solved state: the FE film's own stiffness
        (:meth:`FEBearing.load_stiffness`), for a time-step state the algorithmic stiffness
        of the trapezoidal or Euler step with the old level held (dissertation section
        5.3.11); a state without its FE solution is solved first.  ``xF`` is measured from
        the leading edge, ``yF`` from the centre line.  None without disk motion."""
        if not self.disk_moving:
            return None
        sol = getattr(state, "fe", None)
        if sol is None:
            sol = self.fe.solve(state.attitude)
        c = self.conditions
        k = self.fe.load_stiffness(sol)
        return k * np.array([c.p0 * c.xl ** 2, c.p0 * c.xl ** 3, c.p0 * c.xl ** 3])[:, None]
