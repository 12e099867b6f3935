"""The dissertation's mesh-refinement experiment (its Fig. 4.38) on the available sliders.

Run:  python benchmarks/bench_fe_dissertation.py [--sliders tfc-TFC3 ...]
          [--forms dissertation standard] [--markings bulk fraction] [--criteria ...]
          [--max-nodes 30000] [--figure docs/fe-refinement.png] [--from-json a.json ...]
      python benchmarks/bench_fe_dissertation.py --reference [--levels 2 3 4] [--dense-check]

Measured runs (BENCHMARKS.md): the default run of the three sliders, and for TFC3 the bulk
residual and pressure-gradient runs continued with ``--max-nodes 100000``; ranked and
plotted together with ``--from-json``.

Forward problem at a fixed attitude (no inverse): the operating point of the dissertation's
Table 4.3 (nominal fly height 6 nm at the trailing edge, pitch 150 urad, roll 0, radius
23 mm, skew -9.1 deg in run.dat's convention, 10 000 rpm), each slider's run.dat air and
slip model, CML Air's rail interpretation (as ``steady --air-bearing fe``).  Every strategy
starts from the same uniform coarse mesh: Triangle, maximum element area 5e-4 L^2, 28 deg
quality bound, conforming to the outline and the rail edges (wall lines not meshed, so the
wall profiles lie inside elements as in a uniform mesh).  Each pass marks by the criterion
(``--forms``: the dissertation's eqs. 4.59-4.64, :mod:`cml_dluls.airbearing.fe.indicators`,
or the standard a-posteriori forms of :mod:`cml_dluls.airbearing.fe.refine`) and the marking
(``bulk``: Doerfler theta 0.5, at least 5 % of the elements; ``fraction``: the 20 % largest),
refines the marked elements to 1/4 of their area (Triangle re-meshing), solves again from the
prolonged pressure, until ``--max-nodes``.

Errors: the pressure force F = integral of (P - 1) dA and the pitch moment about the slider
centre M = integral of (P - 1)(x - 1/2) dA, relative to the reference.  Reference: the
Richardson limit of the uniform meshes of area 5e-4 / 4^k L^2 (``--levels``, default
k = 2, 3, 4; the finest of them is not converged to 0.5 % here); ``--reference`` solves them
and prints the limit and its observed order (stored in REFERENCE below), ``--dense-check``
also the dense-edge meshes edge 0.001 / interior 0.005 L and 0.0007 / 0.0035 L beside it.

Ranking: for each criterion the node count of the mesh from which both |F| and |M| errors
stay below 1 % (and 0.5 %) for all later meshes of the run ('>N' when the last mesh of N
nodes does not reach it).  The results are written as JSON (``--json``) and plotted
(``--figure``: error against nodes, one curve per criterion, one row per slider).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.cmlair.air import cmlair_air
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.airbearing.fe.bearing_fe import FEBearing
from cml_dluls.airbearing.fe.refine import CRITERIA, Marking, adapt_forward
from cml_dluls.airbearing.fe.steady_fe import HM, flow_model
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.geometry.rails import CMLAIR_OPTIONS, prepare_geometry
from cml_dluls.io.rail import read_rail
from cml_dluls.io.rundat import read_run_dat

SLIDERS = Path(__file__).resolve().parents[2] / "shared" / "data" / "sliders"
#: Table 4.3: nominal FH (m), pitch (rad), roll (rad), radius (m), skew (deg), rpm
TABLE_4_3 = (6.0e-9, 150e-6, 0.0, 0.023, -9.1, 10000.0)
START_AREA = 5e-4
REF_OPTIONS = M.MeshOptions(edge_h=0.001, h_max=0.005)
CHECK_OPTIONS = M.MeshOptions(edge_h=0.0007, h_max=0.0035)
#: reference (F, M): Richardson limit of the uniform meshes k = 2, 3, 4 (``--reference``,
#: measured 2026-12-21); flying-td-model-2b from k = 2, 3 with model 1's observed orders
#: (1.69 for F, 1.57 for M; its k = 1 mesh does not converge, and k = 4 did not fit the budget)
REFERENCE = {"tfc-TFC3": (0.153820, 0.052632),
             "flying-td-model-1": (0.430951, 0.126566),
             "flying-td-model-2b": (0.396424, 0.110030)}
#: error levels of the ranking (%); the order of the ranking is by the first ones
TOLERANCES = (1.0, 0.5, 2.0, 5.0, 10.0)
#: uniform meshes of area START_AREA / 4^k, (nodes, F, M), measured by ``--reference``
#: (k = 0..4; on flying-td k = 2..4, its k = 0, 1 meshes do not converge)
UNIFORM = {"tfc-TFC3": [(1476, 0.046984, 0.017025), (5281, 0.087045, 0.026972),
                        (20648, 0.122729, 0.040108), (81618, 0.143258, 0.048253),
                        (325252, 0.150232, 0.051101)],
           "flying-td-model-1": [(20954, 0.412065, 0.119608), (82668, 0.425116, 0.124229),
                                 (328264, 0.429148, 0.125781)],
           "flying-td-model-2b": [(20861, 0.378468, 0.103611), (82677, 0.390859, 0.107868)]}
MARKINGS = {"bulk": Marking("bulk", theta=0.5, min_fraction=0.05),
            "fraction": Marking("fraction", fraction=0.2)}


def setup(case: str):
    """Geometry, bearing conditions, flow model and attitude of ``case`` at Table 4.3."""
    rail = read_rail(SLIDERS / case / "rail.dat")
    run = read_run_dat(SLIDERS / case / "run.dat")
    air = cmlair_air(run, run.altitudes[0])
    flow = flow_model(int(run.imodel), air.mfp)
    geom = prepare_geometry(rail, hm=HM, options=CMLAIR_OPTIONS)
    fh, pitch, roll, ra, skew, rpm = TABLE_4_3
    cond = BearingConditions(omega=2 * math.pi * rpm / 60.0, ra=ra, ske=-math.radians(skew),
                             xg=0.5, yl=geom.yl, xl=geom.xl, amu=air.mu, p0=air.p0, hm=HM)
    att = Attitude.from_physical(fh, pitch, roll, geom.xl, HM)
    return geom, cond, flow, att


def fm(load):
    """(F, M about the centre) from the load vector (F, M about the leading edge, roll)."""
    return float(load[0]), float(load[1] - 0.5 * load[0])


def solve_on(mesh, geom, cond, flow, att):
    b = FEBearing(mesh, geom, cond, flow)
    t = time.perf_counter()
    s = b.solve(att)
    return b, s, time.perf_counter() - t


def richardson(v):
    """Extrapolated limit and observed order of three values on meshes halving h."""
    d1, d2 = v[1] - v[0], v[2] - v[1]
    order = math.log2(abs(d1 / d2))
    return v[2] + d2 / (2.0 ** order - 1.0), order


def reference(case, ks=(2, 3, 4), dense=False):
    """The uniform meshes of area START_AREA / 4^k and their Richardson limit; ``dense``:
    the two dense-edge meshes (REF_OPTIONS, CHECK_OPTIONS) beside them."""
    geom, cond, flow, att = setup(case)
    out = {}
    for k in ks:
        mesh = M.uniform_mesh(geom, START_AREA / 4 ** k, walls=False)
        b, s, dt = solve_on(mesh, geom, cond, flow, att)
        out[f"uniform k={k}"] = (mesh.n_nodes, *fm(b.load_vector(s.p)), dt)
        print(case, f"uniform k={k}", out[f"uniform k={k}"],
              f"min clearance {s.clearance.hq.min() * HM * 1e9:.3f} nm (Gauss points), "
              f"Pmin {s.p.min():.4f}, converged {s.stats.converged}", flush=True)
    u = [out[f"uniform k={k}"] for k in ks]
    (f_inf, pf), (m_inf, pm) = richardson([r[1] for r in u]), richardson([r[2] for r in u])
    out["richardson"] = (f_inf, m_inf, pf, pm)
    print(f"{case}: Richardson limit F {f_inf:.6f} (order {pf:.2f}), M {m_inf:.6f} "
          f"(order {pm:.2f}); finest uniform mesh off by F {100 * (u[-1][1] / f_inf - 1):+.2f} %, "
          f"M {100 * (u[-1][2] / m_inf - 1):+.2f} %", flush=True)
    for name, opts in ((("dense-edge 0.001", REF_OPTIONS), ("dense-edge 0.0007", CHECK_OPTIONS))
                       if dense else ()):
        mesh = M.mesh_slider(geom, opts)
        b, s, dt = solve_on(mesh, geom, cond, flow, att)
        out[name] = (mesh.n_nodes, *fm(b.load_vector(s.p)), dt)
        print(case, name, out[name], flush=True)
    return out


def nodes_within(rows, ref, tol):
    ok = [max(abs(f / ref[0] - 1), abs(m / ref[1] - 1)) * 100 < tol for _, f, m in rows]
    for k in range(len(rows)):
        if all(ok[k:]):
            return rows[k][0]
    return None


def run_case(case, forms_list, markings, max_nodes, ref, criteria=CRITERIA):
    geom, cond, flow, att = setup(case)
    m0 = M.uniform_mesh(geom, START_AREA, walls=False)
    res = {}
    for forms in forms_list:
        for mk in markings:
            for crit in criteria:
                t = time.perf_counter()
                try:
                    steps = adapt_forward(lambda m: FEBearing(m, geom, cond, flow), m0, att,
                                          crit, forms=forms, max_nodes=max_nodes,
                                          marking=MARKINGS[mk])
                    rows = [(s.n_nodes, *fm(s.load)) for s in steps]
                    note = ""
                except Exception as exc:          # reported, ranked last
                    rows, note = [], f"failed: {exc}"
                dt = time.perf_counter() - t
                res[f"{forms}/{mk}/{crit}"] = dict(rows=rows, seconds=dt, note=note)
                errs = " ".join(f"{n}:{100 * (f / ref[0] - 1):+.2f}/{100 * (m / ref[1] - 1):+.2f}"
                                for n, f, m in rows)
                print(f"{case} {forms}/{mk}/{crit} ({dt:.0f} s) {note} {errs}", flush=True)
    return res


def ranking(res, ref, key_prefix):
    out = []
    for key, r in res.items():
        if not key.startswith(key_prefix):
            continue
        rows = r["rows"]
        ns = [nodes_within(rows, ref, tol) for tol in TOLERANCES]
        last = rows[-1] if rows else (0, np.nan, np.nan)
        elast = max(abs(last[1] / ref[0] - 1), abs(last[2] / ref[1] - 1)) * 100
        out.append((*[n if n is not None else math.inf for n in ns], elast,
                    key.split("/")[-1], last[0]))
    out.sort()
    return out


def figure(all_res, refs, path, forms, marking):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
    cases = list(all_res)
    fig, axes = plt.subplots(len(cases), 2, figsize=(10, 3.2 * len(cases)), squeeze=False)
    for i, case in enumerate(cases):
        ref = refs[case]
        for j, (lab, k) in enumerate((("pressure force", 1), ("pitch moment", 2))):
            ax = axes[i, j]
            for ci, crit in enumerate(CRITERIA):
                rows = all_res[case].get(f"{forms}/{marking}/{crit}", {}).get("rows", [])
                if rows:
                    n = [r[0] for r in rows]
                    e = [max(abs(r[k] / ref[k - 1] - 1) * 100, 1e-3) for r in rows]
                    ax.loglog(n, e, "o-", ms=3, color=f"C{ci}", label=crit.replace("_", " "))
            uni = UNIFORM.get(case)
            if uni:
                ax.loglog([r[0] for r in uni], [abs(r[k] / ref[k - 1] - 1) * 100 for r in uni],
                          "k--", lw=1, label="uniform refinement")
            ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
            ax.axhline(1.0, color="0.6", lw=0.7)
            ax.axhline(0.5, color="0.6", lw=0.7, ls="--")
            ax.set_title(f"{case}: {lab}", fontsize=9)
            ax.set_xlabel("nodes")
            ax.set_ylabel("|error| %")
            ax.grid(True, which="both", lw=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"Grid convergence at the Table 4.3 attitude, {forms} indicators, "
                 f"{marking} marking (start: uniform, area 5e-4 L^2)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sliders", nargs="+",
                    default=["tfc-TFC3", "flying-td-model-1", "flying-td-model-2b"])
    ap.add_argument("--forms", nargs="+", default=["dissertation"],
                    choices=["dissertation", "standard"])
    ap.add_argument("--markings", nargs="+", default=["bulk", "fraction"], choices=list(MARKINGS))
    ap.add_argument("--max-nodes", type=int, default=30000)
    ap.add_argument("--criteria", nargs="+", default=list(CRITERIA), choices=CRITERIA)
    ap.add_argument("--reference", action="store_true", help="solve the reference meshes")
    ap.add_argument("--dense-check", action="store_true",
                    help="with --reference: also the two dense-edge meshes")
    ap.add_argument("--levels", nargs=3, type=int, default=[2, 3, 4],
                    help="uniform levels k of the reference's Richardson extrapolation")
    ap.add_argument("--json", default="fe_dissertation.json")
    ap.add_argument("--figure", default=None)
    ap.add_argument("--from-json", nargs="+", default=None,
                    help="rank and plot the results of earlier runs (raw F, M rows)")
    args = ap.parse_args()
    refs = {}
    if args.reference:
        for case in args.sliders:
            refs[case] = reference(case, tuple(args.levels), args.dense_check)["richardson"][:2]
        return 0
    refs = {c: REFERENCE[c] for c in args.sliders}
    all_res = {}
    if args.from_json:
        for path in args.from_json:
            for case, res in json.loads(Path(path).read_text())["results"].items():
                all_res.setdefault(case, {}).update(res)
        all_res = {c: all_res[c] for c in args.sliders if c in all_res}
    else:
        for case in args.sliders:
            all_res[case] = run_case(case, args.forms, args.markings, args.max_nodes,
                                     refs[case], args.criteria)
    for case in args.sliders:
        for forms in args.forms:
            for mk in args.markings:
                print(f"\n{case}, {forms} indicators, {mk} marking: nodes from which F and M "
                      "stay within " + " / ".join(f"{t:g} %" for t in TOLERANCES))
                for i, row in enumerate(ranking(all_res[case], refs[case], f"{forms}/{mk}/"), 1):
                    *ns, el, crit, last = row
                    cols = " ".join(f"{(str(n) if math.isfinite(n) else '>' + str(last)):>8}"
                                    for n in ns)
                    print(f"{i:<3}{crit:22s} {cols}   last {last:6d} max err {el:.2f} %")
    Path(args.json).write_text(json.dumps(dict(refs=refs, results=all_res), indent=1))
    if args.figure:
        for forms in args.forms:
            for mk in args.markings:
                p = Path(args.figure)
                figure(all_res, refs, p.with_name(f"{p.stem}-{forms}-{mk}{p.suffix}"), forms, mk)


if __name__ == "__main__":
    sys.exit(main())
