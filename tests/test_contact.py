"""Contact models against closed forms (legacy-numerics.md sections 8.2-8.5)."""
import math

import numpy as np
import pytest
from scipy import integrate, stats

from cml_dluls.contact.asperity import (GW_D, GW_F1, GW_F32, AsperityParams, ContactZone,
                                        asperity_contact, gw_integrals)
from cml_dluls.contact.impact import BulkImpactModel, _flog_legacy, cell_coefficients
from cml_dluls.contact.surface_forces import electrostatic_force, intermolecular_force
from cml_dluls.numerics.gauss_jordan import gauss_jordan_inverse_legacy
from cml_dluls.profiles import CORRECTED, LEGACY


def exact_f(d, n):
    return integrate.quad(lambda s: (s - d) ** n * stats.norm.pdf(s), d, d + 40)[0]


@pytest.mark.parametrize("k", range(0, 101, 7))
def test_gw_table_matches_gaussian_integrals(k):
    d = GW_D[k]
    assert GW_F1[k] == pytest.approx(exact_f(d, 1.0), rel=2e-3, abs=1e-9)
    assert GW_F32[k] == pytest.approx(exact_f(d, 1.5), rel=2e-3, abs=1e-9)


def test_gw_interpolation_hits_table_and_extrapolates_linearly_below_zero():
    f1, f32 = gw_integrals(GW_D[:20])
    assert np.allclose(f1, GW_F1[:20]) and np.allclose(f32, GW_F32[:20])
    f1m, _ = gw_integrals(-0.05)
    assert f1m == pytest.approx(GW_F1[0] + (GW_F1[0] - GW_F1[1]), rel=1e-12)


def _grid(n=18):
    x = np.linspace(0, 1, n)
    y = np.linspace(0, 0.8, n)
    return x, y


def _gw_case(h_nm, profile, hyd_scale=1.0, glide=20e-9):
    x, y = _grid()
    hm, xl = 1e-8, 1e-3
    h = np.full((x.size, y.size), h_nm * 1e-9 / hm)
    faces = [np.zeros_like(h)] * 3 + [h * hyd_scale]
    zone = ContactZone(0.02, 0.03, sigma=3e-9, eta=1e14, radius=1e-6, glide_height=glide)
    params = AsperityParams(model=1, zones=(zone,), youngs_modulus=1e11)
    r = asperity_contact(params, x=x, y=y, h=h, hxl=faces[0], hxr=faces[1], hyu=faces[2],
                         hyd=faces[3], xl=xl, hm=hm, xg=0.5, yg=0.0, zg=0.0, yl=0.8,
                         skew=0.0, radius=0.025, disk_moving=True, p0=101325.0, profile=profile)
    return r, zone, xl


def test_gw_uniform_gap_force_is_the_closed_form():
    r, zone, xl = _gw_case(3.0, CORRECTED)
    area = 1.0 * 0.8 * xl * xl
    d = 3e-9 / zone.sigma
    expected = 4 / 3 * math.sqrt(zone.radius * zone.sigma) * zone.eta * 1e11 * zone.sigma \
        * gw_integrals(d)[1] * area
    assert r.force == pytest.approx(expected, rel=1e-12)
    assert r.force > 0 and r.pitch_moment == pytest.approx(0.0, abs=1e-12 * r.force)
    assert 0 < r.area_ratio < 1


def test_gw_zero_above_glide_height_and_outside_zone():
    r, _, _ = _gw_case(25.0, CORRECTED)
    assert r.force == 0.0


def test_gw_double_scaling_defect_only_in_legacy():
    # the south face height is the minimum: legacy scales it twice (defect 5)
    rc, _, _ = _gw_case(3.0, CORRECTED, hyd_scale=0.9)
    rl, _, _ = _gw_case(3.0, LEGACY, hyd_scale=0.9)
    assert rc.force > 0 and rl.force != pytest.approx(rc.force, rel=1e-3)


