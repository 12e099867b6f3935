"""Issue 9 acceptance 3: steady attitude of TFC3 with the FE air bearing (adaptive
flux-jump refinement) against the FV solver's grid-converged answer; nodes vs error.

Run:  python benchmarks/bench_fe_tfc3.py [--fv-sizes 129 193 257 385 513] [--fe-max 150000]

Conditions: CML Air's run.dat of /work/shared/data/sliders/tfc-TFC3 (0.8 g at
x = L/2 + 63 um, pitch torque 0.32 uN m, 27 mm, 10 000 rpm, skew 5.5 deg) with CML Air's
standard air at 25 C and the Fukui-Kaneko table (iqpo 5), the same physics in both
solvers (corrected geometry: prepare_geometry defaults).  FV: the fv/ Newton solver on
uniform n x n grids, attitude by the quasi-Newton search of bench_steady_fv.  FE: the
FE method-1 inverse on meshes refined by the flux-jump criterion from a coarse
dense-edge mesh.  The reference is the finest FV grid; the node count each method needs
for 2 % (fly height and pitch) is printed.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_steady_fv import CASE, HM, XL, YL, attitude_search, standard_air  # noqa: E402

from cml_dluls.airbearing.bearing import BearingConditions  # noqa: E402
from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fe.inverse import LoadTarget  # noqa: E402
from cml_dluls.airbearing.fe.refine import adapt  # noqa: E402
from cml_dluls.airbearing.flow_factors import FlowModel  # noqa: E402
from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing  # noqa: E402
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings  # noqa: E402
from cml_dluls.geometry.rails import prepare_geometry  # noqa: E402
from cml_dluls.geometry.recess import face_recesses, node_recess  # noqa: E402
from cml_dluls.io.rail import read_rail  # noqa: E402

F0 = 0.8e-3 * 9.81
XC = 0.5 + 6.3e-5 / XL
TP = 0.32e-6


def setup():
    p0, lam, mu = standard_air()
    flow = FlowModel.from_mean_free_path(5, lam, HM)
    cond = BearingConditions(omega=2 * math.pi * 10000 / 60, ra=0.027,
                             ske=-5.5 * math.pi / 180, xg=0.5, yl=YL, xl=XL, amu=mu, p0=p0,
                             hm=HM)
    geom = prepare_geometry(read_rail(CASE / "rail.dat"), xl=XL, yl=YL)
    return flow, cond, geom


def fh_pitch(theta):
    return theta[0] * HM * 1e9, -theta[1] * HM / XL * 1e6


def fv_attitudes(sizes, flow, cond, geom):
    out = []
    start = Attitude.from_physical(7.0e-9, 120e-6, 0.0, XL, HM)
    for n in sizes:
        t = time.perf_counter()
        x = np.linspace(0, 1, n)
        y = np.linspace(0, YL, n)
        ab = FVAirBearing(x, y, node_recess(geom, x, y), face_recesses(geom, x, y), cond,
                          ReynoldsSettings(flow))
        _, a, nsolve, err = attitude_search(ab, start, F0, TP, XC, tol=1e-5)
        fh, pitch = fh_pitch(a)
        out.append((n * n, fh, pitch, time.perf_counter() - t))
        print(f"FV {n:4d}^2 = {n * n:7d} nodes  FH {fh:.4f} nm  pitch {pitch:.3f} urad  "
              f"({nsolve} solves, {out[-1][3]:.1f} s)", flush=True)
        start = Attitude(*a)
    return out


def fe_attitudes(max_nodes, flow, cond, geom, criterion="flux_jump"):
    t = time.perf_counter()
    m0 = M.mesh_slider(geom, M.MeshOptions(edge_h=0.0075, h_max=0.05))
    run = adapt(lambda m: FEBearing(m, geom, cond, flow), m0,
                LoadTarget(F0, XC, 0.0, TP), Attitude.from_physical(7.0e-9, 120e-6, 0.0, XL, HM),
                criterion, max_nodes=max_nodes, fraction=0.2, factor=0.25)
    out = []
    for s in run.steps:
        fh, pitch = fh_pitch(s.theta)
        out.append((s.n_nodes, fh, pitch))
        print(f"FE {s.n_nodes:7d} nodes  FH {fh:.4f} nm  pitch {pitch:.3f} urad", flush=True)
    print(f"FE adaptive run {time.perf_counter() - t:.1f} s", flush=True)
    return out


def first_within(rows, ref, tol):
    for r in rows:
        if abs(r[1] / ref[0] - 1) * 100 < tol and abs(r[2] / ref[1] - 1) * 100 < tol:
            return r[0]
    return None


def table(name, rows, ref):
    print(f"\n{name}: error against the FV reference (finest grid: FH {ref[0]:.4f} nm, "
          f"pitch {ref[1]:.3f} urad)")
    print(f"{'nodes':>8} {'FH err %':>9} {'pitch err %':>12} {'both < 2 %':>11}")
    first = None
    for r in rows:
        efh = 100 * (r[1] / ref[0] - 1)
        ep = 100 * (r[2] / ref[1] - 1)
        ok = abs(efh) < 2 and abs(ep) < 2
        if ok and first is None:
            first = r[0]
        print(f"{r[0]:8d} {efh:9.2f} {ep:12.2f} {'yes' if ok else 'no':>11}")
    return first


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fv-sizes", type=int, nargs="+", default=[129, 193, 257, 385, 513])
    ap.add_argument("--fe-max", type=int, default=150000)
    args = ap.parse_args()
    flow, cond, geom = setup()
    fv = fv_attitudes(args.fv_sizes, flow, cond, geom)
    fe = fe_attitudes(args.fe_max, flow, cond, geom)
    ref = fv[-1][1:3]
    n_fv = table("FV (uniform grids)", fv[:-1], ref)
    n_fe = table("FE (flux-jump adaptive meshes)", fe, ref)
    for tol in (1.5, 1.0):
        print(f"nodes needed for {tol} %: FV {first_within(fv[:-1], ref, tol)}, "
              f"FE {first_within(fe, ref, tol)}")
    print(f"\nnodes needed for 2 %: FV {n_fv}, FE {n_fe} -> "
          f"{'PASS' if n_fe is not None and (n_fv is None or n_fe < n_fv) else 'FAIL'}"
          " (FE within 2 % with fewer nodes than the FV grid)")


if __name__ == "__main__":
    main()
