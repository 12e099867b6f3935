"""The ``cml-dluls`` command line (contract: ``docs/cli.md``).

Each command lives in its own module under :mod:`cml_dluls.commands` with two
functions, ``add_arguments(parser)`` and ``run(args) -> int``.  This module
only dispatches and turns exceptions into the documented exit statuses:
input errors print ``error: FILE:LINE: message`` and exit 2, numerical failures
exit 3, an interrupt exits 130; never a traceback for those.  An operating-system
error on a path (an output directory that cannot be created, a full disk) is an
input error of that path (exit 2).  Warnings of the run log print as
``warning: ...`` on stderr while a command runs.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import sys

from .errors import InputError, NotImplementedYet, NumericalError, printable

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


def _os_error_line(exc: OSError) -> str:
    """``PATH: reason`` of an operating-system error (the path as given)."""
    path = exc.filename if exc.filename is not None else "<file>"
    reason = exc.strerror or str(exc)
    if exc.filename2 is not None:
        return f"{printable(path)} -> {printable(exc.filename2)}: {reason}"
    return f"{printable(path)}: {reason}"


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = logging.StreamHandler(sys.stderr)
    handler.setLevel(logging.WARNING)
    handler.setFormatter(logging.Formatter("warning: %(message)s"))
    logger = logging.getLogger("cml_dluls")
    logger.addHandler(handler)
    try:
        return int(args._module.run(args) or 0)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NotImplementedYet as exc:
        print(f"error: not implemented yet: {printable(exc)}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"error: numerical failure: {printable(exc)}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"error: {_os_error_line(exc)}", file=sys.stderr)
        return 2
    finally:
        logger.removeHandler(handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
