"""Flexible disk: an annular Kirchhoff plate clamped at the hub (docs/numerics.md §11).

The 6.4 ``disk_opt = 1`` model: ``n_rad x n_ang`` four-node sector elements in
polar coordinates with the Bogner-Fox-Schmit tensor-product cubic Hermite
interpolation, 4 DOFs per node (w, dw/dr, dw/dtheta, d2w/drdtheta; SI), so
16 per element.  Matrices (3 x 3 Gauss rule per element):

* consistent mass      M = rho t int N^T N dA
* gyroscopic           G = 2 rho t Omega int N^T dN/dtheta dA   (+ Rayleigh damping a M + b K)
* stiffness            K = int B^T D B dA  (bending, D = E t^3 / 12(1 - nu^2))
                         + int F^T Q F dA  (membrane prestress of the spinning annulus)
                         - rho t Omega^2 int dN/dtheta^T dN/dtheta dA

with curvatures B w = (-w_rr, -(w_r/r + w_tt/r^2), 2(-w_rt/r + w_t/r^2)) and slopes
F w = (w_r, w_t/r).  Every DOF of the inner-radius nodes is clamped.  Newmark
with gamma = ``nb1`` and beta = ``nb2``/2 (the deck's convention), advanced once
per coarse step by the shock body force; the clamped DOFs are eliminated
(identical to the legacy's Lagrange-multiplier rows, which force zero
acceleration there).

Profile switch ``disk_model_defects``: legacy applies the shock to the
disk along z whatever the shock direction and reads the space-fixed response
at the slider's angle in the rotating frame (theta - Omega t); corrected uses
the z component of the shock direction and reads the response where the slider
is.  ``single_precision_literals`` selects the legacy's truncated Gauss
constants.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from math import pi

import numpy as np
import scipy.linalg as sla

from ..profiles import NumericsProfile


@dataclass(frozen=True)
class DiskParams:
    """Disk geometry and material (SI) and mesh, as in the 6.4 deck's disk menu."""
    ri: float                 #: inner (clamp) radius (m)
    ro: float                 #: outer radius (m)
    thickness: float          #: (m)
    youngs_modulus: float     #: E (Pa)
    poisson: float            #: nu
    density: float            #: rho (kg/m^3)
    n_rad: int = 4            #: radial elements
    n_ang: int = 16           #: angular elements
    rpm: float = 0.0          #: spin speed (rev/min); prestress, softening, gyroscopic terms
    newmark_gamma: float = 0.5  #: disk_nb_1
    newmark_2beta: float = 0.5  #: disk_nb_2 (= 2 beta)
    damp_mass: float = 0.0    #: Rayleigh alpha (1/s)
    damp_stiff: float = 0.0   #: Rayleigh beta (s)


def disk_params_from_deck(deck) -> DiskParams:
    """DiskParams from a Deck's disk menu (6.4 ``disk_opt`` route) and its rpm."""
    d = deck.disk
    return DiskParams(ri=d.ri_disk, ro=d.ro_disk, thickness=d.t_disk, youngs_modulus=d.E_disk,
                      poisson=d.nu_disk, density=d.den_disk, n_rad=d.no_rad_elem,
                      n_ang=d.no_ang_elem, rpm=deck.problem.rpm, newmark_gamma=d.disk_nb_1,
                      newmark_2beta=d.disk_nb_2, damp_mass=d.disk_M_damp,
                      damp_stiff=d.disk_K_damp)


#: The manual's Table 6.1 disk (radii, not diameters; g/cm^3), the v5.1 built-in default.
TABLE_6_1 = DiskParams(ri=3.45e-3, ro=13.68e-3, thickness=0.38e-3, youngs_modulus=75e9,
                       poisson=0.3, density=2710.0)


