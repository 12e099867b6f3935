"""Result records of a steady flying-attitude solve, shared by every steady solver.

:class:`SteadyState` is what ``cml-dluls steady`` prints and ``cml_dluls.steady``
returns, whichever problem produced it (the CML Air problem on the finite-volume or the
FE air bearing, or a dynamics deck balanced against its suspension).  The stiffness is
carried in CML Air's ``result.dat`` layout (:func:`cmlair_stiffness`) and in SI units
(:func:`stiffness_si`).  This module imports no solver, so the solvers and the command
layer all depend on it and not on each other.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SteadyState", "cmlair_stiffness", "stiffness_si"]


@dataclass
class SteadyState:
    """Result of a steady solve (SI units, CML Air's reporting sign conventions).

    ``fh_tec_m``: nominal fly height of the zero-recess plane at the trailing-edge
    centre (CML Air's NOMINAL HM); ``pitch_rad``, ``roll_rad`` (CML Air: pitch =
    -hx0 hm/L, roll = hy hm/L, positive roll = outer edge closer to the disk);
    ``min_clearance_m`` and its location ``min_x_m``, ``min_y_m`` (from the leading
    edge / the inner edge); forces in N (``force_*``) and the load-balance error;
    ``stiffness``: 3x3 in CML Air's result.dat layout (rows load g, pitch torque uN m,
    roll torque uN m; columns height nm, pitch urad, roll urad; positive height
    displacement reduces the gap) and ``stiffness_si`` (N/m, N m/rad); ``grid``:
    nx, ny, adaptive flag; ``x``, ``y`` (normalised), ``p`` = p/p0 on the grid.
    """

    fh_tec_m: float
    pitch_rad: float
    roll_rad: float
    min_clearance_m: float
    min_x_m: float
    min_y_m: float
    force_pos_n: float
    force_neg_n: float
    force_imf_n: float
    shear_x_n: float
    shear_y_n: float
    error: float
    stiffness: np.ndarray
    stiffness_si: np.ndarray
    grid: dict
    iterations: int
    reynolds_residual: float
    source: str
    x: np.ndarray = field(repr=False, default=None)
    y: np.ndarray = field(repr=False, default=None)
    p: np.ndarray = field(repr=False, default=None)
    poi: list = field(default_factory=list)

    def as_json(self) -> dict:
        """The ``--json`` object of ``cml-dluls steady`` (docs/cli.md)."""
        return {
            "fh_tec_m": self.fh_tec_m,
            "min_clearance_m": self.min_clearance_m,
            "min_x_m": self.min_x_m,
            "min_y_m": self.min_y_m,
            "pitch_rad": self.pitch_rad,
            "roll_rad": self.roll_rad,
            "force_pos_n": self.force_pos_n,
            "force_neg_n": self.force_neg_n,
            "force_imf_n": self.force_imf_n,
            "shear_x_n": self.shear_x_n,
            "shear_y_n": self.shear_y_n,
            "stiffness": {
                "cmlair_units": [[float(v) for v in row] for row in self.stiffness],
                "rows": ["load_g", "pitch_torque_uNm", "roll_torque_uNm"],
                "cols": ["height_nm", "pitch_urad", "roll_urad"],
                "si": [[float(v) for v in row] for row in self.stiffness_si],
            },
            "grid": self.grid,
            "iterations": self.iterations,
            "error": self.error,
            "reynolds_residual": self.reynolds_residual,
            "poi": self.poi,
            "source": self.source,
        }


def cmlair_stiffness(jac, xl, hm, xf0, yf0):
    """CML Air's stiffness matrix (``misc.f90: stiffness``) from d(f, xf, yf)/dtheta."""
    s = np.empty((3, 3))
    j = jac
    s[0, 0] = -j[0, 0] * 1.0e-6 / hm
    s[0, 1] = -(j[0, 1] + (0.5 - xf0) * j[0, 0]) * 1.0e-3 * xl / hm
    s[0, 2] = (j[0, 2] + yf0 * j[0, 0]) * 1.0e-3 * xl / hm
    for r in (1, 2):
        s[r, 0] = -j[r, 0] * 1.0e-3 * xl / hm * 9.81
        s[r, 1] = -(j[r, 1] + (0.5 - xf0) * j[r, 0]) * xl * xl / hm * 9.81
        s[r, 2] = (j[r, 2] + yf0 * j[r, 0]) * xl * xl / hm * 9.81
    return s


def stiffness_si(s):
    """CML Air units -> SI: load g/nm -> N/m, g/urad -> N/rad, uN m/nm -> N m/m, ..."""
    out = np.array(s, dtype=float)
    out[0, 0] *= 1e-3 * 9.81 / 1e-9
    out[0, 1:] *= 1e-3 * 9.81 / 1e-6
    out[1:, 0] *= 1e-6 / 1e-9
    out[1:, 1:] *= 1e-6 / 1e-6
    return out
