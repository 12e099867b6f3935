"""The FE air bearing as a full alternative to FV in the time loop (``--air-bearing fe``):
disk topography and slider roughness in the FE film, the boundary-element impact model on
the FE nodes, the FE film's own (algorithmic) stiffness, and the FE steady balance of a
deck that an FE run starts from and stays at."""
from __future__ import annotations

import shutil
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.airbearing.fe.air_bearing import FEAirBearing, FEFloor
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.contact.bem import effective_modulus, hertz
from cml_dluls.contact.fe_impact import FEImpactModel
from cml_dluls.profiles import CORRECTED

from _fe_conditions import flat_bearings
from test_topography import NO_ROUGH, NO_TOPO

FLYING = ORACLE / "flying"
ATT = Attitude(3.0, -8.5, 0.0)

#: waviness, a zone and a 3 nm asperity on the disk, waviness on the slider
TOPO = """nf_wave nf_zone nf_asper
1  1  1
waves: ftype fmag fang fxwlth fywlth fxdm fydm fras frae
0  5.0e-10  0.0  2.0e-4  0.0  0.0  0.0  0.020  0.030
zones: frp1 fht1 frp2 fht2 frp3 fht3
0.026  0.0  0.027  2.0e-10  0.028  0.0
asperities: fatype famag faang fxloc fyloc faxdm faydm
1  3.0e-9  0.0  -2.0e-4  0.0  4.0e-5  4.0e-5
1.0e-7 2.0e-7 3.0e-7
"""
ROUGH = """ns_wave ns_asper
1  0
waves: stype smag sang sxwlth sywlth sxdm sydm
0  1.0e-10  0.0  1.0e-4  0.0  0.0  0.0
asperities: satype samag saang sxloc syloc saxdm saydm
"""


def _topography_case(tmp_path):
    d = tmp_path / "topo"
    d.mkdir()
    for f in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(FLYING / f, d / f)
    s = (FLYING / "dynluls.def").read_text()
    assert NO_TOPO in s and NO_ROUGH in s
    (d / "dynluls.def").write_text(s.replace(NO_TOPO, TOPO).replace(NO_ROUGH, ROUGH))
    return d


def _grid_mesh(x, y, yl):
    """Two triangles per FV grid cell: every FE node is an FV grid node."""
    X, Y = np.meshgrid(x, y, indexing="ij")
    nodes = np.stack([X.ravel(), Y.ravel()], axis=1)
    ny = y.size
    i, j = np.meshgrid(np.arange(x.size - 1), np.arange(ny - 1), indexing="ij")
    a = (i * ny + j).ravel()
    b, c, d = a + ny, a + ny + 1, a + 1
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return M.FEMesh(nodes, tris, np.zeros((0, 2), int), yl)


def test_topography_enters_the_fe_film_as_the_fv_film_at_shared_nodes(tmp_path):
    """Disk waviness, zone, asperity and slider roughness: at every node the FE film
    shares with the FV grid, the floor term and the change of the clearance it causes are
    those of the FV film (the FV values are the reference), at several times and travels."""
    from cml_dluls.case import read_case
    from cml_dluls.simulation.setup import build_model
    model = build_model(read_case(_topography_case(tmp_path)), CORRECTED)
    topo, fv = model.topography, model.bearing
    assert topo is not None
    fe = FEAirBearing(fv, model.geom, _grid_mesh(fv.x, fv.y, fv.conditions.yl))
    b = fv.numbers
    ra, ske = b.ra / model.xl, b.ske
    att = model.attitude0
    seen = 0.0
    for t, dfx in ((0.0, 0.0), (3.0e-7, 0.4), (1.1e-6, 1.7)):
        hf = topo.node_floor(t, dfx, ra, ske)
        grid_term = topo.film_term(hf)            # what the FV film adds (stepper._floor)
        fl = fe.film_floor(topo, hf, t, dfx, ra, ske)
        assert isinstance(fl, FEFloor)
        np.testing.assert_array_equal(fl.grid, grid_term)
        np.testing.assert_array_equal(fl.nodes.reshape(grid_term.shape), grid_term)
        seen = max(seen, float(np.abs(grid_term).max()))
        # the clearance change at the nodes (corrected: boundary nodes too)
        d_fv = fv.clearance(att, grid_term).h - fv.clearance(att).h
        d_fe = (fe.clearance(att, fl).fe.h_nodes - fe.clearance(att).fe.h_nodes)
        np.testing.assert_allclose(d_fe.reshape(d_fv.shape), d_fv, rtol=0, atol=1e-12)
    assert seen > 0.05                              # > 0.5 nm somewhere: the test bites


