"""CPU time of the per-row output path of ``cml-dluls run``, optionally against another tree.

The output path is what a run does per output row besides stepping: in a fixed-step run
the sink calls (``group_b``, ``disk_atd``, ``actuator``, ``group_a`` of
:class:`~cml_dluls.simulation.controller.OutputWriter`: the row values and the
formatted writes of every time-history file); in a ``--time-step adaptive`` run also
the dense output (:class:`~cml_dluls.simulation.dense_output.DenseStep`) of every row
between two accepted steps (``AdaptiveLoop._write_rows``).

For each mode one worker process per tree builds the model and runs ``rows`` output
rows, recording the sink calls (fixed) or the accepted-step pairs of the dense output
(adaptive); the workers then replay them into fresh output files of a temporary
directory, ``--repeat`` times each, taking turns (this tree, the other tree, this tree,
...), and the least CPU time (``time.process_time``) per row counts.  Set-up, the time
steps and numba compilation are not timed.

With ``--against PATH`` (another checkout, e.g. ``git worktree add /tmp/base HEAD``)
every replay of this tree is followed by one of that tree's, and the ratio other / this
is printed: on a shared machine only measurements taken side by side compare.

    python benchmarks/bench_output.py [--modes adaptive,fixed,fixed-v51] [--rows N]
        [--repeat R] [--against PATH]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ORACLE = REPO.parent / "shared" / "oracle"
#: mode -> (case directory, profile, time-step mode)
MODES = {"adaptive": (ORACLE / "shock-steady", "corrected", "adaptive"),
         "fixed": (ORACLE / "shock-steady", "corrected", "fixed"),
         "fixed-v51": (REPO / "example1", "corrected", "fixed")}


def _worker(tree: str, case: str, profile: str, time_step: str, rows: int) -> None:
    """Run in a fresh process with ``tree`` first on sys.path: records, then replays once
    per ``replay`` line on stdin, printing one JSON line per replay."""
    sys.path.insert(0, tree)
    import copy
    import tempfile
    import time

    from cml_dluls.case import read_case
    from cml_dluls.io.outputs import OutputSet
    from cml_dluls.profiles import NumericsProfile
    from cml_dluls.simulation import adaptive as adaptive_mod
    from cml_dluls.simulation import controller
    from cml_dluls.simulation.setup import build_model

    m = build_model(read_case(case), NumericsProfile.from_name(profile))
    calls: list = []
    loops: list = []
    orig_rows = adaptive_mod.AdaptiveLoop._write_rows
    if time_step == "adaptive":
        def record(self, prev, new):
            r = self.recorder
            # copies: the stepper updates parts of its states in place
            calls.append(copy.deepcopy((prev, new, self.k_next, list(r.events), self.last_mc,
                                        r.mc, r.fine)))
            loops[:] = [self]
            return orig_rows(self, prev, new)
        adaptive_mod.AdaptiveLoop._write_rows = record
    else:
        orig_writer = controller.output_writer

        def recording_writer(model, out):
            w = orig_writer(model, out)
            for name in ("group_a", "group_b", "actuator", "disk_atd"):
                def rec(*args, _f=getattr(w, name), _n=name):
                    calls.append((_n, copy.deepcopy(args)))
                    return _f(*args)
                setattr(w, name, rec)
            return w
        controller.output_writer = recording_writer
    adaptive = None
    if time_step == "adaptive":
        adaptive = adaptive_mod.AdaptiveSettings.for_model(m)
    with tempfile.TemporaryDirectory() as tmp:
        controller.run_model(m, Path(tmp), max_steps=rows, adaptive=adaptive)

    def replay() -> tuple:
        with tempfile.TemporaryDirectory() as tmp:
            out = OutputSet(Path(tmp), m.output.options)
            w = controller.OutputWriter(controller.output_writer(m, out).parts)
            c0 = time.process_time()
            if time_step == "adaptive":
                loop = loops[0]
                loop.stepper.sink = w
                k0 = calls[0][2]
                for prev, new, k, ev, last_mc, mc, fine in calls:
                    loop.k_next, loop.last_mc = k, last_mc
                    loop.recorder.events, loop.recorder.mc, loop.recorder.fine = ev, mc, fine
                    orig_rows(loop, prev, new)
                n_rows = loop.k_next - k0
            else:
                for name, args in calls:
                    getattr(w, name)(*args)
                n_rows = sum(1 for name, _ in calls if name == "group_a")
            cpu = time.process_time() - c0
            out.close()
        return cpu, n_rows

    steps = len(calls)
    print(json.dumps({"ready": True}), flush=True)
    for line in sys.stdin:
        if line.strip() != "replay":
            break
        cpu, n_rows = replay()
        print(json.dumps({"cpu": cpu, "rows": n_rows,
                          "steps": steps if time_step == "adaptive" else n_rows}), flush=True)


class _Worker:
    """A worker process of one tree and mode: records once, then replays on request."""

    def __init__(self, tree: Path, mode: str, rows: int):
        case, profile, time_step = MODES[mode]
        env = dict(os.environ, PYTHONPATH=str(tree), OPENBLAS_NUM_THREADS="1")
        cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(tree), str(case),
               profile, time_step, str(rows)]
        self.tree = tree
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True, env=env, cwd=str(tree))
        self._read()

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        while line and not line.startswith("{"):
            line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"{self.tree}: worker ended (exit {self.proc.wait()})")
        return json.loads(line)

    def replay(self) -> dict:
        self.proc.stdin.write("replay\n")
        self.proc.stdin.flush()
        return self._read()

    def close(self) -> None:
        try:
            self.proc.stdin.write("quit\n")
            self.proc.stdin.close()
        except OSError:
            pass
        self.proc.wait()


def _load() -> str:
    try:
        return " ".join(f"{v:.1f}" for v in os.getloadavg())
    except OSError:
        return "?"


def main(argv=None) -> int:
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--worker":
        _worker(sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], int(sys.argv[6]))
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", default="adaptive,fixed,fixed-v51",
                    help=f"comma list of {', '.join(MODES)}")
    ap.add_argument("--rows", type=int, default=400, help="output rows recorded per run")
    ap.add_argument("--repeat", type=int, default=10,
                    help="replays per tree and mode, alternating between the trees")
    ap.add_argument("--against", default=None, help="another tree, measured interleaved")
    a = ap.parse_args(argv)
    trees = [REPO] + ([Path(a.against).resolve()] if a.against else [])
    modes = [x for x in a.modes.split(",") if x]
    best: dict = {}
    for mode in modes:
        workers = [_Worker(tree, mode, a.rows) for tree in trees]
        try:
            for rep in range(a.repeat):
                for wk in workers:
                    r = wk.replay()
                    us = 1e6 * r["cpu"] / r["rows"]
                    key = (mode, str(wk.tree))
                    if key not in best or us < best[key][0]:
                        best[key] = (us, r)
                    print(f"[{rep}] load {_load()}  {mode:10s} {us:8.1f} us/row ({r['rows']} rows, "
                          f"{r['steps']} steps)  {wk.tree}", flush=True)
        finally:
            for wk in workers:
                wk.close()
    print()
    print("best CPU us per output row" + (f"; ratio = {trees[1]} / {trees[0]}" if a.against else ""))
    for mode in modes:
        us, r = best[(mode, str(REPO))]
        line = f"  {mode:10s} {us:8.1f} us"
        if a.against:
            us_b = best[(mode, str(trees[1]))][0]
            line += f"  other {us_b:8.1f} us, ratio {us_b / us:.2f}"
        print(line)
    print(f"load average {_load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
