"""ANSYS listings read by ``fileproc``: the substructure printout and NLIST.

Described in ``docs/file-formats.md`` §8.  The layout of the matrix printout
(``SEOPT,,2,1`` diverted with ``/OUTPUT`` into ``SuperNNN.txt``) is not documented
publicly (§8.0), so :func:`read_super_printout` parses *structure*, never columns
(§8.5):

* page headers (a lone ``1`` in column 1, banner, title) and any other line
  that is not fully made of Fortran reals are skipped anywhere, even between
  a row label and its values or inside a wrapped row;
* Fortran reals are tokenised by ``[+-]?(\\d+\\.\\d*|\\.\\d+)([EeDd][+-]?\\d+|[+-]\\d{3})?``,
  which splits abutting negatives (``0.5E+05-0.1E+04``), accepts ``D``
  exponents and the letterless three-digit exponent (``0.1234568-104``);
* a block starts at a line containing ``MATRIX`` with ``STIFF``/``MASS``/
  ``DAMP``/``STRESS``, or ``LOAD VECTOR`` (skipped); lines with a dotted
  leader (``. .``) are summary lines, never headers;
* rows are labelled ``ROW <i> NODE <n> [DOF] <label>`` in any spelling; the
  values after the label and on the following data lines belong to the row;
* a printed master-DOF table (after an upper-case ``MASTER`` heading) is read
  too, as a check and as the labels of unlabelled blocks.

:func:`read_nlist` reads the NLIST node listing by tokens (``docs/file-formats.md`` §8.3).  Both
raise :class:`~cml_dluls.errors.InputError` naming the file and line.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError

#: ANSYS structural DOF labels and their coords.txt types (``docs/file-formats.md`` §8.2.4).
LABEL_TYPES = {"UX": 1, "UY": 2, "UZ": 3, "ROTX": 4, "ROTY": 5, "ROTZ": 6}
TYPE_LABELS = {v: k for k, v in LABEL_TYPES.items()}

_REAL = r"[+-]?(?:\d+\.\d*|\.\d+)(?:[EeDd][+-]?\d+|[+-]\d{3})?"
_REAL_RE = re.compile(_REAL)
_DATA_LINE_RE = re.compile(rf"\s*(?:{_REAL}\s*)+")
_ROW_LABEL_RE = re.compile(
    r"ROW\W*(\d+)\W+NODE\W*(\d+)\W+(?:DOF\W*)?([A-Z]+)\b", re.IGNORECASE)
_MASTER_ROW_RE = re.compile(r"\s*(\d+)\s+(\d+)\s+([A-Za-z]+)\s*")
_MASTER_NODE_RE = re.compile(r"\s*(\d+)\s+([A-Za-z]+)\s*")
_TOTAL_MASTERS_RE = re.compile(r"TOTAL\s+NUMBER\s+OF\s+MASTER\D*?=\s*(\d+)", re.IGNORECASE)
_BLOCK_SIZE_RE = re.compile(r"\(\s*(\d+)\s+ROWS?\W+(\d+)\s+COLUMNS?", re.IGNORECASE)


def fortran_real(token: str) -> float:
    """Value of one token matched by the real tokeniser (``D`` and letterless exponents)."""
    t = token.replace("D", "E").replace("d", "e")
    m = re.fullmatch(r"([+-]?(?:\d+\.\d*|\.\d+))([+-]\d{3})", t)
    if m:
        t = m.group(1) + "E" + m.group(2)
    return float(t)


def data_values(line: str) -> list[float] | None:
    """The reals of a *data line* (fully covered by Fortran reals), else ``None``."""
    if not line.strip() or not _DATA_LINE_RE.fullmatch(line):
        return None
    return [fortran_real(t) for t in _REAL_RE.findall(line)]


def listing_lines(path: Path) -> list[str]:
    """Lines of an ANSYS listing: latin-1, CRLF/CR normalised, form feeds and
    carriage-control ``1`` lines blanked (``docs/file-formats.md`` §8.5)."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError(path, None, "file not found") from None
    except OSError as exc:
        raise InputError(path, None, f"cannot read file: {exc}") from None
    text = raw.decode("latin-1", errors="replace").replace("\r\n", "\n").replace("\r", "\n")
    lines = []
    for line in text.split("\n"):
        line = line.replace("\f", "")
        if line.rstrip() == "1":
            line = ""
        lines.append(line)
    return lines


# --------------------------------------------------------------------------- SuperNNN.txt
@dataclass
class PrintedRow:
    """One labelled (or unlabelled) row of a printed matrix block."""

    index: int | None          # the printed row number (1-based), None when unlabelled
    node: int | None
    label: str | None
    label_line: int | None     # 1-based line of the row label
    values: list[float] = field(default_factory=list)
    lines: list[int] = field(default_factory=list)   # line of each value