def test_fe_impact_is_the_bem_model_and_matches_hertz():
    """Sphere (R = 1 mm) pressed 9 nm into the half-space, contact radius 3 um = 0.3 L on a
    mesh of elements below 4e-4 L^2 (the full kernel): force within 3 % of Hertz, moments
    those of the force at the sphere's centre (signs of the corrected impact model:
    f (x - xg) L, f (y - yl/2 - yg) L).  A radius of effect drops coefficients, so the
    displacement is under-estimated and the force over-estimated, less so for a larger
    radius (dissertation section 3.4)."""
    e, nu = 1.0e11, 0.3
    xl, hm, R, delta = 1.0e-5, 1.0e-8, 1.0e-3, 9.0e-9
    coarse = M.rectangle_mesh(1.0, 0.05)
    mesh = M.refine(coarse, np.full(coarse.n_elements, 4e-4))
    nodes = mesh.nodes
    areas = np.bincount(mesh.tris.ravel(), weights=np.repeat(mesh.areas / 3.0, 3),
                        minlength=mesh.n_nodes)
    x0, y0, xg, yg, yl = 0.55, 0.45, 0.5, 0.0, 1.0
    r2 = ((nodes[:, 0] - x0) ** 2 + (nodes[:, 1] - y0) ** 2) * xl * xl
    h = (-delta + r2 / (2 * R)) / hm
    clr = SimpleNamespace(fe=SimpleNamespace(h_nodes=h))
    model = FEImpactModel(nodes, areas, e, nu, radius=None)
    r = model(x=None, y=None, h=None, hm=hm, xl=xl, yl=yl, xg=xg, yg=yg, clearance=clr)
    _a, f_hertz, _p0 = hertz(R, delta, effective_modulus(e, nu))
    assert r.force == pytest.approx(f_hertz, rel=0.03)
    # centre of the contact force within 0.01 L (3 % of the contact radius) of the sphere's
    assert r.pitch_moment / (r.force * xl) + xg == pytest.approx(x0, abs=0.01)
    assert r.roll_moment / (r.force * xl) + 0.5 * yl + yg == pytest.approx(y0, abs=0.01)
    assert r.n_contact > 200
    forces = []
    for re_ in (0.2, 0.4):                      # 2/3 and 4/3 contact radii (units of L)
        mr = FEImpactModel(nodes, areas, e, nu, radius=re_, dense_limit=0)
        forces.append(mr(x=None, y=None, h=None, hm=hm, xl=xl, yl=yl, xg=xg, yg=yg,
                         clearance=clr).force)
    assert forces[0] > forces[1] > r.force
    # no overlap: no force
    clr0 = SimpleNamespace(fe=SimpleNamespace(h_nodes=h + 2 * delta / hm))
    assert model(x=None, y=None, h=None, hm=hm, xl=xl, yl=yl, xg=xg, yg=yg,
                 clearance=clr0).force == 0.0


def test_build_model_uses_bem_impact_and_fe_film_under_fe():
    from cml_dluls.case import read_case
    from cml_dluls.contact.impact import BulkImpactModel
    from cml_dluls.simulation.setup import build_model
    case = read_case(FLYING)
    m = build_model(case, CORRECTED, air_bearing="fe")
    assert isinstance(m.impact, FEImpactModel) and isinstance(m.bearing, FEAirBearing)
    assert m.impact.nodes.shape == m.bearing.mesh.nodes.shape
    # the lumped areas tile the slider
    assert m.impact.areas.sum() == pytest.approx(m.yl, rel=1e-9)
    assert isinstance(build_model(case, CORRECTED).impact, BulkImpactModel)


