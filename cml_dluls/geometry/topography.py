"""Disk topography and slider roughness: the floor under the air-bearing grid.

``docs/numerics.md`` §3 (disk frame), §4.5 (the legacy ``grid.f: get_toth``,
``get_floor``), §12 (time levels) and the switches ``boundary_nodes_without_floor``,
``roughness_not_regridded``, ``track_dfinit_unnormalised``; ``docs/file-formats.md``
§2.6-2.8, §2.11 and §9.2-9.3 (the deck rows and the profile files).  The
routines of ``roughness.f`` behind them (``fl_an``, ``get_slider``, ``fl_ms``,
``wasp``/``aasp``, ``dtopog``) are re-expressed here as vectorised numpy.

Everything is nondimensional as in the legacy: in-plane lengths divided by the
slider length ``xl``, heights by ``h_m``.

* :class:`DiskSurface` -- the disk elevation (positive towards the slider) at
  disk-frame points (X along the track, Y the radius) for a time t: waviness rows
  (types 0-4, each in a radial band), circumferential zone parabolas, single
  asperities (types 0-4), the measured track profile (``wave.def``) and sinusoidal
  flutter.  :meth:`DiskSurface.floor` is ``get_floor``'s ``hloc`` = minus the
  elevation (the term added to the film clearance).
* :class:`SliderSurface` -- slider roughness ``hsad`` (waviness types 0-3,
  asperities 0-3) at slider points (``get_slider``); it is subtracted from the gap.
* :func:`disk_frame` -- the disk-frame point under a slider point for the
  circumferential travel ``dfx``, radius ``dfy = ra/xl`` and skew (``docs/numerics.md`` §3).
* :class:`Topography` -- both surfaces on the grid of the run: the node floor
  ``hfloor`` for (t, dfx, ra, skew), the node roughness ``hsad``, and the sampled
  surfaces of ``dtopog`` (xfw/wave3d, xfa/asper3d).

Decisions:

* the type-by-type formulas, branch conditions and arithmetic order follow
  ``roughness.f`` in both profiles, including the slider's strict ``< 0`` test for
  cylindrical features where the disk uses ``<= 0``, the sinusoidal bump that depends
  on the along-x distance only, and zero wavelengths of waviness types 1-4 (``DMOD``
  by zero gives NaN: the row then adds nothing where that direction is used);
* single asperities are positioned radially relative to the *current* radius
  ``ra`` (``fl_an``: ``yv = Y - ra/xl``) in both profiles (identical unless the
  actuator moves, ``iact = 1``);
* each type-4 profile file keeps its own number of points (the legacy keeps one
  global count per kind, ``docs/file-formats.md`` §9.3; equal counts, the
  documented usage, give the legacy numbers);
* the track-profile offset ``dfinit``: legacy (``profile.track_dfinit_unnormalised``,
  ``docs/numerics.md``, switch ``track_dfinit_unnormalised``) adds the deck value to the nondimensional track coordinate as read;
  corrected divides it by ``xl`` like every other deck length.  ``get_floor``
  overwriting its x argument (the other half of that legacy defect) has no observable effect
  in the legacy (every caller recomputes the argument before each call); the
  functions here never modify their inputs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from ..profiles import CORRECTED, NumericsProfile

__all__ = ["TWOPI", "RadialProfile", "WaveRow", "ZoneRow", "AsperityRow", "TrackProfile",
           "Flutter", "DiskSurface", "SliderSurface", "Topography", "disk_frame",
           "zone_coefficients", "interp_clamped", "periodic_track_interp", "surfaces_from_deck"]

#: ``init.f``: twopi = 8 atan(1)
TWOPI = 8.0 * math.atan(1.0)


# =========================================================================== helpers
def _locate(xx: np.ndarray, x: np.ndarray) -> np.ndarray:
    """0-based ``j`` of ``math_utility.f: locate`` for an increasing table: xx[j] < x <= xx[j+1],
    clamped to 0..n-2 (x <= xx[0] gives 0, x > xx[-1] gives n-2)."""
    n = xx.size
    return np.clip(np.searchsorted(xx, x, side="left") - 1, 0, max(n - 2, 0))


def _two_point(xx: np.ndarray, ff: np.ndarray, x: np.ndarray, j: np.ndarray) -> np.ndarray:
    """The legacy's two-point formula a f_j + b f_{j+1} (``finteg1``, ``get_floor``)."""
    x0, x1 = xx[j], xx[j + 1]
    a = (x - x1) / (x0 - x1)
    b = (x - x0) / (x1 - x0)
    return a * ff[j] + b * ff[j + 1]


