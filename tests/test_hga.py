"""Parametric HGA model (issue 7): frame elements, Guyan reduction, default modes, outputs."""
from __future__ import annotations

import contextlib
import io
import json
import re
import shutil

import numpy as np
import pytest
import scipy.linalg

from cml_dluls.cli import main
from cml_dluls.io.suspension_files import FILE_SETS, read_suspension
from cml_dluls.suspension_models.frame import (
    Section, global_matrices, rigid_body_mass, rigid_link)
from cml_dluls.suspension_models.hga import (
    HgaParameters, build_fe_model, build_hga, eigen, guyan, rayleigh)

from conftest import ORACLE

E, G, RHO = 1.93e8, 7.4e7, 7.9e-6


@pytest.fixture(scope="module")
def model():
    return build_hga()


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("hga")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["hga", "--out", str(d)]) == 0
    return d, buf.getvalue()


@pytest.fixture(scope="module")
def out_dir(cli_run):
    return cli_run[0]


# ------------------------------------------------------------------ frame element checks
def _cantilever(sec, length, n, tip_mass=0.0):
    nodes = np.linspace(0, length, n + 1)
    nd = 6 * (n + 1)
    k = np.zeros((nd, nd))
    m = np.zeros((nd, nd))
    for e in range(n):
        ke, me = global_matrices(sec, (nodes[e], 0, 0), (nodes[e + 1], 0, 0))
        d = np.r_[6 * e:6 * e + 12]
        k[np.ix_(d, d)] += ke
        m[np.ix_(d, d)] += me
    m[-6:-3, -6:-3] += tip_mass * np.eye(3)
    return k[6:, 6:], m[6:, 6:]


def test_frame_cantilever_frequencies_match_beam_theory():
    sec = Section.plate(1.0, 0.05, E, G, RHO)
    L = 10.0
    k, m = _cantilever(sec, L, 20)
    f, _ = eigen(k, m, 12)
    ei, rhoa = E * sec.iy, RHO * sec.area
    f_bend = 1.8751 ** 2 / (2 * np.pi * L ** 2) * np.sqrt(ei / rhoa)     # Euler-Bernoulli, 1st
    assert f[0] == pytest.approx(f_bend, rel=1e-3)
    f_tors = 1 / (4 * L) * np.sqrt(G * sec.j / (RHO * sec.ip))         # uniform shaft, 1st
    assert np.min(np.abs(f / f_tors - 1)) < 2e-3
    f_inplane = 1.8751 ** 2 / (2 * np.pi * L ** 2) * np.sqrt(E * sec.iz / rhoa)
    assert np.min(np.abs(f / f_inplane - 1)) < 1e-3


def test_frame_static_tip_deflection_and_rotated_element():
    sec = Section.plate(0.8, 0.04, E, G, RHO)
    L = 5.0
    for direction in ((1, 0, 0), (0, 1, 0), (np.sqrt(0.5), np.sqrt(0.5), 0)):
        p2 = L * np.asarray(direction)
        k, _ = global_matrices(sec, (0, 0, 0), p2)
        kf = k[6:, 6:]
        f = np.zeros(6)
        f[2] = 1.0                      # vertical tip load
        u = np.linalg.solve(kf, f)
        assert u[2] == pytest.approx(L ** 3 / (3 * E * sec.iy), rel=1e-12)


def test_section_with_rails_is_stiffer_in_bending():
    flat = Section.plate(2.0, 0.05, E, G, RHO)
    rails = Section.plate(2.0, 0.05, E, G, RHO, rail_height=0.15)
    assert rails.area == pytest.approx(flat.area + 2 * 0.15 * 0.05)
    # by hand: centroid 2*0.0075*0.1/0.115 above the plate; parallel-axis sum
    zc = 2 * 0.0075 * 0.1 / 0.115
    iy = 2.0 * 0.05 ** 3 / 12 + 0.1 * zc ** 2 + 2 * (0.05 * 0.15 ** 3 / 12 + 0.0075 * (0.1 - zc) ** 2)
    assert rails.iy == pytest.approx(iy, rel=1e-12) and rails.iy > 8 * flat.iy
    assert flat.iy == pytest.approx(2.0 * 0.05 ** 3 / 12)


