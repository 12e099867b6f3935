"""The fast Reynolds kernels give the same bits as the plain per-node / per-sweep forms.

The legacy profile must keep reproducing the legacy iterate digit for digit, so the
batched flow factors, the once-per-face coefficients and the ADI sweep with
precomputed Thomas pivots are checked against straightforward reference
implementations written here (the legacy order of operations, legacy-numerics.md
§6.2-§6.6), with exact equality.  The Newton solver's reuse of its LU factors across
calls is checked to give the converged solution of a fresh solver.
"""
from __future__ import annotations

import numpy as np
import pytest

from _fv_geometry import step_recess, uniform_grid
from cml_dluls.airbearing.flow_factors import (FlowModel, flow_qn, flow_qn_batch,
                                               flow_qn_deriv, flow_qn_deriv_batch)
from cml_dluls.airbearing.fv.clearance import Attitude, film_clearance
from cml_dluls.airbearing.fv.discretisation import Coefficients, coefficients, scheme_da
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings, ReynoldsSolver
from cml_dluls.airbearing.fv.solver_legacy import (adi_sweep, sweep_factor_arrays,
                                                   sweep_factors, sweep_work)

MFP = 63.5e-9


@pytest.mark.parametrize("iqpo", [0, 1, 2, 3, 4, 5])
def test_flow_batches_equal_scalar_calls(iqpo):
    """Every branch (FK table inside, below and above its range) bit for bit."""
    m = FlowModel.from_mean_free_path(iqpo, MFP)
    par = m.params()
    pn = np.concatenate([np.geomspace(1e-4, 1e5, 300) / m.d0, [0.3, 1.0, 7.5]])
    q = pn.copy()
    flow_qn_batch(q, q.size, *par)
    assert np.array_equal(q, [flow_qn(v, *par) for v in pn])
    q2 = pn.copy()
    dq = np.empty_like(pn)
    flow_qn_deriv_batch(q2, dq, q2.size, *par)
    ref = [flow_qn_deriv(v, *par) for v in pn]
    assert np.array_equal(q2, [r[0] for r in ref])
    assert np.array_equal(dq, [r[1] for r in ref])
    assert np.array_equal(q2, q)        # residual with and without the Jacobian agree


def _face_ref(pf, hmin, hmax, phi, lam_sum, delta, upstream_low, idisc, exp_limit, par):
    """One two-height face evaluated from one side (the legacy per-node form, §6.2)."""
    def sub(h):
        d = flow_qn(pf * h, *par) * h * h / delta
        f = h * lam_sum / 2.0
        return scheme_da(d, f / d, idisc, exp_limit), f
    da1, f1 = sub(hmin)
    da2, f2 = (0.0, 0.0) if phi == 1.0 else sub(hmax)
    if upstream_low:
        c = phi * (da1 + max(f1, 0.0)) + (1.0 - phi) * (da2 + max(f2, 0.0))
    else:
        c = phi * (da1 + max(-f1, 0.0)) + (1.0 - phi) * (da2 + max(-f2, 0.0))
    return c, phi * f1 + (1.0 - phi) * f2


