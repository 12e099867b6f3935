"""The v5.1 station disk and its built-in Table 6.1 default (axisymmetric plate)."""
import numpy as np
import pytest

from cml_dluls.profiles import CORRECTED
from cml_dluls.structure.disk import TABLE_6_1, DiskModel
from cml_dluls.structure.disk_axisymmetric import (_lagrange3, axisymmetric_plate,
                                                   disk_under_slider_v51)


def test_builtin_default_umbrella_mode_agrees_with_the_2d_plate():
    f1 = axisymmetric_plate().natural_frequencies(1)[0]
    f2 = DiskModel(TABLE_6_1, CORRECTED).umbrella_frequency()
    assert abs(f1 - 3040) / 3040 < 0.03
    assert f1 == pytest.approx(f2, rel=1e-3)


def test_quadratic_interpolation_is_exact_for_quadratics():
    nodes = np.array([1.0, 2.0, 4.0])
    L, dL = _lagrange3(nodes, 2.7)
    g = lambda r: 3 * r * r - r + 2      # noqa: E731
    assert L @ g(nodes) == pytest.approx(g(2.7), rel=1e-13)
    assert dL @ g(nodes) == pytest.approx(6 * 2.7 - 1, rel=1e-13)


def test_shock_response_matches_the_2d_plate_under_the_slider():
    disk1 = axisymmetric_plate()
    disk2 = DiskModel(TABLE_6_1, CORRECTED)
    dt, T = 2e-6, 0.2e-3
    r = 12e-3
    h1, h2 = [], []
    for k in range(1, 300):
        t = k * dt
        acc = -9.81 * 125 * np.sin(np.pi * t / T) if t < T else 0.0
        disk1.step(dt, acc)
        disk2.step(dt, acc)
        h1.append(disk_under_slider_v51(disk1, r, 0.0).w)
        h2.append(-disk2.response_at(r, 0.3)[0])
    h1, h2 = np.array(h1), np.array(h2)
    assert np.max(np.abs(h1 - h2)) < 0.02 * np.max(np.abs(h2))
