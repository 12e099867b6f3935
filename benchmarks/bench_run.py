"""Benchmark of the coupled time loop (issue 4 acceptance 6).

Runs the oracle case ``steady-98`` (98 x 98 adaptive grid, dt = 0.1 us) for a fixed
number of coarse steps and prints the steps per second of the time loop (set-up
excluded) and the share of the loop's wall time spent in the air bearing, the
suspension and the output writing.  Compare with the legacy executable's wall time
per step from ``../shared/oracle/steady-98/README.md`` (657.7 s for 6001 steps of
the corrected build on the same grid and step).

    python benchmarks/bench_run.py [--steps N] [--profile corrected|legacy|oracle-corrected]
                                   [--solver newton|legacy] [--case DIR]
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.case import read_case  # noqa: E402
from cml_dluls.profiles import NumericsProfile  # noqa: E402
from cml_dluls.simulation.controller import run_model  # noqa: E402
from cml_dluls.simulation.setup import build_model  # noqa: E402

DEFAULT_CASE = REPO.parent / "shared" / "oracle" / "steady-98"
#: legacy wall time per step of the oracle's corrected build of steady-98 (README)
LEGACY_S_PER_STEP = 657.7 / 6001


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--profile", default="oracle-corrected")
    ap.add_argument("--solver", default=None, choices=(None, "newton", "legacy"))
    ap.add_argument("--case", default=str(DEFAULT_CASE))
    ap.add_argument("--skip", type=int, default=0,
                    help="run this many steps first (not timed), e.g. past the start-up crash")
    a = ap.parse_args(argv)
    prof = NumericsProfile.from_name(a.profile)
    t0 = time.perf_counter()
    model = build_model(read_case(a.case), prof, solver=a.solver)
    setup = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        stats = run_model(model, Path(tmp), max_steps=a.steps)
    wall = stats["wall"]
    n = stats["steps"]
    loop = max(wall, 1e-9)
    print(f"case {Path(a.case).name}, grid {model.grid.nx} x {model.grid.ny}, profile {prof.name}, "
          f"solver {model.bearing.settings.solver}")
    print(f"set-up {setup:.2f} s; {n} coarse steps ({stats['fine_intervals']} fine-stepped "
          f"intervals, {stats['fine_steps']} sub-steps) in {wall:.2f} s")
    print(f"steps per second {n / loop:.2f}  ({1e3 * loop / n:.1f} ms per step; legacy "
          f"{1e3 * LEGACY_S_PER_STEP:.1f} ms per step, speed-up {LEGACY_S_PER_STEP * n / loop:.2f}x)")
    print(f"CPU time of the loop {stats['cpu']:.2f} s ({1e3 * stats['cpu'] / n:.1f} ms per step; "
          f"the wall time includes waiting for a shared CPU); speed-up on CPU time "
          f"{LEGACY_S_PER_STEP * n / max(stats['cpu'], 1e-9):.2f}x (the legacy wall time was "
          f"taken with one job per core)")
    for k in ("air_bearing", "suspension", "contact", "io"):
        print(f"  {k:12s} {100.0 * stats[k] / loop:5.1f} %")
    other = loop - sum(stats[k] for k in ("air_bearing", "suspension", "contact", "io"))
    print(f"  {'other':12s} {100.0 * other / loop:5.1f} %  (clearance, asperity forces, bookkeeping)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
