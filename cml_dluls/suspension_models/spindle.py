"""Small lumped models of the disk supports: rotating hub, FDB spindle, base plate.

Builds the matrices of ``hub_*.dat``, ``hsng_*.dat``, ``base_*.dat`` (SI: kg, N/m, m)
and the deck rows that tie them together (docs/file-formats.md §2.20-§2.23), for
the supp_opt 1-3 disk supports of docs/numerics.md §11.1.  Every DOF is a nodal
translation (the support files allow only x, y, z), so each body is a space truss:
lumped masses at its nodes, joined by axial springs k = E A / L between every
pair of its nodes (non-coplanar nodes, so the body is stiff in every direction
but keeps its six rigid-body motions; the bearings and the mounts hold it).

Geometry (z along the spindle axis, the disk plane at z = 0, lengths scaled by the
disk clamp radius ri of the deck):

* **hub** (rotating): ``n_intf`` clamp-ring nodes at (ri, 360 k / n_intf deg, 0) carry
  the disk (their z DOFs are the disk interface, their x, y the disk-centre motion);
  per bearing ``n_hub_nodes`` nodes: lower journal at radius ``r_journal`` ri, z =
  ``z_lower`` ri, upper journal at z = ``z_upper`` ri, thrust plate at radius
  ``r_thrust`` ri, z = ``z_thrust`` ri.  Mass ``hub_mass`` (kg) shared equally.
* **housing / sleeve** (stationary, supp_opt >= 2): ``n_hsng_nodes`` nodes per bearing
  at the same radii and heights, and ``n_flange`` flange nodes at radius ``r_flange`` ri,
  z = ``z_flange`` ri.  Mass ``hsng_mass``.  With supp_opt 2 the flange is held to the
  ground by springs ``k_mount`` (x, y, z); with supp_opt 3 the flange nodes are the
  base-plate interface.
* **base plate** (supp_opt 3): a two-layer 3 x 3 node grid of pitch ``r_flange`` ri
  (the four edge-middle nodes of the top layer are the flange nodes), thickness
  ``t_base`` ri, mass ``base_mass``; its four bottom corners are held by ``k_mount``.
* **fluid bearings**: journal K = diag(k_journal, k_journal, 0) with cross-coupling
  K_xy = -K_yx = ``k_cross``; thrust K = diag(0, 0, k_thrust); damping likewise
  (c_journal, c_thrust); the whole bearing's coefficients (the simulator divides
  them among the nodes).

Defaults: a 95 mm-class drive hub (ri = 12.5 mm: hub 25 g, housing 30 g, base 60 g,
steel-like truss E A = 2e11 * 2e-6 N), bearings 2e6 N/m radial per journal,
3e6 N/m axial, 100 N s/m.  :func:`spindle_model` returns the bodies and rows,
:func:`apply_to_deck` puts the rows into a 6.4 deck.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from ..io.support_files import BodyMatrices

__all__ = ["SpindleParams", "SupportModel", "spindle_model", "apply_to_deck", "truss_matrices"]


@dataclass(frozen=True)
class SpindleParams:
    """Parameters of the lumped support models (SI; lengths in units of ri)."""
    n_intf: int = 16            #: clamp-ring nodes (disk interface rows; divides n_ang_elem)
    n_hub_nodes: int = 4        #: hub nodes per bearing
    n_hsng_nodes: int = 8       #: housing nodes per bearing
    n_flange: int = 4           #: housing flange nodes (base-plate interface)
    r_journal: float = 0.4
    r_thrust: float = 0.6
    r_flange: float = 1.2
    z_upper: float = -0.2
    z_lower: float = -0.8
    z_thrust: float = -0.9
    z_flange: float = -1.0
    t_base: float = 0.2
    hub_mass: float = 0.025     #: kg
    hsng_mass: float = 0.030    #: kg
    base_mass: float = 0.060    #: kg
    EA: float = 4.0e5           #: truss axial rigidity E A (N)
    k_mount: float = 5.0e7      #: ground springs of the mounts (N/m)
    k_journal: float = 2.0e6    #: N/m per journal bearing
    k_cross: float = 0.0        #: N/m
    k_thrust: float = 3.0e6     #: N/m
    c_journal: float = 100.0    #: N s/m
    c_thrust: float = 100.0     #: N s/m


@dataclass
class SupportModel:
    """Bodies and deck rows of one support level (1-based DOF indices in the rows)."""
    level: int
    bodies: dict                                   #: "hub", "housing", "base" -> BodyMatrices
    intf_rows: list = field(default_factory=list)  #: (hub x, hub y, hub z)
    hub_rows: list = field(default_factory=list)   #: (ang deg, 9 DOFs)
    hsng_rows: list = field(default_factory=list)
    base_rows: list = field(default_factory=list)  #: (ang deg, bx, by, bz, hx, hy, hz)
    K_fdb: np.ndarray = None
    C_fdb: np.ndarray = None


def truss_matrices(xyz: np.ndarray, mass: float, EA: float, ground=(), k_ground=0.0):
    """Lumped mass and all-pairs truss stiffness of nodes ``xyz`` (n, 3), DOFs node-major
    (x, y, z); ``ground``: node indices held by springs ``k_ground`` in x, y, z."""
    n = len(xyz)
    M = np.eye(3 * n) * (mass / n)
    K = np.zeros((3 * n, 3 * n))
    for i, j in itertools.combinations(range(n), 2):
        d = xyz[j] - xyz[i]
        L = float(np.linalg.norm(d))
        e = d / L
        k = EA / L * np.outer(e, e)
        a, b = slice(3 * i, 3 * i + 3), slice(3 * j, 3 * j + 3)
        K[a, a] += k
        K[b, b] += k
        K[a, b] -= k
        K[b, a] -= k
    for i in ground:
        K[3 * i:3 * i + 3, 3 * i:3 * i + 3] += np.eye(3) * k_ground
    return M, K


def _ring(n, r, z, ri, phase=0.0):
    a = phase + 2 * np.pi * np.arange(n) / n
    return np.column_stack([r * ri * np.cos(a), r * ri * np.sin(a), np.full(n, z * ri)])


def _body(xyz, M, K) -> BodyMatrices:
    return BodyMatrices(M, K, np.repeat(xyz, 3, axis=0), np.tile([1, 2, 3], len(xyz)))


def _bearing_rows(n, first, p):
    """(ang, 9 DOFs) rows of ``n`` nodes per bearing, nodes numbered bearing-major from
    node index ``first`` (0-based)."""
    rows = []
    for k in range(n):
        ang = int(round(360.0 * k / n))
        dofs = []
        for b in range(3):
            node = first + b * n + k
            dofs += [3 * node + 1, 3 * node + 2, 3 * node + 3]
        rows.append((ang, *dofs))
    return rows


def spindle_model(level: int, ri: float, p: SpindleParams = SpindleParams()) -> SupportModel:
    """The support bodies of ``level`` (1 hub, 2 + housing, 3 + base plate) for clamp radius ``ri`` (m)."""
    if 360 % p.n_hub_nodes or 360 % p.n_hsng_nodes:
        raise ValueError("bearing node counts must divide 360 (integer-degree angles)")
    bear = [(p.r_journal, p.z_lower), (p.r_journal, p.z_upper), (p.r_thrust, p.z_thrust)]
    hub_xyz = np.vstack([_ring(p.n_intf, 1.0, 0.0, ri)] +
                        [_ring(p.n_hub_nodes, r, z, ri) for r, z in bear])
    Mh, Kh = truss_matrices(hub_xyz, p.hub_mass, p.EA)
    model = SupportModel(level, {"hub": _body(hub_xyz, Mh, Kh)})
    model.intf_rows = [(3 * k + 1, 3 * k + 2, 3 * k + 3) for k in range(p.n_intf)]
    model.hub_rows = _bearing_rows(p.n_hub_nodes, p.n_intf, p)
    kj = np.array([[p.k_journal, p.k_cross, 0.0], [-p.k_cross, p.k_journal, 0.0], [0, 0, 0]])
    kt = np.diag([0.0, 0.0, p.k_thrust])
    cj = np.diag([p.c_journal, p.c_journal, 0.0])
    ct = np.diag([0.0, 0.0, p.c_thrust])
    model.K_fdb = np.vstack([kj, kj, kt])
    model.C_fdb = np.vstack([cj, cj, ct])
    if level < 2:
        return model
    fl = _ring(p.n_flange, p.r_flange, p.z_flange, ri)
    hs_xyz = np.vstack([_ring(p.n_hsng_nodes, r, z, ri) for r, z in bear] + [fl])
    nfirst = 3 * p.n_hsng_nodes
    flange = list(range(nfirst, nfirst + p.n_flange))
    Ms, Ks = truss_matrices(hs_xyz, p.hsng_mass, p.EA,
                            ground=flange if level == 2 else (), k_ground=p.k_mount)
    model.bodies["housing"] = _body(hs_xyz, Ms, Ks)
    model.hsng_rows = _bearing_rows(p.n_hsng_nodes, 0, p)
    if level < 3:
        return model
    s = p.r_flange * ri
    zt, zb = p.z_flange * ri, (p.z_flange - p.t_base) * ri
    grid = [(x, y) for y in (-s, 0.0, s) for x in (-s, 0.0, s)]
    b_xyz = np.array([(x, y, zt) for x, y in grid] + [(x, y, zb) for x, y in grid])
    corners = [9 + i for i in (0, 2, 6, 8)]
    Mb, Kb = truss_matrices(b_xyz, p.base_mass, p.EA, ground=corners, k_ground=p.k_mount)
    model.bodies["base"] = _body(b_xyz, Mb, Kb)
    for k, fnode in enumerate(flange):
        hx = hs_xyz[fnode]
        bnode = int(np.argmin(np.linalg.norm(b_xyz - hx, axis=1)))
        if np.linalg.norm(b_xyz[bnode] - hx) > 1e-9 * ri:
            raise ValueError("n_flange must be 4: the flange nodes sit on the base grid")
        ang = int(round(np.degrees(np.arctan2(hx[1], hx[0])) % 360))
        model.base_rows.append((ang, 3 * bnode + 1, 3 * bnode + 2, 3 * bnode + 3,
                                3 * fnode + 1, 3 * fnode + 2, 3 * fnode + 3))
    return model


def apply_to_deck(deck, model: SupportModel) -> None:
    """Write the model's counts and rows into a 6.4 deck (supp_opt = level)."""
    from ..io.deck import BaseInterfaceNode, BearingNode, DiskInterfaceRow
    deck.support.supp_opt = model.level
    sp = deck.spindle
    sp.no_hub_dofs = model.bodies["hub"].n
    sp.no_hsng_dofs = model.bodies["housing"].n if "housing" in model.bodies else 0
    blocks = [model.K_fdb[0:3], model.C_fdb[0:3], model.K_fdb[3:6], model.C_fdb[3:6],
              model.K_fdb[6:9], model.C_fdb[6:9]]
    for name, b in zip(("k_journal_bottom", "c_journal_bottom", "k_journal_top", "c_journal_top",
                        "k_thrust", "c_thrust"), blocks):
        setattr(sp, name, [[float(v) for v in row] for row in b])
    deck.hub.disk_intf = [DiskInterfaceRow(0.0, x, y, z) for x, y, z in model.intf_rows]
    deck.hub.nodes = [BearingNode(*r) for r in model.hub_rows]
    deck.housing.nodes = [BearingNode(*r) for r in model.hsng_rows]
    deck.base.no_base_dofs = model.bodies["base"].n if "base" in model.bodies else 0
    deck.base.nodes = [BaseInterfaceNode(*r) for r in model.base_rows]
