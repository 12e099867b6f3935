"""`cml-dluls fileproc NNN [--dir DIR]` (``docs/cli.md``, ``docs/file-formats.md`` §8).

Converts ``SuperNNN.txt`` + ``coordsNNN.txt`` (ANSYS substructure printout and
NLIST listing) into ``mass.txt``, ``stiffness.txt`` and ``coords.txt``;
``--format hbmat|mtx|dmig|abaqus`` reads the other documented exports.  The
outputs are replaced only when every file was produced.
"""
from __future__ import annotations

import sys

from ..suspension_models.fileproc import FORMATS, fileproc


def add_arguments(parser):
    parser.add_argument("nnn", nargs="?", default=None,
                        help="file tag NNN of SuperNNN.txt / coordsNNN.txt (required for --format ansys)")
    parser.add_argument("--dir", default=".", help="directory holding the input files (default .)")
    parser.add_argument("--out", default=None, help="directory for the outputs (default: --dir)")
    parser.add_argument("--format", default="ansys", choices=FORMATS,
                        help="input kind: ansys printout (default), hbmat (Harwell-Boeing + mapping), "
                             "mtx (Matrix Market + dofmap.txt), dmig (NASTRAN punch), abaqus (matrix input)")
    parser.add_argument("--names", default="v51", choices=("v51", "v64", "both"),
                        help="output names: v51 mass.txt/stiffness.txt/coords.txt (default), "
                             "v64 susp_M.dat/susp_K.dat/susp_cords.dat, or both")
    parser.add_argument("--stiffness", help="stiffness matrix file (other formats; default by name)")
    parser.add_argument("--mass", help="mass matrix file (other formats; default by name)")
    parser.add_argument("--dofmap", help="DOF map file: 'row node label' lines (hbmat, mtx)")
    parser.add_argument("--nodes", help="node coordinates: NLIST listing, nodes.csv or GRID entries")
    parser.add_argument("--symmetrize", action="store_true",
                        help="average A and A^T when a matrix is not symmetric (default: error)")
    parser.add_argument("--allow-rotated", action="store_true",
                        help="only warn about master nodes in a rotated nodal system (default: error)")
    parser.add_argument("--no-definiteness-check", action="store_true",
                        help="only warn when K or M is not positive definite (default: error)")
    parser.add_argument("--write-dofmap", action="store_true",
                        help="also write the row -> node/label/type table as dofmap.txt")
    parser.add_argument("--quiet", action="store_true",
                        help="print nothing on success (warnings still go to stderr)")


def run(args) -> int:
    res = fileproc(args.dir, args.nnn, args.format, outdir=args.out, names=args.names,
                   stiffness=args.stiffness, mass=args.mass, dofmap=args.dofmap, nodes=args.nodes,
                   symmetrize=args.symmetrize, allow_rotated=args.allow_rotated,
                   check_definite=not args.no_definiteness_check, write_dofmap=args.write_dofmap)
    for w in res.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.quiet:
        return 0
    for note in res.notes:
        print(f"note: {note}", file=sys.stderr)
    n = res.susp.n
    nodes = len({d.node for d in res.dofs})
    print(f"fileproc: {n} DOFs on {nodes} nodes; set the suspension size (suspsz / i_suspsize) to {n}")
    print(res.table())
    print("wrote " + ", ".join(str(p) for p in res.written))
    return 0
