"""Transient Reynolds step (backward Euler on P·H, §6.4): mass conservation and the
steady limit (issue 3, acceptance 5).

Mass balance is evaluated independently of the solver: face mass fluxes are computed
here from the returned pressure with Patankar's power-law flux (continuum flow factor),
J = F·P_A + (D·A(|Pe|) + max(−F, 0))·(P_A − P_B) across a face from node A to node B,
D = P_f·h³/δ, F = h·Λ̄.  Summed over the film, the storage σ/ω0·Σ(PH − P_old H_old)ΔxΔy/Δt
plus the net outflow through the boundary must vanish to the solver tolerance.
"""
from __future__ import annotations

import numpy as np
import pytest

from _fv_geometry import step_recess, uniform_grid
from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings

YL = 0.8235
COND = BearingConditions(omega=2 * np.pi * 10000 / 60, ra=0.027, ske=-0.096, xg=0.5, yl=YL,
                         xl=8.5e-4, amu=1.806e-5, p0=101325.0)
FREQ = 1.0e4          # 10 kHz
AMP = 0.1             # 1 nm in units of h_m = 10 nm
DT = 2.5e-6


def sub_flux(pa, pb, h, lam_sum, delta, flow=None):
    pn = 0.5 * (pa + pb) * h
    qn = pn if flow is None else flow.qn(pn)          # Q·P_f·h (continuum: P_f·h)
    d = qn * h * h / delta
    f = h * lam_sum / 2.0
    a = np.maximum(0.0, (1.0 - 0.1 * np.abs(f / d)) ** 5)
    return f * pa + (d * a + np.maximum(-f, 0.0)) * (pa - pb)


def face_flux(pa, pb, hmin, hmax, phi, lam_sum, delta, flow=None):
    return phi * sub_flux(pa, pb, hmin, lam_sum, delta, flow) + (1 - phi) * sub_flux(
        pa, pb, hmax, lam_sum, delta, flow)


def mass_balance(ab, state, previous, dt, flow=None):
    """(storage + boundary outflow, scale) for one accepted step."""
    x, y = ab.x, ab.y
    c = state.clearance
    p = state.p
    bx, by = ab.bearing.bx, ab.bearing.by
    dx = np.zeros(x.size)
    dy = np.zeros(y.size)
    dx[1:-1] = (x[2:] - x[:-2]) / 2
    dy[1:-1] = (y[2:] - y[:-2]) / 2
    area = np.outer(dx, dy)[1:-1, 1:-1]
    storage = (ab.sigma / ab.omega0 / dt * area
               * (c.h * p - previous.clearance.h * previous.p)[1:-1, 1:-1])
    # x-direction flux through every west face i = 1..nx-1 (between nodes i-1 and i), rows 1..ny-2
    js = slice(1, -1)
    jx = face_flux(p[:-1, js], p[1:, js], c.hyd[1:, js], c.hyu[1:, js], c.eta[1:, js],
                   bx[:-1, js] + bx[1:, js], (x[1:] - x[:-1])[:, None], flow) * dy[None, js]
    # y-direction flux through every south face j = 1..ny-1, columns 1..nx-2
    is_ = slice(1, -1)
    jy = face_flux(p[is_, :-1], p[is_, 1:], c.hxl[is_, 1:], c.hxr[is_, 1:], c.zta[is_, 1:],
                   by[is_, :-1] + by[is_, 1:], (y[1:] - y[:-1])[None, :], flow) * dx[is_, None]
    # per CV: outflow = east − west + north − south; interior faces cancel in the sum
    net_cv = (jx[1:, :] - jx[:-1, :]) + (jy[:, 1:] - jy[:, :-1])
    boundary_out = jx[-1, :].sum() - jx[0, :].sum() + jy[:, -1].sum() - jy[:, 0].sum()
    total = storage.sum() + boundary_out
    scale = np.abs(storage).sum() + np.abs(jx[[0, -1], :]).sum() + np.abs(jy[:, [0, -1]]).sum()
    per_cv = np.abs(storage + net_cv).max() / np.abs(net_cv).max()
    return total, scale, per_cv, abs(storage.sum())


@pytest.fixture(scope="module")
def geometry():
    nx = ny = 34
    x, y = uniform_grid(nx, ny, YL)
    hxy, faces = step_recess(x, y, xs=0.3, depth=20.0)     # leading-edge step, 200 nm deep
    return x, y, hxy, faces


