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


# --- compiled element kernel and direct free-block assembly against the array version ---

def _pocket(x, y):
    """A slider-like recess: a 3 h_m deep pocket between two rails, a trailing pad."""
    return np.where((x > 0.2) & (x < 0.75) & (np.abs(y - 0.5 * YL) < 0.3), 3.0, 0.0)


def _array_assembly(s, P, clr, sq, old_q):
    """Global residual and CSR Jacobian of the numpy element terms (COO summation)."""
    from scipy import sparse
    Re, Je = s._element_terms_numpy(P, clr, sq, old_q)
    t = s.mesh.tris
    R = np.bincount(t.ravel(), weights=Re.ravel(), minlength=s.n)
    rows = np.repeat(t, 3, axis=1).ravel()
    cols = np.tile(t, (1, 3)).ravel()
    return R, sparse.coo_matrix((Je.ravel(), (rows, cols)), shape=(s.n, s.n)).tocsr()


def _close(a, b, rtol=1e-12):
    return np.abs(a - b).max() <= rtol * np.abs(b).max()


@pytest.mark.parametrize("recess", [None, _pocket], ids=["flat", "pocket"])
@pytest.mark.parametrize("supg", [True, False])
@pytest.mark.parametrize("squeeze", [False, True])
def test_compiled_assembly_matches_the_array_version(recess, supg, squeeze):
    from cml_dluls.airbearing.fe.reynolds import GAUSS_B
    m = M.rectangle_mesh(YL, 0.05)
    b = FEBearing(m, None, COND, FK, supg=supg, recess_fn=recess)
    s = b.solver
    clr = b.clearance(ATT)
    rng = np.random.default_rng(7)
    P = 1.0 + 2.0 * rng.random(m.n_nodes)
    P[m.boundary] = 1.0
    sq, old_q = 0.0, None
    if squeeze:
        sq = 40.0
        old_q = (P[m.tris] @ GAUSS_B.T) * clr.hq * (0.8 + 0.4 * rng.random((m.n_elements, 3)))
    Rn, Jn = s._element_terms_numpy(P, clr, sq, old_q)
    Rk, Jk = s._element_terms(P, clr, sq, old_q)
    assert _close(Rk, Rn) and _close(Jk, Jn)
    # the residual-only call gives the same residual to the bit (line search and Newton agree)
    Rr, none = s._element_terms(P, clr, sq, old_q, jac=False)
    assert none is None
    np.testing.assert_array_equal(Rr, Rk)
    # global CSR matrix and the free-node CSC block assembled directly
    Ra, Ja = _array_assembly(s, P, clr, sq, old_q)
    R, J = s.assemble(P, clr, sq, old_q)
    assert J.format == "csr" and J.shape == (m.n_nodes, m.n_nodes)
    assert _close(R, Ra) and _close(J.toarray(), Ja.toarray())
    f = s.free
    Rf, Jf = s._assemble_free(P, clr, sq, old_q)
    assert Jf.format == "csc" and Jf.has_sorted_indices and Jf.shape == (f.size, f.size)
    np.testing.assert_array_equal(Rf, R)
    assert _close(Jf.toarray(), Ja[f][:, f].toarray())
    assert Jf.nnz == Ja[f][:, f].nnz


@pytest.mark.parametrize("hold", [False, True])
def test_compiled_solve_gives_the_array_versions_pressure(hold):
    """A steady solve and a squeeze step on the pocket: the Newton iteration on the compiled
    assembly ends at the pressure of the array assembly with J[f][:, f] slicing."""
    import scipy.sparse.linalg as spla
    from cml_dluls.airbearing.fe.reynolds import GAUSS_B
    m = M.rectangle_mesh(YL, 0.05)
    b = FEBearing(m, None, COND, FK, recess_fn=_pocket, hold_floor=hold)
    s = b.solver
    clr = b.clearance(ATT)
    f = s.free

    def array_free(P, clr, sq=0.0, old_q=None, extra=None):
        R, J = array_assemble(P, clr, sq, old_q, extra=extra)
        return R, J[f][:, f].tocsc()

    def array_assemble(P, clr, sq=0.0, old_q=None, jac=True, extra=None):
        R, J = _array_assembly(s, P, clr, sq, old_q)
        return R + (0.0 if extra is None else extra), (J if jac else None)

    def colamd(A):
        return spla.splu(A, permc_spec="COLAMD").solve

    fast = s.solve(clr)
    P0 = fast[0]
    step_clr = b.clearance(Attitude(ATT.hmin * 0.95, ATT.hx0, ATT.hy))
    old_q = (P0[m.tris] @ GAUSS_B.T) * clr.hq
    extra = s.assemble(P0, clr, jac=False)[0]
    fast_step = s.solve(step_clr, P0, sq=200.0, old_q=old_q, extra=extra)
    s._assemble_free, s.assemble, s._factor_free = array_free, array_assemble, colamd
    slow = s.solve(clr)
    slow_step = s.solve(step_clr, P0, sq=200.0, old_q=old_q, extra=extra)
    for a, c in ((fast, slow), (fast_step, slow_step)):
        assert a[1].converged and c[1].converged
        assert a[1].iterations == c[1].iterations
        assert np.abs(a[0] - c[0]).max() < 1e-10
    assert np.abs(fast_step[0] - P0).max() > 1e-3          # the step moved the film


def test_stored_colamd_ordering_gives_the_colamd_solution():
    """The free-node system's factorisation with the COLAMD ordering of the first one
    stored (the pattern is the mesh's) solves another matrix of the same mesh as a fresh
    COLAMD factorisation does."""
    import scipy.sparse.linalg as spla
    m = M.rectangle_mesh(YL, 0.05)
    b = FEBearing(m, None, COND, FK, recess_fn=_pocket)
    s = b.solver
    clr = b.clearance(ATT)
    rng = np.random.default_rng(11)
    P = 1.0 + rng.random(m.n_nodes)
    rhs = rng.random((s.free.size, 2))
    _, A0 = s._assemble_free(P, clr)
    x0 = s._factor_free(A0)(rhs)
    assert s._colamd is not None
    assert np.abs(A0 @ x0 - rhs).max() < 1e-10
    for sq in (0.0, 50.0):
        old = (P[m.tris] @ np.full((3, 3), 1 / 3)) * clr.hq if sq else None
        _, A = s._assemble_free(2.0 * P, clr, sq, old)
        x = s._factor_free(A)(rhs)
        ref = spla.splu(A, permc_spec="COLAMD").solve(rhs)
        assert np.abs(x - ref).max() <= 1e-12 * np.abs(ref).max()
        assert np.abs(A @ x - rhs).max() < 1e-10
