"""Parameters and states of the reduced FE suspension (:mod:`.suspension`).

Units: the legacy mechanical system (``docs/numerics.md`` §2.4): **mm, mN,
mN*mm, kg, s**; slider attitude values (zc, hx0, hy) in units of the height
scale h_m.  Parameters come from the deck's suspension menu
(:meth:`SuspensionParams.from_deck_values`); states are what
:class:`~cml_dluls.structure.suspension.SuspensionModel` returns and takes back.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from ..errors import InputError
from .ramp import RampProfile

__all__ = ["LulsMode", "ContactElementSpec", "SliderDofMap", "NewmarkParams", "SuspensionParams",
           "SliderLoads", "SuspensionState", "TrialStep", "StatusEvent", "StaticDeflection",
           "InitialAttitude", "InitialState", "HEIGHT_SCALE"]

#: the height scale h_m (m) of the air-bearing attitude variables (section 2.1).
HEIGHT_SCALE = 1.0e-8


class LulsMode(IntEnum):
    """``luls_opt``: 0 flying/shock, 1 load (tab starts on the ramp), 2 unload."""

    FLYING_SHOCK = 0
    LOAD = 1
    UNLOAD = 2


# ----------------------------------------------------------------------------
# parameters
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class ContactElementSpec:
    """One contact-element row ``i_dofcu i_dofcd i_constat f_cedist f_cepl``.

    DOF indices are **0-based**; ``gap`` (f_cedist, mm; < -10 means "take it
    from the coordinates", section 9.1), ``preload`` (f_cepl, mN).  Element 0
    is the dimple (closed in the static solve), the others limiters.
    """

    upper: int
    lower: int
    closed: bool
    gap: float
    preload: float = 0.0


@dataclass(frozen=True)
class SliderDofMap:
    """0-based indices of the six slider DOFs and the lift-tab z DOF."""

    ux: int
    uy: int
    uz: int
    rotx: int
    roty: int
    rotz: int
    tab: int

    @property
    def slider(self) -> tuple[int, int, int, int, int, int]:
        return (self.ux, self.uy, self.uz, self.rotx, self.roty, self.rotz)

    @classmethod
    def from_one_based(cls, ux, uy, uz, rotx, roty, rotz, tab) -> "SliderDofMap":
        return cls(ux - 1, uy - 1, uz - 1, rotx - 1, roty - 1, rotz - 1, tab - 1)


@dataclass(frozen=True)
class NewmarkParams:
    """Newmark beta, gamma and Rayleigh damping C = alpha_m M + alpha_k K."""

    beta: float
    gamma: float
    alpha_m: float = 0.0
    alpha_k: float = 0.0

    @classmethod
    def from_deck(cls, nb_1: float, nb_2: float, m_damp: float, k_damp: float) -> "NewmarkParams":
        """Deck line ``susp_nb_1 susp_nb_2``: beta = nb_1, **gamma = 2 nb_2**
        (the deck's second value is gamma/2, section 9.4)."""
        return cls(beta=nb_1, gamma=2.0 * nb_2, alpha_m=m_damp, alpha_k=k_damp)


@dataclass(frozen=True)
class SuspensionParams:
    """Everything the suspension needs from the deck (legacy mechanical units).

    ``roll_static`` is the internal ``cr00`` = -(deck roll static angle);
    ``pitch_static`` is ``cp00`` as in the deck (rad).  ``dt`` is the coarse
    step ``dtorig`` (s) and ``fine_factor`` the integer ``i_dtfac``.
    ``gram_load_kg`` is f0 as in the deck (kg).  ``slider_length`` = xl (m).
    ``output_dofs`` (0-based flex_x, flex_y, lb_x, lb_y) only feed beam.dat.
    Build it from deck values with :meth:`from_deck_values`.
    """

    dofs: SliderDofMap
    elements: tuple[ContactElementSpec, ...]
    newmark: NewmarkParams
    dt: float
    fine_factor: int
    gram_load_kg: float
    pitch_static: float = 0.0
    roll_static: float = 0.0
    mode: LulsMode = LulsMode.FLYING_SHOCK
    ramp: RampProfile | None = None
    slider_length: float = 1.0
    output_dofs: tuple[int, int, int, int] | None = None
    height_scale: float = HEIGHT_SCALE

    @classmethod
    def from_deck_values(cls, *, dofs_one_based, contact_rows, nb_1, nb_2, m_damp, k_damp, dt,
                         dtfac, f0, cp00, cr00_deck, luls_opt=0, ramp_table=None, xl=1.0,
                         output_dofs_one_based=None, file="dynluls.def") -> "SuspensionParams":
        """Build from the deck's suspension menu as read (1-based DOF numbers,
        ``contact_rows`` = [(cu, cd, status, gap_mm, preload_mN), ...],
        ``ramp_table`` = [(theta rad, z mm), ...], ``cr00_deck`` the deck's
        roll static angle, negated here)."""
        elems = []
        for k, row in enumerate(contact_rows):
            cu, cd, stat, dist, pl = row
            if int(stat) not in (0, 1):
                raise InputError(file, None, f"contact element {k + 1}: status must be 0 or 1, got {stat}",
                                 field="i_constat")
            elems.append(ContactElementSpec(int(cu) - 1, int(cd) - 1, int(stat) == 1, float(dist),
                                            float(pl)))
        ramp = None
        if ramp_table is not None and len(ramp_table):
            tab = np.asarray(ramp_table, dtype=float).reshape(-1, 2)
            ramp = RampProfile.from_table(tab[:, 0], tab[:, 1], file=file)
        out = None
        if output_dofs_one_based is not None:
            out = tuple(int(i) - 1 for i in output_dofs_one_based)
        return cls(dofs=SliderDofMap.from_one_based(*dofs_one_based), elements=tuple(elems),
                   newmark=NewmarkParams.from_deck(nb_1, nb_2, m_damp, k_damp), dt=float(dt),
                   fine_factor=int(dtfac), gram_load_kg=float(f0), pitch_static=float(cp00),
                   roll_static=-float(cr00_deck), mode=LulsMode(int(luls_opt)), ramp=ramp,
                   slider_length=float(xl), output_dofs=out)

    @property
    def fine_dt(self) -> float:
        """dtorig / f_dtfac (section 12.3)."""
        return self.dt / float(self.fine_factor)


@dataclass(frozen=True)
class SliderLoads:
    """Loads on the six slider DOFs (mN, mN*mm), section 9.5 step 1."""

    fx: float = 0.0
    fy: float = 0.0
    fz: float = 0.0
    m_roll: float = 0.0   # about x (rotx DOF)
    m_pitch: float = 0.0  # about y (roty DOF)
    m_yaw: float = 0.0    # about z (rotz DOF)


# ----------------------------------------------------------------------------
# states
# ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SuspensionState:
    """Committed suspension state at one time level.

    ``u, v, a``: all N augmented DOFs (multipliers scaled by ``ffac``);
    ``closed``: status of each contact element; ``ramp_on``: tab on the ramp;
    ``ramp_u, ramp_v, ramp_a``: the ramp target (mm), its velocity and
    acceleration (``f_ulul, f_vlul, f_alul``); ``ramp_dt``: the step over which ``ramp_v``
    was formed (None before the first solve).  Treat as immutable.
    """

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    closed: tuple[bool, ...]
    ramp_on: bool
    ramp_u: float
    ramp_v: float
    ramp_a: float
    ffac: float
    ramp_dt: float | None = None


@dataclass(frozen=True)
class TrialStep:
    """Result of one :meth:`SuspensionModel.solve` (not yet committed)."""

    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    ramp_u: float
    ramp_v: float
    ramp_a: float
    dt: float
    ffac: float
    fine: bool
    fldz: float         # F(uz), the RHS value logged in slider.dat (mN)
    zang: float         # u(rotz)
    zc_susp: float      # (u(uz) - zslider0) 1e-3 / h_m
    hx0_susp: float     # -(u(roty) - pslider0 + cp00) L / h_m
    hy_susp: float      # -(u(rotx) - rslider0 + cr00) L / h_m
    rhs: np.ndarray = field(repr=False, default=None)


@dataclass(frozen=True)
class StatusEvent:
    """A status change applied by :meth:`SuspensionModel.advance`."""

    kind: str        # "ramp" or "contact"
    index: int       # contact element index (0-based); -1 for the ramp
    closed: bool     # new status (True = closed / on the ramp)


@dataclass(frozen=True)
class StaticDeflection:
    """Static deflection under the gram load (section 9.2), mm and rad."""

    ztab0: float
    zslider0: float
    pslider0: float
    rslider0: float
    xslider0: float
    yslider0: float
    yawslider0: float
    u: np.ndarray                 # full solution (n + nocele)
    dimple_force: float           # dimple multiplier / f_fac (mN)
    gram_force: float             # the load on uz (mN)


@dataclass(frozen=True)
class InitialAttitude:
    """Input attitude for :meth:`SuspensionModel.initial_state` (section 9.3).

    zc, hx0, hy in units of h_m (air-bearing attitude variables); xdisp,
    ydisp in **mm** (the deck's m times 1e3); zang in rad.
    """

    zc: float
    hx0: float
    hy: float
    xdisp: float = 0.0
    ydisp: float = 0.0
    zang: float = 0.0


@dataclass(frozen=True)
class InitialState:
    state: SuspensionState
    zc: float
    hx0: float
    hy: float
