"""CML Air's air properties and slip (flow-factor) models.

docs/numerics.md §18.1 items 8-10 and §18.2.1 steps 1-2.

* Air (``mult.f90: setAlt``): with ``use_standard_air`` (run.dat default on, also at
  altitude 0) T = temperature + 273.15, p0 = 101325 ((288.16 - 0.0065 alt)/288.16)^5.256,
  mu = 1.458e-6 T^1.5 / (T + 110.4), lambda = R* T / (sqrt 2 pi d^2 N_A p0) with
  d = 3.65e-10 m; the run.dat air line is ignored.  Without it the run.dat p0,
  lambda, mu are used.
* Flow factor Q (relative to continuum; the conductance carries Q h^3).  run.dat
  model 3 means CML Air's Fukui-Kaneko *table* (code 5): three linearly spaced
  tables in z = d0 pn (0.01..1 step 1e-4, 1..100 step 0.01, 100..1e4 step 1),
  linear interpolation, the full FK formula outside.  First-order slip is
  t1 = 6 lambda (no 1.25 factor, unlike the dynamic code).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..flow_factors import FK_A, FK_B, fk_full_qn

__all__ = ["AirProperties", "cmlair_air", "CMLFlow", "flow_q", "flow_q_deriv"]

#: CML Air's double-precision pi (``setAlt``).
PI = 3.1415926535897932384626433832795
RSTAR = 8.31432
NA = 6.02213e23
MOLECULAR_DIAMETER = 3.65e-10
SUTHERLAND_B = 1.458e-6
SUTHERLAND_S = float(np.float32(110.4))   # single-precision literal in ``setAlt``
D0_NUM = 0.8862269254527


@dataclass(frozen=True)
class AirProperties:
    """Ambient pressure (Pa), mean free path (m) and viscosity (Pa s) of a solve."""

    p0: float
    mfp: float
    mu: float


def cmlair_air(run, altitude: float) -> AirProperties:
    """The air CML Air uses for a run.dat at ``altitude`` (m), ``setAlt``."""
    if run.use_standard_air:
        tk = 273.15 + run.temperature
        ttt = 288.16 + (-0.0065 * altitude)
        p0 = 1.01325e5 * (ttt / 288.16) ** 5.256
        mu = (SUTHERLAND_B * tk ** 1.5) / (tk + SUTHERLAND_S)
        mfp = (RSTAR * tk) / (math.sqrt(2.0) * PI * MOLECULAR_DIAMETER ** 2 * NA * p0)
        return AirProperties(p0, mfp, mu)
    return AirProperties(run.p0, run.mean_free_path, run.viscosity)


# ------------------------------------------------------------------ flow factor
#: table ranges of ``create_dbase``: (start, step) of the low, mid and high tables
_TABLES = ((0.01, 1.0e-4), (1.0, 0.01), (100.0, 1.0))
_Z_CEIL = 1.0e4


@njit(cache=True, error_model="numpy")
def _fk_q(pn, d0):
    return fk_full_qn(pn, d0, FK_A, FK_B) / pn


@njit(cache=True, error_model="numpy")
def _fk_table(zs, d0):
    out = np.empty(zs.size)
    for k in range(zs.size):
        out[k] = _fk_q(zs[k] / d0, d0)
    return out


@dataclass(frozen=True)
class CMLFlow:
    """CML Air slip model ``iqpo`` (after run.dat 3 -> 5) with its constants.

    ``al`` is the mean free path over hm.  :meth:`params` is the tuple the numba
    kernels take: (iqpo, t1, t2, t3, t4, d0, beta, gamma, table).
    """

    iqpo: int
    al: float
    d0: float
    t1: float = 0.0
    t2: float = 0.0
    t3: float = 0.0
    t4: float = 0.0
    slip_beta: float = 6.0
    slip_gamma: float = 6.0
    table: np.ndarray = field(default_factory=lambda: np.zeros((3, 1)), repr=False)

    @classmethod
    def from_run(cls, imodel: int, mfp: float, hm: float, slip_beta: float = 6.0,
                 slip_gamma: float = 6.0) -> "CMLFlow":
        iqpo = 5 if imodel == 3 else int(imodel)
        if iqpo not in (0, 1, 2, 4, 5, 6, 8, 11, 15, 22):
            raise ValueError(f"slip model {imodel} is not one CML Air knows")
        al = mfp / hm
        d0 = D0_NUM / al
        t1 = t2 = t3 = t4 = 0.0
        if iqpo in (1, 11):
            t1 = 6.0 * al
        elif iqpo in (2, 15, 22, 6, 8):
            t1 = 6.0 * al
            t2 = 6.0 * al * al
        elif iqpo == 5:
            t1 = 6.81971863421 * al
            t2 = 8.31137590768 * al * al
            t4 = -10.9086332458 * al ** 4
        table = np.zeros((3, 1))
        if iqpo == 5:
            n = int(round((1.0 - 0.01) / 1.0e-4)) + 3
            table = np.empty((3, n))
            for k, (z0, dz) in enumerate(_TABLES):
                zs = z0 + dz * np.arange(n)
                table[k] = _fk_table(zs, d0)
        return cls(iqpo, al, d0, t1, t2, t3, t4, float(slip_beta), float(slip_gamma), table)

    def params(self) -> tuple:
        return (int(self.iqpo), float(self.t1), float(self.t2), float(self.t3), float(self.t4),
                float(self.d0), float(self.slip_beta), float(self.slip_gamma), self.table)

    def q(self, pn) -> np.ndarray:
        """Vectorised Q(pn) (tests, diagnostics)."""
        pn = np.asarray(pn, dtype=float)
        out = np.array([flow_q_deriv(v, *self.params())[0] for v in pn.ravel()])
        return out.reshape(pn.shape)


@njit(cache=True, error_model="numpy")
def flow_q_deriv(pn, iqpo, t1, t2, t3, t4, d0, beta, gamma, table):
    """(Q, dQ/dpn) of CML Air's ``flow`` at the face argument ``pn = P h``."""
    if iqpo == 5:
        z = d0 * pn
        if z >= 0.01 and z <= _Z_CEIL:
            if z < 1.0:
                k, z0, dz = 0, 0.01, 1.0e-4
            elif z < 100.0:
                k, z0, dz = 1, 1.0, 0.01
            else:
                k, z0, dz = 2, 100.0, 1.0
            loc = int(np.floor((z - z0) / dz))
            z1 = z0 + dz * loc
            q1 = table[k, loc]
            q2 = table[k, loc + 1]
            slope = (q2 - q1) / dz
            return slope * (z - z1) + q1, slope * d0
        iqpo = 4
    if iqpo == 4:
        q = _fk_q(pn, d0)
        h = 1.0e-6 * abs(pn)
        return q, (_fk_q(pn + h, d0) - _fk_q(pn - h, d0)) / (2.0 * h)
    if iqpo == 0:
        return 1.0, 0.0
    if iqpo == 1:
        return 1.0 + t1 / pn, -t1 / (pn * pn)
    if iqpo == 11:
        c = 4.0 / 6.0 * t1
        return 1.0 + c / pn, -c / (pn * pn)
    if iqpo == 2:
        return 1.0 + t1 / pn + t2 / (pn * pn), -t1 / (pn * pn) - 2.0 * t2 / (pn * pn * pn)
    if iqpo == 15:
        c2 = 8.0 / 3.0 / 6.0 * t2
        return 1.0 + t1 / pn + c2 / (pn * pn), -t1 / (pn * pn) - 2.0 * c2 / (pn * pn * pn)
    if iqpo == 22:
        c1 = 4.0 / 6.0 * t1
        c2 = 0.5 * t2
        return 1.0 + c1 / pn + c2 / (pn * pn), -c1 / (pn * pn) - 2.0 * c2 / (pn * pn * pn)
    if iqpo == 8:
        c1 = beta / 6.0 * t1
        c2 = gamma / 6.0 * t2
        return 1.0 + c1 / pn + c2 / (pn * pn), -c1 / (pn * pn) - 2.0 * c2 / (pn * pn * pn)
    # iqpo == 6: pressure-gradient model
    c2 = 2.0 * t2
    return 1.0 + t1 / pn + c2 / (pn * pn), -t1 / (pn * pn) - 2.0 * c2 / (pn * pn * pn)


def flow_q(flow: CMLFlow, pn) -> np.ndarray:
    return flow.q(pn)
