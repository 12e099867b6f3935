"""The layout engine: one reader and one writer driven by a layout table per dialect.

A layout is a sequence of items

* :class:`Title` -- a menu title line (v5.1: must start with ``*``);
* :class:`H` -- a header line (6.4: positional, text ignored; v5.1: its
  value names are checked when it names values, docs/file-formats.md §3,
  reading rules);
* :class:`Line` -- one list-directed ``READ`` of the listed fields (values
  may continue on the next records, extra values ignored);
* :class:`Vec` -- an implied-DO list (``xnt(i), i=2,nsx``); a zero-trip list
  still consumes one record;
* :class:`Rows` -- a count-controlled list of rows (count from a preceding
  count field, :attr:`F.count`);
* :class:`When` -- items present only when a condition on the values read so
  far holds (the ``tout`` line);
* :class:`Opt` -- v5.1 optional trailing lines / menus (defaults logged).

:func:`read_layout` runs a layout over a file into a
:class:`~cml_dluls.io.deck.schema.Deck`; :func:`write_layout` is its inverse.
Every problem raises :class:`~cml_dluls.errors.InputError` naming file, line
and field.  Field paths (``grid.nx``, ``luls.toutp[2]``) address the deck
through :func:`get_path` / :func:`set_path`.
"""
from __future__ import annotations

import logging
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from ...errors import InputError, shown
from ..listdirected import ListDirectedFile, _tokenize_record
from .schema import Deck, DeckSource

log = logging.getLogger("cml_dluls.deck")


# =========================================================================== paths
_PATH_TOKEN = re.compile(r"\.?([A-Za-z_]\w*)|\[(\d+)\]")


def _steps(path: str):
    pos, out = 0, []
    while pos < len(path):
        m = _PATH_TOKEN.match(path, pos)
        if not m:
            raise ValueError(f"bad field path {path!r}")
        out.append(m.group(1) if m.group(1) is not None else int(m.group(2)))
        pos = m.end()
    return out


def get_path(obj, path: str):
    """Value at a dotted path (``grid.nx``, ``luls.toutp[2]``)."""
    for s in _steps(path):
        obj = obj[s] if isinstance(s, int) else getattr(obj, s)
    return obj


def set_path(obj, path: str, value) -> None:
    steps = _steps(path)
    for s in steps[:-1]:
        obj = obj[s] if isinstance(s, int) else getattr(obj, s)
    last = steps[-1]
    if isinstance(last, int):
        obj[last] = value
    else:
        setattr(obj, last, value)


# =========================================================================== layout items
@dataclass(frozen=True)
class F:
    """One value of a READ: where it goes in the deck and how it is checked.

    ``path`` is a deck path (or ``@name`` for a dialect scratch value handled by
    the dialect's hooks); ``name`` the variable name used in messages and
    headers.  ``choices`` / ``lo`` / ``hi`` check the value
    (an unknown option value is an InputError naming the line).  ``count``:
    the value is the length of the list at ``path`` (written as ``len``).
    ``to_deck`` / ``from_deck`` convert between the file and the deck units
    (v5.1 gamma vs gamma/2).  ``optional``: the value may be absent from the
    record (record-bound rows only); ``absent`` is then stored.
    """
    path: str
    typ: type = float
    name: str | None = None
    choices: tuple | None = None
    lo: float | None = None
    hi: float | None = None
    count: bool = False
    to_deck: Callable | None = None
    from_deck: Callable | None = None
    optional: bool = False
    absent: Any = None
    plain: bool = False   # write a whole real without exponent (the hub 'dummy' column)

    @property
    def label(self) -> str:
        return self.name or _steps(self.path.lstrip("@"))[-1]


@dataclass(frozen=True)
class Title:
    """A menu title line (v5.1: first non-blank character ``*``; 6.4: any text)."""
    text: str


@dataclass(frozen=True)
class H:
    """A header line; ``names`` are the value names it should carry (v5.1 check)."""
    text: str
    names: tuple = ()


@dataclass(frozen=True)
class Line:
    """One list-directed READ of ``fields``."""
    fields: tuple


@dataclass(frozen=True)
class Vec:
    """Implied-DO list ``(path(i), i=first,n)`` of ``count(deck)`` values."""
    path: str
    typ: type
    name: str
    count: Callable
    lo: float | None = None


@dataclass(frozen=True)
class Rows:
    """``len`` rows (count read earlier by an ``F(path, count=True)``), one READ each.

    ``record_bound``: each row is exactly one record (v5.1 rows with an
    optional trailing value); otherwise a row READ may continue on later records.
    """
    path: str
    row_type: type
    fields: tuple
    record_bound: bool = False


