"""The ``cml-dluls`` command line (contract: ``docs/cli.md``).

Each command lives in its own module under :mod:`cml_dluls.commands` with two
functions, ``add_arguments(parser)`` and ``run(args) -> int``.  This module
only dispatches and turns exceptions into the documented exit statuses:
input errors print ``error: FILE:LINE: message`` and exit 2, numerical failures
exit 3, an interrupt exits 130; never a traceback for those.
"""
from __future__ import annotations

import argparse
import importlib
import sys

from .errors import InputError, NotImplementedYet, NumericalError

COMMANDS = {
    "run": "run a dynamic simulation in a run directory",
    "steady": "solve the steady flying attitude directly",
    "geometry": "sample the slider recess from rail.dat on a grid",
    "validate": "read and check every input file of a run directory",
    "compare": "compare legacy-format output files with a reference",
    "convert": "convert between dynamics.def (v5.1) and dynluls.def (6.4)",
    "plot": "draw the legacy post-processing figures",
    "fileproc": "convert ANSYS substructure dumps into suspension files",
    "hga": "build a parametric head-gimbal-assembly model",
    "cache": "show or clear the compiled numba kernel cache",
    "sweep": "run a design study (many runs over parameters) on dask.distributed",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cml-dluls",
        description="CML Dynamic Load/Unload/Shock simulator (Python port of v5.1)")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"cml-dluls {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, help_text in COMMANDS.items():
        mod = importlib.import_module(f".commands.{name}", __package__)
        p = sub.add_parser(name, help=help_text, description=help_text)
        mod.add_arguments(p)
        p.set_defaults(_module=mod)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._module.run(args) or 0)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NotImplementedYet as exc:
        print(f"error: not implemented yet: {exc}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"error: numerical failure: {exc}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