@pytest.mark.parametrize("solver", ["newton", "legacy"])
def test_oscillation_conserves_mass_and_returns_to_steady(geometry, solver):
    x, y, hxy, faces = geometry
    settings = ReynoldsSettings(FlowModel.from_mean_free_path(0, 63.5e-9), idisc=1,
                                akmax=1e-10, solver=solver)
    ab = FVAirBearing(x, y, hxy, faces, COND, settings)
    base = Attitude(1.0, -5.0, 0.0)
    steady = ab.solve_steady(base)
    f_steady = steady.forces.f
    prev = steady
    worst = 0.0
    worst_cv = 0.0
    swing = 0.0
    for n in range(1, 41):                      # one period of the 10 kHz oscillation
        z = AMP * np.sin(2 * np.pi * FREQ * n * DT)
        cur = ab.step(Attitude(base.hmin + z, base.hx0, base.hy), DT, prev)
        total, scale, per_cv, stored = mass_balance(ab, cur, prev, DT)
        worst = max(worst, abs(total) / scale)
        worst_cv = max(worst_cv, per_cv)
        swing = max(swing, stored / scale)
        prev = cur
    assert worst < 1e-8          # global balance: storage = inflow through the edges
    assert worst_cv < 1e-3       # each CV balances to the local solver residual
    assert swing > 1e-3        # the squeeze storage is a real part of the balance
    forces = []
    for n in range(80):                         # attitude stops moving
        prev = ab.step(base, DT, prev)
        forces.append(prev.forces.f)
    forces = np.array(forces)
    assert abs(forces[0] - f_steady) / f_steady > 1e-4         # still transient at first
    assert abs(forces[-1] - f_steady) / f_steady < 1e-6
    # once at rest the backward-Euler step reproduces the steady solution exactly
    again = ab.step(base, DT, steady)
    assert abs(again.forces.f - f_steady) / f_steady < 1e-9
    assert abs(again.forces.xf - steady.forces.xf) < 1e-9


def test_squeeze_film_resists_approach(geometry):
    """A slider moving towards the disk (H decreasing) carries more load than the steady
    solution at the same spacing (squeeze term sign)."""
    x, y, hxy, faces = geometry
    settings = ReynoldsSettings(FlowModel.from_mean_free_path(5, 63.5e-9), akmax=1e-9)
    ab = FVAirBearing(x, y, hxy, faces, COND, settings)
    a0 = Attitude(1.0, -5.0, 0.0)
    a1 = Attitude(0.95, -5.0, 0.0)
    s0 = ab.solve_steady(a0)
    moving = ab.step(a1, DT, s0)
    s1 = ab.solve_steady(a1)
    assert moving.forces.f > s1.forces.f
    receding = ab.step(Attitude(1.05, -5.0, 0.0), DT, s0)
    assert receding.forces.f < ab.solve_steady(Attitude(1.05, -5.0, 0.0)).forces.f


def test_tfc3_oscillation_conserves_mass():
    """Same balance on the real TFC3 slider (oracle 66 x 66 grid, many two-height faces,
    Fukui-Kaneko table, legacy profile and solver), with the FK flux computed from the
    tabulated flow factor."""
    from test_reynolds_oracle import Case
    from conftest import ORACLE

    case = Case(ORACLE / "flying")
    x = np.loadtxt(ORACLE / "flying" / "expected-legacy" / "x.dat")
    y = np.loadtxt(ORACLE / "flying" / "expected-legacy" / "y.dat")
    for solver in ("legacy", "newton"):
        ab = case.bearing(x, y, solver)
        base = case.attitude
        prev = ab.solve_steady(base)
        f0 = prev.forces.f
        worst = 0.0
        for n in range(1, 11):
            z = AMP * np.sin(2 * np.pi * FREQ * n * DT)
            att = Attitude(base.hmin + z, base.hx0, base.hy)
            cur = ab.step(att, DT, prev)
            total, scale, _, _ = mass_balance(ab, cur, prev, DT, case.settings.flow)
            # the imbalance is a sum of CV residuals, so |imbalance| <= R * sum|a_P P|
            # with R the residual norm the solver reports (legacy: < akmax = 1e-6)
            c = ab.solver.coefficient_arrays(cur.clearance, ab.bearing.bx, ab.bearing.by,
                                             cur.p, prev.clearance.h, prev.p, DT, ab.sigma,
                                             ab.omega0)
            bound = cur.residual * np.abs(c.ap * cur.p[1:-1, 1:-1]).sum()
            assert abs(total) <= bound * (1 + 1e-6) + 1e-12 * scale
            assert cur.residual < case.settings.akmax
            worst = max(worst, abs(total) / scale)
            prev = cur
        assert worst < 1e-4
        assert abs(prev.forces.f - f0) / f0 > 1e-3                # the film did respond
