"""Tests of the legacy post-processing figures (mfiles_py, issue 8).

Expected values come from the output files themselves (column numbers and units of
shared/spec/legacy-outputs.md section 1 and 5, dynamics-def-v51.md), read independently
with numpy here, and from the case READMEs (shock pulse and ramp contact times).
"""
from __future__ import annotations

import functools
import shutil
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

import mfiles_py
from cml_dluls.errors import InputError
from cml_dluls.io.tables import read_table

from conftest import LEGACY_CASES, ORACLE

DPI = 72   # 13 x 9 in -> 936 x 648 pixels: above the 800 x 600 of the acceptance, fast to render

ORACLE_DIRS = sorted(p for p in ORACLE.glob("*/expected-legacy") if p.is_dir())
LEGACY_DIRS = sorted(p for p in LEGACY_CASES.glob("*/expected-legacy") if p.is_dir())

#: Files each figure needs (6.4 names; alternatives of the v5.1 set in tuples).
NEEDS = {
    "displaceLUL": ["fhhist.dat", "lultab.dat", ("slider.dat", "attitude.dat")],
    "displaceSHOCK": ["fhhist.dat", "lultab.dat", ("slider.dat", "attitude.dat"),
                      ("disk_atd.dat", "shock.dat")],
    "force": ["wload.dat", "contact.dat", "impact.dat"],
    "cestat": ["cestatii.dat"],
    "lulbehav": ["lultab.dat"],
    "actmot": ["actuator.dat", "lultab.dat"],
}

#: The file whose rows n1, n2 count (the others are cut to its time window).
PRIMARY = {"displaceLUL": "fhhist.dat", "displaceSHOCK": "fhhist.dat", "force": "wload.dat",
           "cestat": "cestatii.dat", "lulbehav": "lultab.dat", "actmot": "actuator.dat"}

SENTINEL = 1e22  # fhhist col 6 prints 1e22 when no node height is finite (spec 1.1)


def _clearance(c):
    return np.where(c == SENTINEL, np.nan, c)


#: (panel, curve label, file, column (1-based), factor, transform) from spec section 5.
CHECKS = {
    "displaceLUL": [
        ("a", "L/UL tab", "lultab.dat", 3, 1e3, None),          # mm -> um
        ("a", "slider centre", "slider.dat", 5, 1e3, None),     # mm -> um
        ("b", "nominal FH", "fhhist.dat", 2, 1e9, None),        # m -> nm
        ("c", "minimum clearance", "fhhist.dat", 6, 1e9, _clearance),
        ("d", "pitch", "fhhist.dat", 3, 1e6, None),             # rad -> urad
        ("e", "roll", "fhhist.dat", 4, 1e6, None),
    ],
    "displaceSHOCK": [
        ("a", "acceleration", "disk_atd.dat", 2, 1 / 9.81, None),  # m/s^2 -> G
        ("b", "L/UL tab (load-beam tip)", "lultab.dat", 3, 1e3, None),
        ("b", "slider centre", "slider.dat", 5, 1e3, None),
        ("b", "disk under the slider", "disk_atd.dat", 3, 1e6, None),  # m -> um
        ("c", "nominal FH", "fhhist.dat", 2, 1e9, None),
        ("d", "minimum clearance", "fhhist.dat", 6, 1e9, _clearance),
        ("e", "pitch", "fhhist.dat", 3, 1e6, None),
        ("f", "roll", "fhhist.dat", 4, 1e6, None),
    ],
    "force": [
        ("a", "positive", "wload.dat", 5, 1e3, None),           # N -> mN
        ("a", "negative", "wload.dat", 8, 1e3, None),
        ("a", "net", "wload.dat", 2, 1e3, None),
        ("b", "x_f / L (from the leading edge)", "wload.dat", 3, 1.0, None),
        ("b", "y_f / L (from the centre line)", "wload.dat", 4, 1.0, None),
        ("c", "asperity contact force", "contact.dat", 2, 1e3, None),
        ("d", "impact force", "impact.dat", 2, 1e3, None),
    ],
    "cestat": [
        ("a", "dimple", "cestatii.dat", 3, 1e3, None),          # mm -> um
        ("b", "dimple", "cestatii.dat", 4, 1.0, None),          # mN
        ("c", "limiter 1", "cestatii.dat", 6, 1e3, None),
        ("d", "limiter 1", "cestatii.dat", 7, 1.0, None),
    ],
    "lulbehav": [
        ("a", "ramp under the tab", "lultab.dat", 6, 1e3, None),
        ("a", "tab", "lultab.dat", 3, 1e3, None),
        ("c", "ramp contact force", "lultab.dat", 4, 1.0, None),
        ("d", "actuator angle", "lultab.dat", 5, 1e3, None),    # rad -> mrad
        ("e", "ramp profile (lultab col 7)", "lultab.dat", 7, 1e-3, None),  # mm/s -> m/s
        ("f", "ramp profile (lultab col 8)", "lultab.dat", 8, 1e-3, None),
    ],
    "actmot": [
        ("a", "actuator angle", "lultab.dat", 5, 1e3, None),
        ("b", "radius", "actuator.dat", 2, 1e3, None),          # m -> mm
        ("c", "vact · xact", "actuator.dat", 3, 1.0, None),
        ("d", "aact · xact", "actuator.dat", 4, 1.0, None),
        ("e", "skew", "actuator.dat", 5, -1.0, None),           # internal -> IDEMA sign
        ("e", "effective skew", "actuator.dat", 6, -1.0, None),
        ("f", "disk speed", "actuator.dat", 7, 1.0, None),
    ],
}


