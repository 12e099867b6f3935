"""SUPG FE Reynolds solver (issue 9 part c): Jacobian, consistency with the FV solver,
stiffness from three extra solves."""

import numpy as np
import pytest

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.airbearing.fe.bearing_fe import FEBearing, bearing_numbers_at
from cml_dluls.airbearing.bearing import calc_bearing_number
from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings

from _fv_geometry import flat_recess

from _fe_conditions import COND, FK, HM, XL, YL
ATT = Attitude(hmin=2.0, hx0=-8.5, hy=0.3)


def test_bearing_numbers_match_fv_formula():
    x = np.linspace(0, 1, 5)
    y = np.linspace(0, YL, 4)
    bn = calc_bearing_number(x, y, COND)
    pts = np.stack(np.meshgrid(x, y, indexing="ij"), axis=-1)
    lam = bearing_numbers_at(pts, COND)
    assert np.allclose(lam[..., 0], bn.bx, rtol=1e-13)
    assert np.allclose(lam[..., 1], bn.by, rtol=1e-13)


@pytest.mark.parametrize("supg", [True, False])
def test_jacobian_matches_finite_differences(supg):
    m = M.rectangle_mesh(YL, 0.15)
    b = FEBearing(m, None, COND, FK, supg=supg)
    clr = b.clearance(ATT)
    rng = np.random.default_rng(3)
    P = 1.0 + 0.5 * rng.random(m.n_nodes)
    R, J = b.solver.assemble(P, clr)
    J = J.toarray()
    for j in rng.choice(m.n_nodes, 6, replace=False):
        e = 1e-6
        Pp, Pm = P.copy(), P.copy()
        Pp[j] += e
        Pm[j] -= e
        fd = (b.solver.assemble(Pp, clr, jac=False)[0]
              - b.solver.assemble(Pm, clr, jac=False)[0]) / (2 * e)
        assert np.allclose(J[:, j], fd, rtol=1e-5, atol=1e-6 * np.abs(J).max())


def test_zero_bearing_number_gives_ambient():
    cond = BearingConditions(omega=0.0, ra=0.027, ske=0.0, xg=0.5, yl=YL, xl=XL, amu=1.84e-5,
                             p0=101325.0, hm=HM)
    m = M.rectangle_mesh(YL, 0.1)
    s = FEBearing(m, None, cond, FK).solve(ATT)
    assert np.allclose(s.p, 1.0, atol=1e-12)


def _fv_flat(n, flow, att):
    x = np.linspace(0, 1, n)
    y = np.linspace(0, YL, int(n * YL) | 1)
    hxy, faces = flat_recess(x.size, y.size)
    return FVAirBearing(x, y, hxy, faces, COND, ReynoldsSettings(flow)).solve_steady(att).forces


def test_fe_and_fv_converge_to_the_same_flat_slider_force():
    """Flat slider, Fukui-Kaneko flow: Richardson limits of both solvers agree to 1 %."""
    att = Attitude(hmin=3.0, hx0=-8.5, hy=0.0)
    fv = [_fv_flat(n, FK, att).f for n in (65, 129)]
    fe = []
    for h in (0.04, 0.02):
        s = FEBearing(M.rectangle_mesh(YL, h), None, COND, FK).solve(att)
        assert s.stats.converged and s.stats.iterations < 10
        fe.append(s.forces.f)
    # first-order extrapolation (the observed order of both is ~1-1.3)
    fv_lim = 2 * fv[1] - fv[0]
    fe_lim = 2 * fe[1] - fe[0]
    assert fe_lim == pytest.approx(fv_lim, rel=0.01)
    assert abs(fe[1] - fv_lim) < 0.6 * abs(fe[0] - fv_lim)      # converging


def test_load_stiffness_from_three_solves_matches_finite_differences():
    m = M.rectangle_mesh(YL, 0.06)
    b = FEBearing(m, None, COND, FK)
    s = b.solve(ATT)
    k = b.load_stiffness(s)
    base = np.array([ATT.hmin, ATT.hx0, ATT.hy])
    for j, e in enumerate((1e-3, 1e-3, 1e-3)):
        d = np.zeros(3)
        d[j] = e
        lp = b.load_vector(b.solve(Attitude(*(base + d)), s.p, tol=1e-13).p)
        lm = b.load_vector(b.solve(Attitude(*(base - d)), s.p, tol=1e-13).p)
        assert np.allclose(k[:, j], (lp - lm) / (2 * e), rtol=2e-4,
                           atol=1e-6 * np.abs(k).max())


def test_gmres_and_direct_solvers_agree():
    m = M.rectangle_mesh(YL, 0.05)
    sd = FEBearing(m, None, COND, FK, linear_solver="direct").solve(ATT)
    sg = FEBearing(m, None, COND, FK, linear_solver="gmres").solve(ATT)
    assert sg.stats.converged
    assert np.abs(sd.p - sg.p).max() < 1e-9
    with pytest.raises(ValueError):
        FEBearing(m, None, COND, FK, linear_solver="cg")


def test_held_floor_converges_where_the_undershoot_pins_the_film():
    """A clearance step of 20 h_m at x = 0.9 L on a coarse mesh: the SUPG undershoot behind
    the step asks for P below P_FLOOR.  Without the active set the Newton iteration stalls
    and reports no convergence; with ``hold_floor`` the nodes that point below the floor are
    held there and the other free nodes converge to the solver's tolerance, each held node's
    residual having the sign that asks for a lower pressure (the complementarity of a film
    bounded from below).  A film that does not reach the floor is solved identically."""
    from cml_dluls.airbearing.fe.bearing_fe import FEBearing
    from cml_dluls.airbearing.fe.reynolds import P_FLOOR
    from cml_dluls.airbearing.fv.clearance import Attitude
    from _fe_conditions import COND, FK, YL
    mesh = M.rectangle_mesh(YL, 0.08)
    att = Attitude(0.3, -2.0, 0.0)

    def bearing(depth, hold):
        rf = lambda x, y: np.where(x > 0.9, depth, 0.0) + 0.0 * y       # noqa: E731
        return FEBearing(mesh, None, COND, FK, recess_fn=rf, hold_floor=hold)

    stalled = bearing(20.0, False).solve(att)
    assert not stalled.stats.converged and stalled.p.min() == P_FLOOR
    b = bearing(20.0, True)
    held = b.solve(att)
    assert held.stats.converged and held.stats.pinned > 0
    s = b.solver
    R, _ = s.assemble(held.p, held.clearance)
    f = s.free
    at = held.p[f] <= P_FLOOR * (1 + 1e-12)
    assert at.sum() == held.stats.pinned
    assert np.all(R[f][at] > 0)
    assert np.abs(R[f][~at]).max() < 1e-6 * np.abs(R[f][at]).max()
    free = bearing(5.0, False).solve(att)
    same = bearing(5.0, True).solve(att)
    assert free.stats.converged and free.p.min() > 10 * P_FLOOR
    np.testing.assert_array_equal(free.p, same.p)
