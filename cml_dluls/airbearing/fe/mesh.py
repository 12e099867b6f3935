"""Conforming triangular meshes of the slider air-bearing surface (dissertation ch. 4.3).

The mesh is built from the rail geometry (``rail.dat`` through
:func:`cml_dluls.geometry.rails.prepare_geometry`) so that element edges lie on

* the slider outline (the rectangle 0 ≤ x ≤ 1, 0 ≤ y ≤ W/L, normalised by L),
* every rail edge (the recess step), and
* for edges with a wall profile, the outer (mitred) wall line, so the wall band is
  meshed by its own elements;

i.e. the recess is smooth inside every element.  "Dense-edge" strategy: those lines
are subdivided into pieces of length ``edge_h`` before triangulation, and a second pass
limits the element area by the distance to the nearest line, so elements grow from
``edge_h`` at the walls to ``h_max`` far away (ratio ``grading``).

The planar straight-line graph is cleaned before Triangle sees it (Shewchuk's Triangle
is fragile with duplicate points and overlapping segments): segments are clipped to the
slider, split at all mutual intersections and T-junctions, end points merged within
``merge_tol`` and duplicate pieces removed.

Also here: uniform refinement / re-meshing with an element-wise area limit
(:func:`refine`), node location by the greedy element walk (:func:`locate`) and
prolongation of a nodal solution from a coarse to a fine mesh (:func:`prolong`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import triangle
from numba import njit

from ...geometry.rails import SliderGeometry


@dataclass
class FEMesh:
    """Linear-triangle mesh in normalised coordinates (x/L, y/L).

    ``nodes`` (N, 2); ``tris`` (M, 3) counter-clockwise; ``lines`` (S, 2) the constrained
    edges (node pairs) the mesh conforms to; ``yl`` the slider width W/L;
    ``boundary`` (N,) bool, nodes on the slider outline (P = 1 there).
    """

    nodes: np.ndarray
    tris: np.ndarray
    lines: np.ndarray
    yl: float
    boundary: np.ndarray = field(init=False)
    neighbors: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.nodes = np.ascontiguousarray(self.nodes, dtype=float)
        tris = np.ascontiguousarray(self.tris, dtype=np.int64)
        # counter-clockwise orientation
        a = self.signed_area2(self.nodes, tris)
        flip = a < 0
        tris[flip] = tris[flip][:, [0, 2, 1]]
        self.tris = tris
        tol = 1e-9
        x, y = self.nodes[:, 0], self.nodes[:, 1]
        self.boundary = ((x < tol) | (x > 1.0 - tol) | (y < tol) | (y > self.yl - tol))
        self.neighbors = triangle_neighbors(self.tris)

    @staticmethod
    def signed_area2(nodes, tris):
        p0, p1, p2 = nodes[tris[:, 0]], nodes[tris[:, 1]], nodes[tris[:, 2]]
        return ((p1[:, 0] - p0[:, 0]) * (p2[:, 1] - p0[:, 1])
                - (p2[:, 0] - p0[:, 0]) * (p1[:, 1] - p0[:, 1]))

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.tris.shape[0])

    @property
    def areas(self) -> np.ndarray:
        return 0.5 * self.signed_area2(self.nodes, self.tris)

    @property
    def centroids(self) -> np.ndarray:
        return self.nodes[self.tris].mean(axis=1)

    def edge_midpoints(self) -> np.ndarray:
        """(M, 3, 2) mid-points of the element edges opposite nodes 0, 1, 2."""
        p = self.nodes[self.tris]
        return 0.5 * (p[:, [1, 2, 0]] + p[:, [2, 0, 1]])


def triangle_neighbors(tris: np.ndarray) -> np.ndarray:
    """(M, 3) element across the edge opposite each local node (−1 on the boundary)."""
    m = tris.shape[0]
    e = np.concatenate([tris[:, [1, 2]], tris[:, [2, 0]], tris[:, [0, 1]]])
    owner = np.concatenate([np.arange(m)] * 3)
    local = np.repeat(np.arange(3), m)
    key = np.sort(e, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    ks = key[order]
    same = np.all(ks[1:] == ks[:-1], axis=1)
    nb = -np.ones((m, 3), dtype=np.int64)
    i = np.nonzero(same)[0]
    a, b = order[i], order[i + 1]
    nb[owner[a], local[a]] = owner[b]
    nb[owner[b], local[b]] = owner[a]
    return nb


# ---------------------------------------------------------------------------
# planar straight-line graph of the rail geometry

def _clip(p, q, xmax, ymax):
    """Liang–Barsky clip of segment p→q to [0, xmax] × [0, ymax]; None if outside."""
    t0, t1 = 0.0, 1.0
    d = q - p
    for pk, qk in ((-d[0], p[0]), (d[0], xmax - p[0]), (-d[1], p[1]), (d[1], ymax - p[1])):
        if pk == 0.0:
            if qk < 0.0:
                return None
        else:
            t = qk / pk
            if pk < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
    if t0 >= t1:
        return None
    return p + t0 * d, p + t1 * d


def geometry_lines(geom: SliderGeometry, walls: bool = True) -> np.ndarray:
    """Raw (S, 2, 2) line segments: slider outline, rail edges and outer wall lines."""
    xl, yl = 1.0, geom.yl
    segs = [((0, 0), (xl, 0)), ((xl, 0), (xl, yl)), ((xl, yl), (0, yl)), ((0, yl), (0, 0))]
    raw = []
    for k in range(geom.n_rails):
        n = int(geom.npts[k])
        for i in range(n):
            j = (i + 1) % n
            raw.append((np.array([geom.xr[k, i], geom.yr[k, i]]),
                        np.array([geom.xr[k, j], geom.yr[k, j]])))
            if walls and geom.wall[k, i] > 0:
                raw.append((np.array([geom.xwo[k, i], geom.ywo[k, i]]),
                            np.array([geom.xwo[k, j], geom.ywo[k, j]])))
    out = [np.array(s, float) for s in segs]
    for p, q in raw:
        c = _clip(p, q, xl, yl)
        if c is not None and np.hypot(*(c[1] - c[0])) > 1e-12:
            out.append(np.array(c))
    return np.array(out)


@njit(cache=True)
def _split_params(segs, tol):
    """For every segment, the parameters t in (0, 1) where another segment crosses or
    touches it (intersections, T-junctions, overlapping collinear end points)."""
    s = segs.shape[0]
    cap = 64
    params = np.zeros((s, cap))
    cnt = np.zeros(s, dtype=np.int64)
    for a in range(s):
        px, py = segs[a, 0, 0], segs[a, 0, 1]
        rx, ry = segs[a, 1, 0] - px, segs[a, 1, 1] - py
        la = np.sqrt(rx * rx + ry * ry)
        for b in range(s):
            if b == a:
                continue
            qx, qy = segs[b, 0, 0], segs[b, 0, 1]
            sx, sy = segs[b, 1, 0] - qx, segs[b, 1, 1] - qy
            # bounding-box reject
            if (max(px, px + rx) < min(qx, qx + sx) - tol or max(qx, qx + sx) < min(px, px + rx) - tol
                    or max(py, py + ry) < min(qy, qy + sy) - tol
                    or max(qy, qy + sy) < min(py, py + ry) - tol):
                continue
            den = rx * sy - ry * sx
            lb = np.sqrt(sx * sx + sy * sy)
            if abs(den) > 1e-12 * la * lb:
                t = ((qx - px) * sy - (qy - py) * sx) / den
                u = ((qx - px) * ry - (qy - py) * rx) / den
                if -tol / lb <= u <= 1 + tol / lb and tol / la < t < 1 - tol / la:
                    if cnt[a] < cap:
                        params[a, cnt[a]] = t
                        cnt[a] += 1
            # end points of b lying on a (T-junctions and collinear overlaps)
            for e in range(2):
                ex = segs[b, e, 0] - px
                ey = segs[b, e, 1] - py
                t = (ex * rx + ey * ry) / (la * la)
                dist = abs(ex * ry - ey * rx) / la
                if dist < tol and tol / la < t < 1 - tol / la:
                    if cnt[a] < cap:
                        params[a, cnt[a]] = t
                        cnt[a] += 1
    return params, cnt


def clean_pslg(segs: np.ndarray, merge_tol: float = 2e-4, edge_h: Optional[float] = None):
    """Vertices (V, 2) and segments (E, 2) of a clean PSLG from raw line segments.

    Segments are split at mutual intersections/T-junctions, points closer than
    ``merge_tol`` merged, degenerate and duplicate pieces dropped, and (``edge_h``) each
    piece subdivided into equal parts no longer than ``edge_h``.
    """
    params, cnt = _split_params(np.ascontiguousarray(segs, float), merge_tol)
    pts = []
    pieces = []
    for a in range(segs.shape[0]):
        t = np.unique(np.concatenate([[0.0, 1.0], params[a, :cnt[a]]]))
        p = segs[a, 0] + t[:, None] * (segs[a, 1] - segs[a, 0])
        base = sum(len(x) for x in pts)
        pts.append(p)
        pieces.append(np.stack([np.arange(t.size - 1), np.arange(1, t.size)], axis=1) + base)
    P = np.concatenate(pts)
    E = np.concatenate(pieces)
    # merge points closer than merge_tol (clusters of a k-d tree pair search)
    inv = _merge_points(P, merge_tol)
    _, first, inv = np.unique(inv, return_index=True, return_inverse=True)
    V = P[first]
    E = inv.ravel()[E]
    E = E[E[:, 0] != E[:, 1]]
    E = np.unique(np.sort(E, axis=1), axis=0)
    if edge_h is not None:
        verts = [V]
        out = []
        nv = V.shape[0]
        L = np.hypot(*(V[E[:, 1]] - V[E[:, 0]]).T)
        nsub = np.maximum(1, np.ceil(L / edge_h - 1e-9).astype(int))
        for (i, j), n in zip(E, nsub):
            if n == 1:
                out.append((i, j))
                continue
            t = np.arange(1, n) / n
            new = V[i] + t[:, None] * (V[j] - V[i])
            ids = np.arange(nv, nv + n - 1)
            verts.append(new)
            nv += n - 1
            chain = np.concatenate([[i], ids, [j]])
            out.extend(zip(chain[:-1], chain[1:]))
        V = np.concatenate(verts)
        E = np.array(out, dtype=np.int64)
    return V, E


def _merge_points(P, tol):
    """Cluster label of every point: points within ``tol`` (transitively) share one."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree
    pairs = cKDTree(P).query_pairs(tol, output_type="ndarray")
    n = P.shape[0]
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    return connected_components(g, directed=False)[1]


