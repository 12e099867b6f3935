"""Bearing numbers from disk speed, radius, skew and actuator motion, and the squeeze
number (docs/numerics.md §7.1, §2.2).

``reynolds.f: calc_bearing_number``: the local disk-relative velocity of every node
(rigid rotation of the disk about its centre, seen from the slider, plus the
actuator-induced slider velocity for the in-line rotary actuator ``iact = 1``),
turned into Λx = 6μu_xL/(p0h_m²), Λy = 6μu_yL/(p0h_m²).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import NumericalError


@dataclass(frozen=True)
class BearingConditions:
    """Operating point entering the bearing numbers (SI; angles in rad, internal sign).

    ``ske`` is the internal skew (= −IDEMA skew, §3); ``xg`` the dimensionless pivot x;
    ``yl`` the dimensionless width W/L; ``xl`` the slider length (m).  For ``iact = 1``
    the radius and skew follow from the actuator angle ``dact`` and the reference
    ``ra_init``, ``ske_init`` (the inputs ``ra``, ``ske`` are then ignored).
    """

    omega: float
    ra: float
    ske: float
    xg: float
    yl: float
    xl: float
    amu: float
    p0: float
    hm: float = 1.0e-8
    iact: int = 0
    xact: float = 0.0
    dact: float = 0.0
    vact: float = 0.0
    ra_init: Optional[float] = None
    ske_init: Optional[float] = None
    ra_if: float = -math.inf
    ra_of: float = math.inf


@dataclass(frozen=True)
class BearingNumbers:
    """Nodal bearing numbers (nx, ny) and the radius/skew they were computed with.

    ``skeeft`` (effective skew) is only computed by the legacy for ``iact = 1``;
    it is None otherwise (the caller keeps its previous value).
    """

    bx: np.ndarray
    by: np.ndarray
    ra: float
    ske: float
    skeeft: Optional[float]


def calc_bearing_number(x: np.ndarray, y: np.ndarray, c: BearingConditions) -> BearingNumbers:
    """Λx, Λy at every node (§7.1).

    Velocities: x_s = (xg − x)L, y_c = (yl/2 − y)L (centre line, not yg);
    u_x = ω(ra cos ske − y_c) − u_ax, u_y = ω(ra sin ske + x_s) + u_ay with the actuator
    velocity u_ax = vact·xact·sin(ske_init), u_ay = vact·xact·cos(ske_init) (the reference
    skew, as the legacy has it).  Raises :class:`NumericalError` when the actuator puts
    the slider outside [ra_if, ra_of] (the legacy stops with the same message).
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ra, ske = c.ra, c.ske
    uax = uay = 0.0
    skeeft = None
    if c.iact == 1:
        ra_init = c.ra if c.ra_init is None else c.ra_init
        ske_init = c.ske if c.ske_init is None else c.ske_init
        dex = c.xact * math.sin(c.dact + ske_init)
        dey = c.xact * (math.cos(ske_init) - math.cos(c.dact + ske_init))
        raref = ra_init + c.xact * math.sin(ske_init)
        ske = math.atan(dey / (raref - dex)) + c.dact + ske_init
        ra = math.sqrt(dey * dey + (raref - dex) * (raref - dex))
        if ra < c.ra_if:
            raise NumericalError("Radial Location < Inner flyable radius")
        if ra > c.ra_of:
            raise NumericalError("Radial Location > Outer flyable radius")
        uax = c.vact * c.xact * math.sin(ske_init)
        uay = c.vact * c.xact * math.cos(ske_init)
    ssk = math.sin(ske)
    csk = math.cos(ske)
    xs0 = (c.xg - x) * c.xl
    yc0 = (0.5 * c.yl - y) * c.xl
    ux = c.omega * (ra * csk - yc0[None, :]) - uax
    uy = c.omega * (ra * ssk + xs0[:, None]) + uay
    ux = np.broadcast_to(ux, (x.size, y.size))
    uy = np.broadcast_to(uy, (x.size, y.size))
    scale_den = c.p0 * c.hm * c.hm
    bx = 6.0 * c.amu * ux * c.xl / scale_den
    by = 6.0 * c.amu * uy * c.xl / scale_den
    if c.iact == 1:
        skeeft = math.atan2(c.omega * ra * ssk + uay, c.omega * ra * csk - uax)
    return BearingNumbers(np.ascontiguousarray(bx), np.ascontiguousarray(by), ra, ske, skeeft)


def squeeze_number(amu: float, omega0: float, xl: float, p0: float, hm: float = 1.0e-8) -> float:
    """σ = 12 μ ω0 L² / (p0 h_m²) (§2.2)."""
    return 12.0 * amu * omega0 * xl * xl / (p0 * hm * hm)
