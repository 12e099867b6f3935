"""Benchmark: steady FV air-bearing solves of the TFC3 slider on CML Air's 193 x 193 grid.

Run:  python benchmarks/bench_steady_fv.py [--repeat N]

What is measured (all in one run, same machine load):

1. geometry sampling (node recesses + face recesses of the 20-sample rule) on the grid;
2. one steady Reynolds solve from ambient pressure at CML Air's converged attitude with
   the ``legacy`` solver (ADI + block correction + additive-correction multigrid, legacy
   counts) and with the ``newton`` solver (Newton + SuperLU); the ratio is printed;
3. transient calls (``reyneq(0)``, two per step as the coupling loop makes them) over a
   1 nm / 10 kHz z oscillation with each solver;
4. a whole steady attitude solve (load 0.8 g, pitch torque 0.32 uN m about the load
   point, zero roll torque; Newton on (hmin, hx0, hy) with a forward-difference Jacobian,
   every Reynolds solve warm-started) with each solver.  This is a stand-in for the
   ``steady`` command (``cml_dluls.api.steady``) to compare with CML Air's
   12.9 s quick4 time for the same case (target: under half, 6.45 s, on this 2-core
   machine).

4. the ``steady`` command itself (``cml_dluls.steady``, issue 3: CML Air's problem from
   the shipped run.dat, adapted 193 x 193 grid; and the uniform-193 variant), compared
   with CML Air's 12.9 s and with the legacy-solver whole solve of item 3 measured in
   the same run (``--steady-command-only`` runs item 4 alone).

The 193-point CML grid is 16n+1; as the legacy does for old grids (§5.1 / §16 item 20,
``ioldgrid = 1``) a mid-point is inserted before the last node (194 = 16n+2) and the
force integration skips it (``igp1``).  Air: CML Air's standard atmosphere at 25 C.
"""
from __future__ import annotations

import argparse
import math
import os
import time
from pathlib import Path

import numpy as np

from cml_dluls.airbearing.bearing import BearingConditions
from cml_dluls.airbearing.flow_factors import FlowModel
from cml_dluls.airbearing.fv.bearing_fv import FVAirBearing
from cml_dluls.airbearing.fv.clearance import Attitude
from cml_dluls.airbearing.fv.reynolds import ReynoldsSettings
from cml_dluls.geometry.grid import old_grid
from cml_dluls.geometry.rails import prepare_geometry
from cml_dluls.geometry.recess import face_recesses, node_recess
from cml_dluls.io.rail import read_rail
from cml_dluls.profiles import LEGACY

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
CASE = SHARED / "data" / "sliders" / "tfc-TFC3"
CMLAIR_SECONDS = 12.947          # console.log: "quick4 time : 12947" (ms)
HM = 1.0e-8
XL = 8.5e-4
YL = 7.0e-4 / 8.5e-4


def standard_air(temp_c=25.0):
    """CML Air's use_standard_air at altitude 0 (cmlair-vs-lulshock.md item 10)."""
    t = temp_c + 273.15
    p0 = 101325.0
    mu = 1.458e-6 * t ** 1.5 / (t + float(np.float32(110.4)))
    lam = 8.31432 * t / (math.sqrt(2.0) * math.pi * (3.65e-10) ** 2 * 6.02213e23 * p0)
    return p0, lam, mu


def load_grid():
    xs = np.array(CASE.joinpath("cmlair", "x.dat").read_text().split(), dtype=float)
    ys = np.array(CASE.joinpath("cmlair", "y.dat").read_text().split(), dtype=float)
    g = old_grid(xs, ys, xs.size, ys.size, LEGACY)
    return g


def make_bearing(g, hxy, faces, solver, cond, flow):
    settings = ReynoldsSettings(flow, idisc=1, akmax=1e-6, solver=solver, profile=LEGACY)
    return FVAirBearing(g.x, g.y, hxy, faces, cond, settings, igp1=bool(g.igp1))


