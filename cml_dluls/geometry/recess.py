"""Slider recess at points, grid nodes and control-volume faces; attitude added.

Described in ``docs/file-formats.md`` §4.4 and ``docs/numerics.md`` §4.1-4.4 (the
legacy ``rail.f: pointrecess``, ``grid.f: gethx1``, ``gethx``).  Everything works in the legacy's normalised
units: coordinates x/L, y/L (grid arrays ``x[nx]``, ``y[ny]`` as in x.dat/y.dat),
recesses and spacings in units of the geometry's height scale ``geom.hm``
(multiply by ``geom.hm`` for metres).  Arrays over the grid are indexed
``[i, j]`` = (x index, y index), like the Fortran ``hxy(i,j)``.

Public API (documented contract for the other layers):

* :func:`point_recess(geom, x, y)` - recess at arbitrary points (any broadcastable
  shapes), the ``pointrecess`` algorithm;
* :func:`node_recess(geom, x, y)` - ``hxy[i, j]`` at every grid node (``gethx1``);
* :func:`face_recesses(geom, x, y)` - :class:`FaceRecesses` (min/max recess and step
  fraction of every CV face, ``gethx1``);
* :func:`add_attitude(node, faces, x, y, yl, hmin, hx0, hy)` - :class:`Spacing`
  (``gethx``): reference-plane spacing added to nodes and faces.

The kernels are numba-compiled and follow the legacy order of floating-point
operations, so the results are bit-identical to the Fortran's (no fused
multiply-add, no reassociation).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .rails import SliderGeometry

__all__ = ["point_recess", "node_recess", "face_recesses", "FaceRecesses", "Spacing",
           "add_attitude", "recess_kernel", "NAV", "STEP_EPSILON"]

#: Number of sample points along each CV face (``gethx1``: ``nav = 20``, both ends included).
NAV = 20
#: |max - min| below which a face counts as flat (``init.f``: ``epsilon = 1.0d-9``, units of h_m).
STEP_EPSILON = 1.0e-9


# ------------------------------------------------------------------ polygons
@njit(cache=True, error_model="numpy")
def _crossing_test(px, py, xx, yy, n):
    """Franklin's crossing-number test: -1 outside, 0 on an edge/vertex, 1 inside."""
    inout = -1
    for i in range(n):
        j = (i + 1) % n
        xi = xx[i] - px
        yi = yy[i] - py
        xj = xx[j] - px
        yj = yy[j] - py
        mx = xi >= 0.0
        kx = xj >= 0.0
        my = yi >= 0.0
        ky = yj >= 0.0
        if (not ((my or ky) and (mx or kx))) or (mx and kx):
            continue
        if my and ky and (mx or kx) and not (mx and kx):
            inout = -inout
            continue
        t = (yi * xj - xi * yj) / (xj - xi)
        if t < 0.0:
            continue
        if t == 0.0:
            return 0
        inout = -inout
    return inout


@njit(cache=True, error_model="numpy", inline="always")
def _inside_axis_edge(pa, pb, ai, aj, bi, bj):
    """True if the edge (ai, bi)-(aj, bj) is parallel to the b axis (ai − aj == 0), the
    point (pa, pb) on its line (pa == ai) and strictly between its ends in b."""
    if ai - aj == 0.0 and pa == ai:
        if bi < bj:
            lo, hi = bi, bj
        else:
            lo, hi = bj, bi
        if pb > lo and pb < hi:
            return True
    return False


@njit(cache=True, error_model="numpy")
def _on_axis_boundary(px, py, xx, yy, n):
    """True if (px, py) is a vertex or lies inside an axis-parallel edge (exact compares).

    Sloped edges are not detected (``PTONPOLYBOUNDARY``, ``docs/numerics.md`` §4.1 step 2).
    """
    for i in range(n):
        j = (i + 1) % n
        if px == xx[i] and py == yy[i]:
            return True
        # vertical edges, then horizontal ones
        if (_inside_axis_edge(px, py, xx[i], xx[j], yy[i], yy[j])
                or _inside_axis_edge(py, px, yy[i], yy[j], xx[i], xx[j])):
            return True
    return False


