"""FV Reynolds solver on analytic geometries (legacy-numerics.md §6).

Checks: the incompressible low-bearing-number limit against the 1-D analytic plane
slider, agreement of the legacy and Newton solvers for every scheme and flow model,
y-symmetry, positivity/crash handling, and the legacy solver's grid rule.
"""
from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from _fv_geometry import flat_recess, step_recess, uniform_grid
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.clearance import Attitude, clamp_crashed, film_clearance
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings, ReynoldsSolver
from cml_dluls.profiles import CORRECTED, LEGACY

MFP = 63.5e-9


def tapered_film(nx, ny, yl, hmin=1.0, hx0=-1.0, hy=0.0):
    x, y = uniform_grid(nx, ny, yl)
    hxy, faces = flat_recess(nx, ny)
    return x, y, film_clearance(hxy, faces, x, y, Attitude(hmin, hx0, hy), yl)


def test_incompressible_limit_matches_1d_plane_slider():
    """Λ → 0, continuum: P − 1 solves d/dx(H³ dP/dx) = Λ dH/dx, whose 1-D solution for a
    linear taper is P − 1 = Λ ∫₀ˣ (H − Hc)/H³ with Hc from P(1) = 1.  A slider 8 L wide has
    the 1-D profile on its centre line (side leakage decays like exp(−π y))."""
    yl = 8.0
    nx, ny = 98, 66
    x, y, clr = tapered_film(nx, ny, yl, hmin=1.0, hx0=-1.0)     # H = 1 + (1 − x)
    lam = 0.01
    bx = np.full((nx, ny), lam)
    by = np.zeros((nx, ny))
    s = ReynoldsSolver(x, y, ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP), idisc=1,
                                              akmax=1e-10))
    p = s.steady(clr, bx, by).p

    H = lambda t: 2.0 - t                                            # noqa: E731
    i2 = quad(lambda t: 1 / H(t) ** 2, 0, 1)[0]
    i3 = quad(lambda t: 1 / H(t) ** 3, 0, 1)[0]
    hc = i2 / i3
    exact = np.array([lam * quad(lambda t: 1 / H(t) ** 2 - hc / H(t) ** 3, 0, xi)[0]
                      for xi in x])
    jc = ny // 2
    got = 0.5 * (p[:, jc - 1] + p[:, jc]) - 1.0 if ny % 2 == 0 else p[:, jc] - 1.0
    # y grid is even-sized: the centre line lies between two nodes (same value by symmetry)
    assert np.abs(got - exact).max() < 3e-3 * np.abs(exact).max()
    assert exact.max() > 1e-4                                        # the test has a signal