@dataclass
class PrintedBlock:
    kind: str                  # "stiffness", "mass", "damping", "stress", "load"
    header_line: int
    declared_size: int | None  # from "(12 ROWS, 12 COLUMNS)" when printed
    rows: list[PrintedRow] = field(default_factory=list)


@dataclass
class SuperPrintout:
    """Everything :func:`read_super_printout` found in a substructure printout."""

    path: Path
    blocks: list[PrintedBlock]
    #: printed master-DOF table: (row or None, node, label, line)
    masters: list[tuple[int | None, int, str, int]]
    declared_masters: int | None     # "TOTAL NUMBER OF MASTER DEGREES OF FREEDOM = n"

    def block(self, kind: str) -> PrintedBlock | None:
        found = [b for b in self.blocks if b.kind == kind]
        if len(found) > 1:
            raise InputError(self.path, found[1].header_line,
                             f"a second {kind} matrix block (first at line {found[0].header_line})")
        return found[0] if found else None


def _block_kind(line: str) -> str | None:
    up = line.upper()
    if ". ." in line:
        return None
    if "LOAD VECTOR" in up:
        return "load"
    if "MATRIX" in up:
        for key, kind in (("STIFF", "stiffness"), ("MASS", "mass"), ("DAMP", "damping"),
                          ("STRESS", "stress")):
            if key in up:
                return kind
    return None


def read_super_printout(path: str | Path) -> SuperPrintout:
    """Parse ``SuperNNN.txt`` into blocks of rows (no validation beyond syntax)."""
    path = Path(path)
    lines = listing_lines(path)
    blocks: list[PrintedBlock] = []
    master_tables: list[list[tuple[int | None, int, str, int]]] = []
    in_master = False
    declared_masters = None
    cur: PrintedBlock | None = None
    row: PrintedRow | None = None
    for no, line in enumerate(lines, start=1):
        kind = _block_kind(line)
        if kind is not None:
            m = _BLOCK_SIZE_RE.search(line)
            cur = PrintedBlock(kind, no, int(m.group(1)) if m else None)
            blocks.append(cur)
            row = None
            in_master = False
            continue
        m = _TOTAL_MASTERS_RE.search(line)
        if m:
            declared_masters = int(m.group(1))
            in_master = False
            continue
        if "MASTER" in line and ". ." not in line and cur is None:
            master_tables.append([])
            in_master = True
            continue
        if in_master:
            m = _MASTER_ROW_RE.fullmatch(line)
            if m:
                master_tables[-1].append((int(m.group(1)), int(m.group(2)), m.group(3).upper(), no))
                continue
            m = _MASTER_NODE_RE.fullmatch(line)
            if m:
                master_tables[-1].append((None, int(m.group(1)), m.group(2).upper(), no))
            continue
        if cur is None:
            continue
        m = _ROW_LABEL_RE.search(line)
        if m:
            row = PrintedRow(int(m.group(1)), int(m.group(2)), m.group(3).upper(), no)
            cur.rows.append(row)
            rest = data_values(line[m.end():])
            if rest:
                row.values.extend(rest)
                row.lines.extend([no] * len(rest))
            continue
        vals = data_values(line)
        if vals is None:
            continue
        if row is None:        # values before any row label: an unlabelled block
            row = PrintedRow(None, None, None, None)
            cur.rows.append(row)
        row.values.extend(vals)
        row.lines.extend([no] * len(vals))
    tables = [t for t in master_tables if t]
    masters: list[tuple[int | None, int, str, int]] = []
    if tables:
        masters = tables[0]
        for t in tables[1:]:
            if [e[:3] for e in t] != [e[:3] for e in masters]:
                raise InputError(path, t[0][3], "a second master-DOF table differs from the first "
                                 f"(line {masters[0][3]})")
    return SuperPrintout(path, blocks, masters, declared_masters)


# --------------------------------------------------------------------------- NLIST
@dataclass
class NodeTable:
    """Node coordinates (and nodal rotation angles, degrees) by node number."""

    path: Path
    xyz: dict[int, tuple[float, float, float]]
    angles: dict[int, tuple[float, float, float]]
    lines: dict[int, int]
    dsys: int | None = None

    def add(self, node: int, xyz, line: int, angles=(0.0, 0.0, 0.0), *, label: str = "node",
            verb: str = "listed", field: str | None = None) -> None:
        """Record ``node`` read at ``line``; a node given twice is an ``InputError``."""
        if node in self.xyz:
            raise InputError(self.path, line, f"{label} {node} {verb} twice (first at line "
                             f"{self.lines[node]})", field)
        self.xyz[node] = xyz
        self.angles[node] = angles
        self.lines[node] = line

    def nonempty(self, message: str) -> "NodeTable":
        """This table, or an ``InputError`` with ``message`` when no node was read."""
        if not self.xyz:
            raise InputError(self.path, None, message)
        return self