def test_elastic_plastic_tends_to_gw_when_yield_is_high():
    x, y = _grid()
    hm, xl = 1e-8, 1e-3
    h = np.full((x.size, y.size), 0.3)
    z = np.zeros_like(h)
    zone = ContactZone(0.02, 0.03, sigma=3e-9, eta=1e14, radius=1e-6, glide_height=20e-9)
    ep = AsperityParams(model=2, zones=(zone,), youngs_modulus=1e11, yield_coefficient=1.6,
                        yield_strength=1e12)
    r = asperity_contact(ep, x=x, y=y, h=h, hxl=z, hxr=z, hyu=z, hyd=z, xl=xl, hm=hm, xg=0.5,
                         yg=0.0, zg=0.0, yl=0.8, skew=0.0, radius=0.025, disk_moving=True,
                         p0=101325.0, profile=CORRECTED)
    d = 0.3 * hm / zone.sigma
    gw = 4 / 3 * math.sqrt(zone.radius * zone.sigma) * zone.eta * 1e11 * zone.sigma \
        * exact_f(d, 1.5) * 0.8 * xl * xl
    assert r.force == pytest.approx(gw, rel=2e-2)


def test_elastic_plastic_refused_in_legacy():
    from cml_dluls.errors import InputError
    x, y = _grid()
    h = np.full((x.size, y.size), 0.3)
    zone = ContactZone(0.02, 0.03, 3e-9, 1e14, 1e-6, 20e-9)
    ep = AsperityParams(model=2, zones=(zone,), youngs_modulus=1e11, yield_coefficient=1.6,
                        yield_strength=1e9)
    with pytest.raises(InputError, match="icmod"):
        asperity_contact(ep, x=x, y=y, h=h, hxl=h, hxr=h, hyu=h, hyd=h, xl=1e-3, hm=1e-8,
                         xg=0.5, yg=0, zg=0, yl=0.8, skew=0, radius=0.025, disk_moving=True,
                         p0=1e5, profile=LEGACY)


def test_electrostatic_uniform_gap():
    x, y = _grid()
    g = 5e-9
    h = np.full((x.size, y.size), g / 1e-8)
    r = electrostatic_force(x=x, y=y, h=h, hm=1e-8, xl=1e-3, yl=0.8, xg=0.5, yg=0.0,
                            potential=0.5)
    # interior nodes only: area between the first and last interior control-volume faces
    ax = (x[-1] + x[-2]) / 2 - (x[0] + x[1]) / 2
    ay = (y[-1] + y[-2]) / 2 - (y[0] + y[1]) / 2
    expected = -8.85e-12 * 0.25 * ax * ay * 1e-6 / (2 * g * g)
    assert r.force == pytest.approx(expected, rel=1e-12)
    assert r.pitch_moment == pytest.approx(0.0, abs=1e-12 * abs(r.force))


def test_intermolecular_uniform_spacing_closed_form():
    x, y = _grid()
    s = 2e-9
    spa = np.full((x.size, y.size), s)
    A, B = 1e-19, 1e-76
    r, _ = intermolecular_force(x=x, y=y, spacing=spa, xl=1e-3, yl=0.8, xg=0.5, yg=0.0,
                                hamaker_a=A, hamaker_b=B, profile=CORRECTED)
    p = -A / (6 * math.pi * s ** 3) + B / (45 * math.pi * s ** 9)
    assert r.force == pytest.approx(p * 0.8e-6, rel=1e-12)
    rl, _ = intermolecular_force(x=x, y=y, spacing=spa, xl=1e-3, yl=0.8, xg=0.5, yg=0.0,
                                 hamaker_a=A, hamaker_b=B, profile=LEGACY)
    assert rl.force != pytest.approx(r.force, rel=1e-9)   # pi = 3.1416 and the corner quirk


def test_cell_integral_of_one_over_r_on_a_square():
    b = 0.3
    c = cell_coefficients(-b, -b, b, b)
    assert sum(c) == pytest.approx(8 * b * math.log(1 + math.sqrt(2)), rel=1e-12)
    assert np.allclose(c, sum(c) / 4)
    cl = cell_coefficients(-b, -b, b, b, log=_flog_legacy)
    assert sum(cl) == pytest.approx(sum(c), rel=1e-5)


