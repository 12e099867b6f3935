"""The suspension matrix files: reduced mass, stiffness and DOF coordinates.

Two name sets carry the same content (``docs/file-formats.md`` §5
and §8.4):

===========  ===============  ================  ===============
set          mass             stiffness         coordinates
===========  ===============  ================  ===============
``"v51"``    ``mass.txt``     ``stiffness.txt`` ``coords.txt``
``"v64"``    ``susp_M.dat``   ``susp_K.dat``    ``susp_cords.dat``
===========  ===============  ================  ===============

The legacy program (``init_susp`` in ``lulshock/suspension.f``) reads them in
lock-step, for ``i = 1 .. i_suspsize``, with one list-directed ``READ`` each::

    READ(90,*) (susp_K(i,j), j=1,n)          ! a row may continue on the next line
    READ(91,*) (susp_M(i,j), j=1,n)
    READ(92,*) (f_coords(i,j), j=1,3), i_doftype(i)   ! the type is an INTEGER

so a row may be split over several lines, values are separated by blanks or
commas, ``D`` exponents work, and the DOF type must be an integer literal
(``3``, not ``3.0``).  :func:`read_suspension` reads exactly that way (through
:class:`~cml_dluls.io.listdirected.ListDirectedFile`) and is stricter than the
legacy program where the legacy program silently reads garbage:

* Decision: a row record that holds *more* than ``n`` values, or non-blank
  records left after row ``n``, is an error ("wrong matrix size"), although the
  legacy ``READ`` would silently drop the extra values: it almost always means
  that ``i_suspsize``/``suspsz`` in the deck does not match the files.
* Decision: the mass matrix must be symmetric (``max|M - M^T| <= 1e-6 max|M|``),
  or the file is rejected.  The stiffness matrix is only checked and reported
  through the log: the legacy solver factorises K with a general LU, so an
  unsymmetric K runs there.
* Non-finite values (``NaN``, ``Inf``) are errors.

:func:`write_suspension` writes one matrix row per line in shortest
round-trip form (``repr``), never a ``D`` exponent, and ``x y z type`` with an
integer type, so both the legacy reader and :func:`read_suspension` read the
numbers back bit for bit.
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import InputError, log
from .listdirected import ListDirectedFile, _tokenize_record, check_input_file, read_input_text

#: File names per set, in the order (mass, stiffness, coordinates).
FILE_SETS: dict[str, tuple[str, str, str]] = {
    "v51": ("mass.txt", "stiffness.txt", "coords.txt"),
    "v64": ("susp_M.dat", "susp_K.dat", "susp_cords.dat"),
}

#: Relative tolerance of the symmetry check (``max|A-A^T| <= tol * max|A|``).
SYMMETRY_RTOL = 1e-6


@dataclass
class SuspensionMatrices:
    """A reduced suspension model as the simulator reads it (mm, kg, s, mN).

    ``coords[i]`` is the position (mm) of the node that carries DOF ``i`` and
    ``dof_type[i]`` its type: 1/2/3 translation x/y/z, 4/5/6 rotation about
    x/y/z, anything else (e.g. 0) no inertia load (``docs/file-formats.md`` §5).
    ``names`` is the file set it came from (``"v51"``, ``"v64"``) or ``None``
    when built in memory; ``files`` the paths read (mass, stiffness, coords).
    """

    mass: np.ndarray
    stiffness: np.ndarray
    coords: np.ndarray
    dof_type: np.ndarray
    names: str | None = None
    files: tuple[Path, ...] = field(default_factory=tuple)

    def __post_init__(self):
        self.mass = np.asarray(self.mass, dtype=float)
        self.stiffness = np.asarray(self.stiffness, dtype=float)
        self.coords = np.asarray(self.coords, dtype=float).reshape(-1, 3)
        self.dof_type = np.asarray(self.dof_type).astype(int)
        n = self.mass.shape[0]
        if (self.mass.shape != (n, n) or self.stiffness.shape != (n, n)
                or self.coords.shape != (n, 3) or self.dof_type.shape != (n,)):
            raise ValueError(
                f"inconsistent suspension sizes: M {self.mass.shape}, K {self.stiffness.shape}, "
                f"coords {self.coords.shape}, types {self.dof_type.shape}")

    @property
    def n(self) -> int:
        """Number of DOFs (``i_suspsize`` / ``suspsz`` of the deck)."""
        return self.mass.shape[0]


# --------------------------------------------------------------------------- reading
def detect_file_set(dirpath: str | Path) -> str:
    """Which name set a directory holds: ``"v51"`` or ``"v64"``.

    A complete set wins.  Decision: when both sets are complete (``hga``
    writes both), ``"v64"`` is used, the names of the public legacy program
    that fixes the format; pass ``names=`` to :func:`read_suspension` to choose.
    A partial set raises ``InputError`` naming the first missing file.
    """
    d = Path(dirpath)
    complete = [k for k in ("v64", "v51") if all((d / f).is_file() for f in FILE_SETS[k])]
    if complete:
        return complete[0]
    for key in ("v64", "v51"):
        present = [f for f in FILE_SETS[key] if os.path.lexists(d / f)]
        for f in present:
            check_input_file(d / f, "suspension file")
        if present:
            missing = [f for f in FILE_SETS[key] if f not in present][0]
            raise InputError(d / missing, None,
                             f"suspension file missing ({', '.join(present)} present)")
    raise InputError(d / FILE_SETS["v64"][1], None,
                     "no suspension files: need susp_K.dat, susp_M.dat, susp_cords.dat "
                     "(or mass.txt, stiffness.txt, coords.txt)")


def _count_records(path: Path) -> int:
    text = read_input_text(path, "suspension file")
    return sum(1 for line in text.splitlines() if line.strip())


def _size_from_files(kpath: Path, mpath: Path, cpath: Path) -> int:
    """The model size when the caller gives none: the coordinates file's records.

    When the stiffness and mass files agree on another number of one-line rows, the
    coordinates file is the odd one out and is named in the error (rather than a
    stiffness row that seems too long)."""
    size = _count_records(cpath)
    if size == 0:
        raise InputError(cpath, None, "empty suspension coordinates file")
    nk, nm = _count_records(kpath), _count_records(mpath)
    if nk == nm != size and nk > 0:
        first = next(ln for ln in read_input_text(kpath).splitlines() if ln.strip())
        if len(_tokenize_record(first)[0]) == nk:
            line = size if size > nk else None
            raise InputError(cpath, line, (
                f"{size} DOF lines, but {kpath.name} and {mpath.name} hold {nk} x {nk} matrices: "
                f"the coordinates file has {'extra' if size > nk else 'missing'} lines"), "DOF lines")
    return size


def _check_rest_of_record(f: ListDirectedFile, consumed_on_last: int, what: str, n: int) -> None:
    """Error if the last record touched holds more values than the read consumed."""
    line = f.last_lines[-1]
    tokens, _ = _tokenize_record(f.lines[line - 1])
    if len(tokens) > consumed_on_last:
        raise f.error(
            f"{what} has more than {n} values (found {len(tokens) - consumed_on_last} extra on this "
            f"line): wrong matrix size, the suspension size is {n}", line, what)


def _check_no_more_records(f: ListDirectedFile, n: int, kind: str) -> None:
    while not f.at_end():
        line = f.line_no
        text = f.skip("record")
        if text.strip():
            raise f.error(f"more than {n} {kind} in the file: wrong matrix size, "
                          f"the suspension size is {n}", line)


def _read_row(f: ListDirectedFile, specs, what: str, n: int, n_values: int, noun: str,
              where: str = "") -> tuple[list, int]:
    """One record of ``specs`` (row ``what`` = "row 3" / "DOF 3" of ``n``) with the checks
    shared by the matrix and coordinates files: present, no extra values on its last
    line (``n_values`` expected), every real finite ("non-finite ``noun`` v``where``").
    Returns the values and the record's first line."""
    if f.at_end():
        raise f.error(f"{what} of {n} missing (end of file): wrong matrix size, "
                      f"the suspension size is {n}", f.line_no, specs[0][0])
    start = f.line_no
    vals = f.read(specs)
    last = f.last_lines[-1]
    _check_rest_of_record(f, sum(1 for ln in f.last_lines if ln == last), what, n_values)
    for j, ((field_name, kind), v) in enumerate(zip(specs, vals)):
        if kind is float and not math.isfinite(v):
            raise f.error(f"non-finite {noun} {v!r}{where}", f.last_lines[j], field_name)
    return vals, start


