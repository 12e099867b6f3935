"""Disk model (issue 6): eigenfrequencies, shock response, legacy disk_atd.dat."""
import numpy as np
import pytest

from cml_dluls.profiles import CORRECTED, LEGACY
from cml_dluls.structure.disk import (TABLE_6_1, DiskModel, DiskParams, disk_under_slider,
                                      shape_functions, slider_polar_position)


def test_shape_functions_interpolate_nodal_dofs():
    drad, dang = 2e-3, 0.4
    corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    for k, (a, b) in enumerate(corners):
        s = shape_functions(a, b, drad, dang)
        e = np.zeros(16)
        e[k] = 1
        assert np.allclose(s["N"], e, atol=1e-14)
        e = np.zeros(16)
        e[4 + k] = 1
        assert np.allclose(2 / drad * s["Na"], e, atol=1e-14)       # dw/dr DOF
        e = np.zeros(16)
        e[8 + k] = 1
        assert np.allclose(2 / dang * s["Nb"], e, atol=1e-14)       # dw/dtheta DOF
    # a bicubic-complete field is reproduced exactly inside the element
    a, b = 0.3, -0.6
    s = shape_functions(a, b, drad, dang)
    # w = r^2 theta (r, theta local: r = drad/2 (1+a), theta = dang/2 (1+b))
    nodes_rt = [((1 + ca) * drad / 2, (1 + cb) * dang / 2) for ca, cb in corners]
    w = np.zeros(16)
    for k, (r, t) in enumerate(nodes_rt):
        w[k], w[4 + k], w[8 + k], w[12 + k] = r * r * t, 2 * r * t, r * r, 2 * r
    r, t = (1 + a) * drad / 2, (1 + b) * dang / 2
    assert s["N"] @ w == pytest.approx(r * r * t, rel=1e-12)


def test_table_6_1_umbrella_mode_and_mesh_convergence(capsys):
    freqs = {}
    for nr, na in ((4, 16), (8, 16), (12, 24)):
        p = DiskParams(**{**TABLE_6_1.__dict__, "n_rad": nr, "n_ang": na})
        freqs[(nr, na)] = DiskModel(p, CORRECTED).umbrella_frequency()
    with capsys.disabled():
        print("\nTable 6.1 disk umbrella mode (Hz):",
              ", ".join(f"{k[0]}x{k[1]}: {v:.1f}" for k, v in freqs.items()))
    f = freqs[(12, 24)]
    assert abs(f - 3040.0) / 3040.0 < 0.03           # the dissertation's 3.04 kHz
    assert abs(freqs[(8, 16)] - f) / f < 1e-3         # mesh-converged
    assert f == pytest.approx(3020.0, rel=5e-3)       # clamped-free Kirchhoff plate value


def _post_shock_amplitude(duration, g=200.0):
    m = DiskModel(TABLE_6_1, CORRECTED)
    dt = 2e-6
    t_end = duration + 2e-3
    n = int(round(t_end / dt))
    tip = []
    r, th = TABLE_6_1.ro, 0.0
    for k in range(1, n + 1):
        t = k * dt
        acc = 9.81 * g * np.sin(np.pi * t / duration) if t < duration else 0.0
        m.step(dt, -acc)
        if t > duration:
            tip.append(m.response_at(r, th)[0])
    return np.ptp(tip) / 2


def test_short_pulse_excites_the_umbrella_mode_much_more(capsys):
    a02 = _post_shock_amplitude(0.2e-3)
    a05 = _post_shock_amplitude(0.5e-3)
    with capsys.disabled():
        print(f"\npost-shock OD amplitude, 200 G half-sine: 0.2 ms {a02 * 1e9:.1f} nm, "
              f"0.5 ms {a05 * 1e9:.1f} nm, ratio {a02 / a05:.1f}")
    assert a02 / a05 > 5


