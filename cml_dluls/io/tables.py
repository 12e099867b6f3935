"""Reading the legacy numeric output tables (whitespace-separated Fortran numbers).

Used by ``compare``, the ``mfiles_py`` figures, :mod:`.results` and the tests.
Handles the Fortran renderings a reader meets in the legacy outputs: ``NaN``,
``Infinity``, ``-0.000000000E+00`` and three-digit exponents without the
letter (``0.100000000-100``).

The common case (every token a plain number Python's ``float`` reads) is
converted in one numpy call; only files with Fortran-only spellings go
through the token-by-token parser, which also names the offending line.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .listdirected import parse_fortran_float

__all__ = ["read_table", "read_wrapped_table", "read_lines_tokens"]


def read_lines_tokens(path: str | Path) -> tuple[list[list[str]], list[int]]:
    """Tokens of every non-blank line and the 1-based line numbers."""
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        raise InputError(path, None, "output file not found") from None
    except IsADirectoryError:
        raise InputError(path, None, "is a directory, not an output file") from None
    toks: list[list[str]] = []
    lines: list[int] = []
    for i, line in enumerate(text.splitlines(), start=1):
        t = line.split()
        if t:
            toks.append(t)
            lines.append(i)
    return toks, lines


def _to_float(path: Path, toks: list[list[str]], lines: list[int]) -> np.ndarray:
    """Flat float array of all tokens (fast path, then the Fortran parser)."""
    flat = [t for row in toks for t in row]
    try:
        return np.array(flat, dtype=float)
    except ValueError:
        pass
    out = np.empty(len(flat))
    k = 0
    for row, ln in zip(toks, lines):
        for t in row:
            try:
                out[k] = float(t)
            except ValueError:
                try:
                    out[k] = parse_fortran_float(t)
                except ValueError as exc:
                    raise InputError(path, ln, f"not a numeric row ({exc})") from None
            k += 1
    return out


def read_table(path: str | Path, min_columns: int = 1, allow_empty: bool = False,
               drop_partial_last: bool = False) -> np.ndarray:
    """Read a legacy output table into a 2-D float array (rows x columns).

    Rows with fewer columns than the widest row are an error (naming the line),
    except, with ``drop_partial_last``, a short *last* row, which is dropped
    (the half-written last line of a run killed while its buffer was being
    written).  A missing file, or an empty one (unless ``allow_empty``),
    raises ``InputError``.
    """
    path = Path(path)
    toks, lines = read_lines_tokens(path)
    if not toks:
        if allow_empty:
            return np.zeros((0, min_columns))
        raise InputError(path, None, "output file is empty")
    widths = [len(r) for r in toks]
    width = max(widths)
    if drop_partial_last and len(toks) > 1 and widths[-1] < width:
        toks, lines, widths = toks[:-1], lines[:-1], widths[:-1]
        width = max(widths)
    if min(widths) != width:
        for w, ln in zip(widths, lines):
            if w != width:
                raise InputError(path, ln, f"row has {w} columns, expected {width}")
    if width < min_columns:
        raise InputError(path, lines[0], f"table has {width} columns, expected at least {min_columns}")
    return _to_float(path, toks, lines).reshape(len(toks), width)


def read_wrapped_table(path: str | Path, per_line: int, allow_empty: bool = True) -> np.ndarray:
    """Read a table whose records wrap after ``per_line`` values (disk_intf.dat: 100).

    A record ends at the first line with fewer than ``per_line`` values (a
    record whose length is a multiple of ``per_line`` cannot be told apart in
    the text; such lines are taken as records of their own).  All records must
    have the same length.
    """
    path = Path(path)
    toks, lines = read_lines_tokens(path)
    if not toks:
        if allow_empty:
            return np.zeros((0, 1))
        raise InputError(path, None, "output file is empty")
    records: list[list[str]] = []
    starts: list[int] = []
    cur: list[str] = []
    start = lines[0]
    all_full = all(len(r) == per_line for r in toks)
    for row, ln in zip(toks, lines):
        if not cur:
            start = ln
        cur.extend(row)
        if len(row) < per_line or all_full:
            records.append(cur)
            starts.append(start)
            cur = []
    if cur:
        records.append(cur)
        starts.append(start)
    width = len(records[0])
    for r, ln in zip(records, starts):
        if len(r) != width:
            raise InputError(path, ln, f"record has {len(r)} values, expected {width}")
    return _to_float(path, records, starts).reshape(len(records), width)