def _segment_distance(points, a, b):
    """Distance from each point (N, 2) to the nearest segment a→b (S, 2 each)."""
    d = np.full(points.shape[0], np.inf)
    ab = b - a
    l2 = np.maximum((ab * ab).sum(1), 1e-300)
    for k0 in range(0, a.shape[0], 256):       # chunks keep memory at N × 256
        sl = slice(k0, k0 + 256)
        ap = points[:, None, :] - a[None, sl]
        t = np.clip((ap * ab[None, sl]).sum(2) / l2[None, sl], 0.0, 1.0)
        c = ap - t[..., None] * ab[None, sl]
        d = np.minimum(d, np.sqrt((c * c).sum(2)).min(1))
    return d


@dataclass(frozen=True)
class MeshOptions:
    """Dense-edge mesh controls (normalised lengths).

    ``edge_h`` piece length on rail/wall lines; ``h_max`` largest element size far from
    them; ``grading`` growth of the element size with distance (h = edge_h + grading·d);
    ``min_angle`` Triangle's quality bound (degrees); ``walls`` mesh the outer wall lines.
    """

    edge_h: float = 0.01
    h_max: float = 0.05
    grading: float = 0.5
    min_angle: float = 28.0
    walls: bool = True
    #: features smaller than this (normalised) are merged away: rail files often have
    #: vertices a few nm apart that would force nm-sized elements
    merge_tol: float = 2e-4