# ----------------------------------------------------------------- shape functions
def _hermite(a):
    """1-D cubic Hermite functions on [-1, 1] and their first two derivatives.

    Order: value at -1, value at +1, slope at -1, slope at +1 (slopes per unit natural
    coordinate).  Returns arrays (4, ...) for f, f', f''.
    """
    a = np.asarray(a, dtype=float)
    f = np.array([(1 - a) ** 2 * (2 + a) / 4, (1 + a) ** 2 * (2 - a) / 4,
                  (1 - a) ** 2 * (1 + a) / 4, -(1 + a) ** 2 * (1 - a) / 4])
    d1 = np.array([3 * (a * a - 1) / 4, 3 * (1 - a * a) / 4,
                   (3 * a * a - 2 * a - 1) / 4, (3 * a * a + 2 * a - 1) / 4])
    d2 = np.array([1.5 * a, -1.5 * a, (6 * a - 2) / 4, (6 * a + 2) / 4])
    return f, d1, d2


# local node k: natural coordinates (a, b) and which 1-D value function belongs to it
_NODE_A = (0, 1, 1, 0)   # index into (value at -1, value at +1)
_NODE_B = (0, 0, 1, 1)


def shape_functions(a, b, drad, dang):
    """BFS shape functions and natural-coordinate derivatives at (a, b).

    Returns a dict of arrays of length 16 in the legacy DOF order
    [w at nodes 1-4, dw/dr at 1-4, dw/dtheta at 1-4, d2w/drdtheta at 1-4]:
    ``N, Na, Nb, Naa, Nbb, Nab`` (derivatives with respect to the natural
    coordinates a (radial) and b (angular)).
    """
    fa, da, dda = _hermite(a)
    fb, db, ddb = _hermite(b)
    out = {k: np.empty(16) for k in ("N", "Na", "Nb", "Naa", "Nbb", "Nab")}
    for k in range(4):
        ia, ib = _NODE_A[k], _NODE_B[k]
        sa, sb = 2 + ia, 2 + ib            # slope functions of the same end
        kinds = ((ia, ib, 1.0), (sa, ib, drad / 2), (ia, sb, dang / 2), (sa, sb, drad * dang / 4))
        for t, (ja, jb, scale) in enumerate(kinds):
            idx = 4 * t + k
            out["N"][idx] = scale * fa[ja] * fb[jb]
            out["Na"][idx] = scale * da[ja] * fb[jb]
            out["Nb"][idx] = scale * fa[ja] * db[jb]
            out["Naa"][idx] = scale * dda[ja] * fb[jb]
            out["Nbb"][idx] = scale * fa[ja] * ddb[jb]
            out["Nab"][idx] = scale * da[ja] * db[jb]
    return out


def gauss3(legacy_constants: bool):
    if legacy_constants:
        return np.array([-0.77459667, 0.0, 0.77459667]), np.array([0.55555555, 0.88888889, 0.55555555])
    x, w = np.polynomial.legendre.leggauss(3)
    return x, w