def test_rigid_body_mass_and_link():
    m, r = 2.0, np.array([0.0, 0.0, 0.5])
    i_cg = np.diag([1.0, 2.0, 3.0])
    mm = rigid_body_mass(m, i_cg, r)
    assert np.allclose(mm, mm.T)
    # rotation about x at P moves the CG along -y: inertia about P = I_cg + m d^2
    assert mm[3, 3] == pytest.approx(1.0 + m * 0.25) and mm[5, 5] == pytest.approx(3.0)
    t = rigid_link(np.array([1.0, 0.0, 0.0]))
    u = t @ np.array([0, 0, 0, 0, 0, 0.1])      # yaw of the master moves the slave along +y
    assert np.allclose(u[:3], [0, 0.1, 0])


def test_guyan_is_exact_for_static_loads_at_masters():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(12, 12))
    k = a @ a.T + 12 * np.eye(12)
    m = np.eye(12)
    masters = [0, 3, 7, 11]
    kr, mr = guyan(k, m, masters)
    np.testing.assert_allclose(np.linalg.inv(kr), np.linalg.inv(k)[np.ix_(masters, masters)], rtol=1e-10)
    assert np.all(np.linalg.eigvalsh(mr) > 0)


def test_rayleigh_damping_ratio_at_both_frequencies():
    a, b = rayleigh(0.02, 320.0, 5000.0)
    for f in (320.0, 5000.0):
        w = 2 * np.pi * f
        assert a / (2 * w) + b * w / 2 == pytest.approx(0.02)


# ------------------------------------------------------------------ acceptance 2
def test_matrices_symmetric_and_definite(model):
    red = model.reduced
    for a in (red.mass, red.stiffness):
        np.testing.assert_array_equal(a, a.T)
    assert np.linalg.eigvalsh(red.mass)[0] > 0
    assert np.linalg.eigvalsh(red.stiffness)[0] > 0          # clamped: no rigid-body mode
    # the unreduced model too
    assert np.allclose(model.fe.k, model.fe.k.T) and np.allclose(model.fe.m, model.fe.m.T)
    scipy.linalg.cholesky(model.fe.m)
    scipy.linalg.cholesky(model.fe.k)


def test_reduced_first_six_within_one_percent(model):
    err = np.abs(model.reduced_freqs[:6] / model.full_freqs[:6] - 1)
    assert np.all(err < 0.01), err


@pytest.mark.parametrize("name,target", [("bending1", 320.0), ("torsion1", 2700.0), ("bending2", 3120.0)])
def test_default_named_modes_near_dissertation_values(model, name, target):
    assert model.named_frequency(name) == pytest.approx(target, rel=0.10)


def test_slider_mass_from_altic_density(model):
    p = model.params
    assert p.slider_mass == pytest.approx(4.25e-6 * 0.85 * 0.70 * 0.23)
    # total translational mass of the slider DOF block carries the slider
    assert model.reduced.mass[2, 2] > p.slider_mass


def test_master_layout(model):
    roles = [ms.role for ms in model.masters]
    assert roles[:13] == ["slider_ux", "slider_uy", "slider_uz", "slider_rotx", "slider_roty",
                          "slider_rotz", "tab_uz", "dimple_loadbeam_uz", "dimple_flexure_uz",
                          "limiter_p_flexure_uz", "limiter_p_loadbeam_uz",
                          "limiter_m_flexure_uz", "limiter_m_loadbeam_uz"]
    red = model.reduced
    assert red.dof_type[:6].tolist() == [1, 2, 3, 4, 5, 6]
    # dimple pair coincident; every pair's coordinate difference is its gap
    # (the legacy f_cedist < -10 rule: -coord(cu) + coord(cd) along the DOF direction)
    np.testing.assert_array_equal(red.coords[7], red.coords[8])
    gap = model.params.limiter_gap
    for cu, cd in ((10, 11), (12, 13)):
        assert -red.coords[cu - 1, 2] + red.coords[cd - 1, 2] == pytest.approx(gap, abs=1e-12)
        np.testing.assert_array_equal(red.coords[cu - 1, :2], red.coords[cd - 1, :2])
    assert red.coords[0, 2] == 0.0 and red.coords[0, 0] == pytest.approx(13.45)


