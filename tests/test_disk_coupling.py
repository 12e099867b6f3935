"""The disk inside the time loop (issue 6): coupling sequence, interpolation, attitude,
v5.1 disk route (files and built-in default), shock.dat rows, slider reaction."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.errors import InputError
from cml_dluls.io.deck import read_dynluls_def
from cml_dluls.io.disk_files import read_disk_files
from cml_dluls.io.suspension_files import coords_text, matrix_text
from cml_dluls.io.tables import read_table
from cml_dluls.profiles import CORRECTED, LEGACY
from cml_dluls.simulation.disk_coupling import (DiskReading, build_disk_coupling,
                                                disk_is_modelled, shock_row)
from cml_dluls.structure.disk import DiskModel
from cml_dluls.structure.disk_axisymmetric import axisymmetric_plate
from cml_dluls.structure.from_deck import base_angle_rad, shock_params_from_deck
from cml_dluls.structure.shock import (PI_SINGLE, actuator_centre_distance,
                                       normalised_direction, shock_acceleration)


def _shock_disk_coupling(profile, reaction=False):
    deck = read_dynluls_def(ORACLE / "shock-disk" / "dynluls.def")
    pr, a = deck.problem, deck.actuator
    c = actuator_centre_distance(True, 0, pr.ra, a.xact, a.skeID, profile)
    base = base_angle_rad(deck, PI_SINGLE if profile.single_precision_literals else math.pi)
    sp = shock_params_from_deck(deck, None)
    dirn = normalised_direction(sp.direction, profile)
    cpl, note = build_disk_coupling(None, deck, profile, xact=a.xact, len_c2c=c, base_ang=base,
                                    shock_dir=dirn, reaction=reaction)
    return deck, sp, cpl, note


def test_disk_is_modelled_only_in_shock_mode_with_the_disk_on():
    deck = read_dynluls_def(ORACLE / "shock-disk" / "dynluls.def")
    assert disk_is_modelled(deck)
    deck.luls.luls_opt = 1
    assert not disk_is_modelled(deck)
    deck.luls.luls_opt = 0
    deck.disk.disk_opt = 0
    assert not disk_is_modelled(deck)


def test_coupling_sequence_reproduces_the_legacy_disk_atd():
    """The loop's sequence (shock at t + dt, disk step, reading at the slider placed from
    len_c2c and the current ra and skew) gives the oracle's disk_atd.dat to 1e-6."""
    deck, sp, cpl, note = _shock_disk_coupling(LEGACY)
    assert isinstance(cpl.plate, DiskModel) and "4 x 16" in note
    exp = read_table(ORACLE / "shock-disk" / "expected-legacy" / "disk_atd.dat")
    dt = deck.problem.dt
    ske = -deck.actuator.skeID * PI_SINGLE / 180.0
    rows = []
    for n in range(1, len(exp)):
        t_new = n * dt
        acc, _ = shock_acceleration(sp, t_new, LEGACY)
        d = cpl.advance(t_new, dt, acc, deck.problem.ra, ske)
        rows.append((t_new, -acc, d.w, d.slope_x, d.slope_y))
    got = np.array(rows)
    for col in (1, 2, 3, 4):
        ref = exp[1:, col]
        dev = np.max(np.abs(got[:, col] - ref)) / np.max(np.abs(ref))
        assert dev < 1e-6, (col, dev)


def test_fine_step_interpolation_is_linear_between_coarse_values():
    deck, sp, cpl, _ = _shock_disk_coupling(LEGACY)
    cpl.prv = DiskReading(1e-9, 2e-6, -1e-6)
    cpl.cur = DiskReading(3e-9, 4e-6, 1e-6)
    ske = 0.1
    for k in range(1, 11):
        d = cpl.fine(k, 10, ske)
        assert d.w == pytest.approx(1e-9 + 2e-9 * k / 10, rel=1e-14)
        assert d.d_rad == pytest.approx(2e-6 + 2e-6 * k / 10, rel=1e-14)
        assert d.d_ang == pytest.approx(-1e-6 + 2e-6 * k / 10, abs=1e-20)
        # Dw_x = -Dw_rad sin ske - Dw_ang cos ske, Dw_y = Dw_rad cos ske - Dw_ang sin ske
        assert d.slope_x == pytest.approx(-d.d_rad * math.sin(ske) - d.d_ang * math.cos(ske))
        assert d.slope_y == pytest.approx(d.d_rad * math.cos(ske) - d.d_ang * math.sin(ske))
    last = cpl.fine(10, 10, ske)
    assert last.w == pytest.approx(cpl.cur.w, rel=1e-15)


