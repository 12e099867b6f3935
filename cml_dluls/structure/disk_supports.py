"""The disk on its supports: rotating hub, spindle motor, full drive (docs/numerics.md §11.1).

The 6.4 ``supp_opt`` 1-3 models (``support_disk.f``: ``mount_disk``, ``init_housing``,
``init_base``, the ``couple_*``, ``newmark_*`` and ``solve_*`` routines):

* **rotor** (every level): the annular plate of :class:`~cml_dluls.structure.disk.DiskModel`
  and the hub matrices (``hub_M/K.dat``).  The w DOF of ``no_disk_intf_dofs`` inner-radius
  nodes, spread evenly round the clamp (node k * n_ang / no_disk_intf_dofs of the inner
  ring), is merged with the hub z DOF of its interface row; the three slope DOFs of every
  inner node are held at zero (the legacy's Lagrange rows; here eliminated).  The other
  inner nodes' w stays free.
* **supp_opt 1**: the hub's bearing nodes are tied to the ground by the fluid-bearing
  coefficients: bearing b (lower journal, upper journal, thrust), each of its
  ``no_crcm_node_hub`` nodes gets the full 3 x 3 block K_fdb(3b+1..3b+3, :) / n (and C_fdb).
* **supp_opt 2**: + the housing (``hsng_*``), a separate stationary body; a hub node at
  the drive angle phi = ang_hub + Omega t lies between housing nodes j1, j2 of the same
  bearing with weights c1, c2 (linear in angle; within 1e-3 rad of a node it takes
  it alone).  The bearing force acts on the relative displacement in the hub frame,
  d = u_hub - Q (c1 u_j1 + c2 u_j2), Q the rotation by -Omega t in the plane (hub
  x, y rotate with the disk); hub rows get K d, housing rows -c Q^T K d, i.e.
  K_nodal = T^T K' T with T = [I, -c1 Q, -c2 Q] and K' the in-plane 2 x 2 block plus
  K_zz (the legacy drops the in-plane/axial cross terms).  So K and C change every step.
* **supp_opt 3**: + the base plate (``base_*``): its interface DOFs are merged with the
  housing DOFs of the base-plate rows (one body, the housing-base assembly).

Damping: the disk's G (gyroscopic + Rayleigh) and disk_M_damp M + disk_K_damp K of
each body.  Newmark as the fixed disk (gamma = disk_nb_1, beta = disk_nb_2 / 2), once
per coarse step; the time-varying bearing coupling is solved by a Schur complement
on the bearing DOFs (the static part is factored once), which is the legacy's
block factorisation.

Shock (inertia) loads, as the legacy forms them, f = -acc_val * load: the disk's w
DOFs off the interface get M_disk(off, off) e_z d_z (d the unit shock direction); the
hub gets M_hub r_hub with r_hub(i) = d'(dir_i), d' = (cos wt d1 + sin wt d2,
-sin wt d1 + cos wt d2, d3) the direction in the rotating frame; the housing (and the
housing-base assembly) M r with the space-fixed d.  The mass coupling between the
disk and the hub DOFs takes no inertia load (as in the legacy).

The disk-centre motion (the mean hub x, y over the interface rows, rotating frame,
turned into the drive frame by Omega t) shifts the point where the slider reads the
plate.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from math import pi

import numpy as np
import scipy.linalg as sla

from .disk import DiskModel

__all__ = ["SupportLayout", "SupportedDisk", "support_layout_from_deck", "fdb_nodal_matrix",
           "housing_weights"]

#: bearing order of the 9-row K_fdb / C_fdb tables and of the node rows
BEARINGS = ("lower journal", "upper journal", "thrust")


@dataclass
class SupportLayout:
    """The deck's support rows, 0-based DOF indices of each body (SI angles in rad)."""
    supp_opt: int
    intf: list                       #: per interface row (hub x, hub y, hub z DOF)
    hub_nodes: list                  #: per node (angle, [9 hub DOFs]) lj xyz, uj xyz, thrust xyz
    hsng_nodes: list = field(default_factory=list)   #: (angle, [9 housing DOFs])
    base_nodes: list = field(default_factory=list)   #: ([bx, by, bz], [hx, hy, hz])
    K_fdb: np.ndarray = field(default_factory=lambda: np.zeros((9, 3)))
    C_fdb: np.ndarray = field(default_factory=lambda: np.zeros((9, 3)))
    damp_mass: float = 0.0
    damp_stiff: float = 0.0


