"""The dissertation's six refinement indicators (eqs. 4.59-4.64, ../shared/spec/fe-refinement.md)
on fields whose indicator values follow by hand from the formulas, the marking, the forward
refinement loop, and SUPG discontinuity capturing on a coarse TFC3 mesh."""
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.airbearing.fe.bearing_fe import FEBearing
from cml_dluls.airbearing.fe.indicators import dissertation_indicator
from cml_dluls.airbearing.fe.refine import CRITERIA, Marking, adapt_forward, indicator
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.clearance import Attitude

from _fe_conditions import COND, FK, HM

# unit square split along its diagonal: element 0 = (0,0),(1,0),(1,1); 1 = (0,0),(1,1),(0,1)
SQUARE = M.FEMesh(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float),
                  np.array([[0, 1, 2], [0, 2, 3]]), np.array([[0, 1], [1, 2], [2, 3], [3, 0]]),
                  1.0)
SQ_COND = BearingConditions(omega=COND.omega, ra=COND.ra, ske=COND.ske, xg=0.5, yl=1.0,
                            xl=COND.xl, amu=COND.amu, p0=COND.p0, hm=HM)
CONTINUUM = FlowModel.from_mean_free_path(0, 6.86e-8, HM)
SLIDERS = Path(__file__).resolve().parents[2] / "shared" / "data" / "sliders"


def _field(p, att, flow=FK):
    b = FEBearing(SQUARE, None, SQ_COND, flow)
    return b, SimpleNamespace(p=np.asarray(p, float), clearance=b.clearance(att))


def test_pressure_clearance_and_gradient_indicators_by_hand():
    # P = 2 + 3x + 4y, H = 1.5 (parallel film): ∫|P| = A P(centroid), ∫|∇P| = 5 A, 1/(1.5 A)
    xy = SQUARE.nodes
    b, s = _field(2 + 3 * xy[:, 0] + 4 * xy[:, 1], Attitude(1.5, 0.0, 0.0))
    cen = np.array([[2 / 3, 1 / 3], [1 / 3, 2 / 3]])
    np.testing.assert_allclose(dissertation_indicator(b, s, "pressure"),
                               0.5 * (2 + 3 * cen[:, 0] + 4 * cen[:, 1]), rtol=1e-12)
    np.testing.assert_allclose(dissertation_indicator(b, s, "pressure_gradient"), [2.5, 2.5],
                               rtol=1e-12)
    np.testing.assert_allclose(dissertation_indicator(b, s, "clearance"), [1 / 0.75, 1 / 0.75],
                               rtol=1e-12)
    # a globally linear P has no gradient jump
    assert np.abs(dissertation_indicator(b, s, "flux_jump")).max() < 1e-12
    # absolute value: P negative everywhere gives the same magnitude
    b2, s2 = _field(-(2 + 3 * xy[:, 0] + 4 * xy[:, 1]), Attitude(1.5, 0.0, 0.0))
    np.testing.assert_allclose(dissertation_indicator(b2, s2, "pressure"),
                               dissertation_indicator(b, s, "pressure"), rtol=1e-12)


def test_flux_jump_of_a_kink_along_the_diagonal():
    # P = 1 at (1,1), 0 elsewhere: P = y on element 0, P = x on element 1; across the
    # diagonal (length √2, normal (1,-1)/√2) [[∇P]]·n = ((0,1)-(1,0))·n = -√2 -> |ℓ ·| = 2
    b, s = _field([0.0, 0.0, 1.0, 0.0], Attitude(1.0, 0.0, 0.0))
    np.testing.assert_allclose(dissertation_indicator(b, s, "flux_jump"), [2.0, 2.0],
                               rtol=1e-12)


