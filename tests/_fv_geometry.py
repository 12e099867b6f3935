"""Analytic slider geometries for the FV Reynolds tests (flat, tapered, step bearing).

Face recesses are built here directly from the analytic recess (independent of the
geometry layer): a face crossing the step gets min/max recess and the exact fraction
of its length at the minimum recess.
"""
from __future__ import annotations

import numpy as np

from cml_dluls.airbearing.fv.clearance import FaceRecess


def flat_recess(nx, ny):
    z = np.zeros((nx, ny))
    one = np.ones((nx, ny))
    return z.copy(), FaceRecess(z.copy(), z.copy(), one.copy(), z.copy(), z.copy(), one.copy())


def step_recess(x, y, xs, depth):
    """Rayleigh step: recess ``depth`` for x < xs, 0 behind; faces sampled exactly."""
    nx, ny = x.size, y.size
    hxy = np.where(x[:, None] < xs, depth, 0.0) * np.ones((1, ny))
    xm = 0.5 * (x[:-1] + x[1:])                     # x_{i-1/2}, i = 1..nx-1
    hyd = np.zeros((nx, ny))
    hyd[1:, :] = np.where(xm < xs, depth, 0.0)[:, None]
    hyu = hyd.copy()
    eta = np.ones((nx, ny))
    hxl = np.zeros((nx, ny))
    hxr = np.zeros((nx, ny))
    zta = np.ones((nx, ny))
    for i in range(1, nx - 1):
        a, b = xm[i - 1], xm[i]
        if b <= xs:
            hxl[i, :] = hxr[i, :] = depth
        elif a >= xs:
            pass
        else:
            hxl[i, :] = 0.0
            hxr[i, :] = depth
            zta[i, :] = (b - xs) / (b - a)          # fraction at the minimum recess
    return hxy, FaceRecess(hyd, hyu, eta, hxl, hxr, zta)


def uniform_grid(nx, ny, yl):
    return np.linspace(0.0, 1.0, nx), np.linspace(0.0, yl, ny)
