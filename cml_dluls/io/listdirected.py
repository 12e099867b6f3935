"""Fortran list-directed input, as the legacy program reads its text files.

The legacy code reads every input with ``READ(unit,*)``.  The rules that matter
(``docs/file-formats.md`` §1) are reproduced here once, for
every reader:

* a read with an empty list consumes exactly one record (a header line);
* a read with a non-empty list takes values from as many records as it needs,
  and discards the rest of the last record it touched;
* values are separated by blanks or commas; ``E`` and ``D`` exponents; ``1.``
  and ``.5``; a signed exponent without letter (``1.0-100``) as Fortran F
  editing accepts; ``r*value`` repeat counts; a ``/`` ends the read early (the
  remaining items keep their defaults);
* an INTEGER slot does not accept a real literal such as ``1.0``.

Every problem raises :class:`~cml_dluls.errors.InputError` naming the file, the
1-based line and the field.
"""
from __future__ import annotations

import errno
import math
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Sequence

from ..errors import InputError, shown

_FLOAT_RE = re.compile(
    r"""^[+-]?(?:\d+\.?\d*|\.\d+)(?:(?:[eEdDqQ][+-]?\d+)|(?:[+-]\d+))?$"""
)
_INT_RE = re.compile(r"^[+-]?\d+$")
_SPECIAL = {"nan": math.nan, "+nan": math.nan, "-nan": math.nan,
            "inf": math.inf, "+inf": math.inf, "-inf": -math.inf,
            "infinity": math.inf, "+infinity": math.inf, "-infinity": -math.inf}


def parse_fortran_float(token: str) -> float:
    """Parse a Fortran real literal (``1.0D-3``, ``.5``, ``1.-3``, ``0.1-100``, ``NaN``).

    Raises ``ValueError`` when the token is not a real number.
    """
    t = token.strip()
    low = t.lower()
    if low in _SPECIAL:
        return _SPECIAL[low]
    if not _FLOAT_RE.match(t):
        raise ValueError(f"not a number: {token!r}")
    t = t.translate(str.maketrans("dDqQ", "eeee"))
    # exponent without letter: mantissa followed by a signed integer
    m = re.match(r"^([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)$", t)
    if m:
        t = m.group(1) + "e" + m.group(2)
    return float(t)


def parse_fortran_int(token: str) -> int:
    t = token.strip()
    if not _INT_RE.match(t):
        raise ValueError(f"not an integer: {token!r}")
    return int(t)


@dataclass
class Token:
    text: str
    line: int  # 1-based


def _tokenize_record(text: str) -> tuple[list[str], bool]:
    """Split one record into value tokens; returns (tokens, slash_seen).

    Quoted strings are kept whole (without quotes).  A ``/`` outside quotes ends
    the record for list-directed purposes.  ``r*value`` repeats are expanded.
    """
    tokens: list[str] = []
    buf: list[str] = []
    slash = False
    i, n = 0, len(text)

    def flush():
        if buf:
            tokens.append("".join(buf))
            buf.clear()

    while i < n:
        c = text[i]
        if c in "'\"":
            flush()
            j = text.find(c, i + 1)
            j = n if j < 0 else j
            tokens.append(text[i + 1:j])
            i = j + 1
            continue
        if c == "/":
            slash = True
            break
        if c in " \t\r\f\v,":
            flush()
        else:
            buf.append(c)
        i += 1
    flush()
    out: list[str] = []
    for t in tokens:
        m = re.match(r"^(\d+)\*(.+)$", t)
        if m:
            out.extend([m.group(2)] * int(m.group(1)))
        else:
            out.append(t)
    return out, slash


