"""The finite-volume air bearing behind :class:`~cml_dluls.airbearing.interface.AirBearing`."""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..bearing import BearingConditions, BearingNumbers, calc_bearing_number, squeeze_number
from ..forces import ABSForces, abs_force, force_grid
from ..interface import AirBearing, AirBearingState
from ..types import Attitude, Clearance
from .clearance import film_clearance
from .reynolds import ReynoldsSettings, ReynoldsSolver
from .sensitivity import SensitivityWork, transient_force_sensitivity


class FVAirBearing(AirBearing):
    """Patankar finite-volume Reynolds solver on a fixed grid.

    ``hxy`` node recesses and ``faces`` face recesses (``geometry.recess``) in units of
    h_m; ``conditions`` the operating point (disk speed, radius, skew, actuator, air);
    ``omega0`` the reference speed of the squeeze number (default ``conditions.omega``);
    ``zg`` the dimensionless pivot height (shear moments); ``igp1`` the old-grid inserted
    point flag (force integration skips it).  ``bearing`` holds the current bearing
    numbers (the interface's :attr:`numbers`).
    """

    def __init__(self, x, y, hxy, faces, conditions: BearingConditions,
                 settings: ReynoldsSettings, *, omega0: Optional[float] = None,
                 zg: float = 0.0, igp1: bool = False):
        self.x = np.ascontiguousarray(x, dtype=float)
        self.y = np.ascontiguousarray(y, dtype=float)
        self.hxy = np.asarray(hxy, dtype=float)
        self.faces = faces
        self.settings = settings
        self.zg = zg
        self.igp1 = igp1
        self.omega0 = conditions.omega if omega0 is None else omega0
        self.solver = ReynoldsSolver(self.x, self.y, settings)
        self._conditions = conditions
        self.bearing: BearingNumbers = calc_bearing_number(self.x, self.y, conditions)
        c = conditions
        self.sigma = squeeze_number(c.amu, self.omega0, c.xl, c.p0, c.hm)
        self._force_grid = None
        self._sens_work: Optional[SensitivityWork] = None

    @property
    def conditions(self) -> BearingConditions:
        return self._conditions

    @property
    def numbers(self) -> BearingNumbers:
        return self.bearing

    def set_conditions(self, conditions: BearingConditions) -> BearingNumbers:
        """New operating point (disk speed, actuator motion): recompute the bearing numbers."""
        self._conditions = conditions
        self.bearing = calc_bearing_number(self.x, self.y, conditions)
        return self.bearing

    # ------------------------------------------------------------------
    def clearance(self, attitude: Attitude, floor=None) -> Clearance:
        return film_clearance(self.hxy, self.faces, self.x, self.y, attitude,
                              self.conditions.yl, floor, self.settings.profile)

    def forces(self, p, clearance: Clearance, previous: Optional[ABSForces] = None) -> ABSForces:
        c = self.conditions
        g = self._force_grid
        if g is None or g.yl != c.yl:
            g = self._force_grid = force_grid(self.x, self.y, c.yl, self.igp1)
        return abs_force(self.x, self.y, p, clearance.h, yl=c.yl, xl=c.xl, p0=c.p0,
                         omega=c.omega, ra=self.bearing.ra, ske=self.bearing.ske, zg=self.zg,
                         hm=c.hm, amu=c.amu, igp1=self.igp1, profile=self.settings.profile,
                         previous=previous, grid=g)

    def solve_steady(self, attitude: Attitude, p_guess=None, *, floor=None,
                     clearance: Optional[Clearance] = None) -> AirBearingState:
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        r = self.solver.steady(clr, self.bearing.bx, self.bearing.by, p_guess)
        return AirBearingState(attitude, r.p, clr, self.forces(r.p, clr), r.residual,
                               r.iterations)

    def step(self, attitude: Attitude, dt: float, previous: AirBearingState, p_guess=None, *,
             floor=None, clearance: Optional[Clearance] = None) -> AirBearingState:
        """``reyneq(0)``: backward Euler from ``previous`` (its node heights and pressure).

        ``p_guess`` defaults to ``previous.p`` (the legacy's starting iterate is the
        latest pressure).  With ω = 0 the legacy skips the solve: the previous pressure
        is returned with zero forces.
        """
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        if self.conditions.omega == 0.0:
            p = previous.p.copy() if p_guess is None else np.array(p_guess, dtype=float)
            return AirBearingState(attitude, p, clr, self.forces(p, clr, previous.forces),
                                   previous.residual, 0, dt)
        r = self.solver.transient(clr, self.bearing.bx, self.bearing.by, previous.clearance.h,
                                  previous.p, dt, self.sigma, self.omega0, p_guess)
        return AirBearingState(attitude, r.p, clr, self.forces(r.p, clr, previous.forces),
                               r.residual, r.iterations, dt)

    def force_sensitivity(self, state: AirBearingState, previous: AirBearingState,
                          fresh: bool = False) -> Optional[np.ndarray]:
        """Algorithmic stiffness of the backward-Euler step ``previous`` -> ``state``
        (:mod:`.sensitivity`); ``fresh`` factors the Jacobian instead of refining with the
        solver's last factors.  Zero with ω = 0 (no solve, zero forces); None for a state
        without a time step."""
        if state.dt is None:
            return None
        if self.conditions.omega == 0.0:
            return np.zeros((3, 3))
        if self._sens_work is None:
            self._sens_work = SensitivityWork(self.x, self.y, self.conditions.yl, self.igp1)
        s = self.settings
        sq = (float(self.sigma), float(state.dt), float(self.omega0))
        k = transient_force_sensitivity(
            self.solver.newton_solver(), self._sens_work, self.x, self.y, state.p,
            state.clearance, self.bearing.bx, self.bearing.by, s.scheme, s.exp_limit,
            s.flow.params(), sq, previous.clearance.h, previous.p, fresh=fresh)
        c = self.conditions
        return k * np.array([c.p0 * c.xl ** 2, c.p0 * c.xl ** 3, c.p0 * c.xl ** 3])[:, None]