def _read_matrix(path: Path, n: int, sym: str) -> tuple[np.ndarray, list[int]]:
    """Read n rows of n reals list-directed; returns the matrix and each row's first line."""
    f = ListDirectedFile(path)
    a = np.empty((n, n))
    first_lines: list[int] = []
    for i in range(n):
        specs = [(f"{sym}({i + 1},{j + 1})", float) for j in range(n)]
        a[i], start = _read_row(f, specs, f"row {i + 1}", n, n, "value", f" in row {i + 1}")
        first_lines.append(start)
    _check_no_more_records(f, n, "rows")
    return a, first_lines


def _read_coords(path: Path, n: int) -> tuple[np.ndarray, np.ndarray]:
    f = ListDirectedFile(path)
    xyz = np.empty((n, 3))
    types = np.empty(n, dtype=int)
    for i in range(n):
        specs = [(f"x({i + 1})", float), (f"y({i + 1})", float), (f"z({i + 1})", float),
                 (f"type({i + 1})", int)]
        vals, _ = _read_row(f, specs, f"DOF {i + 1}", n, 4, "coordinate")
        xyz[i] = vals[:3]
        types[i] = vals[3]
    _check_no_more_records(f, n, "DOF lines")
    return xyz, types


def read_model_files(mpath: Path, kpath: Path, cpath: Path, size: int, *, size_label: str,
                     size_field: str, mass_label: str, stiffness_first: bool):
    """M and K (``size`` x ``size``), the coordinates and DOF types of one reduced model.

    Shared by the suspension and the v5.1 disk files (same formats and checks): the
    matrices are read in the program's order (K first for the suspension), then the
    coordinates; an asymmetric M raises ``InputError`` at its worst entry.  Returns
    ``(m, k, xyz, types)``.
    """
    if size < 1:
        raise InputError(cpath, None, f"{size_label} must be at least 1, got {size}", size_field)
    if stiffness_first:
        k, _ = _read_matrix(kpath, size, "K")
    m, mlines = _read_matrix(mpath, size, "M")
    if not stiffness_first:
        k, _ = _read_matrix(kpath, size, "K")
    xyz, types = _read_coords(cpath, size)
    rel, i, j = symmetry_defect(m)
    if rel > SYMMETRY_RTOL:
        raise InputError(mpath, mlines[i], (
            f"{mass_label} not symmetric: M({i + 1},{j + 1}) = {float(m[i, j])!r} but "
            f"M({j + 1},{i + 1}) = {float(m[j, i])!r} (relative defect {rel:.3g} > {SYMMETRY_RTOL:g})"),
            f"M({i + 1},{j + 1})")
    return m, k, xyz, types


