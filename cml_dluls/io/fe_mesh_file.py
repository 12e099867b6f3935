"""The FE mesh file (``cml-dluls fe-mesh --save FILE``, ``--fe-mesh FILE``): a numpy ``.npz``
archive (docs/file-formats.md §10).

Entries: ``format`` (the string :data:`FORMAT`), ``version`` (integer, :data:`VERSION`),
``nodes`` (N, 2) float node coordinates x/L, y/L; ``tris`` (M, 3) integer node indices of
the linear triangles (0-based); ``lines`` (S, 2) integer node pairs of the constrained edges
(rail and wall lines, outline); ``yl`` the slider width W/L; optionally ``note``, a text
line saying how the mesh was made.  The archive holds no pickled objects
(read with ``allow_pickle=False``).

:func:`read_fe_mesh` checks what a mesh needs before any solver sees it: the tag and
version, the shapes and dtypes, finite coordinates inside the slider 0 <= x <= 1,
0 <= y <= W/L, node indices within 0..N-1, and triangles of non-zero area; a file that
fails raises :class:`~cml_dluls.errors.InputError` naming the file and the entry.  The
reader returns plain arrays (:class:`MeshArrays`); the FE mesh object is built from them
above this layer.
"""
from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

__all__ = ["FORMAT", "VERSION", "SUFFIX", "MeshArrays", "read_fe_mesh", "write_fe_mesh"]

#: the ``format`` tag of the file
FORMAT = "cml-dluls-fe-mesh"
#: the layout version this reader reads and the writer writes
VERSION = 1
#: the file name suffix of a mesh file
SUFFIX = ".npz"
#: how far outside the slider rectangle a node may lie (units of L)
OUTLINE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MeshArrays:
    """The arrays of a mesh file (see the module docstring)."""

    nodes: np.ndarray
    tris: np.ndarray
    lines: np.ndarray
    yl: float
    note: str = ""

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])


def write_fe_mesh(path, nodes, tris, lines, yl: float, note: str = "") -> Path:
    """Write a mesh file to ``path`` (the name as given, no suffix added); returns the path."""
    path = Path(path)
    arrays = {"format": np.array(FORMAT), "version": np.array(VERSION, dtype=np.int64),
              "nodes": np.asarray(nodes, dtype=np.float64),
              "tris": np.asarray(tris, dtype=np.int64),
              "lines": np.asarray(lines, dtype=np.int64).reshape(-1, 2),
              "yl": np.array(float(yl)), "note": np.array(str(note))}
    with open(path, "wb") as f:
        np.savez_compressed(f, **arrays)
    return path


def _bad(path, message, field=None):
    return InputError(path, None, message, field)


def _entry(data, path, name, required=True):
    if name not in data.files:
        if required:
            raise _bad(path, f"not an FE mesh file: no entry '{name}'", name)
        return None
    try:
        return data[name]
    except ValueError:
        raise _bad(path, f"entry '{name}' holds pickled objects (not a mesh array)",
                   name) from None
    except (OSError, zipfile.BadZipFile, EOFError) as exc:
        raise _bad(path, f"entry '{name}' cannot be read ({exc})", name) from None


def _index_array(a, path, name, width):
    if a.ndim != 2 or a.shape[1] != width:
        raise _bad(path, f"entry '{name}' must be an (n, {width}) array, got shape "
                         f"{tuple(a.shape)}", name)
    if not np.issubdtype(a.dtype, np.integer):
        raise _bad(path, f"entry '{name}' must hold integer node indices, got {a.dtype}", name)
    return a.astype(np.int64)


def read_fe_mesh(path) -> MeshArrays:
    """Read and check a mesh file (module docstring); InputError on a bad file."""
    path = Path(path)
    if path.is_dir():
        raise _bad(path, "is a directory, not an FE mesh file")
    if not path.is_file():
        raise _bad(path, "FE mesh file not found")
    try:
        data = np.load(path, allow_pickle=False)
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise _bad(path, f"not an FE mesh file (.npz archive): {exc}") from None
    if not isinstance(data, np.lib.npyio.NpzFile):
        raise _bad(path, "not an FE mesh file: a single .npy array, not an .npz archive")
    with data:
        tag = _entry(data, path, "format")
        if tag.shape != () or str(tag) != FORMAT:
            raise _bad(path, f"not an FE mesh file: format tag {str(tag)[:40]!r}, expected "
                             f"{FORMAT!r}", "format")
        version = _entry(data, path, "version")
        if version.shape != () or not np.issubdtype(version.dtype, np.integer) \
                or int(version) != VERSION:
            raise _bad(path, f"FE mesh file version {version!r} not readable (this reader: "
                             f"{VERSION})", "version")
        nodes = _entry(data, path, "nodes")
        tris = _entry(data, path, "tris")
        lines = _entry(data, path, "lines")
        yl = _entry(data, path, "yl")
        note = _entry(data, path, "note", required=False)
    if nodes.ndim != 2 or nodes.shape[1] != 2 or nodes.shape[0] < 3:
        raise _bad(path, f"entry 'nodes' must be an (N >= 3, 2) array, got shape "
                         f"{tuple(nodes.shape)}", "nodes")
    if not np.issubdtype(nodes.dtype, np.floating) and not np.issubdtype(nodes.dtype, np.integer):
        raise _bad(path, f"entry 'nodes' must hold numbers, got {nodes.dtype}", "nodes")
    nodes = nodes.astype(np.float64)
    if not np.isfinite(nodes).all():
        raise _bad(path, "entry 'nodes' holds a value that is not finite", "nodes")
    if yl.shape != () or not np.issubdtype(yl.dtype, np.number) or not \
            (np.isfinite(float(yl)) and float(yl) > 0.0):
        raise _bad(path, f"entry 'yl' must be one finite number > 0 (W/L), got {yl!r}", "yl")
    yl = float(yl)
    tol = OUTLINE_TOLERANCE
    out = ((nodes[:, 0] < -tol) | (nodes[:, 0] > 1.0 + tol)
           | (nodes[:, 1] < -tol) | (nodes[:, 1] > yl + tol))
    if out.any():
        k = int(np.argmax(out))
        raise _bad(path, f"node {k} at ({nodes[k, 0]:.6g}, {nodes[k, 1]:.6g}) lies outside the "
                         f"slider 0 <= x <= 1, 0 <= y <= {yl:.6g} (units of L)", "nodes")
    n = nodes.shape[0]
    tris = _index_array(tris, path, "tris", 3)
    lines = _index_array(lines, path, "lines", 2)
    if tris.shape[0] == 0:
        raise _bad(path, "entry 'tris' holds no triangle", "tris")
    for name, a in (("tris", tris), ("lines", lines)):
        if a.size and (a.min() < 0 or a.max() >= n):
            bad = int(a.min()) if a.min() < 0 else int(a.max())
            raise _bad(path, f"entry '{name}' refers to node {bad}, outside 0..{n - 1}", name)
    p = nodes[tris]
    area2 = ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
             - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))
    if (area2 == 0.0).any():
        k = int(np.argmax(area2 == 0.0))
        raise _bad(path, f"triangle {k} has zero area", "tris")
    text = ""
    if note is not None:
        text = str(note) if note.shape == () else ""
    return MeshArrays(nodes=nodes, tris=tris, lines=lines, yl=yl, note=text)
