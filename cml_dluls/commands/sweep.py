"""``cml-dluls sweep FILE [--workers N] [--scheduler ADDRESS] [--out STUDY]
[--keep-outputs all|none|failed] [--shared] [--quiet]`` and
``cml-dluls sweep --list-parameters DIR``.

Runs the design study of a study file (TOML, see :mod:`cml_dluls.studies.definition`)
on dask.distributed: by default a LocalCluster with one single-threaded worker
process per core; ``--scheduler`` uses a running cluster.  Writes ``STUDY/``
(default: the file's stem beside it): ``results.csv``, ``thresholds.csv`` (threshold
studies), ``runs/<id>/`` (outputs as ``--keep-outputs`` says) and ``study.log``.
Running the same command again runs only what is missing.

Exit status: 0 done (failed runs are rows with their status); 2 bad study file or
input (``error: FILE:LINE: message``); 130 interrupted (finished rows kept).
"""
from __future__ import annotations

import sys


def add_arguments(parser):
    parser.add_argument("file", nargs="?", metavar="FILE", help="study file (TOML)")
    parser.add_argument("--list-parameters", metavar="DIR", dest="list_parameters", default=None,
                        help="print every parameter a study of the run folder DIR may vary, with "
                             "its unit and current value, and exit")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the local cluster (default: one per core)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="address of a running dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--out", default=None, metavar="STUDY",
                        help="study folder (default: the study file's stem beside it)")
    parser.add_argument("--keep-outputs", dest="keep_outputs", choices=("all", "none", "failed"),
                        default="failed", help="which runs keep their legacy outputs in "
                                               "STUDY/runs/<id>/ (default: failed)")
    parser.add_argument("--shared", action="store_true",
                        help="STUDY is on a file system the workers see at the same path: they "
                             "write runs/<id>/ themselves instead of sending the outputs back")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def list_parameters(directory) -> int:
    from ..io.deck import find_deck, read_deck_file
    from ..studies.parameters import parameters_of
    path, dialect = find_deck(directory)
    deck = read_deck_file(path)
    params = parameters_of(deck)
    print(f"# parameters of {path} ({'v5.1' if dialect == '5.1' else '6.4'} deck)")
    width = max(len(n) for n in params)
    print(f"{'name':<{width}}  {'unit':<8}  {'value':>14}  meaning")
    for name, p in params.items():
        print(f"{name:<{width}}  {p.unit:<8}  {p.get(deck)!r:>14}  {p.doc}")
    return 0


def run(args) -> int:
    from ..errors import InputError
    if args.list_parameters is not None:
        if args.file is not None:
            raise InputError(None, None, "give either FILE or --list-parameters DIR", field="FILE")
        return list_parameters(args.list_parameters)
    if args.file is None:
        raise InputError(None, None, "the study FILE is missing (or use --list-parameters DIR)",
                         field="FILE")
    if args.workers is not None and args.workers < 1:
        raise InputError(None, None, f"--workers {args.workers} must be >= 1", field="--workers")
    from ..studies.driver import sweep
    df = sweep(args.file, workers=args.workers, scheduler=args.scheduler, out=args.out,
               keep_outputs=args.keep_outputs, shared=args.shared, progress=not args.quiet)
    folder = df.attrs["folder"]
    failed = int((df["status"] != "ok").sum()) if len(df) else 0
    if not args.quiet:
        print(f"done: {len(df)} runs ({failed} failed); results in {folder}", file=sys.stderr)
    return 0