@pytest.mark.parametrize("idisc", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("iqpo", [0, 1, 2, 3, 4, 5])
def test_legacy_and_newton_agree(idisc, iqpo):
    """Step bearing with rarefaction: both solvers reach the same discrete solution."""
    nx = ny = 34
    yl = 0.8
    x, y = uniform_grid(nx, ny, yl)
    hxy, faces = step_recess(x, y, xs=0.6, depth=1.5)
    clr = film_clearance(hxy, faces, x, y, Attitude(1.0, -2.0, 0.1), yl)
    lam = 20.0                              # |Pe| < 2: central differences stay positive
    bx = np.full((nx, ny), lam)
    by = np.full((nx, ny), 0.1 * lam)
    flow = FlowModel.from_mean_free_path(iqpo, MFP)
    res = {}
    for solver in ("legacy", "newton"):
        st = ReynoldsSettings(flow, idisc=idisc, akmax=1e-10, solver=solver, profile=CORRECTED)
        r = ReynoldsSolver(x, y, st).steady(clr, bx, by)
        assert np.isfinite(r.p).all()
        res[solver] = r
    assert res["newton"].residual < 1e-10
    d = np.abs(res["legacy"].p - res["newton"].p).max()
    assert d < 1e-6 * res["newton"].p.max()
    assert res["newton"].p.max() > 1.0003          # non-trivial (iqpo 3 is weakest)


def test_y_symmetry_without_skew():
    nx, ny = 50, 34
    yl = 0.7
    x, y = uniform_grid(nx, ny, yl)
    hxy, faces = step_recess(x, y, xs=0.5, depth=2.0)
    clr = film_clearance(hxy, faces, x, y, Attitude(0.8, -3.0, 0.0), yl)
    bx = np.full((nx, ny), 300.0)
    by = np.zeros((nx, ny))
    for solver in ("legacy", "newton"):
        st = ReynoldsSettings(FlowModel.from_mean_free_path(5, MFP), akmax=1e-10, solver=solver)
        p = ReynoldsSolver(x, y, st).steady(clr, bx, by).p
        assert np.abs(p - p[:, ::-1]).max() < 1e-7 * p.max()
        assert p.max() > 1.1


def test_transient_steady_state_is_a_fixed_point():
    """With P_old the steady solution and no motion, one backward-Euler step returns it."""
    nx = ny = 34
    x, y, clr = tapered_film(nx, ny, 0.8, hmin=0.7, hx0=-5.0)
    bx = np.full((nx, ny), 1000.0)
    by = np.full((nx, ny), -50.0)
    for solver in ("legacy", "newton"):
        st = ReynoldsSettings(FlowModel.from_mean_free_path(5, MFP), akmax=1e-10, solver=solver)
        s = ReynoldsSolver(x, y, st)
        ps = s.steady(clr, bx, by).p
        pt = s.transient(clr, bx, by, clr.h, ps, dt=1e-6, sigma=5e5, omega0=1000.0).p
        assert np.abs(pt - ps).max() < 1e-7 * ps.max()


def test_exponential_scheme_zero_peclet():
    """idisc = 5 with Λ = 0 somewhere: 0/0 = NaN in the legacy profile (§16 item 18), the
    limit A = 1 in the corrected one."""
    nx = ny = 34
    x, y, clr = tapered_film(nx, ny, 0.8)
    bx = np.zeros((nx, ny))
    by = np.zeros((nx, ny))
    flow = FlowModel.from_mean_free_path(0, MFP)
    p = ReynoldsSolver(x, y, ReynoldsSettings(flow, idisc=5, solver="newton",
                                              profile=CORRECTED)).steady(clr, bx, by).p
    np.testing.assert_allclose(p, 1.0, atol=1e-12)
    r = ReynoldsSolver(x, y, ReynoldsSettings(flow, idisc=5, solver="legacy",
                                              profile=LEGACY)).residual(clr, bx, by,
                                                                        np.ones((nx, ny)))
    assert np.isnan(r)


def test_idisc_out_of_range_is_power_law():
    assert ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP), idisc=7).scheme == 1
    assert ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP), idisc=0).scheme == 1


def test_legacy_solver_needs_16n_plus_2():
    x, y, clr = tapered_film(40, 34, 0.8)
    s = ReynoldsSolver(x, y, ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP),
                                              solver="legacy"))
    with pytest.raises(ValueError, match="16n\\+2"):
        s.steady(clr, np.ones((40, 34)), np.zeros((40, 34)))
    with pytest.raises(ValueError, match="ny <= nx"):
        ReynoldsSolver(np.linspace(0, 1, 34), np.linspace(0, 1, 50),
                       ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP), solver="legacy",
                                        profile=LEGACY))
    # the port's work arrays have no such limit: corrected profile solves ny > nx
    x, y = uniform_grid(34, 50, 1.2)
    hxy, faces = flat_recess(34, 50)
    clr = film_clearance(hxy, faces, x, y, Attitude(1.0, -1.0, 0.0), 1.2)
    st = ReynoldsSettings(FlowModel.from_mean_free_path(0, MFP), solver="legacy",
                          profile=CORRECTED, akmax=1e-9)
    p = ReynoldsSolver(x, y, st).steady(clr, np.full((34, 50), 5.0), np.zeros((34, 50))).p
    assert p.max() > 1.01


def test_crash_flag_and_clamp():
    nx = ny = 34
    x, y = uniform_grid(nx, ny, 0.8)
    hxy, faces = flat_recess(nx, ny)
    # roll so that one side edge touches: hmin 0.1, hy large -> negative heights at y = 0
    clr = film_clearance(hxy, faces, x, y, Attitude(0.1, -1.0, 1.0), 0.8)
    assert clr.crash
    i, j = clr.crash_at
    # the legacy reports the last offending CV with i outer, j inner: the trailing-edge
    # column (the film closes towards x = 1, y = 0) and the highest j crashed there
    assert i == nx - 2 and 1 <= j <= ny - 2
    zc = 0.1 + (1 - x[i]) + (y - 0.4)            # plane along that column
    assert zc[j + 1] > 0 and zc[j - 1] <= 0
    fixed = clamp_crashed(clr)
    assert fixed.h.min() > 0 and fixed.hyd[1:, 1:-1].min() > 0
    assert fixed.h[clr.h < 1e-2].max() == pytest.approx(200.0)      # 2e-6 m / 1e-8 m
    ok = film_clearance(hxy, faces, x, y, Attitude(1.0, -1.0, 0.0), 0.8)
    assert not ok.crash and ok.crash_at is None


