"""Slider recess: pointrecess rules, node/face recesses, attitude, and the geometry command.

Specs: shared/spec/rail-dat.md sections 4-5, legacy-numerics.md sections 4.1-4.4.
Expected values come from the spec's formulas evaluated independently here, or from
CML Air's reference geometry files (shared/data/sliders/<case>/cmlair/geom/).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.cli import main
from cml_dluls.errors import InputError
from cml_dluls.geometry.cmlair import (cmlair_grid_size, cmlair_node_recess, cmlair_section_grid,
                                       cmlair_uniform_grid)
from cml_dluls.geometry.rails import (CMLAIR_OPTIONS, GeometryOptions, prepare_geometry,
                                      rail_vertices)
from cml_dluls.geometry.recess import add_attitude, face_recesses, node_recess, point_recess
from cml_dluls.io.grid_files import read_geometry_file, read_grid_files
from cml_dluls.io.rail import Rail, RailPolygon, WallProfile, read_rail
from cml_dluls.profiles import CORRECTED, LEGACY

from conftest import SLIDERS

L, W, HM = 1.0e-3, 8.0e-4, 1.0e-8      # slider 1 mm x 0.8 mm, yl = 0.8, height unit 10 nm
YL = W / L


def box(x0, x1, y0, y1, recess=0.0, wall=0, ccw=True):
    """Rectangle rail in normalised units (converted to metres)."""
    xs, ys = [x0, x1, x1, x0], [y0, y0, y1, y1]
    if not ccw:
        xs, ys = xs[::-1], ys[::-1]
    return RailPolygon([v * L for v in xs], [v * L for v in ys], [wall] * 4, 1, [recess])


def make_rail(rails=(), walls=(), base=0.0, crown=0.0, camber=0.0, twist=0.0, xt=0.0, ta=0.0):
    return Rail("CML Version 7.0  RAIL.DAT  4.26", "test", L, W, 2e-4, list(rails), list(walls),
                xt, ta, base, crown, camber, twist, [9e-4] * 4, [4e-4] * 4, path="rail.dat")


def rec(rail, x, y, **kw):
    return point_recess(prepare_geometry(rail, hm=HM, **kw), x, y)


# ------------------------------------------------------------------ rails and precedence
def test_step_rail_inside_outside_and_on_axis_edges():
    rail = make_rail([box(0.2, 0.8, 0.1, 0.7)], base=2e-6)
    x = np.array([0.5, 0.1, 0.9, 0.2, 0.5, 0.8, 0.2])
    y = np.array([0.4, 0.4, 0.4, 0.4, 0.1, 0.7, 0.1])
    assert list(rec(rail, x, y)) == [0.0, 200.0, 200.0, 0.0, 0.0, 0.0, 0.0]


def test_later_rails_lie_on_top():
    a = box(0.1, 0.9, 0.1, 0.7, recess=1e-6)
    b = box(0.4, 0.6, 0.3, 0.5, recess=0.0)
    x, y = np.array([0.5, 0.2, 0.95]), np.array([0.4, 0.2, 0.4])
    assert list(rec(make_rail([a, b], base=2e-6), x, y)) == [0.0, 100.0, 200.0]
    assert list(rec(make_rail([b, a], base=2e-6), x, y)) == [100.0, 100.0, 200.0]


def test_ramp_rail_is_the_plane_through_its_first_three_vertices():
    xs, ys = [0.1, 0.6, 0.5, 0.1], [0.1, 0.15, 0.6, 0.5]
    d = [1.0e-7, 3.0e-7, 5.0e-7]
    ramp = RailPolygon([v * L for v in xs], [v * L for v in ys], [0] * 4, 0, d)
    rail = make_rail([ramp], base=2e-6)
    a = np.array([[xs[i], ys[i], 1.0] for i in range(3)])
    c = np.linalg.solve(a, np.array(d) / HM)
    px, py = np.array([0.3, 0.4, 0.2]), np.array([0.3, 0.4, 0.45])
    assert np.allclose(rec(rail, px, py), c[0] * px + c[1] * py + c[2], rtol=1e-12)
    assert rec(rail, 0.9, 0.7) == 200.0


def test_ramp_with_colinear_first_vertices_is_an_input_error():
    ramp = RailPolygon([1e-4, 2e-4, 3e-4, 2e-4], [1e-4, 1e-4, 1e-4, 5e-4], [0] * 4, 0, [0, 0, 0],
                       line=7)
    for opts in (GeometryOptions("legacy"), GeometryOptions("all")):
        with pytest.raises(InputError) as ei:
            prepare_geometry(make_rail([ramp]), options=opts)
        assert ei.value.line == 7 and "colinear" in ei.value.message
        assert str(ei.value).startswith("rail.dat:7:")


def test_crown_camber_twist_formula():
    rail = make_rail([], crown=2e-8, camber=1e-8, twist=3e-9)
    x = np.array([0.0, 0.5, 0.25, 1.0, 0.0, 0.7])
    y = np.array([0.0, 0.4, 0.2, 0.8, 0.8, 0.1])
    xi, eta = x, y / YL
    expect = -(4 * 2.0 * xi * (1 - xi) + 4 * 1.0 * eta * (1 - eta) + 4 * 0.3 * (xi - 0.5) * (eta - 0.5))
    assert np.allclose(rec(rail, x, y), expect, rtol=1e-13, atol=1e-13)
    # positive twist reduces the spacing by `twist` at the (0,0) and (L,W) corners
    r = rec(make_rail([], twist=3e-9), np.array([0.0, 1.0, 0.0, 1.0]), np.array([0.0, YL, YL, 0.0]))
    assert np.allclose(r, [-0.3, -0.3, 0.3, 0.3], atol=1e-14)


def test_taper_applied_by_cmlair_and_corrected_but_not_legacy():
    rail = make_rail([], xt=1e-4, ta=0.01)        # wedge depth ta*xt = 1e-6 m = 100 hm at x = 0
    x = np.array([0.0, 0.05, 0.1, 0.5])
    assert np.allclose(rec(rail, x, 0.4, options=CMLAIR_OPTIONS), [100.0, 50.0, 0.0, 0.0])
    assert np.allclose(rec(rail, x, 0.4, profile=CORRECTED), [100.0, 50.0, 0.0, 0.0])
    assert np.all(rec(rail, x, 0.4, profile=LEGACY) == 0.0)


# ------------------------------------------------------------------ walls
@pytest.mark.parametrize("ccw", [True, False])
def test_wall_profile_regular_edge_and_rounded_corner(ccw):
    wall = WallProfile([0.0, 2e-5], [0.0, 1e-6])          # 0.02 L wide, 0 -> 100 hm
    rail = make_rail([box(0.3, 0.7, 0.2, 0.6, recess=0.0, wall=1, ccw=ccw)], [wall], base=1e-6)
    s = 0.01 / math.sqrt(2.0)
    x = np.array([0.71, 0.69, 0.73, 0.5, 0.7 + s, 0.7 + 0.02, 0.3 - 0.005])
    y = np.array([0.40, 0.40, 0.40, 0.61, 0.6 + s, 0.6 + 0.02, 0.4])
    r = rec(rail, x, y)
    assert r[0] == pytest.approx(50.0, abs=1e-9)        # 0.01 outside the right edge
    assert r[1] == 0.0                                  # inside the rail
    assert r[2] == 100.0                                # beyond the wall
    assert r[3] == pytest.approx(50.0, abs=1e-9)        # 0.01 outside the top edge
    assert r[4] == pytest.approx(50.0, abs=1e-9)        # corner: radial distance 0.01
    assert r[5] == 100.0                                # corner, radial distance 0.028 > wall
    assert r[6] == pytest.approx(25.0, abs=1e-9)        # 0.005 outside the left edge


def test_wall_starting_inside_the_rail():
    wall = WallProfile([-1e-5, 1e-5], [0.0, 1e-6])      # -0.01 .. 0.01 L
    rail = make_rail([box(0.3, 0.7, 0.2, 0.6, wall=1)], [wall], base=1e-6)
    r = rec(rail, np.array([0.695, 0.705, 0.5]), np.array([0.4, 0.4, 0.4]))
    assert r[0] == pytest.approx(25.0, abs=1e-9)        # inside the nominal edge, e < 0
    assert r[1] == pytest.approx(75.0, abs=1e-9)
    assert r[2] == 0.0


def test_walls_not_applied_to_rails_below_the_base_recess():
    wall = WallProfile([0.0, 2e-5], [0.0, 1e-6])
    rail = make_rail([box(0.3, 0.7, 0.2, 0.6, recess=3e-6, wall=1)], [wall], base=1e-6)
    assert rec(rail, 0.71, 0.4) == 100.0


def test_wall_outside_never_deepens_a_neighbouring_rail():
    wall = WallProfile([0.0, 2e-5], [0.0, 1e-6])
    top = box(0.3, 0.7, 0.2, 0.6, wall=1)
    shelf = box(0.7, 0.9, 0.2, 0.6, recess=2e-7)        # 20 hm shelf next to the right edge
    rail = make_rail([shelf, top], [wall], base=1e-6)
    r = rec(rail, np.array([0.701, 0.71, 0.75]), np.array([0.4, 0.4, 0.4]))
    assert r[0] == pytest.approx(5.0, abs=1e-9)          # wall below the shelf height
    assert r[1] == pytest.approx(20.0, abs=1e-9)         # min(wall 50, shelf 20)
    assert r[2] == pytest.approx(20.0, abs=1e-9)


def test_out_of_range_wall_index_means_vertical_wall():
    wall = WallProfile([0.0, 2e-5], [0.0, 1e-6])
    bad = make_rail([box(0.3, 0.7, 0.2, 0.6, wall=5)], [wall], base=1e-6)
    none = make_rail([box(0.3, 0.7, 0.2, 0.6, wall=0)], [wall], base=1e-6)
    x, y = np.linspace(0.25, 0.75, 41), np.full(41, 0.4)
    assert np.array_equal(rec(bad, x, y), rec(none, x, y))


# ------------------------------------------------------------------ colinear vertices
def _pent(ix):
    """Unit-ish pentagon with a colinear vertex inserted at 0-based index ix."""
    base = [(0.2, 0.1), (0.8, 0.1), (0.8, 0.7), (0.2, 0.7)]
    if ix == 1:
        pts = [base[0], (0.5, 0.1)] + base[1:]
    else:  # between vertices 2 and 3 (0-based): the right edge
        pts = base[:2] + [(0.8, 0.4)] + base[2:]
    xs, ys = zip(*pts)
    return RailPolygon([v * L for v in xs], [v * L for v in ys], [1, 2, 3, 4, 5], 1, [0.0])


def test_colinear_removal_modes():
    walls = [WallProfile([0.0, 1e-5], [0.0, 1e-7])] * 5
    # vertex 2 (1-based) on the bottom edge: the legacy scan never tests (1, 2, 3)
    rail = make_rail([_pent(1)], walls)
    assert len(rail_vertices(rail, options=GeometryOptions("legacy"))[0][0]) == 5
    assert len(rail_vertices(rail, options=GeometryOptions("all"))[0][0]) == 4
    # vertex 3 (1-based) on the right edge is the middle of triple (2, 3, 4), which the
    # legacy scan (triples starting at 3, 4, 5) never tests either
    rail = make_rail([_pent(2)], walls)
    assert len(rail_vertices(rail, options=GeometryOptions("legacy"))[0][0]) == 5
    g_all = prepare_geometry(rail, options=GeometryOptions("all"))
    assert g_all.npts[0] == 4 and list(g_all.wall[0, :4]) == [1, 2, 4, 5]


def test_colinear_removal_shifts_walls_in_legacy_not_in_cmlair():
    # colinear vertex at 1-based index 4, the middle of triple (3, 4, 5), which both scans test
    pts = [(0.2, 0.1), (0.8, 0.1), (0.8, 0.7), (0.5, 0.7), (0.2, 0.7)]
    xs, ys = zip(*pts)
    poly = RailPolygon([v * L for v in xs], [v * L for v in ys], [1, 2, 3, 4, 5], 1, [0.0])
    rail = make_rail([poly], [WallProfile([0.0, 1e-5], [0.0, 1e-7])] * 5)
    g_leg = prepare_geometry(rail, options=GeometryOptions("legacy"))
    g_cml = prepare_geometry(rail, options=GeometryOptions("cmlair"))
    assert g_leg.npts[0] == g_cml.npts[0] == 4
    assert list(g_leg.wall[0, :4]) == [1, 2, 3, 5]
    assert list(g_cml.wall[0, :4]) == [1, 2, 3, 4]


# ------------------------------------------------------------------ nodes, faces, attitude
def _half_rail():
    # step rail covering x <= 0.5 (beyond the slider outline elsewhere), base 100 hm
    return make_rail([box(-0.1, 0.5, -0.1, 0.9)], base=1e-6)


def test_node_recess_layout_is_i_x_j_y():
    g = prepare_geometry(_half_rail(), hm=HM)
    x, y = np.linspace(0.0, 1.0, 11), np.linspace(0.0, YL, 9)
    h = node_recess(g, x, y)
    assert h.shape == (11, 9)
    assert np.all(h[x <= 0.5, :] == 0.0) and np.all(h[x > 0.5, :] == 100.0)


def test_face_recesses_and_step_fractions():
    g = prepare_geometry(_half_rail(), hm=HM)
    x, y = np.linspace(0.0, 1.0, 11), np.linspace(0.0, YL, 9)
    f = face_recesses(g, x, y)
    nx, ny = len(x), len(y)
    for i in range(1, nx - 1):
        k = np.arange(20)
        xs = (x[i - 1] + x[i]) / 2.0 + k * ((x[i + 1] - x[i - 1]) / 2.0 / 19)
        n_in = int(np.sum(xs <= 0.5))
        rows = list(range(1, ny - 1)) + [ny - 1]       # south faces + north face of last row
        for j in rows:
            if 0 < n_in < 20:
                assert (f.hxl[i, j], f.hxr[i, j]) == (0.0, 100.0)
                assert f.zta[i, j] == pytest.approx(n_in / 20.0, abs=1e-14)
            else:
                assert f.hxl[i, j] == f.hxr[i, j] == (0.0 if n_in == 20 else 100.0)
                assert f.zta[i, j] == 1.0
        xw = (x[i - 1] + x[i]) / 2.0
        cols = range(1, ny - 1)
        for j in cols:
            assert f.hyd[i, j] == f.hyu[i, j] == (0.0 if xw <= 0.5 else 100.0)
            assert f.eta[i, j] == 1.0
    # east faces of the last interior column sit at (x[nx-2] + x[nx-1]) / 2 > 0.5
    assert np.all(f.hyd[nx - 1, 1:ny - 1] == 100.0)
    assert np.all(f.eta[nx - 1, 1:ny - 1] == 1.0)
    # the legacy arrays are untouched outside the interior CVs
    assert np.all(f.zta[0, :] == 0.0) and np.all(f.hxl[:, 0] == 0.0)
    assert 0 < f.zta[5, 3] < 1


def test_add_attitude_reference_plane():
    g = prepare_geometry(make_rail([]), hm=HM)
    x, y = cmlair_uniform_grid(9, 1.0), cmlair_uniform_grid(7, YL)
    node = node_recess(g, x, y)
    sp = add_attitude(node, face_recesses(g, x, y), x, y, YL, hmin=2.0, hx0=3.0, hy=0.5)

    def z(xv, yv):
        return 2.0 - 3.0 * (1.0 - xv) + 0.5 * (yv - YL / 2.0)

    assert np.allclose(sp.hnew, z(x[:, None], y[None, :]), rtol=0, atol=1e-13)
    i, j = 4, 3
    xm = (x[i - 1] + x[i]) / 2.0 + 0.25 * (x[i + 1] - x[i - 1])
    assert sp.hxlnew[i, j] == pytest.approx(z(xm, (y[j - 1] + y[j]) / 2.0), abs=1e-13)
    assert sp.hyunew[i, j] == pytest.approx(z((x[i - 1] + x[i]) / 2.0,
                                              (y[j - 1] + y[j]) / 2.0 + 0.25 * (y[j + 1] - y[j - 1])),
                                            abs=1e-13)
    assert sp.hxrnew[i, 6] == pytest.approx(z(xm, (y[5] + y[6]) / 2.0), abs=1e-13)
    assert sp.hydnew[8, j] == pytest.approx(z((x[7] + x[8]) / 2.0,
                                              (y[j - 1] + y[j]) / 2.0 + 0.25 * (y[j + 1] - y[j - 1])),
                                            abs=1e-13)


# ------------------------------------------------------------------ CML Air conventions
def test_cmlair_grid_size_rule():
    assert [cmlair_grid_size(n) for n in (10, 33, 100, 193, 200, 5000)] == [33, 33, 97, 193, 193, 993]


def test_cmlair_sectioned_grid():
    x = cmlair_section_grid(9, 1.0, ends=[0.25], indices=[5], ratios=[1.0, 1.0])
    assert np.allclose(x, [0, 1 / 16, 2 / 16, 3 / 16, 0.25, 0.4375, 0.625, 0.8125, 1.0])
    x = cmlair_section_grid(5, 1.0, ratios=[2.0])
    assert np.allclose(np.diff(x), np.array([1, 2, 4, 8]) / 15.0)
    y = cmlair_section_grid(8, 0.8, symmetric=True)
    assert np.allclose(y, 0.8 - y[::-1]) and np.allclose(np.diff(y), 0.8 / 7)


GEOM_CASES = sorted(p.parent.parent.parent.name for p in SLIDERS.glob("*/cmlair/geom/geom.dat.gz"))


def test_three_reference_geometries_exist():
    assert GEOM_CASES == ["flying-td-model-1", "flying-td-model-2b", "tfc-TFC3"]


@pytest.mark.parametrize("case", GEOM_CASES)
def test_uniform_grid_is_cmlairs(case):
    d = SLIDERS / case / "cmlair" / "geom"
    xr, yr = read_grid_files(d, 193, 193)
    rail = read_rail(SLIDERS / case / "rail.dat")
    assert np.max(np.abs(cmlair_uniform_grid(193) - xr)) < 1e-14
    assert np.max(np.abs(cmlair_uniform_grid(193, rail.width / rail.length) - yr)) < 1e-14


@pytest.mark.parametrize("case", GEOM_CASES)
def test_geometry_command_matches_cmlair_geom_dat(case, tmp_path):
    out = tmp_path / "geom.dat"
    rc = main(["geometry", str(SLIDERS / case), "--nx", "193", "--ny", "193", "--uniform",
               "--out", str(out), "--grid-dir", str(tmp_path / "grid")])
    assert rc == 0
    ours = read_geometry_file(out)
    ref = read_geometry_file(SLIDERS / case / "cmlair" / "geom" / "geom.dat.gz")
    assert ours.shape == ref.shape == (193, 193)
    assert np.max(np.abs(ours - ref)) <= 1e-12
    # stronger: the files are byte-identical to CML Air's
    import gzip
    ref_dir = SLIDERS / case / "cmlair" / "geom"
    assert out.read_bytes() == gzip.open(ref_dir / "geom.dat.gz").read()
    for name in ("x.dat", "y.dat"):
        assert (tmp_path / "grid" / name).read_bytes() == (ref_dir / name).read_bytes()


def test_dynamic_code_sampling_differs_only_by_the_boundary_nudge():
    rail = read_rail(SLIDERS / "tfc-TFC3" / "rail.dat")
    x, y = cmlair_uniform_grid(65), cmlair_uniform_grid(65, rail.width / rail.length)
    g_cml = prepare_geometry(rail, hm=HM, options=CMLAIR_OPTIONS)
    g_leg = prepare_geometry(rail, hm=HM, profile=LEGACY)
    a = cmlair_node_recess(g_cml, x, y)
    b = node_recess(g_leg, x, y)
    assert np.array_equal(a[1:-1, 1:-1], b[1:-1, 1:-1])
    assert not np.array_equal(a, b)      # rails touching the outline are picked up by the nudge


def test_geometry_command_input_errors(tmp_path, capsys):
    rc = main(["geometry", str(tmp_path), "--uniform", "--nx", "33", "--ny", "33",
               "--out", str(tmp_path / "g.dat")])
    assert rc == 2 and "rail.dat" in capsys.readouterr().err
    (tmp_path / "rail.dat").write_text((SLIDERS / "tfc-TFC3" / "rail.dat").read_text())
    rc = main(["geometry", str(tmp_path), "--nx", "33", "--ny", "33", "--out", str(tmp_path / "g.dat")])
    assert rc == 2 and "run.dat" in capsys.readouterr().err
    rc = main(["geometry", str(tmp_path), "--uniform", "--nx", "1", "--ny", "33",
               "--out", str(tmp_path / "g.dat")])
    assert rc == 2


def test_geometry_command_sectioned_grid_from_run_dat(tmp_path):
    out = tmp_path / "g.dat"
    assert main(["geometry", str(SLIDERS / "tfc-TFC3"), "--out", str(out), "--variant", "legacy"]) == 0
    h = read_geometry_file(out)
    assert h.shape == (193, 193)
    # TFC3's base recess is 1.6 um; crown/camber make the centre protrude
    assert np.all(h <= 0.0 + 1e-7) and h.min() == pytest.approx(-1.6e-6, abs=5e-8)


# ------------------------------------------------------------------ CML Air user geometry
def _quadratic(X, Y):
    return 1.0 + 2.0 * X + 3.0 * Y + X ** 2 - X * Y + 0.5 * Y ** 2


def _udg_table():
    from cml_dluls.io.rail import UserGeometry
    xs, ys = np.linspace(0.0, 0.4, 9), np.linspace(0.0, 0.3, 7)
    return UserGeometry((0.2, 0.6, 0.1, 0.4), [[_quadratic(X, Y) for Y in ys] for X in xs])


def test_user_geometry_reproduces_a_quadratic_surface():
    ug = _udg_table()
    rail = make_rail([box(0.1, 0.9, 0.05, 0.75)], base=1e-6)
    g0 = prepare_geometry(rail, hm=HM, options=CMLAIR_OPTIONS)
    g1 = prepare_geometry(rail, hm=HM, options=CMLAIR_OPTIONS, user_geometry=[ug])
    X = np.array([0.0, 0.13, 0.25, 0.399, 0.35])           # mm from the region's lower corner
    Y = np.array([0.0, 0.21, 0.05, 0.299, 0.15])
    px, py = (X + 0.2) * 1e-3 / L, (Y + 0.1) * 1e-3 / L
    nm = (point_recess(g0, px, py) - point_recess(g1, px, py)) * HM / float(np.float32(1e-9))
    assert np.allclose(nm, _quadratic(X, Y), rtol=1e-10)
    # outside the region nothing changes
    assert point_recess(g1, 0.15, 0.6) == point_recess(g0, 0.15, 0.6)


def test_user_geometry_file_round_trip_and_command(tmp_path):
    from cml_dluls.io.rail import read_user_geometries, read_user_geometry, write_user_geometry
    ug = _udg_table()
    write_user_geometry(ug, tmp_path / "Usergeom01.dat")
    assert read_user_geometry(tmp_path / "Usergeom01.dat") == ug
    assert len(read_user_geometries(tmp_path)) == 1
    (tmp_path / "Usergeom01.dat").write_text("0.2 0.6 0.1\n")
    with pytest.raises(InputError) as ei:
        read_user_geometry(tmp_path / "Usergeom01.dat")
    assert ei.value.line == 1
    write_user_geometry(ug, tmp_path / "Usergeom01.dat")
    (tmp_path / "rail.dat").write_text((SLIDERS / "tfc-TFC3" / "rail.dat").read_text())
    args = ["geometry", str(tmp_path), "--uniform", "--nx", "33", "--ny", "33"]
    assert main(args + ["--out", str(tmp_path / "with.dat")]) == 0
    (tmp_path / "Usergeom01.dat").unlink()
    assert main(args + ["--out", str(tmp_path / "without.dat")]) == 0
    d = read_geometry_file(tmp_path / "with.dat") - read_geometry_file(tmp_path / "without.dat")
    assert d.max() > 1e-9 and d.min() >= 0.0              # heights raise the surface (towards the disk)


def test_geometry_command_on_a_saved_grid(tmp_path):
    ref = SLIDERS / "tfc-TFC3" / "cmlair" / "geom"
    (tmp_path / "rail.dat").write_text((SLIDERS / "tfc-TFC3" / "rail.dat").read_text())
    for name in ("x.dat", "y.dat"):
        (tmp_path / name).write_text((ref / name).read_text())
    assert main(["geometry", str(tmp_path), "--old-grid", "--out", str(tmp_path / "g.dat")]) == 0
    ours = read_geometry_file(tmp_path / "g.dat")
    assert ours.shape == (193, 193)
    # the saved coordinates carry 15 digits only: agreement to 1e-12 m, not bytes
    assert np.max(np.abs(ours - read_geometry_file(ref / "geom.dat.gz"))) <= 1e-12


def test_legacy_colinear_scan_reaches_vertex_one_by_wrap_around():
    # vertex 1 lies between vertex 5 and vertex 2: triple (5, 1, 2) is the j = 5 test
    pts = [(0.5, 0.1), (0.8, 0.1), (0.8, 0.7), (0.2, 0.7), (0.2, 0.1)]
    xs, ys = zip(*pts)
    poly = RailPolygon([v * L for v in xs], [v * L for v in ys], [1, 2, 3, 4, 5], 1, [0.0])
    rail = make_rail([poly], [WallProfile([0.0, 1e-5], [0.0, 1e-7])] * 5)
    g = prepare_geometry(rail, options=GeometryOptions("legacy"))
    assert g.npts[0] == 4
    assert np.allclose(g.xr[0, :4], [0.8, 0.8, 0.2, 0.2]) and list(g.wall[0, :4]) == [2, 3, 4, 5]