@pytest.fixture(scope="module")
def bearings():
    return flat_bearings(0.03)


def _loads(forces):
    return np.array([forces.f, forces.f * forces.xf, forces.f * forces.yf])


def test_coupling_stiffness_is_the_fe_steps_own(bearings):
    """force_sensitivity of an FE time step = central differences of the FE step's own
    loads in the attitude (old level held); the FV film's stiffness at the same attitude
    differs by more than that tolerance, so a coupling fed with it would fail here."""
    fv, fe = bearings
    dt = 1.0e-7
    s0 = fe.solve_steady(ATT)
    st = fe.step(ATT, dt, s0)
    per_l = np.array([1.0, fe.conditions.xl, fe.conditions.xl])[:, None]   # N·m -> N·L
    k = fe.force_sensitivity(st) / per_l
    base = np.array([ATT.hmin, ATT.hx0, ATT.hy])
    eps = (1e-3, 1e-2, 1e-2)
    fd = np.empty((3, 3))
    fd_fv = np.empty((3, 3))
    v0 = fv.solve_steady(ATT)
    for j in range(3):
        d = np.zeros(3)
        d[j] = eps[j]
        lp = _loads(fe.step(Attitude(*(base + d)), dt, s0).forces)
        lm = _loads(fe.step(Attitude(*(base - d)), dt, s0).forces)
        fd[:, j] = (lp - lm) / (2 * eps[j])
        vp = _loads(fv.step(Attitude(*(base + d)), dt, v0).forces)
        vm = _loads(fv.step(Attitude(*(base - d)), dt, v0).forces)
        fd_fv[:, j] = (vp - vm) / (2 * eps[j])
    scale = np.abs(fd).max(axis=0)
    tol = 2e-3
    assert np.all(np.abs(k - fd) <= tol * scale)
    assert np.any(np.abs(fd_fv - fd) > 5 * tol * scale)
    # the time-discretised stiffness is not the steady one (squeeze term)
    ks = fe.force_sensitivity(s0) / per_l
    assert np.any(np.abs(ks - k) > 10 * tol * scale)


def _fh_pitch(d):
    from cml_dluls.io.tables import read_table
    a = read_table(d / "fhhist.dat")
    return a[:, 0], a[:, 1], a[:, 2]


def test_fe_run_from_the_fe_steady_balance_stays_there(tmp_path):
    """``run --air-bearing fe --start steady``: the FE balance of the deck (FE loads, FE
    Jacobian) is where the FE time loop (FE forces at t = 0 and in every step) stays; the FV
    answer of the same deck (the oracle's settled run) is > 1 % away, so a balance or a
    t = 0 force taken from the FV film would make the run drift by that much."""
    from cml_dluls.case import read_case
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.deck_steady import with_start
    from cml_dluls.simulation.setup import build_model
    case = read_case(FLYING)
    model = with_start(case, build_model(case, CORRECTED, air_bearing="fe"), "steady")
    run_model(model, tmp_path, max_steps=4)
    t, fh, pitch = _fh_pitch(tmp_path)
    att = model.attitude0
    assert fh[0] == pytest.approx(att.hmin * model.hm, rel=1e-6)
    assert pitch[0] == pytest.approx(-att.hx0 * model.hm / model.xl, rel=1e-6)
    assert t.size == 5
    np.testing.assert_allclose(fh, fh[0], rtol=2e-4)
    np.testing.assert_allclose(pitch, pitch[0], rtol=2e-4)
    _t, fh_fv, _p = _fh_pitch(FLYING / "expected-corrected")
    assert abs(fh[0] - fh_fv[-1]) > 0.01 * fh_fv[-1]


