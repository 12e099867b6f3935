"""``x.dat`` / ``y.dat`` (saved grid) and CML Air's ``geom.dat`` (sampled recess).

Formats: ``docs/file-formats.md`` §6 (x.dat/y.dat as input) and §7.2 (x.dat/y.dat
written as ``1500(E16.9,3X)``), ``docs/numerics.md`` §5.1 and the switch
``oldgrid_midpoint_quirk``; CML Air writes x.dat/y.dat/geom.dat as ``10000e23.15``
(``output.f90: outputGrid``).

* x.dat holds the nx node coordinates x/L (0..1), y.dat the ny coordinates y/L
  (0..W/L), read list-directed (values may be spread over lines).
* Size rules (``docs/numerics.md`` §5.1): the dynamic code reads exactly the deck's
  nx and ny values, **without checking** that they have the 16n+1/16n+2 form; the
  16n+1 midpoint insertion is done by :func:`cml_dluls.geometry.grid.old_grid`, not
  here.  This reader rejects files with fewer values than asked for (the legacy
  would fail or read garbage), non-finite values, coordinates that do not increase and an
  x grid that does not run from 0 to 1; extra values are ignored with a
  warning (as the legacy READ ignores them) unless ``allow_extra=False``.
* :func:`read_saved_grid` is the run directory's reading (``read_case``): it keeps
  the count and line of extra values in a :class:`SavedGrid`, so that the grid
  builder applies the profile's rule (:meth:`SavedGrid.check_extra`) without
  opening the files again.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, log, shown
from .fortran_format import fortran_format
from .listdirected import ListDirectedFile, _tokenize_record, parse_fortran_float

#: |x[0]| and |x[-1] - 1| above this are an error (x.dat holds x/L from 0 to 1).
EDGE_TOLERANCE = 1e-6

__all__ = ["read_grid_file", "read_grid_files", "write_grid_files", "SavedGrid",
           "GridFileExtra", "read_saved_grid", "write_geometry_file", "read_geometry_file"]


@dataclass(frozen=True)
class GridFileExtra:
    """Values of a grid file beyond the ``n`` asked for (ignored by the legacy READ)."""
    path: Path
    name: str          # file name as errors give it
    what: str          # "x" or "y"
    n: int             # values asked for
    count: int         # values beyond them
    line: int          # line of the first one

    def error(self) -> InputError:
        return InputError(self.path, self.line,
                          f"expected n{self.what} = {self.n} grid coordinates, the file holds "
                          f"{self.n + self.count} (n{self.what} does not match the file)",
                          f"n{self.what}")

    def warn(self) -> None:
        log.warning("%s: holds %d values, only the first n%s = %d are used", self.name,
                    self.n + self.count, self.what, self.n)


def _read_values(path: str | Path, n: int, what: str) -> tuple[np.ndarray, GridFileExtra | None]:
    """The first ``n`` values of a grid file and the extra values' count and line."""
    f = ListDirectedFile(path)
    if n < 1:
        raise InputError(path, None, f"number of {what} grid points must be >= 1, got {n}", f"n{what}")
    vals: list[float] = []
    lines: list[int] = []
    extra = 0
    extra_line = None
    while not f.at_end():
        line = f.line_no
        tokens, _ = _tokenize_record(f.skip("grid values"))
        for t in tokens:
            if len(vals) >= n:
                extra += 1
                extra_line = extra_line or line
                continue
            try:
                v = parse_fortran_float(t)
            except ValueError:
                raise f.error(f"{what}[{len(vals) + 1}] must be a number, found {shown(t)}", line,
                              f"{what}[{len(vals) + 1}]") from None
            if not math.isfinite(v):
                raise f.error(f"{what}[{len(vals) + 1}] must be finite, found {shown(t)}", line,
                              f"{what}[{len(vals) + 1}]")
            vals.append(v)
            lines.append(line)
    if len(vals) < n:
        raise f.error(f"expected n{what} = {n} grid coordinates, the file holds only {len(vals)}",
                      max(1, len(f.lines)), f"n{what}")
    for k in range(1, len(vals)):
        if not vals[k] > vals[k - 1]:
            raise f.error(f"grid coordinates must increase: {what}[{k + 1}] = {vals[k]!r} after "
                          f"{what}[{k}] = {vals[k - 1]!r}", lines[k], f"{what}[{k + 1}]")
    # the last value read is the trailing edge unless the file holds more (deck nx = 16n+1
    # with a 16n+2 file: the legacy takes the first nx values)
    end_bad = vals[-1] - 1.0 > EDGE_TOLERANCE or (not extra and vals[-1] < 1.0 - EDGE_TOLERANCE)
    if what == "x" and vals and (abs(vals[0]) > EDGE_TOLERANCE or end_bad):
        raise f.error(f"the x grid runs from {vals[0]:.9g} to {vals[-1]:.9g}; x/L must run from 0 "
                      "(leading edge) to 1 (trailing edge)", lines[0], "x")
    info = GridFileExtra(Path(path), f.name, what, n, extra, extra_line) if extra else None
    return np.array(vals), info