def interp_clamped(xx: np.ndarray, ff: np.ndarray, x) -> np.ndarray:
    """``math_utility.f: finteg1``: linear interpolation, constant beyond either end."""
    x = np.asarray(x, float)
    if xx.size == 1:
        return np.full(x.shape, ff[0])
    with np.errstate(invalid="ignore", divide="ignore"):
        y = _two_point(xx, ff, x, _locate(xx, x))
    return np.where(x <= xx[0], ff[0], np.where(x >= xx[-1], ff[-1], y))


def periodic_track_interp(xx: np.ndarray, hh: np.ndarray, x) -> np.ndarray:
    """Track-profile height at ``x`` (``get_floor``): x folded into (0, period) with
    period = last abscissa, then the two-point formula of the bracketing pair (linear
    extrapolation from the first pair below the first abscissa, as ``locate`` gives)."""
    period = xx[-1]
    x = np.fmod(np.asarray(x, float), period)
    x = np.where(x <= 0.0, x + period, x)
    x = np.where(x >= period, x - period, x)
    return _two_point(xx, hh, x, _locate(xx, x))


def zone_coefficients(r1, h1, r2, h2, r3, h3) -> tuple[float, float, float]:
    """(c0, c1, c2) of the parabola c2 r^2 + c1 r + c0 through three points (``initws``)."""
    a1 = h1 / (r1 - r2) / (r1 - r3)
    a2 = h2 / (r2 - r1) / (r2 - r3)
    a3 = h3 / (r3 - r1) / (r3 - r2)
    c2 = a1 + a2 + a3
    c1 = -a1 * (r2 + r3) - a2 * (r1 + r3) - a3 * (r1 + r2)
    c0 = a1 * r2 * r3 + a2 * r1 * r3 + a3 * r1 * r2
    return c0, c1, c2


def disk_frame(x, y, *, dfx: float, dfy: float, ske: float, xg: float, yg: float,
               yl: float) -> tuple[np.ndarray, np.ndarray]:
    """Disk-frame point (X, Y) under slider point(s) (x, y) (``docs/numerics.md`` §3, ``get_toth``).

    X = dfx + (xg − x) cos(ske) − (y − yl/2 − yg) sin(ske),
    Y = dfy + (xg − x) sin(ske) + (y − yl/2 − yg) cos(ske); ``x`` and ``y`` broadcast
    (pass ``x[:, None]``, ``y[None, :]`` for a grid).
    """
    ssk, csk = math.sin(ske), math.cos(ske)
    xt = xg - np.asarray(x, float)
    yt = np.asarray(y, float) - (0.5 * yl + yg)
    return dfx + (xt * csk - yt * ssk), dfy + (xt * ssk + yt * csk)


# =========================================================================== rows
@dataclass(frozen=True)
class RadialProfile:
    """Type-4 cross-section (``wN.dat`` / ``aN.dat``): radius r (/xl) -> height (/h_m)."""

    r: np.ndarray
    h: np.ndarray

    @property
    def extent(self) -> float:
        return float(self.r[-1])

    def at(self, rho: np.ndarray) -> np.ndarray:
        return interp_clamped(self.r, self.h, rho)


