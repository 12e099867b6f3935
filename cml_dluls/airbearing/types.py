"""Value types shared by the air-bearing interface and its solvers.

* :class:`Attitude` -- the slider attitude as the film sees it (docs/numerics.md §3);
* :class:`Clearance` -- node and face clearances of the film in the layout of
  :mod:`.fv.discretisation` (docs/numerics.md §4).

This module imports nothing of the package: :mod:`.interface`, :mod:`.fv` and :mod:`.fe`
import it.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

__all__ = ["Attitude", "Clearance"]


@dataclass(frozen=True)
class Attitude:
    """Air-bearing attitude (docs/numerics.md §3): ``hmin`` nominal spacing at the
    trailing-edge centre, ``hx0`` = −pitch·L/h_m, ``hy`` = internal roll·L/h_m (all in
    units of h_m)."""

    hmin: float
    hx0: float
    hy: float

    @classmethod
    def from_physical(cls, fh: float, pitch: float, roll_idema: float, xl: float,
                      hm: float = 1.0e-8) -> "Attitude":
        """From nominal FH (m), pitch (rad) and IDEMA roll (rad)."""
        return cls(fh / hm, -pitch * xl / hm, -roll_idema * xl / hm)

    def zc(self, xg: float) -> float:
        """Spacing at the pivot x = xg on the centre line."""
        return self.hmin - self.hx0 * (1.0 - xg)


@dataclass
class Clearance:
    """Node and face clearances (units of h_m) in the legacy layout (0-based, (nx, ny)).

    ``h`` nodes; ``hyd``/``hyu``/``eta`` west faces (min, max height, fraction at the min);
    ``hxl``/``hxr``/``zta`` south faces.  ``crash`` is set when an interior node or face
    height is ≤ 0 (docs/numerics.md §4.5), ``crash_at`` the (i, j) of the last offending
    CV (0-based).
    """

    h: np.ndarray
    hyd: np.ndarray
    hyu: np.ndarray
    eta: np.ndarray
    hxl: np.ndarray
    hxr: np.ndarray
    zta: np.ndarray
    crash: bool = False
    crash_at: Optional[tuple] = None

    def copy(self) -> "Clearance":
        return Clearance(self.h.copy(), self.hyd.copy(), self.hyu.copy(), self.eta.copy(),
                         self.hxl.copy(), self.hxr.copy(), self.zta.copy(), self.crash,
                         self.crash_at)
