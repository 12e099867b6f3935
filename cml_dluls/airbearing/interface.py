"""The air-bearing interface between the slider air film and the time loop.

An :class:`AirBearing` turns a slider :class:`~.fv.clearance.Attitude` into a pressure
field and its forces, either steady (``reyneq(1)``) or as one backward-Euler step from
the previously accepted state (``reyneq(0)``).  The finite-volume solver
(:class:`~.fv.bearing_fv.FVAirBearing`) implements it; a finite-element solver can sit
behind the same interface.  States are plain data: the time loop keeps the accepted
state of the previous step and passes it back to :meth:`AirBearing.step`.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .forces import ABSForces
from .fv.clearance import Attitude
from .fv.reynolds import Clearance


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

    @property
    def crash(self) -> bool:
        return self.clearance.crash


class AirBearing(ABC):
    """What the time loop needs from an air-bearing model."""

    x: np.ndarray
    y: np.ndarray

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
        """One backward-Euler step of length ``dt`` from the accepted state ``previous``."""

    @abstractmethod
    def forces(self, p: np.ndarray, clearance: Clearance,
               previous: Optional[ABSForces] = None) -> ABSForces:
        """Air-bearing force, parts, centres and shear for a pressure field (``previous``:
        the last forces, whose centres the legacy keeps when ω = 0)."""

    def state_forces(self, state: AirBearingState) -> ABSForces:
        """Forces of a solved state (recomputed from its pressure and clearance)."""
        return self.forces(state.p, state.clearance, state.forces)
