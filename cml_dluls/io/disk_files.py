"""The v5.1 disk matrix files ``disk_mass.txt``, ``disk_stiffness.txt``, ``disk_coords.txt``.

``dynamics-def-v51.md``, disk menu: "the disk matrices are read from
disk_mass.txt, disk_stiffness.txt, disk_coords.txt (formats as the suspension
files) of size disksize".  So the records are those of ``mass.txt`` /
``stiffness.txt`` / ``coords.txt`` (``legacy-inputs.md`` section 3): n rows of n
reals each, and n lines ``x y z type`` (mm; DOF type 1..6), read list-directed
with the same checks (wrong size, non-finite values, asymmetric mass) and the
same :class:`~cml_dluls.errors.InputError` messages naming file, line and field.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .suspension_files import SYMMETRY_RTOL, _read_coords, _read_matrix, symmetry_defect

__all__ = ["DiskMatrices", "DISK_FILES", "read_disk_files"]

#: mass, stiffness, coordinates
DISK_FILES = ("disk_mass.txt", "disk_stiffness.txt", "disk_coords.txt")


@dataclass
class DiskMatrices:
    """A reduced disk model (mm, kg, s, mN like the suspension files)."""
    mass: np.ndarray
    stiffness: np.ndarray
    coords: np.ndarray     #: (n, 3) node position (mm) of each DOF
    dof_type: np.ndarray   #: (n,) 1/2/3 translation, 4/5/6 rotation
    files: tuple = ()

    @property
    def n(self) -> int:
        return self.mass.shape[0]


def read_disk_files(paths, size: int) -> DiskMatrices:
    """Read the three v5.1 disk files (``paths``: mass, stiffness, coords) of ``size`` DOFs."""
    mpath, kpath, cpath = (Path(p) for p in paths)
    for p in (mpath, kpath, cpath):
        if not p.is_file():
            raise InputError(p, None, "disk matrix file not found")
    if size < 1:
        raise InputError(cpath, None, f"disksize must be at least 1, got {size}", "disksize")
    m, mlines = _read_matrix(mpath, size, "M")
    k, _ = _read_matrix(kpath, size, "K")
    xyz, types = _read_coords(cpath, size)
    rel, i, j = symmetry_defect(m)
    if rel > SYMMETRY_RTOL:
        raise InputError(mpath, mlines[i], (
            f"disk mass matrix not symmetric: M({i + 1},{j + 1}) = {float(m[i, j])!r} but "
            f"M({j + 1},{i + 1}) = {float(m[j, i])!r} (relative defect {rel:.3g})"),
            f"M({i + 1},{j + 1})")
    return DiskMatrices(m, k, xyz, types, files=(mpath, kpath, cpath))