def test_fe_variable_steps_from_the_fe_steady_balance_stay_there(tmp_path):
    """``run --air-bearing fe --time-step adaptive --start steady``: the steps grow to dt_max
    (the film at rest has nothing to resolve) and every output row stays at the FE balance,
    as the fixed-step FE run does; the outputs keep the deck's time grid."""
    from cml_dluls.case import read_case
    from cml_dluls.io.tables import read_table
    from cml_dluls.simulation.adaptive import AdaptiveSettings
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.deck_steady import with_start
    from cml_dluls.simulation.setup import build_model
    case = read_case(FLYING)
    model = with_start(case, build_model(case, CORRECTED, air_bearing="fe"), "steady")
    n_rows = 60
    settings = AdaptiveSettings.for_model(model)
    run_model(model, tmp_path, max_steps=n_rows, adaptive=settings)
    t, fh, pitch = _fh_pitch(tmp_path)
    assert t.size == n_rows + 1
    np.testing.assert_allclose(np.diff(t), model.dt, rtol=1e-6)
    att = model.attitude0
    np.testing.assert_allclose(fh, att.hmin * model.hm, rtol=2e-4)
    np.testing.assert_allclose(pitch, -att.hx0 * model.hm / model.xl, rtol=2e-4)
    ts = read_table(tmp_path / "timestep.dat")
    assert ts.shape[0] < n_rows / 4                      # far fewer steps than rows
    assert np.max(ts[:, 1]) == pytest.approx(settings.dt_max, rel=1e-9)


