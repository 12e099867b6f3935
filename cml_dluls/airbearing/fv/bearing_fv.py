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


#: largest step ratio dt/dt_prev of the BDF2 time rule (zero-stable below 1 + √2); a
#: larger growth takes one backward-Euler step
BDF2_MAX_RATIO = 2.0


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
        #: time rule of the squeeze term: "euler" (backward Euler, the legacy's) or "bdf2"
        #: (the variable-step two-step backward difference, docs/numerics.md §19.7)
        self.time_rule = "euler"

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
        """``reyneq(0)``: one step from ``previous`` (its node heights and pressure), backward
        Euler, or the two-step rule of :meth:`time_terms` with ``time_rule`` "bdf2".

        ``p_guess`` defaults to ``previous.p`` (the legacy's starting iterate is the
        latest pressure).  With ω = 0 the legacy skips the solve: the previous pressure
        is returned with zero forces.
        """
        clr = clearance if clearance is not None else self.clearance(attitude, floor)
        if self.conditions.omega == 0.0:
            p = previous.p.copy() if p_guess is None else np.array(p_guess, dtype=float)
            return AirBearingState(attitude, p, clr, self.forces(p, clr, previous.forces),
                                   previous.residual, 0, dt)
        smooth = not clr.crash          # a crashed film is clamped (§12.3)
        dt_eff, h_old, p_old = terms = (self.time_terms(dt, previous) if smooth
                                        else (dt, previous.clearance.h, previous.p))
        r = self.solver.transient(clr, self.bearing.bx, self.bearing.by, h_old, p_old, dt_eff,
                                  self.sigma, self.omega0,
                                  previous.p if p_guess is None else p_guess)
        keep = self.time_rule == "bdf2" and smooth and not previous.clearance.crash
        return AirBearingState(attitude, r.p, clr, self.forces(r.p, clr, previous.forces),
                               r.residual, r.iterations, dt,
                               old_ph=previous.p * previous.clearance.h if keep else None,
                               time_terms=terms if p_old is not previous.p else None)

    def time_terms(self, dt: float, previous: AirBearingState) -> tuple:
        """(Δt_eff, H_old, P_old) of the squeeze term c·(H P − H_old P_old)/Δt_eff of a step
        ``dt`` from ``previous``.

        Backward Euler: (dt, H_n, P_n).  BDF2 with variable steps (ω = dt/dt_prev), when
        ``previous`` holds the level before it (``old_ph``, its step ``dt``) and ω ≤
        :data:`BDF2_MAX_RATIO`: ∂(PH)/∂t ≈ [α0 (PH)_{n+1} − α1 (PH)_n + α2 (PH)_{n−1}]/dt with
        α0 = (1+2ω)/(1+ω), α1 = 1+ω, α2 = ω²/(1+ω), written as the Euler form with Δt_eff =
        dt/α0 and P_old = (α1 (PH)_n − α2 (PH)_{n−1})/(α0 H_n); the kernels are unchanged.
        Second order in time, exact for PH quadratic in t, zero at a steady film.  A step
        whose film is crashed (clamped) at the new level (the caller's test) or whose older
        levels were (no ``old_ph``) is a backward-Euler step: the clamp changes the film
        discontinuously, and a two-step difference across it is no rate of the film."""
        h_n, p_n = previous.clearance.h, previous.p
        ph_prev = previous.old_ph
        if (self.time_rule != "bdf2" or ph_prev is None or previous.dt is None
                or ph_prev.shape != p_n.shape):
            return dt, h_n, p_n
        w = dt / previous.dt
        if not (0.0 < w <= BDF2_MAX_RATIO) or not np.all(h_n > 0.0):
            return dt, h_n, p_n
        a0 = (1.0 + 2.0 * w) / (1.0 + w)
        a1 = 1.0 + w
        a2 = w * w / (1.0 + w)
        p_eff = (a1 * p_n * h_n - a2 * ph_prev) / (a0 * h_n)
        return dt / a0, h_n, p_eff

    def force_sensitivity(self, state: AirBearingState, previous: AirBearingState,
                          fresh: bool = False) -> Optional[np.ndarray]:
        """Algorithmic stiffness of the step ``previous`` -> ``state`` (its time terms)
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
        if state.time_terms is not None:
            dt_eff, h_old, p_old = state.time_terms
        else:
            dt_eff, h_old, p_old = state.dt, previous.clearance.h, previous.p
        sq = (float(self.sigma), float(dt_eff), float(self.omega0))
        k = transient_force_sensitivity(
            self.solver.newton_solver(), self._sens_work, self.x, self.y, state.p,
            state.clearance, self.bearing.bx, self.bearing.by, s.scheme, s.exp_limit,
            s.flow.params(), sq, h_old, p_old, fresh=fresh)
        c = self.conditions
        return k * np.array([c.p0 * c.xl ** 2, c.p0 * c.xl ** 3, c.p0 * c.xl ** 3])[:, None]