@pytest.mark.parametrize("idisc,iqpo", [(1, 5), (2, 3), (5, 4), (4, 2)])
def test_coefficients_equal_per_node_evaluation(idisc, iqpo):
    nx, ny, yl = 12, 10, 0.8
    x, y = uniform_grid(nx, ny, yl)
    x[1:-1] += 0.01 * np.sin(np.arange(1, nx - 1))          # non-uniform spacing
    hxy, faces = step_recess(x, y, xs=0.47, depth=1.5)
    clr = film_clearance(hxy, faces, x, y, Attitude(1.0, -2.0, 0.3), yl)
    rng = np.random.default_rng(idisc + 7 * iqpo)
    clr.eta[...] = np.where(rng.random((nx, ny)) < 0.3, 1.0, rng.random((nx, ny)))
    clr.zta[...] = np.where(rng.random((nx, ny)) < 0.3, 1.0, rng.random((nx, ny)))
    p = 1.0 + rng.random((nx, ny))
    bx = 20.0 + rng.random((nx, ny))
    by = rng.standard_normal((nx, ny))
    par = FlowModel.from_mean_free_path(iqpo, MFP).params()
    sq = (50.0, 1.0e-3, 3.0)
    h_old = clr.h * 1.01
    c = Coefficients(nx, ny)
    coefficients(x, y, p, clr.hyd, clr.hyu, clr.eta, clr.hxl, clr.hxr, clr.zta, bx, by,
                 idisc, True, par, True, sq, clr.h, h_old, p, *c.arrays(), c.face_work())
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            ymyp = (y[j + 1] - y[j - 1]) / 2.0
            xmxp = (x[i + 1] - x[i - 1]) / 2.0
            pc = p[i, j]
            cw, fw = _face_ref((p[i - 1, j] + pc) / 2.0, clr.hyd[i, j], clr.hyu[i, j],
                               clr.eta[i, j], bx[i - 1, j] + bx[i, j], x[i] - x[i - 1], True,
                               idisc, True, par)
            ce, fe = _face_ref((p[i + 1, j] + pc) / 2.0, clr.hyd[i + 1, j], clr.hyu[i + 1, j],
                               clr.eta[i + 1, j], bx[i + 1, j] + bx[i, j], x[i + 1] - x[i],
                               False, idisc, True, par)
            cs, fs = _face_ref((p[i, j - 1] + pc) / 2.0, clr.hxl[i, j], clr.hxr[i, j],
                               clr.zta[i, j], by[i, j - 1] + by[i, j], y[j] - y[j - 1], True,
                               idisc, True, par)
            cn, fn = _face_ref((p[i, j + 1] + pc) / 2.0, clr.hxl[i, j + 1], clr.hxr[i, j + 1],
                               clr.zta[i, j + 1], by[i, j + 1] + by[i, j], y[j + 1] - y[j],
                               False, idisc, True, par)
            cw, ce, cs, cn = ymyp * cw, ymyp * ce, xmxp * cs, xmxp * cn
            ap = cw + ce + cs + cn - ymyp * fw + ymyp * fe - xmxp * fs + xmxp * fn
            amult = xmxp * ymyp * sq[0] / sq[1] / sq[2]
            ap = ap + amult * clr.h[i, j]
            k, l = i - 1, j - 1
            got = (c.aw[k, l], c.ae[k, l], c.as_[k, l], c.an[k, l], c.ap[k, l], c.b[k, l])
            assert got == (cw, ce, cs, cn, ap, amult * h_old[i, j] * p[i, j])


def _tridag_ref(a, b, c, d):
    n = len(d)
    beta = [0.0] * n
    gamma = [0.0] * n
    beta[0] = b[0]
    gamma[0] = d[0] / beta[0]
    for i in range(1, n):
        beta[i] = b[i] - a[i] * c[i - 1] / beta[i - 1]
        gamma[i] = (d[i] - a[i] * gamma[i - 1]) / beta[i]
    out = [0.0] * n
    out[n - 1] = gamma[n - 1]
    for i in range(n - 2, -1, -1):
        out[i] = gamma[i] - c[i] * out[i + 1] / beta[i]
    return out


def _sweep_ref(aw, ae, as_, an, ap, b, u, clip, fine):
    """The legacy ADI sweep as written in the legacy order (x lines, x block correction,
    y lines, y block correction), one tridiagonal solve at a time."""
    mx, my = ap.shape
    for l in range(my):
        j = l + 1
        if fine:
            d = [b[k, l] + as_[k, l] * u[k + 1, j - 1] + an[k, l] * u[k + 1, j + 1]
                 for k in range(mx)]
            d[0] = d[0] + aw[0, l] * u[0, j]
            d[mx - 1] = d[mx - 1] + ae[mx - 1, l] * u[mx + 1, j]
        else:
            d = [as_[k, l] * u[k + 1, j - 1] + an[k, l] * u[k + 1, j + 1] + b[k, l]
                 for k in range(mx)]
        sol = _tridag_ref([-aw[k, l] for k in range(mx)], [ap[k, l] for k in range(mx)],
                          [-ae[k, l] for k in range(mx)], d)
        for k in range(mx):
            u[k + 1, j] = sol[k]

    def block(n_out, n_in, at):
        sa, sb, sc, sd = [], [], [], []
        for o in range(n_out):
            a_ = b_ = c_ = d_ = 0.0
            for q in range(n_in):
                k, l, lo, hi, aa, cc, s1, s2 = at(o, q)
                a_ = a_ - aa[k, l]
                b_ = b_ + ap[k, l]
                if q != 0:
                    b_ = b_ - s1[k, l]
                if q != n_in - 1:
                    b_ = b_ - s2[k, l]
                c_ = c_ - cc[k, l]
                i, j = k + 1, l + 1
                d_ = (d_ + b[k, l] + aw[k, l] * u[i - 1, j] + ae[k, l] * u[i + 1, j]
                      + as_[k, l] * u[i, j - 1] + an[k, l] * u[i, j + 1] - ap[k, l] * u[i, j])
            sa.append(a_)
            sb.append(b_)
            sc.append(c_)
            sd.append(d_)
        return _tridag_ref(sa, sb, sc, sd)

    corr = block(mx, my, lambda k, l: (k, l, 0, 0, aw, ae, as_, an))
    for k in range(mx):
        u[k + 1, 1:my + 1] += corr[k]
    for k in range(mx):
        i = k + 1
        if fine:
            d = [b[k, l] + aw[k, l] * u[i - 1, l + 1] + ae[k, l] * u[i + 1, l + 1]
                 for l in range(my)]
            d[0] = d[0] + as_[k, 0] * u[i, 0]
            d[my - 1] = d[my - 1] + an[k, my - 1] * u[i, my + 1]
        else:
            d = [aw[k, l] * u[i - 1, l + 1] + ae[k, l] * u[i + 1, l + 1] + b[k, l]
                 for l in range(my)]
        sol = _tridag_ref([-as_[k, l] for l in range(my)], [ap[k, l] for l in range(my)],
                          [-an[k, l] for l in range(my)], d)
        for l in range(my):
            u[i, l + 1] = sol[l]
    corr = block(my, mx, lambda l, k: (k, l, 0, 0, as_, an, aw, ae))
    for l in range(my):
        for k in range(mx):
            v = u[k + 1, l + 1] + corr[l]
            if clip and v < 0.0:
                v = 0.05
            u[k + 1, l + 1] = v