def attitude_search(ab, start, f0, tp, xc, iters=20, tol=1e-4):
    """Quasi-Newton on (hmin, hx0, hy): force f0 (N), pitch torque tp about x = xc, zero
    roll torque.  Forward-difference Jacobian (steps 0.05) once, Broyden rank-1 updates
    after that (re-formed when a step does not reduce the error), as CML Air does."""
    def resid(state):
        f = state.forces
        return np.array([(f.f - f0) / f0,
                         (f.f * (f.xf - xc) * XL - tp) / (f0 * XL),
                         f.f * f.yf * XL / (f0 * XL)])

    def fd_jacobian(att, st, r):
        jac = np.empty((3, 3))
        for k in range(3):
            a = att.copy()
            a[k] += 0.05
            jac[:, k] = (resid(ab.solve_steady(Attitude(*a), st.p)) - r) / 0.05
        return jac

    att = np.array([start.hmin, start.hx0, start.hy])
    st = ab.solve_steady(start)
    r = resid(st)
    jac = fd_jacobian(att, st, r)
    nsolve = 4
    for _ in range(iters):
        if np.abs(r).sum() < tol:
            break
        step = -np.linalg.solve(jac, r)
        new_att = att + step
        new_st = ab.solve_steady(Attitude(*new_att), st.p)
        nsolve += 1
        new_r = resid(new_st)
        if np.abs(new_r).sum() < np.abs(r).sum():
            jac = jac + np.outer(new_r - r - jac @ step, step) / (step @ step)
            att, st, r = new_att, new_st, new_r
        else:
            jac = fd_jacobian(att, st, r)
            nsolve += 3
    return st, att, nsolve, np.abs(r).sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--steady-command-only", action="store_true",
                    help="only section 4 (cml_dluls.steady), without the in-run reference")
    args = ap.parse_args()
    if args.steady_command_only:
        bench_steady_command()
        return

    p0, lam, mu = standard_air()
    flow = FlowModel.from_mean_free_path(5, lam, HM)
    cond = BearingConditions(omega=2 * math.pi * 10000 / 60, ra=0.027,
                             ske=-5.5 * math.pi / 180, xg=0.5, yl=YL, xl=XL, amu=mu, p0=p0,
                             hm=HM)
    g = load_grid()
    geom = prepare_geometry(read_rail(CASE / "rail.dat"), xl=XL, yl=YL, profile=LEGACY)
    node_recess(geom, g.x[:3], g.y[:3])                   # compile
    t = time.perf_counter()
    c = time.process_time()
    hxy = node_recess(geom, g.x, g.y)
    faces = face_recesses(geom, g.x, g.y)
    t_geom = time.perf_counter() - t
    c_geom = time.process_time() - c
    print(f"grid {g.nx} x {g.ny} (CML Air 193 x 193 + inserted mid-point), "
          f"geometry sampling {t_geom:.3f} s wall, {c_geom:.3f} s CPU")

    att = Attitude.from_physical(6.8717950e-9, 117.28074e-6, -2.1747707e-6, XL, HM)
    bearings = {s: make_bearing(g, hxy, faces, s, cond, flow) for s in ("legacy", "newton")}
    for ab in bearings.values():                           # JIT warm-up on a tiny call
        ab.solve_steady(att)
    times = {}
    cpu = {}
    states = {}
    for _ in range(args.repeat):
        for s, ab in bearings.items():
            t = time.perf_counter()
            c = time.process_time()
            states[s] = ab.solve_steady(att)
            times.setdefault(s, []).append(time.perf_counter() - t)
            cpu.setdefault(s, []).append(time.process_time() - c)
    for s in bearings:
        st = states[s]
        f = st.forces
        print(f"steady solve [{s:6s}] {min(times[s]):7.3f} s wall {min(cpu[s]):7.3f} s CPU  residual {st.residual:.2e}  "
              f"iterations {st.iterations:3d}  F = {f.f / 9.81e-3:.5f} g  "
              f"F+ = {f.fp * 1e3:.5f} g  F- = {f.fn * 1e3:.5f} g  xf = {f.xf:.6f}")
    ratio = min(times["newton"]) / min(times["legacy"])
    ratio_c = min(cpu["newton"]) / min(cpu["legacy"])
    print(f"ratio newton / legacy (steady from ambient): {ratio:.2f} wall, {ratio_c:.2f} CPU")
    dp = np.abs(states["newton"].p - states["legacy"].p).max()
    print(f"max |P_newton - P_legacy| = {dp:.2e} (legacy stops at R < akmax = 1e-6)")

    # transient calls (time loop): 1 nm z oscillation at 10 kHz, dt = 1 us, 2 calls per step
    for s, ab in bearings.items():
        prev = states[s]
        c = time.process_time()
        t = time.perf_counter()
        ncall = 0
        for n in range(1, 11):
            z = 0.1 * math.sin(2 * math.pi * 1e4 * n * 1e-6)
            a = Attitude(att.hmin + z, att.hx0, att.hy)
            cur = ab.step(a, 1e-6, prev)
            cur = ab.step(a, 1e-6, prev, cur.p)
            ncall += 2
            prev = cur
        print(f"transient reyneq(0) call [{s:6s}] {(time.perf_counter() - t) / ncall * 1e3:7.1f} ms"
              f" wall {(time.process_time() - c) / ncall * 1e3:7.1f} ms CPU per call")

    f0 = 0.8e-3 * 9.81
    xc = 0.5 + 6.3e-5 / XL
    start = Attitude.from_physical(7.0e-9, 120e-6, 0.0, XL, HM)
    whole = {}
    whole_c = {}
    for s, ab in bearings.items():
        t = time.perf_counter()
        c = time.process_time()
        st, a, n, err = attitude_search(ab, start, f0, 0.32e-6, xc)
        whole[s] = time.perf_counter() - t + t_geom
        whole_c[s] = time.process_time() - c + c_geom
        print(f"whole steady solve [{s:6s}] {whole[s]:7.3f} s wall {whole_c[s]:7.3f} s CPU "
              f"({n} Reynolds solves, "
              f"error {err:.1e}): FH {a[0] * HM * 1e9:.4f} nm, pitch "
              f"{-a[1] * HM / XL * 1e6:.3f} urad, roll {-a[2] * HM / XL * 1e6:.3f} urad")
    best = min(whole.values())
    best_c = min(whole_c.values())
    print(f"CML Air quick4 on this case: {CMLAIR_SECONDS:.1f} s; target < {CMLAIR_SECONDS / 2:.2f} s;"
          f" best here {best:.2f} s wall ({'PASS' if best < CMLAIR_SECONDS / 2 else 'FAIL'}),"
          f" {best_c:.2f} s CPU ({'PASS' if best_c < CMLAIR_SECONDS / 2 else 'FAIL'})")
    print(f"ratio newton / legacy (whole steady solve): {whole['newton'] / whole['legacy']:.2f}"
          f" wall, {whole_c['newton'] / whole_c['legacy']:.2f} CPU")
    print(f"machine load average: {os.getloadavg()[0]:.1f} (2 cores; wall times scale with it)")
    bench_steady_command(whole, whole_c)


