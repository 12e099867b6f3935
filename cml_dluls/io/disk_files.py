"""The v5.1 disk matrix files ``disk_mass.txt``, ``disk_stiffness.txt``, ``disk_coords.txt``.

docs/file-formats.md §3, disk menu: "the disk matrices are read from
disk_mass.txt, disk_stiffness.txt, disk_coords.txt (formats as the suspension
files) of size disksize".  So the records are those of ``mass.txt`` /
``stiffness.txt`` / ``coords.txt`` (docs/file-formats.md §5): n rows of n
reals each, and n lines ``x y z type`` (mm; DOF type 1..6), read list-directed
with the same checks (wrong size, non-finite values, asymmetric mass) and the
same :class:`~cml_dluls.errors.InputError` messages naming file, line and field.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .suspension_files import read_model_files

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
    m, k, xyz, types = read_model_files(mpath, kpath, cpath, size, size_label="disksize",
                                        size_field="disksize", mass_label="disk mass matrix",
                                        stiffness_first=False)
    return DiskMatrices(m, k, xyz, types, files=(mpath, kpath, cpath))