def test_streamwise_clearance_and_residual_of_a_taper():
    # P = 1, H = h0 - hx0 (1 - x): ∇H = (hx0, 0); R = Λ·∇(PH) = Λx hx0 (∇P = 0)
    hx0 = 0.8
    b, s = _field(np.ones(4), Attitude(2.0, hx0, 0.0))
    lam = b.solver.lam_q                         # bearing numbers at the Gauss points (input)
    w = 0.5 / 3.0
    want_sc = w * (np.abs(lam[..., 0] * hx0) / np.hypot(lam[..., 0], lam[..., 1])).sum(1)
    np.testing.assert_allclose(dissertation_indicator(b, s, "streamwise_clearance"), want_sc,
                               rtol=1e-12)
    # Λx is affine and of one sign: ∫|Λx hx0| dA = A hx0 |Λx(centroid)|
    cen = SQUARE.centroids
    from cml_dluls.airbearing.fe.bearing_fe import bearing_numbers_at
    lx = bearing_numbers_at(cen, SQ_COND)[:, 0]
    np.testing.assert_allclose(dissertation_indicator(b, s, "residual"), 0.5 * hx0 * np.abs(lx),
                               rtol=1e-10)


def test_residual_with_pressure_gradient_continuum_flow():
    # continuum flow: k = P H³; H = h0 constant, P = 1 + a x: R = h0 Λx a - h0³ a² (∆P = 0)
    h0, a = 1.2, 0.5
    xy = SQUARE.nodes
    b, s = _field(1 + a * xy[:, 0], Attitude(h0, 0.0, 0.0), CONTINUUM)
    # independent quadrature: a fine barycentric lattice on each element
    k = 200
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    keep = i + j < k
    l1, l2 = (i[keep] + 1 / 3) / k, (j[keep] + 1 / 3) / k
    from cml_dluls.airbearing.fe.bearing_fe import bearing_numbers_at
    want = []
    for tri in SQUARE.tris:
        p = SQUARE.nodes[tri]
        pts = p[0] + l1[:, None] * (p[1] - p[0]) + l2[:, None] * (p[2] - p[0])
        lx = bearing_numbers_at(pts, SQ_COND)[:, 0]
        r = h0 * lx * a - h0 ** 3 * a * a
        want.append(np.abs(r).mean() * 0.5)
    np.testing.assert_allclose(dissertation_indicator(b, s, "residual"), want, rtol=2e-3)


def test_forms_select_the_set_and_names_are_checked():
    b, s = _field([0.0, 0.0, 1.0, 0.0], Attitude(1.0, 0.0, 0.0))
    assert np.allclose(indicator(b, s, "flux_jump", "dissertation"), [2.0, 2.0])
    with pytest.raises(ValueError):
        indicator(b, s, "flux_jump", "other")
    with pytest.raises(ValueError):
        dissertation_indicator(b, s, "curvature")


def test_marking_selects_the_elements_along_a_kink():
    # P = 1 + |x - 0.5| on a mesh with a line at x = 0.5: only elements with an edge on
    # that line have a gradient jump; the 'fraction' marking of their count takes them
    segs = np.concatenate([M.outline_lines(1.0), [[[0.5, 0.0], [0.5, 1.0]]]])
    mesh = M.mesh_from_lines(segs, 1.0, M.MeshOptions(edge_h=0.1, h_max=0.1))
    b = FEBearing(mesh, None, SQ_COND, FK)
    p = 1.0 + np.abs(mesh.nodes[:, 0] - 0.5)
    s = SimpleNamespace(p=p, clearance=b.clearance(Attitude(1.0, 0.0, 0.0)))
    eta = dissertation_indicator(b, s, "flux_jump")
    xs = mesh.nodes[mesh.tris, 0]
    on_line = (np.abs(xs - 0.5) < 1e-12).sum(1) == 2          # an edge on x = 0.5
    assert on_line.sum() > 4
    assert np.all(eta[~on_line] < 1e-12) and np.all(eta[on_line] > 0.01)
    sel = Marking("fraction", fraction=on_line.sum() / mesh.n_elements)(eta)
    assert np.array_equal(sel, on_line)
    # Dörfler bulk with θ = 1 takes every element with a non-zero indicator, and no other
    bulk = Marking("bulk", theta=1.0 - 1e-12, min_fraction=0.0)(eta)
    assert np.array_equal(bulk, on_line)