@dataclass(frozen=True)
class WaveRow:
    """One waviness row (disk: ``ftype fmag fang fxwlth fywlth fxdm fydm fras frae``;
    slider: ``stype smag sang sxwlth sywlth sxdm sydm``), nondimensional.

    ``kind`` 0 sine, 1 elliptical-, 2 cylindrical-, 3 rectangular-, 4 arbitrary-profile
    asperity wave; ``mag`` amplitude (/h_m); ``ang`` rad; ``xw``, ``yw`` wavelengths and
    ``xd``, ``yd`` feature sizes (/xl); ``band`` the radial band (disk rows only);
    ``profile`` the type-4 cross-section.
    """

    kind: int
    mag: float
    ang: float
    xw: float
    yw: float
    xd: float
    yd: float
    band: Optional[tuple[float, float]] = None
    profile: Optional[RadialProfile] = None


@dataclass(frozen=True)
class ZoneRow:
    """Circumferential zone profile: c2 r^2 + c1 r + c0 for r1 < r < r3 (radii /xl)."""

    r1: float
    r3: float
    c0: float
    c1: float
    c2: float


@dataclass(frozen=True)
class AsperityRow:
    """One single asperity (disk ``fatype famag faang fxloc fyloc faxdm faydm``, slider
    ``satype ...``): ``kind`` 0 sinusoidal bump, 1 elliptical, 2 cylindrical,
    3 rectangular, 4 arbitrary profile; ``mag`` height (/h_m); ``ang`` rad; ``xloc``,
    ``yloc`` centre; ``xd``, ``yd`` half widths (/xl)."""

    kind: int
    mag: float
    ang: float
    xloc: float
    yloc: float
    xd: float
    yd: float
    profile: Optional[RadialProfile] = None


@dataclass(frozen=True)
class TrackProfile:
    """Measured track profile (``wave.def``): x (/xl, increasing, period = last x),
    h (/h_m); ``offset`` added to the track coordinate (``dfinit``, see the module notes)."""

    x: np.ndarray
    h: np.ndarray
    offset: float = 0.0


@dataclass(frozen=True)
class Flutter:
    """Disk flutter mag·sin(omega (t − ts)) for ts < t < tf (mag /h_m, omega rad/s)."""

    ts: float
    tf: float
    omega: float
    mag: float

    def at(self, t: float) -> float:
        if self.ts < t < self.tf:
            return self.mag * math.sin(self.omega * (t - self.ts))
        return 0.0


# =========================================================================== feature kernels
def _rotate(u, v, ang):
    c, s = math.cos(ang), math.sin(ang)
    return u * c + v * s, v * c - u * s


def _fold_periodic_abs(u, w):
    """dmod(|u|, w) folded to the distance from the nearest feature centre."""
    m = np.fmod(np.abs(u), w)
    return np.minimum(np.abs(m), np.abs(w - m))


def _ellipse_level(dx, dy, xd, yd, none_value: float):
    """(dx/xd)^2 + (dy/yd)^2 − 1 with the legacy's one-sided variants; ``none_value``
    when both sizes are zero (disk 1, slider 0: neither adds anything)."""
    if xd != 0.0 and yd != 0.0:
        return dx * dx / xd / xd + dy * dy / yd / yd - 1.0
    if xd != 0.0:
        return dx * dx / xd / xd - 1.0
    if yd != 0.0:
        return dy * dy / yd / yd - 1.0
    return np.full(np.shape(dx), none_value)


def _inside_rect(dx, dy, xd, yd):
    if xd != 0.0 and yd != 0.0:
        return (dx <= xd) & (dy <= yd)
    if xd != 0.0:
        return dx <= xd
    if yd != 0.0:
        return dy <= yd
    return np.zeros(np.shape(dx), bool)