@dataclass(frozen=True)
class When:
    """Items present only when ``cond(deck)`` holds."""
    cond: Callable
    items: tuple


@dataclass(frozen=True)
class Opt:
    """v5.1 optional trailing items; absent when the next record starts a menu or the file ends.

    ``names``: value names that identify the group's header (so that a present
    later group is not taken for this one); ``what`` describes the defaults for
    the run log.
    """
    items: tuple
    names: tuple
    what: str


# =========================================================================== engine
def _norm_name(token: str) -> str:
    """Header token -> value name: lower case, units in parentheses and ``/xl`` dropped."""
    t = re.sub(r"\(.*?\)", "", token.strip().lower())
    t = re.sub(r"\(.*$", "", t)
    if t.endswith("/xl"):
        t = t[:-3]
    return t.strip("[],;:")


def header_tokens(text: str) -> list[str]:
    return [t for t in (_norm_name(x) for x in re.split(r"[\s,]+", text.strip())) if t]


class _Reader:
    """State of one layout read: the file, the deck being filled, counts and lines."""

    def __init__(self, f: ListDirectedFile, deck: Deck, dialect: str, known_names: frozenset,
                 check_headers: bool):
        self.f = f
        self.deck = deck
        self.dialect = dialect
        self.counts: dict[str, int] = {}
        self.scratch: dict[str, Any] = {}
        self.lines: dict[str, int] = {}
        self.known = known_names
        self.check_headers = check_headers
        self.defaults: list[str] = []
        self.headings: dict[str, str] = {}

    # ------------------------------------------------------------------ values
    def error(self, line, field_name, message, heading=None) -> InputError:
        return InputError(self.f.path, line, message, field_name, heading=heading)

    def check_value(self, spec: F, value, line: int, label: str, heading=None):
        try:
            self._check_value(spec, value, line, label)
        except InputError as exc:
            if heading and heading != label:
                exc = self.error(line, label, exc.message, heading)
            raise exc from None

    def _check_value(self, spec: F, value, line: int, label: str):
        if isinstance(value, float) and math.isnan(value):
            # Decision: NaN is a legal Fortran real but never a meaningful run parameter
            raise self.error(line, label, f"'{label}' is NaN")
        if spec.count:
            if value < 0:
                raise self.error(line, label, f"count '{label}' must be >= 0, found {value}")
            left = len(self.f.lines) - self.f.pos
            if value > left:
                raise self.error(line, label, f"count '{label}' = {value} exceeds the {left} lines left in the file")
        if spec.choices is not None and value not in spec.choices:
            allowed = ", ".join(str(c) for c in spec.choices)
            raise self.error(line, label, f"unknown option {label} = {value!r} (allowed: {allowed})")
        if spec.lo is not None and not (value >= spec.lo):
            raise self.error(line, label, f"'{label}' must be >= {spec.lo:g}, found {value!r}")
        if spec.hi is not None and not (value <= spec.hi):
            raise self.error(line, label, f"'{label}' must be <= {spec.hi:g}, found {value!r}")

    def store(self, target, prefix: str, spec: F, value, line: int):
        label = spec.label
        key = (f"len({spec.path})" if spec.count else
               re.sub(r"\[\d+\]\.$", "[*].", prefix) + spec.path)
        heading = self.headings.get(key)
        if heading and prefix:
            row = int(re.search(r"\[(\d+)\]\.$", prefix).group(1)) + 1
            heading += f", row {row}"
        self.check_value(spec, value, line, label, heading)
        if spec.to_deck is not None:
            value = spec.to_deck(value)
        if spec.path.startswith("@"):
            self.scratch[spec.path[1:]] = value
            self.lines["@" + spec.path[1:]] = line
        elif spec.count:
            self.counts[spec.path] = value
            self.lines[f"len({spec.path})"] = line
        else:
            set_path(target, spec.path, value)
            self.lines[prefix + spec.path] = line

    def read_fields(self, specs: Sequence[F], target, prefix: str = ""):
        values = self.f.read([(s.label, s.typ) for s in specs])
        for s, v, ln in zip(specs, values, self.f.last_lines):
            self.store(target, prefix, s, v, ln)

    # ------------------------------------------------------------------ headers
    def header(self, item: H):
        line = self.f.line_no
        text = self.f.skip(f"header line '{item.text}'")
        if not (self.check_headers and item.names):
            return
        toks = header_tokens(text)
        if not toks or toks[0] not in self.known:
            return  # free text
        for k, (tok, expected) in enumerate(zip(toks, item.names)):
            alts = expected if isinstance(expected, tuple) else (expected,)
            if tok not in alts:
                raise self.error(line, alts[0], (
                    f"header names '{tok}' where '{alts[0]}' is expected "
                    f"(expected header: '{item.text}', found: {shown(text.strip())})"))

    def title(self, item: Title):
        line = self.f.line_no
        text = self.f.skip(f"menu title '{item.text}'")
        if self.check_headers and not text.lstrip().startswith("*"):
            raise self.error(line, item.text, (
                f"expected the menu title '{item.text}' (a line starting with '*'), "
                f"found {shown(text.strip())}"))

    # ------------------------------------------------------------------ items
    def run(self, items):
        for item in items:
            if isinstance(item, Title):
                self.title(item)
            elif isinstance(item, H):
                self.header(item)
            elif isinstance(item, Line):
                self.read_fields(item.fields, self.deck)
            elif isinstance(item, Vec):
                self.vec(item)
            elif isinstance(item, Rows):
                self.rows(item)
            elif isinstance(item, When):
                if item.cond(self.deck):
                    self.run(item.items)
            elif isinstance(item, Opt):
                self.optional(item)
            else:  # pragma: no cover - layout bug
                raise TypeError(item)

    def vec(self, item: Vec):
        n = max(int(item.count(self.deck)), 0)
        line = self.f.line_no
        specs = [(f"{item.name}({i + 1 + (1 if item.name in _FROM2 else 0)})", item.typ) for i in range(n)]
        values = self.f.read(specs)
        lines = self.f.last_lines if n else [line]
        for k, (v, ln) in enumerate(zip(values, lines)):
            if isinstance(v, float) and math.isnan(v):
                raise self.error(ln, specs[k][0], f"'{specs[k][0]}' is NaN")
            if item.lo is not None and not (v >= item.lo):
                raise self.error(ln, specs[k][0], f"'{specs[k][0]}' must be >= {item.lo:g}, found {v!r}")
            self.lines[f"{item.path}[{k}]"] = ln
        set_path(self.deck, item.path, list(values))
        self.lines[item.path] = line

    def rows(self, item: Rows):
        n = self.counts.get(item.path, 0)
        out = []
        for k in range(n):
            row = item.row_type()
            prefix = f"{item.path}[{k}]."
            if item.record_bound:
                line = self.f.line_no
                text = self.f.peek()
                ntok = len(_tokenize_record(text)[0]) if text is not None else 0
                required = [s for s in item.fields if not s.optional]
                specs = list(item.fields[:max(len(required), min(ntok, len(item.fields)))])
                self.read_fields(specs, row, prefix)
                for s in item.fields[len(specs):]:
                    set_path(row, s.path, s.absent)
                    self.defaults.append(f"line {line}: '{s.label}' absent, default {s.absent!r}")
            else:
                self.read_fields(item.fields, row, prefix)
            out.append(row)
        set_path(self.deck, item.path, out)

    def optional(self, item: Opt):
        present = False
        if not self.f.at_end():
            first = item.items[0]
            if isinstance(first, Title):
                # an optional menu is present when the next non-blank record is a title line
                present = self._next_nonblank_is_title()
            else:
                text = self.f.peek()
                if text is not None and not text.lstrip().startswith("*"):
                    toks = header_tokens(text)
                    present = not toks or toks[0] not in self.known or toks[0] in item.names
        if present:
            self.run(item.items)
        else:
            self.defaults.append(item.what)
            log.info("%s: optional %s absent: defaults used", self.f.name, item.what)

    def _next_nonblank_is_title(self) -> bool:
        pos = self.f.pos
        while pos < len(self.f.lines) and not self.f.lines[pos].strip():
            pos += 1
        if pos >= len(self.f.lines):
            return False
        self.f.pos = pos  # blank lines before an optional menu are skipped
        return self.f.lines[pos].lstrip().startswith("*")


