"""The time histories of a run, as numpy arrays by file and column name.

``read_results(directory)`` reads the legacy output files found in a run
directory (the 6.4 set of ``docs/file-formats.md`` section 7 and the v5.1 set
of ``docs/file-formats.md`` §3) into a :class:`Results`::

    res = read_results("out/")
    res["fhhist"]["fh"]            # nominal fly height (m), one value per row
    res["fhhist"].t                # its time column (s)
    res["fhhist", "clearance"]     # same as res["fhhist"]["clearance"]
    res["cestatii"]["force1"]      # dimple force (mN)
    res["fhhist"].column(6)        # by the 1-based column number of §7.1
    res.field("topog")             # a field file as a 2-D array

Column names and units are those of the output catalogue
(:mod:`.outputs.catalogue`, ``FileSpec``), so the writer and the reader cannot
disagree.  Files of different write-schedule groups have different row counts
(``docs/file-formats.md`` §7.0): join them on time (each table has its own
``t``), not on the row number.

This is also what ``cml_dluls.run(...)`` returns (``docs/cli.md``: "Results
exposes the time histories as numpy arrays by file and column name").
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

import numpy as np

from ..errors import InputError
from .outputs import (FIELD_FILES, LEGACY_FILES, TIME_HISTORY_ORDER, V51_FILES,
                      FileSpec, cestatii_spec, file_spec, vector_spec)
from .tables import read_table, read_wrapped_table

__all__ = ["Table", "Results", "read_results", "read_time_history", "spec_for_width",
           "detect_dialect"]


def _stem(name: str) -> str:
    return name[:-4] if name.endswith(".dat") else name


@dataclass
class Table:
    """One time-history file: a rows x columns array with named columns."""
    name: str                      # file stem, e.g. "fhhist"
    columns: tuple[str, ...]
    data: np.ndarray               # shape (rows, len(columns))
    units: tuple[str, ...] = ()
    path: Path | None = None
    spec: FileSpec | None = None

    def __post_init__(self):
        self.data = np.asarray(self.data, dtype=float)
        if self.data.ndim != 2:
            raise ValueError("Table data must be 2-D")
        if self.data.shape[1] != len(self.columns):
            if self.data.shape[0] == 0:
                self.data = np.zeros((0, len(self.columns)))
            else:
                raise ValueError(f"{self.name}: {self.data.shape[1]} columns, "
                                 f"{len(self.columns)} names")

    @property
    def filename(self) -> str:
        return f"{self.name}.dat"

    @property
    def t(self) -> np.ndarray:
        """The time column (s)."""
        return self.data[:, 0]

    def __getitem__(self, name: str) -> np.ndarray:
        if not isinstance(name, str):
            raise TypeError("index a Table by column name; use .column(n) for the "
                            "1-based column number or .data for the array")
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise KeyError(f"{self.filename} has no column {name!r}; columns: "
                           f"{', '.join(self.columns)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.columns

    def column(self, number: int) -> np.ndarray:
        """Column by its 1-based number (column 1 = t)."""
        if not 1 <= number <= len(self.columns):
            raise IndexError(f"{self.filename} has columns 1..{len(self.columns)}")
        return self.data[:, number - 1]

    def unit(self, name: str) -> str:
        return self.units[self.columns.index(name)] if self.units else ""

    def __len__(self) -> int:
        return self.data.shape[0]

    def as_dict(self) -> dict[str, np.ndarray]:
        return {c: self.data[:, i] for i, c in enumerate(self.columns)}

    def until(self, t_max: float) -> "Table":
        """Rows with t <= t_max."""
        keep = self.t <= t_max
        return Table(self.name, self.columns, self.data[keep], self.units, self.path, self.spec)

    def rows(self, n1: int = 0, n2: int = 0) -> "Table":
        """Row range as the v5.1 m-files take it (1-based n1..n2 inclusive; 0, 0 = all)."""
        if n1 == 0 and n2 == 0:
            return self
        lo = max(n1 - 1, 0)
        hi = n2 if n2 > 0 else len(self)
        return Table(self.name, self.columns, self.data[lo:hi], self.units, self.path, self.spec)


@dataclass
class Results:
    """The output files of one run directory.

    Time histories listed in ``table_paths`` and not yet in ``tables`` are read on their
    first use (``read_results(..., lazy=True)``)."""
    directory: Path | None
    dialect: str                               # "6.4" or "5.1"
    tables: dict[str, Table] = field(default_factory=dict)
    field_paths: dict[str, Path] = field(default_factory=dict)
    _fields: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    table_paths: dict[str, Path] = field(default_factory=dict, repr=False)

    def _names(self) -> list[str]:
        return list(self.table_paths) + [s for s in self.tables if s not in self.table_paths]

    def _table(self, stem: str) -> Table:
        if stem not in self.tables and stem in self.table_paths:
            self.tables[stem] = read_time_history(self.table_paths[stem], self.dialect)
        return self.tables[stem]

    def __getitem__(self, key):
        if isinstance(key, tuple):
            fname, col = key
            return self[fname][col]
        stem = _stem(key)
        try:
            return self._table(stem)
        except KeyError:
            raise KeyError(f"no time-history file {stem}.dat in the results "
                           f"(have: {', '.join(self._names()) or 'none'})") from None

    def __contains__(self, key: str) -> bool:
        stem = _stem(key)
        return stem in self.tables or stem in self.table_paths

    def __iter__(self) -> Iterator[str]:
        return iter(self._names())

    def files(self) -> list[str]:
        """File names of the time histories, in the catalogue's order."""
        return [f"{s}.dat" for s in self._names()]

    def get(self, file: str, column: str) -> np.ndarray:
        return self[file][column]

    def field(self, name: str) -> np.ndarray:
        """A field/snapshot file (``docs/file-formats.md`` §7.2) as a 2-D array (read on first use)."""
        stem = _stem(name)
        if stem not in self._fields:
            path = self.field_paths.get(stem)
            if path is None:
                raise KeyError(f"no field file {stem}.dat in the results")
            self._fields[stem] = read_table(path, allow_empty=True)
        return self._fields[stem]

    def fields(self) -> list[str]:
        return [f"{s}.dat" for s in self.field_paths]

    def until(self, t_max: float) -> "Results":
        """A copy with every time history cut to t <= t_max."""
        return Results(self.directory, self.dialect,
                       {k: self._table(k).until(t_max) for k in self._names()},
                       dict(self.field_paths), dict(self._fields))