# ----------------------------------------------------------------- the plate
@dataclass
class DiskModel:
    params: DiskParams
    profile: NumericsProfile
    M: np.ndarray = field(init=False, repr=False)
    G: np.ndarray = field(init=False, repr=False)   #: gyroscopic + Rayleigh damping
    K: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        p = self.params
        self.n_rad_node = p.n_rad + 1
        self.n_node = self.n_rad_node * p.n_ang
        self.ndof = 4 * self.n_node
        self.drad = (p.ro - p.ri) / p.n_rad
        self.dang = 2 * pi / p.n_ang
        self.rad_grid = p.ri + self.drad * np.arange(self.n_rad_node)
        self.omega = p.rpm * 2 * pi / 60
        self._assemble()
        clamped = np.zeros(self.ndof, dtype=bool)
        for ia in range(p.n_ang):
            node = self.n_rad_node * ia          # inner-radius node of each spoke (0-based)
            clamped[4 * node:4 * node + 4] = True
        self.free = np.flatnonzero(~clamped)
        self.reset()

    # node numbering: node = n_rad_node * i_ang + j_rad (0-based)
    def element_nodes(self, i_ang, j_rad):
        nr = self.n_rad_node
        nxt = (i_ang + 1) % self.params.n_ang
        return (nr * i_ang + j_rad, nr * i_ang + j_rad + 1, nr * nxt + j_rad + 1, nr * nxt + j_rad)

    def element_dofs(self, i_ang, j_rad):
        nodes = self.element_nodes(i_ang, j_rad)
        return np.array([4 * nodes[k] + t for t in range(4) for k in range(4)])

    def _ring_matrices(self, j_rad):
        """Element M, G, K of radial ring j_rad (identical around the circumference)."""
        p = self.params
        dr, da, om = self.drad, self.dang, self.omega
        rho_t = p.density * p.thickness
        D0 = p.youngs_modulus * p.thickness / (1 - p.poisson ** 2)
        nu = p.poisson
        ri, ro = p.ri, p.ro
        c3 = rho_t * om ** 2 / (8 * D0)
        den = ro ** 2 * (1 + nu) - ri ** 2 * (1 - nu)
        c1 = c3 / den * (ro ** 4 * (3 + nu) + ri ** 4 * (1 - nu))
        c2 = -c3 * ri ** 2 * ro ** 2 / den * (ro ** 2 * (3 + nu) - ri ** 2 * (1 + nu))
        Dc = p.youngs_modulus * p.thickness ** 3 / (12 * (1 - nu ** 2))
        D = Dc * np.array([[1, nu, 0], [nu, 1, 0], [0, 0, 0.5 * (1 - nu)]])
        gp, gw = gauss3(self.profile.single_precision_literals)
        r0 = self.rad_grid[j_rad] + 0.5 * dr
        Me = np.zeros((16, 16))
        Ge = np.zeros((16, 16))
        Ke = np.zeros((16, 16))
        for m in range(3):
            rg = r0 + dr / 2 * gp[m]
            qrr = D0 * (c1 * (1 + nu) - c2 / rg ** 2 * (1 - nu) - c3 * rg ** 2 * (3 + nu))
            qtt = D0 * (c1 * (1 + nu) + c2 / rg ** 2 * (1 - nu) - c3 * rg ** 2 * (1 + 3 * nu))
            for n in range(3):
                s = shape_functions(gp[m], gp[n], dr, da)
                w = gw[m] * gw[n] * rg * dr * da / 4
                B = np.array([-4 / dr ** 2 * s["Naa"],
                              -2 / (dr * rg) * s["Na"] - 4 / (da ** 2 * rg ** 2) * s["Nbb"],
                              -8 / (rg * dr * da) * s["Nab"] + 4 / (rg ** 2 * da) * s["Nb"]])
                F = np.array([2 / dr * s["Na"], 2 / (da * rg) * s["Nb"]])
                Nt = 2 / da * s["Nb"]               # dN/dtheta
                Me += w * rho_t * np.outer(s["N"], s["N"])
                Ge += w * 2 * rho_t * om * np.outer(s["N"], Nt)
                Ke += w * (B.T @ D @ B + F.T @ np.diag([qrr, qtt]) @ F
                           - rho_t * om ** 2 * np.outer(Nt, Nt))
        return Me, Ge, Ke

    def _assemble(self):
        p = self.params
        n = self.ndof
        M = np.zeros((n, n))
        G = np.zeros((n, n))
        K = np.zeros((n, n))
        for j in range(p.n_rad):
            Me, Ge, Ke = self._ring_matrices(j)
            for i in range(p.n_ang):
                d = self.element_dofs(i, j)
                ix = np.ix_(d, d)
                M[ix] += Me
                G[ix] += Ge
                K[ix] += Ke
        self.M, self.K = M, K
        self.G = G + p.damp_mass * M + p.damp_stiff * K

    # ------------------------------------------------------------- modal analysis
    def natural_frequencies(self, count=10, spinning=False):
        """Natural frequencies (Hz) of the clamped plate, ascending.

        ``spinning=False``: the stationary plate (bending stiffness only, Omega = 0
        terms are already zero when rpm = 0).  Gyroscopic terms are ignored.
        """
        f = self.free
        K = self.K[np.ix_(f, f)]
        M = self.M[np.ix_(f, f)]
        lam = sla.eigh(K, M, eigvals_only=True, subset_by_index=[0, min(count, f.size) - 1])
        return np.sqrt(np.maximum(lam, 0.0)) / (2 * pi)

    def umbrella_frequency(self):
        """Frequency (Hz) of the first axisymmetric (0 nodal diameter) mode."""
        f = self.free
        K = self.K[np.ix_(f, f)]
        M = self.M[np.ix_(f, f)]
        lam, vec = sla.eigh(K, M, subset_by_index=[0, min(40, f.size) - 1])
        full = np.zeros((self.ndof, vec.shape[1]))
        full[f] = vec
        w = full[0::4].reshape(self.params.n_ang, self.n_rad_node, -1)  # [ang, rad, mode]
        for k in range(vec.shape[1]):
            rim = w[:, -1, k]
            if np.abs(rim).max() > 0 and np.ptp(rim) < 1e-6 * np.abs(rim).max():
                return float(np.sqrt(lam[k]) / (2 * pi))
        raise RuntimeError("no axisymmetric mode among the lowest 40")

    # ------------------------------------------------------------- time stepping
    def reset(self):
        self.w = np.zeros(self.ndof)
        self.v = np.zeros(self.ndof)
        self.a = np.zeros(self.ndof)
        self._lu = None
        self._lu_dt = None

    def _factor(self, dt):
        p = self.params
        f = self.free
        A = (self.M + p.newmark_gamma * dt * self.G + 0.5 * p.newmark_2beta * dt * dt * self.K)
        self._lu = sla.lu_factor(A[np.ix_(f, f)])
        self._lu_dt = dt

    def body_load(self, acceleration):
        """Inertia load of a uniform z acceleration (m/s^2) on every w DOF."""
        e = np.zeros(self.ndof)
        e[0::4] = 1.0
        return -(self.M @ e) * acceleration

    def step(self, dt, acceleration=0.0, external=None, limiter=None, ramp_point=None):
        """Advance one Newmark step of size ``dt`` under the shock acceleration (m/s^2).

        The factorisation is done once for the first ``dt`` and reused (legacy: the
        disk is solved with the coarse step only).

        ``limiter`` (:class:`~cml_dluls.structure.ramp.DiskRampLimiter`) with
        ``ramp_point`` (r, theta) where the plate is read under the ramp (section 11,
        ``solve_disk``): when the unconstrained step leaves |w| there beyond the ramp
        clearance (towards a ramp that exists), the step is solved again with one extra
        Lagrange constraint that puts w there on the clearance, c.a = 2 (w_c - c.w_pred)
        / (beta2 dt^2), by the Schur complement of the factored matrix.  Returns the
        constraint multiplier ramp_cntf (N, positive pushes the disk towards -w), or 0.
        """
        p = self.params
        if self._lu is None or self._lu_dt != dt:
            self._factor(dt)
        g, b2 = p.newmark_gamma, p.newmark_2beta
        wp = self.w + dt * self.v + 0.5 * (1 - b2) * dt * dt * self.a
        vp = self.v + (1 - g) * dt * self.a
        rhs = self.body_load(acceleration) - self.G @ vp - self.K @ wp
        if external is not None:
            rhs = rhs + external
        f = self.free
        a = np.zeros(self.ndof)
        a[f] = sla.lu_solve(self._lu, rhs[f])
        ramp_force = 0.0
        if limiter is not None and ramp_point is not None:
            c = self.point_coefficients(*ramp_point)
            w_cnst = limiter.target(float(c @ (wp + 0.5 * b2 * dt * dt * a)))
            if w_cnst is not None:
                lmbd = 2.0 / (dt * dt * b2) * (w_cnst - float(c @ wp))
                q = np.zeros(self.ndof)
                q[f] = sla.lu_solve(self._lu, c[f])
                ramp_force = (float(c @ a) - lmbd) / float(c @ q)
                a = a - ramp_force * q
        self.a = a
        self.v = vp + g * dt * a
        self.w = wp + 0.5 * b2 * dt * dt * a
        return ramp_force

    def reading_angle(self, theta, t):
        """Angle at which the plate is read for a space-fixed angle ``theta`` at time ``t``:
        legacy (``disk_model_defects``) reads the space-fixed matrices in the rotating frame,
        theta - Omega t; corrected reads them at theta."""
        return theta - self.omega * t if self.profile.disk_model_defects else theta

    def point_coefficients(self, r, theta):
        """c with w(r, theta) = c . w_dofs (the plate's shape functions at the point)."""
        i, j, a, b = self.locate(r, theta)
        s = shape_functions(a, b, self.drad, self.dang)
        c = np.zeros(self.ndof)
        np.add.at(c, self.element_dofs(i, j), s["N"])
        return c

    # ------------------------------------------------------------- response at a point
    def locate(self, r, theta):
        """Element (i_ang, j_rad) and natural coordinates (a, b) of a polar point."""
        p = self.params
        theta = theta % (2 * pi)
        j = int(np.clip((r - p.ri) // self.drad, 0, p.n_rad - 1))
        i = int(np.clip(theta // self.dang, 0, p.n_ang - 1))
        r1 = self.rad_grid[j]
        a = (2 * r - (2 * r1 + self.drad)) / self.drad
        t1 = i * self.dang
        b = (2 * theta - (2 * t1 + self.dang)) / self.dang
        return i, j, a, b

    def response_at(self, r, theta, w=None):
        """Disk displacement w, dw/dr and (1/r) dw/dtheta at (r, theta) (space-fixed)."""
        w = self.w if w is None else w
        i, j, a, b = self.locate(r, theta)
        s = shape_functions(a, b, self.drad, self.dang)
        we = w[self.element_dofs(i, j)]
        return (float(s["N"] @ we), float(2 / self.drad * s["Na"] @ we),
                float(2 / (r * self.dang) * s["Nb"] @ we))


@dataclass(frozen=True)
class DiskUnderSlider:
    """What the slider sees of the disk (disk_atd.dat columns 3-5)."""
    w: float         #: w_trn, subtracted from the reference-plane spacing (m)
    slope_x: float   #: Dw_x_susp (rad)
    slope_y: float   #: Dw_y_susp (rad)
    d_rad: float = 0.0
    d_ang: float = 0.0


def slider_polar_position(ra, xact, skew, base_ang):
    """Slider radius and angle on the disk for an in-line rotary actuator.

    ``ra`` radius, ``xact`` pivot-to-slider arm length, ``skew`` internal skew (rad);
    returns (r, theta) with theta in [0, 2 pi), as init.f/dynamics.f place it.
    """
    x_cent = np.sqrt(ra * ra + xact * xact - 2 * ra * xact * np.sin(skew))
    ang = np.arccos((x_cent ** 2 + ra ** 2 - xact ** 2) / (2 * x_cent * ra))
    theta = ang + base_ang - pi
    x, y = ra * np.cos(theta), ra * np.sin(theta)
    return float(np.hypot(x, y)), float(np.arctan2(y, x) % (2 * pi))


def disk_under_slider(model: DiskModel, r, theta, t, skew) -> DiskUnderSlider:
    """Disk displacement and slopes under the slider, with the legacy signs.

    Legacy (``disk_model_defects``) reads the plate at theta - Omega t (rotating
    frame) although the matrices are space-fixed; corrected reads it at theta.
    """
    w, wr, wt = model.response_at(r, model.reading_angle(theta, t))
    w_trn, d_rad, d_ang = -w, -wr, wt
    ssk, csk = np.sin(skew), np.cos(skew)
    return DiskUnderSlider(w=w_trn, slope_x=float(-d_rad * ssk - d_ang * csk),
                           slope_y=float(d_rad * csk - d_ang * ssk), d_rad=d_rad, d_ang=d_ang)
