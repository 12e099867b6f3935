"""The six refinement criteria of section 4.4.4 ranked on TFC3 for the inverse problem:
error of the steady fly height and pitch against the number of nodes (the dissertation's
own experiment, a forward problem, is benchmarks/bench_fe_dissertation.py).

Run:  python benchmarks/bench_fe_refinement.py [--criteria ...] [--max-nodes 60000]
                                               [--marking bulk|fraction]
                                               [--forms standard|dissertation]

Same conditions and reference as bench_fe_tfc3.py: the FV solver's grid-converged answer
(1281 x 1281 rail-snapped grid, 1.6 M nodes; measured by bench_fe_tfc3.py, passed here
as --ref-fh/--ref-pitch so this script does not recompute it; the FE dense-edge mesh of
120 000 nodes gives 6.8762 nm / 126.50 urad, within 0.11 % of it).  Every criterion
starts from the same coarse dense-edge mesh (edge 0.0075 L, interior 0.05 L, 7 429 nodes)
and uses the same marking (default: Dörfler bulk θ = 0.5, at least 5 % of the elements,
elements below H_MIN not marked; ``--marking fraction``: the 20 % largest), the same
refinement (marked elements to a quarter of their area, Triangle re-meshing) and the
same inverse solve (method 1, warm-started from the previous mesh).

Second part (``--one-pass``, on by default): why the ranking comes out as it does.  At
the reference attitude, the coarse mesh's pressure error |P_h - P| (P from a 120 000-node
dense-edge FE solution) is integrated per coarse element; for each criterion the share of
that error held by its marked elements is printed, and the load error after refining just
those elements once, beside the same refinement of the elements holding the most error
("true error", same count).

Ranking: the node count from which |FH error| and |pitch error| stay below 1 % (the
mesh at which that first holds for all later passes; '>N' when not reached by the last
mesh of N nodes); ties broken by the error of the last mesh.  The nodes for 2 % are
printed too.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fe_tfc3 import (F0, REF_FH, REF_PITCH, START, TP, XC, fh_pitch,  # noqa: E402
                           nodes_to_stay_within, setup)

from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fe.inverse import LoadTarget  # noqa: E402
from cml_dluls.airbearing.fe.refine import (CRITERIA, H_MIN, Marking, adapt,  # noqa: E402
                                            element_diameter, indicator)
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402

DISSERTATION_FASTEST = {"pressure_gradient", "flux_jump"}


def run_criterion(crit, m0, geom, cond, flow, target, max_nodes, marking, forms="standard"):
    t = time.perf_counter()
    try:
        run = adapt(lambda m: FEBearing(m, geom, cond, flow), m0, target, START, crit,
                    max_nodes=max_nodes, marking=marking, forms=forms)
        rows = [(s.n_nodes, *fh_pitch(s.theta)) for s in run.steps]
        note = ""
    except Exception as exc:        # a criterion that fails is ranked last, and said so
        rows, note = [], f"failed: {exc}"
    return rows, time.perf_counter() - t, note


def one_pass(geom, cond, flow, marking, ref):
    """Error location vs error source on the coarse start mesh (module docstring)."""
    from bench_steady_fv import HM, XL
    att = Attitude.from_physical(ref[0] * 1e-9, ref[1] * 1e-6, 0.0, XL, HM)
    mf = M.mesh_slider(geom, M.MeshOptions(edge_h=0.001, h_max=0.005))
    bf = FEBearing(mf, geom, cond, flow)
    sf = bf.solve(att)
    lref = bf.load_vector(sf.p)[0]
    mc = M.mesh_slider(geom, M.MeshOptions(edge_h=0.0075, h_max=0.05))
    bc = FEBearing(mc, geom, cond, flow)
    sc = bc.solve(att)
    # |P_h - P| of the coarse solution, integrated per coarse element (fine centroids)
    el, bary = M.locate(mc, mf.centroids)
    w = np.clip(bary, 0.0, 1.0)
    ph = (sc.p[mc.tris[el]] * w).sum(1) / w.sum(1)
    err = np.bincount(el, weights=np.abs(sf.p[mf.tris].mean(1) - ph) * mf.areas,
                      minlength=mc.n_elements)
    print(f"\none refinement pass at the reference attitude: coarse {mc.n_nodes} nodes, load "
          f"error {100 * (bc.load_vector(sc.p)[0] / lref - 1):+.2f} % (fine mesh "
          f"{mf.n_nodes} nodes)")
    print(f"{'marked set':24s} {'elements':>8} {'share of |P_h-P|':>17} {'nodes after':>12} "
          f"{'load err after %':>17}")
    sets = [(c, marking(indicator(bc, sc, c), element_diameter(mc) > H_MIN)) for c in CRITERIA]
    k = int(max(m.sum() for _, m in sets))
    top = np.zeros(mc.n_elements, bool)
    top[np.argsort(err)[::-1][:k]] = True
    for name, m in sets + [("(largest true error)", top)]:
        r = M.refine_marked(mc, m)
        br = FEBearing(r, geom, cond, flow)
        sr = br.solve(att, M.prolong(mc, sc.p, r))
        print(f"{name:24s} {int(m.sum()):8d} {err[m].sum() / err.sum():17.2f} {r.n_nodes:12d} "
              f"{100 * (br.load_vector(sr.p)[0] / lref - 1):17.2f}", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--criteria", nargs="+", default=list(CRITERIA), choices=CRITERIA)
    ap.add_argument("--max-nodes", type=int, default=60000)
    ap.add_argument("--marking", choices=("bulk", "fraction"), default="bulk")
    ap.add_argument("--theta", type=float, default=0.5)
    ap.add_argument("--forms", choices=("standard", "dissertation"), default="standard",
                    help="criterion set (refine.indicator)")
    ap.add_argument("--fraction", type=float, default=0.2)
    ap.add_argument("--ref-fh", type=float, default=REF_FH)
    ap.add_argument("--ref-pitch", type=float, default=REF_PITCH)
    ap.add_argument("--no-one-pass", action="store_true", help="skip the second part")
    args = ap.parse_args()
    flow, cond, geom = setup()
    target = LoadTarget(F0, XC, 0.0, TP)
    ref = (args.ref_fh, args.ref_pitch)
    marking = (Marking("bulk", theta=args.theta) if args.marking == "bulk"
               else Marking("fraction", fraction=args.fraction))
    print(f"reference (FV grid-converged): FH {ref[0]:.4f} nm, pitch {ref[1]:.3f} urad; "
          f"marking {marking}", flush=True)
    m0 = M.mesh_slider(geom, M.MeshOptions(edge_h=0.0075, h_max=0.05))
    results = {}
    for crit in args.criteria:
        rows, dt, note = run_criterion(crit, m0, geom, cond, flow, target, args.max_nodes,
                                       marking, args.forms)
        results[crit] = rows
        print(f"\n{crit} ({dt:.0f} s){' ' + note if note else ''}")
        print(f"{'nodes':>8} {'FH nm':>8} {'FH err %':>9} {'pitch err %':>12}")
        for n, fh, p in rows:
            print(f"{n:8d} {fh:8.4f} {100 * (fh / ref[0] - 1):9.2f} "
                  f"{100 * (p / ref[1] - 1):12.2f}", flush=True)
    rank = []
    for crit, rows in results.items():
        n1 = nodes_to_stay_within(rows, ref, 1.0)
        n2 = nodes_to_stay_within(rows, ref, 2.0)
        last = rows[-1] if rows else (0, np.nan, np.nan)
        elast = max(abs(last[1] / ref[0] - 1), abs(last[2] / ref[1] - 1)) * 100
        rank.append((n1 if n1 is not None else np.inf, elast, crit, n2, last[0]))
    rank.sort()
    print("\nranking (nodes from which FH and pitch stay within 1 % of the reference):")
    print(f"{'':3}{'criterion':22s} {'nodes 1 %':>10} {'nodes 2 %':>10} "
          f"{'last mesh':>10} {'last max err %':>15}")
    for i, (n1, elast, crit, n2, last) in enumerate(rank, 1):
        s1 = str(int(n1)) if np.isfinite(n1) else f">{last}"
        s2 = str(int(n2)) if n2 is not None else f">{last}"
        print(f"{i:<3}{crit:22s} {s1:>10} {s2:>10} {last:10d} {elast:15.2f}")
    top = {c for _, _, c, _, _ in rank[:2]}
    print(f"fastest two: {sorted(top)}; dissertation (Fig. 4.38): pressure_gradient and "
          f"flux_jump -> {'AGREES' if top == DISSERTATION_FASTEST else 'DIFFERS'}")
    if not args.no_one_pass:
        one_pass(geom, cond, flow, marking, ref)


if __name__ == "__main__":
    main()