@njit(cache=True, error_model="numpy")
def _in_quad(xv, yv, qx, qy):
    """Point-in-quadrilateral test of the wall code (``IsPointInQuad``).

    ``qx``, ``qy`` (tuples) hold the 4 corners followed by corners 0 and 1 again.
    Horizontal edges (|dy| <= 1e-10) count a point on them as inside; a crossing
    through a vertex counts only when the polygon passes through the ray's level.
    """
    ncross = 0
    for i in range(4):
        if abs(qy[i + 1] - qy[i]) > 1.0e-10:
            if (qy[i] > yv and qy[i + 1] < yv) or (qy[i] < yv and qy[i + 1] > yv):
                xc = qx[i] + (qx[i + 1] - qx[i]) / (qy[i + 1] - qy[i]) * (yv - qy[i])
                if xv > xc:
                    ncross += 1
                if ncross > 1:
                    return False
            elif qy[i + 1] == yv:
                if (qy[i + 1] - qy[i + 2]) * (qy[i + 1] - qy[i]) < 0.0 and xv > qx[i + 1]:
                    ncross += 1
                if ncross > 1:
                    return False
        else:
            if (((xv >= qx[i] and xv <= qx[i + 1]) or (xv <= qx[i] and xv >= qx[i + 1]))
                    and abs(yv - qy[i]) < 1.0e-10):
                return True
    return ncross == 1


# ------------------------------------------------------------------ the recess
@njit(cache=True, error_model="numpy")
def _recess_at(xv, yv, npts, xr, yr, wall, kind, hstep, cramp, bbox, walled,
               xwi, ywi, xwo, ywo, flx_lo, fly_lo, flx_up, fly_up, wbox, rwbox,
               nwp, wpt, wrc, rebase, crown, camber, twist, yl, xt, ht, apply_taper,
               udg_b, udg_n, udg_t, udg_scale):
    nr = npts.shape[0]
    recess = rebase
    # 1. rails, last to first; the first containing the point decides (docs/file-formats.md §4.4.1)
    for k in range(nr - 1, -1, -1):
        if yv < bbox[k, 2] or yv > bbox[k, 3] or xv < bbox[k, 0] or xv > bbox[k, 1]:
            continue
        n = npts[k]
        inside = _crossing_test(xv, yv, xr[k], yr[k], n) != -1
        if not inside:
            inside = _on_axis_boundary(xv, yv, xr[k], yr[k], n)
        if inside:
            if kind[k] != 0:
                recess = hstep[k]
            else:
                recess = xv * cramp[k, 0] + yv * cramp[k, 1] + cramp[k, 2]
            break
    # 2. wall profiles of raised step rails, last rail to first, every edge (4.3)
    rold = recess
    for k in range(nr - 1, -1, -1):
        if (not walled[k] or yv < rwbox[k, 2] or yv > rwbox[k, 3] or xv < rwbox[k, 0]
                or xv > rwbox[k, 1]):
            continue
        for ip in range(npts[k]):
            iw = wall[k, ip]
            if (yv < wbox[k, ip, 2] or yv > wbox[k, ip, 3] or xv < wbox[k, ip, 0]
                    or xv > wbox[k, ip, 1] or iw == 0):
                continue
            x0 = xwi[k, ip]
            x1 = xwi[k, ip + 1]
            y0 = ywi[k, ip]
            y1 = ywi[k, ip + 1]
            # flush band (rounded convex corners)
            in_flush = _in_quad(xv, yv, (x0, x1, flx_up[k, ip], flx_lo[k, ip], x0, x1),
                                (y0, y1, fly_up[k, ip], fly_lo[k, ip], y0, y1))
            # mitred wall band
            x2 = xwo[k, ip + 1]
            y2 = ywo[k, ip + 1]
            in_wall = _in_quad(xv, yv, (x0, x1, x2, xwo[k, ip], x0, x1),
                               (y0, y1, y2, ywo[k, ip], y0, y1))
            if in_flush and not in_wall:
                continue  # convex corner: not on this wall
            if not (in_flush or in_wall):
                continue
            w = iw - 1
            last = nwp[w] - 1
            lam = (((y1 - y0) * (xv - x0) - (x1 - x0) * (yv - y0))
                   / ((y1 - y0) * (x2 - x0) - (x1 - x0) * (y2 - y0)))
            ew = lam * wpt[w, last] + (1.0 - lam) * wpt[w, 0]
            if in_flush:
                # regular wall: interpolate the profile at the normal distance ew
                for ipt in range(last):
                    e1 = wpt[w, ipt]
                    e2 = wpt[w, ipt + 1]
                    if ew >= e1 and ew < e2:
                        r1 = wrc[w, ipt]
                        r2 = wrc[w, ipt + 1]
                        recess = r1 + ((ew - e1) / (e2 - e1) * (r2 - r1))
                        break
            else:
                # corner sector: the profile swept around the nearer inner vertex
                recess = rebase
                dx = xv - xwi[k, ip]
                dy = yv - ywi[k, ip]
                dlo = np.sqrt(dx * dx + dy * dy)
                dx = xv - xwi[k, ip + 1]
                dy = yv - ywi[k, ip + 1]
                dup = np.sqrt(dx * dx + dy * dy)
                fd = dup if dup < dlo else dlo
                s0 = wpt[w, 0]
                for ipt in range(last):
                    e1 = wpt[w, ipt] - s0
                    e2 = wpt[w, ipt + 1] - s0
                    if fd >= e1 and fd < e2:
                        r1 = wrc[w, ipt]
                        r2 = wrc[w, ipt + 1]
                        recess = r1 + ((fd - e1) / (e2 - e1) * (r2 - r1))
                        break
            # a wall outside its rail never makes the surface deeper
            if ew > 1.0e-12:
                recess = min(recess, rold)
            rold = recess
    # 3. taper (CML Air; the dynamic code never applies it)
    if apply_taper and xv < xt:
        t = ht * (1.0 - xv / xt)
        recess = t if t > recess else recess
    # 4. crown, camber, twist
    crwn = 4.0 * crown * xv * (1.0 - xv)
    cmbr = 4.0 * camber * yv * (yl - yv) / (yl * yl)
    twst = 4.0 * twist * (xv - 0.5) * (yv - 0.5 * yl) / yl
    recess = recess - crwn - cmbr - twst
    # 5. CML Air user-defined geometry (nm, positive towards the disk)
    if udg_b.shape[0] > 0:
        recess = recess - _udg_height(xv, yv, udg_b, udg_n, udg_t) * udg_scale
    return recess


