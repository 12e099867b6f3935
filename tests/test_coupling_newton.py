"""Newton coupling of a coarse step with the air bearing's algorithmic stiffness
(docs/numerics.md, switch `coupling_fixed_point`).

* the FV stiffness of a time step is the derivative of the step's force and moments: it
  matches central differences of full air-bearing solves (the physics that makes it the
  algorithmic stiffness), and the force falls as the slider rises;
* Newton needs fewer air-bearing solves than the fixed point where the fixed point needs more
  than two, and converges to the same attitude within the coupling tolerance emax;
* the legacy profiles keep the fixed point; with the legacy Newmark defect the displacement of
  a step does not depend on its forces (docs/numerics.md §16.1), so Newton, switched on there,
  reproduces the fixed point's histories.
"""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from cml_dluls.airbearing.interface import AirBearingState
from cml_dluls.airbearing.types import Attitude
from cml_dluls.case import read_case
from cml_dluls.io.tables import read_table
from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED
from cml_dluls.simulation.controller import run_model
from cml_dluls.simulation.setup import build_model
from cml_dluls.simulation.stepper import Stepper

from conftest import ORACLE

CASE = ORACLE / "shock-steady"


def _loads(m, st: AirBearingState) -> np.ndarray:
    f = st.forces
    return np.array([f.f, f.f * f.xf * m.xl, f.f * f.yf * m.xl])


@pytest.fixture(scope="module")
def model():
    return build_model(read_case(CASE), CORRECTED)


