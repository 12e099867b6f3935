"""Boundary-element impact model: elastic half-space contact (dissertation chapter 3).

The disk (or slider) surface is an elastic half-space with effective modulus
E* (1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2).  The normal surface displacement under a
pressure p is the Boussinesq integral

    u(x, y) = 1/(π E*) ∫∫ p(ξ, η) / r dξ dη,   r = |(x, y) − (ξ, η)|.

The contact area is split into rectangular elements of constant pressure; the integral
of 1/r over a rectangle has the closed form (Love 1929)

    ∫∫ dξ dη / r = [[ a·asinh(b/|a|) + b·asinh(a/|b|) ]]   over the four corners,

(a, b the corner offsets from the field point), so the influence matrix
C_ij = (displacement at the centre of element i per unit pressure on element j) is
exact for the element model.  Elements lie on a uniform grid, so C_ij depends only on the
index offset and is tabulated once per grid (:class:`BEMGrid`).

Contact problem (:func:`solve_contact`): given the rigid interference d_i ≥ 0 (the
overlap the surface must accommodate), find the active set A and pressures with
C_AA p_A = d_A, p_A ≥ 0, and u_i ≤ d_i outside A.  The active-set iteration starts
from the overlapping elements, removes tensile elements and adds penetrating ones until
the set stops changing (dissertation section 3.3).

*Radius of effect* (dissertation section 3.4): C_ij is dropped beyond a centre distance r_e, which
makes C_AA sparse (CSR storage, sparse LU).  The truncation under-estimates the
displacement and hence over-estimates the force; :func:`radius_of_effect_error` gives the
error as a function of r_e.

*Impact stiffness* (dissertation section 3.5): the interference of a slider of attitude
(z, θ_pitch, θ_roll) is d = d0 − z + θ_p·(x − x_g) − θ_r·(y − y_g) type linear; the
derivatives of the contact force and moments with respect to the three attitude values
follow from three extra solves with the factorised C_AA (the active set held fixed):
∂p_A/∂q = C_AA⁻¹ ∂d_A/∂q.

Decisions: constant-pressure rectangles collocated at element
centres (the dissertation's analytic element integrals; its triangles are replaced by the
rectangles of a uniform grid, for which the integral is the same closed form and C is
translation-invariant); an element is in contact when its centre is.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import NumericalError


def effective_modulus(e1: float, nu1: float, e2: float = np.inf, nu2: float = 0.0) -> float:
    """E* with 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2 (E2 = inf: rigid counter-face)."""
    inv = (1.0 - nu1 * nu1) / e1
    if np.isfinite(e2):
        inv += (1.0 - nu2 * nu2) / e2
    return 1.0 / inv


def _corner(a, b):
    """a·asinh(b/|a|) + b·asinh(a/|b|), with the limits 0 when a or b is 0."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(a != 0.0, a * np.arcsinh(b / np.where(a != 0.0, np.abs(a), 1.0)), 0.0)
        t2 = np.where(b != 0.0, b * np.arcsinh(a / np.where(b != 0.0, np.abs(b), 1.0)), 0.0)
    return t1 + t2


def rect_inverse_distance_integral(x, y, x1, x2, y1, y2):
    """∫_{x1}^{x2} ∫_{y1}^{y2} dξ dη / |(x, y) − (ξ, η)| (closed form, vectorised)."""
    ax1, ax2 = x1 - x, x2 - x
    by1, by2 = y1 - y, y2 - y
    return _corner(ax2, by2) - _corner(ax1, by2) - _corner(ax2, by1) + _corner(ax1, by1)


