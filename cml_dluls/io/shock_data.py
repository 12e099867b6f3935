"""``shock_data.dat``: the user shock profile (``shk_mod = 5``).

Described in ``docs/file-formats.md`` §9.1 and ``docs/numerics.md``, switch
``user_shock_defects``.  Records ``t a`` (s, m/s^2), list-directed,
until the end of the file.  Values are returned as written: the simulation
negates the acceleration and (legacy) applies no factor 9.81.

The legacy reader (``init.f``) reads pairs with ``IOSTAT`` until the first
failure, so a line that is not a number silently ends the table.  Decisions
for the port: a row must hold at least two numbers (extra values on a row are
ignored, as a Fortran READ of two items ignores them); a text row, a row with a
single value or a time that decreases is an :class:`InputError` naming the file,
line and field; blank lines are skipped.  The legacy table holds at most
199 999 rows (``common.f``); longer tables are accepted with a warning.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, log, shown
from .listdirected import ListDirectedFile, _tokenize_record, parse_fortran_float

__all__ = ["ShockTable", "read_shock_data", "write_shock_data", "LEGACY_MAX_ROWS"]

LEGACY_MAX_ROWS = 199_999


@dataclass
class ShockTable:
    """User shock profile: ``t`` (s), ``a`` (m/s^2) as in the file (not negated)."""

    t: np.ndarray
    a: np.ndarray
    path: str | None = field(default=None, compare=False, repr=False)

    def __eq__(self, other):
        return (isinstance(other, ShockTable) and np.array_equal(self.t, other.t)
                and np.array_equal(self.a, other.a))

    def __len__(self) -> int:
        return int(self.t.shape[0])


def read_shock_data(path: str | Path) -> ShockTable:
    """Read ``shock_data.dat`` into a :class:`ShockTable` (>= 1 row, times non-decreasing)."""
    f = ListDirectedFile(path)
    ts: list[float] = []
    acc: list[float] = []
    while not f.at_end():
        line = f.line_no
        tokens, _ = _tokenize_record(f.skip("shock row"))
        if not tokens:
            continue
        if len(tokens) < 2:
            raise f.error(f"a shock row needs two values 't a', found {len(tokens)}", line, "a")
        vals = []
        for name, tok in zip(("t", "a"), tokens[:2]):
            try:
                v = parse_fortran_float(tok)
            except ValueError:
                raise f.error(f"'{name}' must be a number, found {shown(tok)}", line, name) from None
            if not math.isfinite(v):
                raise f.error(f"'{name}' must be finite, found {shown(tok)}", line, name)
            vals.append(v)
        if ts and vals[0] < ts[-1]:
            raise f.error(f"times must not decrease (t = {vals[0]!r} after {ts[-1]!r})", line, "t")
        ts.append(vals[0])
        acc.append(vals[1])
    if not ts:
        raise InputError(path, 1, "the shock table is empty (expected rows 't a')", "t")
    if len(ts) > LEGACY_MAX_ROWS:
        log.warning("%s: %d rows; the legacy program holds at most %d", f.name, len(ts),
                    LEGACY_MAX_ROWS)
    return ShockTable(np.array(ts), np.array(acc), path=str(path))


def write_shock_data(table: ShockTable, path: str | Path) -> None:
    """Write a table that :func:`read_shock_data` reads back exactly."""
    with open(path, "w") as fh:
        for t, a in zip(table.t, table.a):
            fh.write(f"{float(t)!r}  {float(a)!r}\n")
