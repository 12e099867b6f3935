"""Steady air-bearing forces of the real TFC3 slider against the legacy's t = 0 row of
``wload.dat`` (force, centre, positive/negative parts and their centres).

The t = 0 row is the steady Reynolds solution at the deck's initial attitude on the
final grid (legacy-numerics.md §12.1, §5.4 step 10): with ``iadapt = 1`` the legacy
solves on the snapped sectioned grid, adapts once, and solves again on the new grid
starting from the interpolated pressure; with ``ioldgrid = 1, iadapt = 0`` it solves on
x.dat/y.dat from P = 1.  Running the same sequence with the ``legacy`` solver follows the
legacy iteration path, so the row is reproduced to the 9 digits of the file; the Newton
solver converges to the exact discrete solution, which differs from the legacy's
iterate (stopped at R < akmax) by O(akmax) in the pressure.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import LEGACY_CASES, ORACLE
from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings
from cml_dluls.geometry.grid import GridControls, build_grid, grid_from_saved, snap_controls
from cml_dluls.geometry.rails import prepare_geometry, rail_vertices
from cml_dluls.geometry.recess import face_recesses, node_recess
from cml_dluls.io.deck import read_dynluls_def
from cml_dluls.io.grid_files import read_saved_grid
from cml_dluls.io.rail import read_rail
from cml_dluls.profiles import LEGACY

HM = 1.0e-8
TWOPI = 8.0 * math.atan(1.0)


class Case:
    """The handful of deck values the steady air bearing needs, converted as initws does."""

    def __init__(self, folder):
        self.folder = folder
        d = read_dynluls_def(folder / "dynluls.def")
        pr, ac, ini, sol, air = d.problem, d.actuator, d.initial, d.solution, d.air
        assert abs(pr.halt) <= 1.0                     # deck air values (§2.3)
        self.deck = d
        self.xl, self.yl, self.xg, self.zg = pr.xl, pr.yl, pr.xg, pr.zg
        self.geom = prepare_geometry(read_rail(folder / "rail.dat"), xl=pr.xl, yl=pr.yl,
                                     profile=LEGACY)
        ske = TWOPI * (-ac.skeID) / 360.0
        self.cond = BearingConditions(
            omega=TWOPI * pr.rpm / 60.0, ra=pr.ra, ske=ske, xg=pr.xg, yl=pr.yl, xl=pr.xl,
            amu=air.amu0, p0=air.p00, hm=HM, iact=ac.iact, xact=ac.xact, dact=ac.dact,
            vact=ac.vact, ra_init=pr.ra, ske_init=ske, ra_if=pr.ra_if, ra_of=pr.ra_of)
        self.settings = ReynoldsSettings(FlowModel.from_mean_free_path(sol.iqpo, air.al0, HM),
                                         idisc=sol.idisc, akmax=sol.akmax, solver="legacy",
                                         profile=LEGACY)
        # §3: hmin = hm/1e-8, hx0 = -hp L/hm, hy = hs L/hm with hs = -hsID
        self.attitude = Attitude(ini.hm / HM, -ini.hp * pr.xl / HM, -ini.hsID * pr.xl / HM)

    def bearing(self, x, y, solver="legacy", igp1=False):
        settings = ReynoldsSettings(self.settings.flow, self.settings.idisc,
                                    self.settings.akmax, solver, LEGACY)
        return FVAirBearing(x, y, node_recess(self.geom, x, y), face_recesses(self.geom, x, y),
                            self.cond, settings, zg=self.zg, igp1=igp1)

    def t0_state(self, solver="legacy"):
        g = self.deck.grid
        controls = GridControls.from_deck(_GridDeck(g, self.xl, self.yl), xt=self.geom.xt)
        ctrl = snap_controls(rail_vertices(self.geom), self.yl, self.geom.xt)
        old = None
        if g.ioldgrid == 1:
            old = grid_from_saved(read_saved_grid(self.folder, g.nx, g.ny), g.nx, g.ny, LEGACY)

        def solve(grid, p0):
            return self.bearing(grid.x, grid.y, solver).solve_steady(self.attitude, p0).p

        b = build_grid(controls, ctrl, solve, old=old, profile=LEGACY)
        ab = self.bearing(b.grid.x, b.grid.y, solver, igp1=bool(b.grid.igp1))
        return b, ab, ab.solve_steady(self.attitude, b.pressure_guess)


class _GridDeck:
    def __init__(self, g, xl, yl):
        self.__dict__.update(vars(g))
        self.xl, self.yl = xl, yl


FAST_CASES = [ORACLE / "flying", ORACLE / "shock-steady"]
SLOW_CASES = [ORACLE / "steady-98", ORACLE / "unload-liftoff", LEGACY_CASES / "flying"]


def wload_t0(folder):
    return np.loadtxt(folder / "expected-legacy" / "wload.dat", max_rows=1)[1:]


def check_case(folder):
    case = Case(folder)
    b, ab, st = case.t0_state("legacy")
    xe = np.loadtxt(folder / "expected-legacy" / "x.dat")
    assert np.abs(b.grid.x - xe).max() < 1e-8            # same grid as the legacy run
    got = np.array(st.forces.wload_row())
    want = wload_t0(folder)
    # f, centres and parts to the 9 significant digits of wload.dat (E16.9)
    np.testing.assert_allclose(got, want, rtol=2e-8, atol=0)
    return case, b, st


@pytest.mark.parametrize("folder", FAST_CASES, ids=lambda p: p.name)
def test_t0_abs_force_matches_wload(folder):
    check_case(folder)


@pytest.mark.slow
@pytest.mark.parametrize("folder", SLOW_CASES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_t0_abs_force_matches_wload_more_cases(folder):
    check_case(folder)


def test_newton_solver_agrees_with_legacy_on_tfc3():
    """The fast solver on the same (legacy) grid: same forces to O(akmax) effects."""
    case, b, st = check_case(ORACLE / "flying")
    ab = case.bearing(b.grid.x, b.grid.y, "newton")
    new = ab.solve_steady(case.attitude, b.pressure_guess)
    assert new.residual < case.settings.akmax
    f_leg, f_new = st.forces, new.forces
    assert f_new.f == pytest.approx(f_leg.f, rel=1e-4)
    assert f_new.xf == pytest.approx(f_leg.xf, rel=1e-4)
    assert f_new.fp == pytest.approx(f_leg.fp, rel=1e-4)
    assert f_new.fn == pytest.approx(f_leg.fn, rel=1e-4)
    # the pressure fields differ by O(akmax)-converged iteration error only
    assert np.abs(new.p - st.p).max() < 1e-3 * st.p.max()


def test_first_transient_step_matches_wload():
    """Step 1 of the flying case: the attitude does not move (v0 = 0), the coupling loop
    ends after one ``reyneq(0)`` from the t = 0 state, and the legacy iterate changes the
    forces in the 7th digit (the t = 1e-7 row differs from t = 0 by up to 1e-6).  One
    transient call with the legacy solver reproduces that row to the file's digits."""
    case = Case(ORACLE / "flying")
    _, ab, st = case.t0_state("legacy")
    rows = np.loadtxt(ORACLE / "flying" / "expected-legacy" / "wload.dat", max_rows=2)
    assert np.abs(rows[1, 1:] / rows[0, 1:] - 1).max() > 5e-7      # the step is visible
    s1 = ab.step(case.attitude, case.deck.problem.dt, st)
    np.testing.assert_allclose(np.array(s1.forces.wload_row()), rows[1, 1:], rtol=2e-8, atol=0)