def _wave(row: WaveRow, u, v, *, slider: bool):
    """Contribution of one waviness row at local coordinates (u, v) (``fl_an`` /
    ``get_slider``); NaN-producing inputs (zero wavelength) add nothing."""
    xr, yr = _rotate(u, v, row.ang)
    k = row.kind
    if k == 0:
        if row.xw == 0.0 and row.yw == 0.0:
            return None
        zx = 1.0 if row.xw == 0.0 else np.sin(TWOPI * xr / row.xw)
        zy = 1.0 if row.yw == 0.0 else np.sin(TWOPI * yr / row.yw)
        return row.mag * zx * zy
    if k == 3:
        mx = np.fmod(xr, row.xw)
        my = np.fmod(yr, row.yw)
        mx = np.where(mx < 0.0, mx + row.xw, mx)
        my = np.where(my < 0.0, my + row.yw, my)
        return np.where(_inside_rect(mx, my, row.xd, row.yd), row.mag, 0.0)
    dx = _fold_periodic_abs(xr, row.xw)
    dy = _fold_periodic_abs(yr, row.yw)
    return _profiled_feature(row, dx, dy, slider=slider)


def _profiled_feature(row, dx, dy, *, slider: bool):
    """Kinds 4 (radial profile file), 1 (elliptical cap) and 2 (flat-top cylinder) of a
    waviness row or a single asperity, at the distances (dx, dy) from the feature centre."""
    if row.kind == 4:
        rho = np.sqrt(dx * dx + dy * dy)
        prof = row.profile
        inside = (rho >= 0.0) & (rho <= prof.extent)
        return np.where(inside, prof.at(np.where(inside, rho, 0.0)), 0.0)
    temp = _ellipse_level(dx, dy, row.xd, row.yd, 0.0 if slider else 1.0)
    if row.kind == 1:
        return np.where(temp <= 0.0, -row.mag * temp, 0.0)
    hit = (temp < 0.0) if slider else (temp <= 0.0)       # kind 2
    return np.where(hit, row.mag, 0.0)


def _asperity(row: AsperityRow, u, v, *, slider: bool):
    """Contribution of one single asperity at local coordinates (u, v)."""
    xr, yr = _rotate(u, v, row.ang)
    xc, yc = _rotate(row.xloc, row.yloc, row.ang)
    dx = np.abs(xc - xr)
    dy = np.abs(yc - yr)
    k = row.kind
    if k == 0:
        # the legacy bump depends on the along-x distance only (inside the rectangle)
        if row.xd == 0.0:
            return None
        inside = (dx <= row.xd) & (dy <= row.yd) if row.yd != 0.0 else (dx <= row.xd)
        return np.where(inside, np.sin((1.0 + dx / row.xd) * TWOPI / 4.0), 0.0) * row.mag
    if k == 3:
        return np.where(_inside_rect(dx, dy, row.xd, row.yd), 1.0, 0.0) * row.mag
    return _profiled_feature(row, dx, dy, slider=slider)


def _accumulate(total, part):
    if part is None:
        return total
    with np.errstate(invalid="ignore"):
        return total + np.where(np.isnan(part), 0.0, part)