def test_floor_enters_faces_as_node_average():
    nx = ny = 34
    x, y = uniform_grid(nx, ny, 0.8)
    hxy, faces = flat_recess(nx, ny)
    att = Attitude(1.0, -1.0, 0.2)
    floor = np.add.outer(0.3 * x, 0.1 * y ** 2)
    a = film_clearance(hxy, faces, x, y, att, 0.8)
    b = film_clearance(hxy, faces, x, y, att, 0.8, floor=floor, profile=LEGACY)
    # south face (i, j): nodes (i, j) and (i, j-1); west face: (i, j), (i-1, j)
    i, j = 7, 11
    assert b.hxl[i, j] - a.hxl[i, j] == pytest.approx(0.5 * (floor[i, j] + floor[i, j - 1]))
    assert b.hyu[i, j] - a.hyu[i, j] == pytest.approx(0.5 * (floor[i, j] + floor[i - 1, j]))
    assert b.h[i, j] - a.h[i, j] == pytest.approx(floor[i, j])
    # legacy: boundary nodes never get the floor (§16 item 10); corrected: they do
    assert b.h[0, j] == a.h[0, j]
    c = film_clearance(hxy, faces, x, y, att, 0.8, floor=floor, profile=CORRECTED)
    assert c.h[0, j] - a.h[0, j] == pytest.approx(floor[0, j])