def _area_of(h):
    return np.sqrt(3.0) / 4.0 * h * h


def mesh_slider(geom: SliderGeometry, options: MeshOptions = MeshOptions()) -> FEMesh:
    """Conforming, wall-graded mesh of the slider (see module docstring)."""
    return mesh_from_lines(geometry_lines(geom, options.walls), geom.yl, options)


def mesh_from_lines(segs: np.ndarray, yl: float, options: MeshOptions = MeshOptions()
                    ) -> FEMesh:
    """Dense-edge mesh of the rectangle [0, 1] × [0, yl] conforming to the line segments
    ``segs`` (S, 2, 2) (which must include the outline, as :func:`geometry_lines` does)."""
    V, E = clean_pslg(segs, options.merge_tol, options.edge_h)
    q = f"pq{options.min_angle:g}a{_area_of(options.h_max):.6e}"
    t = triangle.triangulate(dict(vertices=V, segments=E), q + "Q")
    # distance-graded second pass: limit each element by its distance to the interior
    # lines (sampled at edge_h, so the distance is exact to edge_h / 2)
    from scipy.spatial import cKDTree
    interior = ~_outline_segment(V[E[:, 0]], V[E[:, 1]], yl)
    ids = np.unique(E[interior])
    tree = cKDTree(V[ids]) if ids.size else None
    for _ in range(2):
        cen = t["vertices"][t["triangles"]].mean(1)
        d = tree.query(cen)[0] if tree is not None else np.full(cen.shape[0], np.inf)
        fin = np.isfinite(d)
        h = np.where(fin, np.minimum(options.edge_h + options.grading * np.where(fin, d, 0.0),
                                     options.h_max), options.h_max)
        t = triangle.triangulate(dict(vertices=t["vertices"], triangles=t["triangles"],
                                      segments=t["segments"],
                                      triangle_max_area=_area_of(h)),
                                 f"rpq{options.min_angle:g}aQ")
    return FEMesh(t["vertices"], t["triangles"], t["segments"], yl)