def read_grid_file(path: str | Path, n: int, what: str = "x", allow_extra: bool = True) -> np.ndarray:
    """Read the first ``n`` grid coordinates of one grid file (list-directed).

    Fewer values than ``n`` is an error.  More values: the legacy READ takes the first
    ``n`` and ignores the rest; this is accepted with a warning (``allow_extra``, the
    default, e.g. a 16n+2 x.dat read with a deck nx of 16n+1) or rejected.
    """
    vals, extra = _read_values(path, n, what)
    if extra is not None:
        if not allow_extra:
            raise extra.error()
        extra.warn()
    return vals


def read_grid_files(dirpath: str | Path, nx: int, ny: int, allow_extra: bool = True
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Read ``x.dat`` (nx values) and ``y.dat`` (ny values) from ``dirpath``.

    Returns the normalised coordinates (x/L, y/L) as float arrays.  The 16n+1
    midpoint rule of the legacy is applied separately
    (:func:`cml_dluls.geometry.grid.old_grid`).
    """
    d = Path(dirpath)
    return (read_grid_file(d / "x.dat", nx, "x", allow_extra),
            read_grid_file(d / "y.dat", ny, "y", allow_extra))


@dataclass(frozen=True)
class SavedGrid:
    """x.dat and y.dat of a run directory: the first nx / ny values of each, and what
    the files hold beyond them (one :class:`GridFileExtra` per such file)."""
    x: np.ndarray
    y: np.ndarray
    extra: tuple[GridFileExtra, ...] = ()

    def __getitem__(self, k: int) -> np.ndarray:
        return (self.x, self.y)[k]

    def __len__(self) -> int:
        return 2

    def check_extra(self, allow_extra: bool) -> None:
        """Extra values: a warning per file (``allow_extra``) or the first file's InputError."""
        for e in self.extra:
            if not allow_extra:
                raise e.error()
            e.warn()


def read_saved_grid(dirpath: str | Path, nx: int, ny: int) -> SavedGrid:
    """Read ``x.dat`` (nx values) and ``y.dat`` (ny values) of a run directory.

    Fewer values than asked for, non-numbers and non-finite values are InputErrors; extra
    values are kept in :attr:`SavedGrid.extra` and warned about (the legacy READ ignores
    them; :meth:`SavedGrid.check_extra` applies a profile's rule).
    """
    d = Path(dirpath)
    x, ex = _read_values(d / "x.dat", nx, "x")
    if ex is not None:
        ex.warn()
    y, ey = _read_values(d / "y.dat", ny, "y")
    if ey is not None:
        ey.warn()
    return SavedGrid(x, y, tuple(e for e in (ex, ey) if e is not None))


def _line(values, style: str) -> str:
    if style == "legacy":   # 1500(E16.9,3X); no trailing blanks (gfortran)
        return fortran_format("(1500(E16.9,3X))").write([float(v) for v in values])
    if style == "cmlair":   # 10000e23.15
        return fortran_format("(10000E23.15)").write([float(v) for v in values])
    if style == "exact":
        return "  ".join(repr(float(v)) for v in values)
    raise ValueError(f"unknown grid file style {style!r} (legacy, cmlair, exact)")


def write_grid_files(dirpath: str | Path, x, y, style: str = "legacy") -> None:
    """Write ``x.dat`` and ``y.dat`` (one line each) into ``dirpath``.

    ``style``: ``"legacy"`` = the dynamic code's ``1500(E16.9,3X)`` (9 significant
    digits, as legacy outputs), ``"cmlair"`` = ``e23.15``, ``"exact"`` = shortest
    round-trip decimal (reads back bit-identically).
    """
    d = Path(dirpath)
    (d / "x.dat").write_text(_line(np.asarray(x, dtype=float), style) + "\n")
    (d / "y.dat").write_text(_line(np.asarray(y, dtype=float), style) + "\n")


def write_geometry_file(path: str | Path, values) -> None:
    """Write CML Air's ``geom.dat`` layout: ``values[i, j]`` (nx, ny) as one line per y
    node j holding the nx values of that row, format ``e23.15``."""
    a = np.asarray(values, dtype=float)
    with open(path, "w") as fh:
        for j in range(a.shape[1]):
            fh.write(_line(a[:, j], "cmlair") + "\n")


def read_geometry_file(path: str | Path) -> np.ndarray:
    """Read a geom.dat-style table (one line per y node) into an (nx, ny) array.

    Accepts gzip-compressed files (``.gz``).
    """
    p = Path(path)
    try:
        if p.suffix == ".gz":
            import gzip
            text = gzip.open(p, "rt").read()
        else:
            text = p.read_text()
    except FileNotFoundError:
        raise InputError(p, None, "file not found") from None
    except OSError as exc:
        raise InputError(p, None, f"cannot read file: {exc}") from None
    rows = []
    for ln, line in enumerate(text.splitlines(), 1):
        toks = line.split()
        if not toks:
            continue
        try:
            rows.append([parse_fortran_float(t) for t in toks])
        except ValueError as exc:
            raise InputError(p, ln, str(exc)) from None
        if len(rows[-1]) != len(rows[0]):
            raise InputError(p, ln, f"row has {len(rows[-1])} values, the first row {len(rows[0])}")
    return np.array(rows).T