def test_static_gram_load_with_dimple_closed(model):
    """Closing the dimple (tie DOFs 8 and 9) and pushing the slider up by the
    gram load: the slider rises and the system is solvable (the legacy static
    solve needs K non-singular with the dimple closed)."""
    k = model.reduced.stiffness.copy()
    n = k.shape[0]
    c = np.zeros(n)
    c[7], c[8] = 1.0, -1.0
    aug = np.block([[k, c[:, None]], [c[None, :], np.zeros((1, 1))]])
    f = np.zeros(n + 1)
    f[2] = model.params.gram_load * 9.81e3
    u = np.linalg.solve(aug, f)
    assert u[2] > 0 and u[7] == pytest.approx(u[8])
    k_v = f[2] / u[2]
    assert 5.0 < k_v < 50.0               # N/m: a realistic suspension vertical stiffness
    from cml_dluls.suspension_models.hga import static_properties
    st = static_properties(model)
    # the slider-point stiffness is at most the load-beam dimple-point one (the tongue is in series)
    assert st["vertical_stiffness_N_per_m"] >= k_v * 0.999
    for key in ("gimbal_pitch_stiffness_mNmm_per_rad", "gimbal_roll_stiffness_mNmm_per_rad"):
        assert 1.0 < st[key] < 500.0      # 0.02 .. 9 uN m/deg


def test_set_override_changes_the_model():
    stiff = build_hga(HgaParameters().with_overrides(["hinge_thickness=0.04"]))
    assert stiff.named_frequency("bending1") > 1.2 * 320.0


def test_set_errors(capsys, tmp_path):
    assert main(["hga", "--out", str(tmp_path / "x"), "--set", "nosuch=1"]) == 2
    assert "unknown HGA parameter 'nosuch'" in capsys.readouterr().err
    assert main(["hga", "--out", str(tmp_path / "x"), "--set", "hinge_thickness=-1"]) == 2
    assert "must be positive" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    assert main(["hga", "--list"]) == 0
    listing = capsys.readouterr().out
    assert "gram_load" in listing and "0.00125" in listing


def test_list_gives_every_parameter_a_unit(capsys):
    from cml_dluls.commands.hga import PARAMETER_UNITS

    assert set(PARAMETER_UNITS) == set(HgaParameters.names())
    assert main(["hga", "--list"]) == 0
    rows = {ln.split()[0]: ln.split() for ln in capsys.readouterr().out.splitlines()[1:]}
    assert set(rows) == set(HgaParameters.names())
    assert rows["slider_length"][2] == "mm" and rows["gram_load"][2] == "kg"
    assert rows["e_steel"][2] == "mN/mm^2" and rows["pitch_static"][2] == "rad"


# ------------------------------------------------------------------ outputs, acceptance 3 and 4
def test_unclamped_model_has_exactly_six_rigid_body_modes():
    fe = build_fe_model(HgaParameters(), clamp=False)
    w = scipy.linalg.eigh(fe.k, fe.m, eigvals_only=True, subset_by_index=(0, 7))
    f = np.sqrt(np.abs(w)) / (2 * np.pi)
    assert np.all(f[:6] < 0.01 * f[6]) and f[6] > 500.0   # rigid-body modes at round-off level


def test_cli_prints_the_frequency_table(cli_run):
    _, out = cli_run
    rows = [ln.split() for ln in out.splitlines() if re.match(r"\s+[1-6]\s+\w+\s+[\d.]+\s+[\d.]+", ln)]
    assert [int(r[0]) for r in rows] == [1, 2, 3, 4, 5, 6]
    for r in rows:
        full, red = float(r[2]), float(r[3])
        assert abs(red / full - 1) < 0.01
    assert "bending1" in out and "torsion1" in out and "bending2" in out


def test_cli_writes_both_name_sets(out_dir):
    names = {p.name for p in out_dir.iterdir()}
    assert set(FILE_SETS["v51"]) | set(FILE_SETS["v64"]) | {"hga_dofmap.json", "suspension_menu.txt"} == names
    for a, b in zip(FILE_SETS["v51"], FILE_SETS["v64"]):
        assert (out_dir / a).read_bytes() == (out_dir / b).read_bytes()


