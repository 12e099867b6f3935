"""Documented matrix exports that ``fileproc --format`` accepts.

``docs/file-formats.md`` §8.6: each export gives matrix
file(s), a DOF map (row -> node, DOF) and node coordinates.  Readers here
return full square numpy matrices (symmetric storage mirrored) and, where the
format carries them, the row labels; the DOF map and node tables are read by
:func:`read_dofmap` and the node readers of :mod:`cml_dluls.io.ansys`.

* Harwell-Boeing (``HBMAT``; ``scipy.io.hb_write``): our own reader driven by
  the header's Fortran formats, because fields may abut and
  ``scipy.io.hb_read`` rejects the RHS section ANSYS writes by default (§8.6.1).
* Matrix Market (APDL Math ``*EXPORT,,MMF`` and others): ``scipy.io.mmread``
  (§8.6.2).
* NASTRAN DMIG punch, small, large (``DMIG*``) or free field (§8.6.3).
* Abaqus/CalculiX matrix input: ``row node, row dof, col node, col dof, value``
  (§8.6.4).

Every problem raises :class:`~cml_dluls.errors.InputError` naming the file and line.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, log
from .ansys import LABEL_TYPES, TYPE_LABELS


def _read_text(path: Path) -> str:
    try:
        return path.read_bytes().decode("latin-1", errors="replace")
    except FileNotFoundError:
        raise InputError(path, None, "file not found") from None


def _fortran_number(s: str) -> float:
    t = s.strip().upper().replace("D", "E")
    m = re.fullmatch(r"([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)", t)
    if m:
        t = m.group(1) + "E" + m.group(2)
    return float(t)


@dataclass
class Triplets:
    """Coordinate-format entries of one matrix (0-based), with source lines."""

    rows: np.ndarray
    cols: np.ndarray
    vals: np.ndarray
    lines: np.ndarray
    n: int


def assemble(path: Path, t: Triplets, symmetric_storage: bool, what: str) -> np.ndarray:
    """Full n x n matrix from triplets; a symmetric store (or a one-triangle
    store) is mirrored; an entry given twice with different values is an error."""
    a = np.zeros((t.n, t.n))
    seen = np.zeros((t.n, t.n), dtype=bool)
    lower = bool(np.all(t.rows >= t.cols))
    upper = bool(np.all(t.rows <= t.cols))
    mirror = symmetric_storage or ((lower or upper) and not np.all(t.rows == t.cols))
    if mirror and not symmetric_storage:
        log.info("%s: %s holds one triangle only; mirrored", path.name, what)
    for r, c, v, ln in zip(t.rows, t.cols, t.vals, t.lines):
        for (i, j) in ((r, c), (c, r)) if mirror else ((r, c),):
            if seen[i, j] and a[i, j] != v:
                raise InputError(path, int(ln) or None,
                                 f"{what}: entry ({i + 1},{j + 1}) given twice with different values "
                                 f"({float(a[i, j])!r} and {float(v)!r})")
            a[i, j] = v
            seen[i, j] = True
    return a


# --------------------------------------------------------------------------- Harwell-Boeing
_FMT_RE = re.compile(r"\(\s*(?:\d+P\s*,?\s*)?(\d*)\s*([IEDFG])\s*(\d+)(?:\.\d+)?(?:E\d+)?\s*\)",
                     re.IGNORECASE)


def _hb_format(path: Path, fmt: str, line: int) -> tuple[int, int]:
    m = _FMT_RE.fullmatch(fmt.strip())
    if not m:
        raise InputError(path, line, f"unsupported Fortran format {fmt.strip()!r} in the header")
    return int(m.group(1) or 1), int(m.group(3))


def _hb_section(path: Path, lines: list[str], start: int, count: int, fmt: tuple[int, int],
                conv, what: str) -> tuple[list, list[int], int]:
    """Read ``count`` fixed-width fields starting at line index ``start``."""
    per, width = fmt
    out: list = []
    where: list[int] = []
    i = start
    while len(out) < count:
        if i >= len(lines):
            raise InputError(path, i + 1, f"end of file in the {what} section "
                             f"({len(out)} of {count} values)")
        line = lines[i]
        need = count - len(out)
        got = _fixed_fields(line, per, width, conv, need)
        free = _free_fields(line, conv)
        if got is None or (free is not None and len(free) != len(got)):
            # the header format does not describe the line: scipy.io.hb_write, for one,
            # declares (3E25.16) but writes 24-character fields; fall back to tokens
            got = free
        if got is None:
            raise InputError(path, i + 1, f"{what}: cannot read {line.strip()!r} "
                             f"with the header format ({per} fields of width {width})")
        got = got[:need]
        out.extend(got)
        where.extend([i + 1] * len(got))
        i += 1
    return out, where, i


def _fixed_fields(line: str, per: int, width: int, conv, need: int) -> list | None:
    vals = []
    for k in range(per):
        field = line[k * width:(k + 1) * width]
        if not field.strip():
            continue
        try:
            vals.append(conv(field))
        except ValueError:
            return None
    if line[per * width:].strip():
        return None
    return vals


_FREE_RE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][+-]?\d+|[+-]\d{3})?")


def _free_fields(line: str, conv) -> list | None:
    toks = _FREE_RE.findall(line)
    if "".join(toks) != "".join(line.split()):
        return None
    try:
        return [conv(t) for t in toks]
    except ValueError:
        return None


def read_harwell_boeing(path: str | Path) -> np.ndarray:
    """A Harwell-Boeing file (RUA or RSA; an RHS section is skipped)."""
    path = Path(path)
    lines = _read_text(path).replace("\r\n", "\n").split("\n")
    if len(lines) < 4:
        raise InputError(path, None, "not a Harwell-Boeing file (header shorter than 4 lines)")
    try:
        cards = [int(v) for v in lines[1].split()]
        rhscrd = cards[4] if len(cards) > 4 else 0
        mxtype = lines[2][:3].upper()
        nrow, ncol, nnz = (int(v) for v in lines[2][14:].split()[:3])
    except (ValueError, IndexError):
        raise InputError(path, 2, "cannot read the Harwell-Boeing header (lines 2-3)") from None
    if mxtype[0] != "R" or mxtype[2] != "A" or mxtype[1] not in "USZ":
        raise InputError(path, 3, f"matrix type {mxtype!r} not supported (need RUA or RSA)")
    if nrow != ncol:
        raise InputError(path, 3, f"matrix is {nrow} x {ncol}, not square")
    f4 = lines[3]
    ptrfmt = _hb_format(path, f4[0:16], 4)
    indfmt = _hb_format(path, f4[16:32], 4)
    valfmt = _hb_format(path, f4[32:52], 4)
    start = 5 if rhscrd > 0 else 4
    ptr, _, i = _hb_section(path, lines, start, ncol + 1, ptrfmt, int, "pointer")
    ind, _, i = _hb_section(path, lines, i, nnz, indfmt, int, "row index")
    val, vlines, i = _hb_section(path, lines, i, nnz, valfmt, _fortran_number, "value")
    if ptr[0] != 1 or ptr[-1] != nnz + 1 or any(b < a for a, b in zip(ptr, ptr[1:])):
        raise InputError(path, start + 1, "column pointers are not 1 .. nnz+1 ascending")
    cols = np.repeat(np.arange(ncol), np.diff(ptr))
    rows = np.asarray(ind) - 1
    if rows.min() < 0 or rows.max() >= nrow:
        raise InputError(path, None, f"row index outside 1..{nrow}")
    t = Triplets(rows, cols, np.asarray(val, float), np.asarray(vlines), nrow)
    return assemble(path, t, mxtype[1] == "S", "matrix")


# --------------------------------------------------------------------------- DOF maps
def read_dofmap(path: str | Path) -> list[tuple[int, str, int]]:
    """``row node label`` lines (``dofmap.txt``; HBMAT ``.mapping``), read by tokens.

    Returns ``(node, label, line)`` in row order; rows must run 1..n.  The
    label may also be a number 1-6 (NASTRAN/Abaqus components).
    """
    path = Path(path)
    out: dict[int, tuple[int, str, int]] = {}
    for no, line in enumerate(_read_text(path).splitlines(), start=1):
        s = line.split("#", 1)[0].strip()
        toks = s.replace(",", " ").split()
        if len(toks) < 3 or not toks[0].isdigit() or not toks[1].lstrip("-").isdigit():
            continue
        row, node, label = int(toks[0]), int(toks[1]), toks[2].upper()
        if label.isdigit() and int(label) in TYPE_LABELS:
            label = TYPE_LABELS[int(label)]
        if row in out:
            raise InputError(path, no, f"row {row} mapped twice (first at line {out[row][2]})")
        out[row] = (node, label, no)
    if not out:
        raise InputError(path, None, "no 'row node label' lines found")
    n = len(out)
    missing = sorted(set(range(1, n + 1)) - set(out))
    if missing:
        raise InputError(path, None, f"rows must run 1..{n}: row {missing[0]} missing")
    return [out[i] for i in range(1, n + 1)]


# --------------------------------------------------------------------------- Matrix Market
def read_matrix_market(path: str | Path) -> np.ndarray:
    """A Matrix Market file (coordinate or array; symmetric storage mirrored)."""
    import scipy.io
    import scipy.sparse

    path = Path(path)
    text = _read_text(path)
    head = text.split("\n", 1)[0].lower()
    if not head.startswith("%%matrixmarket"):
        raise InputError(path, 1, "not a Matrix Market file (no %%MatrixMarket banner)")
    if "complex" in head or "pattern" in head:
        raise InputError(path, 1, "only real Matrix Market matrices are supported")
    try:
        a = scipy.io.mmread(str(path))
    except Exception as exc:  # scipy raises ValueError and others on malformed files
        raise InputError(path, None, f"cannot read Matrix Market file: {exc}") from None
    if scipy.sparse.issparse(a):
        a = a.tocoo()
        t = Triplets(a.row, a.col, a.data.astype(float), np.zeros(a.nnz, int), a.shape[0])
        if a.shape[0] != a.shape[1]:
            raise InputError(path, None, f"matrix is {a.shape[0]} x {a.shape[1]}, not square")
        # mmread already mirrors "symmetric"; a "general" one-triangle store is mirrored here
        return assemble(path, t, False, "matrix")
    a = np.asarray(a, float)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise InputError(path, None, f"matrix is {a.shape}, not square")
    return a


# --------------------------------------------------------------------------- NASTRAN DMIG
def _bulk_cards(path: Path) -> list[tuple[str, list[str], int]]:
    """Logical bulk-data entries ``(keyword, fields 2.., first line)``: free,
    small (8) and large (16) field, continuations merged, cols 73-80 ignored."""
    cards: list[tuple[str, list[str], int]] = []
    for no, raw in enumerate(_read_text(path).replace("\r\n", "\n").split("\n"), start=1):
        line = raw.rstrip()
        if not line or line.startswith("$"):
            continue
        if "," in line:
            parts = [p.strip() for p in line.split(",")]
            key, fields, large = parts[0], parts[1:], parts[0].endswith("*")
        else:
            key = line[:8].strip()
            large = key.endswith("*") or (key.startswith("*") and cards and cards[-1][0].endswith("*"))
            w, nf = (16, 4) if large else (8, 8)
            body = line[8:8 + w * nf]
            fields = [body[k * w:(k + 1) * w].strip() for k in range(nf)]
        if key in ("*", "+") or (key.startswith(("*", "+")) and cards):
            if not cards:
                raise InputError(path, no, "continuation line without a parent entry")
            cards[-1][1].extend(fields)
            continue
        cards.append((key.rstrip("*").upper() + ("*" if key.endswith("*") else ""), fields, no))
    return cards


def read_dmig(path: str | Path) -> dict[str, tuple[np.ndarray, list[tuple[int, int]], list[int]]]:
    """All DMIG matrices of a punch file: ``name -> (matrix, [(grid, comp)], lines)``.

    The DOF order is ascending (grid, component); IFO 6 (symmetric, one
    triangle) is mirrored, IFO 1 (square) taken as given.  Decision: only real
    matrices (TIN 1 or 2) are accepted.
    """
    path = Path(path)
    heads: dict[str, tuple[int, int, int]] = {}
    entries: dict[str, list[tuple[tuple[int, int], tuple[int, int], float, int]]] = {}
    for key, f, no in _bulk_cards(path):
        if key.rstrip("*") != "DMIG":
            continue
        f = f + [""] * 8
        name = f[0].upper()
        try:
            gj = int(f[1])
        except ValueError:
            raise InputError(path, no, f"DMIG {name}: GJ field {f[1]!r} is not an integer") from None
        if gj == 0:
            try:
                ifo, tin = int(f[2]), int(f[3])
            except ValueError:
                raise InputError(path, no, f"DMIG {name}: cannot read IFO/TIN") from None
            if ifo not in (1, 6):
                raise InputError(path, no, f"DMIG {name}: IFO={ifo} not supported (1 square, 6 symmetric)")
            if tin not in (1, 2):
                raise InputError(path, no, f"DMIG {name}: TIN={tin}: only real matrices are supported")
            heads[name] = (ifo, tin, no)
            entries.setdefault(name, [])
            continue
        if name not in heads:
            raise InputError(path, no, f"DMIG {name}: column entry before the header entry")
        try:
            cj = int(f[2] or 0)
        except ValueError:
            raise InputError(path, no, f"DMIG {name}: CJ field {f[2]!r} is not an integer") from None
        rest = f[4:]
        for k in range(0, len(rest) - 2, 4):
            g, c, a = rest[k], rest[k + 1], rest[k + 2]
            if not g and not c and not a:
                continue
            try:
                entries[name].append(((gj, cj), (int(g), int(c or 0)), _fortran_number(a), no))
            except ValueError:
                raise InputError(path, no, f"DMIG {name}: cannot read entry ({g!r}, {c!r}, {a!r})") from None
    out = {}
    for name, ents in entries.items():
        dofs = sorted({e[0] for e in ents} | {e[1] for e in ents})
        index = {d: i for i, d in enumerate(dofs)}
        for d in dofs:
            if d[1] not in TYPE_LABELS:
                raise InputError(path, heads[name][2], f"DMIG {name}: grid {d[0]} component {d[1]} "
                                 "is not a structural DOF 1-6")
        t = Triplets(np.array([index[e[1]] for e in ents]), np.array([index[e[0]] for e in ents]),
                     np.array([e[2] for e in ents]), np.array([e[3] for e in ents]), len(dofs))
        out[name] = (assemble(path, t, heads[name][0] == 6, f"DMIG {name}"), dofs, heads[name][2])
    if not out:
        raise InputError(path, None, "no DMIG entries found")
    return out


# --------------------------------------------------------------------------- Abaqus
def read_abaqus_matrix(path: str | Path) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """``row node, row dof, col node, col dof, value`` text; one triangle mirrored.

    Decision: the DOF order is ascending (node, dof); ``**`` comments and
    ``*keyword`` lines are skipped.
    """
    path = Path(path)
    ents = []
    for no, line in enumerate(_read_text(path).splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("*"):
            continue
        toks = [t for t in re.split(r"[,\s]+", s) if t]
        if len(toks) != 5:
            raise InputError(path, no, f"expected 'row node, row dof, col node, col dof, value', found {s!r}")
        try:
            rn, rd, cn, cd = (int(t) for t in toks[:4])
            v = _fortran_number(toks[4])
        except ValueError:
            raise InputError(path, no, f"cannot read matrix entry {s!r}") from None
        for d in (rd, cd):
            if d not in TYPE_LABELS:
                raise InputError(path, no, f"DOF {d} is not a structural DOF 1-6")
        ents.append(((rn, rd), (cn, cd), v, no))
    if not ents:
        raise InputError(path, None, "no matrix entries found")
    dofs = sorted({e[0] for e in ents} | {e[1] for e in ents})
    index = {d: i for i, d in enumerate(dofs)}
    t = Triplets(np.array([index[e[0]] for e in ents]), np.array([index[e[1]] for e in ents]),
                 np.array([e[2] for e in ents]), np.array([e[3] for e in ents]), len(dofs))
    return assemble(path, t, False, "matrix"), dofs


def label_of(component: int) -> str:
    return TYPE_LABELS[component]


__all__ = ["read_harwell_boeing", "read_dofmap", "read_matrix_market", "read_dmig",
           "read_abaqus_matrix", "LABEL_TYPES", "label_of"]
