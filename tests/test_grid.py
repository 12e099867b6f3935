"""Tests of the air-bearing grid (legacy-numerics.md section 5, 13, 16 items 19-21).

Expected values are worked out by hand from the spec's rules (in the comments)
or read from the oracle's legacy outputs.
"""
from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from conftest import LEGACY_CASES, ORACLE
from cml_dluls.errors import InputError
from cml_dluls.geometry.adaptive import (adapt_axis, adaptive_grid, gradient_density, interp1,
                                         interp2, uniform_samples)
from cml_dluls.geometry.grid import (Grid, GridControls, build_grid, controls_from_geometry,
                                     grid_from_saved, grid_size, old_grid, round_grid_size,
                                     sectioned_axis, sectioned_grid, snap_axis, snap_controls,
                                     snap_grid, sort_dedup)
from cml_dluls.io.deck import read_deck
from cml_dluls.io.grid_files import read_saved_grid
from cml_dluls.profiles import CORRECTED, LEGACY

ALL_CASES = sorted(p for p in list(ORACLE.iterdir()) + list(LEGACY_CASES.iterdir())
                   if (p / "expected-legacy" / "x.dat").is_file())


# ---------------------------------------------------------------- test helpers
def case_deck(case):
    return read_deck(case)


def case_geometry(case, yl, xl, profile=LEGACY):
    from cml_dluls.geometry.rails import prepare_geometry
    from cml_dluls.io.rail import read_rail

    return prepare_geometry(read_rail(case / "rail.dat"), xl=xl, yl=yl, profile=profile)


def case_controls(case):
    deck = case_deck(case)
    geom = case_geometry(case, deck.problem.yl, deck.problem.xl)
    c = GridControls.from_deck(deck, xt=geom.xt)
    return c, controls_from_geometry(geom, yl=c.yl)


def steady_solver_for(case, profile=LEGACY):
    """The legacy pre-processing steady solve (reyneq(1) at t = 0 for the deck attitude),
    assembled from the FV solver, the recess kernels and the bearing numbers; the
    conversions are those of init.f: initws (legacy-numerics 2, 3)."""
    from cml_dluls.airbearing.bearing import BearingConditions, calc_bearing_number
    from cml_dluls.airbearing.flow_factors import FlowModel
    from cml_dluls.airbearing.fv.reynolds import Clearance, ReynoldsSettings, ReynoldsSolver
    from cml_dluls.geometry.recess import add_attitude, face_recesses, node_recess

    d = case_deck(case)
    pr, ini = d.problem, d.initial
    assert abs(pr.halt) <= 1          # sea level: p0, mfp, viscosity as given
    geom = case_geometry(case, pr.yl, pr.xl, profile)
    hm = 1.0e-8
    hmin, hx0, hy = ini.hm / 1.0e-08, -ini.hp * pr.xl / hm, -ini.hsID * pr.xl / hm
    twopi = 8.0 * math.atan(1.0)
    ac = d.actuator
    bc = BearingConditions(omega=twopi * pr.rpm / 60.0, ra=pr.ra,
                           ske=twopi * (-ac.skeID) / 360.0, xg=pr.xg, yl=pr.yl,
                           xl=pr.xl, amu=d.air.amu0, p0=d.air.p00, hm=hm, iact=ac.iact,
                           xact=ac.xact, dact=ac.dact, vact=ac.vact, ra_if=pr.ra_if,
                           ra_of=pr.ra_of)
    settings = ReynoldsSettings(flow=FlowModel.from_mean_free_path(d.solution.iqpo, d.air.al0, hm),
                                idisc=d.solution.idisc, akmax=d.solution.akmax, solver="legacy",
                                profile=profile)
    yl = pr.yl
    calls = []

    def solve(grid, p0):
        node = node_recess(geom, grid.x, grid.y)
        faces = face_recesses(geom, grid.x, grid.y)
        sp = add_attitude(node, faces, grid.x, grid.y, yl, hmin, hx0, hy)
        clr = Clearance(sp.hnew, sp.hydnew, sp.hyunew, faces.eta, sp.hxlnew, sp.hxrnew,
                        faces.zta)
        bn = calc_bearing_number(grid.x, grid.y, bc)
        res = ReynoldsSolver(grid.x, grid.y, settings).steady(clr, bn.bx, bn.by, p0)
        calls.append(res)
        return res.p

    solve.calls = calls
    return solve


