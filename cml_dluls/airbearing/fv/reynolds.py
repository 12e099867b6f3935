"""Steady and transient entry points of the finite-volume Reynolds solver (docs/numerics.md §6).

Everything here takes plain arrays (see :mod:`.discretisation` for the layout):
grid ``x[nx]``, ``y[ny]`` (units of L), a :class:`Clearance` (node and face
clearances in units of h_m), nodal bearing numbers, the previous pressure; it returns
the new pressure.  Two linear solvers give the same discrete solution:

* ``"legacy"`` -- the legacy Picard + ADI/block-correction + additive-correction
  multigrid with the legacy counts and stopping rules (:mod:`.solver_legacy`); the
  default where the profile has ``reynolds_legacy_iteration``;
* ``"newton"`` (the default otherwise) -- Newton's method with a sparse
  direct solve (:mod:`.solver_newton`), converged to ``akmax * newton_tol_factor`` in
  the legacy norm; faster than the legacy iteration on TFC3 (steady 0.6-0.75x the CPU
  time at 194², transient calls ~0.55x at 66²-98², see benchmarks/bench_steady_fv.py).

The legacy iterate stops at residual ``akmax``, so the two agree to O(akmax).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ...profiles import CORRECTED, NumericsProfile
from ..flow_factors import FlowModel
from ..types import Clearance
from .discretisation import Coefficients, coefficients, residual_norm
from .solver_legacy import make_levels, reyneq_legacy, sweep_factor_arrays, sweep_work
from .solver_newton import NewtonSolver

SOLVERS = ("newton", "legacy")


@dataclass(frozen=True)
class ReynoldsSettings:
    """Solution control: flow model, ``idisc`` scheme, ``akmax`` and the solver."""

    flow: FlowModel
    idisc: int = 1
    akmax: float = 1.0e-6
    #: "newton", "legacy", or None = by profile (:meth:`default_solver`)
    solver: Optional[str] = None
    profile: NumericsProfile = CORRECTED
    #: the Newton solver stops at akmax * newton_tol_factor (legacy norm)
    newton_tol_factor: float = 1.0e-2

    def __post_init__(self):
        if self.solver is None:
            object.__setattr__(self, "solver", self.default_solver(self.profile))
        if self.solver not in SOLVERS:
            raise ValueError(f"unknown Reynolds solver {self.solver!r} ({', '.join(SOLVERS)})")

    @staticmethod
    def default_solver(profile: NumericsProfile) -> str:
        """The solver a profile uses unless one is named: the legacy iteration with
        ``reynolds_legacy_iteration`` (only its O(akmax) iterate reproduces legacy outputs
        beyond O(akmax)), Newton otherwise."""
        return "legacy" if profile.reynolds_legacy_iteration else "newton"

    @property
    def scheme(self) -> int:
        """``idisc`` as used: values outside 1..5 are reset to 1 (``init.f``)."""
        return self.idisc if 1 <= self.idisc <= 5 else 1

    @property
    def exp_limit(self) -> bool:
        """Exponential scheme at Pe = 0: the limit A = 1, or the legacy's 0/0 (NaN) with
        ``exponential_scheme_pe0_nan`` (docs/numerics.md, switch ``exponential_scheme_pe0_nan``)."""
        return not self.profile.exponential_scheme_pe0_nan

    @property
    def clip(self) -> bool:
        """The legacy iteration's P < 0 -> 0.05 clip after the V-cycle
        (docs/numerics.md, switch ``reynolds_clip_post_multigrid``).  A profile whose
        time loop does not use the legacy iteration (no ``reynolds_legacy_iteration``)
        runs it only as the legacy algorithm as a whole (the adaptive-grid pre-processing,
        or a solver named explicitly), clip included; with ``reynolds_legacy_iteration``
        the clip switch decides."""
        return self.profile.reynolds_clip_post_multigrid or not self.profile.reynolds_legacy_iteration


@dataclass
class ReynoldsResult:
    p: np.ndarray
    residual: float
    iterations: int
    inner: int = 0
    solver: str = "newton"


@dataclass
class _Workspace:
    nx: int
    ny: int
    coeffs: Coefficients = field(init=False)
    levels: tuple = field(init=False)
    newton: Optional[NewtonSolver] = field(init=False, default=None)

    def __post_init__(self):
        self.coeffs = Coefficients(self.nx, self.ny)
        self.levels = ()

    def legacy_levels(self):
        if not self.levels:
            self.levels = make_levels(self.nx, self.ny)
            self.sweep_work = sweep_work(self.nx, self.ny)
            self.fine_factors = sweep_factor_arrays(self.nx, self.ny)
        return self.levels

    def newton_solver(self):
        if self.newton is None:
            self.newton = NewtonSolver(self.nx, self.ny)
        return self.newton


class ReynoldsSolver:
    """Holds the work arrays for one grid; :meth:`steady` and :meth:`transient` calls."""

    def __init__(self, x: np.ndarray, y: np.ndarray, settings: ReynoldsSettings):
        self.x = np.ascontiguousarray(x, dtype=float)
        self.y = np.ascontiguousarray(y, dtype=float)
        if (self.y.size > self.x.size and settings.solver == "legacy"
                and settings.profile.reynolds_ny_le_nx):
            # the legacy work arrays sized by nx serve the y lines (switch reynolds_ny_le_nx)
            raise ValueError("the legacy Reynolds solver requires ny <= nx")
        self.settings = settings
        self._ws = _Workspace(self.x.size, self.y.size)

    def newton_solver(self) -> NewtonSolver:
        """The grid's Newton solver (its Jacobian pattern, work arrays and last factors)."""
        return self._ws.newton_solver()

    # ------------------------------------------------------------------
    def _run(self, clr: Clearance, bx, by, p_start, transient, sq, h_old, p_old,
             solver: Optional[str] = None) -> ReynoldsResult:
        s = self.settings
        solver = solver or s.solver
        p = np.array(p_start, dtype=float, order="C", copy=True)
        flow = s.flow.params()
        h_old = clr.h if h_old is None else np.ascontiguousarray(h_old, dtype=float)
        p_old = p if p_old is None else np.ascontiguousarray(p_old, dtype=float)
        bx = np.ascontiguousarray(bx, dtype=float)
        by = np.ascontiguousarray(by, dtype=float)
        common = (self.x, self.y, p, clr.hyd, clr.hyu, clr.eta, clr.hxl, clr.hxr, clr.zta,
                  bx, by, s.scheme, s.exp_limit, flow, transient, sq, clr.h, h_old,
                  p_old)
        if solver == "legacy":
            c = self._ws.coeffs
            ak, nre, inner = reyneq_legacy(*common, float(s.akmax), s.clip, self._ws.legacy_levels(),
                                           *c.arrays(), c.face_work(), self._ws.sweep_work,
                                           *self._ws.fine_factors)
            return ReynoldsResult(p, float(ak), int(nre), int(inner), "legacy")
        stats = self._ws.newton_solver().solve(*common, s.akmax * s.newton_tol_factor)
        return ReynoldsResult(p, stats.residual, stats.iterations, stats.picard_steps, "newton")

    def steady(self, clr: Clearance, bx, by, p_guess=None, solver=None) -> ReynoldsResult:
        """Steady solve (``reyneq(1)``): no squeeze term, P = 1 on the boundary.

        ``p_guess`` (nx, ny) is the starting iterate (default ambient, P = 1); its
        boundary values are the boundary condition.
        """
        if p_guess is None:
            p_guess = np.ones((self.x.size, self.y.size))
        return self._run(clr, bx, by, p_guess, False, (0.0, 1.0, 1.0), None, None, solver)

    def transient(self, clr: Clearance, bx, by, h_old, p_old, dt: float, sigma: float,
                  omega0: float, p_guess=None, solver=None) -> ReynoldsResult:
        """One backward-Euler step (``reyneq(0)``) from the accepted level (h_old, p_old).

        ``sigma`` is the squeeze number 12μω0L²/(p0h_m²) and ``omega0`` the reference disk
        speed (they enter as σ/(Δt ω0), §6.4); ``p_guess`` defaults to ``p_old`` (the
        legacy starts from the previous iterate).
        """
        if p_guess is None:
            p_guess = p_old
        sq = (float(sigma), float(dt), float(omega0))
        return self._run(clr, bx, by, p_guess, True, sq, h_old, p_old, solver)

    def _fill_coefficients(self, c: Coefficients, clr: Clearance, bx, by, p, h_old, p_old,
                           dt, sigma, omega0) -> np.ndarray:
        """Coefficients at ``p`` into ``c`` (transient when ``dt`` is given); returns ``p``
        as the contiguous array the coefficients were evaluated at."""
        s = self.settings
        transient = dt is not None
        sq = (float(sigma), float(dt), float(omega0)) if transient else (0.0, 1.0, 1.0)
        p = np.ascontiguousarray(p, dtype=float)
        h_old = clr.h if h_old is None else np.ascontiguousarray(h_old, dtype=float)
        p_old = p if p_old is None else np.ascontiguousarray(p_old, dtype=float)
        coefficients(self.x, self.y, p, clr.hyd, clr.hyu, clr.eta, clr.hxl, clr.hxr, clr.zta,
                     np.ascontiguousarray(bx, float), np.ascontiguousarray(by, float),
                     s.scheme, s.exp_limit, s.flow.params(), transient, sq, clr.h,
                     h_old, p_old, *c.arrays(), c.face_work())
        return p

    def residual(self, clr: Clearance, bx, by, p, h_old=None, p_old=None, dt=None,
                 sigma=0.0, omega0=1.0) -> float:
        """Legacy residual norm of ``p`` (coefficients evaluated at ``p``)."""
        c = self._ws.coeffs
        p = self._fill_coefficients(c, clr, bx, by, p, h_old, p_old, dt, sigma, omega0)
        return float(residual_norm(*c.arrays(), p))

    def coefficient_arrays(self, clr: Clearance, bx, by, p, h_old=None, p_old=None, dt=None,
                           sigma=0.0, omega0=1.0) -> Coefficients:
        """Fresh coefficient arrays at ``p`` (for checks and post-processing)."""
        c = Coefficients(self.x.size, self.y.size)
        self._fill_coefficients(c, clr, bx, by, p, h_old, p_old, dt, sigma, omega0)
        return c


def solve_steady(x, y, clr: Clearance, bx, by, settings: ReynoldsSettings,
                 p_guess=None) -> ReynoldsResult:
    """Functional form of :meth:`ReynoldsSolver.steady`."""
    return ReynoldsSolver(x, y, settings).steady(clr, bx, by, p_guess)


def solve_transient(x, y, clr: Clearance, bx, by, h_old, p_old, dt, sigma, omega0,
                    settings: ReynoldsSettings, p_guess=None) -> ReynoldsResult:
    """Functional form of :meth:`ReynoldsSolver.transient`."""
    return ReynoldsSolver(x, y, settings).transient(clr, bx, by, h_old, p_old, dt, sigma,
                                                    omega0, p_guess)
