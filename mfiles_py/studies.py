"""Figures of a design study folder (written by ``cml-dluls sweep``).

* :func:`safe_shock` -- the dissertation's Fig. 6.24 for a threshold study: the safe
  and the unsafe value of the bisected parameter (the shock amplitude) against the
  first outer parameter (the pulse width), with every tried run as a point coloured
  by its outcome (safe, unsafe, failed);
* :func:`sweep_plot` -- any grid study: a metric (or parameter) against a parameter,
  one line per value of ``hue`` (and of any other parameter that varies).

Both read ``results.csv`` (and ``thresholds.csv``) through :mod:`cml_dluls.io.study_results`,
return the :class:`matplotlib.figure.Figure` and write a PNG with ``save=``.
"""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from cml_dluls.errors import InputError
from cml_dluls.io.study_results import read_table_rows
from cml_dluls.studies.metrics import METRIC_UNITS
from cml_dluls.studies.parameters import parameter_unit

__all__ = ["safe_shock", "sweep_plot", "STUDY_FIGURES"]

FIGSIZE = (9.0, 6.0)
TEXT = ("id", "status", "message", "worker")
SCALE = {"s": (1.0e3, "ms"), "m": (1.0e9, "nm")}
COLOURS = {"safe": "tab:green", "unsafe": "tab:red", "failed": "tab:gray"}


def _figure(show: bool) -> Figure:
    if show:
        import matplotlib.pyplot as plt  # only for on-screen display
        return plt.figure(figsize=FIGSIZE)
    fig = Figure(figsize=FIGSIZE)
    FigureCanvasAgg(fig)
    return fig


def _axis(name: str, unit: str | None = None):
    """(factor, label) of a column: seconds in ms, metres in nm."""
    unit = parameter_unit(name) if unit is None else unit
    factor, shown = SCALE.get(unit, (1.0, unit))
    return factor, f"{name} ({shown})" if shown and shown != "1" else name


def _read(study: Path, name: str, required: bool = True) -> list[dict]:
    p = Path(study) / name
    if not p.is_file():
        if required:
            raise InputError(p, None, f"no {name} in the study folder {study}")
        return []
    rows = read_table_rows(p, text_columns=TEXT)
    if required and not rows:
        raise InputError(p, None, f"{name} has no rows")
    return rows


def _finish(fig: Figure, save, dpi: int) -> Figure:
    if save is not None:
        fig.savefig(save, dpi=dpi)
    return fig


def safe_shock(study, *, save=None, dpi: int = 100, show: bool = False) -> Figure:
    """Safe and unsafe threshold against the first outer parameter (Fig. 6.24)."""
    study = Path(study)
    thresholds = _read(study, "thresholds.csv")
    results = _read(study, "results.csv")
    outer = [c for c in thresholds[0] if c not in ("safe", "unsafe", "runs")]
    if not outer:
        raise InputError(study / "thresholds.csv", None, "a threshold study without outer "
                         "parameters has no curve to draw")
    cols = list(results[0])
    bisected = cols[1 + len(outer)]
    xname = outer[0]
    fx, xlabel = _axis(xname)
    fy, ylabel = _axis(bisected)
    fig = _figure(show)
    ax = fig.add_subplot(1, 1, 1)
    by_combo = {tuple(r[c] for c in outer): r for r in thresholds}
    points = {"safe": ([], []), "unsafe": ([], []), "failed": ([], [])}
    for r in results:
        t = by_combo.get(tuple(r[c] for c in outer))
        v = r[bisected]
        if t is None or v is None:
            continue
        if r["status"] != "ok":
            kind = "failed"
        elif t["unsafe"] is not None and v >= t["unsafe"]:
            kind = "unsafe"
        elif t["safe"] is not None and v <= t["safe"]:
            kind = "safe"
        else:
            kind = "failed"
        points[kind][0].append(r[xname] * fx)
        points[kind][1].append(v * fy)
    line = sorted(thresholds, key=lambda r: r[xname])
    for key, style in (("safe", "-o"), ("unsafe", "--s")):
        xs = [r[xname] * fx for r in line if r[key] is not None]
        ys = [r[key] * fy for r in line if r[key] is not None]
        ax.plot(xs, ys, style, color=COLOURS[key], label=f"{key} {bisected}", lw=1.5, ms=5)
    for kind, (xs, ys) in points.items():
        if xs:
            ax.scatter(xs, ys, s=18, color=COLOURS[kind], alpha=0.6, marker="x" if kind == "failed" else "o",
                       label=f"run: {kind}", zorder=3)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"Safe {bisected} against {xname} ({study.name})", loc="left")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=9)
    return _finish(fig, save, dpi)


def sweep_plot(study, x: str, y: str, hue: str | None = None, *, save=None, dpi: int = 100,
               show: bool = False) -> Figure:
    """``y`` (a metric or parameter) against the parameter ``x`` of a study's runs (status ok)."""
    study = Path(study)
    results = _read(study, "results.csv")
    cols = list(results[0])
    for name, what in ((x, "--x"), (y, "--y"), (hue, "--hue")):
        if name is not None and name not in cols:
            raise InputError(study / "results.csv", 1, f"{what} {name!r} is not a column "
                             f"(columns: {', '.join(cols)})", field=what)
    params = cols[1:cols.index("min_clearance")]
    others = [p for p in params if p not in (x, hue) and len({r[p] for r in results}) > 1]
    groups: dict = {}
    for r in results:
        if r["status"] != "ok" or r[x] is None or r[y] is None:
            continue
        key = tuple((p, r[p]) for p in ([hue] if hue else []) + others)
        groups.setdefault(key, []).append((r[x], float(r[y])))
    fx, xlabel = _axis(x)
    fy, ylabel = _axis(y, METRIC_UNITS.get(y))
    fig = _figure(show)
    ax = fig.add_subplot(1, 1, 1)
    for key, pts in sorted(groups.items(), key=lambda kv: [v for _, v in kv[0]]):
        pts.sort()
        label = ", ".join(f"{p} = {v:g}" for p, v in key) or y
        ax.plot([a * fx for a, _ in pts], [b * fy for _, b in pts], "-o", ms=4, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{y} against {x} ({study.name})", loc="left")
    ax.grid(True, alpha=0.3)
    if groups and (hue or others):
        ax.legend(fontsize=9)
    if not groups:
        ax.text(0.5, 0.5, "no successful runs", transform=ax.transAxes, ha="center")
    return _finish(fig, save, dpi)


#: the study figures by ``cml-dluls plot --what`` name
STUDY_FIGURES = {"safe-shock": safe_shock, "sweep": sweep_plot}
