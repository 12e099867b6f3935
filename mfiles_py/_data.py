"""Reading a run directory's output files for the post-processing figures.

Columns are read by name, the names of the output catalogue
(:mod:`cml_dluls.io.outputs.catalogue`: the 6.4 file set of ``docs/file-formats.md`` §7.1,
also what the legacy Fortran writes, and the v5.1 output set of ``docs/file-formats.md``
§3); a file's layout is recognised by its number of columns.  Files are read with
:func:`cml_dluls.io.tables.read_table`, so a missing or empty file raises
:class:`cml_dluls.errors.InputError` naming it.

Row selection (the m-files' ``n1, n2``): the rows are those of the figure's *primary* file
(1-based, inclusive, as MATLAB's ``data(n1:n2, :)``); every other file of the figure is cut
to the same time window.  The files of the write-schedule groups A, B, C have different row
counts after fine stepping (``docs/file-formats.md`` §7.0, "Write schedule groups"), so the
files are joined on the time column, never on the row number.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cml_dluls.errors import InputError
from cml_dluls.io.outputs import file_spec
from cml_dluls.io.results import spec_for_width
from cml_dluls.io.tables import read_table

#: Standard gravity as the legacy code uses it (dynamics.f: ``acc_val = 9.81*acc_amp``).
G = 9.81

#: fhhist.dat's clearance prints 1e22 when no node height is finite (file-formats §7.1.1);
#: that value is a sentinel, not a clearance, and is not plotted.  (Other huge values of a
#: run-away legacy run are data and are plotted as they are.)
CLEARANCE_SENTINEL = 1e22


def catalogue_columns(name: str, ncols: int) -> tuple[str, ...]:
    """Column names of the output file ``name`` with ``ncols`` columns, from the catalogue.

    The layout is the one with that many columns (6.4 or v5.1, cestatii by its element
    count); a width no layout has gets the names of the file's first layout as far as
    they go (further columns ``col<k>``, counted from 1).
    """
    stem = name[:-4] if name.endswith(".dat") else name
    try:
        return spec_for_width(stem, ncols).names
    except (KeyError, ValueError):
        pass
    try:
        names = file_spec(stem, n_contact_elements=max((ncols - 1) // 3, 0),
                          n_values=max(ncols - 1, 0)).names[:ncols]
    except KeyError:
        names = ()
    return names + tuple(f"col{k}" for k in range(len(names) + 1, ncols + 1))


@dataclass(frozen=True)
class OutputTable:
    """One legacy output table: its path, its rows (first column = time in s) and the
    column names."""

    path: Path
    data: np.ndarray
    columns: tuple[str, ...] = ()

    def __post_init__(self):
        if not self.columns:
            object.__setattr__(self, "columns", catalogue_columns(self.path.name, self.ncols))

    @property
    def name(self) -> str:
        return self.path.name

    @property
    def t(self) -> np.ndarray:
        return self.data[:, 0]

    @property
    def nrows(self) -> int:
        return self.data.shape[0]

    @property
    def ncols(self) -> int:
        return self.data.shape[1]

    def __contains__(self, column: str) -> bool:
        return column in self.columns

    def col(self, column: str) -> np.ndarray:
        """The column named ``column`` (catalogue name, e.g. ``"fh"``)."""
        self.require(column)
        return self.data[:, self.columns.index(column)]

    def require(self, *columns: str) -> None:
        """InputError naming the file when one of ``columns`` is not in it."""
        for c in columns:
            if c not in self.columns:
                raise InputError(self.path, None, f"needs column {c!r}, the file has "
                                 f"{self.ncols} columns ({', '.join(self.columns)})")

    def window(self, t0: float, t1: float, tol: float) -> "OutputTable":
        """The rows with ``t0 - tol <= t <= t1 + tol`` (time join, not row numbers)."""
        t = self.t
        keep = (t >= t0 - tol) & (t <= t1 + tol)
        return OutputTable(self.path, self.data[keep], self.columns)


@dataclass
class RunOutputs:
    """The output files of one run directory, read on demand (each file once)."""

    path: Path
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self.path = Path(self.path)

    def exists(self, name: str) -> bool:
        p = self.path / name
        return p.is_file() and p.stat().st_size > 0

    def table(self, name: str, *columns: str) -> OutputTable:
        """Read ``name``; a missing or empty file, or one without ``columns``, raises
        InputError naming it."""
        if name not in self._cache:
            data = read_table(self.path / name)
            self._cache[name] = OutputTable(self.path / name, data)
        tab = self._cache[name]
        tab.require(*columns)
        return tab

    def first_of(self, names: tuple[str, ...], columns: tuple[tuple[str, ...], ...]) -> OutputTable:
        """The first non-empty file among ``names`` (the 6.4 name first, then the v5.1 one),
        with the columns of ``columns`` (one tuple of names per file).

        When none is there, the error names the first (preferred) file and the alternatives.
        """
        for name, cols in zip(names, columns):
            if self.exists(name):
                return self.table(name, *cols)
        p = self.path / names[0]
        what = "output file is empty" if p.is_file() else "output file not found"
        alt = " or ".join(names[1:])
        raise InputError(p, None, f"{what} (nor is {alt} there)" if alt else what)


# --------------------------------------------------------------------------- row ranges

def _check_row_number(value, name: str, path: Path) -> int:
    try:
        n = int(value)
    except (TypeError, ValueError):
        raise InputError(path, None, f"row number {name} = {value!r} is not an integer",
                         field=name) from None
    if n != value or n < 0:
        raise InputError(path, None, f"row number {name} = {value!r} must be an integer >= 0",
                         field=name)
    return n


def row_window(primary: OutputTable, n1: int, n2: int) -> tuple[float, float, float]:
    """Time window ``(t0, t1, tol)`` of rows ``n1..n2`` of the primary file.

    As the v5.1 m-files (``docs/file-formats.md`` §7.5, "The scripts take n1, n2 as a row
    range (0,0 = all)"): rows are counted from 1 and the range is inclusive, like MATLAB's
    ``data(n1:n2,:)``.  Decision (the manual gives only the 0,0 case): ``n1 = 0`` means
    "from the first row", ``n2 = 0`` "to the last row".  A range outside the file is an
    InputError naming the file.  ``tol`` is a tenth of the primary file's smallest time
    step, the time-join tolerance of ``cml-dluls compare`` (``docs/cli.md``).
    """
    n1 = _check_row_number(n1, "n1", primary.path)
    n2 = _check_row_number(n2, "n2", primary.path)
    n = primary.nrows
    first = n1 if n1 > 0 else 1
    last = n2 if n2 > 0 else n
    if last > n:
        raise InputError(primary.path, None,
                         f"row range {n1}..{n2} asks for row {last}, the file has {n} rows",
                         field="n2")
    if first > last:
        raise InputError(primary.path, None, f"row range {n1}..{n2} is empty (n1 > n2)",
                         field="n1")
    t = primary.t
    steps = np.diff(t)
    steps = steps[np.isfinite(steps) & (steps > 0)]
    tol = 0.1 * float(steps.min()) if steps.size else 1e-15
    return float(t[first - 1]), float(t[last - 1]), tol


# --------------------------------------------------------------------------- event windows

@dataclass(frozen=True)
class EventWindow:
    """Time spans (s) of one kind of event, shaded in the time panels."""

    label: str
    color: str
    spans: tuple[tuple[float, float], ...]


def mask_spans(t: np.ndarray, mask: np.ndarray, merge_gap: float) -> tuple[tuple[float, float], ...]:
    """Spans covering the rows where ``mask`` is true.

    A row stands for the step that ends at its time, so a run of rows i0..i1 covers
    ``[t[i0-1], t[i1]]``.  Spans closer than ``merge_gap`` are merged (repeated contact
    during fine stepping would otherwise give hundreds of slivers).
    """
    mask = np.asarray(mask, dtype=bool)
    if t.size == 0 or not mask.any():
        return ()
    padded = np.concatenate(([False], mask, [False]))
    d = np.diff(padded.astype(np.int8))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    spans: list[list[float]] = []
    for i0, i1 in zip(starts, ends):
        a = float(t[i0 - 1]) if i0 > 0 else float(t[i0])
        b = float(t[i1])
        if spans and a - spans[-1][1] <= merge_gap:
            spans[-1][1] = b
        else:
            spans.append([a, b])
    return tuple((a, b) for a, b in spans)


def shock_acceleration_g(run: RunOutputs) -> OutputTable | None:
    """Applied acceleration in G as a 2-column table (t, a), or None without a shock file.

    disk_atd.dat's ``acc`` is ``-acc_val`` in m/s^2 (``docs/file-formats.md`` §7.1.15;
    converted with the legacy 9.81); the v5.1 shock.dat's ``acc`` is already in G
    (``docs/file-formats.md`` §3).
    """
    if run.exists("disk_atd.dat"):
        tab = run.table("disk_atd.dat", "acc", "w")
        return OutputTable(tab.path, np.column_stack([tab.t, tab.col("acc") / G]), ("t", "acc"))
    if run.exists("shock.dat"):
        tab = run.table("shock.dat", "acc", "disk_z")
        return OutputTable(tab.path, np.column_stack([tab.t, tab.col("acc")]), ("t", "acc"))
    return None


def event_windows(run: RunOutputs, t0: float, t1: float, tol: float) -> list[EventWindow]:
    """The shock pulse (non-zero applied acceleration) and the ramp contact (lultab status 1)."""
    merge_gap = 0.005 * max(t1 - t0, 0.0)
    events: list[EventWindow] = []
    acc = shock_acceleration_g(run)
    if acc is not None:
        acc = acc.window(t0, t1, tol)
        a = np.abs(acc.col("acc"))
        finite = np.isfinite(a)
        peak = float(a[finite].max()) if finite.any() else 0.0
        if peak > 0.0:
            spans = mask_spans(acc.t, finite & (a > 1e-3 * peak), merge_gap)
            events.append(EventWindow("shock pulse", "tab:orange", spans))
    if run.exists("lultab.dat"):
        lul = run.table("lultab.dat", "ramp_status").window(t0, t1, tol)
        spans = mask_spans(lul.t, lul.col("ramp_status") == 1, merge_gap)
        if spans:
            events.append(EventWindow("ramp contact", "tab:purple", spans))
    return events
