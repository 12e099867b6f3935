"""CPU time per coarse step of the time loop, per profile, optionally against another tree.

For each case (default ``shared/oracle/steady-98`` and ``shared/oracle/shock-steady``) and
profile (``legacy``, ``oracle-corrected``, ``corrected``) a fresh process builds the model,
runs ``skip`` coarse steps untimed (past the start-up: steady-98's start-up crash, the
first 20 us of shock-steady before its pulse) and then times ``steps`` coarse steps in
CPU time (``time.process_time``; set-up, numba compilation and the untimed steps
excluded).  It prints the CPU milliseconds per step and the shares of the air bearing,
suspension and contact (the stepper's timers, wall-clock based).

With ``--against PATH`` (another checkout, e.g. ``git worktree add /tmp/base <commit>``)
every measurement is repeated with that tree's code in the same run, interleaved
(this tree, other tree, this tree, ...), and the ratio other / this is printed: on a
shared machine only measurements taken side by side compare.  The best (minimum) of the
``--repeat`` repetitions is reported.

    python benchmarks/bench_step.py [--cases steady-98,shock-steady]
        [--profiles legacy,oracle-corrected,corrected] [--steps N] [--repeat R]
        [--against PATH]

Reference (BENCHMARKS.md, "Time loop"): the legacy executable (gfortran -O2) takes
43.5 ms per step on steady-98 (34.8 s for 800 steps) and 34.7 ms on shock-steady
(111 s for 3200 steps), measured side by side with the port at load about 1.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared" / "oracle"
#: untimed steps and timed steps per case
WINDOWS = {"steady-98": (40, 100), "shock-steady": (200, 100)}
#: legacy executable, ms per coarse step (side by side, BENCHMARKS.md)
LEGACY_MS = {"steady-98": 34.8e3 / 800, "shock-steady": 111.0e3 / 3200}


def _worker(tree: str, case: str, profile: str, skip: int, steps: int) -> None:
    """Run in a fresh process with ``tree`` first on sys.path; prints one JSON line."""
    sys.path.insert(0, tree)
    import tempfile
    import time

    from cml_dluls.case import read_case
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation import stepper as stepper_mod
    from cml_dluls.simulation.controller import run_model
    from cml_dluls.simulation.setup import build_model

    model = build_model(read_case(case), NumericsProfile.from_name(profile))
    acc = {"cpu": 0.0, "n": 0, "fine": 0, "timers": {}}
    orig = stepper_mod.Stepper.coarse_step

    def timed(self, st):
        if st.step < skip:
            return orig(self, st)
        if st.step == skip:
            for k in self.timers:
                self.timers[k] = 0.0
        f0 = st.fine_steps
        c0 = time.process_time()
        r = orig(self, st)
        acc["cpu"] += time.process_time() - c0
        acc["n"] += 1
        acc["fine"] += st.fine_steps - f0
        acc["timers"] = dict(self.timers)
        return r

    stepper_mod.Stepper.coarse_step = timed
    with tempfile.TemporaryDirectory() as tmp:
        run_model(model, Path(tmp), max_steps=skip + steps)
    print(json.dumps(acc))


def _measure(tree: Path, case: Path, profile: str, skip: int, steps: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(tree), str(case),
           profile, str(skip), str(steps)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=str(tree))
    if r.returncode != 0:
        raise RuntimeError(f"{tree} {case.name} {profile}: {r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.1f}"
    except OSError:
        return "?"


def main(argv=None) -> int:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--worker":
        _worker(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), int(sys.argv[6]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="steady-98,shock-steady")
    ap.add_argument("--profiles", default="legacy,oracle-corrected,corrected")
    ap.add_argument("--steps", type=int, default=None, help="timed steps (default per case)")
    ap.add_argument("--skip", type=int, default=None, help="untimed steps (default per case)")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--against", default=None, help="another tree, measured interleaved")
    a = ap.parse_args(argv)
    trees = [REPO] + ([Path(a.against).resolve()] if a.against else [])
    cases = [c for c in a.cases.split(",") if c]
    profiles = [p for p in a.profiles.split(",") if p]
    best: dict = {}
    for rep in range(a.repeat):
        for case in cases:
            skip0, steps0 = WINDOWS.get(case, (40, 100))
            skip = skip0 if a.skip is None else a.skip
            steps = steps0 if a.steps is None else a.steps
            cdir = Path(case) if Path(case).is_dir() else SHARED / case
            for prof in profiles:
                for tree in trees:
                    r = _measure(tree, cdir, prof, skip, steps)
                    ms = 1e3 * r["cpu"] / r["n"]
                    key = (case, prof, str(tree))
                    if key not in best or ms < best[key][0]:
                        best[key] = (ms, r)
                    print(f"[{rep}] load {_load():>5} {case:13s} {prof:17s} {ms:8.2f} ms/step "
                          f"({r['n']} steps, {r['fine']} fine sub-steps)  {tree}", flush=True)
    print()
    print("best CPU ms per coarse step" + (f"; ratio = {trees[1]} / {trees[0]}" if a.against else ""))
    for case in cases:
        for prof in profiles:
            ms, r = best[(case, prof, str(REPO))]
            n = r["n"]
            parts = " ".join(f"{k} {1e3 * v / n:.1f}" for k, v in r["timers"].items())
            line = f"  {case:13s} {prof:17s} {ms:8.2f} ms"
            if case in LEGACY_MS:
                line += f"  (legacy executable / this: {LEGACY_MS[case] / ms:.2f}x)"
            if a.against:
                ms_b = best[(case, prof, str(trees[1]))][0]
                line += f"  other {ms_b:8.2f} ms, ratio {ms_b / ms:.2f}"
            print(line + f"   [wall ms/step: {parts}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