def check_input_file(path: str | Path, what: str = "") -> Path:
    """``path`` if it is a readable regular file, else an :class:`InputError` that says what
    it is instead: missing, a directory, a FIFO or device (never opened: reading a FIFO
    would wait for a writer), a symbolic-link loop or dangling link, unreadable.
    ``what`` describes the file in the message (``"rail.dat (slider geometry)"``)."""
    p = Path(path)
    label = f"{what}: " if what else ""
    try:
        st = os.stat(p)
    except FileNotFoundError:
        if os.path.islink(p):
            raise InputError(p, None, f"{label}a symbolic link to a missing file") from None
        raise InputError(p, None, f"{label}file not found") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputError(p, None, f"{label}a symbolic-link loop, not a file") from None
        raise InputError(p, None, f"{label}cannot read file ({exc.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError(p, None, f"{label}is a directory, not a file")
    if not stat.S_ISREG(st.st_mode):
        kind = "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else "not a regular file"
        raise InputError(p, None, f"{label}is {kind}; a regular file is needed")
    if not os.access(p, os.R_OK):
        raise InputError(p, None, f"{label}cannot read file (permission denied)")
    return p


def read_input_text(path: str | Path, what: str = "") -> str:
    """The text of an input file (checked by :func:`check_input_file`).

    A UTF-8 byte-order mark is dropped; bytes that are not UTF-8 become U+FFFD (shown
    escaped in messages)."""
    p = check_input_file(path, what)
    try:
        return p.read_text(encoding="utf-8-sig", errors="replace")
    except OSError as exc:
        raise InputError(p, None, f"cannot read file ({exc.strerror or exc})") from None


class ListDirectedFile:
    """A text file read record by record the way ``READ(unit,*)`` reads it."""

    def __init__(self, path: str | Path, text: str | None = None, name: str | None = None):
        self.path = Path(path)
        self.name = name or self.path.name
        if text is None:
            text = read_input_text(self.path)
        elif text.startswith("\ufeff"):
            text = text[1:]
        self.lines: list[str] = text.splitlines()
        self.pos = 0  # index of the next record (0-based)

    # ------------------------------------------------------------------ helpers
    @property
    def line_no(self) -> int:
        """1-based number of the next record to be read."""
        return self.pos + 1

    def at_end(self) -> bool:
        return self.pos >= len(self.lines)

    def error(self, message: str, line: int | None = None, field: str | None = None) -> InputError:
        return InputError(self.path, line, message, field)

    def peek(self) -> str | None:
        return self.lines[self.pos] if self.pos < len(self.lines) else None

    # ------------------------------------------------------------------ records
    def skip(self, what: str = "header line") -> str:
        """Consume one record (a ``READ`` with an empty list); return its text."""
        if self.pos >= len(self.lines):
            raise self.error(f"missing {what} (end of file)", self.line_no, what)
        text = self.lines[self.pos]
        self.pos += 1
        return text

    def read(self, fields: Sequence[tuple[str, type]] | Sequence[str],
             defaults: Sequence[Any] | None = None) -> list[Any]:
        """Read the listed fields as one list-directed ``READ``.

        ``fields`` is a sequence of ``(name, type)`` with type ``int``, ``float``
        or ``str`` (a bare name means ``float``).  Values may continue on the
        following records; the rest of the last record touched is discarded.
        A ``/`` ends the read: remaining fields take ``defaults`` (or raise if no
        default is given).  A read of zero fields still consumes one record.
        """
        specs = [(f, float) if isinstance(f, str) else tuple(f) for f in fields]
        if not specs:
            self.skip("record")
            return []
        values: list[Any] = []
        self.last_lines: list[int] = []
        k = 0
        while k < len(specs):
            if self.pos >= len(self.lines):
                name = specs[k][0]
                raise self.error(f"missing value for '{name}' (end of file)", self.line_no, name)
            line = self.pos + 1
            tokens, slash = _tokenize_record(self.lines[self.pos])
            self.pos += 1
            for tok in tokens:
                if k >= len(specs):
                    break
                name, typ = specs[k]
                values.append(self._convert(tok, typ, name, line))
                self.last_lines.append(line)
                k += 1
            if slash and k < len(specs):
                for j in range(k, len(specs)):
                    if defaults is None or j >= len(defaults) or defaults[j] is None:
                        raise self.error(f"'/' ends the record before '{specs[j][0]}'", line, specs[j][0])
                    values.append(defaults[j])
                    self.last_lines.append(line)
                k = len(specs)
        return values

    def read_one(self, name: str, typ: type = float):
        return self.read([(name, typ)])[0]

    def read_record_values(self, typ: type = float, name: str = "value") -> list:
        """All values of the next single record (used for free-length rows)."""
        line = self.line_no
        text = self.skip(name)
        tokens, _ = _tokenize_record(text)
        return [self._convert(t, typ, f"{name}[{i + 1}]", line) for i, t in enumerate(tokens)]

    def _convert(self, tok: str, typ: type, name: str, line: int):
        try:
            if typ is int:
                return parse_fortran_int(tok)
            if typ is float:
                return parse_fortran_float(tok)
            return tok
        except ValueError:
            kind = "an integer" if typ is int else "a number"
            raise self.error(f"'{name}' must be {kind}, found {shown(tok)}", line, name) from None


def format_list(values: Iterable[Any]) -> str:
    """Write values on one line the way our writers do (round-trippable)."""
    out = []
    for v in values:
        if isinstance(v, bool):
            out.append(str(int(v)))
        elif isinstance(v, int):
            out.append(str(v))
        elif isinstance(v, float):
            out.append(repr(v) if math.isfinite(v) else ("NaN" if math.isnan(v) else ("Inf" if v > 0 else "-Inf")))
        else:
            out.append(str(v))
    return "  ".join(out)