# ---------------------------------------------------------------- 5.1 size rules
@pytest.mark.parametrize("n, expected", [
    (66, 66), (98, 98), (34, 34), (18, 34), (10, 34), (0, 34),
    (64, 66),   # 62/16 = 3.875 -> 4
    (57, 50),   # 55/16 = 3.4375 -> 3
    (58, 66),   # 56/16 = 3.5 -> 4 (halves away from zero)
    (42, 50),   # 40/16 = 2.5 -> 3
    (1010, 1010),
])
def test_round_grid_size(n, expected):
    assert round_grid_size(n) == expected


def test_grid_size_warns_when_rounded(caplog):
    with caplog.at_level(logging.WARNING, logger="cml_dluls"):
        assert grid_size(64, 66) == (66, 66)
    assert any("nx = 64" in r.getMessage() for r in caplog.records)
    caplog.clear()
    with caplog.at_level(logging.WARNING, logger="cml_dluls"):
        assert grid_size(66, 66) == (66, 66)
    assert not caplog.records
    # old grid: the deck sizes stay as they are
    assert grid_size(65, 97, ioldgrid=1) == (65, 97)


# ---------------------------------------------------------------- 5.2 sectioned grid
def test_uniform_single_section():
    x = sectioned_axis(34, [], [], [1.0], 1.0)
    assert x.size == 34
    np.testing.assert_allclose(x, np.arange(34) / 33, atol=1e-14)
    assert abs(x[-1] - 1.0) < 1e-14


def test_geometric_sections_ratios_and_ends():
    # two x sections: nodes 1..11 end at 0.3 with ratio 0.9, nodes 11..34 end at 1 with ratio 1.1
    x = sectioned_axis(34, [0.3], [11], [0.9, 1.1], 1.0)
    d = np.diff(x)
    np.testing.assert_allclose(d[1:10] / d[:9], 0.9, rtol=1e-12)
    np.testing.assert_allclose(d[11:] / d[10:-1], 1.1, rtol=1e-12)
    assert abs(x[10] - 0.3) < 1e-14 and abs(x[-1] - 1.0) < 1e-14
    # first spacing c with c (1 - 0.9^10)/(1 - 0.9) = 0.3
    assert abs(d[0] - 0.3 * 0.1 / (1 - 0.9 ** 10)) < 1e-14


