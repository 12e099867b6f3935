"""Assembly and factorisation of the FE Reynolds Newton system on the time loop's TFC3
mesh: the array (numpy) element terms + sort-based global CSR matrix + free-node slicing
against the compiled element kernel summed directly into the CSC free-node matrix; the
SuperLU factorisation with its COLAMD ordering recomputed against stored per mesh; one
Newton solve and one time step for scale.

Run:  python benchmarks/bench_fe_assembly.py [--repeat 7] [--edge 0.005 --hmax 0.025]

Mesh: ``mesh_slider(geom, MeshOptions(edge_h=0.005, h_max=0.025))`` of TFC3 (the FE air
bearing's default mesh in the time loop); conditions of bench_fe_tfc3 (10 000 rpm, 27 mm,
skew 5.5 deg, FK table).  Assembly at the steady solution with the squeeze term of a
trapezoidal time step of 1e-7 s (sq = 2σ/dt, old PH the current one).  Times are the
minimum over ``--repeat`` calls (the machine is shared).  Printed: the times of both
paths, their ratio, and the largest differences of residual, Jacobian and solved P; then
the SuperLU factorisation with the COLAMD ordering computed each time and with the
ordering stored per mesh (``FEReynolds._factor_free``); then, old path (array assembly,
COLAMD each time) against new, one Newton solve of a time step and one time step as the
time loop takes it (``FEBearing.step`` and ``load_stiffness``: the Newton solve, six
residuals of the attitude derivative, one more Jacobian and factorisation).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_fe_tfc3 import setup  # noqa: E402
from bench_steady_fv import HM, XL  # noqa: E402

from cml_dluls.airbearing.fe import mesh as M  # noqa: E402
from cml_dluls.airbearing.fe.bearing_fe import FEBearing  # noqa: E402
from cml_dluls.airbearing.fe.reynolds import GAUSS_B  # noqa: E402
from cml_dluls.airbearing.fv.clearance import Attitude  # noqa: E402


class ArrayAssembly:
    """The array path: numpy element terms, global CSR by sorting the element entries
    (np.add.reduceat), free block by slicing J[f][:, f]."""

    def __init__(self, s):
        self.s = s
        tris, n = s.mesh.tris, s.n
        key = np.repeat(tris, 3, axis=1).ravel() * n + np.tile(tris, (1, 3)).ravel()
        self.order = np.argsort(key, kind="stable")
        ks = key[self.order]
        self.starts = np.concatenate([[0], np.nonzero(ks[1:] != ks[:-1])[0] + 1])
        uk = ks[self.starts]
        self.rows, self.cols = uk // n, uk % n

    def assemble(self, P, clr, sq=0.0, old_q=None, jac=True, extra=None):
        s = self.s
        Re, Je = s._element_terms_numpy(P, clr, sq, old_q, jac)
        R = np.bincount(s.mesh.tris.ravel(), weights=Re.ravel(), minlength=s.n)
        if extra is not None:
            R = R + extra
        if not jac:
            return R, None
        data = np.add.reduceat(Je.reshape(-1)[self.order], self.starts)
        return R, sp.csr_matrix((data, (self.rows, self.cols)), shape=(s.n, s.n))

    def assemble_free(self, P, clr, sq=0.0, old_q=None, extra=None):
        R, J = self.assemble(P, clr, sq, old_q, extra=extra)
        f = self.s.free
        return R, J[f][:, f].tocsc()


def best(fn, repeat):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        t.append(time.perf_counter() - t0)
    return min(t), out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--edge", type=float, default=0.005)
    ap.add_argument("--hmax", type=float, default=0.025)
    args = ap.parse_args()
    flow, cond, geom = setup()
    att = Attitude.from_physical(6.87e-9, 117.3e-6, -2.17e-6, XL, HM)
    mesh = M.mesh_slider(geom, M.MeshOptions(edge_h=args.edge, h_max=args.hmax))
    b = FEBearing(mesh, geom, cond, flow)
    s = b.solver
    ref = ArrayAssembly(s)
    print(f"mesh: {mesh.n_nodes} nodes, {mesh.n_elements} elements, {s.free.size} free")
    sol = b.solve(att)                                        # warm-up (JIT) + state
    P, clr = sol.p, sol.clearance
    sig = b.squeeze_number(cond.omega) / cond.omega
    sq = 2.0 * sig / 1e-7
    old_q = (P[mesh.tris] @ GAUSS_B.T) * clr.hq
    extra = s.assemble(P, clr, jac=False)[0]
    cases = [("steady", 0.0, None, None), ("time step", sq, old_q, extra)]
    print(f"{'case':>10} {'what':>14} {'numpy ms':>9} {'numba ms':>9} {'ratio':>6} "
          f"{'max rel diff':>12}")
    for name, q, old, ex in cases:
        ta, (Ra, Ja) = best(lambda: ref.assemble_free(P, clr, q, old, ex), args.repeat)
        tb, (Rb, Jb) = best(lambda: s._assemble_free(P, clr, q, old, ex), args.repeat)
        dj = abs(Ja - Jb).max() / abs(Ja).max()
        print(f"{name:>10} {'R + J_free':>14} {1e3 * ta:9.2f} {1e3 * tb:9.2f} {ta / tb:6.2f} "
              f"{dj:12.2e}")
        ta, (Ra, _) = best(lambda: ref.assemble(P, clr, q, old, False, ex), args.repeat)
        tb, (Rb, _) = best(lambda: s.assemble(P, clr, q, old, False, ex), args.repeat)
        dr = np.abs(Ra - Rb).max() / np.abs(Ra).max()
        print(f"{name:>10} {'R only':>14} {1e3 * ta:9.2f} {1e3 * tb:9.2f} {ta / tb:6.2f} "
              f"{dr:12.2e}")
        ta, _ = best(lambda: ref.assemble(P, clr, q, old, True, ex), args.repeat)
        tb, _ = best(lambda: s.assemble(P, clr, q, old, True, ex), args.repeat)
        print(f"{name:>10} {'R + J global':>14} {1e3 * ta:9.2f} {1e3 * tb:9.2f} "
              f"{ta / tb:6.2f}")
        tl, _ = best(lambda: spla.splu(Jb, permc_spec="COLAMD"), max(3, args.repeat // 2))
        s._factor_free(Jb)                                    # stores the ordering
        tn, _ = best(lambda: s._factor_free(Jb), max(3, args.repeat // 2))
        print(f"{name:>10} {'splu':>14} {1e3 * tl:9.2f} {1e3 * tn:9.2f} {tl / tn:6.2f}"
              "   (COLAMD each time / stored COLAMD ordering)")
    # one Newton solve of a time step from the previous level's P, and one time step as
    # the time loop takes it (FEBearing.step + its algorithmic stiffness), both paths
    att2 = Attitude(att.hmin * 0.98, att.hx0, att.hy)
    clr2 = b.clearance(att2)
    def colamd(A):
        return spla.splu(A, permc_spec="COLAMD").solve

    paths = (("numpy", (ref.assemble_free, ref.assemble, colamd)),
             ("numba", (s._assemble_free, s.assemble, s._factor_free)))
    out = {}
    for label, fns in paths:
        s._assemble_free, s.assemble, s._factor_free = fns
        t, (P2, st) = best(lambda: s.solve(clr2, P, sq=sq, old_q=old_q, extra=extra),
                           max(3, args.repeat // 2))

        def step():
            new = b.step(att2, 1e-7, sol, cond.omega)
            return new, b.load_stiffness(new)
        ts, (new, k) = best(step, max(3, args.repeat // 2))
        out[label] = (t, P2, st, ts, new.p, k)
        del s._assemble_free, s.assemble, s._factor_free      # back to the class methods
    (ta, Pa, sa, tsa, pa, ka), (tb, Pb, sb, tsb, pb, kb) = out["numpy"], out["numba"]
    print(f"solve (time step, hmin -2 %): numpy {1e3 * ta:.1f} ms ({sa.iterations} it), "
          f"numba {1e3 * tb:.1f} ms ({sb.iterations} it), ratio {ta / tb:.2f}, "
          f"max|dP| {np.abs(Pa - Pb).max():.2e}")
    print(f"step + step stiffness: numpy {1e3 * tsa:.1f} ms, numba {1e3 * tsb:.1f} ms, "
          f"ratio {tsa / tsb:.2f}, max|dP| {np.abs(pa - pb).max():.2e}, "
          f"max rel diff stiffness {np.abs(ka - kb).max() / np.abs(ka).max():.2e}")

if __name__ == "__main__":
    main()