def uniform_mesh(geom: SliderGeometry, max_area: float, *, min_angle: float = 28.0,
                 walls: bool = True, merge_tol: float = 2e-4) -> FEMesh:
    """Quality mesh of the slider with one element-area limit ``max_area`` (units of L²)
    everywhere, conforming to the outline, rail edges and (``walls``) outer wall lines
    (the lines are not subdivided; Triangle adds the points the area limit and the
    ``min_angle`` bound need, so elements are smaller only where short rail pieces or
    narrow gaps between lines force them)."""
    V, E = clean_pslg(geometry_lines(geom, walls), merge_tol)
    t = triangle.triangulate(dict(vertices=V, segments=E),
                             f"pq{min_angle:g}a{float(max_area):.12f}Q")
    return FEMesh(t["vertices"], t["triangles"], t["segments"], geom.yl)


def outline_lines(yl: float) -> np.ndarray:
    """The four outline segments of the slider rectangle."""
    c = np.array([[0, 0], [1, 0], [1, yl], [0, yl]], float)
    return np.stack([c, np.roll(c, -1, axis=0)], axis=1)


def _outline_segment(a, b, yl, tol=1e-9):
    on = np.zeros(a.shape[0], bool)
    for k, v in ((0, 0.0), (0, 1.0), (1, 0.0), (1, yl)):
        on |= (np.abs(a[:, k] - v) < tol) & (np.abs(b[:, k] - v) < tol)
    return on


def rectangle_mesh(yl: float, h: float, min_angle: float = 28.0) -> FEMesh:
    """Quality mesh of the plain rectangle (flat slider) with element size ≈ h."""
    V = np.array([[0, 0], [1, 0], [1, yl], [0, yl]], float)
    E = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    V, E = clean_pslg(np.stack([V[E[:, 0]], V[E[:, 1]]], axis=1), edge_h=h)
    t = triangle.triangulate(dict(vertices=V, segments=E), f"pq{min_angle:g}a{_area_of(h):.6e}Q")
    return FEMesh(t["vertices"], t["triangles"], t["segments"], yl)