def detect_dialect(directory: str | os.PathLike) -> str:
    """'5.1' when the directory holds attitude.dat (written only by v5.1 runs), else '6.4'."""
    return "5.1" if (Path(directory) / "attitude.dat").is_file() else "6.4"


def spec_for_width(stem: str, width: int, dialect: str = "6.4") -> FileSpec:
    """The file spec matching a table of ``width`` columns.

    Widths resolve the variable files (cestatii: 1 + 3 per element; disk
    vectors) and the lultab dialects (8 columns in 6.4, 6 in v5.1).  A
    width that matches no layout raises ``ValueError``.
    """
    if stem == "cestatii":
        if width < 1 or (width - 1) % 3:
            raise ValueError(f"cestatii.dat with {width} columns is not 1 + 3 per element")
        return cestatii_spec((width - 1) // 3)
    if stem in ("w_disk", "disk_intf", "w_FDB"):
        return vector_spec(stem, width - 1)
    candidates = []
    first = file_spec(stem, dialect)
    candidates.append(first)
    for table in (LEGACY_FILES, V51_FILES):
        if stem in table and table[stem] is not first:
            candidates.append(table[stem])
    for c in candidates:
        if len(c.columns) == width:
            return c
    raise ValueError(f"{stem}.dat has {width} columns; expected "
                     f"{' or '.join(str(len(c.columns)) for c in candidates)}")


def read_time_history(path: str | os.PathLike, dialect: str = "6.4") -> Table:
    """Read one time-history file into a :class:`Table` (columns named by the catalogue)."""
    path = Path(path)
    stem = _stem(path.name)
    if stem == "disk_intf":
        data = read_wrapped_table(path, 100)
    else:
        data = read_table(path, allow_empty=True, drop_partial_last=True)
    if data.shape[0] == 0:
        try:
            spec = file_spec(stem, dialect, n_contact_elements=0, n_values=0)
        except KeyError:
            spec = None
        if spec is None:
            raise InputError(path, None, "not a known legacy time-history file")
        return Table(stem, spec.names, np.zeros((0, len(spec.columns))), spec.units, path, spec)
    try:
        spec = spec_for_width(stem, data.shape[1], dialect)
    except KeyError:
        raise InputError(path, None, "not a known legacy time-history file") from None
    except ValueError as exc:
        raise InputError(path, None, str(exc)) from None
    return Table(stem, spec.names, data, spec.units, path, spec)


def read_results(directory: str | os.PathLike, dialect: str | None = None,
                 files: Iterable[str] | None = None, *, lazy: bool = False) -> Results:
    """Read the legacy output files of a run directory.

    ``dialect`` ('6.4' or '5.1') decides the layout of the files both sets
    share (cpressures, imf, lultab); by default it is detected
    (:func:`detect_dialect`).  ``files`` limits the time histories read
    (names with or without ``.dat``); by default every known time-history file
    present is read.  Field files (x, y, topog, press*, presf_*, disktop*, ...)
    are listed and read on demand with :meth:`Results.field`.  ``lazy``: the time
    histories too are only listed, and read on their first use (a run's results then cost
    no memory that grows with the run's length until they are used).
    """
    d = Path(directory)
    if not d.is_dir():
        raise InputError(d, None, "results directory not found")
    if dialect is None:
        dialect = detect_dialect(d)
    wanted = None if files is None else [_stem(f) for f in files]
    names = TIME_HISTORY_ORDER if wanted is None else wanted
    res = Results(d, dialect)
    for stem in names:
        p = d / f"{stem}.dat"
        if not p.is_file():
            if wanted is not None:
                raise InputError(p, None, "output file not found")
            continue
        if lazy:
            res.table_paths[stem] = p
        else:
            res.tables[stem] = read_time_history(p, dialect)
    for stem in FIELD_FILES:
        p = d / f"{stem}.dat"
        if p.is_file():
            res.field_paths[stem] = p
    return res