def test_forward_refinement_adds_nodes_and_converges_the_force():
    # flat inclined slider: refining by each dissertation criterion moves the force toward
    # the fine-mesh force of a uniformly refined mesh
    fine = FEBearing(M.rectangle_mesh(0.8235, 0.01), None, COND, FK)
    att = Attitude(2.0, -9.0, 0.0)
    f_ref = fine.load_vector(fine.solve(att).p)[0]
    m0 = M.rectangle_mesh(0.8235, 0.1)
    for crit in ("pressure_gradient", "flux_jump", "residual"):
        steps = adapt_forward(lambda m: FEBearing(m, None, COND, FK), m0, att, crit,
                              forms="dissertation", max_nodes=3000, max_steps=6)
        n = [s.n_nodes for s in steps]
        e = [abs(s.load[0] / f_ref - 1) for s in steps]
        assert all(b > a for a, b in zip(n, n[1:])) and len(n) >= 3
        assert e[-1] < 0.5 * e[0], (crit, e)


@pytest.fixture(scope="module")
def tfc3():
    from cml_dluls.airbearing.cmlair.air import cmlair_air
    from cml_dluls.airbearing.fe.steady_fe import flow_model
    from cml_dluls.geometry.rails import CMLAIR_OPTIONS, prepare_geometry
    from cml_dluls.io.rail import read_rail
    from cml_dluls.io.rundat import read_run_dat
    case = SLIDERS / "tfc-TFC3"
    run = read_run_dat(case / "run.dat")
    air = cmlair_air(run, run.altitudes[0])
    geom = prepare_geometry(read_rail(case / "rail.dat"), hm=HM, options=CMLAIR_OPTIONS)
    cond = BearingConditions(omega=2 * math.pi * 10000 / 60, ra=0.027, ske=-math.radians(5.5),
                             xg=0.5, yl=geom.yl, xl=geom.xl, amu=air.mu, p0=air.p0, hm=HM)
    att = Attitude.from_physical(6.88e-9, 126.6e-6, 0.0, geom.xl, HM)
    return geom, cond, flow_model(int(run.imodel), air.mfp), att


def _solve(geom, cond, flow, att, mesh, dc):
    b = FEBearing(mesh, geom, cond, flow)
    b.solver.dc = dc
    s = b.solve(att)
    assert s.stats.converged
    return b, s


def test_discontinuity_capturing_removes_the_coarse_mesh_undershoot(tfc3):
    geom, cond, flow, att = tfc3
    # the physical sub-ambient minimum: a fine dense-edge mesh (45 000 nodes), plain SUPG
    fine = M.mesh_slider(geom, M.MeshOptions(edge_h=0.002, h_max=0.01))
    bf, sf = _solve(geom, cond, flow, att, fine, 0.0)
    pmin = sf.p.min()
    assert 0.1 < pmin < 0.15
    coarse = M.uniform_mesh(geom, 5e-4)                   # uniform, wall lines meshed
    _, s0 = _solve(geom, cond, flow, att, coarse, 0.0)
    _, s1 = _solve(geom, cond, flow, att, coarse, 0.05)
    assert s0.p.min() < pmin - 0.03                       # SUPG alone undershoots
    assert s1.p.min() >= pmin - 0.005                     # capturing removes it
    # and leaves the fine-mesh force nearly unchanged (against the positive force, the
    # net force being a small difference of the positive and sub-ambient parts)
    _, sf1 = _solve(geom, cond, flow, att, fine, 0.05)
    assert abs(sf1.forces.fl - sf.forces.fl) < 0.01 * sf.forces.fp / (
        cond.p0 * cond.xl ** 2 / 9.81)


def test_discontinuity_capturing_jacobian_is_exact(tfc3):
    geom, cond, flow, att = tfc3
    b = FEBearing(M.uniform_mesh(geom, 5e-4), geom, cond, flow)
    b.solver.dc = 0.3
    clr = b.clearance(att)
    p = 1.0 + 0.5 * np.random.default_rng(1).random(b.mesh.n_nodes)
    R, J = b.solver.assemble(p, clr)
    d = 1e-6 * np.random.default_rng(2).standard_normal(p.size)
    fd = (b.solver.assemble(p + d, clr, jac=False)[0]
          - b.solver.assemble(p - d, clr, jac=False)[0]) / 2
    assert np.abs(fd - J @ d).max() < 1e-6 * np.abs(J @ d).max()


def test_criteria_names_shared():
    from cml_dluls.airbearing.fe import indicators
    assert CRITERIA == indicators.CRITERIA