# ----------------------------------------------------------------------------- helpers

def axes_of(fig, letter):
    found = [ax for ax in fig.axes if ax.get_label() == letter]
    assert len(found) == 1, f"panel {letter} not found once"
    return found[0]


def line_of(fig, letter, label):
    lines = [ln for ln in axes_of(fig, letter).get_lines() if ln.get_label() == label]
    assert len(lines) == 1, f"curve {label!r} not found once in panel {letter}"
    return lines[0]


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG file"
    return struct.unpack(">II", head[16:24])


def has_files(d: Path, needs) -> bool:
    def ok(name):
        p = d / name
        return p.is_file() and p.stat().st_size > 0
    return all(any(ok(n) for n in (x if isinstance(x, tuple) else (x,))) for x in needs)


def render(func, *args, **kw):
    """Call a figure function with every warning turned into an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return func(*args, **kw)


@functools.lru_cache(maxsize=64)
def _read(path: Path) -> np.ndarray:
    """read_table, once per file for the whole test module (the files are read-only data)."""
    a = read_table(path)
    a.setflags(write=False)
    return a


def check_curves(fig, name, d: Path, rows=slice(None)):
    """Every listed curve equals its file column (times in ms).

    ``rows`` selects rows of the primary file; the other files are expected over the same
    time window (join on time; tolerance far below the 1e-8 s sub-step).
    """
    tp = _read(d / PRIMARY[name])[rows, 0]
    for letter, label, fname, col, factor, transform in CHECKS[name]:
        data = _read(d / fname)
        if data.shape[1] < col:
            continue        # e.g. no limiter element, or the 6-column v5.1 lultab
        data = data[(data[:, 0] >= tp[0] - 1e-12) & (data[:, 0] <= tp[-1] + 1e-12)]
        y = data[:, col - 1]
        if transform is not None:
            y = transform(y)
        line = line_of(fig, letter, label)
        np.testing.assert_allclose(line.get_xdata(), data[:, 0] * 1e3, rtol=1e-12,
                                   err_msg=f"{name} {letter} {label}: times")
        np.testing.assert_allclose(line.get_ydata(), y * factor, rtol=1e-12, equal_nan=True,
                                   err_msg=f"{name} {letter} {label}: {fname} col {col}")


def render_case(d: Path, tmp_path: Path, png: bool = True):
    """Every figure that has its files: PNG >= 800 x 600 without warnings, curves = columns.

    The others must raise InputError.  ``png=False`` builds the figures and checks their
    data without drawing them (drawing is what costs time).
    """
    run = mfiles_py.RunOutputs(d)          # read each file once for the six figures
    for name, func in mfiles_py.FIGURES.items():
        if not has_files(d, NEEDS[name]):
            with pytest.raises(InputError):
                func(0, 0, path=run)
            continue
        out = tmp_path / f"{d.parent.name}-{name}.png" if png else None
        fig = render(func, 0, 0, path=run, save=out, dpi=DPI)
        if png:
            w, h = png_size(out)
            assert w >= 800 and h >= 600, f"{name}: PNG is {w} x {h}"
        check_curves(fig, name, d)


# ----------------------------------------------------------------------------- acceptance 1

#: Drawn to PNG in the fast set: a disk-modelled shock, a ramp load with landing, a legacy
#: run-away to 1e50 and NaN, and a wall-time-truncated legacy run with the 1e22 sentinel.
#: Every oracle case is drawn in the slow set and its figure data checked in the fast set.
FAST_PNG = ("shock-disk", "load-landing", "unload", "steady-98")


@pytest.mark.parametrize("d", ORACLE_DIRS, ids=lambda p: p.parent.name)
def test_every_oracle_case(d, tmp_path):
    render_case(d, tmp_path, png=d.parent.name in FAST_PNG)


def test_public_legacy_build_shock_data(tmp_path):
    """Outputs of the unpatched public Fortran (10000 rows per file): figure data."""
    render_case(LEGACY_CASES / "shock" / "expected-legacy", tmp_path, png=False)


@pytest.mark.slow
@pytest.mark.parametrize("d", ORACLE_DIRS + LEGACY_DIRS,
                         ids=lambda p: f"{p.parent.parent.name}-{p.parent.name}")
def test_every_case_to_png(d, tmp_path):
    render_case(d, tmp_path, png=True)


def test_clearance_sentinel_and_nan_rows_are_not_plotted():
    """steady-98 legacy rows run away to NaN/1e22; the clearance curve shows NaN there."""
    d = ORACLE / "steady-98" / "expected-legacy"
    fh = read_table(d / "fhhist.dat")
    sentinel = fh[:, 5] == SENTINEL
    assert sentinel.any(), "the case no longer has the 1e22 sentinel"
    fig = render(mfiles_py.displaceLUL, 0, 0, path=d)
    y = line_of(fig, "c", "minimum clearance").get_ydata()
    assert np.isnan(y[sentinel]).all()
    assert np.isfinite(y[:100]).all()     # the early, physical rows are drawn


# ----------------------------------------------------------------------------- event windows

def spans_ms(ax):
    """The shaded event windows of a panel (the hatched start-up transient left out)."""
    return [(p.get_x(), p.get_x() + p.get_width()) for p in ax.patches if not p.get_hatch()]


def legend_texts(fig):
    return [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]


def test_shock_pulse_is_shaded():
    """shock-halfsine README: half-sine shock of 150 G lasting 30 us, starting at 5 us."""
    fig = render(mfiles_py.displaceSHOCK, 0, 0, path=ORACLE / "shock-halfsine" / "expected-legacy")
    for letter in "abcdef":
        spans = spans_ms(axes_of(fig, letter))
        assert len(spans) == 1
        (a, b), = spans
        assert abs(a - 0.005) <= 1.01e-4 and abs(b - 0.035) <= 1.01e-4   # one 0.1 us step
    assert max(line_of(fig, "a", "acceleration").get_ydata()) == pytest.approx(150, rel=1e-3)
    # the shading legend is inside the first panel, not floating outside the axes
    assert not fig.legends and "shock pulse" in axes_of(fig, "a").get_legend().get_texts()[0].get_text()


def test_ramp_contact_is_shaded():
    """unload-liftoff README (corrected build): ramp contact from 13.4 us to the end (142 us)."""
    d = ORACLE / "unload-liftoff" / "expected-corrected"
    fig = render(mfiles_py.lulbehav, 0, 0, path=d)
    spans = spans_ms(axes_of(fig, "c"))
    assert spans, "no ramp-contact window shaded"
    assert spans[0][0] == pytest.approx(0.0134, abs=2e-4)
    assert spans[-1][1] == pytest.approx(0.142, abs=2e-4)
    assert not spans_ms(axes_of(fig, "b")), "the angle panel is not a time axis"


# ----------------------------------------------------------------------------- acceptance 2

def test_row_range_selects_primary_rows_and_joins_on_time():
    d = ORACLE / "shock-disk" / "expected-legacy"
    fh = read_table(d / "fhhist.dat")
    lul = read_table(d / "lultab.dat")
    assert len(lul) != len(fh), "case must have different row schedules"
    fig = render(mfiles_py.displaceLUL, 20, 150, path=d)
    # fhhist rows 20..150 (1-based, inclusive, as MATLAB's data(20:150,:))
    np.testing.assert_array_equal(line_of(fig, "b", "nominal FH").get_ydata(), fh[19:150, 1] * 1e9)
    # lultab (group B: sub-step rows, no t = 0 row) cut to the same time window, not rows 20..150
    t0, t1 = fh[19, 0], fh[149, 0]
    sel = (lul[:, 0] >= t0 - 1e-12) & (lul[:, 0] <= t1 + 1e-12)
    assert sel.sum() != 131
    np.testing.assert_array_equal(line_of(fig, "a", "L/UL tab").get_ydata(), lul[sel, 2] * 1e3)
    x = line_of(fig, "a", "L/UL tab").get_xdata()
    assert x[0] >= t0 * 1e3 - 1e-9 and x[-1] <= t1 * 1e3 + 1e-9


def test_row_range_zero_means_whole_history_and_open_ends():
    d = ORACLE / "shock-disk" / "expected-legacy"
    ce = read_table(d / "cestatii.dat")
    n = len(ce)
    for (n1, n2), rows in {(0, 0): slice(0, n), (0, 10): slice(0, 10),
                           (700, 0): slice(699, n), (5, 5): slice(4, 5)}.items():
        fig = render(mfiles_py.cestat, n1, n2, path=d)
        check_curves(fig, "cestat", d, rows=rows)
        assert len(line_of(fig, "a", "dimple").get_ydata()) == len(ce[rows])


@pytest.mark.parametrize("n1,n2,field", [(10, 5, "n1"), (1, 10 ** 6, "n2"), (-1, 3, "n1"),
                                          (1.5, 3, "n1")])
def test_bad_row_range_names_the_primary_file(n1, n2, field):
    with pytest.raises(InputError) as exc:
        mfiles_py.force(n1, n2, path=ORACLE / "load" / "expected-legacy")
    assert exc.value.file == "wload.dat" and exc.value.field == field


# ----------------------------------------------------------------------------- acceptance 3

def _copy_outputs(src: Path, dst: Path) -> Path:
    dst.mkdir()
    for f in src.iterdir():
        if f.suffix == ".dat" and not f.name.startswith(("press", "topog")):
            shutil.copy2(f, dst / f.name)
    return dst


@pytest.mark.parametrize("name,victim", [("displaceLUL", "fhhist.dat"), ("force", "impact.dat"),
                                         ("cestat", "cestatii.dat"), ("lulbehav", "lultab.dat"),
                                         ("actmot", "actuator.dat"),
                                         ("displaceSHOCK", "slider.dat")])
@pytest.mark.parametrize("how", ["missing", "empty"])
def test_missing_or_empty_file_is_an_input_error_naming_it(tmp_path, name, victim, how):
    d = _copy_outputs(ORACLE / "shock-disk" / "expected-legacy", tmp_path / "run")
    if how == "missing":
        (d / victim).unlink()
    else:
        (d / victim).write_text("")
    with pytest.raises(InputError) as exc:
        mfiles_py.FIGURES[name](0, 0, path=d)
    assert exc.value.file == victim
    assert ("empty" if how == "empty" else "not found") in str(exc.value)


def test_missing_disk_file_names_both_dialects():
    with pytest.raises(InputError) as exc:
        mfiles_py.displaceSHOCK(0, 0, path=ORACLE / "load" / "expected-legacy")
    assert exc.value.file == "disk_atd.dat" and "shock.dat" in str(exc.value)


def test_unwritable_png_is_an_input_error(tmp_path):
    with pytest.raises(InputError) as exc:
        mfiles_py.cestat(0, 0, path=ORACLE / "load" / "expected-legacy",
                         save=tmp_path / "no" / "such" / "dir.png")
    assert exc.value.file == "dir.png"


# ----------------------------------------------------------------------------- v5.1 file set

def _fmt(a):
    return "\n".join("   ".join(f"{v: .9E}" for v in row) for row in a) + "\n"


def make_v51_run(src: Path, dst: Path) -> Path:
    """The v5.1 output set of dynamics-def-v51.md built from a 6.4 run's files.

    attitude.dat (19 columns: t, 6 displacements mm/rad, velocities, accelerations),
    shock.dat (t, acceleration G, disk z mm, roll, pitch), 6-column lultab.dat; slider.dat
    and disk_atd.dat removed so the v5.1 files must be used.
    """
    d = _copy_outputs(src, dst)
    sl = read_table(d / "slider.dat")
    att = np.zeros((len(sl), 19))
    att[:, 0] = sl[:, 0]
    att[:, 1:7] = sl[:, 2:8]
    att[:, 7:13] = 1.0
    att[:, 13:19] = 2.0
    (d / "attitude.dat").write_text(_fmt(att))
    da = read_table(d / "disk_atd.dat")
    sh = np.column_stack([da[:, 0], da[:, 1] / 9.81, da[:, 2] * 1e3, da[:, 4], da[:, 3]])
    (d / "shock.dat").write_text(_fmt(sh))
    lul = read_table(d / "lultab.dat")
    (d / "lultab.dat").write_text(_fmt(lul[:, :6]))
    (d / "slider.dat").unlink()
    (d / "disk_atd.dat").unlink()
    return d


def test_v51_file_set(tmp_path):
    src = ORACLE / "shock-halfsine" / "expected-legacy"
    d = make_v51_run(src, tmp_path / "v51")
    run = mfiles_py.RunOutputs(d)
    fig = render(mfiles_py.displaceSHOCK, 0, 0, path=run, save=tmp_path / "s.png", dpi=DPI)
    sh = read_table(d / "shock.dat")
    att = read_table(d / "attitude.dat")
    np.testing.assert_allclose(line_of(fig, "a", "acceleration").get_ydata(), sh[:, 1])     # G
    np.testing.assert_allclose(line_of(fig, "b", "disk under the slider").get_ydata(),
                               sh[:, 2] * 1e3)                                              # mm -> um
    np.testing.assert_allclose(line_of(fig, "b", "slider centre").get_ydata(), att[:, 3] * 1e3)
    # the same physical curves as from the 6.4 files
    fig64 = render(mfiles_py.displaceSHOCK, 0, 0, path=src)
    for label in ("acceleration", "disk under the slider", "slider centre"):
        letter = "a" if label == "acceleration" else "b"
        np.testing.assert_allclose(line_of(fig, letter, label).get_ydata(),
                                   line_of(fig64, letter, label).get_ydata(), rtol=1e-8, atol=1e-12)
    assert len(axes_of(fig, "b").patches) == 1          # shock pulse found from shock.dat
    fig = render(mfiles_py.lulbehav, 0, 0, path=run)
    check_curves(fig, "lulbehav", d)                     # 6-column lultab: no cols 7-8 curves
    assert [ln.get_label() for ln in axes_of(fig, "e").get_lines()] == [
        "tab (d/dt of the displacement)"]
    render(mfiles_py.displaceLUL, 0, 0, path=run)
    render(mfiles_py.actmot, 0, 0, path=run)


# ----------------------------------------------------------------------------- details

def test_tab_velocity_and_acceleration_are_derivatives(tmp_path):
    """lulbehav e), f): d/dt and d2/dt2 of lultab col 3 on non-uniform (sub-step) times."""
    d = tmp_path / "run"
    d.mkdir()
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.choice([1e-7, 1e-8], size=200))
    z = 3.0 + 2e4 * t - 5e8 * t ** 2                       # mm: v = 2e4 - 1e9 t mm/s, a = -1e9
    lul = np.column_stack([t, np.zeros_like(t), z, np.zeros_like(t), -t, z, 0 * t, 0 * t])
    (d / "lultab.dat").write_text(_fmt(lul))
    fig = render(mfiles_py.lulbehav, 0, 0, path=d)
    v = line_of(fig, "e", "tab (d/dt of the displacement)")
    np.testing.assert_allclose(v.get_ydata()[1:-1], (2e4 - 1e9 * t[1:-1]) * 1e-3, rtol=1e-6)
    a = line_of(fig, "f", "tab (d²/dt² of the displacement)")
    np.testing.assert_allclose(a.get_ydata()[2:-2], -1e9 * 1e-3, rtol=1e-6)


def test_comments_and_labels():
    d = ORACLE / "load" / "expected-legacy"
    fig = render(mfiles_py.displaceLUL, 0, 0, "TFC3 load", "", "8 rad/s", path=d)
    title = fig._suptitle.get_text()
    assert "TFC3 load" in title and "8 rad/s" in title and "displaceLUL" in title
    for ax in fig.axes:
        assert ax.get_xlabel() and ax.get_ylabel() and ax.get_title(loc="left")
    assert "(nm)" in axes_of(fig, "b").get_ylabel() and "(µrad)" in axes_of(fig, "d").get_ylabel()
    assert axes_of(fig, "a").get_xlabel() == "t (ms)"
    assert axes_of(fig, "a").get_legend() is not None


def test_figures_are_headless_agg():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = render(mfiles_py.force, 0, 0, path=ORACLE / "load" / "expected-legacy")
    assert isinstance(fig.canvas, FigureCanvasAgg)
    w, h = fig.get_size_inches() * fig.dpi
    assert w >= 800 and h >= 600


def test_show_uses_a_pyplot_figure(monkeypatch):
    """show=True: the figure is made by pyplot (so a window can show it) and shown."""
    import matplotlib.pyplot as plt

    shown = []
    monkeypatch.setattr(plt, "show", lambda *a, **k: shown.append(True))
    fig = render(mfiles_py.cestat, 0, 0, path=ORACLE / "load" / "expected-legacy", show=True)
    try:
        assert shown == [True]
        assert fig.number in plt.get_fignums()
    finally:
        plt.close(fig)


def test_title_names_the_first_non_finite_row():
    d = ORACLE / "unload" / "expected-legacy"
    fh = read_table(d / "fhhist.dat")
    first = int(np.flatnonzero(~np.isfinite(fh).all(axis=1))[0]) + 1
    fig = render(mfiles_py.displaceLUL, 0, 0, "my comment", path=d)
    title = fig._suptitle.get_text()
    assert f"with NaN/Inf values, the first at row {first} " in title and "my comment" in title
    fig = render(mfiles_py.displaceLUL, 1, first - 1, path=d)    # the physical part only
    assert "NaN" not in fig._suptitle.get_text()
    fig = render(mfiles_py.force, 0, 0, path=ORACLE / "shock-disk" / "expected-corrected")
    assert "NaN" not in fig._suptitle.get_text()


#: Units of the source columns (legacy-outputs.md section 1), which the CHECKS factors convert.
SOURCE_UNITS = {
    ("fhhist.dat", 2): "m", ("fhhist.dat", 3): "rad", ("fhhist.dat", 4): "rad",
    ("fhhist.dat", 6): "m", ("lultab.dat", 3): "mm", ("lultab.dat", 4): "mN",
    ("lultab.dat", 5): "rad", ("lultab.dat", 6): "mm", ("lultab.dat", 7): "mm/s",
    ("lultab.dat", 8): "mm/s^2", ("slider.dat", 5): "mm", ("disk_atd.dat", 2): "m/s^2",
    ("disk_atd.dat", 3): "m", ("wload.dat", 2): "N", ("wload.dat", 5): "N",
    ("wload.dat", 8): "N", ("contact.dat", 2): "N", ("impact.dat", 2): "N",
    ("actuator.dat", 2): "m", ("actuator.dat", 3): "m/s", ("actuator.dat", 4): "m/s^2",
    ("actuator.dat", 5): "deg", ("actuator.dat", 6): "deg", ("actuator.dat", 7): "rpm",
}


def test_figure_columns_agree_with_the_output_writer():
    """The columns the figures read have the units the port's writer gives them."""
    from cml_dluls.io.outputs import file_spec

    for checks in CHECKS.values():
        for _, _, fname, col, _, _ in checks:
            if fname == "cestatii.dat":
                spec = file_spec(fname, n_contact_elements=3)
                assert spec.columns[col - 1].unit == ("mm" if col % 3 == 0 else "mN")
                continue
            if fname == "wload.dat" and col in (3, 4):
                continue            # dimensionless (/L)
            assert spec_unit(file_spec(fname), col) == SOURCE_UNITS[(fname, col)], (fname, col)
    v51 = file_spec("shock.dat", "5.1")
    assert (v51.columns[1].unit, v51.columns[2].unit) == ("G", "mm")
    att = file_spec("attitude.dat", "5.1")
    assert att.columns[3].unit == "mm" and att.columns[3].name == "uz"