@pytest.mark.parametrize("n", [34, 35])
def test_symmetric_y_grid(n):
    yl = 0.8
    y = sectioned_axis(n, [0.1], [5], [1.0, 1.2], yl, symmetric=True)
    np.testing.assert_allclose(y + y[::-1], yl, atol=1e-14)
    assert y[0] == 0.0 and abs(y[-1] - yl) < 1e-14
    assert np.all(np.diff(y) > 0)
    if n % 2 == 0:
        # centre line midway between nodes n/2 and n/2 + 1 (1-based)
        assert abs((y[n // 2 - 1] + y[n // 2]) / 2 - yl / 2) < 1e-14
    else:
        assert abs(y[n // 2] - yl / 2) < 1e-14
    assert abs(y[4] - 0.1) < 1e-14


def test_sectioned_grid_rounds_sizes():
    g = sectioned_grid(GridControls(nx=60, ny=40, yl=0.7))
    assert (g.nx, g.ny) == (66, 34)
    assert abs(g.y[-1] - 0.7) < 1e-14


# ---------------------------------------------------------------- 5.3 snapping
def test_sort_dedup_against_original_predecessor():
    # all within 1e-3 of their original predecessor -> only the first is kept,
    # although 0.1015 is 1.5e-3 from the last kept value
    np.testing.assert_array_equal(sort_dedup([0.1015, 0.1, 0.101, 0.1005]), [0.1])
    np.testing.assert_array_equal(sort_dedup([0.5, 0.2, 0.2011]), [0.2, 0.2011, 0.5])


def test_snap_controls_filter():
    verts = [(np.array([0.0, 0.25, 1.0, 0.25]), np.array([0.0, 0.3, 0.8, 0.5]))]
    xc, yc = snap_controls(verts, 0.8, xt=0.05)
    np.testing.assert_array_equal(xc, [0.05, 0.25])      # 0 and 1 excluded, duplicate dropped
    np.testing.assert_array_equal(yc, [0.3, 0.5])        # 0 and yl excluded


X6 = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])


def test_snap_nearest_line_and_rescale():
    # 0.25 lies in [0.2, 0.4): nearer 0.2 -> line 2 moves; lines 3..5 map affinely
    # from [0.2, 1] onto [0.25, 1]: 0.25 + 0.9375 (x - 0.2)
    np.testing.assert_allclose(snap_axis(X6, np.array([0.25]), 1.0),
                               [0, 0.25, 0.4375, 0.625, 0.8125, 1.0], atol=1e-15)


def test_snap_running_line_beyond_control():
    # 0.1 < x_2 = 0.2: line 2 moves there; 0.15 < x_3 = 0.4: line 3 moves; lines 4, 5 map
    # from [0.4, 1] onto [0.15, 1]
    out = snap_axis(X6, np.array([0.1, 0.15]), 1.0)
    np.testing.assert_allclose(out, [0, 0.1, 0.15, 0.15 + 0.85 / 0.6 * 0.2,
                                     0.15 + 0.85 / 0.6 * 0.4, 1.0], atol=1e-15)


def test_snap_clamped_choice_and_tie_rule():
    # three controls: 0.7 (in [0.6, 0.8), nearer end 0.6 -> line 4, clamped to
    # n-1-3+1 = 3), line 2 rescaled 0.2 -> 0.35; 0.75 -> nearer 0.8 = line 5, clamped
    # to 4; 0.79 < x_5 = 0.8 -> line 5.
    out = snap_axis(X6, np.array([0.7, 0.75, 0.79]), 1.0)
    np.testing.assert_allclose(out, [0, 0.35, 0.7, 0.75, 0.79, 1.0], atol=1e-15)
    # exact tie picks the lower line
    out = snap_axis(X6, np.array([0.3]), 1.0)
    assert out[1] == 0.3 and out[2] != 0.3


def test_snap_skipped_with_too_many_controls():
    ctrl = np.linspace(0.05, 0.95, 5)   # 5 > n - 2 = 4
    np.testing.assert_array_equal(snap_axis(X6, ctrl, 1.0), X6)


def test_snap_properties_random():
    rng = np.random.default_rng(3)
    x = sectioned_axis(66, [], [], [1.0], 1.0)
    ctrl = sort_dedup(rng.uniform(0.01, 0.99, 30))
    out = snap_axis(x, ctrl, 1.0)
    assert out[0] == x[0] and out[-1] == x[-1]
    assert np.all(np.diff(out) > 0)
    for c in ctrl:
        assert np.min(np.abs(out - c)) == 0.0


@pytest.mark.parametrize("case", [c for c in ALL_CASES if case_deck(c).grid.iadapt == 1],
                         ids=lambda p: f"{p.parent.name}/{p.name}")
def test_oracle_x_grid_contains_every_snapped_rail_vertex(case):
    """The legacy x.dat/y.dat hold every control value when there are at most n - 2 of them
    (TFC3: 56 x controls, 78 y controls: on 66 x 66 only x is snapped, on 98 x 98 both)."""
    c, (xc, yc) = case_controls(case)
    x = np.loadtxt(case / "expected-legacy" / "x.dat")
    nx, ny = grid_size(c.nx, c.ny)
    y = np.loadtxt(case / "expected-legacy" / "y.dat")
    assert x.size == nx and y.size == ny
    for grid, ctrl in ((x, xc), (y, yc)):
        dist = np.abs(grid[None, :] - ctrl[:, None]).min(axis=1)
        if ctrl.size <= grid.size - 2:
            assert dist.max() < 1e-9
        else:
            assert dist.max() > 1e-6      # not snapped


# ---------------------------------------------------------------- 5.1 old grid
def test_old_grid_16n2_unchanged():
    x = np.linspace(0, 1, 18)
    y = np.linspace(0, 0.8, 34)
    g = old_grid(x, y, 18, 34, LEGACY)
    np.testing.assert_array_equal(g.x, x)
    np.testing.assert_array_equal(g.ixtr, np.arange(18))
    assert g.igp1 == 0


def test_old_grid_both_16n1():
    x = np.linspace(0, 1, 17)
    y = np.linspace(0, 0.8, 33)
    for prof in (LEGACY, CORRECTED):
        g = old_grid(x, y, 17, 33, prof)
        assert (g.nx, g.ny, g.igp1) == (18, 34, 1)
        np.testing.assert_allclose(g.x[-3:], [15 / 16, 31 / 32, 1.0])
        assert g.y[-1] == 0.8
        # user nodes 0..15 identity, node 16 (the old last) -> grid node 17
        np.testing.assert_array_equal(g.ixtr, list(range(16)) + [17])
        np.testing.assert_array_equal(g.jytr, list(range(32)) + [33])


def test_old_grid_midpoint_quirk_only_x_16n1():
    x = np.linspace(0, 1, 17)
    y = np.linspace(0, 0.8, 34)
    g = old_grid(x, y, 17, 34, LEGACY)
    assert (g.nx, g.ny) == (18, 34)
    # defect 20: y's last point replaced by the midpoint of its last two points
    assert abs(g.y[-1] - (0.8 * 32 / 33 + 0.8) / 2) < 1e-15
    np.testing.assert_array_equal(g.jytr, list(range(32)) + [33])
    np.testing.assert_array_equal(g.ixtr, list(range(16)) + [17])
    c = old_grid(x, y, 17, 34, CORRECTED)
    assert (c.nx, c.ny) == (18, 34)
    assert c.y[-1] == 0.8
    np.testing.assert_array_equal(c.y, y)
    np.testing.assert_array_equal(c.jytr, np.arange(34))
    np.testing.assert_array_equal(c.ixtr, list(range(16)) + [17])


def test_old_grid_rejects_bad_sizes():
    with pytest.raises(InputError) as e:
        old_grid(np.linspace(0, 1, 20), np.linspace(0, 1, 18), 20, 18, LEGACY, source="dynluls.def")
    assert e.value.field == "nx"


@pytest.mark.parametrize("case", [c for c in ALL_CASES if case_deck(c).grid.ioldgrid == 1],
                         ids=lambda p: p.name)
def test_old_grid_cases_match_legacy_x_y(case):
    """Acceptance 2 for ioldgrid = 1, iadapt = 0 (shock-steady, unload-liftoff): the grid is
    x.dat/y.dat as read, not snapped."""
    c, ctrl = case_controls(case)
    assert c.iadapt == 0
    old = grid_from_saved(read_saved_grid(case, c.nx, c.ny), c.nx, c.ny, LEGACY, deck=case_deck(case))
    b = build_grid(c, ctrl, None, old=old, profile=LEGACY)
    assert b.write_mesh is False
    xe = np.loadtxt(case / "expected-legacy" / "x.dat")
    ye = np.loadtxt(case / "expected-legacy" / "y.dat")
    assert b.grid.x.shape == xe.shape and b.grid.y.shape == ye.shape
    assert np.abs(b.grid.x - xe).max() < 1e-9
    assert np.abs(b.grid.y - ye).max() < 1e-9


# ---------------------------------------------------------------- 5.4 adaptive pieces
def test_uniform_samples():
    s = uniform_samples()
    assert s.size == 1001 and s[0] == 0.0 and s[-1] == 1.0
    assert s[500] == 500 * (1.0 / 1000)


def test_interp1_and_interp2_reproduce_linear_functions():
    x = np.array([0.0, 0.1, 0.35, 0.6, 1.0])
    xn = uniform_samples()
    np.testing.assert_allclose(interp1(x, xn, 2 * x + 1), 2 * xn + 1, atol=1e-14)
    y = np.array([0.0, 0.3, 0.5, 0.8])
    yn = np.array([0.0, 0.1, 0.45, 0.7, 0.8])
    p = 1 + x[:, None] * 3 + 2 * y[None, :] + x[:, None] * y[None, :]
    pn = interp2(x, xn[::100], y, yn, p)
    X, Y = np.meshgrid(xn[::100], yn, indexing="ij")
    np.testing.assert_allclose(pn, 1 + 3 * X + 2 * Y + X * Y, atol=1e-14)


def test_gradient_density_hand_values():
    x = np.array([0.0, 0.5, 1.0])
    y = np.array([0.0, 0.4, 0.8])
    p = np.ones((3, 3))
    p[1, 1] = 3.0
    # ipmax = 0: interior row j = 1 only. dnx_0 = (0.001 + |3-1|)/0.5, dnx_1 = (0.001 + 0/2)/1,
    # dnx_2 = (0.001 + 2)/0.5; then floor max/difmax
    dnx, dny = gradient_density(x, y, p, ipmax=0, difmax=1e9)
    np.testing.assert_allclose(dnx, [2.001 / 0.5, 0.001 / 1.0, 2.001 / 0.5])
    np.testing.assert_allclose(dny, [2.001 / 0.4, 0.001 / 0.8, 2.001 / 0.4])
    dnx, _ = gradient_density(x, y, p, ipmax=0, difmax=10.0)
    np.testing.assert_allclose(dnx, [4.002, 0.4002, 4.002])
    # ipmax = 1: max instead of the sum, same one-sided ends
    dnx, _ = gradient_density(x, y, p, ipmax=1, difmax=1e9)
    np.testing.assert_allclose(dnx, [4.0, 0.001, 4.0])


def test_adapt_axis_constant_density_is_uniform():
    xi = uniform_samples()
    x = adapt_axis(xi, np.full(1001, 3.0), 34, 1.0, decay=0.0)
    np.testing.assert_allclose(x, np.arange(34) / 33, atol=1e-12)


def test_adapt_axis_linear_density_inverts_the_quadratic():
    # decay huge -> the smoothing keeps the density (exp(0) = 1 for the sample itself);
    # density 1 + xi: N(xi) = 1 + (n-1)(xi + xi^2/2)/1.5 -> xi_J = -1 + sqrt(1 + 3 (J-1)/(n-1))
    xi = uniform_samples()
    n = 50
    x = adapt_axis(xi, 1.0 + xi, n, 1.0, decay=1e7)
    j = np.arange(n)
    np.testing.assert_allclose(x, -1 + np.sqrt(1 + 3 * j / (n - 1)), atol=1e-12)


def _synthetic(nx=66, ny=66, yl=0.8235294, x0=0.8, w=0.05):
    g = sectioned_grid(GridControls(nx=nx, ny=ny, yl=yl))
    X, Y = np.meshgrid(g.x, g.y, indexing="ij")
    p = 1 + 5 * np.exp(-((X - x0) / w) ** 2) * np.sin(np.pi * Y / yl)
    return g, p


def test_adaptive_grid_properties():
    g, p = _synthetic()
    r = adaptive_grid(g.x, g.y, p, difmax=100, decay=50, ipmax=0, yl=0.8235294)
    for new, end in ((r.x, 1.0), (r.y, 0.8235294)):
        assert new.size == 66 and new[0] == 0.0 and new[-1] == end
        assert np.all(np.diff(new) > 0)
    dx = np.diff(r.x)
    mid = 0.5 * (r.x[1:] + r.x[:-1])
    # the densest spacing sits at the pressure peak's flanks, the widest far from it
    assert abs(mid[np.argmin(dx)] - 0.8) < 0.1
    assert dx.max() / dx.min() > 5
    # the interpolated pressure keeps the peak
    assert abs(r.p.max() - p.max()) < 0.2
    assert r.p.shape == (66, 66)


def test_adaptive_difmax_limits_the_spacing_range():
    g, p = _synthetic()
    ratios = []
    for difmax in (2.0, 10.0, 1000.0):
        r = adaptive_grid(g.x, g.y, p, difmax=difmax, decay=50, ipmax=0, yl=0.8235294)
        d = np.diff(r.x)
        ratios.append(d.max() / d.min())
    assert ratios[0] < ratios[1] < ratios[2]
    assert ratios[0] < 2.5


def test_adaptive_decay_smooths():
    g, p = _synthetic()
    r_smooth = adaptive_grid(g.x, g.y, p, difmax=100, decay=5, ipmax=0, yl=0.8235294)
    r_sharp = adaptive_grid(g.x, g.y, p, difmax=100, decay=200, ipmax=0, yl=0.8235294)
    d1, d2 = np.diff(r_smooth.x), np.diff(r_sharp.x)
    assert d1.max() / d1.min() < d2.max() / d2.min()
    # neighbouring spacings change less with the stronger smoothing
    assert np.abs(np.diff(np.log(d1))).max() < np.abs(np.diff(np.log(d2))).max()


def test_adaptive_taper_loop_and_defect_19():
    g, p = _synthetic(ny=34, yl=0.8)
    r = adaptive_grid(g.x, g.y, p, difmax=100, decay=50, ipmax=0, yl=0.8, xt=0.02,
                      profile=LEGACY)
    assert r.taper_rounds >= 1 and r.axt == 2.0 + 4.0 * (r.taper_rounds - 1)
    r0 = adaptive_grid(g.x, g.y, p, difmax=100, decay=50, ipmax=0, yl=0.8)
    # the taper spike pulls nodes towards xt
    assert np.sum(r.x < 0.04) > np.sum(r0.x < 0.04)
    # taper index below nx/12 (= 5) in the first rounds: legacy does not count those rounds
    leg = adaptive_grid(g.x, g.y, p, difmax=100, decay=50, ipmax=0, yl=0.8, xt=0.002,
                        profile=LEGACY)
    cor = adaptive_grid(g.x, g.y, p, difmax=100, decay=50, ipmax=0, yl=0.8, xt=0.002,
                        profile=CORRECTED)
    assert cor.taper_rounds <= 8 < leg.taper_rounds


# ---------------------------------------------------------------- pipeline (section 1 / 13)
def test_build_grid_order_with_a_fake_solver():
    """initial sectioned grid -> snap -> steady solve on the snapped grid -> adapt -> snap."""
    ctrl = (np.array([0.1, 0.5, 0.9]), np.array([0.2]))
    c = GridControls(nx=34, ny=34, iadapt=1, yl=0.8)
    seen = []

    def solve(grid: Grid, p0):
        seen.append((grid.x.copy(), p0))
        X, Y = np.meshgrid(grid.x, grid.y, indexing="ij")
        return 1 + 3 * np.exp(-((X - 0.7) / 0.05) ** 2) * np.sin(np.pi * Y / 0.8)

    b = build_grid(c, ctrl, solve, profile=LEGACY)
    assert len(seen) == 1 and seen[0][1] is None
    for v in ctrl[0]:
        assert v in seen[0][0]          # the solve saw the snapped initial grid
        assert v in b.grid.x            # and the adapted grid is snapped again
    assert 0.2 in b.grid.y
    expected = snap_grid(b.initial_grid.with_coords(b.adaptive.x, b.adaptive.y), ctrl, 0.8)
    np.testing.assert_array_equal(b.grid.x, expected.x)
    assert b.pressure_guess.shape == (34, 34) and b.write_mesh


def test_build_grid_without_adaptation_is_sectioned_and_snapped():
    ctrl = (np.array([0.33]), np.array([]))
    b = build_grid(GridControls(nx=40, ny=34, yl=0.8), ctrl)
    assert b.grid.nx == 34 and 0.33 in b.grid.x and b.pressure_guess is None


# ---------------------------------------------------------------- acceptance 2: full pipeline
ADAPTIVE_CASES = [c for c in ALL_CASES if case_deck(c).grid.iadapt == 1]


def _check_pipeline_against_legacy(case, expected_dir=None):
    from cml_dluls.io.fortran_format import format_e

    expected_dir = expected_dir or case / "expected-legacy"
    c, ctrl = case_controls(case)
    solve = steady_solver_for(case)
    b = build_grid(c, ctrl, solve, profile=LEGACY)
    akmax = case_deck(case).solution.akmax
    assert len(solve.calls) == 1 and solve.calls[0].residual < akmax   # one solve, converged
    for arr, name in ((b.grid.x, "x.dat"), (b.grid.y, "y.dat")):
        expected = np.loadtxt(expected_dir / name)
        assert arr.shape == expected.shape
        assert np.abs(arr - expected).max() < 1e-9
        # stronger: the E16.9 text the legacy wrote, digit for digit
        tokens = (expected_dir / name).read_text().split()
        assert [format_e(v, 16, 9).strip() for v in arr] == tokens


def test_pipeline_matches_legacy_grid_load():
    """Acceptance 2, fast version: sectioned -> snapped -> legacy steady solve -> adapted ->
    snapped equals oracle/load's legacy x.dat/y.dat digit for digit."""
    _check_pipeline_against_legacy(ORACLE / "load")


@pytest.mark.slow
@pytest.mark.parametrize("case", ADAPTIVE_CASES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_pipeline_matches_legacy_grid_all_cases(case):
    """Acceptance 2 for every adaptive case of the oracle and the legacy cases."""
    _check_pipeline_against_legacy(case)


@pytest.mark.slow
def test_pipeline_v51_deck_matches_steady_98():
    """steady-98-v51 is steady-98 written as a v5.1 deck; its references are steady-98's."""
    _check_pipeline_against_legacy(ORACLE / "steady-98-v51", ORACLE / "steady-98" / "expected-legacy")


def test_saved_grid_extra_values(tmp_path):
    (tmp_path / "x.dat").write_text(" ".join(f"{v:.9E}" for v in np.linspace(0, 1, 19)) + "\n")
    (tmp_path / "y.dat").write_text("\n".join(f"{v:.9E}" for v in np.linspace(0, 0.8, 18)) + "\n")
    saved = read_saved_grid(tmp_path, 18, 18)
    assert [(e.what, e.count, e.line) for e in saved.extra] == [("x", 1, 1)]
    # legacy: the first nx = 18 values, the rest ignored (the grid then ends before 1)
    g = grid_from_saved(saved, 18, 18, LEGACY)
    np.testing.assert_allclose(g.x, np.linspace(0, 1, 19)[:18], atol=1e-9)
    np.testing.assert_allclose(g.y, np.linspace(0, 0.8, 18), atol=1e-9)
    with pytest.raises(InputError) as e:
        grid_from_saved(saved, 18, 18, CORRECTED)
    assert e.value.field == "nx" and e.value.line == 1
    with pytest.raises(InputError):
        read_saved_grid(tmp_path, 18, 34)          # y.dat holds only 18 values


def test_build_grid_old_grid_with_adaptation_snaps_and_keeps_maps():
    """ioldgrid = 1 with iadapt = 1: the saved grid is snapped before the solve (section 1
    step 6), the adapted grid keeps the 16n+1 index maps, and x.dat is not rewritten."""
    old = old_grid(np.linspace(0, 1, 33), np.linspace(0, 0.8, 34), 33, 34, CORRECTED)
    ctrl = (np.array([0.4]), np.array([]))
    seen = []

    def solve(grid, p0):
        seen.append(grid.x.copy())
        X, _ = np.meshgrid(grid.x, grid.y, indexing="ij")
        return 1 + np.exp(-((X - 0.6) / 0.1) ** 2)

    c = GridControls(nx=33, ny=34, iadapt=1, ioldgrid=1, yl=0.8)
    b = build_grid(c, ctrl, solve, old=old, profile=CORRECTED)
    assert 0.4 in seen[0] and 0.4 in b.grid.x
    assert b.grid.nx == 34 and b.grid.igp1 == 1 and not b.write_mesh
    np.testing.assert_array_equal(b.grid.ixtr, old.ixtr)


def test_grid_controls_from_deck_normalises_sections():
    from types import SimpleNamespace

    grid = SimpleNamespace(nx=66, ny=34, iadapt=0, isymmetry=1, ioldgrid=0, xnt=[4.25e-4],
                           nxt=[20], dxr=[1.0, 1.05], ynt=[1.0e-4], nyt=[6], dyr=[1.0, 1.1],
                           difmax=80.0, decay=60.0, ipmax=1)
    deck = SimpleNamespace(grid=grid, problem=SimpleNamespace(xl=8.5e-4, yl=0.8235294))
    c = GridControls.from_deck(deck, xt=0.01)
    assert c.xnt == (4.25e-4 / 8.5e-4,) and c.ynt == (1.0e-4 / 8.5e-4,)
    assert (c.difmax, c.decay, c.ipmax, c.xt, c.yl) == (80.0, 60.0, 1, 0.01, 0.8235294)
    g = sectioned_grid(c)
    assert abs(g.x[19] - 0.5) < 1e-14
    np.testing.assert_allclose(g.y + g.y[::-1], 0.8235294, atol=1e-14)


def test_read_old_grid_size_error_names_the_deck_line():
    case = ORACLE / "shock-steady"
    deck = case_deck(case)
    with pytest.raises(InputError) as e:
        grid_from_saved(read_saved_grid(case, deck.grid.nx, deck.grid.ny), 100, 98, LEGACY,
                        deck=deck)
    assert e.value.file == "dynluls.def" and e.value.line == deck.line_of("grid.nx")
    assert e.value.field == "nx"


def test_grid_controls_reject_section_index_beyond_the_grid():
    from types import SimpleNamespace

    grid = SimpleNamespace(nx=66, ny=34, iadapt=0, isymmetry=1, ioldgrid=0, xnt=[4.25e-4],
                           nxt=[20], dxr=[1.0, 1.05], ynt=[1.0e-4], nyt=[18], dyr=[1.0, 1.1])
    deck = SimpleNamespace(grid=grid, problem=SimpleNamespace(xl=8.5e-4, yl=0.8))
    with pytest.raises(InputError) as e:     # symmetric 34-point y grid: half ends at node 18
        GridControls.from_deck(deck)
    assert e.value.field == "nyt"
    grid.nyt, grid.nxt = [6], [66]
    with pytest.raises(InputError):
        GridControls.from_deck(deck)