#: The scalar numba kernel for other numba code (e.g. CML Air's face averages):
#: ``recess_kernel(x, y, *geom.kernel_args())`` -> recess / hm at one point.  The argument
#: order is that of :meth:`SliderGeometry.kernel_args` (a stable contract).
recess_kernel = _recess_at


@njit(cache=True, error_model="numpy")
def _quad_interp(x, x0, x1, y0, y1, y2, h):
    a = y0
    b = (y1 - y0) / h
    c = (y2 - (2.0 * y1) + y0) / (2.0 * (h * h))
    return a + b * (x - x0) + c * (x - x0) * (x - x1)


@njit(cache=True, error_model="numpy")
def _udg_height(xv, yv, udg_b, udg_n, udg_t):
    """Sum of the user-geometry heights at (xv, yv): quadratic interpolation over the three
    table rows/columns from the one below the point (``UDGHeight``)."""
    total = 0.0
    for r in range(udg_b.shape[0]):
        xlo = udg_b[r, 0]
        xup = udg_b[r, 1]
        ylo = udg_b[r, 2]
        yup = udg_b[r, 3]
        if not (xv >= xlo and xv <= xup and yv >= ylo and yv <= yup):
            continue
        nx = udg_n[r, 0]
        ny = udg_n[r, 1]
        lx = xup - xlo
        ly = yup - ylo
        dx = lx / (nx - 1)
        dy = ly / (ny - 1)
        if xv < xup - dx:
            i0 = int((xv - xlo) * ((nx - 1.0) / lx))
            if i0 > nx - 3:   # guard against round-off (CML Air would read past the table)
                i0 = nx - 3
        else:
            i0 = nx - 3
        if yv < yup - dy:
            j0 = int((yv - ylo) * ((ny - 1.0) / ly))
            if j0 > ny - 3:
                j0 = ny - 3
        else:
            j0 = ny - 3
        z0 = _quad_interp(yv - ylo, j0 * dy, (j0 + 1) * dy, udg_t[r, i0, j0], udg_t[r, i0, j0 + 1],
                          udg_t[r, i0, j0 + 2], dy)
        z1 = _quad_interp(yv - ylo, j0 * dy, (j0 + 1) * dy, udg_t[r, i0 + 1, j0],
                          udg_t[r, i0 + 1, j0 + 1], udg_t[r, i0 + 1, j0 + 2], dy)
        z2 = _quad_interp(yv - ylo, j0 * dy, (j0 + 1) * dy, udg_t[r, i0 + 2, j0],
                          udg_t[r, i0 + 2, j0 + 1], udg_t[r, i0 + 2, j0 + 2], dy)
        total = total + _quad_interp(xv - xlo, i0 * dx, (i0 + 1) * dx, z0, z1, z2, dx)
    return total