# =========================================================================== surfaces
@dataclass(frozen=True)
class DiskSurface:
    """The disk surface (``fl_an`` + track profile + flutter), nondimensional."""

    waves: tuple = ()
    zones: tuple = ()
    asperities: tuple = ()
    track: Optional[TrackProfile] = None
    flutter: Optional[Flutter] = None

    @property
    def analytic(self) -> bool:
        """Any waviness / zone / asperity row (``fl_an`` is called; disktop.dat is written)."""
        return bool(self.waves or self.zones or self.asperities)

    @property
    def active(self) -> bool:
        return self.analytic or self.track is not None or self.flutter is not None

    def analytic_elevation(self, X, Y, ra: float) -> np.ndarray:
        """``fl_an``: waviness + zones + asperities at disk points (X, Y) (/h_m).

        ``ra`` is the current radius /xl (the asperities' radial reference)."""
        X = np.asarray(X, float)
        Y = np.asarray(Y, float)
        X, Y = np.broadcast_arrays(X, Y)
        thh = np.zeros(X.shape)
        with np.errstate(invalid="ignore", divide="ignore"):
            for w in self.waves:
                a, b = w.band
                in_band = ((Y > a) & (Y < b)) | ((Y < a) & (Y > b))
                if not in_band.any():
                    continue
                part = _wave(w, X, Y - a, slider=False)
                if part is not None:
                    thh = _accumulate(thh, np.where(in_band, part, 0.0))
            for z in self.zones:
                inside = (Y > z.r1) & (Y < z.r3)
                # the legacy's left-to-right sum thh + c2 y y + c1 y + c0
                thh = np.where(inside, ((thh + z.c2 * Y * Y) + z.c1 * Y) + z.c0, thh)
            for s in self.asperities:
                thh = _accumulate(thh, _asperity(s, X, Y - ra, slider=False))
        return thh

    def floor(self, X, Y, t: float, ra: float) -> np.ndarray:
        """``get_floor``'s hloc (/h_m) = −(disk elevation) at (X, Y) for time ``t``."""
        X = np.asarray(X, float)
        Y = np.asarray(Y, float)
        X, Y = np.broadcast_arrays(X, Y)
        h = np.zeros(X.shape)
        if self.analytic:
            h = h - self.analytic_elevation(X, Y, ra)
        if self.track is not None:
            tr = self.track
            h = h - periodic_track_interp(tr.x, tr.h, tr.offset + X)
        if self.flutter is not None:
            h = h - self.flutter.at(t)
        return h

    def elevation(self, X, Y, t: float, ra: float) -> np.ndarray:
        """Disk elevation (/h_m, positive towards the slider) = −floor."""
        return -self.floor(X, Y, t, ra)