def symmetry_defect(a: np.ndarray) -> tuple[float, int, int]:
    """``(max|A-A^T| / max|A|, i, j)`` with (i, j) the worst 0-based entry."""
    d = np.abs(a - a.T)
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    if scale == 0.0 or d.size == 0:
        return 0.0, 0, 0
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    return float(d[i, j]) / scale, int(i), int(j)


def read_suspension(dirpath: str | Path = ".", size: int | None = None,
                    names: str | None = None) -> SuspensionMatrices:
    """Read a suspension model from ``dirpath`` as the legacy program reads it.

    ``size`` is the deck's ``i_suspsize`` (6.4) / ``suspsz`` (v5.1); when
    ``None`` it is the number of non-blank records of the coordinates file.
    ``names`` selects the set (``"v51"``/``"v64"``); ``None`` auto-detects it
    (:func:`detect_file_set`).  Every problem raises ``InputError`` naming the
    file, the line and the field.
    """
    d = Path(dirpath)
    if names is None:
        names = detect_file_set(d)
        other = "v51" if names == "v64" else "v64"
        if all((d / f).is_file() for f in FILE_SETS[other]) and any(
                (d / a).read_bytes() != (d / b).read_bytes()
                for a, b in zip(FILE_SETS[names], FILE_SETS[other])):
            log.warning("%s: both suspension file sets are present and differ; reading %s",
                        d, ", ".join(FILE_SETS[names]))
    if names not in FILE_SETS:
        raise ValueError(f"unknown suspension file set {names!r} (v51 or v64)")
    mpath, kpath, cpath = (d / f for f in FILE_SETS[names])
    for p in (kpath, mpath, cpath):
        check_input_file(p, "suspension file")
    if size is None:
        size = _size_from_files(kpath, mpath, cpath)
    m, k, xyz, types = read_model_files(mpath, kpath, cpath, size, size_label="suspension size",
                                        size_field="i_suspsize", mass_label="mass matrix",
                                        stiffness_first=True)
    rel, i, j = symmetry_defect(k)
    if rel > SYMMETRY_RTOL:
        log.warning("%s: stiffness matrix not symmetric (worst K(%d,%d), relative defect %.3g): "
                    "the solver factorises it as it is, the energy of the model is not conserved",
                    kpath.name, i + 1, j + 1, rel)
    check_definiteness(m, k, mpath, kpath)
    return SuspensionMatrices(m, k, xyz, types, names=names, files=(mpath, kpath, cpath))