@njit(cache=True, error_model="numpy", parallel=True)
def _recess_points(xs, ys, out, g):
    """``out[m]`` = recess at (xs[m], ys[m]); ``g`` = ``geom.kernel_args()``."""
    for m in prange(xs.shape[0]):
        out[m] = _recess_at(xs[m], ys[m], *g)


def point_recess(geom: SliderGeometry, x, y) -> np.ndarray:
    """Recess r(x, y) / hm at points (normalised coordinates x/L, y/L), any shapes.

    The ``pointrecess`` algorithm of ``docs/file-formats.md`` §4.4: base recess, rails from
    the last to the first, wall profiles, taper (if ``geom.apply_taper``), crown,
    camber and twist.  ``x`` and ``y`` are broadcast against each other.
    """
    xb, yb = np.broadcast_arrays(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64))
    xs = np.ascontiguousarray(xb).ravel()
    ys = np.ascontiguousarray(yb).ravel()
    out = np.empty(xs.shape[0])
    _recess_points(xs, ys, out, geom.kernel_args())
    return out.reshape(xb.shape)


def node_recess(geom: SliderGeometry, x, y) -> np.ndarray:
    """``hxy[i, j]`` = recess / hm at every grid node (x[i], y[j]), boundary included.

    The dynamic code evaluates at the exact node positions (``gethx1``; no
    boundary nudge, unlike CML Air, see :func:`cml_dluls.geometry.cmlair.cmlair_node_recess`).
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    return point_recess(geom, x[:, None], y[None, :])


# ------------------------------------------------------------------ faces
@dataclass
class FaceRecesses:
    """Per-CV face recesses (units of hm), arrays of shape (nx, ny), ``gethx1``.

    For interior CVs (i = 1..nx-2, j = 1..ny-2, 0-based):

    * ``hxl[i, j]``, ``hxr[i, j]``: min and max recess along the **south** face
      (y = (y[j-1]+y[j])/2, x from (x[i-1]+x[i])/2 over half the span x[i+1]-x[i-1]);
      ``zta[i, j]`` = (max - mean)/(max - min), 1 if |max - min| < 1e-9, i.e. the
      fraction of the face at the minimum recess when it crosses one step;
    * ``hyd``, ``hyu``, ``eta``: the same for the **west** face.
    * The north face of the last interior row is stored at ``[i, ny-1]`` and the east
      face of the last interior column at ``[nx-1, j]``.

    All other entries are 0 (zta/eta too), as the legacy arrays are initialised.
    """

    hxl: np.ndarray
    hxr: np.ndarray
    zta: np.ndarray
    hyd: np.ndarray
    hyu: np.ndarray
    eta: np.ndarray


@njit(cache=True, error_model="numpy")
def _face_stats(vals, nav, eps):
    vmin = 1.0e9
    vmax = -1.0e9
    s = 0.0
    for k in range(nav):
        v = vals[k]
        s += v
        if v > vmax:
            vmax = v
        if v < vmin:
            vmin = v
    mean = s / nav
    if abs(vmax - vmin) < eps:
        frac = 1.0
    else:
        frac = (vmax - mean) / (vmax - vmin)
    return vmin, vmax, frac


@njit(cache=True, error_model="numpy", inline="always")
def _sample_face(vals, dsx, kx, sx, dsy, ky, sy, nav, eps, g):
    """Min, max recess and step fraction of one face (:func:`_face_stats`).

    Sample ks is the point (dsx[kx + sx·ks], dsy[ky + sy·ks]): ``sx``, ``sy`` = (1, 0)
    for a face of constant y (samples along x), (0, 1) for one of constant x.
    """
    for ks in range(nav):
        vals[ks] = _recess_at(dsx[kx + sx * ks], dsy[ky + sy * ks], *g)
    return _face_stats(vals, nav, eps)


@njit(cache=True, error_model="numpy", parallel=True)
def _faces(x, y, nav, eps, hxl, hxr, zta, hyd, hyu, eta, g):
    """Face statistics of every interior CV (``g`` = ``geom.kernel_args()``)."""
    nx = x.shape[0]
    ny = y.shape[0]
    # columns i are independent (each writes its own entries): parallel over i, the
    # arithmetic of every entry is unchanged, so the results do not depend on threads
    for i in prange(1, nx - 1):
        dsx = np.empty(nav)
        dsy = np.empty(nav)
        vals = np.empty(nav)
        delx = (x[i + 1] - x[i - 1]) / 2.0 / (nav - 1)
        for ks in range(nav):
            dsx[ks] = (x[i - 1] + x[i]) / 2.0 + ks * delx
        for j in range(1, ny - 1):
            dely = (y[j + 1] - y[j - 1]) / 2.0 / (nav - 1)
            for ks in range(nav):
                dsy[ks] = (y[j - 1] + y[j]) / 2.0 + ks * dely
            # south face
            hxl[i, j], hxr[i, j], zta[i, j] = _sample_face(vals, dsx, 0, 1, dsy, 0, 0, nav,
                                                           eps, g)
            if j == ny - 2:  # north face of the last interior row
                hxl[i, j + 1], hxr[i, j + 1], zta[i, j + 1] = _sample_face(
                    vals, dsx, 0, 1, dsy, nav - 1, 0, nav, eps, g)
            # west face
            hyd[i, j], hyu[i, j], eta[i, j] = _sample_face(vals, dsx, 0, 0, dsy, 0, 1, nav,
                                                           eps, g)
            if i == nx - 2:  # east face of the last interior column
                hyd[i + 1, j], hyu[i + 1, j], eta[i + 1, j] = _sample_face(
                    vals, dsx, nav - 1, 0, dsy, 0, 1, nav, eps, g)


def face_recesses(geom: SliderGeometry, x, y, nav: int = NAV,
                  epsilon: float = STEP_EPSILON) -> FaceRecesses:
    """Min/max face recesses and step fractions of every interior CV (``gethx1``).

    ``x[nx]``, ``y[ny]``: grid node coordinates normalised by the slider length.
    Sample points along a face: ``(x[i-1]+x[i])/2 + k*(x[i+1]-x[i-1])/2/(nav-1)``,
    k = 0..nav-1, computed in exactly this order (``docs/numerics.md`` §4.3).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    nx, ny = x.shape[0], y.shape[0]
    arrs = [np.zeros((nx, ny)) for _ in range(6)]
    if nx >= 3 and ny >= 3:
        _faces(x, y, int(nav), float(epsilon), *arrs, geom.kernel_args())
    return FaceRecesses(*arrs)


