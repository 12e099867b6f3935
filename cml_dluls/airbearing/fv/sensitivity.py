"""Algorithmic stiffness of one finite-volume air-bearing time step.

The air-bearing force F and its moments about the leading-edge centre point,
M_x = F·x_F·L and M_y = F·y_F·L (N, N·m; x_F from the leading edge, y_F from the centre line,
docs/numerics.md §8.1), are linear in the pressure:
F = p0 L² Σ(P − 1)ΔxΔy, M_x = p0 L³ Σ(P − 1)·x·ΔxΔy, M_y = p0 L³ Σ(P − 1)(y − yl/2)ΔxΔy
over the integration nodes.  The pressure of a converged backward-Euler step solves
R(P; q) = 0 (docs/numerics.md §6.2-§6.4), the time term c·(H_new P − H_old P_old) included,
with q = (hmin, hx0, hy) the attitude of the new level.  Its derivative at fixed old level is

    dP/dq = −J⁻¹ ∂R/∂q,         J = ∂R/∂P at the converged P,

and d(F, M_x, M_y)/dq = g·dP/dq with g the integration weights (the pressure forces do not
depend on the clearance directly).  This is the algorithmic stiffness of the dissertation's
coupled Newton iteration (section 5.3, eq. 5.46) for the discrete equations the solver uses.

∂R/∂q: the clearance is affine in q (the plane of docs/numerics.md §3 at the nodes and face
mid-points; the floor does not depend on q), so each column is a central difference of the
residual along the exact clearance derivative (six residual assemblies, no solve).
J: the Newton solver's Jacobian assembled at the converged P; the linear systems reuse the
solver's last LU factors with iterative refinement against that Jacobian, and factor it afresh
(handing the factors back to the solver for its next call) when the refinement does not
contract.  The Couette shear, which depends on the clearance directly, is left out (it is
three orders of magnitude below the pressure force).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import scipy.sparse as sp

from ..forces import interior_index_maps
from ..types import Attitude, Clearance
from .clearance import film_clearance
from .solver_newton import NewtonSolver, assemble

__all__ = ["SensitivityWork", "clearance_derivatives", "force_weights",
           "transient_force_sensitivity", "DIFF_STEP", "REFINE_TOL", "MAX_REFINE"]

#: central-difference step of the residual along the clearance derivative (units of h_m)
DIFF_STEP = 1.0e-4
#: relative residual of the refined sensitivity solves
REFINE_TOL = 1.0e-8
#: refinement sweeps with the stale factors before a fresh factorisation
MAX_REFINE = 6

_FIELDS = ("h", "hyd", "hyu", "hxl", "hxr")


def clearance_derivatives(x, y, yl: float) -> list[dict]:
    """d(h, hyd, hyu, hxl, hxr)/d(hmin, hx0, hy): the plane of :func:`film_clearance` for
    unit attitudes (zero recess, no floor; the clearance is affine in the attitude)."""
    nx, ny = np.size(x), np.size(y)
    zero = np.zeros((nx, ny))
    faces = _ZeroFaces(zero)
    out = []
    for unit in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)):
        c = film_clearance(zero, faces, x, y, Attitude(*unit), yl)
        out.append({k: getattr(c, k) for k in _FIELDS})
    return out


@dataclass
class _ZeroFaces:
    hyd: np.ndarray
    hyu: np.ndarray = None
    eta: np.ndarray = None
    hxl: np.ndarray = None
    hxr: np.ndarray = None
    zta: np.ndarray = None

    def __post_init__(self):
        for k in ("hyu", "eta", "hxl", "hxr", "zta"):
            setattr(self, k, self.hyd)


def force_weights(x, y, yl: float, igp1: bool = False) -> np.ndarray:
    """(3, n) weights ΔxΔy·(1, x, y − yl/2) of the interior unknowns (row k + l·mx) in the
    force integration of :func:`~cml_dluls.airbearing.forces.abs_force`."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    (ic, im, ip), (jc, jm, jp) = interior_index_maps(x.size, y.size, igp1)
    dxdy = ((x[ip] - x[im]) / 2.0)[:, None] * ((y[jp] - y[jm]) / 2.0)[None, :]
    out = np.zeros((3, x.size, y.size))
    sel = np.ix_(ic, jc)
    out[0][sel] = dxdy
    out[1][sel] = dxdy * x[ic][:, None]
    out[2][sel] = dxdy * (y[jc] - 0.5 * yl)[None, :]
    return np.stack([w[1:-1, 1:-1].T.ravel() for w in out])


