"""Issue 9: linear solvers of the FE Newton iteration measured on TFC3 (direct SuperLU
with COLAMD ordering vs ILU-preconditioned GMRES on the RCM-ordered matrix, as in the
dissertation).

Run:  python benchmarks/bench_fe_solvers.py [--edges 0.0075 0.005 0.0035]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fe_tfc3 import setup  # noqa: E402
from bench_steady_fv import HM, XL  # noqa: E402

from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edges", type=float, nargs="+", default=[0.0075, 0.005, 0.0035])
    args = ap.parse_args()
    flow, cond, geom = setup()
    att = Attitude.from_physical(6.87e-9, 117.3e-6, -2.17e-6, XL, HM)
    print(f"{'nodes':>7} {'solver':>7} {'solve s':>8} {'newton':>7} {'max|dP| vs direct':>18}")
    for e in args.edges:
        mesh = M.mesh_slider(geom, M.MeshOptions(edge_h=e, h_max=5 * e))
        ref = None
        for ls in ("direct", "gmres"):
            b = FEBearing(mesh, geom, cond, flow, linear_solver=ls)
            b.solve(att)                                   # warm-up (JIT, ordering)
            t = time.perf_counter()
            s = b.solve(att)
            dt = time.perf_counter() - t
            ref = s.p if ref is None else ref
            print(f"{mesh.n_nodes:7d} {ls:>7} {dt:8.2f} {s.stats.iterations:7d} "
                  f"{np.abs(s.p - ref).max():18.2e}", flush=True)


if __name__ == "__main__":
    main()