@pytest.mark.parametrize("fine,clip", [(True, False), (True, True), (False, False)])
def test_adi_sweep_equals_reference(fine, clip):
    rng = np.random.default_rng(int(fine) + 2 * int(clip))
    mx, my = 7, 5
    aw, ae, as_, an = (rng.random((mx, my)) for _ in range(4))
    ap = aw + ae + as_ + an + 0.3 * rng.random((mx, my))
    b = rng.standard_normal((mx, my))
    u = rng.standard_normal((mx + 2, my + 2))
    ref = u.copy()
    for _ in range(3):
        _sweep_ref(aw, ae, as_, an, ap, b, ref, clip, fine)
    lf, bf = sweep_factor_arrays(mx + 2, my + 2)
    sweep_factors(aw, ae, as_, an, ap, lf, bf)
    sw = sweep_work(mx + 2, my + 2)
    for _ in range(3):
        adi_sweep(aw, ae, as_, an, ap, b, u, clip, fine, sw, lf, bf)
    assert np.array_equal(u, ref)
    if clip:
        assert (u[1:-1, 1:-1] >= 0.0).all()


def test_newton_factor_reuse_matches_fresh_solve():
    """A second nearby transient call reuses the factors (no new factorisation) and
    reaches the converged solution a fresh solver finds."""
    nx = ny = 34
    yl = 0.8
    x, y = uniform_grid(nx, ny, yl)
    hxy, faces = step_recess(x, y, xs=0.55, depth=1.5)
    flow = FlowModel.from_mean_free_path(5, MFP)
    st = ReynoldsSettings(flow, akmax=1e-6, solver="newton")
    bx = np.full((nx, ny), 300.0)
    by = np.full((nx, ny), 10.0)
    clr0 = film_clearance(hxy, faces, x, y, Attitude(1.0, -2.0, 0.1), yl)
    s = ReynoldsSolver(x, y, st)
    p0 = s.steady(clr0, bx, by).p
    s.transient(clr0, bx, by, clr0.h, p0, 1e-6, 1e4, 1e3)    # factors of the transient
    clr1 = film_clearance(hxy, faces, x, y, Attitude(0.999, -2.0, 0.1), yl)
    ns = s._ws.newton_solver()
    f0 = ns.factorisations
    r1 = s.transient(clr1, bx, by, clr0.h, p0, 1e-6, 1e4, 1e3)
    assert ns.factorisations == f0 and r1.residual < st.akmax * st.newton_tol_factor
    fresh = ReynoldsSolver(x, y, st).transient(clr1, bx, by, clr0.h, p0, 1e-6, 1e4, 1e3)
    assert fresh.residual < st.akmax * st.newton_tol_factor
    assert np.abs(r1.p - fresh.p).max() < 1e-6 * p0.max()
    assert np.abs(r1.p - p0).max() > 1e-4               # the attitude change has a signal
