"""Issue 9 acceptance 2: grid-convergence orders of force and pitch moment of the SUPG FE
solver for a flat and a two-rail slider.

Run:  python benchmarks/bench_fe_convergence.py [--levels 4]

Table 4.2 of the dissertation was not available, so standard conditions are used
(recorded decision): a 0.85 x 0.70 mm slider at 27 mm, 10 000 rpm, skew 5.5 deg, air at
25 C (mu 1.84e-5 Pa s, lambda 68.6 nm, Fukui-Kaneko table), fixed attitude: spacing
20 nm at the trailing-edge centre, pitch 118 urad (hx0 = -10 h_m units), no roll.
Two-rail slider: rails 0.10 L wide at 0.10 L from the side edges, full length, 1.5 um
recess elsewhere, 0.5 um leading-edge taper over 0.15 L on the rails.  Meshes: the
dense-edge mesher with a uniform element size h (edge_h = h_max = h), halved per level.
Observed order p = log2(|Q_h - Q_h/2| / |Q_h/2 - Q_h/4|) for each successive triple.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.airbearing.fe.bearing_fe import FEBearing
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.clearance import Attitude

XL = 8.5e-4
YL = 7.0e-4 / 8.5e-4
HM = 1.0e-8
COND = BearingConditions(omega=2 * math.pi * 10000 / 60, ra=0.027, ske=-5.5 * math.pi / 180,
                         xg=0.5, yl=YL, xl=XL, amu=1.84e-5, p0=101325.0, hm=HM)
FLOW = FlowModel.from_mean_free_path(5, 6.86e-8, HM)
ATT = Attitude(hmin=2.0, hx0=-10.0, hy=0.0)

RAILS = ((0.10, 0.20), (YL - 0.20, YL - 0.10))
RECESS = 150.0      # 1.5 um in h_m units
TAPER = 50.0
XT = 0.15


def two_rail_recess(x, y):
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    on = np.zeros(np.broadcast(x, y).shape, bool)
    for a, b in RAILS:
        on |= (y > a) & (y < b)
    taper = np.where(x < XT, TAPER * (1.0 - x / XT), 0.0)
    return np.where(on, taper, RECESS)


def two_rail_lines():
    segs = [s for s in M.outline_lines(YL)]
    for a, b in RAILS:
        segs += [((0, a), (1, a)), ((0, b), (1, b)), ((XT, a), (XT, b))]
    return np.array(segs, float)


def run(name, lines, recess_fn, levels, h0):
    print(f"\n{name}")
    print(f"{'h':>8} {'nodes':>7} {'force (g)':>12} {'pitch moment (uN m)':>20} {'s':>6}")
    rows = []
    p_guess = None
    prev = None
    for k in range(levels):
        h = h0 / 2 ** k
        t = time.perf_counter()
        mesh = M.mesh_from_lines(lines, YL, M.MeshOptions(edge_h=h, h_max=h, grading=0.0))
        b = FEBearing(mesh, None, COND, FLOW, recess_fn=recess_fn)
        if prev is not None:
            p_guess = M.prolong(prev[0], prev[1], mesh)
        s = b.solve(ATT, p_guess)
        f = s.forces
        mom = f.f * (f.xf - COND.xg) * XL * 1e6
        rows.append((h, mesh.n_nodes, f.f / 9.81e-3, mom))
        prev = (mesh, s.p)
        print(f"{h:8.5f} {mesh.n_nodes:7d} {f.f / 9.81e-3:12.6f} {mom:20.6f} "
              f"{time.perf_counter() - t:6.1f}", flush=True)
    print(f"{'triple':>12} {'order force':>12} {'order moment':>13}")
    for k in range(len(rows) - 2):
        of = math.log2(abs(rows[k][2] - rows[k + 1][2]) / abs(rows[k + 1][2] - rows[k + 2][2]))
        om = math.log2(abs(rows[k][3] - rows[k + 1][3]) / abs(rows[k + 1][3] - rows[k + 2][3]))
        print(f"{'h/' + str(2 ** k) + '..h/' + str(2 ** (k + 2)):>12} {of:12.2f} {om:13.2f}")
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=int, default=4)
    ap.add_argument("--h0", type=float, default=0.04)
    args = ap.parse_args()
    print("dissertation range of the observed orders: 1.1 - 1.5")
    run("Flat slider", M.outline_lines(YL), None, args.levels, args.h0)
    run("Two-rail slider", two_rail_lines(), two_rail_recess, args.levels, args.h0)


if __name__ == "__main__":
    main()
