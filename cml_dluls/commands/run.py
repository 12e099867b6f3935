"""`cml-dluls run [DIR] [--profile corrected|legacy] [--air-bearing fv|fe]
[--fe-mesh EDGE,HMAX|FILE] [--tf S] [--out OUTDIR] [--quiet]` (docs/cli.md), plus
``--switch NAME=legacy|fixed`` (repeatable) to flip single numerics switches of the profile.

Exit status: 0 done; 2 input error (also an output directory or file that cannot be
written); 3 numerical failure (step, time and reason) or an output file that could not be
written mid-run (a full disk); 130 / 143 stopped by SIGINT / SIGTERM (every output file
ends with a complete row of the last completed step; stopped before the first step, the
output files are untouched).

A run whose numba kernels are not compiled yet (the first run after installing or
editing the package) says so on stderr first: compiling takes 1-3 minutes.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

#: modules whose compiled kernels every run of the finite-volume air bearing uses
_KERNEL_MODULES = ("airbearing/fv/discretisation.py", "airbearing/fv/solver_legacy.py")


def _final_time(text: str) -> float:
    """--tf: a finite number of seconds > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise argparse.ArgumentTypeError(f"must be a finite time > 0 s, got {text!r}")
    return v


def fe_mesh_sizes(text: str) -> tuple:
    """--fe-mesh EDGE,HMAX: the FE mesh's piece length on the rail edges and its largest
    element size (units of the slider length L), finite, > 0, EDGE <= HMAX."""
    parts = text.split(",")
    try:
        edge, hmax = (float(v) for v in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected EDGE,HMAX (two numbers) or a mesh file "
                                         f"(.npz), got {text!r}") from None
    if not all(math.isfinite(v) and v > 0.0 for v in (edge, hmax)) or edge > hmax:
        raise argparse.ArgumentTypeError(f"need 0 < EDGE <= HMAX (units of L), got {text!r}")
    if edge < 5e-4:
        raise argparse.ArgumentTypeError(f"EDGE below 5e-4 L makes millions of nodes, got {text!r}")
    return edge, hmax


def fe_mesh_value(text: str):
    """--fe-mesh EDGE,HMAX or FILE: a path that exists or ends with the mesh file's suffix
    is a mesh file (a :class:`~pathlib.Path`), anything else the two sizes."""
    from ..io.fe_mesh_file import SUFFIX
    if text.lower().endswith(SUFFIX) or Path(text).exists():
        return Path(text)
    return fe_mesh_sizes(text)


def fe_mesh_options(value):
    """What ``--fe-mesh`` passes as ``fe_mesh`` (None: the default mesh): the
    :class:`~cml_dluls.airbearing.fe.mesh.MeshOptions` of EDGE,HMAX, or the
    :class:`~cml_dluls.airbearing.fe.mesh.FEMesh` read from a mesh file
    (docs/file-formats.md §10)."""
    if value is None:
        return None
    if isinstance(value, Path):
        from ..airbearing.fe.mesh import FEMesh
        from ..io.fe_mesh_file import read_fe_mesh
        a = read_fe_mesh(value)
        return FEMesh(a.nodes, a.tris, a.lines, a.yl)
    from ..airbearing.fe.mesh import MeshOptions
    return MeshOptions(edge_h=value[0], h_max=value[1])


def add_fe_mesh_argument(parser, start: bool = False):
    what = ("the mesh refinement starts from: " if start else "--air-bearing fe: ")
    parser.add_argument("--fe-mesh", type=fe_mesh_value, default=None, dest="fe_mesh",
                        metavar="EDGE,HMAX|FILE",
                        help=what + "element size on the rail edges and largest element size "
                             "of the dense-edge FE mesh, units of the slider length (default "
                             "0.005,0.025), or a mesh file written by `cml-dluls fe-mesh` "
                             "(.npz)")


def kernel_cache_cold() -> bool:
    """True when numba has no up-to-date cache index for a kernel module every run uses."""
    root = Path(__file__).resolve().parent.parent
    cache_dir = os.environ.get("NUMBA_CACHE_DIR")
    for rel in _KERNEL_MODULES:
        src = root / rel
        pattern = f"{src.stem}.*.nbi"
        index = list(Path(cache_dir).rglob(pattern)) if cache_dir else \
            list((src.parent / "__pycache__").glob(pattern))
        try:
            stamp = src.stat().st_mtime
            if not any(f.stat().st_mtime >= stamp for f in index):
                return True
        except OSError:
            return True
    return False


