"""Column-by-column comparison of legacy output files (``cml-dluls compare``, ``docs/cli.md``).

Rules (``docs/cli.md``, the ``compare`` row):

* rows are joined on the time column: a result row and a reference row are
  the same row when their times differ by less than a tenth of the smallest
  time step.  The files of the write-schedule groups A-D
  (``docs/file-formats.md`` §7.0) have different row counts when fine stepping
  occurred (group B writes every fine sub-step, group A one row per coarse
  interval; only group A/C/D have a t = 0 row), so rows are never paired by
  position.  "The smallest step" is the smallest positive time difference
  between consecutive rows over *all* time-history files compared, in both
  directories, i.e. the fine sub-step when any fine stepping occurred;
* the relative deviation of a column is ``max|a - b| / max|b|`` over the
  compared rows (a = result, b = reference);
* a column that is identically zero in the reference (over the compared
  rows) is judged by its absolute deviation ``max|a - b|`` against ``atol``;
  so is a column whose reference never exceeds ``atol`` in magnitude
  (a closed dimple's spacing in cestatii.dat is round-off of order 1e-15 mm:
  its relative deviation is meaningless, and "zero within atol" is what the
  user asked atol to mean);
* ``until``: only rows with reference time t <= until are compared;
* the last line printed is ``max relative deviation X in FILE column N``.

Where ``docs/cli.md`` is silent:

* column 1 (t) is the join key and is not compared; columns are numbered
  1-based as in ``docs/file-formats.md`` §7.1;
* NaN in a reference: a NaN matches a NaN (that entry is equal and left out
  of the maxima); a NaN on one side only, or infinities that differ, make the
  column's deviation infinite (outside any tolerance).  The maxima are taken
  over the finite pairs.  The report names a column's NaN/Inf values: how
  many on each side, from which time;
* a short last line of a time-history file (a run stopped while writing it)
  is left out, and the report says so;
* a file is outside tolerance, besides its columns, when it is missing from
  the result, has a different column count, has no row in common with the
  reference, or ends before the reference does (its last time is more than
  the join tolerance before the last compared reference time: a truncated
  result must not pass).  Reference rows with no partner otherwise (fine
  sub-steps taken at other times) are counted and reported, not failed;
* field files (x, y, topog, presf_*, ...; no time column) are compared only
  when named with ``--files``, element by element (same shape required);
* defaults: rtol 1e-6, atol 1e-12 (in the column's own unit: 1e-12 m, N,
  rad... is negligible for every quantity of these files).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .errors import InputError
from .io.outputs import FIELD_FILES, TIME_HISTORY_ORDER
from .io.results import detect_dialect, read_time_history
from .io.tables import read_lines_tokens, read_table

__all__ = ["ColumnDeviation", "FileComparison", "Comparison", "join_on_time",
           "column_deviation", "compare_tables", "compare_dirs", "report_lines",
           "DEFAULT_RTOL", "DEFAULT_ATOL"]

DEFAULT_RTOL = 1e-6
DEFAULT_ATOL = 1e-12


@dataclass
class ColumnDeviation:
    """Deviation of one column."""
    file: str
    column: int            # 1-based, as in docs/file-formats.md §7.1
    name: str
    kind: str              # "relative" or "absolute" (reference identically zero)
    deviation: float
    tolerance: float
    rows: int
    nonfinite: str = ""    # where NaN/Inf values are, on each side ("" when none)

    @property
    def ok(self) -> bool:
        return self.deviation <= self.tolerance


@dataclass
class FileComparison:
    """Comparison of one file."""
    file: str
    columns: list[ColumnDeviation] = field(default_factory=list)
    problem: str | None = None     # a file-level failure (missing, shape, truncated ...)
    matched: int = 0
    reference_rows: int = 0
    result_rows: int = 0
    unmatched_reference: int = 0
    notes: list[str] = field(default_factory=list)   # e.g. a partial last line left out

    @property
    def ok(self) -> bool:
        return self.problem is None and all(c.ok for c in self.columns)


@dataclass
class Comparison:
    """Comparison of two result directories."""
    files: list[FileComparison]
    rtol: float
    atol: float
    until: float | None = None
    join_tolerance: float = 0.0

    @property
    def ok(self) -> bool:
        return all(f.ok for f in self.files)

    @property
    def max_relative(self) -> ColumnDeviation | None:
        best = None
        for f in self.files:
            for c in f.columns:
                if c.kind == "relative" and (best is None or _gt(c.deviation, best.deviation)):
                    best = c
        return best

    @property
    def first_failure(self) -> tuple[FileComparison, ColumnDeviation | None] | None:
        for f in self.files:
            if f.problem is not None:
                return f, None
            for c in f.columns:
                if not c.ok:
                    return f, c
        return None


def _gt(a: float, b: float) -> bool:
    return (a > b) or (math.isnan(a) and not math.isnan(b))


# ----------------------------------------------------------------------------
# pieces
# ----------------------------------------------------------------------------

def smallest_step(*time_columns: np.ndarray) -> float:
    """Smallest positive difference between consecutive times (inf when none)."""
    best = math.inf
    for t in time_columns:
        t = np.asarray(t, dtype=float)
        t = t[np.isfinite(t)]
        if t.size > 1:
            d = np.diff(t)
            d = d[d > 0]
            if d.size:
                best = min(best, float(d.min()))
    return best


def join_on_time(t_result: np.ndarray, t_reference: np.ndarray, tol: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (i_result, i_reference) of rows whose times differ by less than ``tol``.

    Each row is used at most once; for every reference row the nearest result
    row is taken.  Rows with non-finite times are never joined.
    """
    ta = np.asarray(t_result, dtype=float)
    tb = np.asarray(t_reference, dtype=float)
    if ta.size == 0 or tb.size == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    order = np.argsort(ta, kind="stable")
    ts = ta[order]
    pos = np.searchsorted(ts, tb)
    lo = np.clip(pos - 1, 0, ts.size - 1)
    hi = np.clip(pos, 0, ts.size - 1)
    dlo = np.abs(ts[lo] - tb)
    dhi = np.abs(ts[hi] - tb)
    pick = np.where(dhi < dlo, hi, lo)
    dist = np.minimum(dlo, dhi)
    ok = np.isfinite(tb) & np.isfinite(dist) & ((dist < tol) | (dist == 0))
    ib = np.nonzero(ok)[0]
    ia = order[pick[ok]]
    # one-to-one: keep the first reference row that claims a result row
    _, first = np.unique(ia, return_index=True)
    first.sort()
    return ia[first], ib[first]