def test_legacy_reader_accepts_hga_files(out_dir):
    info = json.loads((out_dir / "hga_dofmap.json").read_text())
    n = info["deck"]["suspsize"]
    for key in ("v51", "v64"):
        s = read_suspension(out_dir, size=n, names=key)
        assert s.n == n == len(info["dofs"])
        assert s.dof_type.tolist() == [r["type"] for r in info["dofs"]]
    for line in (out_dir / "susp_cords.dat").read_text().splitlines():
        x, y, z, t = line.split()
        assert re.fullmatch(r"\d", t)           # `x y z type` with an integer type


def test_dofmap_json(out_dir):
    info = json.loads((out_dir / "hga_dofmap.json").read_text())
    d = info["deck"]
    assert (d["dof_ux"], d["dof_rotz"], d["dof_tab"]) == (1, 6, 7)
    assert [(c["cu"], c["cd"], c["status"]) for c in d["contacts"]] == [(8, 9, 1), (10, 11, 0), (12, 13, 0)]
    assert info["modes"][0]["name"] == "bending1"
    assert info["parameters"]["gram_load"] == 1.25e-3


def _replace_block(lines, start, stop, new):
    i = lines.index(start)
    j = lines.index(stop)
    return lines[:i] + new + lines[j:]


def test_deck_with_hga_output_validates_64(out_dir, tmp_path):
    from cml_dluls.case import read_case

    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(ORACLE / "flying" / "rail.dat", run)
    for f in FILE_SETS["v64"]:
        shutil.copy(out_dir / f, run)
    menu = (out_dir / "suspension_menu.txt").read_text().split("## dynluls.def")[1].split("##")[0]
    menu_lines = [ln for ln in menu.strip().splitlines()[1:]]
    deck = (ORACLE / "flying" / "dynluls.def").read_text().splitlines()
    deck = _replace_block(deck, "*** Suspension model", "*** Ramp", menu_lines)
    (run / "dynluls.def").write_text("\n".join(deck) + "\n")
    case = read_case(run)
    n = json.loads((out_dir / "hga_dofmap.json").read_text())["deck"]["suspsize"]
    assert case.suspension.n == n == case.deck.suspension.i_suspsize
    assert main(["validate", str(run)]) == 0


def test_deck_with_hga_output_validates_51(out_dir, tmp_path):
    run = tmp_path / "run51"
    run.mkdir()
    shutil.copy(ORACLE / "steady-98-v51" / "rail.dat", run)
    for f in FILE_SETS["v51"]:
        shutil.copy(out_dir / f, run)
    menu = (out_dir / "suspension_menu.txt").read_text().split("## dynamics.def")[1]
    ml = [ln for ln in menu.strip().splitlines()[1:]]
    cut = next(i for i, ln in enumerate(ml) if ln.startswith("#"))
    head, tail = ml[:cut], ml[cut + 1:]
    deck = (ORACLE / "steady-98-v51" / "dynamics.def").read_text().splitlines()
    deck = _replace_block(deck, "S.pitch(rad)  S.roll(rad)  I_ey(Pa)  I_ydst(Pa)", "nrp", head)
    i = deck.index("beta  gamma")
    deck = deck[:i] + tail + deck[i + 4:]
    (run / "dynamics.def").write_text("\n".join(deck) + "\n")
    assert main(["validate", str(run)]) == 0


@pytest.mark.slow
def test_simulator_runs_on_the_hga_model(out_dir, tmp_path):
    """End to end: the 6.4 deck with the hga files runs a few steps; the dimple stays
    closed, the limiters open, every output finite."""
    from cml_dluls.io.tables import read_table

    run = tmp_path / "run"
    run.mkdir()
    shutil.copy(ORACLE / "flying" / "rail.dat", run)
    for f in FILE_SETS["v64"]:
        shutil.copy(out_dir / f, run)
    menu = (out_dir / "suspension_menu.txt").read_text().split("## dynluls.def")[1].split("##")[0]
    deck = (ORACLE / "flying" / "dynluls.def").read_text().splitlines()
    deck = _replace_block(deck, "*** Suspension model", "*** Ramp", menu.strip().splitlines()[1:])
    (run / "dynluls.def").write_text("\n".join(deck) + "\n")
    assert main(["run", str(run), "--tf", "1e-6", "--quiet"]) == 0
    ce = read_table(run / "cestatii.dat")
    assert np.all(ce[:, 1] == 1) and np.all(ce[:, 4] == 0) and np.all(ce[:, 7] == 0)
    assert np.all(np.isfinite(read_table(run / "slider.dat")))