@dataclass
class BEMGrid:
    """Uniform grid of ``nx`` × ``ny`` rectangular elements of size ``dx`` × ``dy``.

    Element (i, j) has centre (x0 + (i + ½)dx, y0 + (j + ½)dy); flat index i·ny + j.
    ``e_star`` the effective modulus (Pa, or any consistent unit).  ``radius`` the radius
    of effect (None: full kernel).
    """

    x0: float
    y0: float
    dx: float
    dy: float
    nx: int
    ny: int
    e_star: float
    radius: Optional[float] = None
    kernel: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        di = np.arange(-(self.nx - 1), self.nx)
        dj = np.arange(-(self.ny - 1), self.ny)
        ox = di[:, None] * self.dx
        oy = dj[None, :] * self.dy
        k = rect_inverse_distance_integral(0.0, 0.0, ox - 0.5 * self.dx, ox + 0.5 * self.dx,
                                           oy - 0.5 * self.dy, oy + 0.5 * self.dy)
        k = k / (np.pi * self.e_star)
        if self.radius is not None:
            k = np.where(np.hypot(ox, oy) <= self.radius, k, 0.0)
        self.kernel = k        # kernel[di + nx-1, dj + ny-1]

    @property
    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Element centres (nx, ny) arrays X, Y."""
        xc = self.x0 + (np.arange(self.nx) + 0.5) * self.dx
        yc = self.y0 + (np.arange(self.ny) + 0.5) * self.dy
        return np.meshgrid(xc, yc, indexing="ij")

    def ij(self, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.divmod(np.asarray(idx), self.ny)

    def influence(self, rows: np.ndarray, cols: Optional[np.ndarray] = None) -> np.ndarray:
        """Dense block C[rows, cols] (flat indices)."""
        cols = rows if cols is None else cols
        ir, jr = self.ij(rows)
        ic, jc = self.ij(cols)
        return self.kernel[(ir[:, None] - ic[None, :]) + self.nx - 1,
                           (jr[:, None] - jc[None, :]) + self.ny - 1]

    def influence_sparse(self, idx: np.ndarray) -> sp.csr_matrix:
        """C[idx, idx] keeping only pairs within the radius of effect (CSR).

        Built offset by offset over the stencil of the radius (no dense n² work)."""
        if self.radius is None:
            return sp.csr_matrix(self.influence(idx))
        idx = np.asarray(idx)
        n = idx.size
        amap = -np.ones((self.nx, self.ny), dtype=np.int64)
        ia, ja = self.ij(idx)
        amap[ia, ja] = np.arange(n)
        ri = int(np.floor(self.radius / self.dx))
        rj = int(np.floor(self.radius / self.dy))
        rows, cols, vals = [], [], []
        for di in range(-ri, ri + 1):
            for dj in range(-rj, rj + 1):
                v = self.kernel[di + self.nx - 1, dj + self.ny - 1] if (
                    abs(di) < self.nx and abs(dj) < self.ny) else 0.0
                if v == 0.0:
                    continue
                ib, jb = ia - di, ja - dj
                ok = (ib >= 0) & (ib < self.nx) & (jb >= 0) & (jb < self.ny)
                nb = np.full(n, -1, dtype=np.int64)
                nb[ok] = amap[ib[ok], jb[ok]]
                sel = nb >= 0
                rows.append(np.nonzero(sel)[0])
                cols.append(nb[sel])
                vals.append(np.full(int(sel.sum()), v))
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                     np.concatenate(cols))), shape=(n, n))

    def displacement(self, p: np.ndarray) -> np.ndarray:
        """Surface displacement (nx, ny) at the element centres from pressures p (nx, ny)."""
        from scipy.signal import fftconvolve
        u = fftconvolve(np.asarray(p, float).reshape(self.nx, self.ny), self.kernel,
                        mode="full")
        return u[self.nx - 1:2 * self.nx - 1, self.ny - 1:2 * self.ny - 1]


class _Factor:
    """Factorised C_AA (dense Cholesky or sparse LU) with a ``solve``."""

    def __init__(self, grid: BEMGrid, active: np.ndarray):
        if grid.radius is None:
            self._c = sla.cho_factor(grid.influence(active))
            self._dense = True
        else:
            self._lu = spla.splu(grid.influence_sparse(active).tocsc())
            self._dense = False

    def solve(self, b):
        return sla.cho_solve(self._c, b) if self._dense else self._lu.solve(b)


@dataclass
class ContactSolution:
    """Result of :func:`solve_contact`: pressures (nx, ny), active mask, force, counts."""

    p: np.ndarray
    active: np.ndarray
    force: float
    iterations: int
    factor: object = field(repr=False, default=None)
    active_idx: np.ndarray = field(repr=False, default=None)


def solve_contact(grid: BEMGrid, interference: np.ndarray, max_iter: int = 100,
                  add_penetrating: bool = True) -> ContactSolution:
    """Active-set solution of C_AA p_A = d_A, p ≥ 0 (dissertation section 3.3).

    ``interference`` (nx, ny): d = overlap of the undeformed surfaces (> 0 where they
    overlap).  Start with A = {d > 0}; each pass solves on A, removes the elements with
    p < 0 and (``add_penetrating``) adds elements outside A whose displacement falls short
    of their interference (u < d, i.e. still penetrating); stops when A is unchanged.
    """
    d = np.asarray(interference, float).reshape(-1)
    active = d > 0.0
    area = grid.dx * grid.dy
    fac = None
    idx = np.nonzero(active)[0]
    for it in range(1, max_iter + 1):
        idx = np.nonzero(active)[0]
        p = np.zeros(d.size)
        if idx.size == 0:
            return ContactSolution(p.reshape(grid.nx, grid.ny), active.reshape(grid.nx, grid.ny),
                                   0.0, it, None, idx)
        fac = _Factor(grid, idx)
        p[idx] = fac.solve(d[idx])
        new = active.copy()
        new[idx[p[idx] < 0.0]] = False
        if add_penetrating and np.array_equal(new, active):
            u = grid.displacement(p.reshape(grid.nx, grid.ny)).reshape(-1)
            pen = (~active) & (d - u > 1e-12 * max(np.abs(d).max(), 1e-300))
            new |= pen
        if np.array_equal(new, active):
            p = np.maximum(p, 0.0)
            return ContactSolution(p.reshape(grid.nx, grid.ny),
                                   active.reshape(grid.nx, grid.ny), float(p.sum() * area),
                                   it, fac, idx)
        active = new
    raise RuntimeError("BEM active-set iteration did not converge")


@dataclass(frozen=True)
class ImpactLoads:
    """Contact force F (N), moments about (xg, yg) and their 3×3 stiffness.

    Moment convention: M_pitch = Σ p A (x − x_g), M_roll = Σ p A (y − y_g).  The attitude
    q = (z, θ_x, θ_y) enters the interference as d = d0 − z − θ_x (x − x_g) − θ_y (y − y_g)
    (z the spacing increase at the pivot, θ_x, θ_y the slopes of the slider face);
    ``stiffness[i, j]`` = −∂(F, M_pitch, M_roll)_i/∂q_j (positive for a stiffening contact).
    """

    force: float
    pitch_moment: float
    roll_moment: float
    stiffness: np.ndarray
    solution: ContactSolution


def impact_loads(grid: BEMGrid, interference: np.ndarray, xg: float, yg: float) -> ImpactLoads:
    """Contact loads and impact stiffness from three extra solves (dissertation section 3.5)."""
    sol = solve_contact(grid, interference)
    X, Y = grid.centres
    area = grid.dx * grid.dy
    lx = (X - xg).reshape(-1)
    ly = (Y - yg).reshape(-1)
    p = sol.p.reshape(-1)
    f = float(p.sum() * area)
    mp = float((p * lx).sum() * area)
    mr = float((p * ly).sum() * area)
    k = np.zeros((3, 3))
    idx = sol.active_idx
    if idx is not None and idx.size and sol.factor is not None:
        dd = np.stack([-np.ones(idx.size), -lx[idx], -ly[idx]], axis=1)   # ∂d/∂q
        dp = sol.factor.solve(dd)                                          # three solves
        arms = np.stack([np.ones(idx.size), lx[idx], ly[idx]], axis=0)
        k = -(arms @ dp) * area
    return ImpactLoads(f, mp, mr, k, sol)


# ---------------------------------------------------------------------------
# analytic references (flat punch, Hertz) for checking the element model

def flat_punch_pressure(r, a: float, force: float):
    """Rigid flat punch: p(r) = F / (2π a sqrt(a² − r²)), r < a."""
    r = np.asarray(r, float)
    return force / (2.0 * np.pi * a * np.sqrt(a * a - r * r))


def flat_punch_force(a: float, delta: float, e_star: float) -> float:
    """F = 2 E* a δ."""
    return 2.0 * e_star * a * delta


def hertz(radius: float, delta: float, e_star: float):
    """Hertz sphere on a half-space: (contact radius a, force F, peak pressure p0)."""
    a = np.sqrt(radius * delta)
    f = 4.0 / 3.0 * e_star * np.sqrt(radius) * delta ** 1.5
    p0 = 2.0 * e_star * a / (np.pi * radius)
    return a, f, p0


def punch_grid(a: float, n_per_radius: int, e_star: float, margin: float = 1.0,
               radius: Optional[float] = None) -> BEMGrid:
    """Square grid centred on the origin covering |x|, |y| ≤ margin·a."""
    h = a / n_per_radius
    n = 2 * int(np.ceil(margin * n_per_radius))
    return BEMGrid(-0.5 * n * h, -0.5 * n * h, h, h, n, n, e_star, radius)


def radius_of_effect_error(a: float, delta: float, e_star: float, radii_over_a,
                           n_per_radius: int = 12) -> np.ndarray:
    """Relative flat-punch force error (F_re − F_full)/F_full for each r_e/a in ``radii``
    (dissertation section 3.4, Fig. 3.5): the truncated kernel against the full kernel on the same mesh."""
    g_full = punch_grid(a, n_per_radius, e_star)
    X, Y = g_full.centres
    d = np.where(np.hypot(X, Y) < a, delta, 0.0)
    f_full = solve_contact(g_full, d, add_penetrating=False).force
    out = []
    for ra in radii_over_a:
        g = punch_grid(a, n_per_radius, e_star, radius=ra * a)
        out.append((solve_contact(g, d, add_penetrating=False).force - f_full) / f_full)
    return np.array(out)


# ---------------------------------------------------------------------------
# contact on scattered nodes (the nodes of an FE air-bearing mesh)

@dataclass
class NodalContact:
    """Result of :func:`solve_nodal_contact`: nodal pressures (Pa), active nodes, force."""

    p: np.ndarray
    active: np.ndarray
    force: float
    iterations: int


def nodal_influence(points: np.ndarray, areas: np.ndarray, e_star: float,
                    radius: Optional[float] = None) -> np.ndarray:
    """Influence matrix C_ij (m/Pa) between scattered nodes with lumped areas.

    Node j carries a uniform pressure over its area A_j: off the diagonal the Boussinesq
    point-load kernel A_j/(π E* r_ij), on it the centre displacement of a uniformly loaded
    disk of the same area, 2 a_i/E* with a_i = sqrt(A_i/π) (∫∫ dA/r over the disk = 2π a).
    ``radius``: the radius of effect, C_ij = 0 beyond it (dissertation section 3.4)."""
    pts = np.asarray(points, float)
    a = np.asarray(areas, float)
    r = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(r, 1.0)
    c = a[None, :] / (np.pi * e_star * r)
    np.fill_diagonal(c, 2.0 * np.sqrt(a / np.pi) / e_star)
    if radius is not None:
        far = r > radius
        np.fill_diagonal(far, False)
        c[far] = 0.0
    return c


def solve_nodal_contact(points: np.ndarray, areas: np.ndarray, interference: np.ndarray,
                        e_star: float, radius: Optional[float] = None,
                        max_iter: int = 100) -> NodalContact:
    """Active-set solution of C_AA p_A = d_A, p ≥ 0 on scattered nodes (as
    :func:`solve_contact` on a grid): start from the overlapping nodes (d > 0), drop
    tensile nodes, re-admit overlapping nodes whose elastic displacement falls short of
    their interference, until the set is unchanged.  Only overlapping nodes can be in
    contact (the displacement is non-negative), so the problem lives on them."""
    d = np.asarray(interference, float)
    cand = np.nonzero(d > 0.0)[0]
    p = np.zeros(d.size)
    if cand.size == 0:
        return NodalContact(p, np.zeros(d.size, bool), 0.0, 0)
    c = nodal_influence(np.asarray(points)[cand], np.asarray(areas)[cand], e_star, radius)
    dc = d[cand]
    act = np.ones(cand.size, bool)
    seen = set()
    for it in range(1, max_iter + 1):
        idx = np.nonzero(act)[0]
        pc = np.zeros(cand.size)
        if idx.size:
            pc[idx] = np.linalg.solve(c[np.ix_(idx, idx)], dc[idx])
        new = act & (pc >= 0.0)
        if np.array_equal(new, act):
            u = c @ pc
            new = act | (dc - u > 1e-12 * dc.max())
        key = new.tobytes()
        if np.array_equal(new, act) or key in seen:
            # unchanged, or a set seen before (a node dropped as tensile and re-admitted
            # as penetrating): the present non-negative solution
            p[cand] = np.maximum(pc, 0.0)
            a = np.zeros(d.size, bool)
            a[cand[act]] = True
            return NodalContact(p, a, float((p * np.asarray(areas)).sum()), it)
        seen.add(act.tobytes())
        act = new
    raise NumericalError("BEM active-set iteration did not converge")
