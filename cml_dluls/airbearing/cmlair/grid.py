"""CML Air's grid adaptation.

docs/numerics.md §18.1 item 18 and §18.2.1 step 3 (``grid.f90: adaptive,
adaptNonNested, adpt_grid, snapGridNonNested, getControl``); the sequence of
``Quick4.f90: initCasePreAdapt, approximateFHAdapt`` that calls it is
:func:`~.steady.adaptive_steady`.  Differences from the dynamic code's adaptation
(``geometry/adaptive.py``), all reproduced here:

* the grid is adapted **twice**: from the pressure at the initial attitude on the
  initial (sectioned, unsnapped) grid, then from the pressure at the approximate fly
  height found with 4 emax; each time starting from the current grid;
* gradient per grid line = **backward** difference |P_i - P_{i-1}| (forward for the
  first line), summed (or max with ``ipmax``) over the interior rows, plus 1e-12 (x)
  or 0.001 (y), divided by (x_{i+1} - x_{i-1}) (one-sided at the ends);
* ``iadaptmode_x = 0``: x gradients of the film h = max face recess + plane
  instead of P, capped at min * difmax; otherwise floored at max / difmax
  (the running max starts at 0.001);
* user refinement regions; the Fortran divides the region bounds by L on **every
  call** of ``adaptNonNested`` (once per multigrid level, five levels per adaptation),
  so only the first (finest-level) call of the first adaptation sees them in
  normalised units; later calls see bounds divided by L^k, k = 6 for the second
  adaptation's finest level (decision: reproduced, since it decides CML Air's grid);
* no taper term (axt = 0); the smoothing kernel and node-placement quadratic are
  the dynamic code's (:func:`~cml_dluls.geometry.adaptive.adapt_axis`);
* after each adaptation the finest grid is snapped to the rail vertices
  (``snapGridNonNested``; controls of ``getControl``: rail vertices strictly inside,
  the taper end, the far edge, sorted and de-duplicated within 1e-3).

CML Air also adapts its coarse multigrid levels; they do not change the finest-level
solution and are not built here.
"""
from __future__ import annotations

import numpy as np

from ...errors import NumericalError
from ...geometry.adaptive import NGRAD, adapt_axis, interp1, interp2, uniform_samples

__all__ = ["cmlair_controls", "snap_nonnested", "cmlair_adapt", "LEVELS_PER_ADAPTATION"]

#: ``adaptive`` calls ``adaptNonNested`` for the finest and four coarse levels
LEVELS_PER_ADAPTATION = 5
#: ``adaptNonNested``: exponential decay rate of the (unused, axt = 0) taper density
DXT = 10000.0


def _sort_dedup(values, eps=1.0e-3):
    """``util.f: sort(1, eps, ...)``: ascending, drop values within eps of the previous kept."""
    v = sorted(values)
    if len(v) < 4:
        return v
    out = [v[0]]
    for a, b in zip(v[:-1], v[1:]):
        if abs(b - a) > eps:
            out.append(b)
    return out


def cmlair_controls(geom):
    """``getControl``: x and y snapping control values (normalised)."""
    xs = [0.0]
    ys = [0.0]
    for k in range(geom.n_rails):
        n = int(geom.npts[k])
        for i in range(n):
            xv = float(geom.xr[k, i])
            yv = float(geom.yr[k, i])
            if 0.0 < xv < 1.0:
                xs.append(xv)
            if 0.0 < yv < geom.yl:
                ys.append(yv)
    if geom.xt > 0.0:
        xs.append(float(geom.xt))
    xs.append(1.0)
    ys.append(float(geom.yl))
    # sort needs at least 4 values, as ``getControl`` (it leaves shorter lists as read)
    xs = _sort_dedup(xs) if len(xs) >= 4 else xs
    ys = _sort_dedup(ys) if len(ys) >= 4 else ys
    return np.array(xs), np.array(ys)