def test_static_deflection_under_uniform_acceleration_is_axisymmetric():
    m = DiskModel(TABLE_6_1, CORRECTED)
    f = m.body_load(-9.81)
    u = np.zeros(m.ndof)
    u[m.free] = np.linalg.solve(m.K[np.ix_(m.free, m.free)], f[m.free])
    rim = u[0::4].reshape(TABLE_6_1.n_ang, m.n_rad_node)[:, -1]
    assert np.ptp(rim) < 1e-9 * abs(rim).max()
    assert rim[0] > 0    # acceleration -g along z: the plate bends towards +z


def test_slider_position_on_the_disk():
    r, th = slider_polar_position(0.027, 0.01345, np.deg2rad(5.5), 0.0)
    assert r == pytest.approx(0.027, rel=1e-12)
    assert 0 <= th < 2 * np.pi


@pytest.mark.parametrize("profile", [LEGACY, CORRECTED])
def test_disk_response_read_in_the_right_frame(profile):
    p = DiskParams(**{**TABLE_6_1.__dict__, "rpm": 7200.0})
    m = DiskModel(p, profile)
    m.w[:] = 0.0
    # a one-nodal-diameter field w = r cos(theta) * 1e-9
    for node in range(m.n_node):
        ia, jr = divmod(node, m.n_rad_node)
        r, th = m.rad_grid[jr], ia * m.dang
        m.w[4 * node:4 * node + 4] = 1e-9 * np.array([r * np.cos(th), np.cos(th),
                                                      -r * np.sin(th), -np.sin(th)])
    t = 1e-4
    d = disk_under_slider(m, 0.01, 1.0, t, 0.0)
    th_read = 1.0 - m.omega * t if profile.disk_model_defects else 1.0
    assert -d.w == pytest.approx(1e-9 * 0.01 * np.cos(th_read), rel=2e-3)


def _oracle_disk_history(profile, case="shock-disk"):
    """Run the disk alone through the oracle deck's shock (one-way coupling)."""
    from conftest import ORACLE
    from cml_dluls.io.deck import read_dynluls_def
    from cml_dluls.structure.disk import disk_params_from_deck
    from cml_dluls.structure.shock import ShockParams, shock_acceleration

    deck = read_dynluls_def(ORACLE / case / "dynluls.def")
    model = DiskModel(disk_params_from_deck(deck), profile)
    s = deck.shock
    sp = ShockParams(shk_mod=s.shk_mod, direction=(s.sx, s.sy, s.sz), t_start=s.T_st,
                     t_shock=s.T_sh, amplitude_g=s.acc_amp, t_const=s.T_cnst)
    a = deck.actuator
    skew = np.deg2rad(a.skeID)
    r, th = slider_polar_position(deck.problem.ra, a.xact, skew, np.deg2rad(deck.base.base_ang))
    dt = deck.problem.dt
    rows = [(0.0, 0.0, 0.0, 0.0, 0.0)]
    t = 0.0
    while t <= deck.problem.tf:
        acc, _ = shock_acceleration(sp, t + dt, profile)
        model.step(dt, acc)
        t = t + dt
        d = disk_under_slider(model, r, th, t, -skew)
        rows.append((t, -acc, d.w, d.slope_x, d.slope_y))
    return np.array(rows)


@pytest.mark.parametrize("profile,ref", [(LEGACY, "expected-legacy"),
                                         (CORRECTED, "expected-corrected")])
def test_disk_atd_matches_the_oracle_over_the_whole_run(profile, ref):
    from conftest import ORACLE
    from cml_dluls.io.tables import read_table
    expected = read_table(ORACLE / "shock-disk" / ref / "disk_atd.dat")
    got = _oracle_disk_history(profile)
    n = min(len(got), len(expected))
    assert n == len(expected)
    assert np.allclose(got[:n, 0], expected[:n, 0], rtol=0, atol=1e-12)
    for col in (1, 2, 3, 4):
        dev = np.max(np.abs(got[:n, col] - expected[:n, col])) / np.max(np.abs(expected[:n, col]))
        assert dev < (1e-6 if profile is LEGACY else 1e-2), (col, dev)
