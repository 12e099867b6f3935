"""The tables and the log of a study folder: ``results.csv``, ``thresholds.csv``, ``study.log``.

Values are written so that they read back exactly: floats as the shortest text that
round-trips (``repr``), booleans as ``true``/``false``, an absent value as an empty
field.  ``results.csv`` is appended to and flushed row by row while a study runs
(:class:`ResultsAppender`), so an interrupted study keeps every finished row; an
unterminated last line (a process killed mid-write) is dropped on reading.  At the
end the table is rewritten in the study's order (:func:`write_table`, atomic).
"""
from __future__ import annotations

import csv
import math
import os
import time
from pathlib import Path

from ..errors import InputError

__all__ = ["format_value", "parse_value", "read_table_rows", "write_table", "ResultsAppender",
           "StudyLog"]


def format_value(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    return str(v)


def parse_value(s: str):
    """A field back as None, bool, float or text."""
    if s == "":
        return None
    if s == "true":
        return True
    if s == "false":
        return False
    try:
        return float(s)
    except ValueError:
        return s


def read_table_rows(path, columns=None, text_columns=()) -> list[dict]:
    """Rows of a study CSV as dicts (values parsed; ``text_columns`` kept as text).

    ``columns``: the header the table must have (``text_columns`` are kept as text,
    an empty one as None); another header is an InputError
    (the folder belongs to another study).  A missing file has no rows."""
    p = Path(path)
    if not p.is_file():
        return []
    with open(p, encoding="utf-8", newline="") as fh:
        raw = fh.read()
    if raw and not raw.endswith("\n"):
        raw = raw[:raw.rfind("\n") + 1]          # an unterminated last row is dropped
    rows = list(csv.reader(raw.splitlines(keepends=True)))
    if not rows:
        return []
    header = rows[0]
    if columns is not None and list(header) != list(columns):
        raise InputError(p, 1, "the table has other columns than this study's (another study's "
                               "folder? choose another --out)")
    out = []
    for r in rows[1:]:
        if len(r) != len(header):
            continue
        out.append({h: ((v or None) if h in text_columns else parse_value(v))
                    for h, v in zip(header, r)})
    return out


def write_table(path, columns, rows) -> None:
    """Write a whole table (header, then the rows in order), replacing the file atomically."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(columns)
        for row in rows:
            w.writerow([format_value(row.get(c)) for c in columns])
    os.replace(tmp, p)


class ResultsAppender:
    """Appends rows to a study CSV, one flushed line per row (header written when new)."""

    def __init__(self, path, columns):
        self.path = Path(path)
        self.columns = list(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.is_file() or self.path.stat().st_size == 0
        if not new:
            raw = self.path.read_bytes()
            if not raw.endswith(b"\n"):           # drop an unterminated last row
                with open(self.path, "r+b") as fh:
                    fh.truncate(raw.rfind(b"\n") + 1)
        self._fh = open(self.path, "a", encoding="utf-8", newline="")
        self._w = csv.writer(self._fh, lineterminator="\n")
        if new:
            self._w.writerow(self.columns)
            self._fh.flush()

    def append(self, row: dict) -> None:
        self._w.writerow([format_value(row.get(c)) for c in self.columns])
        self._fh.flush()

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


class StudyLog:
    """The study log: time-stamped lines appended and flushed one by one."""

    def __init__(self, path):
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        self._fh = open(p, "a", encoding="utf-8")

    def write(self, message: str) -> None:
        stamp = time.strftime("%Y-%m-%d %H:%M:%S")
        for line in str(message).splitlines() or [""]:
            self._fh.write(f"{stamp} {line}\n")
        self._fh.flush()

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()
