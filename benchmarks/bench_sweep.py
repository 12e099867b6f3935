"""Benchmark of the study engine (``cml-dluls sweep`` on dask.distributed).

Runs a grid study of eight equal runs (example3 with eight shock amplitudes; the shock
starts after the final time, so every run does the same work) on a LocalCluster of one
worker and on one of two workers, and prints, measured in the same invocation:

* the scaling ratio: wall time on 2 workers / wall time on 1 worker (target: at most
  1/1.7 = 0.588 on a 2-core machine);
* the per-task overhead of the engine: (wall time on 1 worker - per-study cost - time
  spent in the simulations) / 8, as a share of a 10-second run (target: under 2 %) and
  of the runs measured.  The per-study cost (reading and checking the study file and the
  run folder once) is the wall time of a second call, which has nothing left to run.

A machine check runs before and after: two CPU-bound processes against one, which shows
whether the second core was free (on a shared machine the scaling ratio cannot beat it).
The workers are started and warmed up (numba kernels loaded, one short run) before the
clock starts, so cluster start-up is not counted.

    python benchmarks/bench_sweep.py [--tf S] [--runs 8]

``--tf`` sets the simulated time of each run (default 6e-4 s: about 600 steps, some 10 s
per run on a quiet machine).
"""
from __future__ import annotations

import argparse
import logging
import shutil
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.studies.driver import WORKER_ENV, sweep  # noqa: E402

STUDY = """base = "case"
tf = {tf!r}
[parameters]
"shock.amplitude" = {amplitudes!r}
"shock.start" = [1.0]
"""
TARGET_RATIO = 1.0 / 1.7
TARGET_OVERHEAD = 0.02
REFERENCE_RUN_S = 10.0


def _warm(path: str) -> float:
    import time as _t

    import cml_dluls
    t0 = _t.perf_counter()
    cml_dluls.run(path, tf=1.5e-6, out=path + "-warm")
    return _t.perf_counter() - t0


def _measure(study: Path, out: Path, n_workers: int, case: Path) -> tuple[float, float, float, int]:
    from distributed import Client, LocalCluster
    with LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, env=dict(WORKER_ENV),
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.wait_for_workers(n_workers)
        for k, w in enumerate(client.scheduler_info()["workers"]):
            warm = out.parent / f"warm-{n_workers}-{k}"
            shutil.copytree(case, warm)
            client.submit(_warm, str(warm), workers=[w], pure=False).result()
        t0 = time.perf_counter()
        df = sweep(study, client=client, out=out)
        wall = time.perf_counter() - t0
        t0 = time.perf_counter()
        sweep(study, client=client, out=out)        # nothing left to run: the per-study cost
        fixed = time.perf_counter() - t0
    bad = df[df["status"] != "ok"]
    if len(bad):
        raise SystemExit(f"failed runs: {bad[['id', 'status', 'message']]}")
    return wall, fixed, float(sum(df.attrs["run_s"].values())), len(df)


def _spin(n: int = 20_000_000) -> None:
    s = 0
    for i in range(n):
        s += i


def _cores_free() -> float:
    """Time of two CPU-bound processes at once / time of one: 1.0 on two free cores, 2.0
    when the machine has only one core to give (other load)."""
    from multiprocessing import Process

    def timed(k):
        procs = [Process(target=_spin) for _ in range(k)]
        t0 = time.perf_counter()
        for p in procs:
            p.start()
        for p in procs:
            p.join()
        return time.perf_counter() - t0
    return timed(2) / timed(1)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tf", type=float, default=6.0e-4, help="simulated time of each run (s)")
    ap.add_argument("--runs", type=int, default=8)
    a = ap.parse_args(argv)
    before = _cores_free()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        tmp = Path(tmp)
        case = tmp / "case"
        shutil.copytree(REPO / "example3", case, ignore=shutil.ignore_patterns("*.toml", "README.md"))
        amplitudes = [100.0 + k for k in range(a.runs)]
        study = tmp / "bench.toml"
        study.write_text(STUDY.format(tf=a.tf, amplitudes=amplitudes))
        wall1, fixed1, sim1, n1 = _measure(study, tmp / "w1", 1, case)
        wall2, _, sim2, n2 = _measure(study, tmp / "w2", 2, case)
    after = _cores_free()
    ratio = wall2 / wall1
    mean_run = sim1 / n1
    overhead = max(wall1 - fixed1 - sim1, 0.0) / n1
    print(f"{n1} runs of {a.tf:g} s simulated, {mean_run:.2f} s each in the simulation")
    print(f"1 worker : {wall1:8.2f} s wall ({sim1:.2f} s in the simulations, {fixed1:.2f} s per-study "
          "cost: reading and checking the study and the run folder)")
    print(f"2 workers: {wall2:8.2f} s wall ({sim2:.2f} s in the simulations)")
    print(f"scaling ratio (2 workers / 1 worker): {ratio:.3f}  (target <= {TARGET_RATIO:.3f}) "
          f"{'PASS' if ratio <= TARGET_RATIO else 'FAIL'}")
    print(f"machine check: two CPU-bound processes take {before:.2f} x (before) and {after:.2f} x "
          "(after) the time of one (1.00 = two free cores; 2.00 = one core left by other load)")
    print(f"per-task overhead: {overhead:.3f} s = {100 * overhead / REFERENCE_RUN_S:.2f} % of a "
          f"{REFERENCE_RUN_S:g}-second run (target < {100 * TARGET_OVERHEAD:g} %) "
          f"{'PASS' if overhead < TARGET_OVERHEAD * REFERENCE_RUN_S else 'FAIL'}; "
          f"{100 * overhead / max(mean_run, 1e-9):.2f} % of the runs measured")
    return 0


if __name__ == "__main__":
    sys.exit(main())