def bench_steady_command(whole=None, whole_c=None):
    """Section 4 (issue 3): the real ``steady`` path, ``cml_dluls.steady`` on TFC3.

    The shipped run.dat (CML Air's problem: standard air, its discretisation, its
    193 x 193 grid adapted twice: three grids, face sampling on each) and the
    ``uniform-193`` variant (one fixed grid).  The in-run reference is the
    legacy-solver whole attitude solve of section 3 (same machine load).
    """
    import cml_dluls
    cml_dluls.steady(CASE, nx=33, ny=33, uniform=True)          # JIT warm-up / cache load
    runs = {}
    for name, kwargs in (("shipped run.dat (193 adaptive)", {}),
                         ("uniform 193 (iadpt = 0 variant)", {"uniform": True})):
        t = time.perf_counter()
        c = time.process_time()
        st = cml_dluls.steady(CASE, **kwargs)
        runs[name] = (time.perf_counter() - t, time.process_time() - c)
        print(f"steady command [{name}] {runs[name][0]:7.3f} s wall {runs[name][1]:7.3f} s CPU: "
              f"FH {st.fh_tec_m * 1e9:.4f} nm, pitch {st.pitch_rad * 1e6:.3f} urad, "
              f"roll {st.roll_rad * 1e6:.3f} urad, {st.iterations} iterations")
    w, cpu = runs["shipped run.dat (193 adaptive)"]
    print(f"steady command vs CML Air quick4 {CMLAIR_SECONDS:.1f} s: {w / CMLAIR_SECONDS:.2f} wall, "
          f"{cpu / CMLAIR_SECONDS:.2f} CPU (target < 0.5: "
          f"{'PASS' if w < CMLAIR_SECONDS / 2 else 'FAIL'} wall, "
          f"{'PASS' if cpu < CMLAIR_SECONDS / 2 else 'FAIL'} CPU)")
    if whole:
        print(f"ratio steady command / legacy-solver whole steady solve of item 3 (same run; "
              f"item 3 is one imported grid): {w / whole['legacy']:.3f} wall, "
              f"{cpu / whole_c['legacy']:.3f} CPU")
    # in-run reference for the search itself: the same CML Air problem (uniform 193) solved
    # by the CML Air-style nested quasi-Newton (Reynolds solve per attitude evaluation,
    # forward-difference Jacobian, Broyden) vs the coupled Newton of the steady command
    from cml_dluls.airbearing.cmlair.problem import cmlair_problem
    from cml_dluls.airbearing.cmlair.steady import solve_attitude, solve_attitude_nested
    from cml_dluls.io.rundat import read_run_dat
    rail = read_rail(CASE / "rail.dat")
    run = read_run_dat(CASE / "run.dat")
    t = time.perf_counter()
    c = time.process_time()
    prob = cmlair_problem(rail, run, uniform=True)
    setup = (time.perf_counter() - t, time.process_time() - c)
    res = {}
    for name, fn in (("nested", solve_attitude_nested), ("coupled", solve_attitude)):
        prob.solver.lu = None
        t = time.perf_counter()
        c = time.process_time()
        sol = fn(prob)
        res[name] = (time.perf_counter() - t + setup[0], time.process_time() - c + setup[1])
        print(f"uniform 193 whole solve [{name:7s}] {res[name][0]:7.3f} s wall "
              f"{res[name][1]:7.3f} s CPU (setup {setup[0]:.2f} s): hmin {sol.theta[0]:.6f}, "
              f"hx0 {sol.theta[1]:.5f}, hy {sol.theta[2]:.5f}, error {sol.error:.1e}")
    print(f"ratio coupled / nested (same run, same problem): "
          f"{res['coupled'][0] / res['nested'][0]:.2f} wall, "
          f"{res['coupled'][1] / res['nested'][1]:.2f} CPU")
    print(f"machine load average: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