def spec_unit(spec, col):
    return spec.columns[col - 1].unit


# ----------------------------------------------------------------------------- readability

def test_title_names_the_folder_not_its_absolute_path():
    d = ORACLE / "shock-disk" / "expected-corrected"
    fig = render(mfiles_py.cestat, 0, 0, path=d, dpi=DPI)
    title = fig._suptitle.get_text()
    assert title.splitlines()[0] == "cestat: expected-corrected"
    assert str(d.parent) not in title


def test_displaceshock_slider_curve_is_drawn_on_top_of_the_disk():
    fig = render(mfiles_py.displaceSHOCK, 0, 0, path=ORACLE / "shock-disk" / "expected-corrected")
    slider = line_of(fig, "b", "slider centre")
    disk = line_of(fig, "b", "disk under the slider")
    assert slider.get_zorder() > disk.get_zorder()
    assert slider.get_color() != disk.get_color() and disk.get_linewidth() > 2 * slider.get_linewidth()


def _axes_with(*curves):
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    for x, y in curves:
        ax.plot(x, y, label="curve")
    return ax


def test_startup_transient_is_found_marked_and_scaled_out():
    from mfiles_py._plotting import mark_transient, startup_transient_end

    t = np.linspace(0.0, 1.0, 1001)                       # ms
    y = 60 + 5 * np.sin(20 * t) + np.where(t < 0.05, 80 * np.sin(200 * t), 0.0)
    ax = _axes_with((t, y))
    end = startup_transient_end([ax])
    assert end is not None and 0.03 < end <= 0.05
    mark_transient([ax], end)
    lo, hi = ax.get_ylim()
    assert lo > 50 and hi < 70                            # the scale of the run after it
    assert any(p.get_hatch() for p in ax.patches)
    assert "transient off scale" in ax.get_title(loc="right")
    # a curve without a start-up swing has none
    assert startup_transient_end([_axes_with((t, 60 + 5 * np.sin(20 * t)))]) is None


