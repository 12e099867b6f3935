"""Issue 9 acceptance 5: free vibration of TFC3 on the FE air bearing (section 5.4) from a
perturbed steady state, against the linearised air-bearing/suspension model.

Run:  python benchmarks/bench_fe_vibration.py [--dofs heave pitch roll] [--edge 0.0075]

Slider: 0.85 x 0.70 x 0.23 mm AlTiC (4250 kg/m^3), rigid, pivot at the centre; load 0.8 g
at x = L/2 + 63 um with the pitch torque 0.32 uN m of run.dat, plus pitch and roll
springs of 1e-6 N m/rad (a typical gimbal) about the steady angles.  For each DOF the
others are held at the steady state (single-mode responses); the steady attitude comes
from the FE inverse problem on the same mesh.  Time step: 1/40 of the linearised period;
the response frequency is the mean spacing of upward zero crossings over ~3 periods,
compared with the imaginary part of the linearised slider eigenvalue (section 5.3.10:
stiffness, squeeze damping and film dynamics, eigenvalues by shift-invert Arnoldi around
0.5..3 times the quasi-static estimate; the slider mode is the least damped one found).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fe_tfc3 import F0, TP, XC, setup  # noqa: E402
from bench_steady_fv import HM, XL  # noqa: E402

from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fe.inverse import solve_attitude_newton  # noqa: E402
from cml_dluls.airbearing.fe.transient import (RigidSlider, dominant_frequency,  # noqa: E402
                                               linear_modes, simulate)
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402

DOF = {"heave": 0, "pitch": 1, "roll": 2}
PERTURB = {"heave": 0.02, "pitch": 0.05, "roll": 0.05}     # h_m units / slopes


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dofs", nargs="+", default=["heave", "pitch", "roll"], choices=list(DOF))
    ap.add_argument("--edge", type=float, default=0.0075)
    ap.add_argument("--periods", type=float, default=3.0)
    args = ap.parse_args()
    flow, cond, geom = setup()
    mesh = M.mesh_slider(geom, M.MeshOptions(edge_h=args.edge, h_max=0.05))
    b = FEBearing(mesh, geom, cond, flow)
    rho, L, W, T = 4250.0, XL, 0.7e-3, 0.23e-3
    m = rho * L * W * T
    ip = m * (L * L + T * T) / 12.0
    ir = m * (W * W + T * T) / 12.0
    k = 1.0e-6
    base = RigidSlider(mass=m, ip=ip, ir=ir, xg=0.5, f0=F0, xc=XC, pitch_torque=TP)
    # steady state with the springs at rest at the steady angles: solve without springs
    start = Attitude.from_physical(7.0e-9, 120e-6, 0.0, XL, HM)
    r = solve_attitude_newton(b, base.target(), start)
    th0 = r.theta
    psa, rsa = -th0[1] * HM / XL, -th0[2] * HM / XL
    print(f"mesh {mesh.n_nodes} nodes; steady FH {th0[0] * 10:.4f} nm, pitch {psa * 1e6:.3f} urad,"
          f" roll {rsa * 1e6:.3f} urad; slider mass {m * 1e6:.3f} mg")
    print(f"{'dof':>6} {'quasi-static kHz':>17} {'linearised kHz':>15} {'zeta':>8} "
          f"{'simulated kHz':>14} {'error %':>8} {'s':>6}")
    worst = 0.0
    for name in args.dofs:
        j = DOF[name]
        dofs = tuple(i == j for i in range(3))
        sl = RigidSlider(mass=m, ip=ip, ir=ir, xg=0.5, f0=F0, xc=XC, kp=k, kr=k, psa=psa,
                         rsa=rsa, pitch_torque=TP, dofs=dofs)
        t = time.perf_counter()
        # eigenvalues around 0.5..3 x the quasi-static estimate; the slider mode is the
        # least damped one (the others are the film's own modes, zeta ~ 0.4, a ladder
        # that the quasi-static estimate may fall into: the pitch case)
        _, w_qs, _ = linear_modes(b, sl, r.solution, cond.omega)
        _, _, found = linear_modes(b, sl, r.solution, cond.omega, k=6,
                                   shifts=w_qs[0] * np.array([0.5, 0.75, 1.5, 2.0, 3.0]))
        lam = found[np.argmin(-found.real / np.abs(found))]
        f_lin = lam.imag / (2 * np.pi)
        zeta = -lam.real / abs(lam)
        dt = 1.0 / f_lin / 40.0
        x0 = th0.copy()
        x0[j] += PERTURB[name]
        tr = simulate(b, sl, r.solution, x0, dt, int(args.periods * 40), cond.omega)
        f_sim = dominant_frequency(tr.t, tr.theta[:, j])
        err = 100 * (f_sim / f_lin - 1)
        worst = max(worst, abs(err))
        print(f"{name:>6} {w_qs[0] / 2e3 / np.pi:17.2f} {f_lin / 1e3:15.2f} {zeta:8.4f} "
              f"{f_sim / 1e3:14.2f} {err:8.2f} {time.perf_counter() - t:6.0f}", flush=True)
    print(f"largest frequency error {worst:.2f} % -> {'PASS' if worst < 5 else 'FAIL'} (< 5 %)")


if __name__ == "__main__":
    main()
