"""FE against FV air bearing in the time loop: per-step cost and the attitude they reach.

Runs the same deck with ``--air-bearing fv`` and ``--air-bearing fe`` for the same number
of coarse steps (FV first, then FE, in one process) and prints, for each, the set-up time,
the CPU time per coarse step (and the air bearing's share of the loop), the number of
fine-stepped intervals, and at the end the last row's fly height, pitch and minimum clearance,
the run's minimum FH and minimum clearance, the largest impact force, with the FE − FV
differences in per cent.  ``--start steady`` starts both from their own steady balance.
``--fe-mesh EDGE,HMAX`` meshes the FE film as ``run --fe-mesh`` does; ``--fv-case DIR`` runs
the FV film on another copy of the deck (e.g. one with a finer saved grid), so that the two
films can be compared at equal accuracy.

    python benchmarks/bench_fe_timeloop.py --case DIR [--steps N] [--start deck|steady]
                                           [--profile corrected] [--solver newton|legacy]
                                           [--fe-mesh EDGE,HMAX] [--fv-case DIR]
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.case import read_case  # noqa: E402
from cml_dluls.commands.run import fe_mesh_options, fe_mesh_sizes  # noqa: E402
from cml_dluls.io.tables import read_table  # noqa: E402
from cml_dluls.profiles import NumericsProfile  # noqa: E402
from cml_dluls.simulation.controller import run_model  # noqa: E402
from cml_dluls.simulation.deck_steady import with_start  # noqa: E402
from cml_dluls.simulation.setup import build_model  # noqa: E402


def _one(case, prof, ab, steps, start, solver, keep, fe_mesh=None):
    t0 = time.perf_counter()
    c0 = time.process_time()
    model = with_start(case, build_model(case, prof, air_bearing=ab, solver=solver,
                                         fe_mesh=fe_mesh if ab == "fe" else None), start)
    setup = time.perf_counter() - t0
    setup_cpu = time.process_time() - c0
    out = Path(keep) / ab if keep else Path(tempfile.mkdtemp())
    out.mkdir(parents=True, exist_ok=True)
    stats = run_model(model, out, max_steps=steps)
    fh = read_table(out / "fhhist.dat")
    imp = read_table(out / "impact.dat") if (out / "impact.dat").is_file() else None
    nodes = getattr(getattr(model.bearing, "mesh", None), "n_nodes", model.grid.nx * model.grid.ny)
    return dict(ab=ab, setup=setup, setup_cpu=setup_cpu, stats=stats, fh=fh, imp=imp,
                nodes=nodes)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", required=True)
    ap.add_argument("--steps", type=int, default=30)
    ap.add_argument("--start", default="deck", choices=("deck", "steady"))
    ap.add_argument("--profile", default="corrected")
    ap.add_argument("--solver", default=None, choices=(None, "newton", "legacy"))
    ap.add_argument("--keep", default=None, help="write the outputs to KEEP/fv, KEEP/fe")
    ap.add_argument("--fe-mesh", type=fe_mesh_sizes, default=None, dest="fe_mesh",
                    help="EDGE,HMAX of the FE mesh (units of L; default the run's)")
    ap.add_argument("--fv-case", default=None, help="deck of the FV run (default --case)")
    a = ap.parse_args(argv)
    prof = NumericsProfile.from_name(a.profile)
    case = read_case(a.case)
    fv_case = case if a.fv_case is None else read_case(a.fv_case)
    res = [_one(fv_case, prof, "fv", a.steps, a.start, a.solver, a.keep),
           _one(case, prof, "fe", a.steps, a.start, a.solver, a.keep, fe_mesh_options(a.fe_mesh))]
    print(f"case {Path(a.case).name}" + (f" (FV: {Path(a.fv_case).name})" if a.fv_case else "")
          + f", profile {prof.name}, start {a.start}, {a.steps} steps")
    for r in res:
        s = r["stats"]
        n = max(s["steps"], 1)
        print(f"{r['ab']}: {r['nodes']} film nodes; set-up {r['setup']:.1f} s "
              f"(CPU {r['setup_cpu']:.1f} s); {s['steps']} steps ({s['fine_intervals']} "
              f"fine-stepped, {s['fine_steps']} sub-steps): CPU {1e3 * s['cpu'] / n:.1f} ms "
              f"per step, wall {1e3 * s['wall'] / n:.1f} ms, air bearing "
              f"{100.0 * s['air_bearing'] / max(s['wall'], 1e-9):.0f} % of the loop")
    cpu = [r["stats"]["cpu"] / max(r["stats"]["steps"], 1) for r in res]
    print(f"FE / FV CPU per step: {cpu[1] / cpu[0]:.2f}")

    def row(r):
        fh = r["fh"]
        f = [fh[-1, 1] * 1e9, fh[-1, 2] * 1e6, fh[-1, 5] * 1e9, fh[:, 1].min() * 1e9,
             fh[:, 5].min() * 1e9]
        imp = r["imp"]
        f.append(float(np.max(imp[:, 1])) * 1e3 if imp is not None and imp.ndim == 2
                 and imp.shape[0] > 0 else 0.0)
        return np.array(f)
    names = ("last FH nm", "last pitch urad", "last min clearance nm", "FH min nm",
             "min clearance nm", "max impact force mN")
    fv, fe = row(res[0]), row(res[1])
    for k, nm in enumerate(names):
        d = 100.0 * (fe[k] - fv[k]) / fv[k] if fv[k] != 0.0 else float("nan")
        print(f"  {nm:28s} FV {fv[k]:12.6g}  FE {fe[k]:12.6g}  FE-FV {d:+.2f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