# ------------------------------------------------------------------ attitude
@dataclass
class Spacing:
    """Local spacing (units of hm), arrays (nx, ny), ``gethx``: recess + reference plane.

    ``hnew`` at every node; ``hxlnew``/``hxrnew`` (south faces, plus the north face of
    the last interior row at ``[:, ny-1]``), ``hydnew``/``hyunew`` (west faces, plus the
    east face of the last interior column at ``[nx-1, :]``) for interior CVs.
    """

    hnew: np.ndarray
    hxlnew: np.ndarray
    hxrnew: np.ndarray
    hydnew: np.ndarray
    hyunew: np.ndarray


@njit(cache=True, error_model="numpy")
def _attitude(x, y, yl, hmin, hx0, hy, hxy, hxl, hxr, hyd, hyu,
              hnew, hxlnew, hxrnew, hydnew, hyunew):
    nx = x.shape[0]
    ny = y.shape[0]

    def face(lo_new, hi_new, lo, hi, i, j, xv, yv):
        # min and max spacing of one face: recess + z at the face mid-point (xv, yv)
        zx = hmin - hx0 * (1.0 - xv)
        zy = hy * (yv - 0.5 * yl)
        lo_new[i, j] = lo[i, j] + zx + zy
        hi_new[i, j] = hi[i, j] + zx + zy

    for i in range(1, nx - 1):
        delx = (x[i + 1] - x[i - 1]) / 2.0
        for j in range(1, ny - 1):
            dely = (y[j + 1] - y[j - 1]) / 2.0
            xs = (x[i - 1] + x[i]) / 2.0 + 0.5 * delx     # south/north face mid-point x
            yw = (y[j - 1] + y[j]) / 2.0 + 0.5 * dely     # west/east face mid-point y
            face(hxlnew, hxrnew, hxl, hxr, i, j, xs, (y[j - 1] + y[j]) / 2.0)
            if j == ny - 2:  # north face of the last interior row
                face(hxlnew, hxrnew, hxl, hxr, i, j + 1, xs, (y[j] + y[j + 1]) / 2.0)
            face(hydnew, hyunew, hyd, hyu, i, j, (x[i - 1] + x[i]) / 2.0, yw)
            if i == nx - 2:  # east face of the last interior column
                face(hydnew, hyunew, hyd, hyu, i + 1, j, (x[i] + x[i + 1]) / 2.0, yw)
            zx = hmin - hx0 * (1.0 - x[i])
            zy = hy * (y[j] - 0.5 * yl)
            hnew[i, j] = hxy[i, j] + zx + zy
    zy1 = hy * (y[0] - 0.5 * yl)
    zy2 = hy * (y[ny - 1] - 0.5 * yl)
    for i in range(nx):
        zx = hmin - hx0 * (1.0 - x[i])
        hnew[i, 0] = hxy[i, 0] + zx + zy1
        hnew[i, ny - 1] = hxy[i, ny - 1] + zx + zy2
    zx1 = hmin - hx0 * (1.0 - x[0])
    zx2 = hmin - hx0 * (1.0 - x[nx - 1])
    for j in range(ny):
        zy = hy * (y[j] - 0.5 * yl)
        hnew[0, j] = hxy[0, j] + zx1 + zy
        hnew[nx - 1, j] = hxy[nx - 1, j] + zx2 + zy


def add_attitude(node: np.ndarray, faces: FaceRecesses, x, y, yl: float, hmin: float,
                 hx0: float, hy: float) -> Spacing:
    """Add the reference-plane spacing z(x, y) = hmin - hx0 (1 - x) + hy (y - yl/2) (``gethx``).

    ``hmin`` = spacing of the zero-recess plane at the trailing-edge centre, ``hx0`` =
    pitch slope, ``hy`` = roll slope (all in units of hm, ``docs/numerics.md`` §3).  Face
    values get z at the face mid-point, nodes z at the node.  Entries the legacy
    leaves untouched (faces of boundary CVs) stay 0.
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    nx, ny = x.shape[0], y.shape[0]
    out = [np.zeros((nx, ny)) for _ in range(5)]
    _attitude(x, y, float(yl), float(hmin), float(hx0), float(hy),
              np.ascontiguousarray(node, dtype=np.float64), faces.hxl, faces.hxr, faces.hyd,
              faces.hyu, *out)
    return Spacing(*out)