def test_wide_fly_height_range_gets_a_log_axis():
    from mfiles_py._plotting import log_scale_if_wide

    t = np.linspace(0.0, 0.6, 601)
    ax = _axes_with((t, 58 + 3500 * np.exp(-t / 0.05)))    # 3.6 um down to 58 nm
    log_scale_if_wide(ax)
    assert ax.get_yscale() == "log"
    ax = _axes_with((t, 58 + 5 * np.sin(t)))
    log_scale_if_wide(ax)
    assert ax.get_yscale() == "linear"


def test_large_values_put_their_power_of_ten_in_the_label():
    from mfiles_py._plotting import power_into_label

    ax = _axes_with((np.arange(5.0), np.array([0, 1e6, -1e6, 2e5, 0])))
    ax.set_ylabel("acceleration (m/s²)")
    power_into_label(ax)
    assert ax.get_ylabel() == "acceleration (m/s², ×1e6)"
    assert ax.yaxis.get_offset_text().get_text() == ""


def test_non_finite_rows_are_warned_about(caplog):
    d = ORACLE / "unload" / "expected-legacy"
    fh = read_table(d / "fhhist.dat")
    bad = np.flatnonzero(~np.isfinite(fh).all(axis=1))
    with caplog.at_level("WARNING", logger="cml_dluls.mfiles"):
        render(mfiles_py.displaceLUL, 0, 0, path=d)
    msgs = [r.getMessage() for r in caplog.records if r.getMessage().startswith("fhhist.dat:")]
    assert len(msgs) == 1
    assert f"{bad.size} row(s) with NaN/Inf values, the first at row {bad[0] + 1}" in msgs[0]
    assert f"t = {fh[bad[0], 0] * 1e3:.6g} ms" in msgs[0] and "gaps" in msgs[0]
