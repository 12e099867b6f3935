"""``fileproc``: reduced FE matrices from ANSYS (or other exports) to suspension files.

Formats: ``docs/file-formats.md`` §8 (section numbers below are its §8.K).  The
readers live in :mod:`cml_dluls.io.ansys` and :mod:`cml_dluls.io.matrix_exports`;
this module turns what they found into a checked
:class:`~cml_dluls.io.suspension_files.SuspensionMatrices` and writes
``mass.txt``, ``stiffness.txt``, ``coords.txt`` (all or nothing).

The DOF order is the order of the printed rows (section 2.3); the ANSYS rule
"ascending node, then UX UY UZ ROTX ROTY ROTZ" is only checked, with a
warning.  Coordinates come from the node listing joined on node number.

Decisions:

* A master node with a nonzero nodal rotation angle (THXY/THYZ/THZX) is an
  **error** by default, with ``allow_rotated=True`` (``--allow-rotated``) to
  make it a warning (rather than a warning by default and an error with
  ``--strict``): a bad export then writes nothing, the safe side.
* Symmetry (``max|A-A^T| <= 1e-6 max|A|``) failing is an error unless
  ``symmetrize=True`` (then the average is used, with a warning) (section 5).
* Definiteness: M must be positive definite and K positive definite (the
  suspension is clamped at its mount, so the reduced K has no rigid-body
  mode); failures are errors unless ``check_definite=False``.  A diagonal
  entry K_ii <= 0 or M_ii < 0 is always an error.
* A size different from ``NNN`` is a warning (``NNN`` is the TOTAL value, a
  file tag; ANSYS drops masters at constrained DOFs).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io import ansys, matrix_exports
from ..io.ansys import LABEL_TYPES, NodeTable, PrintedBlock, SuperPrintout
from ..io.suspension_files import (
    FILE_SETS, SYMMETRY_RTOL, SuspensionMatrices, coords_text, matrix_text, symmetry_defect,
    write_texts_atomically)

FORMATS = ("ansys", "hbmat", "mtx", "dmig", "abaqus")
_DOF_ORDER = {lab: i for i, lab in enumerate(("UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ"))}


@dataclass
class Dof:
    """One row of the reduced matrices: node, ANSYS label, coords.txt type."""

    node: int
    label: str
    line: int | None = None     # where the label was read (for messages)

    @property
    def type(self) -> int:
        return LABEL_TYPES[self.label]


@dataclass
class LabelledMatrices:
    """Square stiffness and mass with their row labels, before validation."""

    stiffness: np.ndarray
    mass: np.ndarray
    dofs: list[Dof]
    kfile: Path
    mfile: Path
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


@dataclass
class FileprocResult:
    susp: SuspensionMatrices
    dofs: list[Dof]
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    written: list[Path] = field(default_factory=list)

    def table(self) -> str:
        """The row -> (node, label, type) table the user needs for the deck."""
        out = ["  row    node  label  type          x             y             z"]
        for i, (d, xyz) in enumerate(zip(self.dofs, self.susp.coords), start=1):
            out.append(f"{i:5d} {d.node:7d}  {d.label:<5s}  {d.type:4d}  "
                       f"{xyz[0]:12.6g}  {xyz[1]:12.6g}  {xyz[2]:12.6g}")
        return "\n".join(out)


# --------------------------------------------------------------------------- ANSYS printout
def _block_matrix(sup: SuperPrintout, block: PrintedBlock, what: str,
                  notes: list[str]) -> tuple[np.ndarray, list[Dof]]:
    """Square matrix and labels of one printed block (section 5 steps 4-6)."""
    path = sup.path
    labelled = [r for r in block.rows if r.index is not None]
    if not block.rows:
        raise InputError(path, block.header_line, f"the {what} matrix block has no values")
    if labelled and len(labelled) != len(block.rows):
        r = next(r for r in block.rows if r.index is None)
        raise InputError(path, r.lines[0], f"{what} matrix: values before the first row label")
    if not labelled:
        # Unlabelled block: labels from the printed master table, n x n values in order.
        if not sup.masters:
            raise InputError(path, block.header_line, (
                f"the {what} matrix rows carry no node/DOF labels and no master-DOF table was "
                "printed, so the row order is unknown; export the matrices with HBMAT "
                "(Mapping=YES) and use --format hbmat"))
        n = len(sup.masters)
        vals = block.rows[0].values
        if len(vals) != n * n:
            ln = block.rows[0].lines[-1]
            raise InputError(path, ln, f"{what} matrix: {len(vals)} values, expected {n} x {n} = "
                             f"{n * n} for the {n} printed masters")
        dofs = [Dof(node, lab, ln) for (_, node, lab, ln) in sup.masters]
        return np.asarray(vals, float).reshape(n, n), dofs

    n = len(labelled)
    seen: dict[int, int] = {}
    for r in labelled:
        if r.index in seen:
            raise InputError(path, r.label_line, f"{what} matrix: row {r.index} printed twice "
                             f"(first at line {seen[r.index]})")
        seen[r.index] = r.label_line
    for i in range(1, n + 1):
        if i not in seen:
            raise InputError(path, block.header_line, f"{what} matrix: row {i} missing "
                             f"(rows must run 1..{max(seen)} without gaps)")
    if block.declared_size is not None and block.declared_size != n:
        raise InputError(path, block.header_line, f"{what} matrix block announces "
                         f"{block.declared_size} rows but {n} are printed")
    rows = sorted(labelled, key=lambda r: r.index)
    counts = [len(r.values) for r in rows]
    a = np.zeros((n, n))
    if all(c == n for c in counts):
        for i, r in enumerate(rows):
            a[i] = r.values
    elif n > 1 and all(c == i + 1 for i, c in enumerate(counts)):
        notes.append(f"{path.name}: the {what} matrix is printed as a lower triangle; rebuilt by symmetry")
        for i, r in enumerate(rows):
            a[i, :i + 1] = r.values
            a[:i + 1, i] = r.values
    elif n > 1 and all(c == n - i for i, c in enumerate(counts)):
        notes.append(f"{path.name}: the {what} matrix is printed as an upper triangle; rebuilt by symmetry")
        for i, r in enumerate(rows):
            a[i, i:] = r.values
            a[i:, i] = r.values
    else:
        r = next(r for r, c in zip(rows, counts) if c != n)
        line = r.lines[-1] if r.lines else r.label_line
        raise InputError(path, line, (
            f"{what} matrix row {r.index} (node {r.node} {r.label}, row label on line "
            f"{r.label_line}): {len(r.values)} of {n} values"))
    dofs = [Dof(r.node, r.label, r.label_line) for r in rows]
    return a, dofs


def read_ansys(directory: Path, nnn: str) -> tuple[LabelledMatrices, SuperPrintout]:
    path = directory / f"Super{nnn}.txt"
    sup = ansys.read_super_printout(path)
    kb, mb = sup.block("stiffness"), sup.block("mass")
    if kb is None or mb is None:
        missing = "stiffness" if kb is None else "mass"
        raise InputError(path, None, (
            f"no {missing} matrix block found: generate the substructure with SEOPT,,2,1 "
            "(SEMATR=2 stiffness and mass, SEPR=1 print matrices) and /OUTPUT into this file"))
    notes: list[str] = []
    k, kd = _block_matrix(sup, kb, "stiffness", notes)
    m, md = _block_matrix(sup, mb, "mass", notes)
    if len(kd) != len(md):
        raise InputError(path, mb.header_line, f"the stiffness matrix has {len(kd)} rows but the "
                         f"mass matrix {len(md)}")
    for i, (a, b) in enumerate(zip(kd, md), start=1):
        if (a.node, a.label) != (b.node, b.label):
            raise InputError(path, b.line, f"mass matrix row {i} is node {b.node} {b.label} but "
                             f"stiffness row {i} (line {a.line}) is node {a.node} {a.label}")
    if sup.masters:
        if len(sup.masters) != len(kd):
            raise InputError(path, sup.masters[0][3], f"the printed master list has "
                             f"{len(sup.masters)} DOFs but the matrices {len(kd)} rows")
        for i, ((row, node, lab, ln), d) in enumerate(zip(sup.masters, kd), start=1):
            if (row is not None and row != i) or (node, lab) != (d.node, d.label):
                raise InputError(path, ln, f"printed master {i} is node {node} {lab} but "
                                 f"matrix row {i} (line {d.line}) is node {d.node} {d.label}")
    warnings = []
    if sup.declared_masters is not None and sup.declared_masters != len(kd):
        warnings.append(f"{path.name}: the listing announces {sup.declared_masters} master DOFs but "
                        f"the matrices have {len(kd)} rows")
    return LabelledMatrices(k, m, kd, path, path, notes, warnings), sup


# --------------------------------------------------------------------------- other exports
def _first_existing(directory: Path, names: list[str], what: str, override: str | None) -> Path:
    if override:
        p = Path(override)
        return p if p.is_absolute() else directory / p
    for n in names:
        if (directory / n).is_file():
            return directory / n
    raise InputError(directory / names[0], None, f"{what} file not found (looked for "
                     f"{', '.join(names)}; name it with an option)")


def _dofs_from_map(path: Path) -> list[Dof]:
    return [Dof(node, lab, ln) for node, lab, ln in matrix_exports.read_dofmap(path)]


def _dofs_from_components(comps: list[tuple[int, int]]) -> list[Dof]:
    return [Dof(g, matrix_exports.label_of(c)) for g, c in comps]


def _check_size(path: Path, a: np.ndarray, n: int, what: str, mapfile: Path) -> None:
    if a.shape != (n, n):
        raise InputError(path, None, f"the {what} matrix is {a.shape[0]} x {a.shape[1]} but the "
                         f"DOF map {mapfile.name} has {n} rows")


def read_export(directory: Path, fmt: str, stiffness=None, mass=None, dofmap=None) -> LabelledMatrices:
    """Matrices and labels from one of the section-6 exports."""
    if fmt == "hbmat":
        kf = _first_existing(directory, ["stiff.matrix", "stiff.hb", "stiffness.hb", "k.hb"],
                             "stiffness Harwell-Boeing", stiffness)
        mf = _first_existing(directory, ["mass.matrix", "mass.hb", "m.hb"], "mass Harwell-Boeing", mass)
        mapf = _first_existing(directory, ["stiff.mapping", "mass.mapping", "dofmap.txt"],
                               "DOF map (HBMAT Mapping=YES file or dofmap.txt)", dofmap)
        k, m = matrix_exports.read_harwell_boeing(kf), matrix_exports.read_harwell_boeing(mf)
        dofs = _dofs_from_map(mapf)
        _check_size(kf, k, len(dofs), "stiffness", mapf)
        _check_size(mf, m, len(dofs), "mass", mapf)
    elif fmt == "mtx":
        kf = _first_existing(directory, ["stiff.mtx", "stiffness.mtx", "k.mtx"], "stiffness Matrix Market", stiffness)
        mf = _first_existing(directory, ["mass.mtx", "m.mtx"], "mass Matrix Market", mass)
        mapf = _first_existing(directory, ["dofmap.txt"], "DOF map", dofmap)
        k, m = matrix_exports.read_matrix_market(kf), matrix_exports.read_matrix_market(mf)
        dofs = _dofs_from_map(mapf)
        _check_size(kf, k, len(dofs), "stiffness", mapf)
        _check_size(mf, m, len(dofs), "mass", mapf)
    elif fmt == "dmig":
        pchs = sorted(directory.glob("*.pch"))
        kf = _first_existing(directory, ["reduced.pch"] + [p.name for p in pchs], "DMIG punch", stiffness)
        mats = matrix_exports.read_dmig(kf)
        if mass and Path(mass) != kf:
            mf = _first_existing(directory, [], "DMIG punch", mass)
            mats.update(matrix_exports.read_dmig(mf))
        else:
            mf = kf

        def pick(prefix):
            names = [n for n in mats if n.startswith(prefix)]
            for pref in (prefix + "AAX", prefix + "AA"):
                if pref in names:
                    return pref
            if len(names) != 1:
                raise InputError(kf, None, f"cannot tell which DMIG matrix is the "
                                 f"{'stiffness' if prefix == 'K' else 'mass'} one: {sorted(mats)}")
            return names[0]
        (k, kc, _), (m, mc, mline) = mats[pick("K")], mats[pick("M")]
        if kc != mc:
            raise InputError(mf, mline, "the DMIG stiffness and mass matrices have different DOF sets")
        dofs = _dofs_from_components(kc)
    elif fmt == "abaqus":
        kf = _first_existing(directory, ["stiff.mtx", "stiffness.mtx"], "stiffness matrix input", stiffness)
        mf = _first_existing(directory, ["mass.mtx"], "mass matrix input", mass)
        k, kc = matrix_exports.read_abaqus_matrix(kf)
        m, mc = matrix_exports.read_abaqus_matrix(mf)
        if kc != mc:
            raise InputError(mf, None, "the stiffness and mass matrices have different DOF sets")
        dofs = _dofs_from_components(kc)
    else:
        raise ValueError(f"unknown format {fmt!r}")
    for d in dofs:
        if d.label not in LABEL_TYPES:
            raise InputError(mapf if fmt in ("hbmat", "mtx") else kf, d.line,
                             f"DOF label {d.label!r} of node {d.node} is not a structural DOF "
                             "(UX UY UZ ROTX ROTY ROTZ)")
    return LabelledMatrices(k, m, dofs, kf, mf)


def read_nodes(directory: Path, fmt: str, nnn: str | None, override: str | None) -> NodeTable:
    """The node-coordinate table: NLIST listing, nodes.csv or GRID entries."""
    if override:
        p = Path(override)
        p = p if p.is_absolute() else directory / p
    else:
        cands = []
        if nnn:
            cands.append(f"coords{nnn}.txt")
        cands += ["nodes.csv"] + (["grids.bdf"] + [q.name for q in sorted(directory.glob("*.bdf"))]
                                  if fmt == "dmig" else [])
        if fmt != "ansys":
            cands += [q.name for q in sorted(directory.glob("coords*.txt"))]
        p = _first_existing(directory, cands, "node coordinate", None)
    if p.suffix.lower() == ".csv":
        return ansys.read_nodes_csv(p)
    if p.suffix.lower() in (".bdf", ".dat", ".blk", ".nas"):
        return ansys.read_grid_bdf(p)
    return ansys.read_nlist(p)


# --------------------------------------------------------------------------- checks
def _check_matrix(path: Path, a: np.ndarray, what: str, symmetrize: bool, warnings: list[str]) -> np.ndarray:
    rel, i, j = symmetry_defect(a)
    if rel > SYMMETRY_RTOL:
        msg = (f"{what} matrix not symmetric: entry ({i + 1},{j + 1}) = {float(a[i, j])!r} but "
               f"({j + 1},{i + 1}) = {float(a[j, i])!r} (relative defect {rel:.3g} > {SYMMETRY_RTOL:g})")
        if not symmetrize:
            raise InputError(path, None, msg + "; use --symmetrize to average A and A^T")
        warnings.append(msg + "; symmetrised by averaging")
        a = 0.5 * (a + a.T)
    elif rel > 0:
        a = 0.5 * (a + a.T) if symmetrize else a
    return a


def check_definiteness(path: Path, a: np.ndarray, what: str, strict_positive: bool) -> str | None:
    """None when ``a`` is positive definite (``strict_positive``) or semidefinite, else a message."""
    d = np.diag(a)
    bad = np.flatnonzero(d <= 0) if strict_positive else np.flatnonzero(d < 0)
    if bad.size:
        i = int(bad[0])
        return f"{what} matrix diagonal entry ({i + 1},{i + 1}) = {float(d[i])!r} is not positive"
    w = np.linalg.eigvalsh(0.5 * (a + a.T))
    scale = max(abs(w[-1]), np.finfo(float).tiny)
    if (w[0] <= 1e-13 * scale) if strict_positive else (w[0] < -1e-13 * scale):
        return (f"{what} matrix is not positive definite (smallest eigenvalue {w[0]:.6g}, "
                f"largest {w[-1]:.6g})")
    return None


def build(lm: LabelledMatrices, nodes: NodeTable, *, symmetrize: bool = False,
          allow_rotated: bool = False, check_definite: bool = True,
          expected_size: int | None = None) -> FileprocResult:
    """Validate labelled matrices and join the node coordinates (section 5 steps 6-7)."""
    warnings: list[str] = list(lm.warnings)
    notes: list[str] = list(lm.notes)
    dofs = lm.dofs
    n = len(dofs)
    first: dict[tuple[int, str], int] = {}
    for i, d in enumerate(dofs, start=1):
        if d.label not in LABEL_TYPES:
            raise InputError(lm.kfile, d.line, f"row {i}: DOF label {d.label!r} of node {d.node} is "
                             "not a structural DOF (UX UY UZ ROTX ROTY ROTZ)")
        key = (d.node, d.label)
        if key in first:
            raise InputError(lm.kfile, d.line, f"row {i}: node {d.node} {d.label} repeats row {first[key]}")
        first[key] = i
    order = [(d.node, _DOF_ORDER[d.label]) for d in dofs]
    if order != sorted(order):
        warnings.append("the rows are not in ascending node / UX..ROTZ order (kept as printed)")
    if expected_size is not None and expected_size != n:
        warnings.append(f"the matrices have {n} rows, not {expected_size} as the file tag says "
                        "(ANSYS drops masters at constrained DOFs)")
    k = _check_matrix(lm.kfile, lm.stiffness, "stiffness", symmetrize, warnings)
    m = _check_matrix(lm.mfile, lm.mass, "mass", symmetrize, warnings)
    dk = np.diag(k)
    if np.any(dk <= 0):
        i = int(np.flatnonzero(dk <= 0)[0])
        raise InputError(lm.kfile, None, f"stiffness diagonal K({i + 1},{i + 1}) = {float(dk[i])!r} "
                         f"(node {dofs[i].node} {dofs[i].label}) must be positive")
    dm = np.diag(m)
    if np.any(dm < 0):
        i = int(np.flatnonzero(dm < 0)[0])
        raise InputError(lm.mfile, None, f"mass diagonal M({i + 1},{i + 1}) = {float(dm[i])!r} "
                         f"(node {dofs[i].node} {dofs[i].label}) must not be negative")
    for a, what, path in ((k, "stiffness", lm.kfile), (m, "mass", lm.mfile)):
        msg = check_definiteness(path, a, what, True)
        if msg:
            if check_definite:
                raise InputError(path, None, msg + ("; the model must be clamped at its mount"
                                                    if what == "stiffness" else ""))
            warnings.append(msg)

    # join the node listing
    master_nodes = list(dict.fromkeys(d.node for d in dofs))
    for node in master_nodes:
        rows = [i for i, d in enumerate(dofs, start=1) if d.node == node]
        if node not in nodes.xyz:
            rtxt = f"row {rows[0]}" if len(rows) == 1 else (
                f"rows {rows[0]}-{rows[-1]}" if rows == list(range(rows[0], rows[-1] + 1))
                else "rows " + ", ".join(map(str, rows)))
            raise InputError(nodes.path, None, f"master node {node} ({rtxt} of the matrices) is "
                             "missing from the node listing")
        ang = nodes.angles.get(node, (0.0, 0.0, 0.0))
        if any(a != 0.0 for a in ang):
            msg = (f"node {node} has nodal rotation angles THXY, THYZ, THZX = "
                   f"{ang[0]:g}, {ang[1]:g}, {ang[2]:g} deg: its UX/UY/UZ/ROT* are in a rotated "
                   "nodal coordinate system, so coords.txt types 1-6 would not be global x, y, z")
            if not allow_rotated:
                raise InputError(nodes.path, nodes.lines.get(node), msg +
                                 " (rotate the nodes back with NROTAT, or pass --allow-rotated)",
                                 f"node {node}")
            warnings.append(msg)
    extra = sorted(set(nodes.xyz) - set(master_nodes))
    if extra:
        notes.append(f"{len(extra)} listed node(s) carry no master DOF and are ignored: "
                     + ", ".join(map(str, extra[:10])) + (" ..." if len(extra) > 10 else ""))
    coords = np.array([nodes.xyz[d.node] for d in dofs], float).reshape(n, 3)
    types = np.array([d.type for d in dofs], int)
    susp = SuspensionMatrices(m, k, coords, types)
    return FileprocResult(susp, dofs, warnings, notes)


def dofmap_text(dofs: list[Dof]) -> str:
    out = ["# row  node  label  type   (written by cml-dluls fileproc)"]
    out += [f"{i:5d} {d.node:7d}  {d.label:<5s} {d.type:3d}" for i, d in enumerate(dofs, start=1)]
    return "\n".join(out) + "\n"


def fileproc(directory: str | Path = ".", nnn: str | int | None = None, fmt: str = "ansys", *,
             outdir: str | Path | None = None, names: str = "v51", stiffness: str | None = None,
             mass: str | None = None, dofmap: str | None = None, nodes: str | None = None,
             symmetrize: bool = False, allow_rotated: bool = False, check_definite: bool = True,
             write_dofmap: bool = False) -> FileprocResult:
    """Convert an ANSYS substructure dump (or another export) into suspension files.

    Reads ``Super{nnn}.txt`` and ``coords{nnn}.txt`` from ``directory``
    (``fmt="ansys"``) or the files of another export (``hbmat``, ``mtx``,
    ``dmig``, ``abaqus``), validates them and writes ``mass.txt``,
    ``stiffness.txt``, ``coords.txt`` (``names="v51"``; ``"v64"`` or
    ``"both"`` for the ``susp_*.dat`` names) into ``outdir`` (default
    ``directory``).  Nothing is written unless everything succeeded.
    """
    directory = Path(directory)
    if fmt not in FORMATS:
        raise ValueError(f"unknown format {fmt!r} (one of {', '.join(FORMATS)})")
    nnn = None if nnn is None else str(nnn)
    if fmt == "ansys":
        if not nnn:
            raise InputError(directory / "SuperNNN.txt", None, "give NNN (the file tag of SuperNNN.txt)")
        lm, _ = read_ansys(directory, nnn)
    else:
        lm = read_export(directory, fmt, stiffness, mass, dofmap)
    table = read_nodes(directory, fmt, nnn, nodes)
    expected = int(nnn) if nnn and nnn.isdigit() and fmt == "ansys" else None
    res = build(lm, table, symmetrize=symmetrize, allow_rotated=allow_rotated,
                check_definite=check_definite, expected_size=expected)
    out = Path(outdir) if outdir is not None else directory
    keys = ("v51", "v64") if names == "both" else (names,)
    texts = (matrix_text(res.susp.mass), matrix_text(res.susp.stiffness),
             coords_text(res.susp.coords, res.susp.dof_type))
    files: dict[Path, str] = {}
    for key in keys:
        for fname, text in zip(FILE_SETS[key], texts):
            files[out / fname] = text
    if write_dofmap:
        files[out / ("dofmap.txt" if fmt == "ansys" or out != directory else "dofmap-out.txt")] = \
            dofmap_text(res.dofs)
    res.written = write_texts_atomically(files)
    res.susp.names = keys[0]
    res.susp.files = tuple(out / f for f in FILE_SETS[keys[0]])
    return res
