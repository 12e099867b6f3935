"""Fixed-step against error-controlled steps (corrected profile), in one process.

    PYTHONPATH=. python benchmarks/adaptive_steps.py CASE_DIR TF [START] [TOL]

Runs CASE_DIR to TF seconds with the deck's fixed dt and with ``--time-step adaptive``
(outputs into temporary folders) and prints the CPU time per simulated ms of each, their
ratio, and the extrema of the fly-height history of both.
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cml_dluls.io.tables import read_table
from cml_dluls.simulation.controller import run_case


def main(argv):
    case, tf = argv[0], float(argv[1])
    start = argv[2] if len(argv) > 2 else "deck"
    tol = float(argv[3]) if len(argv) > 3 else None
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("fixed", "adaptive"):
            d = Path(tmp) / mode
            kw = {"time_step": mode}
            if mode == "adaptive" and tol is not None:
                kw["tol"] = tol
            c0 = time.process_time()
            r = run_case(case, tf=tf, out=d, start=start, **kw)
            cpu = r.stats["cpu"]
            fh = read_table(d / "fhhist.dat")
            out[mode] = (cpu, fh, r.stats, time.process_time() - c0)
            print(f"{mode:9s} cpu {cpu:8.2f} s = {cpu / (tf * 1e3):8.2f} s per simulated ms; "
                  f"rows {fh.shape[0]}; FH min {fh[:, 1].min() * 1e9:.4f} nm, pitch "
                  f"{fh[:, 2].min() * 1e6:.3f}..{fh[:, 2].max() * 1e6:.3f} urad, clearance min "
                  f"{fh[:, 5].min() * 1e9:.4f} nm; last FH {fh[-1, 1] * 1e9:.5f} nm pitch "
                  f"{fh[-1, 2] * 1e6:.4f} urad; steps {r.stats.get('accepted_steps', r.stats['steps'])}"
                  f" rejected {r.stats.get('rejected_steps', 0)}", flush=True)
    f, a = out["fixed"], out["adaptive"]
    print(f"CPU ratio fixed/adaptive: {f[0] / a[0]:.2f}")
    n = min(f[1].shape[0], a[1].shape[0])
    d = np.abs(f[1][:n, 1] - a[1][:n, 1]).max()
    print(f"max |FH fixed - FH adaptive| on the common grid: {d * 1e9:.4f} nm")


if __name__ == "__main__":
    main(sys.argv[1:])