_FROM2 = {"xnt", "nxt", "ynt", "nyt"}  # implied-DO lists that start at i = 2


def layout_names(items) -> frozenset:
    """Every value name the headers of a layout carry (for the v5.1 free-text test)."""
    out = set()
    for item in items:
        if isinstance(item, H):
            for n in item.names:
                out.update(n if isinstance(n, tuple) else (n,))
        elif isinstance(item, (When, Opt)):
            out |= layout_names(item.items)
    return frozenset(out)


def _heading_tokens(text: str) -> list[str]:
    """The value names of a header line as written, units kept (``viscosity(Ns/m^2)``);
    a parenthesised remark standing alone (``(output DOFs)``) is dropped."""
    text = re.sub(r"(^|\s)\([^)]*\)", " ", text)
    return [t.strip(",;") for t in text.split() if t.strip(",;")]


def pretty_heading(token: str) -> str:
    """``viscosity(Ns/m^2)`` -> ``viscosity (Ns/m^2)``: a header token as a field name."""
    return re.sub(r"^([^(]+)\((.*)\)$", r"\1 (\2)", token)


def field_headings(items) -> dict[str, str]:
    """Each field's name as the layout's header lines write it: ``{path: heading}``.

    A data line takes the names of the header just above it (the last ones when the
    header starts with a title, ``*** Problem definition: xl(m) ...``); row fields are
    keyed ``rows[*].field``, implied-DO lists by their path.  Fields the header does not
    name (``toutp1..4`` holds four) keep their label.
    """
    out: dict[str, str] = {}
    pending: list[str] | None = None

    def walk(items_):
        nonlocal pending
        for item in items_:
            if isinstance(item, H):
                pending = _heading_tokens(item.text)
            elif isinstance(item, Title):
                pending = None
            elif isinstance(item, (Line, Rows)):
                specs = item.fields
                toks = pending or []
                toks = toks[-len(specs):] if len(toks) >= len(specs) else toks
                for k, spec in enumerate(specs):
                    if spec.path.startswith("@"):
                        continue
                    name = (pretty_heading(toks[k]) if k < len(toks) and not (
                        len(toks) < len(specs) and k == len(toks) - 1) else spec.label)
                    key = spec.path if isinstance(item, Line) else f"{item.path}[*].{spec.path}"
                    if spec.count:
                        key = f"len({spec.path})"
                    out[key] = name
                pending = None
            elif isinstance(item, Vec):
                out[item.path] = item.name
                pending = None
            elif isinstance(item, (When, Opt)):
                walk(item.items)

    walk(items)
    return out