def test_fv_stiffness_is_the_derivative_of_the_time_step(model):
    m = model
    b = m.bearing
    clr0 = b.clearance(m.attitude0)
    prev = AirBearingState(m.attitude0, m.p0_steady.copy(), clr0, b.forces(m.p0_steady, clr0),
                           0.0, 0)
    a0 = m.attitude0
    att = Attitude(a0.hmin * 0.98, a0.hx0 * 1.02, a0.hy * 0.9)   # off the old level
    dt = m.dt
    s = b.step(att, dt, prev)
    k_refined = b.force_sensitivity(s, prev)
    k_fresh = b.force_sensitivity(s, prev, fresh=True)
    q = np.array([att.hmin, att.hx0, att.hy])
    h = 1.0e-3
    fd = np.zeros((3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        up = b.step(Attitude(*(q + d)), dt, prev, s.p)
        dn = b.step(Attitude(*(q - d)), dt, prev, s.p)
        fd[:, j] = (_loads(m, up) - _loads(m, dn)) / (2 * h)
    scale = np.abs(fd).max(axis=1, keepdims=True)
    assert np.all(np.abs(k_fresh - fd) < 1e-5 * scale)
    assert np.all(np.abs(k_refined - fd) < 1e-5 * scale)
    # a rising slider (larger hmin) carries less load: the film is a spring
    assert fd[0, 0] < 0 and k_fresh[0, 0] < 0
    # the squeeze term c (H P - H_old P_old), c ~ 1/dt: a shorter step gives a stiffer film
    s2 = b.step(att, dt / 4.0, prev)
    assert abs(b.force_sensitivity(s2, prev)[0, 0]) > abs(k_fresh[0, 0])


def test_profiles_choose_the_coupling():
    assert CORRECTED.coupling_fixed_point is False
    assert LEGACY.coupling_fixed_point is True
    assert ORACLE_CORRECTED.coupling_fixed_point is True


def _copy_with_dt(tmp_path, dt: float):
    dst = tmp_path / "case"
    dst.mkdir()
    for f in CASE.iterdir():
        if f.is_file() and f.name != "README.md":
            shutil.copy(f, dst / f.name)
    deck = dst / "dynluls.def"
    lines = deck.read_text().splitlines()
    i = next(i for i, line in enumerate(lines) if line.lower().startswith("altitude(m) rpm dt(s)"))
    v = lines[i + 1].split()
    v[2] = f"{dt:.6E}"
    lines[i + 1] = "  ".join(v)
    deck.write_text("\n".join(lines) + "\n")
    return dst


def _run(case, profile, out, steps):
    m = build_model(read_case(case), profile)
    count = {"n": 0}
    step = m.bearing.step

    def counted(*a, **k):
        count["n"] += 1
        return step(*a, **k)

    m.bearing.step = counted
    stats = run_model(m, out, max_steps=steps)
    return count["n"] / stats["steps"], read_table(out / "fhhist.dat")


def test_newton_needs_fewer_solves_and_reaches_the_same_attitude(tmp_path):
    # dt = 0.4 us: the fixed point needs about three passes per step
    case = _copy_with_dt(tmp_path, 4.0e-7)
    (tmp_path / "fp").mkdir()
    (tmp_path / "nw").mkdir()
    fp, fh_fp = _run(case, CORRECTED.with_(coupling_fixed_point=True), tmp_path / "fp", 12)
    nw, fh_nw = _run(case, CORRECTED, tmp_path / "nw", 12)
    assert fp > 2.5
    assert nw < fp - 0.4
    # both converge to emax = 1e-4 (relative changes of zc, hx0, hy): the fly height (col 1)
    # and pitch (col 2) of every row agree to a few emax
    assert np.allclose(fh_nw[:, 1], fh_fp[:, 1], rtol=5e-4)
    assert np.allclose(fh_nw[:, 2], fh_fp[:, 2], rtol=5e-4)


def test_legacy_profile_keeps_the_fixed_point(model):
    assert Stepper(build_model(read_case(CASE), LEGACY), sink=None).newton is None
    assert Stepper(model, sink=None).newton is not None


def test_newton_reduces_to_the_fixed_point_with_the_legacy_newmark_defect(tmp_path, monkeypatch):
    """With u_{n+1} = u_n + dt v_n the trial attitude does not depend on the loads (S = 0):
    the Newton update is the fixed-point update, the passes are the same, and the histories
    agree to the legacy Reynolds iteration's tolerance akmax = 1e-6 (its iterates start
    from different attitudes).  The linearly implicit first iterate is then the fixed
    point's first update: it saves passes and changes no history beyond that tolerance."""
    import cml_dluls.simulation.coupling_newton as cn
    (tmp_path / "fp").mkdir()
    (tmp_path / "nw").mkdir()
    (tmp_path / "lin").mkdir()
    fp, fh_fp = _run(CASE, LEGACY, tmp_path / "fp", 5)
    lin, fh_lin = _run(CASE, LEGACY.with_(coupling_fixed_point=False), tmp_path / "lin", 5)
    monkeypatch.setattr(cn, "LINEAR_PREDICTOR", False)
    nw, fh_nw = _run(CASE, LEGACY.with_(coupling_fixed_point=False), tmp_path / "nw", 5)
    assert nw == fp
    assert np.allclose(fh_nw, fh_fp, rtol=1e-6, atol=0.0)
    assert lin < fp
    assert np.allclose(fh_lin, fh_fp, rtol=1e-6, atol=0.0)


def test_fe_stiffness_is_the_derivative_of_the_time_step():
    """The FE adapter's stiffness (the FE step's load_stiffness in N, N·m) against central
    differences of full FE steps (flat slider, the FE air-bearing tests' conditions)."""
    from _fe_conditions import COND, FK, YL
    from _fv_geometry import flat_recess

    from cml_dluls.airbearing.fe import mesh as M
    from cml_dluls.airbearing.fe.air_bearing import FEAirBearing
    from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
    from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings
    x = np.linspace(0, 1, 33)
    y = np.linspace(0, YL, 27)
    hxy, faces = flat_recess(x.size, y.size)
    fv = FVAirBearing(x, y, hxy, faces, COND, ReynoldsSettings(FK))
    fe = FEAirBearing(fv, None, M.rectangle_mesh(YL, 0.04))
    att = Attitude(3.0, -8.5, 0.5)
    prev = fe.solve_steady(att)
    q = np.array([2.9, -8.4, 0.6])
    dt = 1e-6
    st = fe.step(Attitude(*q), dt, prev)
    k = fe.force_sensitivity(st, prev)
    h = 1e-4
    fd = np.zeros((3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        up = fe.step(Attitude(*(q + d)), dt, prev).forces
        dn = fe.step(Attitude(*(q - d)), dt, prev).forces
        fd[:, j] = (np.array([up.f, up.f * up.xf * COND.xl, up.f * up.yf * COND.xl])
                    - np.array([dn.f, dn.f * dn.xf * COND.xl, dn.f * dn.yf * COND.xl])) / (2 * h)
    scale = np.abs(fd).max(axis=1, keepdims=True)
    assert np.all(np.abs(k - fd) < 1e-3 * scale)
    assert fd[0, 0] < 0


def test_newton_is_closer_to_the_converged_coupling_than_the_fixed_point():
    """Both stop at emax = 1e-4; the fixed point's last iterate carries its O(emax) coupling
    error, Newton's first iterate (the linearly implicit predictor) or its Newton update is
    closer to the root: against the coupling converged to emax = 1e-8, Newton at 1e-4 is at
    most half as far off as the fixed point at 1e-4 (flying, 66 x 66, the start transient of
    three steps)."""
    import tempfile
    from pathlib import Path
    res = {}
    for label, fixed, emax in (("ref", True, 1e-8), ("fp", True, None), ("nw", False, None)):
        m = build_model(read_case(ORACLE / "flying"), CORRECTED.with_(coupling_fixed_point=fixed))
        if emax is not None:
            m.emax = emax
        with tempfile.TemporaryDirectory() as d:
            run_model(m, Path(d), max_steps=3)
            res[label] = read_table(Path(d) / "fhhist.dat")[:, 1:6]
    dev = {k: np.max(np.abs(res[k] / res["ref"] - 1.0)) for k in ("fp", "nw")}
    assert dev["fp"] > 1e-4
    assert dev["nw"] < 0.5 * dev["fp"]


def test_a_kept_stiffness_that_contracts_is_not_refreshed(tmp_path, monkeypatch):
    """A Newton pass with the kept stiffness that reduces the change at least fivefold keeps
    it: fewer stiffness evaluations than refreshing after every unconverged pass, and the
    same attitudes within the coupling tolerance."""
    import cml_dluls.simulation.coupling_newton as cn
    # the mechanism alone: the extrapolated first iterate and no secant updates
    monkeypatch.setattr(cn, "LINEAR_PREDICTOR", False)
    monkeypatch.setattr(cn, "BROYDEN", False)
    case = _copy_with_dt(tmp_path, 4.0e-7)
    runs = {}
    for name, kept in (("keep", cn.KEPT_CONTRACTION), ("refresh", 0.0)):
        monkeypatch.setattr(cn, "KEPT_CONTRACTION", kept)
        out = tmp_path / name
        out.mkdir()
        m = build_model(read_case(case), CORRECTED)
        stats = run_model(m, out, max_steps=24)
        runs[name] = (stats["stiffness_evaluations"], read_table(out / "fhhist.dat"))
    assert runs["keep"][0] < runs["refresh"][0]
    assert np.allclose(runs["keep"][1][:, 1], runs["refresh"][1][:, 1], rtol=5e-4)
    assert np.allclose(runs["keep"][1][:, 2], runs["refresh"][1][:, 2], rtol=5e-4)


def _pass_attitude(stp, st, att, dt, p, comps):
    """Φ(q) of one coupling pass (air-bearing step, surface forces, suspension trial)."""
    from cml_dluls.contact.impact import ImpactResult
    from cml_dluls.simulation.state import ForceSet
    clr = stp._clearance(att, st)
    ab = stp._solve_bearing(st, att, clr, dt, p.copy())
    imf, elec = stp._surface(st, clr, st.forces.elec)
    forces = ForceSet(ab.forces, stp._asperity(clr), ImpactResult(), imf, elec)
    st.forces = forces
    trial = stp._solve_susp(st.susp, forces, st.act, comps, fine=False)
    new = stp._attitude_from(trial)
    return np.array([new.zc, new.hx0, new.hy]), ab, trial, forces


def test_coupling_jacobian_is_the_derivative_of_the_pass(model):
    """S·K (suspension sensitivity to all six slider loads times the load stiffness, the
    film shear included) equals central differences of whole coupling passes Φ(q) at a
    shocked, flying state; without the shear and in-plane loads the pitch row is several per
    cent off, which makes the Newton passes contract only linearly."""
    from cml_dluls.simulation.state import SliderAttitude
    m = model
    rec = type("Sink", (), {"group_a": lambda *a: None, "group_b": lambda *a: None,
                            "disk_atd": lambda *a: None, "actuator": lambda *a: None,
                            "disktop_snapshot": lambda *a: None})()
    stp = Stepper(m, rec)
    st = stp.initial()
    for _ in range(300):                       # into the pulse (from 20 us)
        st = stp.coarse_step(st)
    nc = stp.newton
    dt = m.dt
    t_new = st.t + dt
    _acc, comps = stp._shock(t_new)
    q0 = np.array([st.attitude.zc, st.attitude.hx0, st.attitude.hy])
    base, ab, trial, forces = _pass_attitude(stp, st, st.attitude, dt, st.p, comps)
    sens = nc.suspension_sensitivity(st, trial, stp._loads(forces), comps)
    k_full = nc.load_stiffness(ab, st.accepted, st, st.attitude, forces)
    k_pressure = nc.load_stiffness(ab, st.accepted)
    h = 1.0e-4
    fd = np.zeros((3, 3))
    for j in range(3):
        d = np.zeros(3)
        d[j] = h
        up = _pass_attitude(stp, st, SliderAttitude(*(q0 + d)), dt, st.p, comps)[0]
        dn = _pass_attitude(stp, st, SliderAttitude(*(q0 - d)), dt, st.p, comps)[0]
        fd[:, j] = (up - dn) / (2 * h)
    scale = np.abs(fd).max(axis=1, keepdims=True)
    assert np.all(np.abs(sens @ k_full - fd) < 0.02 * scale)
    assert np.abs((sens @ k_pressure - fd)[1]).max() > 0.04 * scale[1, 0]


def test_linear_predictor_saves_passes(tmp_path, monkeypatch):
    """The linearly implicit first iterate converges most fixed steps at their first pass;
    without it the quadratic extrapolation of past attitudes needs more passes; the
    attitudes agree within the coupling tolerance."""
    import cml_dluls.simulation.coupling_newton as cn
    runs = {}
    for name, on in (("linear", True), ("extrapolated", False)):
        monkeypatch.setattr(cn, "LINEAR_PREDICTOR", on)
        out = tmp_path / name
        out.mkdir()
        m = build_model(read_case(CASE), CORRECTED)
        stats = run_model(m, out, max_steps=60)
        runs[name] = (stats["coupling_passes"] / stats["steps"], read_table(out / "fhhist.dat"))
    assert runs["linear"][0] < runs["extrapolated"][0] - 0.1
    assert runs["linear"][0] < 1.2
    for col in (1, 2):
        assert np.allclose(runs["linear"][1][:, col], runs["extrapolated"][1][:, col], rtol=5e-4)