@pytest.mark.parametrize("idisc", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("iqpo", [0, 2, 3, 4, 5])
def test_newton_jacobian_matches_finite_differences(idisc, iqpo):
    """J·v of the Newton solver against central differences of the residual R(P)."""
    from cml_dluls.airbearing.fv.solver_newton import NewtonSolver, assemble

    nx = ny = 18
    yl = 0.8
    x, y = uniform_grid(nx, ny, yl)
    hxy, faces = step_recess(x, y, xs=0.55, depth=1.5)
    clr = film_clearance(hxy, faces, x, y, Attitude(1.0, -2.0, 0.1), yl)
    bx = np.full((nx, ny), 20.0)
    by = np.full((nx, ny), 2.0)
    rng = np.random.default_rng(iqpo * 10 + idisc)
    p = np.ones((nx, ny))
    p[1:-1, 1:-1] = 1.0 + 0.5 * rng.random((nx - 2, ny - 2))
    flow = FlowModel.from_mean_free_path(iqpo, MFP).params()
    ns = NewtonSolver(nx, ny)
    common = (x, y, None, clr.hyd, clr.hyu, clr.eta, clr.hxl, clr.hxr, clr.zta, bx, by, idisc,
              True, flow, True, (50.0, 1.0, 1.0), clr.h, clr.h * 1.01, p.copy(), ns.slots)

    def resid(pp):
        r = np.zeros(ns.res.size)
        args = common[:2] + (pp,) + common[3:]
        assemble(*args, np.zeros(ns.data.size), r, False, ns.work)
        return r

    args = common[:2] + (p,) + common[3:]
    data = np.zeros(ns.data.size)
    assemble(*args, data, np.zeros(ns.res.size), True, ns.work)
    jac = ns._matrix(data)
    v = rng.standard_normal((nx - 2) * (ny - 2))
    eps = 1e-6
    pp = p.copy()
    pm = p.copy()
    pp[1:-1, 1:-1] += eps * v.reshape(ny - 2, nx - 2).T
    pm[1:-1, 1:-1] -= eps * v.reshape(ny - 2, nx - 2).T
    fd = (resid(pp) - resid(pm)) / (2 * eps)
    jv = jac @ v
    assert np.abs(jv - fd).max() < 1e-5 * np.abs(jv).max()


def test_solver_follows_profile_unless_given():
    flow = FlowModel.from_mean_free_path(5, MFP)
    assert ReynoldsSettings(flow, profile=LEGACY).solver == "legacy"
    assert ReynoldsSettings(flow, profile=CORRECTED).solver == "newton"
    assert ReynoldsSettings(flow, profile=LEGACY, solver="newton").solver == "newton"
    with pytest.raises(ValueError):
        ReynoldsSettings(flow, solver="sor")


def test_functional_entry_points():
    from cml_dluls.airbearing.fv.reynolds import solve_steady, solve_transient

    nx = ny = 34
    x, y, clr = tapered_film(nx, ny, 0.8, hmin=0.7, hx0=-5.0)
    bx = np.full((nx, ny), 500.0)
    by = np.zeros((nx, ny))
    st = ReynoldsSettings(FlowModel.from_mean_free_path(5, MFP), akmax=1e-9)
    a = solve_steady(x, y, clr, bx, by, st)
    b = ReynoldsSolver(x, y, st).steady(clr, bx, by)
    np.testing.assert_array_equal(a.p, b.p)
    t = solve_transient(x, y, clr, bx, by, clr.h, a.p, 1e-6, 1e4, 1e3, st)
    assert np.abs(t.p - a.p).max() < 1e-6 * a.p.max()


def test_legacy_stopping_rules():
    """At least two coefficient evaluations per call, at most 101 (§6.6)."""
    nx = ny = 18
    x, y, clr = tapered_film(nx, ny, 0.8, hmin=0.7, hx0=-5.0)
    bx = np.full((nx, ny), 800.0)
    by = np.full((nx, ny), 30.0)
    flow = FlowModel.from_mean_free_path(5, MFP)
    s = ReynoldsSolver(x, y, ReynoldsSettings(flow, akmax=1e-9, solver="legacy", profile=LEGACY))
    first = s.steady(clr, bx, by)
    assert first.iterations >= 2 and first.residual < 1e-9
    again = s.steady(clr, bx, by, first.p)          # already converged: still 2 evaluations
    assert again.iterations == 2 and again.inner >= 1
    capped = ReynoldsSolver(x, y, ReynoldsSettings(flow, akmax=0.0, solver="legacy",
                                                   profile=LEGACY)).steady(clr, bx, by)
    assert capped.iterations == 101


def test_additive_correction_coarse_operator():
    """The restricted operator is Rᵀ A P for piecewise-constant P on 2x2 aggregates and
    the restricted right-hand side is the aggregated fine residual."""
    from cml_dluls.airbearing.fv.solver_legacy import prolong_add, restrict

    rng = np.random.default_rng(3)
    mx, my = 8, 6
    aw, ae, as_, an = (rng.random((mx, my)) for _ in range(4))
    ap = aw + ae + as_ + an + rng.random((mx, my))
    b = rng.standard_normal((mx, my))
    u = rng.standard_normal((mx + 2, my + 2))
    cs = [np.zeros((mx // 2, my // 2)) for _ in range(6)]
    restrict(aw, ae, as_, an, ap, b, u, *cs)
    caw, cae, cas, can, cap, cb = cs

    def apply(aw, ae, as_, an, ap, v):          # (A v) at interior nodes, v with its border
        return (ap * v[1:-1, 1:-1] - aw * v[:-2, 1:-1] - ae * v[2:, 1:-1]
                - as_ * v[1:-1, :-2] - an * v[1:-1, 2:])

    def aggregate(f):
        return f[0::2, 0::2] + f[1::2, 0::2] + f[0::2, 1::2] + f[1::2, 1::2]

    ec = np.zeros((mx // 2 + 2, my // 2 + 2))
    ec[1:-1, 1:-1] = rng.standard_normal((mx // 2, my // 2))
    ef = np.zeros((mx + 2, my + 2))
    prolong_add(ec, ef)
    np.testing.assert_allclose(apply(caw, cae, cas, can, cap, ec),
                               aggregate(apply(aw, ae, as_, an, ap, ef)), rtol=1e-12, atol=1e-12)
    # fine residual b − A u, the border values of u entering through the edge links
    full = (b - ap * u[1:-1, 1:-1] + aw * u[:-2, 1:-1] + ae * u[2:, 1:-1]
            + as_ * u[1:-1, :-2] + an * u[1:-1, 2:])
    np.testing.assert_allclose(cb, aggregate(full), rtol=1e-12, atol=1e-12)