def _read_text(path: Path) -> str:
    """Text of a node file (undecodable bytes replaced); a missing file is an InputError."""
    try:
        return path.read_text(errors="replace")
    except FileNotFoundError:
        raise InputError(path, None, "file not found") from None


_NLIST_DATA_RE = re.compile(rf"\s*(\d+)((?:\s*{_REAL})+)\s*")
_DSYS_RE = re.compile(r"DSYS\s*=\s*(-?\d+)", re.IGNORECASE)


def read_nlist(path: str | Path) -> NodeTable:
    """Parse an NLIST listing (default 6-column or ``COORD`` 3-column form).

    Data lines are an integer followed by 3 or 6 reals (commas allowed, as
    with ``/PAGE,,,,,1``); everything else (banner, titles, ``SORT TABLE``)
    is skipped.  ``DSYS`` must be 0 and a node may appear only once.
    """
    path = Path(path)
    lines = listing_lines(path)
    tab = NodeTable(path, {}, {}, {})
    for no, line in enumerate(lines, start=1):
        m = _DSYS_RE.search(line)
        if m:
            d = int(m.group(1))
            if d != 0:
                raise InputError(path, no, f"DSYS = {d}: the listed X, Y, Z are not global "
                                 "Cartesian coordinates; list the nodes with DSYS,0", "DSYS")
            tab.dsys = d
            continue
        m = _NLIST_DATA_RE.fullmatch(line.replace(",", " "))
        if not m:
            continue
        vals = [fortran_real(t) for t in _REAL_RE.findall(m.group(2))]
        if len(vals) not in (3, 6):
            continue
        node = int(m.group(1))
        tab.add(node, (vals[0], vals[1], vals[2]), no,
                tuple(vals[3:6]) if len(vals) == 6 else (0.0, 0.0, 0.0), field=f"node {node}")
    return tab.nonempty("no node lines found (expected NLIST output: "
                        "node number followed by X Y Z [THXY THYZ THZX])")


def read_nodes_csv(path: str | Path) -> NodeTable:
    """The project's ``nodes.csv`` (header ``node,x,y,z``)."""
    path = Path(path)
    text = _read_text(path)
    tab = NodeTable(path, {}, {}, {}, 0)
    header_seen = False
    for no, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        parts = [p.strip() for p in s.split(",")]
        if not header_seen:
            header_seen = True
            if [p.lower() for p in parts[:4]] == ["node", "x", "y", "z"]:
                continue
        if len(parts) < 4:
            raise InputError(path, no, f"expected 'node,x,y,z', found {s!r}")
        try:
            node = int(parts[0])
            xyz = tuple(fortran_real(p) if _REAL_RE.fullmatch(p) else float(p) for p in parts[1:4])
        except ValueError:
            raise InputError(path, no, f"expected 'node,x,y,z' numbers, found {s!r}") from None
        tab.add(node, xyz, no)
    return tab.nonempty("no node rows found (expected 'node,x,y,z')")


def read_grid_bdf(path: str | Path) -> NodeTable:
    """Node coordinates from NASTRAN ``GRID`` entries (free, small or large field).

    Only basic coordinate systems (CP blank or 0) are accepted.
    """
    path = Path(path)
    lines = _read_text(path).splitlines()
    tab = NodeTable(path, {}, {}, {}, 0)
    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        no = i + 1
        i += 1
        key = line[:8].strip().upper()
        if "," in line[:9]:
            fields = [f.strip() for f in line.split(",")]
            key = fields[0].upper()
        elif key.startswith("GRID*"):
            cont = lines[i] if i < len(lines) else ""
            i += 1
            fields = ["GRID*"] + [line[8 + 16 * k: 24 + 16 * k].strip() for k in range(4)] + \
                     [cont[8:24].strip()]
        elif key == "GRID":
            fields = [line[8 * k: 8 * k + 8].strip() for k in range(9)]
        else:
            continue
        if not key.startswith("GRID"):
            continue
        try:
            node = int(fields[1])
            cp = fields[2]
            if cp not in ("", "0"):
                raise InputError(path, no, f"GRID {node}: coordinate system CP={cp} not supported "
                                 "(give coordinates in the basic system)", "CP")
            xyz = tuple(_nastran_real(f) for f in fields[3:6])
        except (ValueError, IndexError):
            raise InputError(path, no, f"cannot read GRID entry {line!r}") from None
        tab.add(node, xyz, no, label="GRID", verb="given")
    return tab.nonempty("no GRID entries found")


def _nastran_real(s: str) -> float:
    """A NASTRAN real: ``1.0``, ``1.0D-3``, ``1.0-3`` (letterless exponent), blank = 0."""
    s = s.strip()
    if not s:
        return 0.0
    t = s.upper().replace("D", "E")
    m = re.fullmatch(r"([+-]?(?:\d+\.?\d*|\.\d+))([+-]\d+)", t)
    if m:
        t = m.group(1) + "E" + m.group(2)
    return float(t)
