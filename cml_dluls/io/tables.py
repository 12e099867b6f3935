"""Reading the legacy numeric output tables (whitespace-separated Fortran numbers).

Used by ``compare``, the ``mfiles_py`` figures and the tests.  Handles the
Fortran renderings a reader meets in the legacy outputs: ``NaN``, ``Infinity``,
``-0.000000000E+00`` and three-digit exponents without the letter
(``0.100000000-100``).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from .listdirected import parse_fortran_float


def read_table(path: str | Path, min_columns: int = 1, allow_empty: bool = False) -> np.ndarray:
    """Read a legacy output table into a 2-D float array (rows x columns).

    Rows with fewer columns than the widest row are an error (naming the line).
    A missing file, or an empty one (unless ``allow_empty``), raises ``InputError``.
    """
    path = Path(path)
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        raise InputError(path, None, "output file not found") from None
    rows: list[list[float]] = []
    lines: list[int] = []
    for i, line in enumerate(text.splitlines(), start=1):
        toks = line.split()
        if not toks:
            continue
        try:
            rows.append([parse_fortran_float(t) for t in toks])
        except ValueError as exc:
            raise InputError(path, i, f"not a numeric row ({exc})") from None
        lines.append(i)
    if not rows:
        if allow_empty:
            return np.zeros((0, min_columns))
        raise InputError(path, None, "output file is empty")
    width = max(len(r) for r in rows)
    for r, ln in zip(rows, lines):
        if len(r) != width:
            raise InputError(path, ln, f"row has {len(r)} columns, expected {width}")
    if width < min_columns:
        raise InputError(path, lines[0], f"table has {width} columns, expected at least {min_columns}")
    return np.asarray(rows, dtype=float)