def add_arguments(parser):
    parser.add_argument("dir", nargs="?", default=".", help="run directory (default: .)")
    parser.add_argument("--profile", choices=("corrected", "legacy", "oracle-corrected"),
                        default="corrected",
                        help="numerics profile (default: corrected; oracle-corrected = legacy "
                             "numerics with only the Newmark fix, the oracle's corrected build)")
    parser.add_argument("--switch", action="append", default=[], metavar="NAME=legacy|fixed",
                        help="flip one numerics switch of the profile (repeatable), e.g. "
                             "--switch shear_hardcoded=legacy; names in cml_dluls/profiles.py")
    parser.add_argument("--air-bearing", choices=("fv", "fe"), default="fv", dest="air_bearing",
                        help="air-bearing solver (default: fv)")
    add_fe_mesh_argument(parser)
    parser.add_argument("--tf", type=_final_time, default=None,
                        help="final time (s, finite, > 0), overrides the deck: round(tf/dt) steps")
    parser.add_argument("--out", default=None, help="output directory (default: DIR)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--solver", choices=("legacy", "newton"), default=None,
                        help="Reynolds solver of the time loop (default: the legacy iteration "
                             "for legacy and oracle-corrected, newton for corrected)")
    parser.add_argument("--disk-reaction", action="store_true", dest="disk_reaction",
                        help="apply the slider's air-bearing and contact reaction to the FE disk "
                             "(corrected profile only; default: one-way coupling as the legacy)")
    parser.add_argument("--start", choices=("deck", "steady"), default="deck",
                        help="initial state: the deck's attitude (default) or steady flight "
                             "(the deck's steady balance, suspension at rest)")
    parser.add_argument("--time-step", choices=("fixed", "adaptive"), default="fixed",
                        dest="time_step",
                        help="fixed: the deck's dt (default); adaptive: error-controlled steps "
                             "(corrected profile; outputs stay on the deck's time grid)")
    parser.add_argument("--tol", type=_final_time, default=None, metavar="TOL",
                        help="adaptive steps: tolerance of the scaled local error per step "
                             "(default 1e-3)")
    parser.add_argument("--dt-max", type=_final_time, default=None, dest="dt_max", metavar="S",
                        help="adaptive steps: largest step in s (default 16 x the deck's dt)")
    parser.add_argument("--output-dt", type=_final_time, default=None, dest="output_dt",
                        metavar="S", help="adaptive steps: output interval in s (default the "
                                          "deck's dt)")


def run(args) -> int:
    from ..errors import InputError
    from ..profiles import NumericsProfile
    from ..simulation.controller import OutputWriteError, run_case
    try:
        profile = NumericsProfile.from_name(args.profile).with_switches(args.switch)
    except ValueError as exc:
        raise InputError("--switch", None, str(exc)) from None
    fe_mesh = fe_mesh_options(args.fe_mesh)
    cold = kernel_cache_cold()
    if cold and not args.quiet:
        print("compiling numba kernels (first run only, 1-3 min)", file=sys.stderr, flush=True)
    try:
        res = run_case(args.dir, profile=profile, tf=args.tf, out=args.out,
                       air_bearing=args.air_bearing, quiet=args.quiet, solver=args.solver,
                       disk_reaction=args.disk_reaction, start=args.start,
                       time_step=args.time_step, tol=args.tol, dt_max=args.dt_max,
                       output_dt=args.output_dt, fe_mesh=fe_mesh)
    except OutputWriteError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    st = res.stats
    if not args.quiet:
        setup = f"set-up {st['setup']:.1f} s" + (" with kernel compilation" if cold else "")
        print(f"done: {st['steps']} steps to t = {st['t']:.9g} s ({st['fine_intervals']} "
              f"fine-stepped intervals) in {st['total']:.1f} s ({setup}, time loop "
              f"{st['wall']:.1f} s)", file=sys.stderr)
        if st.get("fe_nodes"):
            print(f"FE film: {st['fe_nodes']} nodes", file=sys.stderr)
        if st.get("fe_unconverged"):
            print(f"warning: {st['fe_unconverged']} FE film solves did not converge (the mesh does "
                  f"not resolve the film; refine it: a finer --fe-mesh or an adapted mesh)",
                  file=sys.stderr)
        if "accepted_steps" in st:
            print(f"adaptive steps: {st['accepted_steps']} accepted, {st['rejected_steps']} "
                  f"rejected (timestep.dat)", file=sys.stderr)
    return 0