class SensitivityWork:
    """Per-grid work of :func:`transient_force_sensitivity`: clearance derivatives, force
    weights, residual and Jacobian buffers; ``factorisations`` counts fresh factorisations
    and ``refinements`` the refinement sweeps (statistics)."""

    def __init__(self, x, y, yl: float, igp1: bool = False):
        self.dclr = clearance_derivatives(x, y, yl)
        self.weights = force_weights(x, y, yl, igp1)
        n = (np.size(x) - 2) * (np.size(y) - 2)
        self.res_p = np.zeros(n)
        self.res_m = np.zeros(n)
        self.data = None
        self.factorisations = 0
        self.refinements = 0


def _shifted(clr: Clearance, d: dict, s: float) -> dict:
    return {k: getattr(clr, k) + s * d[k] for k in _FIELDS}


def _residual(ns: NewtonSolver, x, y, p, c: dict, clr: Clearance, bx, by, scheme, exp_limit,
              flow, sq, h_old, p_old, out) -> None:
    assemble(x, y, p, c["hyd"], c["hyu"], clr.eta, c["hxl"], c["hxr"], clr.zta, bx, by, scheme,
             exp_limit, flow, True, sq, c["h"], h_old, p_old, ns.slots, ns.data_picard, out,
             False, ns.work)


def transient_force_sensitivity(ns: NewtonSolver, work: SensitivityWork, x, y, p, clr: Clearance,
                                bx, by, scheme: int, exp_limit: bool, flow: tuple, sq: tuple,
                                h_old, p_old, *, fresh: bool = False,
                                step: float = DIFF_STEP) -> np.ndarray:
    """3×3 d(F/(p0 L²), M_x/(p0 L³), M_y/(p0 L³))/d(hmin, hx0, hy) of a converged step.

    ``p`` the converged pressure at clearance ``clr``; ``sq`` = (σ, Δt, ω0), ``h_old``,
    ``p_old`` the old level (as :meth:`~.reynolds.ReynoldsSolver.transient` passes them);
    ``fresh`` factors the Jacobian at ``p`` instead of refining with the solver's factors.
    Rows: dimensionless integrals Σ(P − 1)ΔxΔy·(1, x, y − yl/2) (multiply by p0 L², p0 L³,
    p0 L³ for N and N·m); columns: hmin, hx0, hy (units of h_m).
    """
    p = np.ascontiguousarray(p, dtype=float)
    h_old = np.ascontiguousarray(h_old, dtype=float)
    p_old = np.ascontiguousarray(p_old, dtype=float)
    bx = np.ascontiguousarray(bx, dtype=float)
    by = np.ascontiguousarray(by, dtype=float)
    n = ns.mx * ns.my
    rhs = np.empty((n, 3))
    for k, d in enumerate(work.dclr):
        _residual(ns, x, y, p, _shifted(clr, d, step), clr, bx, by, scheme, exp_limit, flow, sq,
                  h_old, p_old, work.res_p)
        _residual(ns, x, y, p, _shifted(clr, d, -step), clr, bx, by, scheme, exp_limit, flow, sq,
                  h_old, p_old, work.res_m)
        rhs[:, k] = -(work.res_p - work.res_m) / (2.0 * step)
    if work.data is None:
        work.data = np.zeros(ns.indices.size)
    base = {k: getattr(clr, k) for k in _FIELDS}
    assemble(x, y, p, base["hyd"], base["hyu"], clr.eta, base["hxl"], base["hxr"], clr.zta, bx,
             by, scheme, exp_limit, flow, True, sq, base["h"], h_old, p_old, ns.slots, work.data,
             work.res_p, True, ns.work)
    jac = sp.csc_matrix((work.data, ns.indices, ns.indptr), shape=(n, n))
    dp = _refined_solve(ns, work, jac, rhs, fresh)
    return work.weights @ dp


def _refined_solve(ns: NewtonSolver, work: SensitivityWork, jac, rhs: np.ndarray,
                   fresh: bool) -> np.ndarray:
    """J⁻¹·rhs: iterative refinement with the solver's factors, else a fresh factorisation
    (kept by the solver as its factors for the next call)."""
    lu: Optional[object] = None if fresh else ns.lu
    scale = max(float(np.max(np.abs(rhs))), 1e-300)
    if lu is not None:
        sol = lu.solve(rhs)
        prev = np.inf
        for _ in range(MAX_REFINE):
            r = rhs - jac @ sol
            err = float(np.max(np.abs(r))) / scale
            if err < REFINE_TOL:
                return sol
            if not np.isfinite(err) or err > 0.5 * prev:
                break
            prev = err
            work.refinements += 1
            sol = sol + lu.solve(r)
    work.factorisations += 1
    lu = ns.lu = None                 # the stale factors go before the new ones are made
    ns.lu = ns._factor(work.data)
    return ns.lu.solve(rhs)