@dataclass(frozen=True)
class SliderSurface:
    """Slider roughness (``get_slider``): waviness rows and asperities (types 0-3)."""

    waves: tuple = ()
    asperities: tuple = ()

    @property
    def active(self) -> bool:
        return bool(self.waves or self.asperities)

    def roughness(self, x, y) -> np.ndarray:
        """hsad (/h_m) at slider points (x, y) (broadcast)."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        x, y = np.broadcast_arrays(x, y)
        hs = np.zeros(x.shape)
        with np.errstate(invalid="ignore", divide="ignore"):
            for w in self.waves:
                hs = _accumulate(hs, _wave(w, x, y, slider=True))
            for a in self.asperities:
                hs = _accumulate(hs, _asperity(a, x, y, slider=True))
        return hs


# =========================================================================== on the grid
@dataclass
class Topography:
    """Disk and slider surfaces on the grid of the time loop.

    ``hsad`` is the slider roughness at the grid nodes: legacy
    (``profile.roughness_not_regridded``) the values computed on the grid
    *before* adaptive re-gridding, indexed by node; corrected the roughness at the
    nodes of the final grid.  :meth:`node_floor` caches its last result (the coupling
    iteration evaluates the same time level up to 12 times).
    """

    disk: DiskSurface
    slider: SliderSurface
    x: np.ndarray
    y: np.ndarray
    xg: float
    yg: float
    yl: float
    hsad: np.ndarray
    tout: tuple = (0.0, 0.0, 0.0)
    _key: tuple = field(default=None, repr=False, compare=False)
    _hfloor: Optional[np.ndarray] = field(default=None, repr=False, compare=False)

    @classmethod
    def on_grid(cls, disk: DiskSurface, slider: SliderSurface, x, y, *, xg: float, yg: float,
                yl: float, initial_x=None, initial_y=None,
                profile: NumericsProfile = CORRECTED, tout: Sequence[float] = (0.0, 0.0, 0.0)
                ) -> "Topography":
        """Both surfaces on the final grid (x, y); ``initial_x``/``initial_y`` the grid before
        adaptive re-gridding (same sizes), used for hsad in the legacy profile."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        hx, hy = x, y
        if profile.roughness_not_regridded and initial_x is not None:
            hx, hy = np.asarray(initial_x, float), np.asarray(initial_y, float)
        hsad = slider.roughness(hx[:, None], hy[None, :])
        return cls(disk, slider, x, y, xg, yg, yl, hsad, tuple(float(v) for v in tout))

    @property
    def disk_analytic(self) -> bool:
        return self.disk.analytic

    def frame(self, x, y, dfx: float, ra: float, ske: float):
        return disk_frame(x, y, dfx=dfx, dfy=ra, ske=ske, xg=self.xg, yg=self.yg, yl=self.yl)

    def node_floor(self, t: float, dfx: float, ra: float, ske: float) -> np.ndarray:
        """hfloor (nx, ny) at the nodes for time ``t``, travel ``dfx``, radius ``ra`` (/xl)
        and internal skew ``ske`` (rad)."""
        key = (t, dfx, ra, ske)
        if self._key != key or self._hfloor is None:
            if self.disk.active:
                X, Y = self.frame(self.x[:, None], self.y[None, :], dfx, ra, ske)
                hf = self.disk.floor(X, Y, t, ra)
            else:
                hf = np.zeros((self.x.size, self.y.size))
            self._hfloor, self._key = hf, key
        return self._hfloor

    def film_term(self, hfloor: np.ndarray) -> np.ndarray:
        """hfloor − hsad, the term ``get_toth`` adds to the film heights."""
        return hfloor - self.hsad

    def point_floor(self, xp, yp, t: float, dfx: float, ra: float, ske: float) -> np.ndarray:
        """hloc (/h_m) under slider points (xp, yp) (the POI of hfloor.dat)."""
        if not self.disk.active:
            return np.zeros(np.shape(xp))
        X, Y = self.frame(np.asarray(xp, float), np.asarray(yp, float), dfx, ra, ske)
        return self.disk.floor(X, Y, t, ra)

    # ------------------------------------------------------------ dtopog samples
    def wave_samples(self, ra: float, t: float = 0.0):
        """``dtopog`` waviness sample (xfw.dat abscissae /xl, wave3d rows of the floor hloc):
        a 300 x 300 square of side 2 λmax from half a wavelength past the first band start."""
        waves = self.disk.waves
        lam = max(waves[0].xw, waves[0].yw)
        for w in waves:
            lam = max(lam, w.xw, w.yw)
        xf = 2.0 * np.arange(300) * lam / 300.0
        xv = 0.5 * lam + xf
        yv = waves[0].band[0] + 0.5 * lam + xf
        h = self.disk.floor(xv[None, :], yv[:, None], t, ra)     # rows j, values i
        return xf, h

    def asperity_samples(self, ra: float, t: float = 0.0):
        """``dtopog`` asperity sample (xfa.dat abscissae /xl, asper3d rows of hloc) around
        the first asperity, side 1.5 s with s the largest half width (2 r_max for type 4)."""
        asp = self.disk.asperities

        def size(a):
            return max(a.xd, a.yd) if a.kind != 4 else 2.0 * a.profile.extent
        s = size(asp[0])
        for a in asp:
            s = max(s, size(a))
        xf = 1.5 * np.arange(300) * s / 300.0
        xv = asp[0].xloc - 0.75 * s + xf
        yv = ra + asp[0].yloc - 0.75 * s + xf
        h = self.disk.floor(xv[None, :], yv[:, None], t, ra)
        return xf, h