def snap_nonnested(grid, control, size):
    """``snapGridNonNested``: move the node nearest each interior control onto it and
    stretch the nodes in between linearly (1-based logic of the Fortran)."""
    n = len(grid)
    icntl = len(control)
    g = np.concatenate(([0.0], np.asarray(grid, dtype=float)))
    temp = g.copy()
    c = np.concatenate(([0.0], np.asarray(control, dtype=float)))
    if icntl > n:
        return g[1:]
    index = 2
    for i in range(1, icntl - 1):
        indexold = index
        if g[index] > c[i + 1]:
            g[index] = c[i + 1]
            index += 1
        else:
            for ip in range(index, n):
                if c[i + 1] >= g[ip] and c[i + 1] < g[ip + 1]:
                    if abs(c[i + 1] - g[ip]) <= abs(c[i + 1] - g[ip + 1]):
                        index = ip
                    else:
                        index = ip + 1
                    index = min(n + 1 - icntl + i, index)
                    g[index] = c[i + 1]
                    index += 1
                    break
        if index - 2 >= indexold:
            co = (g[index - 1] - g[indexold - 1]) / (temp[index - 1] - temp[indexold - 1])
            for ik in range(indexold, index - 1):
                g[ik] = g[indexold - 1] + co * (g[ik] - temp[indexold - 1])
    co = (size - g[index - 1]) / (size - temp[index - 1])
    for ik in range(index, n):
        g[ik] = g[index - 1] + co * (g[ik] - temp[index - 1])
    return g[1:]


def _line_gradients(p, coord, axis, floor, ipmax):
    """Backward-difference gradient measure per grid line along ``axis`` (0 = x)."""
    q = p if axis == 0 else p.T
    d = np.abs(np.diff(q[:, 1:-1], axis=0))        # |q_i - q_{i-1}|, i = 1..n-1
    d = np.vstack([d[:1], d])                      # line 0 uses the forward difference
    if ipmax == 1:
        g = np.maximum(floor, d.max(axis=1))
    else:
        # the Fortran accumulates floor + sum in row order
        g = floor + d.sum(axis=1)
    span = np.empty(coord.size)
    span[1:-1] = coord[2:] - coord[:-2]
    span[0] = coord[1] - coord[0]
    span[-1] = coord[-1] - coord[-2]
    return g / span


def cmlair_adapt(x, y, p, run, geom, hn=None, faces=None, call_index=1):
    """One ``adaptNonNested`` of the finest level + ``snapGridNonNested``.

    ``p`` the pressure on (x, y); ``call_index`` how many times ``adaptNonNested``
    has been called so far including this one (region bounds are divided by L that
    many times).  Returns the new (x, y) and P interpolated onto it.
    """
    nx, ny = x.size, y.size
    xl, yl = geom.xl, geom.yl
    if run.iadaptmode_x == 0:
        if hn is None or faces is None:
            raise ValueError("geometry adaptation needs the plane and the faces")
        # film at the max recess of each node's west x-face (zero for the first line,
        # whose face array CML Air never sets)
        h = faces.xmax + hn
        dnx = _line_gradients(h, x, 0, 0.001e-9, run.ipmax_x)
    else:
        dnx = _line_gradients(p, x, 0, 0.001e-9, run.ipmax_x)
    dny = _line_gradients(p, y, 1, 0.001, run.ipmax_y)
    dnxx = max(0.001, float(dnx.max()))
    dnxmin = min(1.0e20, float(dnx.min()))
    dnyx = max(0.001, float(dny.max()))
    if run.iadaptmode_x == 0:
        dnx = np.minimum(dnx, dnxmin * run.difmax_x)
    else:
        dnx = np.maximum(dnx, dnxx / run.difmax_x)
    dny = np.maximum(dny, dnyx / run.difmax_y)
    scale = xl ** call_index
    for lo, hi, amount in run.x_refine:
        inside = (x > lo / scale) & (x < hi / scale)
        dnx = np.where(inside, np.maximum(dnx, amount * dnxmin * run.difmax_x), dnx)
    for lo, hi, amount in run.y_refine:
        inside = (y > lo / scale) & (y < hi / scale)
        dny = np.where(inside, np.maximum(dny, amount * dnyx), dny)
    xt = uniform_samples(1.0, NGRAD)
    yt = xt * yl
    yn = adapt_axis(yt, interp1(y, yt, dny), ny, yl, run.decay_y, 0.0, 0.0, 0.0)
    xn = adapt_axis(xt, interp1(x, xt, dnx), nx, 1.0, run.decay_x, 0.0, 0.0, DXT)
    cx, cy = cmlair_controls(geom)
    xn = snap_nonnested(xn, cx, 1.0)
    yn = snap_nonnested(yn, cy, yl)
    if not (np.all(np.diff(xn) > 0.0) and np.all(np.diff(yn) > 0.0)):
        raise NumericalError("CML Air grid adaptation produced a non-monotonic grid")
    pn = interp2(x, xn, y, yn, p)
    return xn, yn, pn
