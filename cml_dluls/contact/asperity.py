"""Asperity contact between slider and disk (docs/numerics.md §8.4).

Two statistical models of a rough disk against the smooth slider, both per
contact zone (a radial band of the disk with its own roughness parameters):

* Greenwood-Williamson (``icmod = 1``): Gaussian summit heights of standard
  deviation ``sigma``, summit density ``eta`` and summit radius ``R``.  Per
  cell the force is ``(4/3) sqrt(R sigma) eta E sigma F_{3/2}(d) dA`` and the
  real contact area ``pi eta R sigma F_1(d) dA``, with ``d`` the local
  separation over sigma.  The legacy code interpolates F_1 and F_{3/2} in a
  110-point table; both profiles use that table (the numbers the legacy users
  know), ``corrected`` only fixes the double scaling of the local spacing
  (switch ``gw_double_scaling``).
* Elastic-plastic (``icmod = 2``, Chang-Etsion-Bogy as the legacy sets it up):
  summits deform elastically up to the critical interference
  ``w_c = R (pi K Y / (2 E))^2`` and plastically beyond.  The legacy code is
  broken (switch ``elastic_plastic_qromb_defect``: its Romberg routine never
  assigns its result, the output is undefined).  ``corrected`` evaluates the integrals properly (adaptive
  Gauss-Kronrod via scipy on a 1-D table, then interpolation).  ``legacy``
  refuses to run it with a clear message, because the legacy numbers are
  undefined and cannot be reproduced.

Inputs are the legacy's normalised grid: node coordinates ``x``, ``y`` (divided
by the slider length ``xl``), node heights ``h`` and the four face heights
``hxl, hxr, hyu, hyd`` (divided by ``hm``), all arrays indexed ``[i, j]`` with
``i`` along x.  Output forces in newtons, moments in N m.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InputError
from ..profiles import NumericsProfile

#: Separations d = h/sigma of the legacy GW table (110 entries).
GW_D = np.concatenate([np.round(np.arange(0, 101) * 0.05, 2),
                       [5.5, 6.0, 7.0, 8.0, 9.0, 10.0, 20.0, 500.0, 1.0e9]])
#: Area integral F_1(d) = int_d^inf (s - d) phi(s) ds of the unit Gaussian, as tabulated.
GW_F1 = np.array([
    0.3989, 0.3744, 0.3509, 0.3284, 0.3069, 0.2863, 0.2668, 0.2481, 0.2304, 0.2137,
    0.1978, 0.1828, 0.1687, 0.1554, 0.1429, 0.1312, 0.1202, 0.1100, 0.1004, 0.9156e-1,
    0.8332e-1, 0.7568e-1, 0.6862e-1, 0.6210e-1, 0.5610e-1, 0.5059e-1, 0.4553e-1, 0.4090e-1,
    0.3667e-1, 0.3281e-1, 0.2930e-1, 0.2612e-1, 0.2324e-1, 0.2064e-1, 0.1829e-1, 0.1617e-1,
    0.1428e-1, 0.1257e-1, 0.1105e-1, 0.9698e-2, 0.8490e-2, 0.7418e-2, 0.6468e-2, 0.5628e-2,
    0.4887e-2, 0.4235e-2, 0.3662e-2, 0.3159e-2, 0.2720e-2, 0.2337e-2, 0.2004e-2, 0.1715e-2,
    0.1464e-2, 0.1247e-2, 0.1060e-2, 0.8992e-3, 0.7611e-3, 0.6428e-3, 0.5417e-3, 0.4555e-3,
    0.3822e-3, 0.3199e-3, 0.2673e-3, 0.2228e-3, 0.1852e-3, 0.1537e-3, 0.1273e-3, 0.1051e-3,
    0.8666e-4, 0.7127e-4, 0.5848e-4, 0.4788e-4, 0.3911e-4, 0.3188e-4, 0.2592e-4, 0.2103e-4,
    0.1702e-4, 0.1375e-4, 0.1108e-4, 0.8908e-5, 0.7145e-5, 0.5718e-5, 0.4566e-5, 0.3637e-5,
    0.2891e-5, 0.2292e-5, 0.1814e-5, 0.1432e-5, 0.1127e-5, 0.8857e-6, 0.6942e-6, 0.5429e-6,
    0.4236e-6, 0.3297e-6, 0.2560e-6, 0.1984e-6, 0.1533e-6, 0.1182e-6, 0.9096e-7, 0.6982e-7,
    0.5346e-7, 0.3255e-8, 0.1564e-9, 0.1760e-12, 0.7550e-16, 0.1225e-19, 0.7475e-24,
    0.1370e-89, 0.0, 0.0])
#: Force integral F_{3/2}(d) = int_d^inf (s - d)^{3/2} phi(s) ds, as tabulated.
GW_F32 = np.array([
    0.4299, 0.4000, 0.3715, 0.3446, 0.3191, 0.2952, 0.2725, 0.2513, 0.2313, 0.2127,
    0.1951, 0.1789, 0.1636, 0.1495, 0.1363, 0.1241, 0.1127, 0.1023, 0.9267e-1, 0.8382e-1,
    0.7567e-1, 0.6819e-1, 0.6132e-1, 0.5508e-1, 0.4935e-1, 0.4417e-1, 0.3944e-1, 0.3517e-1,
    0.3129e-1, 0.2779e-1, 0.2463e-1, 0.2180e-1, 0.1925e-1, 0.1697e-1, 0.1493e-1, 0.1311e-1,
    0.1149e-1, 0.1005e-1, 0.8773e-2, 0.7646e-2, 0.6646e-2, 0.5769e-2, 0.4995e-2, 0.4319e-2,
    0.3724e-2, 0.3207e-2, 0.2754e-2, 0.2362e-2, 0.2020e-2, 0.1725e-2, 0.1469e-2, 0.1250e-2,
    0.1060e-2, 0.8979e-3, 0.7587e-3, 0.6396e-3, 0.5380e-3, 0.4518e-3, 0.3784e-3, 0.3164e-3,
    0.2639e-3, 0.2197e-3, 0.1825e-3, 0.1513e-3, 0.1251e-3, 0.1032e-3, 0.8500e-4, 0.6984e-4,
    0.5725e-4, 0.4684e-4, 0.3823e-4, 0.3113e-4, 0.2529e-4, 0.2051e-4, 0.1660e-4, 0.1340e-4,
    0.1079e-4, 0.8670e-5, 0.6952e-5, 0.5561e-5, 0.4438e-5, 0.3535e-5, 0.2809e-5, 0.2227e-5,
    0.1762e-5, 0.1391e-5, 0.1095e-5, 0.8603e-6, 0.6743e-6, 0.5274e-6, 0.4115e-6, 0.3204e-6,
    0.2488e-6, 0.1928e-6, 0.1491e-6, 0.1150e-6, 0.8851e-7, 0.6796e-7, 0.5206e-7, 0.3979e-7,
    0.3034e-7, 0.1774e-8, 0.8204e-10, 0.8621e-13, 0.3478e-16, 0.5341e-20, 0.3101e-24,
    0.4059e-90, 0.0, 0.0])
assert GW_D.size == GW_F1.size == GW_F32.size == 110


@dataclass(frozen=True)
class ContactZone:
    """One radial contact zone of the disk (deck contact menu), SI units."""
    r_start: float        #: zone radius bound (m), either order
    r_end: float          #: other zone radius bound (m)
    sigma: float          #: rms summit height sigma (m)
    eta: float            #: summit density (1/m^2)
    radius: float         #: summit radius R (m)
    glide_height: float   #: glide height (m): no contact computed above it

    def contains(self, r: float) -> bool:
        lo, hi = sorted((self.r_start, self.r_end))
        return lo <= r <= hi


@dataclass(frozen=True)
class AsperityParams:
    model: int                    #: icmod: 0 none, 1 GW, 2 elastic-plastic
    zones: tuple                  #: ContactZone, at most 5 are searched (legacy)
    youngs_modulus: float         #: composite E (Pa)
    friction: float = 0.0         #: frcoe, Coulomb friction coefficient
    yield_coefficient: float = 0.0  #: ydcoe K = 1.282 + 1.158 nu
    yield_strength: float = 0.0   #: ydst Y (Pa)


@dataclass
class AsperityResult:
    force: float = 0.0            #: fcr (N), towards pushing the slider off the disk
    pitch_moment: float = 0.0     #: txr (N m) about the pivot
    roll_moment: float = 0.0      #: tyr (N m) about the pivot
    yaw_moment: float = 0.0       #: tzr (N m), friction
    area_ratio: float = 0.0       #: real / apparent contact area
    max_pressure: float = 0.0     #: f_maxcrp, max contact pressure (units of p0)
    pressure: np.ndarray | None = None  #: contact pressure per node (units of p0)


def gw_integrals(d):
    """F_1(d), F_{3/2}(d) by linear interpolation in the legacy table.

    Interval search as the legacy ``locate`` (``t_j < d <= t_{j+1}``); d below the
    table uses the first segment (linear extrapolation), d beyond uses the last.
    """
    d = np.asarray(d, dtype=float)
    j = np.clip(np.searchsorted(GW_D, d, side="left") - 1, 0, GW_D.size - 2)
    t0, t1 = GW_D[j], GW_D[j + 1]
    a = (d - t1) / (t0 - t1)
    b = (d - t0) / (t1 - t0)
    return a * GW_F1[j] + b * GW_F1[j + 1], a * GW_F32[j] + b * GW_F32[j + 1]


def cell_areas(x, y, nxx: int, nyy: int):
    """Legacy control areas over nodes 1..nxx, 1..nyy (half cells at the edges)."""
    dx = np.empty(nxx)
    dx[0] = (x[1] - x[0]) / 2
    dx[1:nxx - 1] = (x[2:nxx] - x[0:nxx - 2]) / 2
    dx[nxx - 1] = (x[nxx - 1] - x[nxx - 2]) / 2
    dy = np.empty(nyy)
    dy[0] = (y[1] - y[0]) / 2
    dy[1:nyy - 1] = (y[2:nyy] - y[0:nyy - 2]) / 2
    dy[nyy - 1] = (y[nyy - 1] - y[nyy - 2]) / 2
    return dx, dy


def find_zone(params: AsperityParams, radius: float):
    """First of at most 5 zones containing the current radius (legacy order)."""
    for zone in params.zones[:5]:
        if zone.contains(radius):
            return zone
    return None


def local_spacing(h, hxl, hxr, hyu, hyd, scale: float, profile: NumericsProfile):
    """Smallest non-zero of node and face heights, times ``scale`` (= hm/sigma).

    Legacy order: node, then hxl, hxr, hyu, hyd replace it when smaller and
    non-zero.  Defect 5 (``gw_double_scaling``): when ``hyd`` wins it is scaled
    twice.
    """
    hint = np.array(h, dtype=float, copy=True)
    for face in (hxl, hxr, hyu):
        take = (face < hint) & (face != 0.0)
        hint = np.where(take, face, hint)
    take = (hyd < hint) & (hyd != 0.0)
    if profile.gw_double_scaling:
        hint = np.where(take, scale * hyd, hint)
    else:
        hint = np.where(take, hyd, hint)
    return scale * hint


def asperity_contact(params: AsperityParams, *, x, y, h, hxl, hxr, hyu, hyd, xl: float,
                     hm: float, xg: float, yg: float, zg: float, yl: float, skew: float,
                     radius: float, disk_moving: bool, p0: float, igp1: bool = False,
                     profile: NumericsProfile) -> AsperityResult:
    """Asperity contact force and moments on the slider (section 8.4).

    ``x, y`` normalised node coordinates; heights normalised by ``hm``; ``xg, yg, zg``
    pivot/centre of gravity normalised by ``xl``; ``skew`` internal sign (rad).
    """
    res = AsperityResult()
    if params.model == 0 or not params.zones or params.youngs_modulus == 0.0:
        return res
    zone = find_zone(params, radius)
    if zone is None:
        return res
    if zone.sigma == 0.0 or zone.eta == 0.0 or zone.radius == 0.0:
        return res
    nx, ny = len(x), len(y)
    nxx, nyy = (nx - 1, ny - 1) if igp1 else (nx, ny)
    dx, dy = cell_areas(x, y, nxx, nyy)
    dxdy = dx[:, None] * dy[None, :]
    atot = dxdy.sum() * xl * xl
    sig, E = zone.sigma, params.youngs_modulus
    ght = zone.glide_height / sig
    fmotion = 1.0 if disk_moving else 0.0
    hcg = 2.0 * zg * xl
    ssk, csk = np.sin(skew), np.cos(skew)
    X = np.asarray(x[:nxx])[:, None]
    Y = np.asarray(y[:nyy])[None, :]
    sl = (slice(0, nxx), slice(0, nyy))
    if params.model == 1:
        d = local_spacing(h[sl], hxl[sl], hxr[sl], hyu[sl], hyd[sl], hm / sig, profile)
        f1, f32 = gw_integrals(d)
        inside = d <= ght
        f1 = np.where(inside, f1, 0.0)
        f32 = np.where(inside, f32, 0.0)
        coe1 = 4.0 * np.sqrt(zone.radius * sig) * zone.eta * E * sig * xl * xl / 3.0
        pc = coe1 * f32 / xl / xl / p0
        af = coe1 * f32 * dxdy
        area = np.pi * zone.eta * zone.radius * sig * xl * xl * (f1 * dxdy).sum()
        res.yaw_moment = float((af * params.friction * (csk * (X - 0.5) * xl
                                                       + ssk * (Y - 0.5) * xl)).sum())
    elif params.model == 2:
        if profile.elastic_plastic_qromb_defect:
            raise InputError(None, None,
                             "the elastic-plastic asperity model (icmod = 2) is undefined in the "
                             "legacy code and cannot be reproduced with --profile legacy; "
                             "use the corrected profile", field="icmod")
        wc = zone.radius * (np.pi * params.yield_coefficient * params.yield_strength / (2 * E)) ** 2 / sig
        d = hm / sig * np.asarray(h[sl], dtype=float)
        a1, a2 = _elastic_plastic_integrals(d, wc, zone.radius, sig, params.yield_coefficient,
                                            params.yield_strength, E, ght)
        pc = zone.eta * E * sig * a2 / p0
        af = zone.eta * E * sig * xl * xl * a2 * dxdy
        area = np.pi * zone.eta * zone.radius * sig * xl * xl * (a1 * dxdy).sum()
    else:
        raise InputError(None, None, f"unknown asperity contact model icmod = {params.model}",
                         field="icmod")
    res.force = float(af.sum())
    res.pitch_moment = float((af * (X - xg) * xl + fmotion * params.friction * af * csk * hcg).sum())
    res.roll_moment = float((af * (Y - (0.5 * yl + yg)) * xl
                             + fmotion * params.friction * af * ssk * hcg).sum())
    res.area_ratio = float(area / atot)
    res.max_pressure = float(max(0.0, pc.max()))
    full = np.zeros((nx, ny))
    full[sl] = pc
    res.pressure = full
    return res


@lru_cache(maxsize=16)
def _ep_table(wc: float):
    """Elastic-plastic integrals on a fine d grid for one critical interference."""
    from scipy.integrate import quad
    ds = np.linspace(-10.0, 4.0, 1401)
    s2pi = np.sqrt(2 * np.pi)
    phi = lambda s: np.exp(-0.5 * s * s)  # noqa: E731
    fc1 = np.empty_like(ds)
    fcb1 = np.empty_like(ds)
    fc32 = np.empty_like(ds)
    for k, d in enumerate(ds):
        de = d + wc
        de = min(de, d + 40.0)   # the Gaussian tail beyond 40 sigma is nil
        fc1[k] = quad(lambda s: (s - d) * phi(s), d, de)[0] / s2pi
        fcb1[k] = quad(lambda s: (2 * (s - d) - wc) * phi(s), de, max(de, 6.0))[0] / s2pi
        fc32[k] = quad(lambda s: (s - d) ** 1.5 * phi(s), d, de)[0] / s2pi
    return ds, fc1, fcb1, fc32


def _elastic_plastic_integrals(d, wc, R, sigma, K, Y, E, ght):
    """Area and force integrands of the elastic-plastic model (dissertation form)."""
    ds, fc1, fcb1, fc32 = _ep_table(float(wc))
    on = (d <= ght) & (d < 4.0)
    c1 = np.where(on, np.interp(d, ds, fc1), 0.0)
    cb1 = np.where(on, np.interp(d, ds, fcb1), 0.0)
    c32 = np.where(on, np.interp(d, ds, fc32), 0.0)
    a1 = c1 + cb1
    a2 = 4.0 * np.sqrt(R * sigma) * c32 / 3.0 + np.pi * R * K * Y * cb1 / E
    return a1, a2