def support_layout_from_deck(deck) -> SupportLayout:
    """The :class:`SupportLayout` of a 6.4 deck (indices made 0-based)."""
    deg = pi / 180.0
    names = ("ljx", "ljy", "ljz", "ujx", "ujy", "ujz", "tx", "ty", "tz")

    def nodes(rows):
        return [(int(n.ang) * deg, [int(getattr(n, f)) - 1 for f in names]) for n in rows]

    return SupportLayout(
        supp_opt=int(deck.support.supp_opt),
        intf=[(int(r.disk_dof1) - 1, int(r.disk_dof2) - 1, int(r.hub_dof) - 1)
              for r in deck.hub.disk_intf],
        hub_nodes=nodes(deck.hub.nodes), hsng_nodes=nodes(deck.housing.nodes),
        base_nodes=[([n.bx - 1, n.by - 1, n.bz - 1], [n.hx - 1, n.hy - 1, n.hz - 1])
                    for n in deck.base.nodes],
        K_fdb=np.array(deck.spindle.K_fdb, dtype=float),
        C_fdb=np.array(deck.spindle.C_fdb, dtype=float),
        damp_mass=float(deck.disk.disk_M_damp), damp_stiff=float(deck.disk.disk_K_damp))


def housing_weights(phi: float, angles) -> tuple[int, int, float, float]:
    """Housing nodes (j1, j2, 0-based) around the drive angle ``phi`` and their weights.

    ``angles`` increasing in [0, 2 pi); the last sector wraps to the first node.
    Within 1e-3 rad of a node the node takes weight 1."""
    a = list(angles)
    n = len(a)
    phi = phi % (2.0 * pi)
    for j in range(n):
        a1 = a[j]
        a2 = a[j + 1] if j + 1 < n else a[0] + 2.0 * pi
        j2 = j + 1 if j + 1 < n else 0
        for p in (phi, phi + 2.0 * pi):
            if abs(p - a1) < 1e-3:
                return j, j2, 1.0, 0.0
            if abs(p - a2) < 1e-3:
                return j, j2, 0.0, 1.0
            if a1 < p < a2:
                return j, j2, (a2 - p) / (a2 - a1), (p - a1) / (a2 - a1)
    raise ValueError(f"drive angle {phi} rad not between the housing nodes")


def fdb_nodal_matrix(k3: np.ndarray, theta: float, c1: float, c2: float) -> np.ndarray:
    """9 x 9 bearing matrix of one hub node (3 DOFs) and two housing nodes (3 + 3):
    T^T K' T with T = [I, -c1 Q, -c2 Q], Q the in-plane rotation by -theta."""
    kp = np.zeros((3, 3))
    kp[:2, :2] = k3[:2, :2]
    kp[2, 2] = k3[2, 2]
    c, s = np.cos(theta), np.sin(theta)
    q = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    t = np.hstack([np.eye(3), -c1 * q, -c2 * q])
    return t.T @ kp @ t


