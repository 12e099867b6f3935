"""Fixed-step against error-controlled steps (corrected profile), in one process.

    PYTHONPATH=. python benchmarks/adaptive_steps.py CASE_DIR TF|deck [START] [TOL] [OUT]

Runs CASE_DIR to TF seconds (``deck``: the deck's tf) with the deck's fixed dt and with
``--time-step adaptive`` (outputs into OUT/fixed and OUT/adaptive, default a temporary
folder) and prints for each: CPU time per simulated ms, coupling passes, Reynolds
iterations, FH min, pitch min/max, minimum clearance, the first dimple opening, the mean FH
and pitch of the last 50 us; then the CPU ratio fixed / adaptive.
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from cml_dluls.io.tables import read_table
from cml_dluls.simulation.controller import run_case


def metrics(d: Path) -> dict:
    fh = read_table(d / "fhhist.dat")
    t = fh[:, 0]
    last = t >= t[-1] - 50e-6
    ce = read_table(d / "cestatii.dat")
    st = ce[:, 1]
    opening = np.flatnonzero((st[:-1] == 1) & (st[1:] == 0))
    return {"fh_min_nm": fh[:, 1].min() * 1e9, "pitch_min_urad": fh[:, 2].min() * 1e6,
            "pitch_max_urad": fh[:, 2].max() * 1e6, "clearance_min_nm": fh[:, 5].min() * 1e9,
            "dimple_opens_us": ce[opening[0] + 1, 0] * 1e6 if opening.size else None,
            "fh_last50_nm": fh[last, 1].mean() * 1e9, "pitch_last50_urad": fh[last, 2].mean() * 1e6,
            "rows": fh.shape[0]}


def main(argv):
    case = argv[0]
    tf = None if argv[1] == "deck" else float(argv[1])
    start = argv[2] if len(argv) > 2 else "deck"
    tol = float(argv[3]) if len(argv) > 3 and argv[3] != "-" else None
    tmp = None
    if len(argv) > 4:
        root = Path(argv[4])
    else:
        tmp = tempfile.TemporaryDirectory()
        root = Path(tmp.name)
    cpu = {}
    for mode in ("fixed", "adaptive"):
        d = root / mode
        kw = {"time_step": mode}
        if mode == "adaptive" and tol is not None:
            kw["tol"] = tol
        r = run_case(case, tf=tf, out=d, start=start, **kw)
        s = r.stats
        cpu[mode] = s["cpu"] / (s["t"] * 1e3)
        print(f"{mode:9s} cpu {s['cpu']:8.2f} s = {cpu[mode]:8.2f} s per simulated ms; steps "
              f"{s.get('accepted_steps', s['steps'])} rejected {s.get('rejected_steps', 0)} "
              f"{s.get('rejected_by', '')}; passes {s['coupling_passes']}, Reynolds iterations "
              f"{s['reynolds_iterations']}", flush=True)
        print("   ", {k: (round(v, 5) if isinstance(v, float) else v) for k, v in metrics(d).items()},
              flush=True)
    print(f"CPU per simulated ms, fixed / adaptive: {cpu['fixed'] / cpu['adaptive']:.2f}")
    if tmp is not None:
        tmp.cleanup()


if __name__ == "__main__":
    main(sys.argv[1:])
