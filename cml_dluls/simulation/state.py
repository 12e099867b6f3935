"""Time-varying state of a run (PyClaw-like: the solution lives in dataclasses).

docs/numerics.md §12: after every accepted (coarse or fine) step
the legacy keeps the suspension state (u, v, a of the augmented system), the
accepted air-bearing level (node heights ``h`` and pressure ``pold``), the
current pressure iterate ``p``, the slider attitude (zc, hx0, hy), the actuator
/ spindle state, the circumferential travel ``dfx`` and the IMF spacing ``spa``
of the previous step.  :class:`RunState` holds exactly these, plus the forces
of the last evaluation (written to the logs).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..airbearing.forces import ABSForces
from ..airbearing.interface import AirBearingState
from ..airbearing.types import Attitude
from ..contact.asperity import AsperityResult
from ..contact.impact import ImpactResult
from ..contact.surface_forces import SurfaceForce
from ..structure.actuator import ActuatorState
from ..structure.suspension import SuspensionState, TrialStep

__all__ = ["SliderAttitude", "ForceSet", "RunState", "MinClearance", "FineMaxima"]


@dataclass(frozen=True)
class SliderAttitude:
    """zc (spacing at the pivot), hx0 (pitch slope), hy (roll slope), units of h_m
    (docs/numerics.md §3)."""

    zc: float
    hx0: float
    hy: float

    def hmin(self, xg: float) -> float:
        """Nominal spacing at the trailing-edge centre: hmin = zc + hx0 (1 - xg)."""
        return self.zc + self.hx0 * (1.0 - xg)

    def for_bearing(self, xg: float) -> Attitude:
        return Attitude(self.hmin(xg), self.hx0, self.hy)

    def finite(self) -> bool:
        return bool(np.isfinite(self.zc) and np.isfinite(self.hx0) and np.isfinite(self.hy))


@dataclass
class ForceSet:
    """The forces of one evaluation on the slider (SI; legacy units of docs/numerics.md §2.4)."""

    abs: ABSForces
    asperity: AsperityResult = field(default_factory=AsperityResult)
    impact: ImpactResult = field(default_factory=ImpactResult)
    imf: SurfaceForce = field(default_factory=SurfaceForce)
    elec: SurfaceForce = field(default_factory=SurfaceForce)


@dataclass
class MinClearance:
    """Minimum clearance (units of h_m) and its node indices (fhhist.dat columns 6-8)."""

    value: float = 1.0e30
    i: int = 0
    j: int = 0


@dataclass
class FineMaxima:
    """Running maxima over the fine sub-steps (``ufcnt`` of ``dynamic_solver_contact``):
    the asperity row (fcr, txr, tyr, aratio) and the impact row (fcont, fsctx, fscty,
    aratio1) of the sub-step with the largest force."""

    contact: tuple = (0.0, 0.0, 0.0, 0.0)
    impact: tuple = (0.0, 0.0, 0.0, 0.0)


@dataclass
class RunState:
    """The state after the last accepted step (time ``t``, ``step`` coarse steps done)."""

    t: float
    step: int
    attitude: SliderAttitude
    susp: SuspensionState
    trial: Optional[TrialStep]
    accepted: AirBearingState      #: h and pold of the last accepted step
    p: np.ndarray                  #: current pressure iterate
    act: ActuatorState
    dfx: float
    forces: ForceSet
    acc_val: float = 0.0
    spa: Optional[np.ndarray] = None
    fine_steps: int = 0            #: fine sub-steps taken so far
    fine_intervals: int = 0        #: coarse intervals that were fine-stepped
    disk: Optional[object] = None  #: disk under the slider (:class:`~.disk_coupling.DiskReading`)
