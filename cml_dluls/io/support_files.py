"""The 6.4 disk-support matrix files: hub_*.dat, hsng_*.dat, base_*.dat.

docs/file-formats.md §2.18-§2.23 (the deck rows that tie them together) and the
support-file entry of §2: for each body (hub, housing, base plate) three files of
the body's DOF count n (``no_hub_dofs``, ``no_hsng_dofs``, ``no_base_dofs`` of the
deck): ``*_M.dat`` and ``*_K.dat``, n records of n reals (row i of the mass /
stiffness matrix, SI: kg and N/m, since the hub DOFs are merged with the disk
plate's metre DOFs), and ``*_cords.dat``, n records ``x y z dir`` (node position,
m, and the translation direction 1/2/3 of the DOF, which maps the shock direction
onto it).  Read list-directed with the suspension files' checks (size, non-finite
values, asymmetric mass); every problem is an InputError naming file, line and
field.  :func:`check_support_deck` checks the deck's DOF indices against them.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .listdirected import check_input_file
from .suspension_files import read_model_files

__all__ = ["BodyMatrices", "SUPPORT_BODIES", "support_file_names", "read_support_body",
           "write_support_files",
           "read_support_files", "check_support_deck"]

#: body key, file prefix, what it is, deck count field
SUPPORT_BODIES = (("hub", "hub", "rotor hub", "spindle.no_hub_dofs"),
                  ("housing", "hsng", "motor housing", "spindle.no_hsng_dofs"),
                  ("base", "base", "base plate", "base.no_base_dofs"))


def support_file_names(prefix: str) -> tuple[str, str, str]:
    """``(M, K, cords)`` file names of one body."""
    return f"{prefix}_M.dat", f"{prefix}_K.dat", f"{prefix}_cords.dat"


@dataclass
class BodyMatrices:
    """One support body's reduced model (SI)."""
    mass: np.ndarray
    stiffness: np.ndarray
    coords: np.ndarray      #: (n, 3) node position of each DOF (m)
    direction: np.ndarray   #: (n,) translation direction 1/2/3 of each DOF
    files: tuple = ()

    @property
    def n(self) -> int:
        return int(self.mass.shape[0])


def read_support_body(directory, prefix: str, size: int, what: str, size_field: str) -> BodyMatrices:
    """Read ``<prefix>_M.dat``, ``_K.dat``, ``_cords.dat`` of ``size`` DOFs from ``directory``."""
    d = Path(directory)
    mpath, kpath, cpath = (d / n for n in support_file_names(prefix))
    for p in (mpath, kpath, cpath):
        check_input_file(p, f"{what} file")
    if size < 1:
        raise InputError(cpath, None, f"{size_field} = {size}: the {what} needs at least 1 DOF",
                         size_field)
    m, k, xyz, dirs = read_model_files(mpath, kpath, cpath, size, size_label=size_field,
                                       size_field=size_field, mass_label=f"{what} mass matrix",
                                       stiffness_first=False)
    bad = np.flatnonzero((dirs < 1) | (dirs > 3))
    if bad.size:
        i = int(bad[0])
        raise InputError(cpath, i + 1, (
            f"DOF {i + 1}: direction {int(dirs[i])} is not a translation 1, 2 or 3 (the shock "
            "direction is mapped onto the support DOFs by it)"), f"dir({i + 1})")
    return BodyMatrices(m, k, xyz, dirs.astype(int), files=(mpath, kpath, cpath))


def read_support_files(directory, deck) -> dict[str, BodyMatrices]:
    """The bodies ``supp_opt`` needs (1: hub; 2: + housing; 3: + base plate), checked
    against the deck (:func:`check_support_deck`)."""
    level = int(deck.support.supp_opt)
    sizes = {"hub": int(deck.spindle.no_hub_dofs), "housing": int(deck.spindle.no_hsng_dofs),
             "base": int(deck.base.no_base_dofs)}
    bodies = {}
    for k, (key, prefix, what, fieldname) in enumerate(SUPPORT_BODIES):
        if level >= k + 1:
            bodies[key] = read_support_body(directory, prefix, sizes[key], what, fieldname)
    check_support_deck(deck, bodies)
    return bodies


def _dof_check(deck, path: str, value: int, n: int, what: str, field: str) -> None:
    if not 1 <= int(value) <= n:
        raise deck.error(path, f"{field} = {value} is not a {what} DOF (1..{n})", field)


