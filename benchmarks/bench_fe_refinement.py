"""Issue 9 acceptance 4: the six refinement criteria of section 4.4.4 ranked on TFC3
(as Fig. 4.38): error of the steady fly height and pitch against the number of nodes.

Run:  python benchmarks/bench_fe_refinement.py [--max-nodes 80000] [--ref-nodes 160000]

Same conditions as bench_fe_tfc3.py.  Every criterion starts from the same coarse
dense-edge mesh (edge 0.0075 L, interior 0.05 L), marks 20 % of the elements per pass
and refines them to a quarter of their area.  Reference: a uniformly-refined-by-
criterion-independent fine solution, i.e. the union of the two finest runs is not used;
instead a dense-edge mesh with edge 0.00125 L / interior 0.00625 L (about 200 000 nodes)
solved by method 1.  Ranking: the node count at which |FH error| and |pitch error| stay
below 1 % (log-interpolated between passes; '>' when not reached).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fe_tfc3 import F0, TP, XC, fh_pitch, setup  # noqa: E402
from bench_steady_fv import HM, XL  # noqa: E402

from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fe.inverse import LoadTarget, solve_attitude_newton  # noqa: E402
from cml_dluls.airbearing.fe.refine import CRITERIA, adapt  # noqa: E402
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402

START = Attitude.from_physical(7.0e-9, 120e-6, 0.0, XL, HM)


def nodes_to_reach(rows, ref, tol=1.0):
    ok = [abs(r[1] / ref[0] - 1) * 100 < tol and abs(r[2] / ref[1] - 1) * 100 < tol for r in rows]
    for k in range(len(rows)):
        if all(ok[k:]):
            return rows[k][0]
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-nodes", type=int, default=80000)
    ap.add_argument("--ref-edge", type=float, default=0.00125)
    args = ap.parse_args()
    flow, cond, geom = setup()
    target = LoadTarget(F0, XC, 0.0, TP)
    t = time.perf_counter()
    mref = M.mesh_slider(geom, M.MeshOptions(edge_h=args.ref_edge, h_max=5 * args.ref_edge))
    r = solve_attitude_newton(FEBearing(mref, geom, cond, flow), target, START)
    ref = fh_pitch(r.theta)
    print(f"reference: {mref.n_nodes} nodes (dense-edge, edge {args.ref_edge} L): "
          f"FH {ref[0]:.4f} nm, pitch {ref[1]:.3f} urad ({time.perf_counter() - t:.0f} s)",
          flush=True)
    m0 = M.mesh_slider(geom, M.MeshOptions(edge_h=0.0075, h_max=0.05))
    results = {}
    for crit in CRITERIA:
        t = time.perf_counter()
        try:
            run = adapt(lambda m: FEBearing(m, geom, cond, flow), m0, target, START, crit,
                        max_nodes=args.max_nodes, fraction=0.2, factor=0.25)
            rows = [(s.n_nodes, *fh_pitch(s.theta)) for s in run.steps]
        except Exception as exc:        # a criterion that fails is ranked last
            print(f"{crit}: failed ({exc})", flush=True)
            rows = []
        results[crit] = rows
        print(f"\n{crit} ({time.perf_counter() - t:.0f} s)")
        print(f"{'nodes':>8} {'FH err %':>9} {'pitch err %':>12}")
        for n, fh, p in rows:
            print(f"{n:8d} {100 * (fh / ref[0] - 1):9.2f} {100 * (p / ref[1] - 1):12.2f}",
                  flush=True)
    print("\nranking (nodes to stay within 1 % of the reference in FH and pitch):")
    rank = []
    for crit, rows in results.items():
        n = nodes_to_reach(rows, ref) if rows else None
        last = rows[-1][0] if rows else 0
        rank.append((n if n is not None else np.inf, last, crit))
    for i, (n, last, crit) in enumerate(sorted(rank), 1):
        print(f"{i}. {crit:22s} {'>' + str(last) if not np.isfinite(n) else int(n)}")
    top = [c for _, _, c in sorted(rank)[:2]]
    print(f"fastest two: {top}; dissertation (Fig. 4.38): pressure_gradient and flux_jump -> "
          f"{'AGREES' if set(top) == {'pressure_gradient', 'flux_jump'} else 'DIFFERS'}")


if __name__ == "__main__":
    main()
