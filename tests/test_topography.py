"""Disk topography and slider roughness in the time loop (legacy-numerics.md 4.5, 12, 16
items 10, 11, 23; legacy-inputs.md 1.6-1.8, 1.11, 6; legacy-outputs.md hfloor.dat, disktop).

Expected values are computed here from the spec formulas (disk frame of section 3, the
feature shapes of legacy-inputs.md 1.7-1.8) or taken from the oracle's legacy build
(../shared/oracle/flying/expected-legacy, which has no topography), never from the code
under test.  The short runs start from the oracle's flying inputs copied to tmp_path.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.airbearing.fv.clearance import Attitude, FaceRecess, film_clearance
from cml_dluls.errors import InputError
from cml_dluls.geometry.topography import (DiskSurface, SliderSurface, Topography,
                                           surfaces_from_deck)
from cml_dluls.io.deck import parse_dynluls_def
from cml_dluls.io.topography_files import read_radial_profile, read_wave_def
from cml_dluls.profiles import CORRECTED, LEGACY

FLYING = ORACLE / "flying"
HM = 1.0e-8
XL = 8.5e-4                      # flying deck: slider length
YL = 8.235294e-01
XG = 0.5
RA = 2.7e-2
RPM = 1.0e4
DT = 1.0e-7
SKE = -5.5 * math.pi / 180.0     # internal skew = -IDEMA skew (section 3)
TRAVEL = RA * DT * (RPM * 2.0 * math.pi / 60.0) / XL   # dfx per step (section 12.2)

NO_TOPO = """nf_wave nf_zone nf_asper
0  0  0
waves: ftype fmag fang fxwlth fywlth fxdm fydm fras frae
zones: frp1 fht1 frp2 fht2 frp3 fht3
asperities: fatype famag faang fxloc fyloc faxdm faydm
"""
NO_ROUGH = """ns_wave ns_asper
0  0
waves: stype smag sang sxwlth sywlth sxdm sydm
asperities: satype samag saang sxloc syloc saxdm saydm
"""
NO_TRACK = "inwave nfx dfinit\n0  1  0.000000E+00\n"
NO_FLUTTER = ("kft ft_ts(s) ft_tf(s) ft_freq(Hz) ft_mag(m)\n"
              "0  0.000000E+00  0.000000E+00  0.000000E+00  0.000000E+00\n")


def _topo_block(waves=(), zones=(), asperities=(), tout=None) -> str:
    s = f"nf_wave nf_zone nf_asper\n{len(waves)}  {len(zones)}  {len(asperities)}\n"
    s += "waves: ftype fmag fang fxwlth fywlth fxdm fydm fras frae\n"
    s += "".join(w + "\n" for w in waves)
    s += "zones: frp1 fht1 frp2 fht2 frp3 fht3\n" + "".join(z + "\n" for z in zones)
    s += "asperities: fatype famag faang fxloc fyloc faxdm faydm\n"
    s += "".join(a + "\n" for a in asperities)
    if waves or asperities:
        s += (tout or "1.0 2.0 3.0") + "\n"
    return s


def _deck_text(topo=NO_TOPO, rough=NO_ROUGH, track=NO_TRACK, flutter=NO_FLUTTER) -> str:
    s = (FLYING / "dynluls.def").read_text()
    for old, new in ((NO_TOPO, topo), (NO_ROUGH, rough), (NO_TRACK, track), (NO_FLUTTER, flutter)):
        assert old in s
        s = s.replace(old, new)
    return s


def _case(tmp_path: Path, name: str, files: dict | None = None, **blocks) -> Path:
    d = tmp_path / name
    d.mkdir()
    for f in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy2(FLYING / f, d / f)
    (d / "dynluls.def").write_text(_deck_text(**blocks))
    for n, text in (files or {}).items():
        (d / n).write_text(text)
    return d


def _frame(x, y, dfx, ske=SKE, yg=0.0):
    """Disk-frame point under slider point (x, y) (legacy-numerics.md section 3)."""
    xt = XG - x
    yt = y - (0.5 * YL + yg)
    return (dfx + xt * math.cos(ske) - yt * math.sin(ske),
            RA / XL + xt * math.sin(ske) + yt * math.cos(ske))


class _NullSink:
    def group_a(self, *a):
        pass

    def group_b(self, *a):
        pass

    def actuator(self, *a):
        pass

    def disk_atd(self, *a):
        pass


# ====================================================================== surfaces alone
def test_sine_waviness_gives_the_analytic_floor_at_the_nodes():
    """ftype 0 row, rotated 30 deg, in a radial band: hfloor = -mag sin(2 pi u/lx) sin(2 pi v/ly)
    with (u, v) the rotated disk coordinates relative to the band start, for t = 7 dt."""
    fras, frae = 0.0265, 0.0271
    row = f"0  2.0e-9  30.0  1.0e-4  2.5e-4  0.0  0.0  {fras!r}  {frae!r}"
    deck = parse_dynluls_def(_deck_text(topo=_topo_block(waves=[row])))
    disk, slider = surfaces_from_deck(deck, profile=LEGACY)
    x = np.linspace(0.0, 1.0, 9)
    y = np.linspace(0.0, YL, 7)
    topo = Topography.on_grid(disk, slider, x, y, xg=XG, yg=0.0, yl=YL, profile=LEGACY)
    n = 7
    dfx = n * TRAVEL
    hf = topo.node_floor(n * DT, dfx, RA / XL, SKE)
    a = math.radians(30.0)
    expect = np.zeros((x.size, y.size))
    for i, xi in enumerate(x):
        for j, yj in enumerate(y):
            X, Y = _frame(xi, yj, dfx)
            if not fras / XL < Y < frae / XL:
                continue
            v0 = Y - fras / XL
            u = X * math.cos(a) + v0 * math.sin(a)
            v = v0 * math.cos(a) - X * math.sin(a)
            expect[i, j] = -(2.0e-9 / HM) * math.sin(2 * math.pi * u / (1e-4 / XL)) \
                * math.sin(2 * math.pi * v / (2.5e-4 / XL))
    assert np.count_nonzero(expect) > 20 and np.any(expect == 0.0)   # the band cuts the slider
    np.testing.assert_allclose(hf, expect, rtol=1e-10, atol=1e-12)
    # a later time moves the pattern with the disk (dfx), nothing else
    hf2 = topo.node_floor((n + 3) * DT, (n + 3) * TRAVEL, RA / XL, SKE)
    assert not np.allclose(hf2, hf)


def test_zones_add_the_parabola_only_inside_frp1_frp3():
    r = np.array([0.0262, 0.0270, 0.0278])
    hts = np.array([1.0e-9, -0.5e-9, 2.0e-9])
    row = "  ".join(f"{float(a)!r}  {float(b)!r}" for a, b in zip(r, hts))
    deck = parse_dynluls_def(_deck_text(topo=_topo_block(zones=[row])))
    disk, _ = surfaces_from_deck(deck, profile=LEGACY)
    assert deck.topography.tout == [0.0, 0.0, 0.0]   # no tout line for zones alone
    Y = np.array([0.0255, r[0], 0.0263, 0.0270, 0.0275, r[2] - 1e-7, r[2], 0.0290]) / XL
    got = disk.analytic_elevation(np.zeros_like(Y), Y, RA / XL)
    coef = np.polyfit(r / XL, hts / HM, 2)
    expect = np.where((Y > r[0] / XL) & (Y < r[2] / XL), np.polyval(coef, Y), 0.0)
    np.testing.assert_allclose(got, expect, rtol=1e-9, atol=1e-9)
    assert got[0] == 0.0 and got[1] == 0.0 and got[6] == 0.0 and got[7] == 0.0
    assert got[3] == pytest.approx(-0.05, rel=1e-9)      # the middle point of the parabola


def test_type4_asperity_profile_and_radial_band(tmp_path):
    (tmp_path / "a2.dat").write_text("3\n0.0 2.0e-9\n5.0e-6 1.0e-9\n1.0e-5 0.0\n")
    prof = read_radial_profile(tmp_path / "a2.dat")
    row = "4  2  0.0  1.0e-4  2.0e-5  0.0  0.0"
    deck = parse_dynluls_def(_deck_text(topo=_topo_block(asperities=[row])))
    disk, _ = surfaces_from_deck(deck, asperity_files={2: prof}, profile=CORRECTED)
    cx, cy = 1.0e-4 / XL, RA / XL + 2.0e-5 / XL
    rho = np.array([0.0, 2.5e-6, 5.0e-6, 7.5e-6, 1.0e-5, 1.2e-5]) / XL
    got = disk.analytic_elevation(cx + rho * 0.6, cy + rho * 0.8, RA / XL)
    np.testing.assert_allclose(got, [0.2, 0.15, 0.1, 0.05, 0.0, 0.0], atol=1e-12)


def test_track_profile_is_periodic_and_dfinit_switch_23(tmp_path):
    (tmp_path / "wave.def").write_text("1.0e-4 0.0\n2.0e-4 1.0e-9\n4.0e-4 -1.0e-9\n")
    tf = read_wave_def(tmp_path / "wave.def", 3)
    track = "inwave nfx dfinit\n1  3  5.0e-5\n"
    deck = parse_dynluls_def(_deck_text(track=track))
    px = np.array([1.0e-4, 2.0e-4, 4.0e-4]) / XL
    ph = np.array([0.0, 1.0e-9, -1.0e-9]) / HM
    X = np.array([0.05, 0.21, 0.33, 0.45, 0.9, 1.7]) / 1.0      # /xl, several periods
    for prof, offset in ((LEGACY, 5.0e-5), (CORRECTED, 5.0e-5 / XL)):
        disk, _ = surfaces_from_deck(deck, track_file=tf, profile=prof)
        got = disk.elevation(X, np.full_like(X, RA / XL), 0.0, RA / XL)
        xs = np.mod(X + offset, px[-1])
        # inside the table: linear interpolation; below the first point: the first pair's line
        expect = np.where(xs < px[0], ph[0] + (xs - px[0]) * (ph[1] - ph[0]) / (px[1] - px[0]),
                          np.interp(xs, px, ph))
        np.testing.assert_allclose(got, expect, rtol=1e-9, atol=1e-12)
    d_leg, _ = surfaces_from_deck(deck, track_file=tf, profile=LEGACY)
    d_cor, _ = surfaces_from_deck(deck, track_file=tf, profile=CORRECTED)
    assert not np.allclose(d_leg.elevation(X, X, 0.0, 0.0), d_cor.elevation(X, X, 0.0, 0.0))


def test_boundary_nodes_differ_exactly_between_profiles_switch_10():
    rng = np.random.default_rng(3)
    nx, ny = 9, 8
    x = np.linspace(0.0, 1.0, nx)
    y = np.linspace(0.0, YL, ny)
    hxy = rng.uniform(0.0, 0.5, (nx, ny))
    faces = FaceRecess(*(rng.uniform(0.0, 0.5, (nx, ny)) for _ in range(6)))
    floor = rng.uniform(-0.3, 0.3, (nx, ny))
    att = Attitude(1.0, 0.5, 0.02)
    leg = film_clearance(hxy, faces, x, y, att, YL, floor, LEGACY)
    cor = film_clearance(hxy, faces, x, y, att, YL, floor, CORRECTED)
    none = film_clearance(hxy, faces, x, y, att, YL, None, CORRECTED)
    interior = np.zeros((nx, ny), bool)
    interior[1:-1, 1:-1] = True
    np.testing.assert_array_equal(leg.h[interior], cor.h[interior])
    np.testing.assert_array_equal(leg.h[~interior], none.h[~interior])     # legacy: no floor
    np.testing.assert_allclose(cor.h[~interior] - none.h[~interior], floor[~interior], atol=1e-14)
    np.testing.assert_allclose(cor.h[interior] - none.h[interior], floor[interior], atol=1e-14)
    for name in ("hxl", "hxr", "hyd", "hyu"):
        np.testing.assert_array_equal(getattr(leg, name), getattr(cor, name))
    # faces get the mean of the two nodes across them (south face: (i,j), (i,j-1))
    np.testing.assert_allclose(cor.hxl[3, 4] - none.hxl[3, 4], 0.5 * (floor[3, 4] + floor[3, 3]),
                               atol=1e-14)
    np.testing.assert_allclose(cor.hyd[3, 4] - none.hyd[3, 4], 0.5 * (floor[3, 4] + floor[2, 4]),
                               atol=1e-14)


# ====================================================================== files
def test_bad_profile_files_name_file_and_line(tmp_path):
    (tmp_path / "w1.dat").write_text("3\n0.0 1.0e-9\n1.0e-6 abc\n2.0e-6 0.0\n")
    with pytest.raises(InputError) as e:
        read_radial_profile(tmp_path / "w1.dat")
    assert e.value.file == "w1.dat" and e.value.line == 3 and e.value.field == "h"
    (tmp_path / "w2.dat").write_text("2\n0.0 1.0e-9\n")
    with pytest.raises(InputError) as e:
        read_radial_profile(tmp_path / "w2.dat")
    assert e.value.file == "w2.dat" and e.value.line == 3
    (tmp_path / "wave.def").write_text("1.0e-4 0.0\n0.5e-4 1.0e-9\n4.0e-4 0.0\n")
    with pytest.raises(InputError) as e:
        read_wave_def(tmp_path / "wave.def", 3)
    assert e.value.file == "wave.def" and e.value.line == 2 and e.value.field == "x"
    with pytest.raises(InputError) as e:
        read_wave_def(tmp_path / "wave.def", 1)
    assert e.value.field == "nfx"


def test_bad_wave_def_in_a_run_is_exit_2_naming_the_line(tmp_path, capsys):
    from cml_dluls.cli import main
    d = _case(tmp_path, "badtrack", files={"wave.def": "1.0e-4 0.0\n2.0e-4 x\n"},
              track="inwave nfx dfinit\n1  2  0.0\n")
    assert main(["run", str(d), "--tf", "1e-7", "--quiet"]) == 2
    assert "wave.def:2" in capsys.readouterr().err


# ====================================================================== in the time loop
def test_single_asperity_passes_the_trailing_edge_when_the_rotation_predicts(tmp_path):
    """A 1 nm flat-top (cylindrical) asperity on the track through the minimum-clearance node
    of the trailing-edge pad.  Without topography the legacy run equals the oracle's
    expected-legacy run; with it, fhhist.dat's minimum clearance of every coarse step is
    min over nodes of (reference-plane spacing + recess - asperity at the node's disk point
    for the step's OLD travel dfx_n), i.e. it dips by exactly 1 nm while the asperity covers
    the node of smallest spacing, and not at all before it arrives; hfloor.dat shows the
    asperity under the POI at the NEW travel; disktop1/2.dat at tout1/2."""
    from cml_dluls.io.tables import read_table
    from cml_dluls.simulation import run
    xm, ym = 0.98788, 3.4739e-4 / XL           # oracle's minimum-clearance node
    n0 = 10                                    # arrival step
    Xa, Ya = _frame(xm, ym, n0 * TRAVEL)
    R = 5.0e-6 / XL                            # half width (faxdm = 1e-5 m is halved)
    row = f"2  1.0e-9  0.0  {Xa * XL!r}  {(Ya - RA / XL) * XL!r}  1.0e-5  1.0e-5"
    d = _case(tmp_path, "asperity",
              topo=_topo_block(asperities=[row], tout="1.05e-6 1.25e-6 5.0e-6"))
    run(d, profile="legacy", tf=1.4e-6, out=d)
    fh = read_table(d / "fhhist.dat")
    ref = read_table(FLYING / "expected-legacy" / "fhhist.dat")
    x = read_table(d / "x.dat").ravel()
    y = read_table(d / "y.dat").ravel()
    hxy = -read_table(d / "topog.dat") / HM
    t_slider = read_table(d / "slider.dat")[:, 0]
    np.testing.assert_allclose(fh[0, 1:5], ref[0, 1:5], rtol=1e-6)   # same start
    nx, ny = x.size, y.size
    interior = np.zeros((nx, ny), bool)
    interior[1:-1, 1:-1] = True                # legacy: boundary nodes get no floor
    checked, dips = 0, {}
    for k in range(1, fh.shape[0]):
        t0, t1 = fh[k - 1, 0], fh[k, 0]
        if np.any((t_slider > t0 + 1e-12) & (t_slider < t1 - 1e-12)):
            continue                       # fine-stepped interval: running minimum, skip
        hmin, pitch, roll = fh[k, 1] / HM, fh[k, 2], fh[k, 3]
        hx0, hy = -pitch * XL / HM, -roll * XL / HM
        spacing = (hxy + (hmin - hx0 * (1.0 - x[:, None])) + hy * (y[None, :] - 0.5 * YL)) * HM
        X, Y = _frame(x[:, None], y[None, :], (k - 1) * TRAVEL)   # old level: dfx_n, n = k - 1
        dist = np.hypot(X - Xa, Y - Ya)
        if np.any(interior & (np.abs(dist - R) < 1e-4)):
            continue                       # a node on the asperity's rim: skip the row
        expect = np.where(interior & (dist < R), spacing - 1.0e-9, spacing)
        assert fh[k, 5] == pytest.approx(expect.min(), abs=1e-14), t1
        i, j = np.unravel_index(np.argmin(expect), expect.shape)
        assert fh[k, 6] == pytest.approx(x[i] * XL) and fh[k, 7] == pytest.approx(y[j] * XL)
        dips[k] = spacing.min() - fh[k, 5]
        checked += 1
    assert checked >= 8
    # no dip before the asperity reaches the trailing-edge nodes, ~1 nm around step n0,
    # none after it has left
    assert dips[1] < 1e-14 and dips[2] < 1e-14
    near = [dips[k] for k in range(n0, n0 + 3) if k in dips]
    assert len(near) >= 2 and min(near) > 0.9e-9
    assert any(dips[k] < 1e-14 for k in dips if k >= n0 + 3)
    # hfloor.dat: POI k covered at the NEW travel dfx of the row
    hfl = read_table(d / "hfloor.dat")
    poi = [(0.00083, 0.00035), (0.00082, 0.00035), (0.00081, 0.00035)]
    seen = 0
    for k in range(hfl.shape[0]):
        n = round(hfl[k, 0] / DT)
        for c, (px, py) in enumerate(poi, start=1):
            X, Y = _frame(px / XL, py / XL, n * TRAVEL)
            dist = math.hypot(X - Xa, Y - Ya)
            if abs(dist - R) < 1e-4:
                continue
            assert hfl[k, c] == (1.0e-9 if dist < R else 0.0), (hfl[k, 0], c, dist)
            seen += dist < R
    assert seen >= 2
    # disktop1.dat at t_old = 1.1e-6 (first t >= tout1), disktop2.dat at 1.3e-6; no disktop3
    for name, n in (("disktop1.dat", 11), ("disktop2.dat", 13)):
        top = read_table(d / name)
        assert top.shape == (nx, ny)
        X, Y = _frame(x[:, None], y[None, :], n * TRAVEL)
        dist = np.hypot(X - Xa, Y - Ya)
        clear = np.abs(dist - R) > 1e-4
        np.testing.assert_array_equal(top[clear], np.where(dist < R, 1.0e-9, 0.0)[clear])
    assert not (d / "disktop3.dat").exists()
    assert read_table(d / "disktop.dat").shape == (nx, ny)
    assert (d / "xfa.dat").exists() and read_table(d / "asper3d.dat").shape == (300, 300)


@pytest.mark.parametrize("profile", [LEGACY, CORRECTED], ids=["legacy", "corrected"])
def test_flutter_shifts_every_floor_value_at_the_old_time_level(tmp_path, profile):
    """kft = 1: the floor handed to the film clearance during the step t_n -> t_n+1 is
    -A sin(2 pi f (t_n - ts)) at every node (old level); the node heights move by it at the
    interior nodes, and at the boundary nodes only in the corrected profile (switch 10);
    hfloor.dat shows the elevation at the row's (new) time."""
    from cml_dluls.case import read_case
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.setup import build_model
    amp, f, ts = 1.0e-10, 2.0e5, 0.5e-7
    d = _case(tmp_path, "flutter", flutter=(
        "kft ft_ts(s) ft_tf(s) ft_freq(Hz) ft_mag(m)\n"
        f"1  {ts!r}  1.0e-3  {f!r}  {amp!r}\n"))
    model = build_model(read_case(d), profile)
    floors = []
    inner = model.bearing.clearance
    interior = np.zeros(model.hxy.shape, bool)
    interior[1:-1, 1:-1] = True

    def spy(att, floor=None):
        floors.append(None if floor is None else np.array(floor))
        clr = inner(att, floor)
        shift = clr.h - inner(att, None).h
        np.testing.assert_allclose(shift[interior], floor[interior], rtol=0, atol=1e-13)
        if profile.boundary_nodes_without_floor:
            assert np.all(shift[~interior] == 0.0)
        else:
            np.testing.assert_allclose(shift[~interior], floor[~interior], rtol=0, atol=1e-13)
        return clr
    model.bearing.clearance = spy
    run_model(model, d / "out", max_steps=3)

    def level(t):
        return -(amp / HM) * math.sin(f * 2.0 * math.pi * (t - ts)) if ts < t else 0.0
    vals = []
    for fl in floors:
        assert fl is not None and np.all(fl == fl.flat[0])       # every node the same shift
        vals.append(float(fl.flat[0]))
    allowed = [level(n * DT) for n in range(3)]                   # t_0, t_1, t_2: old levels
    for v in vals:
        assert min(abs(v - a) for a in allowed) < 1e-15, v
    assert any(abs(v - allowed[1]) < 1e-15 for v in vals)
    assert any(abs(v - allowed[2]) < 1e-15 for v in vals)
    assert all(abs(v - level(3 * DT)) > 1e-6 for v in vals)       # never the new level
    from cml_dluls.io.tables import read_table
    hfl = read_table(d / "out" / "hfloor.dat")
    for row in hfl:
        np.testing.assert_allclose(row[1:], -HM * level(row[0]), rtol=1e-8, atol=1e-22)


def test_slider_roughness_after_adaptive_regridding_switch_11(tmp_path):
    """hsad of a rectangular slider asperity: corrected = the shape at the final (adapted)
    grid's nodes, legacy = the shape at the grid before adaptation, indexed by node."""
    from cml_dluls.case import read_case
    from cml_dluls.geometry.grid import (GridControls, controls_from_geometry, sectioned_grid,
                                         snap_grid)
    from cml_dluls.geometry.rails import prepare_geometry
    from cml_dluls.simulation.setup import build_model
    cx, cy, wx, wy = 0.9 * XL, 0.30e-3, 0.1 * XL, 0.2e-3       # centre and full widths (m)
    rough = ("ns_wave ns_asper\n0  1\nwaves: stype smag sang sxwlth sywlth sxdm sydm\n"
             "asperities: satype samag saang sxloc syloc saxdm saydm\n"
             f"3  2.0e-10  0.0  {cx!r}  {cy!r}  {wx!r}  {wy!r}\n")
    d = _case(tmp_path, "rough", rough=rough)
    case = read_case(d)

    def shape(xs, ys):
        inside = (np.abs(cx / XL - xs[:, None]) <= 0.5 * wx / XL) & \
                 (np.abs(cy / XL - ys[None, :]) <= 0.5 * wy / XL)
        return np.where(inside, 2.0e-10 / HM, 0.0)
    cor = build_model(case, CORRECTED, solver="newton")
    leg = build_model(case, LEGACY)
    np.testing.assert_array_equal(cor.topography.hsad, shape(cor.grid.x, cor.grid.y))
    geom = prepare_geometry(case.rail, xl=XL, yl=YL, profile=LEGACY)
    c = GridControls.from_deck(case.deck, xt=geom.xt)
    g0 = snap_grid(sectioned_grid(c), controls_from_geometry(geom, yl=c.yl), c.yl)
    assert not np.array_equal(g0.x, leg.grid.x)                  # the grid was adapted
    np.testing.assert_array_equal(leg.topography.hsad, shape(g0.x, g0.y))
    assert np.any(leg.topography.hsad != cor.topography.hsad)
    assert cor.topography.hsad.max() == pytest.approx(0.02)


def test_deck_with_topography_runs_instead_of_exit_2(tmp_path):
    """Waviness (types 0 and 4 with w1.dat), a zone, an asperity, slider roughness, the track
    profile and flutter together: `cml-dluls run` exits 0 and writes the topography files."""
    from cml_dluls.cli import main
    from cml_dluls.io.tables import read_table
    topo = _topo_block(
        waves=["0  5.0e-10  0.0  2.0e-4  0.0  0.0  0.0  0.020  0.030",
               "4  1  45.0  3.0e-4  3.0e-4  0.0  0.0  0.020  0.030"],
        zones=["0.026  0.0  0.027  2.0e-10  0.028  0.0"],
        asperities=["1  5.0e-10  0.0  -2.0e-4  0.0  2.0e-5  2.0e-5"],
        tout="1.0e-7 2.0e-7 3.0e-7")
    rough = ("ns_wave ns_asper\n1  0\nwaves: stype smag sang sxwlth sywlth sxdm sydm\n"
             "0  1.0e-10  0.0  1.0e-4  0.0  0.0  0.0\n"
             "asperities: satype samag saang sxloc syloc saxdm saydm\n")
    d = _case(tmp_path, "all", topo=topo, rough=rough,
              track="inwave nfx dfinit\n1  3  0.0\n",
              flutter=NO_FLUTTER.replace("0  0.000000E+00  0.000000E+00  0.000000E+00  0.000000E+00",
                                         "1  0.0  1.0  1.0e5  1.0e-10"),
              files={"w1.dat": "2\n0.0 3.0e-10\n2.0e-5 0.0\n",
                     "wave.def": "1.0e-4 0.0\n5.0e-4 2.0e-10\n1.0e-3 0.0\n"})
    assert main(["run", str(d), "--tf", "3e-7", "--quiet", "--profile", "corrected"]) == 0
    nx, ny = read_table(d / "x.dat").size, read_table(d / "y.dat").size
    for name in ("disktop.dat", "disktop1.dat", "disktop2.dat"):
        assert read_table(d / name).shape == (nx, ny)
    assert read_table(d / "wave3d.dat").shape == (300, 300)
    assert read_table(d / "xfw.dat").size == 300
    hfl = read_table(d / "hfloor.dat")
    assert hfl.shape[0] == 4 and np.all(np.isfinite(hfl)) and np.any(hfl[:, 1:] != 0.0)


def test_validate_reads_the_surface_files(tmp_path, capsys):
    """`cml-dluls validate` reads wave.def like the run: a bad row is exit 2 naming the
    file and line; a good one is summarised."""
    from cml_dluls.cli import main
    d = _case(tmp_path, "badtrack", files={"wave.def": "1.0e-4 0.0\n2.0e-4 x\n"},
              track="inwave nfx dfinit\n1  2  0.0\n")
    assert main(["validate", str(d)]) == 2
    assert "wave.def:2" in capsys.readouterr().err
    d = _case(tmp_path, "goodtrack", files={"wave.def": "1.0e-4 0.0\n2.0e-4 1.0e-10\n"},
              track="inwave nfx dfinit\n1  2  0.0\n")
    assert main(["validate", str(d)]) == 0
    out = capsys.readouterr().out
    assert "track profile on" in out and out.rstrip().endswith("valid")
