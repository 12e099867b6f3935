"""Fortran formatted output, edit descriptor by edit descriptor, as gfortran writes it.

The legacy program writes every output file with a ``FORMAT`` statement
(``docs/file-formats.md`` §7.0).  Reproducing its files byte
for byte needs the exact gfortran rendering of:

* ``Ew.d`` and ``Ew.dEe``: ``0.`` followed by ``d`` significant digits, the
  exponent as ``E±dd``; when the exponent needs three digits (|exponent| > 99)
  gfortran drops the letter and writes ``±ddd`` (``0.100000000-100``); beyond
  three digits, or when the field is too narrow, the field is ``*`` filled.
  The optional leading ``0`` is written only when the field has room for it
  (``E15.9`` of a negative number gives ``-.100000000E-06``).  Negative zero
  keeps its sign (``-0.000000000E+00``).  ``NaN`` and ``Infinity`` (``Inf``
  in narrow fields) are right-justified; gfortran prints NaN without a sign.
  The digits are the correctly rounded decimal value of the binary number
  (gfortran formats with ``snprintf("%+-#.*e", d-1, x)`` under the default
  rounding mode; Python's ``%.*e`` is correctly rounded in the same way).
* ``Iw``: right-justified, ``*`` filled when it does not fit.
* ``Fw.d``: fixed point (used on the console only, kept for completeness).
* ``nX``: n blanks, but only when a later character follows on the same
  record: format processing stops at the first data descriptor without data,
  and blanks produced by ``X`` at the end of a record are not written (no
  trailing blanks, ``docs/file-formats.md`` §7.0).
* repeat counts, nested groups, ``/`` and format reversion (when the items
  outlast the format, a new record starts at the last top-level group, with
  its repeat count): this gives the 1010/1500/300/100-value wrapping of the
  field files.

:class:`FortranFormat` parses a format once and caches, per item count, a
*plan* (the text between items and the descriptor of each item), so writing a
row is one string join.  :func:`format_e_array` formats whole columns (the
writers of the field files and the byte-for-byte tests use it).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Iterable, Sequence

import numpy as np

__all__ = [
    "format_e", "format_i", "format_f", "format_e_array", "format_i_array",
    "Descriptor", "FortranFormat", "fortran_format",
]


# ----------------------------------------------------------------------------
# single values
# ----------------------------------------------------------------------------

def _special(x: float, w: int) -> str:
    """NaN / Infinity rendering of gfortran (write_float.def, build_infnan_string)."""
    if x != x:
        return "NaN".rjust(w) if w >= 3 else "*" * w
    neg = x < 0
    if w >= 9 or (w == 8 and not neg):
        s = "-Infinity" if neg else "Infinity"
    elif w >= 4 or (w == 3 and not neg):
        s = "-Inf" if neg else "Inf"
    else:
        return "*" * w
    return s.rjust(w)


def _exponent_text(exp: int, e: int | None) -> str | None:
    """Exponent field of Ew.d (e is None) or Ew.dEe; None if it cannot be written."""
    if e is None:
        if -99 <= exp <= 99:
            return "E%+03d" % exp
        if -999 <= exp <= 999:
            return "%+04d" % exp
        return None
    if abs(exp) >= 10 ** e:
        return None
    return "E" + ("-" if exp < 0 else "+") + str(abs(exp)).zfill(e)


def format_e(x: float, w: int, d: int, e: int | None = None) -> str:
    """One value with ``Ew.d`` (or ``Ew.dEe``), exactly as gfortran writes it."""
    x = float(x)
    if not math.isfinite(x):
        return _special(x, w)
    neg = math.copysign(1.0, x) < 0.0
    if x == 0.0:
        digits = "0" * d
        exp = 0
    elif d == 0:
        # Ew.0: no significant digit after the point; gfortran rounds to one
        # digit and shows only the exponent ("0.E+01").  Not used by the
        # legacy formats; handled for completeness.
        s = "%.0e" % abs(x)
        digits = ""
        exp = int(s[2:]) + 1
    else:
        s = "%.*e" % (d - 1, abs(x))
        digits = s[0] + s[2:d + 1]
        exp = int(s[d + 2:]) + 1
    et = _exponent_text(exp, e)
    if et is None:
        return "*" * w
    body = "." + digits + et
    sign = "-" if neg else ""
    n = len(sign) + len(body)
    if n > w:
        return "*" * w
    if n == w:
        return sign + body
    return " " * (w - n - 1) + sign + "0" + body


def format_i(n: int, w: int, m: int | None = None) -> str:
    """One integer with ``Iw`` (or ``Iw.m``)."""
    n = int(n)
    s = str(abs(n))
    if m is not None:
        s = s.zfill(m)
        if m == 0 and n == 0:
            s = ""
    if n < 0:
        s = "-" + s
    if len(s) > w:
        return "*" * w
    return s.rjust(w)


def format_f(x: float, w: int, d: int) -> str:
    """One value with ``Fw.d`` (gfortran: leading zero only when there is room)."""
    x = float(x)
    if not math.isfinite(x):
        return _special(x, w)
    neg = math.copysign(1.0, x) < 0.0
    s = "%.*f" % (d, abs(x))
    # gfortran keeps the minus sign of a negative value, even one that
    # rounds to zero (-0.0001 with F6.2 gives " -0.00")
    sign = "-" if neg else ""
    if s.startswith("0.") and len(sign) + len(s) > w:
        s = s[1:]
    out = sign + s
    if len(out) > w:
        return "*" * w
    return out.rjust(w)


# ----------------------------------------------------------------------------
# whole columns
# ----------------------------------------------------------------------------

def format_e_array(values: Iterable[float] | np.ndarray, w: int, d: int,
                   e: int | None = None) -> list[str]:
    """Format many values with ``Ew.d``; same result as :func:`format_e` on each.

    The common case (finite values, two-digit exponents, room for sign and
    leading zero) goes through one ``%``-format per value and string slicing;
    everything else falls back to :func:`format_e`.
    """
    arr = np.asarray(values, dtype=float).ravel()
    if arr.size == 0:
        return []
    if d < 1:
        return [format_e(v, w, d, e) for v in arr.tolist()]
    a = np.abs(arr)
    need = d + 6  # "0." + d digits + "E+dd", without the sign position
    if e is not None or w < need + 1:
        return [format_e(v, w, d, e) for v in arr.tolist()]
    # fast path: finite, non-zero, exponent surely two-digit after rounding
    fast_ok = np.isfinite(arr) & (a > 1e-98) & (a < 1e98)
    pad = " " * (w - need - 1)
    dm1 = d - 1
    out: list[str] = []
    for v, av, ng, ok in zip(arr.tolist(), a.tolist(), np.signbit(arr).tolist(),
                             fast_ok.tolist()):
        if ok:
            s = "%.*e" % (dm1, av)
            out.append(pad + ("-0." if ng else " 0.") + s[0] + s[2:d + 1]
                       + "E%+03d" % (int(s[d + 2:]) + 1))
        else:
            out.append(format_e(v, w, d, e))
    return out


def format_i_array(values: Iterable[int] | np.ndarray, w: int) -> list[str]:
    """Format many integers with ``Iw``."""
    return [format_i(int(v), w) for v in np.asarray(values).ravel().tolist()]


# ----------------------------------------------------------------------------
# format statements
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Descriptor:
    """One data edit descriptor: kind 'E', 'I' or 'F', width, digits, exponent digits."""
    kind: str
    w: int
    d: int = 0
    e: int | None = None

    def __call__(self, value) -> str:
        if self.kind == "E":
            return format_e(value, self.w, self.d, self.e)
        if self.kind == "I":
            return format_i(value, self.w)
        if self.kind == "F":
            return format_f(value, self.w, self.d)
        raise ValueError(self.kind)

    def column(self, values) -> list[str]:
        if self.kind == "E":
            return format_e_array(values, self.w, self.d, self.e)
        if self.kind == "I":
            return format_i_array(values, self.w)
        return [self(v) for v in np.asarray(values).ravel().tolist()]


# parsed format items: ("data", Descriptor) | ("x", n) | ("lit", text) | ("slash",)
# | ("group", repeat, [items])

_TOKEN = re.compile(
    r"""\s*(?:
        (?P<open>(?P<rep>\d+)?\s*\()
      | (?P<close>\))
      | (?P<comma>,)
      | (?P<slash>/)
      | (?P<x>(?P<xn>\d+)?\s*[xX])
      | (?P<lit>'(?:[^']|'')*'|"(?:[^"]|"")*")
      | (?P<data>(?P<drep>\d+)?\s*(?P<dk>[EeIiFfDd])\s*(?P<dw>\d+)(?:\.(?P<dd>\d+))?(?:[Ee](?P<de>\d+))?)
    )""", re.VERBOSE)


def _parse(spec: str) -> list:
    s = spec.strip()
    pos = 0
    stack: list[list] = [[]]
    reps: list[int] = []
    while pos < len(s):
        m = _TOKEN.match(s, pos)
        if not m or m.end() == pos:
            if s[pos:].strip() == "":
                break
            raise ValueError(f"unsupported Fortran format near {s[pos:]!r} in {spec!r}")
        pos = m.end()
        if m.group("open"):
            reps.append(int(m.group("rep") or 1))
            stack.append([])
        elif m.group("close"):
            items = stack.pop()
            stack[-1].append(("group", reps.pop(), items))
        elif m.group("comma"):
            continue
        elif m.group("slash"):
            stack[-1].append(("slash",))
        elif m.group("x"):
            stack[-1].append(("x", int(m.group("xn") or 1)))
        elif m.group("lit"):
            q = m.group("lit")
            stack[-1].append(("lit", q[1:-1].replace(q[0] * 2, q[0])))
        else:
            kind = m.group("dk").upper()
            if kind == "D":
                kind = "E"
            de = m.group("de")
            desc = Descriptor(kind, int(m.group("dw")), int(m.group("dd") or 0),
                              int(de) if de else None)
            for _ in range(int(m.group("drep") or 1)):
                stack[-1].append(("data", desc))
    if len(stack) != 1 or reps:
        raise ValueError(f"unbalanced parentheses in Fortran format {spec!r}")
    top = stack[0]
    # the outer parentheses of the statement are the top-level group
    if len(top) == 1 and top[0][0] == "group" and top[0][1] == 1:
        top = top[0][2]
    return top


def _flatten(items: list, out: list) -> None:
    for it in items:
        if it[0] == "group":
            for _ in range(it[1]):
                _flatten(it[2], out)
        else:
            out.append(it)


@dataclass(frozen=True)
class _Plan:
    """How ``n`` items are written: text before each item, its descriptor, ending."""
    before: tuple[str, ...]
    descs: tuple[Descriptor, ...]
    end: str  # text after the last item (literals up to the next data descriptor)


class FortranFormat:
    """A parsed Fortran ``FORMAT`` specification (output only).

    ``FortranFormat("(E16.9,9(3X,E16.9))").write([t, a, b])`` returns the text
    of the records written by one ``WRITE`` statement, records separated by
    ``"\\n"`` and without a final newline.
    """

    def __init__(self, spec: str):
        self.spec = spec
        self._items = _parse(spec)
        flat: list = []
        _flatten(self._items, flat)
        self._flat = flat
        if not any(it[0] == "data" for it in flat):
            raise ValueError(f"format without data descriptors: {spec!r}")
        # reversion point: the last top-level group (with its repeat count),
        # or the whole format when there is none.
        last_group = None
        for k, it in enumerate(self._items):
            if it[0] == "group":
                last_group = k
        if last_group is None:
            self._rev: list = flat
        else:
            rev: list = []
            _flatten(self._items[last_group:], rev)
            self._rev = rev
        self._plans: dict[int, _Plan] = {}
        self._fast: dict[int, object] = {}

    # -- planning -----------------------------------------------------------
    def plan(self, n: int) -> _Plan:
        """Text layout for a ``WRITE`` of ``n`` items (cached)."""
        p = self._plans.get(n)
        if p is not None:
            return p
        before: list[str] = []
        descs: list[Descriptor] = []
        buf: list[str] = []     # characters of the current record since the last item
        pending = 0             # blanks from X not yet materialised
        count = 0

        def flush_text(text: str) -> None:
            nonlocal pending
            buf.append(" " * pending + text)
            pending = 0

        seq = self._flat
        idx = 0
        while True:
            if idx >= len(seq):
                if count >= n:
                    break
                # reversion: new record, restart at the reversion point
                pending = 0
                buf.append("\n")
                seq = self._rev
                idx = 0
                continue
            it = seq[idx]
            idx += 1
            kind = it[0]
            if kind == "data":
                if count >= n:
                    break
                before.append("".join(buf) + " " * pending)
                buf = []
                pending = 0
                descs.append(it[1])
                count += 1
            elif kind == "x":
                pending += it[1]
            elif kind == "lit":
                flush_text(it[1])
            elif kind == "slash":
                pending = 0
                buf.append("\n")
        p = _Plan(tuple(before), tuple(descs), "".join(buf))
        self._plans[n] = p
        return p

    # -- writing ------------------------------------------------------------
    def write(self, values: Sequence) -> str:
        """Text of one ``WRITE`` of ``values`` (records joined by newlines)."""
        n = len(values)
        fast = self._fast.get(n)
        if fast is None:
            fast = self._fast[n] = _make_fast_writer(self.plan(n))
        return fast(values)

    def write_rows(self, rows: np.ndarray | Sequence[Sequence]) -> list[str]:
        """:meth:`write` for many rows of equal length (one string per row)."""
        lst = rows.tolist() if isinstance(rows, np.ndarray) else [list(r) for r in rows]
        if not lst:
            return []
        n = len(lst[0])
        fast = self._fast.get(n)
        if fast is None:
            fast = self._fast[n] = _make_fast_writer(self.plan(n))
        out = []
        for r in lst:
            if len(r) != n:
                raise ValueError("write_rows needs rows of equal length")
            out.append(fast(r))
        return out


# exponent text of Python's "%.{d-1}e" -> exponent of the 0.ddd form (two digits)
_EXP_MAP = {("e%+03d" % k): ("E%+03d" % (k + 1)) for k in range(-99, 99)}


def _fast_ok(dsc: Descriptor) -> bool:
    """An E item the fast path writes: two-digit exponent form with room for the sign
    and the leading zero."""
    return dsc.kind == "E" and dsc.e is None and dsc.d >= 1 and dsc.w >= dsc.d + 7


def _make_fast_writer(plan: _Plan):
    """A row writer for ``plan``: one ``%``-format call for all E items of the row.

    Values the fast path cannot render (NaN, Infinity, three-digit exponents, narrow
    fields) go through :func:`format_e`, so the output is the same as item-by-item
    formatting (zero included: ``0.000E+00`` with the sign of the zero).
    """
    descs = plan.descs
    e_idx = [i for i, dsc in enumerate(descs) if _fast_ok(dsc)]
    if not e_idx:
        return _slow_writer(plan)
    if len({(descs[i].w, descs[i].d) for i in e_idx}) == 1:
        return _uniform_writer(plan, e_idx)
    return _mixed_writer(plan, e_idx)


def _slow_writer(plan: _Plan):
    before, descs, end = plan.before, plan.descs, plan.end

    def slow(values):
        parts: list[str] = []
        for b, dsc, v in zip(before, descs, values):
            parts.append(b)
            parts.append(dsc(v))
        parts.append(end)
        return "".join(parts)
    return slow


def _uniform_writer(plan: _Plan, e_idx: list):
    """Fast E items of one width and digit count: each ``%+.{d-1}e`` text ``sD.DDDesXX``
    maps to the field with a sign-indexed lead (blanks, sign, ``0.``), the digits and
    the shifted exponent; a zero is ``0.000E+00`` with its sign."""
    descs, before, end = plan.descs, plan.before, plan.end
    w, d = descs[e_idx[0]].w, descs[e_idx[0]].d
    pad = " " * (w - d - 7)
    lead = {"+": pad + " 0.", "-": pad + "-0."}
    zero = {"+": pad + " 0." + "0" * d + "E+00", "-": pad + "-0." + "0" * d + "E+00"}
    spec = "|".join(["%%+.%de" % (d - 1)] * len(e_idx))
    k = d + 2                   # start of the exponent ("e-07") in the %e text
    exp_map = _EXP_MAP
    n = len(descs)
    all_e = len(e_idx) == n
    seps = set(before[1:])
    # the row is sep.join(items) when every item is a fast E item after one separator
    sep = seps.pop() if all_e and before[0] == "" and len(seps) == 1 else None
    if all_e and n == 1 and before[0] == "":
        sep = ""
    others = [(i, descs[i]) for i in range(n) if i not in set(e_idx)]
    getter = (lambda values: tuple(map(float, values))) if all_e else \
        (lambda values: tuple([float(values[i]) for i in e_idx]))
    exact = _items_exact(descs, e_idx)

    def fast(values):
        try:
            parts = (spec % getter(values)).split("|")
            txt = [zero[p[0]] if p[1] == "0" else lead[p[0]] + p[1] + p[3:k] + exp_map[p[k:]]
                   for p in parts]
        except (TypeError, ValueError, KeyError):
            txt = exact(values)
        if sep is not None:
            return sep.join(txt) + end
        if others:
            full = [""] * n
            for i, t in zip(e_idx, txt):
                full[i] = t
            for i, dsc in others:
                full[i] = dsc(values[i])
            txt = full
        return "".join([b + t for b, t in zip(before, txt)]) + end
    return fast


def _items_exact(descs, e_idx):
    """The texts of the items ``e_idx`` one by one with :func:`format_e`."""
    info = [(i, descs[i].w, descs[i].d) for i in e_idx]

    def exact(values):
        return [format_e(values[i], w, d) for i, w, d in info]
    return exact


def _mixed_writer(plan: _Plan, e_idx: list):
    """Fast E items of several widths or digit counts, each with its own ``%`` item."""
    descs, before, end = plan.descs, plan.before, plan.end
    spec = "|".join("%%.%de" % (descs[i].d - 1) for i in e_idx)
    info = [(i, descs[i].w, descs[i].d, " " * (descs[i].w - descs[i].d - 7), "0" * descs[i].d)
            for i in e_idx]
    fast_set = set(e_idx)
    others = [(i, descs[i]) for i in range(len(descs)) if i not in fast_set]
    exp_map = _EXP_MAP

    def fast(values):
        txt = [""] * len(descs)
        try:
            parts = (spec % tuple([float(values[i]) for i in e_idx])).split("|")
        except (TypeError, ValueError):
            parts = None
        if parts is None:
            for i, w, d, pad, zeros in info:
                txt[i] = format_e(values[i], w, d)
        else:
            for (i, w, d, pad, zeros), p in zip(info, parts):
                if p[0] == "-":
                    sign = "-"
                    p = p[1:]
                else:
                    sign = " "
                c = p[0]
                if c == "0":
                    txt[i] = pad + sign + "0." + zeros + "E+00"
                    continue
                ex = exp_map.get(p[d + 1:]) if c != "n" and c != "i" else None
                if ex is None:
                    txt[i] = format_e(values[i], w, d)
                else:
                    txt[i] = pad + sign + "0." + c + p[2:d + 1] + ex
        for i, dsc in others:
            txt[i] = dsc(values[i])
        return "".join([b + t for b, t in zip(before, txt)]) + end
    return fast


@lru_cache(maxsize=256)
def fortran_format(spec: str) -> FortranFormat:
    """Cached :class:`FortranFormat` for a format string."""
    return FortranFormat(spec)
