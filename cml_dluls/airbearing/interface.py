"""The air-bearing interface between the slider air film and the time loop.

An :class:`AirBearing` turns a slider :class:`~.types.Attitude` into a pressure field
and its forces, either steady (``reyneq(1)``) or as one time step from the previously
accepted state (``reyneq(0)``), at an operating point (:class:`~.bearing.BearingConditions`:
disk speed, radius, skew, actuator motion, air) whose bearing numbers
(:class:`~.bearing.BearingNumbers`) it keeps.  The finite-volume solver
(:class:`~.fv.bearing_fv.FVAirBearing`) and the finite-element solver
(:class:`~.fe.air_bearing.FEAirBearing`) implement it.  States are plain data: the time
loop keeps the accepted state of the previous step and passes it back to
:meth:`AirBearing.step`.

What the time loop uses, and nothing else: the grid ``x``, ``y``; :attr:`conditions`,
:attr:`numbers` (current radius ``ra`` and internal skew ``ske``), :attr:`disk_moving`;
:meth:`move` (a new actuator / spindle state); :meth:`film_floor`, :meth:`clearance`,
:meth:`step`, :meth:`forces`; the set-up also calls :meth:`solve_steady`; the Newton coupling
of the time loop asks :meth:`force_sensitivity` for the algorithmic stiffness of a step.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from .bearing import BearingConditions, BearingNumbers
from .forces import ABSForces
from .types import Attitude, Clearance

__all__ = ["AirBearing", "AirBearingState", "Attitude", "Clearance"]


@dataclass
class AirBearingState:
    """One solved air-bearing state.

    ``p`` is P = p/p0 on the grid (nx, ny); ``clearance`` the film used (units of h_m);
    ``residual`` the legacy residual norm at return and ``iterations`` the solver's
    outer iterations; ``crash`` mirrors ``clearance.crash``.
    """

    attitude: Attitude
    p: np.ndarray
    clearance: Clearance
    forces: ABSForces
    residual: float
    iterations: int
    dt: Optional[float] = None
    #: P·H of the level this state was stepped from (the two-step time rule's second
    #: old level at the next step); None where the bearing keeps no history
    old_ph: Optional[np.ndarray] = None
    #: (Δt, H_old, P_old) the step's squeeze term was formed with, where the time rule
    #: made them differ from (dt, previous H, previous P)
    time_terms: Optional[tuple] = None

    @property
    def crash(self) -> bool:
        return self.clearance.crash


class AirBearing(ABC):
    """What the time loop needs from an air-bearing model."""

    x: np.ndarray
    y: np.ndarray

    # ------------------------------------------------------------ operating point
    @property
    @abstractmethod
    def conditions(self) -> BearingConditions:
        """The current operating point (disk speed ``omega``, radius, skew, actuator, air)."""

    @property
    @abstractmethod
    def numbers(self) -> BearingNumbers:
        """Bearing numbers of :attr:`conditions`, with the current radius ``ra`` (m) and
        internal skew ``ske`` (rad)."""

    @abstractmethod
    def set_conditions(self, conditions: BearingConditions) -> BearingNumbers:
        """A new operating point; returns its bearing numbers."""

    @property
    def disk_moving(self) -> bool:
        """The disk spins (ω ≠ 0): with ω = 0 the legacy skips the Reynolds solve."""
        return self.conditions.omega != 0.0

    def move(self, omega: float, dact: float, vact: float) -> BearingNumbers:
        """The operating point after an actuator / spindle advance: disk speed ``omega``
        (rad/s), actuator angle ``dact`` (rad) and speed ``vact`` (rad/s)."""
        return self.set_conditions(replace(self.conditions, omega=omega, dact=dact, vact=vact))

    # ------------------------------------------------------------ film and pressure
    def film_floor(self, topo, hfloor: np.ndarray, t: float, dfx: float, ra: float,
                   ske: float):
        """The ``floor`` argument of :meth:`clearance` for a disk topography / slider
        roughness ``topo`` (:class:`~cml_dluls.geometry.topography.Topography`) whose node
        floor at time ``t``, travel ``dfx``, radius ``ra`` (/L) and internal skew ``ske``
        is ``hfloor``: here hfloor − hsad at the grid nodes; a solver with film points of
        its own evaluates the surfaces there too."""
        return topo.film_term(hfloor)

    @abstractmethod
    def clearance(self, attitude: Attitude, floor: Optional[np.ndarray] = None) -> Clearance:
        """Film clearance for ``attitude`` (and disk floor − slider roughness ``floor``)."""

    @abstractmethod
    def solve_steady(self, attitude: Attitude, p_guess: Optional[np.ndarray] = None, *,
                     floor: Optional[np.ndarray] = None,
                     clearance: Optional[Clearance] = None) -> AirBearingState:
        """Steady pressure at ``attitude`` (no squeeze term)."""

    @abstractmethod
    def step(self, attitude: Attitude, dt: float, previous: AirBearingState,
             p_guess: Optional[np.ndarray] = None, *, floor: Optional[np.ndarray] = None,
             clearance: Optional[Clearance] = None) -> AirBearingState:
        """One time step of length ``dt`` from the accepted state ``previous``."""

    @abstractmethod
    def forces(self, p: np.ndarray, clearance: Clearance,
               previous: Optional[ABSForces] = None) -> ABSForces:
        """Air-bearing force, parts, centres and shear for a pressure field (``previous``:
        the last forces, whose centres the legacy keeps when ω = 0)."""

    def state_forces(self, state: AirBearingState) -> ABSForces:
        """Forces of a solved state (recomputed from its pressure and clearance)."""
        return self.forces(state.p, state.clearance, state.forces)

    def force_sensitivity(self, state: AirBearingState,
                          previous: AirBearingState) -> Optional[np.ndarray]:
        """Algorithmic stiffness of the time step that produced ``state`` from ``previous``.

        3×3 d(F, M_x, M_y)/d(hmin, hx0, hy): F the air-bearing force (N), M_x = F·x_F·L and
        M_y = F·y_F·L its moments (N·m) about the leading-edge centre point (x_F from the
        leading edge, y_F from the centre line), per unit of the attitude values (units of
        h_m), through the discrete time-stepped Reynolds equation with the old level held
        fixed.  None where the model does not provide it (the caller then couples by fixed
        point)."""
        return None
