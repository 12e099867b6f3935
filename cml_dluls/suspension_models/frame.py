"""3-D Euler-Bernoulli frame elements and a small assembler (units mm, kg, s, mN).

Standard 12-DOF space-frame element (Przemieniecki, *Theory of Matrix
Structural Analysis*, 1968, ch. 5 and 11): DOFs per node ``ux uy uz rotx roty
rotz`` in the global frame; local x along the element; local z the
"thickness" direction of the plate-like sections used by the HGA model.
Consistent mass for axial, torsional (``rho*Ip``) and both bending planes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Section:
    """Cross-section and material of a frame element.

    ``iy``: second moment for bending in the local x-z plane (deflection
    along local z, the thickness direction); ``iz``: bending in the local
    x-y plane; ``j``: torsion constant; ``ip``: polar second moment used for
    the torsional inertia; ``nsm``: non-structural mass per length (kg/mm).
    """

    e: float
    g: float
    rho: float
    area: float
    iy: float
    iz: float
    j: float
    ip: float
    nsm: float = 0.0

    @staticmethod
    def plate(width: float, thick: float, e: float, g: float, rho: float,
              rail_height: float = 0.0, nsm: float = 0.0) -> "Section":
        """A flat strip ``width`` x ``thick``, optionally with two edge rails
        (height ``rail_height``, same thickness) bent up at its edges (a
        channel section: the formed side rails of a load beam)."""
        b, t, h = width, thick, rail_height
        a_p = b * t
        a_r = h * t if h > 0 else 0.0
        area = a_p + 2 * a_r
        # z positions of the plate and rail centroids (plate mid-plane at 0)
        z_r = 0.5 * t + 0.5 * h
        zc = (2 * a_r * z_r) / area
        iy = b * t ** 3 / 12 + a_p * zc ** 2
        iz = t * b ** 3 / 12
        if h > 0:
            iy += 2 * (t * h ** 3 / 12 + a_r * (z_r - zc) ** 2)
            iz += 2 * (h * t ** 3 / 12 + a_r * (0.5 * b) ** 2)
        # thin open section: J = sum(b t^3 / 3) with the end correction of each strip
        j = b * t ** 3 / 3 * (1 - 0.63 * t / b) + (2 * h * t ** 3 / 3 if h > 0 else 0.0)
        return Section(e, g, rho, area, iy, iz, j, iy + iz, nsm)

    @staticmethod
    def rod(diameter: float, e: float, g: float, rho: float) -> "Section":
        """A solid round rod (dimple and weld posts)."""
        r = 0.5 * diameter
        i = np.pi * r ** 4 / 4
        return Section(e, g, rho, np.pi * r * r, i, i, 2 * i, 2 * i)


def local_matrices(sec: Section, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Local 12x12 stiffness and consistent mass of one element."""
    L = length
    e, g = sec.e, sec.g
    k = np.zeros((12, 12))
    ea, gj = e * sec.area / L, g * sec.j / L
    k[0, 0] = k[6, 6] = ea
    k[0, 6] = k[6, 0] = -ea
    k[3, 3] = k[9, 9] = gj
    k[3, 9] = k[9, 3] = -gj
    # bending in x-y (v, rotz) with iz
    c = e * sec.iz
    idx = (1, 5, 7, 11)
    kb = np.array([[12 / L ** 3, 6 / L ** 2, -12 / L ** 3, 6 / L ** 2],
                   [6 / L ** 2, 4 / L, -6 / L ** 2, 2 / L],
                   [-12 / L ** 3, -6 / L ** 2, 12 / L ** 3, -6 / L ** 2],
                   [6 / L ** 2, 2 / L, -6 / L ** 2, 4 / L]])
    k[np.ix_(idx, idx)] += c * kb
    # bending in x-z (w, roty) with iy: the rotation sign flips
    s = np.diag([1.0, -1.0, 1.0, -1.0])
    idx = (2, 4, 8, 10)
    k[np.ix_(idx, idx)] += e * sec.iy * (s @ kb @ s)

    mpl = sec.rho * sec.area + sec.nsm
    m_tot = mpl * L
    m = np.zeros((12, 12))
    m[0, 0] = m[6, 6] = m_tot / 3
    m[0, 6] = m[6, 0] = m_tot / 6
    jt = sec.rho * sec.ip * L
    m[3, 3] = m[9, 9] = jt / 3
    m[3, 9] = m[9, 3] = jt / 6
    mb = m_tot / 420 * np.array([[156, 22 * L, 54, -13 * L],
                                 [22 * L, 4 * L * L, 13 * L, -3 * L * L],
                                 [54, 13 * L, 156, -22 * L],
                                 [-13 * L, -3 * L * L, -22 * L, 4 * L * L]])
    m[np.ix_((1, 5, 7, 11), (1, 5, 7, 11))] += mb
    m[np.ix_((2, 4, 8, 10), (2, 4, 8, 10))] += s @ mb @ s
    return k, m