def read_layout(path: str | Path, items, dialect: str, check_headers: bool,
                text: str | None = None) -> tuple[Deck, dict]:
    """Run the engine over a file: returns the deck and the dialect's scratch values."""
    f = ListDirectedFile(path, text=text)
    deck = Deck()
    r = _Reader(f, deck, dialect, layout_names(items), check_headers)
    r.headings = field_headings(items)
    r.run(items)
    deck.source = DeckSource(str(path), dialect, r.lines, r.defaults, r.headings)
    return deck, r.scratch


# --------------------------------------------------------------------------- writing
def format_value(v) -> str:
    """A value as written in a deck: integers plain, reals as ``%.6E`` when that is exact.

    Falls back to more digits (shortest exact of %.9E, %.12E, %.16E), so that a
    written deck reads back bit for bit, and stays readable by the legacy
    Fortran (no Python-only spellings; ``Inf`` / ``NaN`` as gfortran reads them).
    """
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if math.isnan(v):
        return "NaN"
    if math.isinf(v):
        return "Inf" if v > 0 else "-Inf"
    for fmt in ("%.6E", "%.9E", "%.12E", "%.16E"):
        s = fmt % v
        if float(s) == v:
            return s
    return repr(v)


def write_layout(deck: Deck, items, scratch: dict | None = None) -> str:
    """The text of a deck written with a layout table (the reader's inverse)."""
    scratch = scratch or {}
    out: list[str] = []

    def value_of(target, spec: F):
        if spec.path.startswith("@"):
            v = scratch[spec.path[1:]]
        elif spec.count:
            v = len(get_path(deck, spec.path))
        else:
            v = get_path(target, spec.path)
        if spec.from_deck is not None:
            v = spec.from_deck(v)
        if spec.typ is int and not isinstance(v, bool):
            v = int(v)
        if spec.plain and isinstance(v, float) and v.is_integer() and abs(v) < 1e15:
            v = int(v)
        return v

    def emit(items_):
        for item in items_:
            if isinstance(item, (Title, H)):
                out.append(item.text)
            elif isinstance(item, Line):
                out.append("  ".join(format_value(value_of(deck, s)) for s in item.fields))
            elif isinstance(item, Vec):
                vals = get_path(deck, item.path)
                n = max(int(item.count(deck)), 0)
                if len(vals) != n:
                    raise ValueError(f"{item.path} has {len(vals)} values, the deck needs {n}")
                out.append("  ".join(format_value(item.typ(v)) for v in vals))
            elif isinstance(item, Rows):
                for row in get_path(deck, item.path):
                    vals = []
                    for s in item.fields:
                        v = value_of(row, s)
                        if s.optional and v is None:
                            break
                        vals.append(format_value(v))
                    out.append("  ".join(vals))
            elif isinstance(item, When):
                if item.cond(deck):
                    emit(item.items)
            elif isinstance(item, Opt):
                emit(item.items)

    emit(items)
    return "\n".join(out) + "\n"