#: Relative tolerance of the definiteness checks (eigenvalues below ``-tol * max|eig|``).
DEFINITENESS_RTOL = 1e-9


def check_definiteness(m: np.ndarray, k: np.ndarray, mpath: Path, kpath: Path, row_lines=None) -> None:
    """Physical sanity of a reduced model's matrices.

    A negative diagonal entry of M or K (a negative mass or a spring that pushes away)
    is an InputError at its row; a mass matrix that is not positive semi-definite too.
    A stiffness matrix with negative eigenvalues (an unstable structure; the symmetric
    part is tested) is an InputError when all of them are negative, else a warning.
    """
    for a, path, sym in ((m, mpath, "M"), (k, kpath, "K")):
        d = np.diag(a)
        bad = np.flatnonzero(d < 0.0)
        if bad.size:
            i = int(bad[0])
            what = "mass" if sym == "M" else "stiffness"
            raise InputError(path, _row_line(path, i), (
                f"negative diagonal {what} {sym}({i + 1},{i + 1}) = {float(d[i])!r}: a {what} "
                f"matrix needs diagonal entries >= 0"), f"{sym}({i + 1},{i + 1})")
    for a, path, sym in ((m, mpath, "M"), (k, kpath, "K")):
        with np.errstate(over="ignore"):
            finite = bool(np.all(np.isfinite(a + a.T)))
        if not finite:
            raise InputError(path, None, f"values too large (|{sym}| near {float(np.max(np.abs(a))):.3g}): "
                             "the matrix overflows in double precision", sym)
    ev = np.linalg.eigvalsh(0.5 * (m + m.T))
    scale = float(np.max(np.abs(ev))) if ev.size else 0.0
    if scale > 0.0 and ev[0] < -DEFINITENESS_RTOL * scale:
        raise InputError(mpath, None, (
            f"the mass matrix is not positive semi-definite (eigenvalue {float(ev[0]):.6g}, largest "
            f"{scale:.6g}): no physical mass distribution has it"), "M")
    ev = np.linalg.eigvalsh(0.5 * (k + k.T))
    scale = float(np.max(np.abs(ev))) if ev.size else 0.0
    if scale > 0.0:
        neg = int(np.sum(ev < -DEFINITENESS_RTOL * scale))
        if neg == ev.size:
            raise InputError(kpath, None, (
                "the stiffness matrix is negative definite (every eigenvalue < 0, largest "
                f"{float(ev[-1]):.6g}): signs flipped?"), "K")
        if neg:
            log.warning("%s: the stiffness matrix has %d negative eigenvalue(s) (lowest %.6g): the "
                        "structure is unstable in those modes", kpath.name, neg, float(ev[0]))


