"""Shock pulses and shock body forces (legacy-numerics.md section 10, 14, 16
items 0, 13, 14, 15; PATCHES.md B1)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cml_dluls.errors import InputError
from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED
from cml_dluls.structure.shock import (G_SINGLE, PI_SINGLE, ShockParams, actuator_centre_distance,
                                       disk_shock_body_force, drive_triangle, normalised_direction,
                                       pulse_shape, shock_acceleration, slider_drive_angle,
                                       suspension_body_accelerations, suspension_shock_components,
                                       user_shock_value)

T_ST, T_SH, G = 2e-4, 1e-4, 300.0
TIMES = np.linspace(0.0, 6e-4, 601)


def acc(profile, mod, t, t_const=1e-4):
    return shock_acceleration(ShockParams(mod, (0, 0, 1), T_ST, T_SH, G, t_const), t, profile)[0]


def test_single_precision_literals():
    assert G_SINGLE == 9.8100004196167 or abs(G_SINGLE - 9.81000041961670) < 1e-14
    assert abs(PI_SINGLE - 3.14159274101257) < 1e-14


@pytest.mark.parametrize("profile", [CORRECTED, LEGACY])
def test_half_sine_square_and_sine_closed_forms(profile):
    g = 9.81000041961670 if profile is LEGACY else 9.81
    pi = 3.14159274101257 if profile is LEGACY else math.pi
    for t in TIMES:
        inside = T_ST < t < T_ST + T_SH
        half = -G * g * math.sin((t - T_ST) * pi / T_SH) if inside else 0.0
        assert acc(profile, 1, t) == pytest.approx(half, rel=1e-13, abs=1e-9)
        assert acc(profile, 2, t) == pytest.approx(-G * g if inside else 0.0, rel=1e-13)
        sine = -G * g * math.sin((t - T_ST) * pi / T_SH) if t > T_ST else 0.0
        assert acc(profile, 3, t) == pytest.approx(sine, rel=1e-12, abs=1e-9)
    # peak of the half sine, sign: acc_val = 9.81 * (-G)
    assert acc(profile, 1, T_ST + T_SH / 2) == pytest.approx(-G * g, rel=1e-12)
    # no shock
    assert acc(profile, 0, 3e-4) == 0.0


def test_decaying_sine_absolute_vs_relative_time():
    tc = 1e-4
    for t in TIMES[TIMES > T_ST][::17]:
        leg = acc(LEGACY, 4, t, tc)
        cor = acc(CORRECTED, 4, t, tc)
        assert leg == pytest.approx(-G * G_SINGLE * math.exp(-t / tc)
                                    * math.sin((t - T_ST) * PI_SINGLE / T_SH), rel=1e-12, abs=1e-9)
        assert cor == pytest.approx(-G * 9.81 * math.exp(-(t - T_ST) / tc)
                                    * math.sin((t - T_ST) * math.pi / T_SH), rel=1e-12, abs=1e-9)
    assert acc(LEGACY, 4, T_ST * 0.5, tc) == 0.0
    # defect 14: the legacy amplitude is smaller by exp(-T_st/T_cnst)
    t = T_ST + T_SH / 2
    assert acc(LEGACY, 4, t, tc) / acc(CORRECTED, 4, t, tc) == pytest.approx(
        math.exp(-T_ST / tc) * G_SINGLE / 9.81, rel=1e-6)


def test_pulse_shape_boundaries_are_open_intervals():
    for mod in (1, 2):
        assert pulse_shape(mod, T_ST, T_ST, T_SH, 1.0, CORRECTED) == 0.0
        assert pulse_shape(mod, T_ST + T_SH, T_ST, T_SH, 1.0, CORRECTED) == 0.0
    assert pulse_shape(2, T_ST + 1e-9, T_ST, T_SH, 1.0, CORRECTED) == 1.0


def test_user_shock_table_both_profiles():
    tab = np.array([[0.0, 0.0], [1e-4, 100.0], [2e-4, 300.0], [3e-4, 0.0]])
    sp = ShockParams(5, (0, 0, 1), user_table=tab)
    # corrected: linear interpolation, table in m/s^2 as documented, negated; 0 outside
    assert shock_acceleration(sp, 1.5e-4, CORRECTED)[0] == pytest.approx(-200.0)
    assert shock_acceleration(sp, 3.5e-4, CORRECTED)[0] == 0.0
    # legacy: values as given (no 9.81), pivot kept between calls
    pivot = 0
    out = []
    for t in (0.5e-4, 1.5e-4, 2.0e-4, 2.5e-4, 3.5e-4):
        a, pivot = shock_acceleration(sp, t, LEGACY, pivot)
        out.append(a)
    assert out[0] == pytest.approx(-50.0)
    assert out[1] == pytest.approx(-200.0)
    assert out[2] == pytest.approx(-300.0)
    # last segment: the search stops one row early -> extrapolated from the previous segment
    assert out[3] == pytest.approx(-400.0)
    assert out[4] == 0.0
    v, p = user_shock_value(tab, 1.5e-4, 0, LEGACY)
    assert v == pytest.approx(200.0) and p == 2


def test_direction_normalisation():
    d = normalised_direction((3.0, 0.0, 4.0), CORRECTED)
    np.testing.assert_allclose(d, [0.6, 0.0, 0.8])
    assert np.all(np.isnan(normalised_direction((0, 0, 0), LEGACY)))
    assert np.all(normalised_direction((0, 0, 0), CORRECTED) == 0.0)
    with pytest.raises(InputError, match="direction"):
        ShockParams(1, (0, 0, 0), T_ST, T_SH, G).validate(CORRECTED)
    with pytest.raises(InputError, match="T_sh"):
        ShockParams(1, (0, 0, 1), T_ST, 0.0, G).validate(LEGACY)
    ShockParams(0, (0, 0, 0)).validate(CORRECTED)


def test_suspension_shock_components_and_frame():
    acc_val = -9.81 * 1000.0        # +1000 G input
    # pure +z: the suspension z DOFs get -9.81 G 1e3 mm/s^2 (towards the disk)
    for prof in (CORRECTED, LEGACY):
        ax, ay, az = suspension_shock_components(acc_val, np.array([0, 0, 1.0]), 0.3, 0, prof)
        assert az == pytest.approx(-9.81e6) and ax == 0.0 and ay == 0.0
    # in-plane: rotated by phi
    phi = 0.4
    d = normalised_direction((1.0, 2.0, 0.0), CORRECTED)
    ax, ay, az = suspension_shock_components(acc_val, d, phi, 0, CORRECTED)
    A = -acc_val * 1e3
    assert ax == pytest.approx(A * (d[0] * math.cos(phi) + d[1] * math.sin(phi)))
    assert ay == pytest.approx(A * (d[0] * math.sin(phi) - d[1] * math.cos(phi)))
    # load/unload runs: no shock; NaN direction propagates in the legacy only
    nan_d = normalised_direction((0, 0, 0), LEGACY)
    assert np.isnan(suspension_shock_components(acc_val, nan_d, 0.0, 1, LEGACY)[2])
    assert suspension_shock_components(acc_val, d, float("nan"), 2, CORRECTED) == (0.0, 0.0, 0.0)


def test_drive_angle_b1_patch_and_corrected_triangle():
    ra, xact, skew, base = 0.027, 0.045, 5.5, 0.1
    # legacy / oracle builds: without the disk model len_c2c = 0 and (B1) phi = base_ang
    for prof in (LEGACY, ORACLE_CORRECTED):
        c = actuator_centre_distance(False, 0, ra, xact, skew, prof)
        assert c == 0.0
        assert slider_drive_angle(ra, xact, c, base, prof) == base
    # with the disk model (shock run): the triangle
    c = actuator_centre_distance(True, 0, ra, xact, skew, LEGACY)
    skw = skew * PI_SINGLE / 180.0
    assert c == pytest.approx(math.sqrt(ra ** 2 + xact ** 2 - 2 * ra * xact * math.sin(skw)))
    phi = slider_drive_angle(ra, xact, c, base, LEGACY)
    assert phi == pytest.approx(base - math.acos((c * c + xact * xact - ra * ra) / (2 * c * xact)))
    tri = drive_triangle(ra, xact, skew, base, 0.05, 5.0, LEGACY)
    assert tri.x_cent == pytest.approx(c) and base - tri.tht_sldr == pytest.approx(phi)
    # corrected: the triangle in every configuration
    cc = actuator_centre_distance(False, 1, ra, xact, skew, CORRECTED)
    assert cc > 0 and np.isfinite(slider_drive_angle(ra, xact, cc, base, CORRECTED))


def test_body_accelerations_by_dof_type():
    types_ = np.array([1, 2, 3, 4, 5, 6, 0, 3])
    coords = np.column_stack([np.arange(8.0) + 10.0, np.zeros(8), np.zeros(8)])
    g = suspension_body_accelerations(types_, coords, vact=-3.0, aact=50.0, ax=1.0, ay=2.0, az=3.0)
    np.testing.assert_allclose(g, [9.0 * 10 + 1.0, 50.0 * 11 + 2.0, 3.0, 0.0, 0.0, 50.0, 0.0, 3.0])


def test_disk_shock_body_force():
    m = np.arange(16.0).reshape(4, 4)
    w = np.array([0, 2])
    d = normalised_direction((1.0, 0.0, 1.0), CORRECTED)
    leg = disk_shock_body_force(m, w, 2.0, d, LEGACY)
    np.testing.assert_allclose(leg, -(m[:, 0] + m[:, 2]) * 2.0)
    np.testing.assert_allclose(disk_shock_body_force(m, w, 2.0, d, CORRECTED), leg * d[2])


def test_legacy_shock_case_z_history_reproduced():
    """legacy-cases/shock (30 G half-sine from 100 to 300 us, unpatched build): driven by
    the reference air-bearing force (wload.dat), the z chain of the toy suspension
    (slider z, dimple force, tab, fldz) follows the legacy history through the pulse.
    The toy's z DOFs are decoupled from pitch/roll/in-plane, so the unlogged shear loads
    do not enter; this checks the pulse, its sign (a +z shock pushes towards the disk),
    the body force M g, and the legacy Newmark update over 6000 steps."""
    from conftest import LEGACY_CASES
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.io.suspension_files import read_suspension
    from cml_dluls.io.tables import read_table
    from cml_dluls.structure.from_deck import (actuator_params_from_deck, initial_attitude_from_deck,
                                               shock_params_from_deck, suspension_params_from_deck)
    from cml_dluls.structure.suspension import SuspensionModel
    from cml_dluls.structure.suspension_params import SliderLoads
    d = LEGACY_CASES / "shock"
    deck = read_dynluls_def(d / "dynluls.def")
    model = SuspensionModel(read_suspension(d, size=deck.suspension.i_suspsize),
                            suspension_params_from_deck(deck), LEGACY)
    ap, sp = actuator_params_from_deck(deck), shock_params_from_deck(deck)
    assert sp.shk_mod == 1 and sp.t_start == 1e-4
    st = model.initial_state(initial_attitude_from_deck(deck)).state
    ref = {n: read_table(d / "expected-legacy" / n) for n in ("wload.dat", "slider.dat",
                                                                 "cestatii.dat", "lultab.dat")}
    p = deck.problem
    dirn = normalised_direction(sp.direction, LEGACY)
    phi = slider_drive_angle(p.ra, ap.xact, actuator_centre_distance(False, 0, p.ra, ap.xact,
                                                                     ap.skew_idema_deg, LEGACY),
                             0.0, LEGACY)
    n, t, out = 6000, 0.0, []
    for k in range(n):
        acc, _ = shock_acceleration(sp, t + p.dt, LEGACY)
        trial = model.solve(st, SliderLoads(fz=ref["wload.dat"][k + 1][1] * 1e3),
                            shock=suspension_shock_components(acc, dirn, phi, 0, LEGACY))
        st, ev = model.advance(st, trial)
        assert ev == []
        t = t + p.dt
        out.append((t, model.slider_displacements(st)[2], model.contact_forces(st)[0],
                    model.tab_displacement(st), trial.fldz))
    out = np.array(out)
    np.testing.assert_allclose(out[:, 0], ref["slider.dat"][:n, 0], rtol=1e-12)
    np.testing.assert_allclose(out[:, 1], ref["slider.dat"][:n, 4], rtol=0, atol=5e-12)
    np.testing.assert_allclose(out[:, 2], ref["cestatii.dat"][:n, 3], rtol=2e-8)
    np.testing.assert_allclose(out[:, 3], ref["lultab.dat"][:n, 2], rtol=0, atol=5e-12)
    np.testing.assert_allclose(out[:, 4], ref["slider.dat"][:n, 1], rtol=0, atol=1e-6)
    # the pulse really acted: the slider was pushed towards the disk by ~0.6 nm
    assert out[:, 1].min() < out[0, 1] - 5e-7
