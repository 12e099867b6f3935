"""The v5.1 disk (``idmod = 1``): reduced disk matrices with radial stations.

``docs/file-formats.md`` §3, disk menu: the disk is given by its mass and
stiffness matrices (``disk_mass.txt``, ``disk_stiffness.txt``,
``disk_coords.txt``, the suspension-file formats) of size ``disksize``, and
``nsnodes`` radial stations on the x axis from OD to ID with their DOF numbers
``zdof, rotx, roty``.  The disk motion under the slider is a second-order
(three-station Lagrange) interpolation between stations.  Without the files the
built-in default is the manual's Table 6.1 disk as an axisymmetric annular
Kirchhoff plate (:func:`axisymmetric_plate`): 1-D radial cubic-Hermite
elements, DOFs (w, dw/dr) per station, clamped at the hub, in the suspension's
unit system (mm, kg, s, mN) like the files an engineer would export.

Dynamics: Newmark-beta (average acceleration unless told otherwise) with the
shock as a uniform body acceleration along z; the disk is advanced once per
coarse step before the coupling iteration, one-way coupled as in the 6.4 code.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from math import pi

import numpy as np
import scipy.linalg as sla

from .disk import TABLE_6_1, DiskParams, DiskUnderSlider, _hermite


@dataclass
class StationDisk:
    """A reduced disk model with radial stations (SI time; lengths in the matrices' units).

    ``mass``, ``stiffness``: (n, n); ``z_dofs``: 0-based z DOF of each station;
    ``rotx_dofs``, ``roty_dofs``: 0-based rotation DOFs (-1 where absent);
    ``station_r``: station radii (m); ``length_unit``: metres per matrix length unit
    (1e-3 for mm); ``clamped``: 0-based DOFs held at zero.
    """
    mass: np.ndarray
    stiffness: np.ndarray
    z_dofs: np.ndarray
    rotx_dofs: np.ndarray
    roty_dofs: np.ndarray
    station_r: np.ndarray
    length_unit: float = 1e-3
    clamped: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    damping: np.ndarray | None = None
    beta: float = 0.25
    gamma: float = 0.5

    def __post_init__(self):
        n = self.mass.shape[0]
        keep = np.ones(n, dtype=bool)
        keep[np.asarray(self.clamped, dtype=int)] = False
        self.free = np.flatnonzero(keep)
        order = np.argsort(self.station_r)
        self._order = order
        # rigid translation along z (in matrix length units per metre of motion)
        self.z_vector = np.zeros(n)
        self.z_vector[np.asarray(self.z_dofs, dtype=int)] = 1.0
        self.reset()

    def reset(self):
        n = self.mass.shape[0]
        self.w = np.zeros(n)
        self.v = np.zeros(n)
        self.a = np.zeros(n)
        self._lu = None
        self._dt = None

    # ----------------------------------------------------------------- modal
    def natural_frequencies(self, count=6):
        f = self.free
        lam = sla.eigh(self.stiffness[np.ix_(f, f)], self.mass[np.ix_(f, f)], eigvals_only=True,
                       subset_by_index=[0, min(count, f.size) - 1])
        return np.sqrt(np.maximum(lam, 0.0)) / (2 * pi)

    # ----------------------------------------------------------------- stepping
    def step(self, dt, acceleration):
        """One Newmark step under the uniform z acceleration ``acceleration`` (m/s^2).

        The load is -M z_vector a (the inertia of the disk in the accelerated frame),
        with a in the matrices' length unit per s^2.
        """
        C = self.damping if self.damping is not None else np.zeros_like(self.mass)
        if self._lu is None or self._dt != dt:
            A = self.mass + self.gamma * dt * C + self.beta * dt * dt * self.stiffness
            self._lu = sla.lu_factor(A[np.ix_(self.free, self.free)])
            self._dt = dt
        wp = self.w + dt * self.v + (0.5 - self.beta) * dt * dt * self.a
        vp = self.v + (1 - self.gamma) * dt * self.a
        f = -(self.mass @ self.z_vector) * (acceleration / self.length_unit)
        rhs = f - C @ vp - self.stiffness @ wp
        a = np.zeros_like(self.w)
        a[self.free] = sla.lu_solve(self._lu, rhs[self.free])
        self.a = a
        self.v = vp + self.gamma * dt * a
        self.w = wp + self.beta * dt * dt * a

    # ----------------------------------------------------------------- response
    def response_at(self, r):
        """w (m), dw/dr (rad) and the tangential slope (rad) at radius r (m).

        Second-order Lagrange interpolation through the three stations nearest r
        (clamped to the station range).  The radial slope comes from the station
        rotations about y where given (roty = -dw/dx on the +x axis), else from the
        derivative of the interpolant; the tangential slope from rotx (= dw/dy).
        """
        rs = self.station_r[self._order]
        k = int(np.clip(np.searchsorted(rs, r) - 1, 0, len(rs) - 3)) if len(rs) >= 3 else 0
        idx = self._order[k:k + 3]
        rr = self.station_r[idx]
        L, dL = _lagrange3(rr, r)
        wz = self.w[self.z_dofs[idx]] * self.length_unit
        w = float(L @ wz)
        if np.all(self.roty_dofs[idx] >= 0):
            slope_r = float(L @ (-self.w[self.roty_dofs[idx]]))
        else:
            slope_r = float(dL @ wz)
        slope_t = float(L @ self.w[self.rotx_dofs[idx]]) if np.all(self.rotx_dofs[idx] >= 0) else 0.0
        return w, slope_r, slope_t


def _lagrange3(nodes, x):
    """Quadratic Lagrange weights and their derivatives at x for three nodes."""
    x0, x1, x2 = nodes
    L = np.array([(x - x1) * (x - x2) / ((x0 - x1) * (x0 - x2)),
                  (x - x0) * (x - x2) / ((x1 - x0) * (x1 - x2)),
                  (x - x0) * (x - x1) / ((x2 - x0) * (x2 - x1))])
    dL = np.array([(2 * x - x1 - x2) / ((x0 - x1) * (x0 - x2)),
                   (2 * x - x0 - x2) / ((x1 - x0) * (x1 - x2)),
                   (2 * x - x0 - x1) / ((x2 - x0) * (x2 - x1))])
    return L, dL


def disk_under_slider_v51(disk: StationDisk, r, skew) -> DiskUnderSlider:
    """The slider's view of the disk, with the 6.4 sign conventions (w subtracted)."""
    w, wr, wt = disk.response_at(r)
    d_rad, d_ang = -wr, wt
    ssk, csk = np.sin(skew), np.cos(skew)
    return DiskUnderSlider(w=-w, slope_x=float(-d_rad * ssk - d_ang * csk),
                           slope_y=float(d_rad * csk - d_ang * ssk), d_rad=d_rad, d_ang=d_ang)


# --------------------------------------------------------------------- built-in default
def axisymmetric_plate(p: DiskParams = TABLE_6_1, n_elem: int = 12) -> StationDisk:
    """Axisymmetric annular Kirchhoff plate, clamped at ``p.ri``, free at ``p.ro``.

    Radial cubic Hermite elements; per station DOFs (w [mm], roty [rad]) with
    roty = -dw/dr (the rotation about y of a point on the +x axis).  Energies
    (integrated with 4-point Gauss per element over 2 pi r dr):
    bending D [(w'')^2 + 2 nu w'' w'/r + (w'/r)^2], kinetic rho t w_dot^2.
    Units: mm, kg, s, mN (mass kg, stiffness mN/mm = N/m).
    """
    mm = 1e3
    ri, ro, t = p.ri * mm, p.ro * mm, p.thickness * mm
    E = p.youngs_modulus * 1e-3            # Pa -> mN/mm^2 (1 Pa = 1e-3 mN/mm^2)
    rho = p.density * 1e-9                 # kg/m^3 -> kg/mm^3
    nu = p.poisson
    D = E * t ** 3 / (12 * (1 - nu ** 2))
    nodes = np.linspace(ri, ro, n_elem + 1)
    n = 2 * nodes.size
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    gp, gw = np.polynomial.legendre.leggauss(4)
    for e in range(n_elem):
        r1, r2 = nodes[e], nodes[e + 1]
        h = r2 - r1
        dofs = np.array([2 * e, 2 * e + 2, 2 * e + 1, 2 * e + 3])  # w1, w2, s1, s2 (s = dw/dr)
        Me = np.zeros((4, 4))
        Ke = np.zeros((4, 4))
        for xi, wt in zip(gp, gw):
            f, d1, d2 = _hermite(xi)
            scale = np.array([1.0, 1.0, h / 2, h / 2])
            N = f * scale
            Nr = d1 * scale * (2 / h)
            Nrr = d2 * scale * (2 / h) ** 2
            r = r1 + (xi + 1) * h / 2
            jac = wt * h / 2 * 2 * pi * r
            Me += jac * rho * t * np.outer(N, N)
            Ke += jac * D * (np.outer(Nrr, Nrr) + nu * (np.outer(Nrr, Nr) + np.outer(Nr, Nrr)) / r
                             + np.outer(Nr, Nr) / r ** 2)
        ix = np.ix_(dofs, dofs)
        M[ix] += Me
        K[ix] += Ke
    # DOF 2k+1 holds dw/dr; present it as roty = -dw/dr
    T = np.eye(n)
    T[1::2, 1::2] *= -1
    M, K = T @ M @ T, T @ K @ T
    z = np.arange(0, n, 2)
    roty = np.arange(1, n, 2)
    order = np.arange(nodes.size)[::-1]          # stations listed OD to ID
    return StationDisk(mass=M, stiffness=K, z_dofs=z[order], rotx_dofs=-np.ones(nodes.size, dtype=int),
                       roty_dofs=roty[order], station_r=nodes[order] / mm, length_unit=1e-3,
                       clamped=np.array([0, 1]))


def station_disk_from_files(mass, stiffness, coords_dof_type, stations, *, length_unit=1e-3,
                            station_r=None) -> StationDisk:
    """A StationDisk from the v5.1 disk files (read by cml_dluls.io.suspension_files).

    ``stations``: (zdof, rotx, roty) 1-based per station, OD to ID (0 = absent);
    ``station_r``: station radii (m), from the coordinates' x of the z DOFs.
    """
    st = np.asarray(stations, dtype=int).reshape(-1, 3)
    return StationDisk(mass=np.asarray(mass, float), stiffness=np.asarray(stiffness, float),
                       z_dofs=st[:, 0] - 1, rotx_dofs=st[:, 1] - 1, roty_dofs=st[:, 2] - 1,
                       station_r=np.asarray(station_r, float), length_unit=length_unit)