def refine(mesh: FEMesh, max_area: np.ndarray, min_angle: float = 28.0) -> FEMesh:
    """Re-mesh with an element-wise area limit (``max_area`` (M,), ≤ 0: no limit).

    Triangle refines the marked elements (Delaunay refinement keeps the constrained
    lines and the quality bound, so neighbours are re-triangulated as needed)."""
    ma = np.where(np.asarray(max_area, float) > 0, max_area, -1.0)
    t = triangle.triangulate(dict(vertices=mesh.nodes, triangles=mesh.tris,
                                  segments=mesh.lines, triangle_max_area=ma),
                             f"rpq{min_angle:g}aQ")
    return FEMesh(t["vertices"], t["triangles"], t["segments"], mesh.yl)


def refine_marked(mesh: FEMesh, marked: np.ndarray, factor: float = 0.25,
                  min_angle: float = 28.0) -> FEMesh:
    """Refine the ``marked`` elements to ``factor`` times their area (others unlimited)."""
    ma = np.where(marked, factor * mesh.areas, -1.0)
    return refine(mesh, ma, min_angle)


# ---------------------------------------------------------------------------
# greedy element walk and prolongation

@njit(cache=True)
def _walk(nodes, tris, nbr, pts, start):
    n = pts.shape[0]
    elem = np.empty(n, dtype=np.int64)
    bary = np.empty((n, 3))
    e = start
    m = tris.shape[0]
    for k in range(n):
        px, py = pts[k, 0], pts[k, 1]
        steps = 0
        while True:
            a, b, c = tris[e, 0], tris[e, 1], tris[e, 2]
            x0, y0 = nodes[a, 0], nodes[a, 1]
            x1, y1 = nodes[b, 0], nodes[b, 1]
            x2, y2 = nodes[c, 0], nodes[c, 1]
            det = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
            l1 = ((px - x0) * (y2 - y0) - (x2 - x0) * (py - y0)) / det
            l2 = ((x1 - x0) * (py - y0) - (px - x0) * (y1 - y0)) / det
            l0 = 1.0 - l1 - l2
            lmin = min(l0, min(l1, l2))
            if lmin >= -1e-12:
                break
            if l0 == lmin:
                j = 0
            elif l1 == lmin:
                j = 1
            else:
                j = 2
            nb = nbr[e, j]
            steps += 1
            if nb < 0 or steps > 4 * m:
                break          # outside the mesh (round-off at the outline): keep e
            e = nb
        elem[k] = e
        bary[k, 0] = l0
        bary[k, 1] = l1
        bary[k, 2] = l2
    return elem, bary


def locate(mesh: FEMesh, points: np.ndarray, start: int = 0):
    """Element containing each point and its barycentric coordinates (greedy walk).

    Points are visited in order and each walk starts from the previous point's element,
    so spatially ordered queries (the nodes of a fine mesh) cost O(1) steps each."""
    pts = np.ascontiguousarray(points, float)
    return _walk(mesh.nodes, mesh.tris, mesh.neighbors, pts, int(start))


def prolong(coarse: FEMesh, values: np.ndarray, fine: FEMesh) -> np.ndarray:
    """Linear interpolation of nodal ``values`` from ``coarse`` to the nodes of ``fine``.

    Fine nodes are walked in a spatially sorted order (by a coarse cell index) so that
    consecutive walks are short; barycentric weights outside [0, 1] at the outline are
    clipped."""
    pts = fine.nodes
    cell = np.floor(pts / 0.02).astype(np.int64)
    order = np.lexsort((np.where(cell[:, 0] % 2 == 0, cell[:, 1], -cell[:, 1]), cell[:, 0]))
    elem, bary = locate(coarse, pts[order])
    bary = np.clip(bary, 0.0, 1.0)
    bary /= bary.sum(1, keepdims=True)
    v = np.asarray(values, float)
    out = np.empty(pts.shape[0])
    out[order] = (v[coarse.tris[elem]] * bary).sum(1)
    return out