def last_period(t, y, smooth=10e-6):
    """(start, end) of the last full period of the slow oscillation of ``y(t)``: from the
    third-last to the last crossing of its mean over the record's second half, on ``y``
    smoothed by a moving mean over ``smooth`` seconds (the air-bearing modes average out)."""
    dt = t[1] - t[0]
    k = max(1, int(round(smooth / dt)))
    ys = np.convolve(y, np.ones(k) / k, mode="valid")
    ts = t[k - 1:]
    d = ys - ys[ys.size // 2:].mean()
    cross = np.nonzero(np.sign(d[:-1]) != np.sign(d[1:]))[0]
    assert cross.size >= 3, "less than one full period of the slow oscillation"
    return ts[cross[-3]], ts[cross[-1]]


@pytest.mark.slow
def test_fe_run_of_steady98_settles_at_the_fe_steady_solve(tmp_path):
    """``run --air-bearing fe`` of steady-98 from the deck's attitude (600 us, start-up
    crash with BEM impact included) settles at ``steady --air-bearing fe`` of the deck on the
    same mesh: FH and pitch averaged over the last full period of the slow oscillation
    within 0.1 %.  The deck's HGA has a lightly damped pitch mode of about 2.5 kHz: the
    50-us means of pitch swing by +-2 % and decay by about a tenth per period (a 3 ms FV run
    of the deck), so a 50-us mean at 600 us is 1.7 % off the steady pitch for the FV film as
    for the FE one; over one period both are within 0.02 % of their steady answers."""
    from cml_dluls.api import steady
    from cml_dluls.simulation import run
    src = ORACLE / "steady-98"
    d = tmp_path / "s98"
    d.mkdir()
    for f in ("dynluls.def", "rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(src / f, d / f)
    st = steady(d, air_bearing="fe")
    run(d, air_bearing="fe", out=d)
    t, fh, pitch = _fh_pitch(d)
    assert t[-1] == pytest.approx(600.1e-6)
    t0, t1 = last_period(t, pitch)
    assert 200e-6 < t1 - t0 < 800e-6
    last = (t >= t0) & (t < t1)
    assert fh[last].mean() == pytest.approx(st.fh_tec_m, rel=1e-3)
    assert pitch[last].mean() == pytest.approx(st.pitch_rad, rel=1e-3)


def test_a_step_from_or_to_a_clamped_film_is_backward_euler(bearings):
    """Crash and release as the time loop does them (docs/numerics.md §12.3, §20): three
    fine sub-steps with the slider in the disk (the FE film clamped at its crashed Gauss
    points), then coarse steps back at the flying attitude.  Every step with a clamped film
    at either level takes backward Euler from the old PH, the rule of the FV film; the
    trapezoidal rule of the time loop would carry the clamped film's residual into the
    release step as the old rate (+20 % on the slider load on this film, the growing
    bounce of steady-98), and stays trapezoidal once both levels are free."""
    from cml_dluls.airbearing.fv.clearance import CLAMP_BELOW_M, CLAMP_TO_M, clamp_crashed
    _fv, fe = bearings
    assert fe.method == "trapezoidal"
    hm = fe.conditions.hm
    crash = Attitude(-0.3, ATT.hx0, ATT.hy)
    c = fe.clearance(crash)
    assert c.crash and c.fe.crash and (c.fe.hq < CLAMP_BELOW_M / hm).sum() > 50
    used = clamp_crashed(c, hm)
    clamp = (CLAMP_BELOW_M / hm, CLAMP_TO_M / hm)
    s0 = fe.solve_steady(ATT)
    loop, ref = s0, s0.fe
    schedule = [(crash, 1e-8, clamp)] * 3 + [(ATT, 1e-7, None)] * 3
    got, want = [], []
    for k, (att, dt, cl) in enumerate(schedule):
        loop = fe.step(att, dt, loop, clearance=used if cl else None)
        rule = "euler" if k <= 3 else "trapezoidal"      # k = 3: the release step
        ref = fe.fe.step(att, dt, ref, fe.omega0, method=rule, clamp=cl)
        got.append(loop.forces.f)
        want.append(ref.forces.f)
    np.testing.assert_allclose(got, want, rtol=1e-9)
    # the release step without the rule: the trapezoidal step from the clamped level
    trap = fe.fe.step(ATT, 1e-7, _clamped_level(fe, crash, s0.fe, clamp), fe.omega0)
    assert abs(trap.forces.f - got[3]) > 0.1 * abs(got[3])


def _clamped_level(fe, crash, start, clamp):
    """The last of three clamped crash sub-steps from ``start``, marked as unclamped (so
    that the release step from it is a trapezoidal step)."""
    s = start
    for _ in range(3):
        s = fe.fe.step(crash, 1e-8, s, fe.omega0, method="euler", clamp=clamp)
    s.clamp = None
    return s


def test_fe_mesh_option_sets_the_time_loop_mesh(tmp_path):
    """``--fe-mesh EDGE,HMAX``: the FE film of the run is meshed with those sizes (its
    longest element edge is about HMAX, far more than the default's 0.025 L; fewer nodes),
    the steady balance of ``--start steady`` is solved on the same mesh; sizes that are
    not two numbers with 0 < EDGE <= HMAX, or the option without ``--air-bearing fe``,
    exit 2 naming the option."""
    import subprocess
    import sys
    from cml_dluls.airbearing.fe.mesh import MeshOptions
    from cml_dluls.case import read_case
    from cml_dluls.simulation.deck_steady import with_start
    from cml_dluls.simulation.setup import build_model
    case = read_case(FLYING)
    coarse = build_model(case, CORRECTED, air_bearing="fe", fe_mesh=MeshOptions(edge_h=0.01,
                                                                               h_max=0.08))
    default = build_model(case, CORRECTED, air_bearing="fe")

    def longest(mesh):
        p = mesh.nodes[mesh.tris]
        return max(np.linalg.norm(p[:, i] - p[:, (i + 1) % 3], axis=1).max() for i in range(3))

    assert coarse.bearing.mesh.n_nodes < 0.5 * default.bearing.mesh.n_nodes
    assert 0.04 < longest(coarse.bearing.mesh) < 0.1 and longest(default.bearing.mesh) < 0.035
    # a ready mesh (e.g. one refined at a given attitude) is taken as it is
    given = build_model(case, CORRECTED, air_bearing="fe", fe_mesh=coarse.bearing.mesh)
    assert given.bearing.mesh is coarse.bearing.mesh and given.fe_mesh is coarse.bearing.mesh
    # the balance of --start steady is that of the run's mesh: the first row of the run is
    # the FE steady answer on the coarse mesh (api.steady with the same options)
    from cml_dluls.api import steady
    from cml_dluls.simulation.controller import run_model
    st = steady(FLYING, air_bearing="fe", fe_mesh=coarse.fe_mesh)
    run_model(with_start(case, coarse, "steady"), tmp_path, max_steps=1)
    _t, fh, pitch = _fh_pitch(tmp_path)
    assert fh[0] == pytest.approx(st.fh_tec_m, rel=1e-6)
    assert pitch[0] == pytest.approx(st.pitch_rad, rel=1e-6)
    for extra in (["--air-bearing", "fe", "--fe-mesh", "0.05,0.01"],
                  ["--air-bearing", "fe", "--fe-mesh", "0.01"],
                  ["--fe-mesh", "0.01,0.05"]):
        r = subprocess.run([sys.executable, "-m", "cml_dluls", "run", str(FLYING), "--out",
                            str(tmp_path / "bad"), "--tf", "1e-7", "--quiet", *extra],
                           capture_output=True, text=True)
        assert r.returncode == 2, (extra, r.stderr)
        assert "--fe-mesh" in r.stderr and "Traceback" not in r.stderr


def test_fe_shear_has_the_fv_films_moments_about_the_pivot():
    """The Couette shear's pitch and roll moments about a pivot at height zg: the FE film
    gives the FV film's shear force (flat inclined slider, same attitude; the 1/h
    integrals agree within 1 % once the FV sum's outline half cells are counted) and its
    moments with the same lever and skew, so the shear enters an FE run's slider balance as it
    enters an FV run's.  At fixed pressure the shear follows the clearance of another
    attitude (what the coupling's shear stiffness differentiates)."""
    from cml_dluls.airbearing.fe import mesh as M
    from cml_dluls.airbearing.fe.air_bearing import FEAirBearing
    from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
    from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings
    from _fe_conditions import COND, FK, YL
    from _fv_geometry import flat_recess
    x = np.linspace(0, 1, 65)
    y = np.linspace(0, YL, 53)
    hxy, faces = flat_recess(x.size, y.size)
    fv = FVAirBearing(x, y, hxy, faces, COND, ReynoldsSettings(FK), zg=0.3)
    fe = FEAirBearing(fv, None, M.rectangle_mesh(YL, 0.03))
    a = fv.solve_steady(ATT).forces
    s = fe.solve_steady(ATT)
    b = s.forces
    assert abs(a.tshear) > 0 and abs(a.rshear) > 0
    # the FV sum runs over its interior control volumes, which leave out the half cells
    # along the outline (1/64 + 1/52 of the area here): the FE integral is that much larger
    missing = 1 / 64 + 1 / 52
    assert b.fshear == pytest.approx(a.fshear * (1 + missing), rel=1e-2)
    for name in ("tshear", "rshear"):
        assert getattr(b, name) / b.fshear == pytest.approx(getattr(a, name) / a.fshear,
                                                            rel=1e-9), name
    lower = Attitude(ATT.hmin * 0.9, ATT.hx0, ATT.hy)
    moved = fe.forces(s.p, fe.clearance(lower))
    direct = fe.fe.forces(s.fe.p, fe.fe.clearance(lower))
    assert moved.fshear == pytest.approx(direct.fshear, rel=1e-12)
    assert moved.f == pytest.approx(b.f, rel=1e-12) and moved.fshear > 1.01 * b.fshear


def test_an_unconverged_fe_solve_is_counted_and_warned_once(monkeypatch, caplog):
    """An FE film solve that ends without convergence (here: one Newton iteration from
    ambient pressure) is not passed on silently: the adapter warns once, naming the held
    nodes and the mesh, and counts every such solve for the run's report."""
    import logging
    from cml_dluls.airbearing.fe.reynolds import FEReynolds
    fv, fe = flat_bearings(0.03)
    orig = FEReynolds.solve
    monkeypatch.setattr(FEReynolds, "solve",
                        lambda self, clr, p0=None, **k: orig(self, clr, None, **{**k, "max_iter": 1}))
    with caplog.at_level(logging.WARNING, logger="cml_dluls.fe"):
        s0 = fe.solve_steady(ATT)
        fe.step(ATT, 1e-7, s0)
    assert not s0.fe.stats.converged
    assert fe.unconverged == 2
    warned = [r for r in caplog.records if "not converged" in r.getMessage()]
    assert len(warned) == 1 and "--fe-mesh" in warned[0].getMessage()
