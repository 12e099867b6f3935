"""Replay benchmark of the transient Reynolds solves of the time loop.

``record``: runs a case (default ``shared/oracle/steady-98``) for ``--steps`` coarse steps
with the time loop's own solver and stores every ``ReynoldsSolver.transient`` call
(inputs and the returned pressure) in a pickle.  ``replay``: feeds the same calls, in the
same order, to a fresh solver (``--solver newton|legacy``) and prints the CPU time per
call and per coarse step, and the largest pressure difference to the recorded result.
Because the coupling iteration is replaced by its recorded inputs, only the Reynolds
solver is timed (the air bearing is ~96 % of the loop, BENCHMARKS.md "Time loop").

    python benchmarks/bench_reynolds.py record --steps 40 --out /tmp/rey.pkl [--profile P]
    python benchmarks/bench_reynolds.py replay --in /tmp/rey.pkl [--solver S] [--repeat 2]
"""
from __future__ import annotations

import argparse
import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings, ReynoldsSolver  # noqa: E402

DEFAULT_CASE = REPO.parent / "shared" / "oracle" / "steady-98"


def record(a) -> int:
    from cml_dluls.case import read_case
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.setup import build_model
    prof = NumericsProfile.from_name(a.profile)
    model = build_model(read_case(a.case), prof, solver=a.solver)
    solver = model.bearing.solver
    calls = []
    orig = solver.transient

    def wrapped(clr, bx, by, h_old, p_old, dt, sigma, omega0, p_guess=None, **kw):
        inp = (clr.copy(), np.array(bx), np.array(by), np.array(h_old), np.array(p_old),
               dt, sigma, omega0, None if p_guess is None else np.array(p_guess))
        r = orig(clr, bx, by, h_old, p_old, dt, sigma, omega0, p_guess, **kw)
        calls.append((inp, r.p.copy(), r.iterations))
        return r

    solver.transient = wrapped
    t0 = time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        stats = run_model(model, Path(tmp), max_steps=a.steps)
    cpu = time.process_time() - t0
    with open(a.out, "wb") as f:
        pickle.dump({"x": solver.x, "y": solver.y, "settings": solver.settings,
                     "steps": stats["steps"], "calls": calls}, f)
    print(f"recorded {len(calls)} solves over {stats['steps']} steps ({cpu:.2f} s CPU) -> {a.out}")
    return 0


def replay(a) -> int:
    with open(a.inp, "rb") as f:
        rec = pickle.load(f)
    s: ReynoldsSettings = rec["settings"]
    if a.solver:
        s = ReynoldsSettings(s.flow, s.idisc, s.akmax, a.solver, s.profile, s.newton_tol_factor)
    calls = rec["calls"][a.first:]
    n = len(calls)
    best = None
    for rep in range(a.repeat):
        solver = ReynoldsSolver(rec["x"], rec["y"], s)
        # warm up numba (compilation / cache load) outside the timing
        inp = calls[0][0]
        ReynoldsSolver(rec["x"], rec["y"], s).transient(*inp)
        dmax = 0.0
        iters = 0
        t0 = time.process_time()
        w0 = time.perf_counter()
        for inp, p_ref, _ in calls:
            r = solver.transient(*inp)
            iters += r.iterations
            dmax = max(dmax, float(np.max(np.abs(r.p - p_ref))))
        cpu = time.process_time() - t0
        wall = time.perf_counter() - w0
        best = cpu if best is None else min(best, cpu)
        print(f"[{rep}] {s.solver}: {n} solves, CPU {cpu:.3f} s ({1e3 * cpu / n:.2f} ms/solve, "
              f"{iters / n:.2f} it/solve), wall {wall:.3f} s, max |p - p_rec| {dmax:.3e}")
    steps = rec["steps"]
    print(f"best CPU per recorded coarse step ({steps} steps, {len(rec['calls'])} solves): "
          f"{1e3 * best * len(rec['calls']) / n / steps:.1f} ms")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("--steps", type=int, default=40)
    r.add_argument("--profile", default="oracle-corrected")
    r.add_argument("--solver", default=None, choices=(None, "newton", "legacy"))
    r.add_argument("--case", default=str(DEFAULT_CASE))
    r.add_argument("--out", required=True)
    p = sub.add_parser("replay")
    p.add_argument("--in", dest="inp", required=True)
    p.add_argument("--solver", default=None, choices=(None, "newton", "legacy"))
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--first", type=int, default=0, help="skip the first N recorded solves")
    a = ap.parse_args(argv)
    return record(a) if a.cmd == "record" else replay(a)


if __name__ == "__main__":
    raise SystemExit(main())
