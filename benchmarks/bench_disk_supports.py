"""Shock on the disk supports: the shock-disk case with supp_opt 0 (fixed disk), 1 (hub
on its fluid bearings), 2 (+ housing), 3 (+ base plate), lumped support models of
cml_dluls.suspension_models.spindle.

Prints, per support level: the largest disk displacement under the slider (disk_atd.dat
w_trn), when it happens, the largest hub z motion at the disk clamp and disk-centre
in-plane motion (disk_intf.dat), the lowest minimum clearance (fhhist.dat), and the run's wall time.

Run: python benchmarks/bench_disk_supports.py [--tf 4e-5] [--out /tmp/supports]
     [--dt 1e-6 --width 2e-4 --amplitude 100 --direction 0,0,1]
"""
import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from cml_dluls.io.deck import read_dynluls_def, write_dynluls_def
from cml_dluls.io.support_files import write_support_files
from cml_dluls.io.tables import read_wrapped_table
from cml_dluls.suspension_models.spindle import apply_to_deck, spindle_model

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT.parent / "shared" / "oracle" / "shock-disk"


def make_case(dst: Path, level: int, dt=None, width=None, amplitude=None, sdir=None) -> Path:
    dst.mkdir(parents=True, exist_ok=True)
    for f in ("rail.dat", "susp_K.dat", "susp_M.dat", "susp_cords.dat"):
        shutil.copy(SRC / f, dst / f)
    deck = read_dynluls_def(SRC / "dynluls.def")
    if dt is not None:
        deck.problem.dt = dt
    if width is not None:
        deck.shock.T_sh = width
    if amplitude is not None:
        deck.shock.acc_amp = amplitude
    if sdir is not None:
        deck.shock.sx, deck.shock.sy, deck.shock.sz = sdir
    if level >= 1:
        m = spindle_model(level, deck.disk.ri_disk)
        apply_to_deck(deck, m)
        deck.support.data_opt_supp = 1
        write_support_files(dst, m.bodies)
    write_dynluls_def(deck, dst / "dynluls.def")
    return dst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tf", type=float, default=4e-5)
    ap.add_argument("--out", type=Path, default=Path("/tmp/bench-disk-supports"))
    ap.add_argument("--levels", default="0,1,2,3")
    ap.add_argument("--dt", type=float, default=None, help="coarse step (s); default the deck's")
    ap.add_argument("--width", type=float, default=None, help="half-sine duration (s)")
    ap.add_argument("--amplitude", type=float, default=None, help="shock amplitude (G)")
    ap.add_argument("--direction", default=None, help="shock direction sx,sy,sz")
    a = ap.parse_args()
    rows = []
    for level in [int(v) for v in a.levels.split(",")]:
        sdir = None if a.direction is None else [float(v) for v in a.direction.split(",")]
        case = make_case(a.out / f"case{level}", level, a.dt, a.width, a.amplitude, sdir)
        out = a.out / f"out{level}"
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-m", "cml_dluls", "run", str(case), "--tf", str(a.tf),
                            "--quiet", "--out", str(out)], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if r.returncode:
            print(f"supp_opt {level}: exit {r.returncode}\n{r.stderr[-1500:]}")
            continue
        atd = np.loadtxt(out / "disk_atd.dat")
        k = int(np.argmax(np.abs(atd[:, 2])))
        fh_min = float(np.min(np.loadtxt(out / "fhhist.dat")[:, 5]))   # minimum clearance
        hub_z = centre = 0.0
        if (out / "disk_intf.dat").is_file():
            intf = read_wrapped_table(out / "disk_intf.dat", 100)
            xyz = intf[:, 1:].reshape(intf.shape[0], -1, 3)
            hub_z = float(np.abs(xyz[:, :, 2].mean(axis=1)).max())
            centre = float(np.hypot(xyz[:, :, 0].mean(axis=1), xyz[:, :, 1].mean(axis=1)).max())
        rows.append((level, abs(atd[k, 2]), atd[k, 0], hub_z, centre, fh_min, wall))
    print(f"{'supp_opt':>8} {'max|w| slider (nm)':>19} {'at t (us)':>10} {'max hub z (nm)':>15} "
          f"{'max centre (nm)':>16} {'min clr (nm)':>12} {'wall (s)':>9}")
    for level, w, t, hz, c, fh, wall in rows:
        print(f"{level:8d} {w * 1e9:19.3f} {t * 1e6:10.2f} {hz * 1e9:15.3f} {c * 1e9:16.4f} "
              f"{fh * 1e9:12.3f} {wall:9.1f}")


if __name__ == "__main__":
    main()