def test_slider_attitude_includes_the_disk():
    """zc = zc_susp - w_trn/hm, hx0 = hx0_susp + Dw_x L/hm, hy = hy_susp + Dw_y L/hm."""
    from types import SimpleNamespace
    from cml_dluls.simulation.stepper import Stepper
    s = Stepper.__new__(Stepper)
    s.m = SimpleNamespace(hm=1e-8, xl=1e-3)
    s.disk_now = DiskReading(w=2e-9, slope_x=1e-5, slope_y=-2e-5)
    trial = SimpleNamespace(zc_susp=1.0, hx0_susp=10.0, hy_susp=0.5)
    att = s._attitude_from(trial)
    assert att.zc == pytest.approx(1.0 - 0.2)
    assert att.hx0 == pytest.approx(10.0 + 1.0)
    assert att.hy == pytest.approx(0.5 - 2.0)


def test_corrected_plate_feels_only_the_z_component_of_the_shock():
    deck, sp, cpl_l, _ = _shock_disk_coupling(LEGACY)
    assert cpl_l.shock_scale == 1.0
    deck.shock.sx, deck.shock.sz = 1.0, 1.0
    pr, a = deck.problem, deck.actuator
    c = actuator_centre_distance(True, 0, pr.ra, a.xact, a.skeID, CORRECTED)
    cpl, _ = build_disk_coupling(None, deck, CORRECTED, xact=a.xact, len_c2c=c, base_ang=0.0,
                                 shock_dir=normalised_direction((1.0, 0.0, 1.0), CORRECTED))
    assert cpl.shock_scale == pytest.approx(1 / math.sqrt(2))


def test_slider_reaction_pushes_the_disk_away_from_the_slider():
    """Corrected option: an increase of the slider's normal force deflects the disk away
    from the slider (w_trn < 0, spacing grows); the t = 0 force is the reference."""
    deck, sp, cpl, _ = _shock_disk_coupling(CORRECTED, reaction=True)
    dt = deck.problem.dt
    cpl.advance(dt, dt, 0.0, deck.problem.ra, 0.0, slider_force=0.02)
    assert cpl.cur.w == 0.0                       # reference force: no load
    for n in range(2, 200):
        cpl.advance(n * dt, dt, 0.0, deck.problem.ra, 0.0, slider_force=0.03)
    assert cpl.cur.w < 0.0
    with pytest.raises(InputError):
        _shock_disk_coupling(LEGACY, reaction=True)


