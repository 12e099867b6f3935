"""Boundary-element impact model (issue 9, acceptance 1): analytic half-space solutions."""
import numpy as np
import pytest

from cml_dluls.contact import bem

E_STAR = 1.0e11


def test_rect_integral_matches_quadrature():
    # ∫∫ 1/r over a rectangle, field point outside and inside, by fine midpoint quadrature
    for (x, y) in ((0.3, 0.2), (2.0, -1.5)):
        n = 800
        xs = (np.arange(n) + 0.5) / n
        ys = (np.arange(n) + 0.5) / n * 0.5
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        num = (1.0 / np.hypot(X - x, Y - y)).sum() * (1.0 / n) * (0.5 / n)
        exact = bem.rect_inverse_distance_integral(x, y, 0.0, 1.0, 0.0, 0.5)
        assert exact == pytest.approx(num, rel=2e-3 if x < 1 else 1e-5)


def test_flat_punch_force_and_pressure_within_3_percent():
    a, delta = 1.0e-5, 1.0e-8
    g = bem.punch_grid(a, 16, E_STAR, margin=1.05)
    X, Y = g.centres
    r = np.hypot(X, Y)
    sol = bem.solve_contact(g, np.where(r < a, delta, -1.0))
    f = bem.flat_punch_force(a, delta, E_STAR)
    assert sol.force == pytest.approx(f, rel=0.03)
    inner = r < 0.8 * a
    p_exact = bem.flat_punch_pressure(r[inner], a, f)
    assert np.abs(sol.p[inner] / p_exact - 1.0).max() < 0.03
    assert not sol.active[r > a].any()


def test_hertz_force_radius_and_pressure_within_3_percent():
    radius, delta = 1.0e-3, 1.0e-8
    a, f, p0 = bem.hertz(radius, delta, E_STAR)
    g = bem.punch_grid(a, 10, E_STAR, margin=1.4)
    X, Y = g.centres
    r = np.hypot(X, Y)
    sol = bem.solve_contact(g, delta - r * r / (2.0 * radius))
    assert sol.force == pytest.approx(f, rel=0.03)
    assert sol.iterations > 1                      # the active set had to shrink
    ph = p0 * np.sqrt(np.clip(1.0 - (r / a) ** 2, 0.0, None))
    assert np.abs(sol.p - ph)[r < 0.9 * a].max() < 0.03 * p0
    # contact edge within one element of a
    ra = r[sol.active].max()
    assert abs(ra - a) < 1.5 * g.dx


def test_radius_of_effect_error_decreases_and_matches_fig_3_5_scale():
    a, delta = 1.0e-5, 1.0e-8
    # radius of effect in units of the contact diameter 2a (see bem module / report)
    err = bem.radius_of_effect_error(a, delta, E_STAR, [1.0, 1.6, 3.0], n_per_radius=8)
    assert err[0] > err[1] > err[2] >= 0.0
    assert 0.25 < err[0] < 0.45          # Fig. 3.5: about 35 % at 0.5 a0
    assert err[1] < 0.12                  # under 12 % at 0.8 a0
    assert err[2] == pytest.approx(0.0, abs=1e-12)   # r_e beyond the whole contact


def test_sparse_radius_of_effect_equals_dense_when_radius_covers_everything():
    a, delta = 1.0e-5, 1.0e-8
    gd = bem.punch_grid(a, 6, E_STAR, margin=1.1)
    gs = bem.punch_grid(a, 6, E_STAR, margin=1.1, radius=10 * a)
    X, Y = gd.centres
    d = np.where(np.hypot(X, Y) < a, delta, -1.0)
    idx = np.nonzero(d.ravel() > 0)[0]
    assert np.allclose(gs.influence_sparse(idx).toarray(), gd.influence(idx))
    assert bem.solve_contact(gs, d).force == pytest.approx(bem.solve_contact(gd, d).force,
                                                           rel=1e-12)


def test_impact_stiffness_matches_finite_differences():
    # a sphere-like tilted indenter; attitude q = (z, θx, θy) per ImpactLoads
    radius = 1.0e-3
    g = bem.BEMGrid(-3e-6, -3e-6, 0.375e-6, 0.375e-6, 16, 16, E_STAR)
    X, Y = g.centres
    xg, yg = 0.5e-6, -0.3e-6

    def interference(q):
        z, tx, ty = q
        return 1.0e-8 - (X ** 2 + Y ** 2) / (2 * radius) - z - tx * (X - xg) - ty * (Y - yg)

    q0 = np.array([0.0, 2e-4, -1e-4])
    base = bem.impact_loads(g, interference(q0), xg, yg)
    steps = (1e-12, 1e-7, 1e-7)
    for j in range(3):
        dq = np.zeros(3)
        dq[j] = steps[j]
        lp = bem.impact_loads(g, interference(q0 + dq), xg, yg)
        lm = bem.impact_loads(g, interference(q0 - dq), xg, yg)
        if not (np.array_equal(lp.solution.active, base.solution.active)
                and np.array_equal(lm.solution.active, base.solution.active)):
            pytest.fail("finite-difference step changed the active set")
        fd = -(np.array([lp.force, lp.pitch_moment, lp.roll_moment])
               - np.array([lm.force, lm.pitch_moment, lm.roll_moment])) / (2 * steps[j])
        assert np.allclose(base.stiffness[:, j], fd, rtol=1e-6,
                           atol=1e-9 * np.abs(base.stiffness).max())
    assert base.stiffness[0, 0] > 0
