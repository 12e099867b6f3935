"""``cml-dluls fe-mesh [DIR] [--at steady|deck] [--from-run OUT --times T1,T2,...]
[--max-nodes N[,N...]] [--fe-mesh EDGE,HMAX|FILE] --save FILE`` (docs/cli.md).

Makes the FE air-bearing mesh of a run (``run --air-bearing fe --fe-mesh FILE``) that
resolves the film at the attitudes the run passes through: the deck's dense-edge mesh
(sizes of ``--fe-mesh``, or a mesh file to refine further) refined by the forward criterion
at each chosen attitude in turn, ``--at`` first, then the rows of ``OUT/fhhist.dat``
nearest to each of ``--times`` (e.g. the time of a run's minimum clearance), each stage up
to its node budget (:func:`cml_dluls.simulation.fe_mesh_adapt.adapt_fe_mesh`).  Prints the
attitude of each stage and one line per mesh solved (nodes, force, converged, held nodes),
and writes the mesh file (docs/file-formats.md §10).

Exit status: 0 written; 2 bad input (options, a missing or unreadable fhhist.dat, a time
outside the run, a save path that cannot be written); 3 the film does not converge on a
refined mesh.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import InputError

__all__ = ["add_arguments", "run"]


def _comma_values(text: str, convert, expected: str, check) -> tuple:
    """The comma-separated values of ``text``, each ``convert``-ed (a failure: "expected
    ``expected`` separated by commas") and passed to ``check(value, part)``, which returns an
    error message or None."""
    out = []
    for part in text.split(","):
        try:
            v = convert(part)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {expected} separated by commas, got "
                                             f"{part.strip()!r}") from None
        msg = check(v, part)
        if msg:
            raise argparse.ArgumentTypeError(msg)
        out.append(v)
    return tuple(out)


def _times(text: str) -> tuple:
    """--times T1,T2,...: finite numbers of seconds."""
    return _comma_values(text, float, "times in s",
                         lambda v, part: None if math.isfinite(v)
                         else f"not a finite time: {part.strip()!r}")


def _node_budgets(text: str) -> tuple:
    """--max-nodes N[,N...]: whole numbers >= 100."""
    return _comma_values(text, int, "whole node counts",
                         lambda v, part: None if v >= 100
                         else f"a node budget must be at least 100, got {v}")


def add_arguments(parser):
    from ..simulation.fe_mesh_adapt import DEFAULT_MAX_NODES
    from .run import add_fe_mesh_argument
    parser.add_argument("dir", nargs="?", default=".", help="run directory (default: .)")
    parser.add_argument("--at", choices=("steady", "deck"), default=None,
                        help="first stage: the deck's steady balance on the FE film (steady) "
                             "or the deck's initial attitude (deck)")
    parser.add_argument("--from-run", default=None, dest="from_run", metavar="OUT",
                        help="a run's output folder: its fhhist.dat gives the attitudes of "
                             "--times")
    parser.add_argument("--times", type=_times, default=None, metavar="T1,T2,...",
                        help="with --from-run: one stage at the fhhist.dat row nearest to each "
                             "time (s), in the order given")
    parser.add_argument("--max-nodes", type=_node_budgets, default=None, dest="max_nodes",
                        metavar="N[,N...]",
                        help=f"node budget of each stage (one value: every stage; several: one "
                             f"per stage in order; default {DEFAULT_MAX_NODES})")
    parser.add_argument("--profile", choices=("corrected", "legacy", "oracle-corrected"),
                        default="corrected",
                        help="numerics profile of the deck's model and steady balance "
                             "(default: corrected)")
    add_fe_mesh_argument(parser, start=True)
    parser.add_argument("--save", required=True, metavar="FILE",
                        help="the mesh file to write (.npz, docs/file-formats.md §10)")


def _stages(args, case):
    """The stages of the command line, in order (InputError on a bad combination)."""
    from ..io.tables import read_table
    from ..simulation.fe_mesh_adapt import (DEFAULT_MAX_NODES, MeshStage,
                                            attitude_from_fhhist_row, nearest_row)
    from ..units import HM
    if (args.from_run is None) != (args.times is None):
        given, missing = (("--from-run", "--times") if args.times is None
                          else ("--times", "--from-run"))
        raise InputError(given, None, f"{given} needs {missing}")
    wanted = []
    if args.at is not None:
        wanted.append(args.at)
    if args.from_run is not None:
        fh = Path(args.from_run) / "fhhist.dat"
        rows = read_table(fh, min_columns=4, drop_partial_last=True)
        xl = float(case.deck.problem.xl)
        for t in args.times:
            try:
                k = nearest_row(rows[:, 0], t)
            except ValueError as exc:
                raise InputError(fh, None, f"--times: {exc}", "--times") from None
            att = attitude_from_fhhist_row(rows[k], HM, xl)
            wanted.append((f"t = {rows[k, 0]:.6g} s, fhhist.dat line {k + 1}", att))
    if not wanted:
        raise InputError("--at", None, "nothing to adapt at: give --at steady|deck and/or "
                                       "--from-run OUT --times T1,...")
    budgets = args.max_nodes or (DEFAULT_MAX_NODES,)
    if len(budgets) == 1:
        budgets = budgets * len(wanted)
    if len(budgets) != len(wanted):
        raise InputError("--max-nodes", None, f"{len(budgets)} node budgets for {len(wanted)} "
                                              f"stages: give one value or one per stage")
    stages = []
    for w, n in zip(wanted, budgets):
        if isinstance(w, str):
            stages.append(MeshStage(w, n))
        else:
            stages.append(MeshStage(w[1], n, w[0]))
    return stages


def _check_save_path(text: str) -> Path:
    from ..io.fe_mesh_file import SUFFIX
    path = Path(text)
    if path.suffix != SUFFIX:
        raise InputError(path, None, f"--save: the mesh file's name must end with {SUFFIX}",
                         "--save")
    if path.is_dir():
        raise InputError(path, None, "--save: is a directory", "--save")
    if not path.parent.is_dir():
        raise InputError(path, None, f"--save: no folder {str(path.parent)!r}", "--save")
    return path


def run(args) -> int:
    from ..case import read_case
    from ..io.fe_mesh_file import write_fe_mesh
    from ..profiles import NumericsProfile
    from ..simulation.fe_mesh_adapt import adapt_fe_mesh
    from ..units import HM
    from .run import fe_mesh_options
    save = _check_save_path(args.save)
    start = fe_mesh_options(args.fe_mesh)
    case = read_case(args.dir)
    stages = _stages(args, case)
    xl = float(case.deck.problem.xl)
    number = {id(s): k for k, s in enumerate(stages, start=1)}

    def on_attitude(stage, att):
        print(f"stage {number[id(stage)]}/{len(stages)} ({stage.label}): FH {att.hmin * HM * 1e9:.4f}"
              f" nm, pitch {-att.hx0 * HM / xl * 1e6:.4f} urad, roll {-att.hy * HM / xl * 1e6:.4f}"
              f" urad; up to {stage.max_nodes} nodes", flush=True)

    def report(stage, step):
        s = step.solution
        print(f"  nodes {step.n_nodes:7d}  force {s.forces.f * 1e3:10.5f} mN  converged "
              f"{'yes' if s.stats.converged else 'no '}  pinned {s.stats.pinned:4d}  marked "
              f"{step.marked}", flush=True)

    made = adapt_fe_mesh(case, NumericsProfile.from_name(args.profile), stages,
                         mesh_options=start, report=report, on_attitude=on_attitude)
    m = made.mesh
    what = (f"from {args.fe_mesh}" if isinstance(args.fe_mesh, Path) else
            "from the dense-edge mesh" + (f" {args.fe_mesh[0]:g},{args.fe_mesh[1]:g}"
                                          if args.fe_mesh else ""))
    note = (f"fe-mesh {args.dir} {what} ({made.start.n_nodes} nodes), forward criterion at "
            + "; ".join(f"{r.stage.label} up to {r.stage.max_nodes}" for r in made.stages))
    write_fe_mesh(save, m.nodes, m.tris, m.lines, m.yl, note)
    print(f"wrote {save} ({m.n_nodes} nodes, {m.n_elements} elements; start mesh "
          f"{made.start.n_nodes} nodes)")
    return 0