def _row_line(path: Path, i: int) -> int | None:
    """Line of row ``i`` (0-based) when the file holds one row per non-blank line."""
    try:
        lines = [n for n, ln in enumerate(read_input_text(path).splitlines(), 1) if ln.strip()]
    except InputError:
        return None
    return lines[i] if i < len(lines) else None


# --------------------------------------------------------------------------- writing
def format_real(v: float) -> str:
    """Shortest round-trip decimal of ``v`` that a list-directed READ accepts."""
    v = float(v)
    if not math.isfinite(v):
        raise ValueError(f"cannot write a non-finite value ({v!r}) to a suspension file")
    return repr(v)


def matrix_text(a: np.ndarray) -> str:
    """One row per line, values separated by one blank (``docs/file-formats.md`` §8.4)."""
    return "".join(" ".join(format_real(v) for v in row) + "\n" for row in np.asarray(a, float))


def coords_text(coords: np.ndarray, dof_type: np.ndarray) -> str:
    """``x y z type`` per DOF, the type an integer literal."""
    out = []
    for (x, y, z), t in zip(np.asarray(coords, float), np.asarray(dof_type)):
        if int(t) != t:
            raise ValueError(f"DOF type must be an integer, got {t!r}")
        out.append(f"{format_real(x)} {format_real(y)} {format_real(z)} {int(t)}\n")
    return "".join(out)


def write_texts_atomically(files: Mapping[str | Path, str]) -> list[Path]:
    """Write several text files so that either all are replaced or none is.

    Each text goes to a temporary file in its target directory first; the
    renames happen only after every temporary file was written (an error
    removes the temporaries and leaves the previous files untouched).
    """
    tmp: list[tuple[Path, Path]] = []
    try:
        for target, text in files.items():
            target = Path(target)
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
            with os.fdopen(fd, "w", newline="\n") as fh:
                fh.write(text)
            tmp.append((Path(name), target))
    except BaseException:
        for t, _ in tmp:
            t.unlink(missing_ok=True)
        raise
    for t, target in tmp:
        os.replace(t, target)
    return [target for _, target in tmp]


def write_suspension(dirpath: str | Path, susp: SuspensionMatrices, names: str = "v51") -> list[Path]:
    """Write ``susp`` into ``dirpath`` under ``names``: ``"v51"``, ``"v64"`` or ``"both"``.

    All files are replaced together or not at all; returns the paths written.
    """
    keys = ("v51", "v64") if names == "both" else (names,)
    for k in keys:
        if k not in FILE_SETS:
            raise ValueError(f"unknown suspension file set {names!r} (v51, v64 or both)")
    texts = (matrix_text(susp.mass), matrix_text(susp.stiffness), coords_text(susp.coords, susp.dof_type))
    d = Path(dirpath)
    files: dict[Path, str] = {}
    for k in keys:
        for fname, text in zip(FILE_SETS[k], texts):
            files[d / fname] = text
    return write_texts_atomically(files)