class SupportedDisk:
    """The disk plate and its support bodies as one Newmark system.

    Presents the reading interface of :class:`DiskModel` (``w`` is the plate's DOF
    vector, ``response_at``, ``reading_angle``, ``locate``, ...) plus :meth:`centre`.
    ``bodies``: ``{"hub": BodyMatrices, "housing": ..., "base": ...}`` as read with the case;
    ``shock_dir``: unit shock direction (drive frame).
    """

    def __init__(self, disk: DiskModel, bodies: dict, layout: SupportLayout, shock_dir):
        self.disk = disk
        self.layout = lay = layout
        self.level = int(layout.supp_opt)
        self.omega = disk.omega
        self.shock_dir = np.asarray(shock_dir, dtype=float)
        p = disk.params
        nd = disk.ndof
        nrn = disk.n_rad_node
        nI = len(lay.intf)
        step = p.n_ang // nI
        self.intf_disk = [4 * (k * step * nrn) for k in range(nI)]   # disk w DOFs on the hub
        hub = bodies["hub"]
        nh = hub.n
        # global numbering: disk DOFs off the interface, hub, housing, base off the interface
        gd = -np.ones(nd, dtype=int)
        off = [i for i in range(nd) if i not in set(self.intf_disk)]
        gd[off] = np.arange(len(off))
        self.g_hub = len(off) + np.arange(nh)
        for k, (_, _, hz) in enumerate(lay.intf):
            gd[self.intf_disk[k]] = self.g_hub[hz]
        self.g_disk = gd
        n = len(off) + nh
        self.g_hsng = self.g_base = None
        if self.level >= 2:
            ns = bodies["housing"].n
            self.g_hsng = n + np.arange(ns)
            n += ns
        if self.level >= 3:
            nb = bodies["base"].n
            gb = -np.ones(nb, dtype=int)
            for bdofs, hdofs in lay.base_nodes:
                for b, h in zip(bdofs, hdofs):
                    gb[b] = self.g_hsng[h]
            rest = np.flatnonzero(gb < 0)
            gb[rest] = n + np.arange(rest.size)
            n += rest.size
            self.g_base = gb
        self.n = n
        M, K, G = (np.zeros((n, n)) for _ in range(3))
        ix = np.ix_(gd, gd)
        M[ix] += disk.M
        K[ix] += disk.K
        G[ix] += disk.G
        a, b = lay.damp_mass, lay.damp_stiff
        for key, g in (("hub", self.g_hub), ("housing", self.g_hsng), ("base", self.g_base)):
            if g is None:
                continue
            body = bodies[key]
            jx = np.ix_(g, g)
            M[jx] += body.mass
            K[jx] += body.stiffness
            G[jx] += a * body.mass + b * body.stiffness
        self._static_load(disk, bodies)
        nhn = len(lay.hub_nodes)
        if self.level == 1:
            for bi in range(3):
                k3 = lay.K_fdb[3 * bi:3 * bi + 3] / nhn
                c3 = lay.C_fdb[3 * bi:3 * bi + 3] / nhn
                for _, dofs in lay.hub_nodes:
                    g = self.g_hub[dofs[3 * bi:3 * bi + 3]]
                    K[np.ix_(g, g)] += k3
                    G[np.ix_(g, g)] += c3
        self.M, self.K0, self.G0 = M, K, G
        # clamped: the three slopes of every inner node
        clamped = np.zeros(n, dtype=bool)
        for i in range(p.n_ang):
            node = i * nrn
            clamped[gd[4 * node + 1:4 * node + 4]] = True
        free = np.flatnonzero(~clamped)
        if self.level >= 2:
            fdb = [self.g_hub[d] for _, ds in lay.hub_nodes for d in ds] + \
                  [self.g_hsng[d] for _, ds in lay.hsng_nodes for d in ds]
            fset = np.unique(np.array(fdb, dtype=int))
        else:
            fset = np.zeros(0, dtype=int)
        fs = set(fset.tolist())
        self.f_idx = np.array([i for i in free if i in fs], dtype=int)
        self.s_idx = np.array([i for i in free if i not in fs], dtype=int)
        self.free = free
        self.reset()

    # --------------------------------------------------------------- loads
    def _static_load(self, disk, bodies):
        """The parts of the inertia load that do not turn with the disk."""
        lay = self.layout
        ld = np.zeros(self.n)
        intf = set(self.intf_disk)
        off = np.array([i for i in range(disk.ndof) if i not in intf])
        ez = np.zeros(disk.ndof)
        ez[0::4] = self.shock_dir[2]
        ld[self.g_disk[off]] += disk.M[np.ix_(off, off)] @ ez[off]
        if self.level == 2:
            h = bodies["housing"]
            ld[self.g_hsng] += h.mass @ self.shock_dir[h.direction - 1]
        elif self.level == 3:
            # the housing-base assembly: M_asmb r, the merged DOFs take the housing's direction
            h, bsp = bodies["housing"], bodies["base"]
            r = np.zeros(self.n)
            r[self.g_base] = self.shock_dir[bsp.direction - 1]
            r[self.g_hsng] = self.shock_dir[h.direction - 1]
            g = np.unique(np.concatenate([self.g_hsng, self.g_base]))
            ma = np.zeros((self.n, self.n))
            ma[np.ix_(self.g_hsng, self.g_hsng)] += h.mass
            ma[np.ix_(self.g_base, self.g_base)] += bsp.mass
            ld[g] += ma[np.ix_(g, g)] @ r[g]
        self._load0 = ld
        self._hub_mass = bodies["hub"].mass
        self._hub_dir = bodies["hub"].direction - 1

    def inertia_load(self, t: float) -> np.ndarray:
        """The load vector (per unit acc_val) at time ``t``: the hub part turns with the disk."""
        d = self.shock_dir
        c, s = np.cos(self.omega * t), np.sin(self.omega * t)
        drot = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2]])
        ld = self._load0.copy()
        ld[self.g_hub] = self._hub_mass @ drot[self._hub_dir]
        return ld

    # --------------------------------------------------------------- bearing coupling
    def bearing_matrices(self, t: float):
        """(K_f, C_f): the hub-housing bearing matrices on the bearing DOFs ``f_idx`` at ``t``."""
        lay = self.layout
        pos = {int(g): k for k, g in enumerate(self.f_idx)}
        nf = self.f_idx.size
        kf, cf = np.zeros((nf, nf)), np.zeros((nf, nf))
        if self.level < 2:
            return kf, cf
        theta = self.omega * t
        hang = [a for a, _ in lay.hsng_nodes]
        nhn = len(lay.hub_nodes)
        for bi in range(3):
            k3 = lay.K_fdb[3 * bi:3 * bi + 3] / nhn
            c3 = lay.C_fdb[3 * bi:3 * bi + 3] / nhn
            for ang, dofs in lay.hub_nodes:
                j1, j2, c1, c2 = housing_weights(ang + theta, hang)
                g = list(self.g_hub[dofs[3 * bi:3 * bi + 3]]) + \
                    list(self.g_hsng[lay.hsng_nodes[j1][1][3 * bi:3 * bi + 3]]) + \
                    list(self.g_hsng[lay.hsng_nodes[j2][1][3 * bi:3 * bi + 3]])
                loc = [pos[int(x)] for x in g]
                jx = np.ix_(loc, loc)
                kf[jx] += fdb_nodal_matrix(k3, theta, c1, c2)
                cf[jx] += fdb_nodal_matrix(c3, theta, c1, c2)
        return kf, cf

    def matrices(self, t: float):
        """Assembled (M, G, K) at time ``t`` (the bearing terms included), full size."""
        G, K = self.G0.copy(), self.K0.copy()
        if self.f_idx.size:
            kf, cf = self.bearing_matrices(t)
            jx = np.ix_(self.f_idx, self.f_idx)
            K[jx] += kf
            G[jx] += cf
        return self.M, G, K

    # --------------------------------------------------------------- time stepping
    def reset(self):
        self.u = np.zeros(self.n)
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self._dt = None
        self.disk.reset()

    def _factor(self, dt):
        p = self.disk.params
        g, h = p.newmark_gamma * dt, 0.5 * p.newmark_2beta * dt * dt
        A0 = self.M + g * self.G0 + h * self.K0
        s, f = self.s_idx, self.f_idx
        self._lu = sla.lu_factor(A0[np.ix_(s, s)])
        self._A_fs = A0[np.ix_(f, s)]
        self._X = sla.lu_solve(self._lu, A0[np.ix_(s, f)]) if f.size else None
        self._schur0 = A0[np.ix_(f, f)] - self._A_fs @ self._X if f.size else None
        self._gh = (g, h)
        self._dt = dt

    def _solver(self, cf, kf):
        """A solve function x = A(t)^-1 b on the free DOFs (Schur complement on the bearings)."""
        s, f = self.s_idx, self.f_idx
        pos_s = np.searchsorted(self.free, s)
        pos_f = np.searchsorted(self.free, f)
        if not f.size:
            def solve(b):
                x = np.zeros_like(b)
                x[pos_s] = sla.lu_solve(self._lu, b[pos_s])
                return x
            return solve
        g, h = self._gh
        sch = sla.lu_factor(self._schur0 + g * cf + h * kf)

        def solve(b):
            y = sla.lu_solve(self._lu, b[pos_s])
            xf = sla.lu_solve(sch, b[pos_f] - self._A_fs @ y)
            x = np.zeros_like(b)
            x[pos_s] = y - self._X @ xf
            x[pos_f] = xf
            return x
        return solve

    def step(self, dt, acceleration=0.0, external=None, limiter=None, ramp_point=None,
             t=0.0):
        """One Newmark step to time ``t`` under acc_val = ``acceleration`` (m/s^2).

        ``external``: a load on the plate's DOFs; ``limiter``/``ramp_point`` as
        :meth:`DiskModel.step` (the disk-ramp constraint).  Returns ramp_cntf."""
        p = self.disk.params
        if self._dt != dt:
            self._factor(dt)
        gm, b2 = p.newmark_gamma, p.newmark_2beta
        up = self.u + dt * self.v + 0.5 * (1 - b2) * dt * dt * self.a
        vp = self.v + (1 - gm) * dt * self.a
        kf, cf = self.bearing_matrices(t)
        rhs = -acceleration * self.inertia_load(t) - self.G0 @ vp - self.K0 @ up
        if self.f_idx.size:
            rhs[self.f_idx] -= cf @ vp[self.f_idx] + kf @ up[self.f_idx]
        if external is not None:
            np.add.at(rhs, self.g_disk, external)
        solve = self._solver(cf, kf)
        fr = self.free
        a = np.zeros(self.n)
        a[fr] = solve(rhs[fr])
        ramp_force = 0.0
        if limiter is not None and ramp_point is not None:
            cd = self.disk.point_coefficients(*ramp_point)
            c = np.zeros(self.n)
            np.add.at(c, self.g_disk, cd)
            w_cnst = limiter.target(float(c @ (up + 0.5 * b2 * dt * dt * a)))
            if w_cnst is not None:
                lmbd = 2.0 / (dt * dt * b2) * (w_cnst - float(c @ up))
                q = np.zeros(self.n)
                q[fr] = solve(c[fr])
                ramp_force = (float(c @ a) - lmbd) / float(c @ q)
                a = a - ramp_force * q
        self.a = a
        self.v = vp + gm * dt * a
        self.u = up + 0.5 * b2 * dt * dt * a
        self.disk.w = self.u[self.g_disk]
        return ramp_force

    # --------------------------------------------------------------- reading
    def interface_displacements(self) -> np.ndarray:
        """(no_disk_intf_dofs, 3): hub x, y (rotating frame) and the merged z of each row
        (disk_intf.dat)."""
        return np.array([[self.u[self.g_hub[hx]], self.u[self.g_hub[hy]], self.u[self.g_hub[hz]]]
                         for hx, hy, hz in self.layout.intf])

    def centre(self, t: float) -> tuple[float, float]:
        """Disk-centre displacement (x, y) in the drive frame at time ``t``."""
        d = self.interface_displacements()
        xr, yr = float(np.mean(d[:, 0])), float(np.mean(d[:, 1]))
        c, s = np.cos(self.omega * t), np.sin(self.omega * t)
        return xr * c - yr * s, xr * s + yr * c

    def bearing_displacements(self) -> np.ndarray:
        """The hub bearing DOFs, then (supp_opt >= 2) the housing bearing DOFs (w_FDB.dat)."""
        lay = self.layout
        hub = [self.u[self.g_hub[d]] for bi in range(3) for _, ds in lay.hub_nodes
               for d in ds[3 * bi:3 * bi + 3]]
        hs = [] if self.level < 2 else [self.u[self.g_hsng[d]] for bi in range(3)
                                        for _, ds in lay.hsng_nodes for d in ds[3 * bi:3 * bi + 3]]
        return np.array(hub + hs)

    def __getattr__(self, name):
        # the plate's reading interface (w, response_at, locate, drad, ...)
        if name == "disk":
            raise AttributeError(name)
        return getattr(self.disk, name)