def rotation(p1: np.ndarray, p2: np.ndarray) -> np.ndarray:
    """Rows: local x, y, z axes in global coordinates.  Local z is as close to
    global z as possible (plate normal); for vertical elements local z = global x."""
    ex = (p2 - p1) / np.linalg.norm(p2 - p1)
    ref = np.array([0.0, 0.0, 1.0]) if abs(ex[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    ey = np.cross(ref, ex)
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    return np.vstack([ex, ey, ez])


def global_matrices(sec: Section, p1, p2) -> tuple[np.ndarray, np.ndarray]:
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    kl, ml = local_matrices(sec, float(np.linalg.norm(p2 - p1)))
    r = rotation(p1, p2)
    t = np.kron(np.eye(4), r)
    return t.T @ kl @ t, t.T @ ml @ t


def skew(r) -> np.ndarray:
    """Cross-product matrix: ``skew(r) @ w == cross(r, w)``."""
    x, y, z = r
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_body_mass(mass: float, inertia_cg: np.ndarray, r_cg: np.ndarray) -> np.ndarray:
    """6x6 mass matrix of a rigid body referred to a point P; ``r_cg`` = CG - P.

    Velocity of the CG is ``v + w x r = v - S(r) w``, so
    ``M = [[m I, -m S], [m S, I_cg - m S S]]``.
    """
    s = skew(r_cg)
    m = np.zeros((6, 6))
    m[:3, :3] = mass * np.eye(3)
    m[:3, 3:] = -mass * s
    m[3:, :3] = mass * s
    m[3:, 3:] = np.asarray(inertia_cg, float) - mass * s @ s
    return m


def rigid_link(r: np.ndarray) -> np.ndarray:
    """6x6 map from a master node's DOFs to a rigidly attached node at offset
    ``r`` (slave - master): ``u_s = u_m + w_m x r``, ``w_s = w_m``."""
    t = np.eye(6)
    t[:3, 3:] = -skew(r)
    return t


class FrameBuilder:
    """Nodes (with a part label and optional name) and frame elements of a model."""

    def __init__(self):
        self.xyz: list[np.ndarray] = []
        self.part: list[str] = []
        self.names: dict[str, int] = {}
        self.elems: list[tuple[int, int, Section]] = []

    def node(self, p, part, name=None) -> int:
        self.xyz.append(np.asarray(p, float))
        self.part.append(part)
        i = len(self.xyz) - 1
        if name:
            self.names[name] = i
        return i

    def line(self, a: int, b: int, n: int, sec_at, part) -> list[int]:
        """n elements from node a to node b; ``sec_at(s)`` gives the section at
        the element mid-point (s in 0..1).  Returns the node chain."""
        pa, pb = self.xyz[a], self.xyz[b]
        chain = [a]
        for k in range(1, n):
            chain.append(self.node(pa + (pb - pa) * k / n, part))
        chain.append(b)
        for k in range(n):
            self.elems.append((chain[k], chain[k + 1], sec_at((k + 0.5) / n)))
        return chain