def column_deviation(a: np.ndarray, b: np.ndarray, atol: float = 0.0) -> tuple[str, float]:
    """(kind, deviation) of a result column ``a`` against a reference column ``b``.

    kind "relative": max|a-b| / max|b|; kind "absolute": the reference is
    zero within ``atol`` (max|b| <= atol; identically zero for atol = 0),
    deviation max|a-b|.  NaN matches NaN; a non-finite
    value on one side only (or different infinities) gives ``inf``.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    fa, fb = np.isfinite(a), np.isfinite(b)
    both = fa & fb
    # non-finite entries must agree exactly (NaN with NaN, +inf with +inf)
    mismatch = (fa != fb) | (~fa & ~fb & ~((np.isnan(a) & np.isnan(b)) | (a == b)))
    scale = float(np.max(np.abs(b[both]))) if both.any() else 0.0
    diff = float(np.max(np.abs(a[both] - b[both]))) if both.any() else 0.0
    relative = scale > atol and scale > 0
    kind = "relative" if relative else "absolute"
    if mismatch.any():
        return kind, math.inf
    return kind, (diff / scale if relative else diff)


def compare_tables(name: str, result: np.ndarray, reference: np.ndarray, rtol: float,
                   atol: float, tol: float | None = None, until: float | None = None,
                   column_names: Sequence[str] | None = None, has_time: bool = True
                   ) -> FileComparison:
    """Compare two tables of one file (rows joined on column 1 when ``has_time``)."""
    fc = FileComparison(name, reference_rows=reference.shape[0], result_rows=result.shape[0])
    if result.shape[0] and reference.shape[0] and result.shape[1] != reference.shape[1]:
        fc.problem = (f"column count differs: {result.shape[1]} in the result, "
                      f"{reference.shape[1]} in the reference")
        return fc
    ncol = reference.shape[1] if reference.shape[0] else result.shape[1]
    if has_time:
        ref = reference
        if until is not None:
            ref = ref[ref[:, 0] <= until + 1e-9 * abs(until)] if ref.shape[0] else ref
        fc.reference_rows = ref.shape[0]
        if ref.shape[0] == 0:
            if reference.shape[0] == 0 and result.shape[0] > 0 and until is None:
                fc.problem = "the reference is empty but the result is not"
            return fc
        if tol is None:
            step = smallest_step(result[:, 0] if result.shape[0] else np.zeros(0), reference[:, 0])
            tol = 0.1 * step if math.isfinite(step) else 0.0
        ia, ib = join_on_time(result[:, 0] if result.shape[0] else np.zeros(0), ref[:, 0], tol)
        fc.matched = ia.size
        fc.unmatched_reference = ref.shape[0] - ib.size
        if ia.size == 0:
            fc.problem = "no rows in common (times do not match)"
            return fc
        last_ref = float(np.nanmax(ref[:, 0]))
        last_res = float(np.nanmax(result[:, 0]))
        if last_res < last_ref - tol:
            fc.problem = (f"the result ends at t = {last_res:.9g} s, before the reference "
                          f"(t = {last_ref:.9g} s)")
        A, B = result[ia], ref[ib]
        first_col = 1
    else:
        if result.shape != reference.shape:
            fc.problem = f"shape differs: {result.shape} in the result, {reference.shape} in the reference"
            return fc
        A, B = result, reference
        fc.matched = A.shape[0]
        first_col = 0
    for j in range(first_col, ncol):
        kind, dev = column_deviation(A[:, j], B[:, j], atol)
        cname = column_names[j] if column_names is not None and j < len(column_names) else ""
        fc.columns.append(ColumnDeviation(name, j + 1, cname, kind, dev,
                                          rtol if kind == "relative" else atol, A.shape[0],
                                          _nonfinite_note(A, B, j, has_time)))
    return fc


def _nonfinite_note(A: np.ndarray, B: np.ndarray, j: int, has_time: bool) -> str:
    """Where column ``j`` of the compared rows holds NaN/Inf, in the result and the reference."""
    parts = []
    for side, X in (("result", A), ("reference", B)):
        bad = np.flatnonzero(~np.isfinite(X[:, j]))
        if bad.size:
            i = int(bad[0])
            where = f"t = {X[i, 0]:.9g} s" if has_time else f"row {i + 1}"
            kinds = "NaN" if np.isnan(X[bad, j]).all() else "NaN/Inf"
            parts.append(f"{bad.size} {kinds} in the {side} from {where}")
    return "; ".join(parts)


def partial_last_line(path: Path) -> int | None:
    """Line number of a short last row of a table file (the half-written line of a run
    stopped while writing), which the time-history reader leaves out; None otherwise."""
    toks, lines = read_lines_tokens(path)
    if len(toks) > 1 and len(toks[-1]) < max(len(r) for r in toks):
        return lines[-1]
    return None


# ----------------------------------------------------------------------------
# directories
# ----------------------------------------------------------------------------

def _stem(name: str) -> str:
    return name[:-4] if name.endswith(".dat") else name


def compare_dirs(result_dir: str | os.PathLike, reference_dir: str | os.PathLike,
                 rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
                 files: Iterable[str] | None = None, until: float | None = None) -> Comparison:
    """Compare the legacy output files of ``result_dir`` with those of ``reference_dir``.

    By default every known time-history file present in the reference is
    compared (catalogue order); ``files`` names the files to compare instead
    (time histories or field files).  Input problems (missing directory, a
    named file missing from the reference, unreadable tables) raise
    ``InputError``.
    """
    rdir, fdir = Path(result_dir), Path(reference_dir)
    for d in (rdir, fdir):
        if not d.is_dir():
            raise InputError(d, None, "directory not found")
    if files is None:
        stems = [s for s in TIME_HISTORY_ORDER if (fdir / f"{s}.dat").is_file()]
        if not stems:
            raise InputError(fdir, None, "no legacy time-history output files in the reference directory")
    else:
        stems = []
        for f in files:
            s = _stem(Path(f).name)
            if not (fdir / f"{s}.dat").is_file():
                raise InputError(fdir / f"{s}.dat", None, "file not found in the reference directory")
            stems.append(s)
    ref_dialect = detect_dialect(fdir)
    res_dialect = detect_dialect(rdir)
    loaded: list[tuple[str, np.ndarray | None, np.ndarray, tuple[str, ...] | None, bool]] = []
    notes: dict[str, list[str]] = {}
    for s in stems:
        has_time = s not in FIELD_FILES
        rp = rdir / f"{s}.dat"
        if has_time and s in TIME_HISTORY_ORDER and s != "disk_intf":
            for side, p in (("reference", fdir / f"{s}.dat"), ("result", rp)):
                line = partial_last_line(p) if p.is_file() else None
                if line is not None:
                    notes.setdefault(s, []).append(f"the {side}'s last line {line} is partial, "
                                                   "left out")
        if has_time and s in TIME_HISTORY_ORDER:
            ref_t = read_time_history(fdir / f"{s}.dat", ref_dialect)
            ref, names = ref_t.data, ref_t.columns
        else:
            ref = read_table(fdir / f"{s}.dat", allow_empty=True)
            names = None
        res = None
        if rp.is_file():
            if has_time and s in TIME_HISTORY_ORDER:
                try:
                    res = read_time_history(rp, res_dialect).data
                except InputError:
                    # a result whose width matches no layout is still compared
                    # (and reported as a column-count difference)
                    res = read_table(rp, allow_empty=True, drop_partial_last=True)
            else:
                res = read_table(rp, allow_empty=True)
        loaded.append((s, res, ref, names, has_time))
    # join tolerance: a tenth of the smallest step over every time history
    cols = []
    for s, res, ref, _, has_time in loaded:
        if has_time:
            if ref.shape[0]:
                cols.append(ref[:, 0])
            if res is not None and res.shape[0]:
                cols.append(res[:, 0])
    step = smallest_step(*cols)
    tol = 0.1 * step if math.isfinite(step) else 0.0
    out: list[FileComparison] = []
    for s, res, ref, names, has_time in loaded:
        fname = f"{s}.dat"
        if res is None:
            out.append(FileComparison(fname, problem="missing in the result directory",
                                      reference_rows=ref.shape[0], notes=notes.get(s, [])))
            continue
        fc = compare_tables(fname, res, ref, rtol, atol, tol, until, names, has_time)
        fc.notes = notes.get(s, [])
        out.append(fc)
    return Comparison(out, rtol, atol, until, tol)


# ----------------------------------------------------------------------------
# report
# ----------------------------------------------------------------------------

def _num(x: float) -> str:
    if x == 0:
        return "0"
    return f"{x:.6g}"


def report_lines(cmp: Comparison) -> list[str]:
    """The text ``cml-dluls compare`` prints; the last line is the max relative deviation."""
    lines: list[str] = []
    for f in cmp.files:
        head = f"{f.file}: {f.matched} rows compared"
        if f.unmatched_reference:
            head += f", {f.unmatched_reference} reference rows without a partner"
        for n in f.notes:
            head += f"; {n}"
        if f.problem:
            head += f"; FAIL: {f.problem}"
        lines.append(head)
        for c in f.columns:
            label = f"{c.file} column {c.column}" + (f" ({c.name})" if c.name else "")
            verdict = "ok" if c.ok else "FAIL"
            if c.nonfinite:
                verdict += f" ({c.nonfinite})"
            if c.kind == "relative":
                lines.append(f"  {label}: relative deviation {_num(c.deviation)} "
                             f"(rtol {_num(c.tolerance)}) {verdict}")
            else:
                lines.append(f"  {label}: reference identically zero, absolute deviation "
                             f"{_num(c.deviation)} (atol {_num(c.tolerance)}) {verdict}")
    ff = cmp.first_failure
    if ff is not None:
        f, c = ff
        if c is None:
            lines.append(f"first difference outside tolerance: {f.file} ({f.problem})")
        else:
            what = "relative" if c.kind == "relative" else "absolute"
            lines.append(f"first difference outside tolerance: {c.file} column {c.column}"
                         + (f" ({c.name})" if c.name else "")
                         + f", {what} deviation {_num(c.deviation)}")
    else:
        lines.append("all compared files within tolerance")
    best = cmp.max_relative
    if best is None:
        first = next((f.file for f in cmp.files), "-")
        lines.append(f"max relative deviation 0 in {first} column 2")
    else:
        lines.append(f"max relative deviation {_num(best.deviation)} in {best.file} column {best.column}")
    return lines