# ---------------------------------------------------------------- v5.1 route
def _v51_deck(tmp_path, with_files):
    from cml_dluls.io.deck import DiskStation
    from cml_dluls.io.deck import read_dynamics_def, write_dynamics_def
    import shutil
    from pathlib import Path
    repo = Path(__file__).resolve().parents[1]
    for f in ("dynamics.def", "rail.dat", "mass.txt", "stiffness.txt", "coords.txt"):
        shutil.copy(repo / "example3" / f, tmp_path / f)
    deck = read_dynamics_def(tmp_path / "dynamics.def")
    if with_files:
        sd = axisymmetric_plate()
        keep = np.setdiff1d(np.arange(sd.mass.shape[0]), sd.clamped)
        nk = keep.size
        # one decoupled rotation-about-x DOF per free station (the deck needs a rotx DOF;
        # an axisymmetric disk has no tangential slope): small mass, unit stiffness
        n = nk + nk // 2
        m, k = np.zeros((n, n)), np.zeros((n, n))
        m[:nk, :nk], k[:nk, :nk] = sd.mass[np.ix_(keep, keep)], sd.stiffness[np.ix_(keep, keep)]
        m[nk:, nk:] = np.eye(n - nk) * 1e-9
        k[nk:, nk:] = np.eye(n - nk)
        # coordinates: x = station radius (mm); z DOFs type 3, roty type 5, rotx type 4
        r_of = {}
        for z, ry, r in zip(sd.z_dofs, sd.roty_dofs, sd.station_r):
            r_of[z], r_of[ry] = (r * 1e3, 3), (r * 1e3, 5)
        coords = [[r_of[d][0], 0.0, 0.0] for d in keep]
        types = [r_of[d][1] for d in keep]
        free_z = [z for z in sd.z_dofs if z not in sd.clamped]
        rotx_of = {}
        for i, z in enumerate(free_z):
            rotx_of[z] = nk + i + 1
            coords.append([r_of[z][0], 0.0, 0.0])
            types.append(4)
        coords, types = np.array(coords), np.array(types)
        (tmp_path / "disk_mass.txt").write_text(matrix_text(m))
        (tmp_path / "disk_stiffness.txt").write_text(matrix_text(k))
        (tmp_path / "disk_coords.txt").write_text(coords_text(coords, types))
        new = {d: i + 1 for i, d in enumerate(keep)}
        deck.disk51.disksize = n
        deck.disk51.stations = [DiskStation(zdof=new[z], rotx=rotx_of[z], roty=new[ry])
                                for z, ry in zip(sd.z_dofs, sd.roty_dofs) if z in new]
        write_dynamics_def(deck, tmp_path / "dynamics.def")
    from cml_dluls.case import read_case
    return read_case(tmp_path)


def _v51_history(case, n=300, dt=2e-6):
    deck = case.deck
    cpl, note = build_disk_coupling(case, deck, CORRECTED, xact=deck.actuator.xact, len_c2c=0.0,
                                    base_ang=0.0, shock_dir=np.array([0.0, 0.0, 1.0]))
    sp = shock_params_from_deck(deck, None)
    w = []
    for k in range(1, n + 1):
        acc, _ = shock_acceleration(sp, k * dt, CORRECTED)
        w.append(cpl.advance(k * dt, dt, acc, deck.problem.ra, 0.0).w)
    return np.array(w), note