# =========================================================================== from the deck
def surfaces_from_deck(deck, *, wave_files=None, asperity_files=None, track_file=None,
                       profile: NumericsProfile = CORRECTED, hm: float = 1.0e-8
                       ) -> tuple[DiskSurface, SliderSurface]:
    """Nondimensional surfaces from the deck rows (file units, ``docs/file-formats.md`` §2.6-2.8,
    §2.11; conversions of ``init.f: initws``) and the files already read by the io layer.

    ``wave_files`` / ``asperity_files``: file index N -> :class:`RadialProfileFile`-like
    object (``r``, ``h`` in m) for the type-4 rows; ``track_file``: the ``wave.def``
    table (``x``, ``h`` in m) when ``inwave != 0``.  Lengths /xl, heights /hm, angles
    deg -> rad, asperity widths halved, flutter frequency x 2 pi.  Raises the deck's
    InputError for a zone row whose radii are not distinct (the parabola divides by
    their differences; the legacy gets NaN).
    """
    xl = float(deck.problem.xl)

    def deg(v):                       # initws: angle * twopi / 360
        return float(v) * TWOPI / 360.0
    wave_files = wave_files or {}
    asperity_files = asperity_files or {}

    def radial(files, n):
        f = files[n]
        return RadialProfile(np.asarray(f.r, float) / xl, np.asarray(f.h, float) / hm)

    topo = deck.topography
    waves = []
    for w in topo.waves:
        kind = int(w.ftype)
        prof = radial(wave_files, w.file_index) if kind == 4 else None
        waves.append(WaveRow(kind, float(w.fmag) / hm, deg(w.fang), float(w.fxwlth) / xl,
                             float(w.fywlth) / xl, float(w.fxdm) / xl, float(w.fydm) / xl,
                             (float(w.fras) / xl, float(w.frae) / xl), prof))
    zones = []
    for k, z in enumerate(topo.zones):
        r1, r2, r3 = float(z.frp1) / xl, float(z.frp2) / xl, float(z.frp3) / xl
        if r1 == r2 or r1 == r3 or r2 == r3:
            raise deck.error(f"topography.zones[{k}].frp2",
                             f"zone row {k + 1}: the three radii frp1, frp2, frp3 must differ "
                             f"({z.frp1!r}, {z.frp2!r}, {z.frp3!r})", "frp2")
        c0, c1, c2 = zone_coefficients(r1, float(z.fht1) / hm, r2, float(z.fht2) / hm,
                                       r3, float(z.fht3) / hm)
        zones.append(ZoneRow(r1, r3, c0, c1, c2))
    asps = []
    for a in topo.asperities:
        kind = int(a.fatype)
        prof = radial(asperity_files, a.file_index) if kind == 4 else None
        asps.append(AsperityRow(kind, float(a.famag) / hm, deg(a.faang),
                                float(a.fxloc) / xl, float(a.fyloc) / xl,
                                float(a.faxdm) / xl / 2.0, float(a.faydm) / xl / 2.0, prof))
    track = None
    if deck.track.inwave != 0 and track_file is not None:
        dfinit = float(deck.track.dfinit)
        offset = dfinit if profile.track_dfinit_unnormalised else dfinit / xl
        track = TrackProfile(np.asarray(track_file.x, float) / xl,
                             np.asarray(track_file.h, float) / hm, offset)
    flutter = None
    fl = deck.flutter
    if fl.kft != 0:
        flutter = Flutter(float(fl.ft_ts), float(fl.ft_tf), float(fl.ft_omg) * TWOPI,
                          float(fl.ft_mag) / hm)
    disk = DiskSurface(tuple(waves), tuple(zones), tuple(asps), track, flutter)

    r = deck.roughness
    swaves = tuple(WaveRow(int(w.stype), float(w.smag) / hm, deg(w.sang),
                           float(w.sxwlth) / xl, float(w.sywlth) / xl, float(w.sxdm) / xl,
                           float(w.sydm) / xl) for w in r.waves)
    sasps = tuple(AsperityRow(int(a.satype), float(a.samag) / hm, deg(a.saang),
                              float(a.sxloc) / xl, float(a.syloc) / xl,
                              float(a.saxdm) / xl / 2.0, float(a.saydm) / xl / 2.0)
                  for a in r.asperities)
    return disk, SliderSurface(swaves, sasps)