def check_support_deck(deck, bodies: dict[str, BodyMatrices]) -> None:
    """The deck's support rows against the matrices: DOF indices in range and distinct where
    the legacy merges or reorders them, the disk mesh a multiple of the interface rows, the
    housing angles increasing (the hub nodes are located between them)."""
    hub = bodies["hub"]
    nh = hub.n
    rows = deck.hub.disk_intf
    n_ang = int(deck.disk.no_ang_elem)
    if n_ang % len(rows):
        raise deck.error("len(hub.disk_intf)", (
            f"no_disk_intf_dofs = {len(rows)} does not divide the {n_ang} angular nodes of the disk "
            "(the interface nodes are spread evenly around the clamp radius)"), "no_disk_intf_dofs")
    seen: dict[int, str] = {}

    def claim(path, value, field):
        if int(value) in seen:
            raise deck.error(path, f"{field} = {value}: hub DOF already used as {seen[int(value)]}",
                             field)
        seen[int(value)] = field

    for i, r in enumerate(rows):
        for f in ("disk_dof1", "disk_dof2", "hub_dof"):
            _dof_check(deck, f"hub.disk_intf[{i}].{f}", getattr(r, f), nh, "hub", f)
        claim(f"hub.disk_intf[{i}].hub_dof", r.hub_dof, "hub_dof")
        if int(hub.direction[r.hub_dof - 1]) != 3:
            raise deck.error(f"hub.disk_intf[{i}].hub_dof", (
                f"hub_dof = {r.hub_dof} is not a z DOF (hub_cords.dat direction "
                f"{int(hub.direction[r.hub_dof - 1])}); it carries the disk's w"), "hub_dof")
    names = ("ljx", "ljy", "ljz", "ujx", "ujy", "ujz", "tx", "ty", "tz")
    if not deck.hub.nodes:
        raise deck.error("len(hub.nodes)", "the hub needs at least one bearing node "
                                           "(no_crcm_node_hub >= 1)", "no_crcm_node_hub")
    for i, node in enumerate(deck.hub.nodes):
        for f in names:
            _dof_check(deck, f"hub.nodes[{i}].{f}", getattr(node, f), nh, "hub", f)
            claim(f"hub.nodes[{i}].{f}", getattr(node, f), f)
    if "housing" not in bodies:
        return
    hs = bodies["housing"]
    nodes = deck.housing.nodes
    if not nodes:
        raise deck.error("len(housing.nodes)", "the housing needs at least one bearing node "
                                               "(no_crcm_node_hsng >= 1)", "no_crcm_node_hsng")
    used: set[int] = set()
    last = None
    for i, node in enumerate(nodes):
        if last is not None and not node.ang > last:
            raise deck.error(f"housing.nodes[{i}].ang", (
                f"angle {node.ang} deg does not follow {last} deg (the housing nodes must be in "
                "increasing angle order)"), "ang")
        last = node.ang
        for f in names:
            v = getattr(node, f)
            _dof_check(deck, f"housing.nodes[{i}].{f}", v, hs.n, "housing", f)
            if int(v) in used:
                raise deck.error(f"housing.nodes[{i}].{f}", f"{f} = {v}: housing DOF used twice", f)
            used.add(int(v))
    if "base" not in bodies:
        return
    bs = bodies["base"]
    if not deck.base.nodes:
        raise deck.error("len(base.nodes)", "the base plate needs at least one interface node "
                                            "(no_base_intf_node >= 1)", "no_base_intf_node")
    bused: set[int] = set()
    for i, node in enumerate(deck.base.nodes):
        for f in ("bx", "by", "bz"):
            v = getattr(node, f)
            _dof_check(deck, f"base.nodes[{i}].{f}", v, bs.n, "base-plate", f)
            if int(v) in bused:
                raise deck.error(f"base.nodes[{i}].{f}", f"{f} = {v}: base-plate DOF used twice", f)
            bused.add(int(v))
        for f in ("hx", "hy", "hz"):
            v = getattr(node, f)
            _dof_check(deck, f"base.nodes[{i}].{f}", v, hs.n, "housing", f)
            if int(v) in used:
                raise deck.error(f"base.nodes[{i}].{f}", (
                    f"{f} = {v}: housing DOF already a bearing or interface DOF"), f)
            used.add(int(v))


def write_support_files(directory, bodies: dict[str, BodyMatrices]) -> list[Path]:
    """Write each body's ``*_M.dat``, ``*_K.dat``, ``*_cords.dat`` (one record per DOF,
    ``repr`` reals, so they read back exactly); returns the paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for key, prefix, _, _ in SUPPORT_BODIES:
        if key not in bodies:
            continue
        b = bodies[key]
        mname, kname, cname = (d / n for n in support_file_names(prefix))
        for path, mat in ((mname, b.mass), (kname, b.stiffness)):
            path.write_text("".join(" ".join(repr(float(v)) for v in row) + "\n" for row in mat))
        cname.write_text("".join(f"{float(x)!r} {float(y)!r} {float(z)!r} {int(t)}\n"
                                 for (x, y, z), t in zip(b.coords, b.direction)))
        out += [mname, kname, cname]
    return out