def test_legacy_gauss_jordan_inverse():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(7, 7)) + 7 * np.eye(7)
    assert np.allclose(gauss_jordan_inverse_legacy(a, reset_pivot=True) @ a, np.eye(7), atol=1e-12)


@pytest.mark.parametrize("profile", [CORRECTED, LEGACY])
def test_impact_force_grows_with_interference(profile):
    x = np.linspace(0, 1, 34)
    y = np.linspace(0, 0.8, 34)
    forces = []
    for depth in (0.5e-9, 1.0e-9):
        model = BulkImpactModel(youngs_modulus=2e11, poisson=0.3, profile=profile)
        h = np.full((34, 34), 5.0)
        h[26:, 10:24] = -depth / 1e-8      # trailing-edge pad below the disk surface
        r = model(x=x, y=y, h=h, hm=1e-8, xl=1e-3, yl=0.8, xg=0.5, yg=0.0)
        assert r.n_contact > 0 and r.force > 0
        forces.append(r.force)
    assert forces[1] == pytest.approx(2 * forces[0], rel=1e-6)   # linear elasticity


def test_impact_with_zero_modulus_is_an_input_error_naming_the_deck_line():
    from cml_dluls.errors import InputError
    model = BulkImpactModel(youngs_modulus=0.0, poisson=0.3, profile=CORRECTED,
                            source=("dynamics.def", 41))
    x = np.linspace(0, 1, 34)
    y = np.linspace(0, 0.8, 34)
    h = np.full((34, 34), 5.0)
    assert model(x=x, y=y, h=h, hm=1e-8, xl=1e-3, yl=0.8, xg=0.5, yg=0.0).force == 0.0  # no contact: fine
    h[26:, 10:24] = -0.1
    with pytest.raises(InputError) as err:
        model(x=x, y=y, h=h, hm=1e-8, xl=1e-3, yl=0.8, xg=0.5, yg=0.0)
    assert "dynamics.def:41" in str(err.value) and err.value.field == "eyoung"


def test_impact_moments_have_the_sign_of_the_other_slider_forces():
    """A trailing-edge interference (x > xg) on the +y side pushes the slider away from the
    disk behind and beside the pivot: in the corrected profile its moments have the sign of
    F (x - xg) L and F (y - yc) L, the convention of the air bearing and the asperity
    contact in the suspension loads; the legacy (defect 6) has the opposite sign."""
    from cml_dluls.structure.suspension import slider_loads_from_forces
    x = np.linspace(0, 1, 34)
    y = np.linspace(0, 0.8, 34)
    h = np.full((34, 34), 5.0)
    h[26:, 20:30] = -1.0e-9 / 1e-8
    out = {}
    for profile in (CORRECTED, LEGACY):
        model = BulkImpactModel(youngs_modulus=2e11, poisson=0.3, profile=profile)
        out[profile.name] = model(x=x, y=y, h=h, hm=1e-8, xl=1e-3, yl=0.8, xg=0.5, yg=0.0)
    c, lg = out["corrected"], out["legacy"]
    assert c.force > 0 and c.pitch_moment > 0 and c.roll_moment > 0
    assert lg.pitch_moment < 0
    # same loads as an air-bearing force of the same size at the impact's centre of force
    xc = 0.5 + c.pitch_moment / (c.force * 1e-3)
    yc = 0.4 + c.roll_moment / (c.force * 1e-3)
    assert 26 / 33 <= xc <= 1.0 and 20 / 33 * 0.8 <= yc <= 29 / 33 * 0.8
    a = slider_loads_from_forces(f=0.0, xf=0.5, yf=0.4, xg=0.5, yg=0.0, xl=1e-3, ske=0.0,
                                 fcont=c.force, fsctx=c.pitch_moment, fscty=c.roll_moment)
    b = slider_loads_from_forces(f=c.force, xf=xc, yf=yc - 0.4, xg=0.5, yg=0.0, xl=1e-3, ske=0.0)
    assert a.m_pitch == pytest.approx(b.m_pitch, rel=1e-9)
    assert a.m_roll == pytest.approx(b.m_roll, rel=1e-9)
