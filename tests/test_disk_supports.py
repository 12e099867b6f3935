"""Disk supports (supp_opt 1-3): assembly, modal frequencies, shock runs, bad files.

The cases are built from ../shared/oracle/shock-disk (fixed disk, supp_opt 0) with
the lumped support models of cml_dluls.suspension_models.spindle.
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from cml_dluls.case import read_case
from cml_dluls.errors import InputError
from cml_dluls.io.deck import read_dynluls_def, write_dynluls_def
from cml_dluls.io.support_files import BodyMatrices, write_support_files
from cml_dluls.profiles import CORRECTED
from cml_dluls.structure.disk import DiskModel, DiskParams, disk_params_from_deck
from cml_dluls.structure.disk_supports import (SupportedDisk, SupportLayout, fdb_nodal_matrix,
                                               housing_weights, support_layout_from_deck)
from cml_dluls.suspension_models.spindle import SpindleParams, apply_to_deck, spindle_model

SRC = Path(__file__).resolve().parents[2] / "shared" / "oracle" / "shock-disk"
ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not SRC.is_dir(), reason="../shared/oracle/shock-disk missing")


def make_case(dst: Path, level: int, params=SpindleParams(), t_start=None) -> Path:
    dst.mkdir(parents=True, exist_ok=True)
    for f in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy(SRC / f, dst / f)
    deck = read_dynluls_def(SRC / "dynluls.def")
    if t_start is not None:
        deck.shock.T_st = t_start
    if level >= 1:
        m = spindle_model(level, deck.disk.ri_disk, params)
        apply_to_deck(deck, m)
        write_support_files(dst, m.bodies)
    write_dynluls_def(deck, dst / "dynluls.def")
    return dst


# ------------------------------------------------------------------ assembly vs a hand model
def _tiny_disk():
    """A one-element-ring plate (2 x 4 mesh, no spin) for hand-checked couplings."""
    return DiskModel(DiskParams(ri=0.01, ro=0.03, thickness=1e-3, youngs_modulus=7e10,
                                poisson=0.3, density=2700.0, n_rad=2, n_ang=4), CORRECTED)


def test_rotor_assembly_merges_interface_and_grounds_bearings():
    """supp_opt 1 with a 4-node hub ring of point masses (one hub z DOF per interface
    row).  The assembled M, K must equal
    the hand assembly: disk matrices with the 4 inner w DOFs renamed to the hub z DOFs,
    hub matrices added, bearing blocks K_fdb / n on the bearing DOFs."""
    disk = _tiny_disk()
    nh = 12
    hub = BodyMatrices(np.eye(nh) * 1e-3, np.zeros((nh, nh)), np.zeros((nh, 3)),
                       np.tile([1, 2, 3], 4))
    kfdb = np.zeros((9, 3))
    kfdb[0:3] = np.diag([1e6, 1e6, 0.0])
    kfdb[6:9] = np.diag([0.0, 0.0, 2e6])
    lay = SupportLayout(supp_opt=1, intf=[(3 * k, 3 * k + 1, 3 * k + 2) for k in range(4)],
                        hub_nodes=[(0.0, [0, 1, 2, 3, 4, 5, 6, 7, 8])], K_fdb=kfdb)
    s = SupportedDisk(disk, {"hub": hub}, lay, [0, 0, 1])
    M, G, K = s.matrices(0.0)
    # by hand
    nd = disk.ndof
    inner_w = [4 * (k * disk.n_rad_node) for k in range(4)]
    off = [i for i in range(nd) if i not in inner_w]
    n = len(off) + nh
    P = np.zeros((nd, n))
    P[off, np.arange(len(off))] = 1.0
    for k, dof in enumerate(inner_w):
        P[dof, len(off) + 3 * k + 2] = 1.0
    Mh = P.T @ disk.M @ P
    Kh = P.T @ disk.K @ P
    Mh[len(off):, len(off):] += hub.mass
    h0 = len(off)
    Kh[h0:h0 + 3, h0:h0 + 3] += kfdb[0:3]          # lower journal: hub DOFs 1-3
    Kh[h0 + 3:h0 + 6, h0 + 3:h0 + 6] += kfdb[3:6]
    Kh[h0 + 6:h0 + 9, h0 + 6:h0 + 9] += kfdb[6:9]
    assert np.allclose(M, Mh, rtol=0, atol=1e-15 * np.abs(Mh).max())
    assert np.allclose(K, Kh, rtol=0, atol=1e-12 * np.abs(Kh).max())


def test_fdb_nodal_matrix_is_the_relative_displacement_coupling():
    """The 9 x 9 hub-housing block: hub force K' d with d = u_hub - Q (c1 u1 + c2 u2) in the
    hub frame, the housing nodes get -c Q^T K' d (K' without the in-plane/axial cross terms)."""
    # the coupling formula itself against the definition F = T^T K T
    k3 = np.array([[2.0, 0.5, 0.3], [-0.4, 3.0, 0.2], [0.1, 0.2, 5.0]])
    th, c1, c2 = 0.7, 0.25, 0.75
    K9 = fdb_nodal_matrix(k3, th, c1, c2)
    u = np.random.default_rng(1).normal(size=9)
    q = np.array([[np.cos(th), np.sin(th), 0], [-np.sin(th), np.cos(th), 0], [0, 0, 1]])
    d = u[:3] - q @ (c1 * u[3:6] + c2 * u[6:9])
    kp = np.diag([0.0, 0.0, 5.0])
    kp[:2, :2] = k3[:2, :2]
    f_hub = kp @ d
    assert np.allclose((K9 @ u)[:3], f_hub)
    assert np.allclose((K9 @ u)[3:6], -c1 * q.T @ f_hub)
    assert np.allclose((K9 @ u)[6:9], -c2 * q.T @ f_hub)


def test_housing_weights():
    ang = np.radians([0, 90, 180, 270])
    assert housing_weights(np.radians(45), ang) == (0, 1, pytest.approx(0.5), pytest.approx(0.5))
    j1, j2, c1, c2 = housing_weights(np.radians(300), ang)
    assert (j1, j2) == (3, 0) and c1 == pytest.approx(2 / 3) and c2 == pytest.approx(1 / 3)
    assert housing_weights(np.radians(90) + 1e-5, ang)[2:] == (0.0, 1.0)
    assert housing_weights(4 * np.pi + np.radians(45), ang)[:2] == (0, 1)


@pytest.mark.parametrize("level", [1, 2, 3])
def test_builder_frequencies_against_independent_assembly(tmp_path, level):
    """The support system built from the files (through read_case) against an assembly
    done here from the raw matrices by a permutation, on the lowest 12 modes (no spin,
    t = 0, symmetric bearings)."""
    case = read_case(make_case(tmp_path / f"s{level}", level))
    prm = dataclasses.replace(disk_params_from_deck(case.deck), rpm=0.0)
    disk = DiskModel(prm, CORRECTED)
    s = SupportedDisk(disk, case.support_matrices, support_layout_from_deck(case.deck), [0, 0, 1])
    M, _, K = s.matrices(0.0)
    f = s.free
    lam = sla.eigh(K[np.ix_(f, f)], M[np.ix_(f, f)], eigvals_only=True, subset_by_index=[0, 11])
    # independent: stack all bodies block-diagonally, then tie the merged DOFs by a
    # constraint matrix (null-space projection), bearings as springs between the nodes
    bodies = case.support_matrices
    blocks_m = [disk.M] + [bodies[k].mass for k in ("hub", "housing", "base") if k in bodies]
    blocks_k = [disk.K] + [bodies[k].stiffness for k in ("hub", "housing", "base") if k in bodies]
    Mb, Kb = sla.block_diag(*blocks_m), sla.block_diag(*blocks_k)
    start = np.cumsum([0] + [b.shape[0] for b in blocks_m])
    off = dict(zip(["disk", "hub", "housing", "base"][:len(blocks_m)], start))
    d = case.deck
    ties = []   # pairs of equal DOFs
    nI = len(d.hub.disk_intf)
    for k, r in enumerate(d.hub.disk_intf):
        ties.append((off["disk"] + 4 * (k * (prm.n_ang // nI) * disk.n_rad_node),
                     off["hub"] + r.hub_dof - 1))
    fixed = [off["disk"] + 4 * (i * disk.n_rad_node) + j for i in range(prm.n_ang) for j in (1, 2, 3)]
    if level == 3:
        for nd in d.base.nodes:
            for bb, hh in ((nd.bx, nd.hx), (nd.by, nd.hy), (nd.bz, nd.hz)):
                ties.append((off["base"] + bb - 1, off["housing"] + hh - 1))
    Kfdb = np.array(d.spindle.K_fdb)
    names = ("ljx", "ljy", "ljz", "ujx", "ujy", "ujz", "tx", "ty", "tz")
    nhub = len(d.hub.nodes)
    for node in d.hub.nodes:
        for b in range(3):
            k3 = Kfdb[3 * b:3 * b + 3] / nhub
            hd = [off["hub"] + getattr(node, n) - 1 for n in names[3 * b:3 * b + 3]]
            if level == 1:
                Kb[np.ix_(hd, hd)] += k3
            else:   # t = 0: the housing node at the same angle (the builder's angles coincide)
                hnode = next(h for h in d.housing.nodes if h.ang == node.ang)
                sd = [off["housing"] + getattr(hnode, n) - 1 for n in names[3 * b:3 * b + 3]]
                dd = hd + sd
                Kb[np.ix_(dd, dd)] += np.block([[k3, -k3], [-k3, k3]])
    C = np.zeros((len(ties) + len(fixed), Mb.shape[0]))
    for i, (a, b) in enumerate(ties):
        C[i, a], C[i, b] = 1.0, -1.0
    for i, a in enumerate(fixed):
        C[len(ties) + i, a] = 1.0
    Z = sla.null_space(C)
    lam_ref = sla.eigh(Z.T @ Kb @ Z, Z.T @ Mb @ Z, eigvals_only=True, subset_by_index=[0, 11])
    assert np.allclose(np.sqrt(lam), np.sqrt(lam_ref), rtol=1e-7)
    # physically: supports lower the disk's modes a little, none is a rigid-body mode
    fixed_disk = disk.natural_frequencies(3)
    assert 0.8 * fixed_disk[0] < np.sqrt(lam[0]) / (2 * np.pi) <= fixed_disk[0] * 1.0001


def test_supported_step_matches_dense_newmark(tmp_path):
    """One-step check of the Schur-complement solver (supp_opt 2, spinning, bearings moving)
    against a dense solve of the full Newmark system."""
    case = read_case(make_case(tmp_path / "s2", 2))
    disk = DiskModel(disk_params_from_deck(case.deck), CORRECTED)
    s = SupportedDisk(disk, case.support_matrices, support_layout_from_deck(case.deck),
                      [0.3, 0.2, 0.93])
    dt, acc = 1e-6, 1000.0
    for k in range(3):
        u, v, a = s.u.copy(), s.v.copy(), s.a.copy()
        t = (k + 1) * dt
        s.step(dt, acc, t=t)
        M, G, K = s.matrices(t)
        g, h = disk.params.newmark_gamma * dt, 0.5 * disk.params.newmark_2beta * dt * dt
        up = u + dt * v + 0.5 * (1 - disk.params.newmark_2beta) * dt * dt * a
        vp = v + (1 - disk.params.newmark_gamma) * dt * a
        f = s.free
        A = (M + g * G + h * K)[np.ix_(f, f)]
        rhs = (-acc * s.inertia_load(t) - G @ vp - K @ up)[f]
        # the stiff hub truss makes A ill-conditioned: agreement to ~1e-8 of the largest entry
        assert np.allclose(s.a[f], np.linalg.solve(A, rhs), rtol=1e-6, atol=1e-7 * np.abs(s.a).max())


# ------------------------------------------------------------------ runs and errors
def _run(case_dir, out, tf):
    return subprocess.run([sys.executable, "-m", "cml_dluls", "run", str(case_dir), "--tf", str(tf),
                           "--quiet", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})


@pytest.mark.parametrize("level", [1, 2, 3])
def test_each_support_level_runs_a_short_shock(tmp_path, level):
    case_dir = make_case(tmp_path / "c", level, t_start=0.0)
    r = _run(case_dir, tmp_path / "o", 2e-6)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = np.loadtxt(tmp_path / "o" / "disk_atd.dat")
    assert rows.shape[0] >= 20 and np.all(np.isfinite(rows))
    assert np.abs(rows[-1, 2]) > 0.0          # the shock moved the disk under the slider


@pytest.mark.parametrize("what,edit,needle", [
    ("short row", lambda t: t.replace(t.splitlines()[4], " ".join(t.splitlines()[4].split()[:-1]), 1),
     "hub_K.dat:6"),    # list-directed: the short row takes the next record's values
    ("bad direction", lambda t: t.replace(" 3\n", " 7\n", 1), "hub_cords.dat:3"),
    ("not a number", lambda t: t.replace(t.split()[0], "x1.0", 1), "hub_M.dat:1"),
])
def test_bad_support_files_exit_2_naming_file_and_line(tmp_path, what, edit, needle):
    case_dir = make_case(tmp_path / "c", 1)
    name = needle.split(":")[0]
    p = case_dir / name
    p.write_text(edit(p.read_text()))
    r = subprocess.run([sys.executable, "-m", "cml_dluls", "validate", str(case_dir)], cwd=ROOT,
                       capture_output=True, text=True, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 2, (what, r.stdout, r.stderr)
    assert needle in r.stderr + r.stdout, (what, r.stderr)


def test_deck_rows_checked_against_support_files(tmp_path):
    case_dir = make_case(tmp_path / "c", 2)
    deck = read_dynluls_def(case_dir / "dynluls.def")
    deck.hub.nodes[0].ljx = 999
    write_dynluls_def(deck, case_dir / "dynluls.def")
    with pytest.raises(InputError) as e:
        read_case(case_dir)
    assert e.value.line is not None and "999" in str(e.value) and "hub" in str(e.value)


def test_ramp_limiter_holds_the_supported_disk_at_the_clearance(tmp_path):
    """With the disk-ramp constraint active the plate under the ramp point ends the step
    exactly on the clearance, on the supported system too (supp_opt 2)."""
    from cml_dluls.structure.ramp import DiskRampLimiter
    case = read_case(make_case(tmp_path / "s2", 2))
    disk = DiskModel(disk_params_from_deck(case.deck), CORRECTED)
    s = SupportedDisk(disk, case.support_matrices, support_layout_from_deck(case.deck), [0, 0, 1])
    lim = DiskRampLimiter(2, 1e-9)
    point = (0.045, 1.0)
    forces = []
    for k in range(40):
        forces.append(s.step(1e-6, 9.81 * 200, limiter=lim, ramp_point=point, t=(k + 1) * 1e-6))
    w = float(disk.point_coefficients(*point) @ disk.w)
    assert any(f != 0.0 for f in forces)
    assert abs(abs(w) - 1e-9) < 1e-15


def test_fixed_disk_path_is_the_plain_plate():
    """supp_opt 0 (the oracle's shock-disk): no support files read, the coupling advances the
    plain clamped plate (its outputs are the oracle-checked ones of tests/test_disk_coupling.py)."""
    from cml_dluls.simulation.disk_coupling import build_disk_coupling
    case = read_case(SRC)
    assert case.support_matrices == {}
    coupling, note = build_disk_coupling(case, case.deck, CORRECTED, xact=0.03, len_c2c=0.04,
                                         base_ang=0.0, shock_dir=[0.0, 0.0, 1.0])
    assert type(coupling.plate) is DiskModel and not coupling.is_supported
    assert "supp_opt" not in note
