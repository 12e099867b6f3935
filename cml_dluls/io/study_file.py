"""The study file (TOML): its keys and values, and the line of every key.

A study file names a run folder (``base``), run options (``profile``, ``switches``,
``time_step``, ``tol``, ``start``, ``tf``, ``metrics_from``), a table
``[parameters]`` (one list of values per parameter) and an optional table
``[threshold]`` (``parameter``, ``low``, ``high``, ``rtol``, ``criterion``)::

    base = "."
    tf = 3.0e-3
    [parameters]
    "shock.pulse_width" = [0.2e-3, 0.5e-3]
    [threshold]
    parameter = "shock.amplitude"
    low = 50.0
    high = 1000.0
    rtol = 0.05
    criterion = "contact"

:func:`read_study_file` returns the parsed tables as a :class:`StudyText`, which
also knows the 1-based line of each key (``tomllib`` gives none: the lines are
found by scanning the text for the table headers and the keys).  Every problem is
an :class:`~cml_dluls.errors.InputError` naming the file and the line.  The meaning
of the keys is checked in :mod:`cml_dluls.studies.definition`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

try:
    import tomllib
except ImportError:                 # Python 3.10
    import tomli as tomllib

from ..errors import InputError

__all__ = ["StudyText", "read_study_file", "parse_study_text"]

_TABLE = re.compile(r"^\s*\[\s*([^\[\]]+?)\s*\]\s*(#.*)?$")
_KEY = re.compile(r"""^\s*("(?:[^"\\]|\\.)*"|'[^']*'|[A-Za-z0-9_\-.]+)\s*=""")
_AT_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")


def _unquote(key: str) -> str:
    if len(key) >= 2 and key[0] == key[-1] and key[0] in "\"'":
        return key[1:-1]
    return key


def _key_lines(text: str) -> dict[tuple[str, str], int]:
    """{(table, key): line} of every ``key = value`` line; table '' is the top level.

    Lines inside multi-line arrays and strings are skipped by tracking the bracket
    depth of the value that is being read."""
    lines: dict[tuple[str, str], int] = {}
    table = ""
    depth = 0
    in_ml = None
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw
        if in_ml:
            if in_ml in line:
                in_ml = None
            continue
        if depth > 0:
            depth += _bracket_balance(line)
            continue
        m = _TABLE.match(line)
        if m:
            table = ".".join(_unquote(p.strip()) for p in m.group(1).split("."))
            continue
        m = _KEY.match(line)
        if not m:
            continue
        key = _unquote(m.group(1))
        lines.setdefault((table, key), n)
        rest = line[m.end():]
        for q in ('"""', "'''"):
            if rest.count(q) == 1:
                in_ml = q
        depth = max(0, _bracket_balance(rest))
    return lines


def _bracket_balance(s: str) -> int:
    """Open minus closed square brackets outside strings and comments."""
    bal, quote = 0, None
    i = 0
    while i < len(s):
        c = s[i]
        if quote:
            if c == "\\" and quote == '"':
                i += 2
                continue
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            break
        elif c == "[":
            bal += 1
        elif c == "]":
            bal -= 1
        i += 1
    return bal


@dataclass
class StudyText:
    """The parsed study file: the top-level keys, the tables, and key lines."""
    path: Path
    top: dict
    tables: dict = field(default_factory=dict)     # table name -> dict (flattened keys)
    lines: dict = field(default_factory=dict)      # (table, key) -> 1-based line

    def line(self, table: str, key: str | None = None) -> int | None:
        """Line of ``key`` in ``table`` ('' = top level); of the table header without a key."""
        if key is None:
            return self.lines.get(("[table]", table))
        return self.lines.get((table, key))

    def error(self, table: str, key: str | None, message: str) -> InputError:
        """An InputError naming the study file and the line of ``key``."""
        return InputError(self.path, self.line(table, key), message, key)


def _flatten(d: dict, prefix: str = "") -> dict:
    """Dotted bare keys (``shock.amplitude = [...]``) read as nested tables, joined back."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def parse_study_text(text: str, path: str | Path = "study.toml") -> StudyText:
    """Parse the text of a study file (see :func:`read_study_file`)."""
    path = Path(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _AT_LINE.search(msg)
        line = int(m.group(1)) if m else getattr(exc, "lineno", None)
        if line is None and "end of document" in msg:
            line = max(1, len(text.rstrip().splitlines()))
        msg = _AT_LINE.sub("", msg).replace("(at end of document)", "(at the end of the file)").strip()
        raise InputError(path, line, f"not valid TOML: {msg}") from None
    lines = _key_lines(text)
    for n, raw in enumerate(text.splitlines(), start=1):
        m = _TABLE.match(raw)
        if m:
            name = ".".join(_unquote(p.strip()) for p in m.group(1).split("."))
            lines.setdefault(("[table]", name), n)
    # a dotted key in a table (parameters: shock.amplitude = ...) is found under its
    # full dotted text by the scan; a table header [parameters.shock] holds the rest
    for (table, key), n in list(lines.items()):
        if "." in table and table != "[table]":
            head, _, sub = table.partition(".")
            lines.setdefault((head, f"{sub}.{key}"), n)
    top, tables = {}, {}
    for k, v in data.items():
        if isinstance(v, dict):
            tables[k] = _flatten(v)
        else:
            top[k] = v
    return StudyText(path=path, top=top, tables=tables, lines=lines)


def read_study_file(path: str | Path) -> StudyText:
    """Read a study file; a missing file or bad TOML is an InputError (file, line)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(p, None, f"cannot read the study file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(p, None, "the study file is not UTF-8 text") from None
    return parse_study_text(text, p)
