"""Benchmark of the coarse-step coupling: Newton with the algorithmic stiffness against the
fixed point (switch ``coupling_fixed_point``), corrected profile, same case, same run.

For each setting it runs the case for ``--steps`` coarse steps and prints the air-bearing
solves per coarse step, the CPU time per step of the loop, the Newton statistics (stiffness
evaluations, fallbacks) and the extremes of the run (FH min, minimum clearance, pitch range,
first dimple status change), then the ratios Newton / fixed point.

    python benchmarks/bench_coupling_newton.py [--case DIR] [--steps N] [--dt DT]

``--dt`` overrides the deck's time step (the deck is copied to a temporary directory).
Newton runs twice: from the last attitude and pressure (``PREDICTOR`` off) and from their
extrapolation (the default; ``--skip-plain`` runs only this one).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.case import read_case  # noqa: E402
from cml_dluls.profiles import CORRECTED  # noqa: E402
from cml_dluls.simulation import coupling_newton  # noqa: E402
from cml_dluls.simulation.controller import run_model  # noqa: E402
from cml_dluls.simulation.setup import build_model  # noqa: E402

DEFAULT_CASE = REPO.parent / "shared" / "oracle" / "shock-steady"


def _with_dt(case: Path, dt: float, tmp: Path) -> Path:
    """A copy of ``case`` whose dynluls.def has time step ``dt``."""
    dst = tmp / "case"
    shutil.copytree(case, dst, ignore=shutil.ignore_patterns("expected-*"))
    deck = dst / "dynluls.def"
    lines = deck.read_text().splitlines()
    for i, line in enumerate(lines):
        if line.lower().startswith("altitude(m) rpm dt(s)"):
            v = lines[i + 1].split()
            v[2] = f"{dt:.6E}"
            lines[i + 1] = "  ".join(v)
            break
    deck.write_text("\n".join(lines) + "\n")
    return dst


def _table(path: Path) -> np.ndarray:
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append([float(v) for v in line.split()])
        except ValueError:
            continue
    return np.array([r for r in rows if r and len(r) == len(rows[-1])])


def _extremes(out: Path) -> dict:
    fh = _table(out / "fhhist.dat")
    res = {"fh_min_nm": float(np.min(fh[:, 1])) * 1e9 if fh.size else np.nan}
    if fh.shape[1] > 5:
        res["clear_min_nm"] = float(np.min(fh[:, 5])) * 1e9
    if fh.shape[1] > 2:
        res["pitch_min_urad"] = float(np.min(fh[:, 2])) * 1e6
        res["pitch_max_urad"] = float(np.max(fh[:, 2])) * 1e6
    ce = out / "cestatii.dat"
    if ce.exists():
        c = _table(ce)
        if c.size:
            change = np.nonzero(np.any(np.diff(c[:, 1::3], axis=0) != 0, axis=1))[0]
            res["first_status_change_s"] = float(c[change[0] + 1, 0]) if change.size else np.nan
    return res


def one(case: Path, switch: bool, steps: int) -> dict:
    prof = CORRECTED.with_(coupling_fixed_point=switch)
    model = build_model(read_case(case), prof)
    counter = {"n": 0}
    step = model.bearing.step

    def counted(*a, **k):
        counter["n"] += 1
        return step(*a, **k)

    model.bearing.step = counted
    made = []
    init = coupling_newton.NewtonCoupling.__init__

    def register(self, *a, **k):
        init(self, *a, **k)
        made.append(self)

    coupling_newton.NewtonCoupling.__init__ = register
    try:
        with tempfile.TemporaryDirectory() as tmp:
            stats = run_model(model, Path(tmp), max_steps=steps)
            ext = _extremes(Path(tmp))
    finally:
        coupling_newton.NewtonCoupling.__init__ = init
    n = stats["steps"]
    extra = {}
    if made:
        ns = made[-1].stats
        extra = {"stiffness_evaluations": ns["stiffness"], "fallbacks": ns["fallbacks"]}
    return {"steps": n, "solves": counter["n"], "cpu": stats["cpu"], "fine": stats["fine_steps"],
            **ext, **extra}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=str(DEFAULT_CASE))
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--dt", type=float, default=None)
    ap.add_argument("--newton-only", action="store_true")
    ap.add_argument("--skip-plain", action="store_true",
                    help="skip the Newton run without the predictor")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(a.case) if a.dt is None else _with_dt(Path(a.case), a.dt, Path(tmp))
        res = {}
        runs = (("newton, no predictor", False, False), ("newton", False, True))
        if a.skip_plain:
            runs = runs[1:]
        if not a.newton_only:
            runs = (("fixed point", True, True),) + runs
        for label, switch, predictor in runs:
            coupling_newton.PREDICTOR = predictor
            r = one(case, switch, a.steps)
            res[label] = r
            print(f"{label:20s} {r['steps']} steps ({r['fine']} fine sub-steps): "
                  f"{r['solves'] / r['steps']:.3f} air-bearing solves per step, "
                  f"{1e3 * r['cpu'] / r['steps']:.2f} ms CPU per step; "
                  + ", ".join(f"{k} {v:.6g}" for k, v in r.items()
                              if k not in ("steps", "solves", "cpu", "fine")))
    if a.newton_only:
        return 0
    f = res["fixed point"]
    for label in [k for k in ("newton, no predictor", "newton") if k in res]:
        nw = res[label]
        print(f"case {Path(a.case).name}, dt {a.dt or 'deck'}: {label} / fixed point: solves per "
              f"step {(nw['solves'] / nw['steps']) / (f['solves'] / f['steps']):.3f}, CPU per "
              f"step {(nw['cpu'] / nw['steps']) / (f['cpu'] / f['steps']):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