def test_v51_default_disk_and_disk_files_give_the_same_response(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    w_default, note_a = _v51_history(_v51_deck(tmp_path / "a", False))
    w_files, note_b = _v51_history(_v51_deck(tmp_path / "b", True))
    assert "Table 6.1" in note_a and "disk_mass.txt" in note_b
    # quasi-static estimate of the rim deflection: 125 g / (2 pi 3.02 kHz)^2 = 3.4 um,
    # amplified by the 0.2 ms pulse (2/3 of the umbrella period)
    peak = np.max(np.abs(w_default))
    assert 2e-6 < peak < 2e-5
    # a +z shock accelerates the hub towards the slider, the disk lags: it bends away from
    # the slider (w_trn < 0, the spacing grows)
    assert w_default[np.argmax(np.abs(w_default))] < 0
    # stations at the file's x coordinates, second-order interpolation between them: same
    # disk, so the same motion under the slider up to the interpolation order
    assert np.max(np.abs(w_files - w_default)) < 2e-3 * np.max(np.abs(w_default))


def test_v51_disk_file_errors_name_file_and_line(tmp_path):
    (tmp_path / "disk_mass.txt").write_text("1.0 0.0\n0.0\n")
    (tmp_path / "disk_stiffness.txt").write_text("1.0 0.0\n0.0 1.0\n")
    (tmp_path / "disk_coords.txt").write_text("0 0 0 3\n1 0 0 3\n")
    with pytest.raises(InputError) as e:
        read_disk_files([tmp_path / n for n in ("disk_mass.txt", "disk_stiffness.txt",
                                                 "disk_coords.txt")], 2)
    assert "disk_mass.txt" in str(e.value.file)


def test_shock_row_v51_units():
    d = DiskReading(w=2e-9, slope_x=3e-6, slope_y=-4e-6)
    t, g, z, roll, pitch = shock_row(1e-4, -9.81 * 125.0, d, CORRECTED)
    assert g == pytest.approx(125.0)
    assert z == pytest.approx(2e-6)          # mm
    assert (roll, pitch) == (-4e-6, 3e-6)


# ---------------------------------------------------------------- the shock examples
def _example_copy(name, tmp_path):
    import shutil
    from pathlib import Path
    src = Path(__file__).resolve().parents[1] / name
    for f in ("dynamics.def", "rail.dat", "mass.txt", "stiffness.txt", "coords.txt"):
        shutil.copy(src / f, tmp_path / f)
    return tmp_path


def test_example3_writes_the_v51_shock_files(tmp_path):
    """A few steps of example3 (v5.1 deck, built-in disk): the v5.1 layouts are written."""
    from cml_dluls.io.deck import read_dynamics_def
    from cml_dluls.simulation import run
    d = _example_copy("example3", tmp_path)
    dt = read_dynamics_def(d / "dynamics.def").problem.dt
    run(d, tf=3 * dt)
    sh = read_table(d / "shock.dat")
    att = read_table(d / "attitude.dat")
    lul = read_table(d / "lultab.dat")
    atd = read_table(d / "disk_atd.dat")
    assert sh.shape[1] == 5 and att.shape[1] == 19 and lul.shape[1] == 6
    # t = 0 and round(tf/dt) coarse steps (a tf given to the run)
    assert len(sh) == len(atd) == 4
    # attitude.dat: the t = 0 row, then every coarse step and fine sub-step (slider.dat's rows)
    assert len(att) == len(read_table(d / "slider.dat")) + 1
    # shock.dat is disk_atd.dat in G and mm
    assert np.allclose(sh[:, 2], atd[:, 2] * 1e3, atol=1e-18)
    assert np.allclose(sh[:, 1], atd[:, 1] / 9.81, atol=1e-12)


@pytest.mark.slow
def test_example3_shock_excites_the_disk_and_brings_the_slider_into_contact(tmp_path):
    """example3 (a 6-nm slider): the slider flies when the shock starts, follows the ringing
    disk, and touches it where the disk turns back towards it (its largest negative
    excursion, where its acceleration towards the slider peaks)."""
    from cml_dluls.io.deck import read_dynamics_def
    from cml_dluls.simulation import run
    d = _example_copy("example3", tmp_path)
    shock = read_dynamics_def(d / "dynamics.def").shock
    run(d)
    sh = read_table(d / "shock.dat")
    fh = read_table(d / "fhhist.dat")
    sl = read_table(d / "slider.dat")
    im = read_table(d / "impact.dat")
    assert sh[:, 1].max() == pytest.approx(shock.acc_amp, rel=1e-3)
    after = sh[:, 0] > shock.T_st + shock.T_sh               # after the pulse: ringing
    amp = np.ptp(sh[after, 2]) / 2 * 1e-3
    assert 2e-6 < amp < 2e-5
    # the slider rides on the disk: its z displacement (mm) follows the disk's to 5 %
    zs = np.interp(sh[:, 0], sl[:, 0], sl[:, 4])
    assert np.max(np.abs(zs[after] - sh[after, 2])) < 0.05 * np.max(np.abs(sh[after, 2]))
    # flying when the shock starts: the start-up transient has died out
    before = (fh[:, 0] > shock.T_st - 20e-6) & (fh[:, 0] <= shock.T_st)
    assert np.all(fh[before, 5] > 0.0)
    assert np.all(im[(im[:, 0] > shock.T_st - 20e-6) & (im[:, 0] <= shock.T_st), 1] == 0.0)
    # contact after the shock starts, first where the disk is near its negative extreme
    hit = (im[:, 0] > shock.T_st) & (im[:, 1] > 0.0)
    assert hit.any()
    t_hit = im[hit, 0][0]
    w_hit = np.interp(t_hit, sh[:, 0], sh[:, 2])
    assert w_hit < -0.8 * np.max(np.abs(sh[:, 2]))


def test_w_disk_dat_holds_every_disk_dof(tmp_path):
    """data_opt_disk = 1: w_disk.dat gets t and the 4 DOFs of every disk node per row
    (legacy-outputs.md 1.16); before the shock starts they are all zero."""
    import shutil
    from cml_dluls.simulation import run
    for f in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy(ORACLE / "shock-disk" / f, tmp_path / f)
    text = (ORACLE / "shock-disk" / "dynluls.def").read_text()
    assert "disk_opt data_opt_disk\n1  0\n" in text
    (tmp_path / "dynluls.def").write_text(text.replace("disk_opt data_opt_disk\n1  0\n",
                                                       "disk_opt data_opt_disk\n1  1\n"))
    run(tmp_path, profile="legacy", tf=2e-7)
    w = read_table(tmp_path / "w_disk.dat")
    atd = read_table(tmp_path / "disk_atd.dat")
    assert w.shape == (len(atd), 1 + 4 * 5 * 16)
    assert np.allclose(w[:, 0], atd[:, 0]) and np.all(w[:, 1:] == 0.0)


def _ramp_run(profile, ramp_opt, clearance, steps=400):
    deck = read_dynluls_def(ORACLE / "shock-disk" / "dynluls.def")
    deck.ramp.ramp_opt, deck.ramp.ramp_clrnc = ramp_opt, clearance
    pr, a = deck.problem, deck.actuator
    c = actuator_centre_distance(True, 0, pr.ra, a.xact, a.skeID, profile)
    base = base_angle_rad(deck, PI_SINGLE if profile.single_precision_literals else math.pi)
    sp = shock_params_from_deck(deck, None)
    cpl, note = build_disk_coupling(None, deck, profile, xact=a.xact, len_c2c=c, base_ang=base,
                                    shock_dir=normalised_direction(sp.direction, profile))
    dt, ske = pr.dt, -a.skeID * math.pi / 180.0
    if ramp_opt == 0:      # where the limiter would sit
        from cml_dluls.structure.shock import drive_triangle
        tri = drive_triangle(pr.ra, a.xact, a.skeID, base, deck.ramp.x_ramp, deck.ramp.tht_ramp,
                             profile)
        rp = (tri.ramp_rad, tri.ramp_ang)
    else:
        rp = cpl.ramp_polar
    w, f = [], []
    for n in range(1, steps + 1):
        acc, _ = shock_acceleration(sp, n * dt, profile)
        d = cpl.advance(n * dt, dt, acc, pr.ra, ske)
        w.append(float(cpl.plate.point_coefficients(*rp) @ cpl.plate.w))
        f.append(d.ramp)
    return np.array(w), np.array(f), note


@pytest.mark.parametrize("ramp_opt", [1, 2])
def test_disk_ramp_limiter_holds_the_disk_at_the_ramp_clearance(ramp_opt):
    """ramp_opt 1 (top ramp) / 2 (both): under the oracle's shock the disk under the ramp
    swings beyond the clearance without the limiter; with it, w there never passes
    +clearance (nor -clearance with 2), the multiplier pushes back (>= 0 at the top ramp,
    <= 0 at the bottom one) and is zero whenever the disk is inside the clearance."""
    w0, f0, _ = _ramp_run(CORRECTED, 0, 0.0)
    assert np.all(f0 == 0.0)
    clr = 0.3 * np.max(np.abs(w0))
    assert clr > 0.0 and np.max(w0) > clr
    w, f, note = _ramp_run(CORRECTED, ramp_opt, clr)
    assert "disk-ramp limiter" in note
    tol = 1e-9 * clr
    assert np.max(w) <= clr + tol
    top = f > 0.0
    assert top.any() and np.allclose(w[top], clr, rtol=1e-9)
    if ramp_opt == 2:
        assert np.min(w) >= -clr - tol
        bottom = f < 0.0
        assert np.allclose(w[bottom], -clr, rtol=1e-9)
    else:
        assert not (f < 0.0).any()
    inside = np.abs(w) < clr * (1 - 1e-6)
    assert np.all(f[inside] == 0.0)
