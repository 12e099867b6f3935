"""The ``cml-dluls`` command line (contract: ``docs/cli.md``).

Each command lives in its own module under :mod:`cml_dluls.commands` with two
functions, ``add_arguments(parser)`` and ``run(args) -> int``.  This module
only dispatches (importing the module of the command named on the command line,
no other) and turns exceptions into the documented exit statuses:
input errors print ``error: FILE:LINE: message`` and exit 2 (a bad command
line too, as ``error: PROG: argument ...``), numerical failures exit 3,
SIGINT exits 130 and SIGTERM 143 (128 + the signal number) with one line saying
where the command stopped; never a traceback for those.  An operating-system
error on a path (an output directory that cannot be created, a full disk) is an
input error of that path (exit 2).  Warnings of the run log print as
``warning: ...`` on stderr while a command runs.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import signal
import sys
import threading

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
    "fe-mesh": "adapt the FE air-bearing mesh of a deck at chosen attitudes and save it",
    "sweep": "run a design study (many runs over parameters) on dask.distributed",
}


class _Parser(argparse.ArgumentParser):
    """Command-line errors as one ``error: ...`` line (exit 2)."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


class _Interrupted(KeyboardInterrupt):
    """A signal outside the time loop (the loop handles its own): SIGTERM during set-up,
    or a signal that arrived while a library was being imported or initialised and that the
    library turned into its own error (numpy, for one, into an ImportError); reported as the
    signal it was."""

    def __init__(self, signum: int):
        super().__init__("stopped during set-up; the output files were not touched")
        self.signum = signum


def _signal_handler(received: list):
    """SIGINT/SIGTERM handler of the command line: notes the signal in ``received`` and
    raises (KeyboardInterrupt for SIGINT, _Interrupted for SIGTERM)."""
    def on_signal(signum, frame):
        received.append(signum)
        if signum == signal.SIGTERM:
            raise _Interrupted(signum)
        raise KeyboardInterrupt
    return on_signal


def build_parser(commands=None) -> argparse.ArgumentParser:
    """The command-line parser.  ``commands``: the names of :data:`COMMANDS` whose modules
    are imported and whose options are added (the others are listed without options);
    ``None``: every command's."""
    parser = _Parser(
        prog="cml-dluls",
        description="CML Dynamic Load/Unload/Shock simulator (Python port of v5.1)")
    from . import __version__
    parser.add_argument("--version", action="version", version=f"cml-dluls {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        if commands is None or name in commands:
            mod = importlib.import_module(f".commands.{name.replace('-', '_')}", __package__)
            mod.add_arguments(p)
            p.set_defaults(_module=mod)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command named on the command line: its first word that is not an option."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in COMMANDS else None
    return None


def _os_error_line(exc: OSError) -> str:
    """``PATH: reason`` of an operating-system error (the path as given)."""
    path = exc.filename if exc.filename is not None else "<file>"
    reason = exc.strerror or str(exc)
    if exc.filename2 is not None:
        return f"{printable(path)} -> {printable(exc.filename2)}: {reason}"
    return f"{printable(path)}: {reason}"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command_of(argv)
    parser = build_parser(() if command is None else (command,))
    args = parser.parse_args(argv)
    handler = logging.StreamHandler(sys.stderr)
    handler.setLevel(logging.WARNING)
    handler.setFormatter(logging.Formatter("warning: %(message)s"))
    logger = logging.getLogger("cml_dluls")
    logger.addHandler(handler)
    main_thread = threading.current_thread() is threading.main_thread()
    received: list = []
    old = {}
    if main_thread:
        on_signal = _signal_handler(received)
        old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        try:
            return int(args._module.run(args) or 0)
        except KeyboardInterrupt:
            raise
        except Exception as exc:
            if received:
                raise _Interrupted(received[0]) from exc
            raise
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NotImplementedYet as exc:
        print(f"error: not implemented yet: {printable(exc)}", file=sys.stderr)
        return 2
    except NumericalError as exc:
        print(f"error: numerical failure: {printable(exc)}", file=sys.stderr)
        return 3
    except KeyboardInterrupt as exc:
        signum = int(getattr(exc, "signum", signal.SIGINT))
        what = "terminated (SIGTERM)" if signum == signal.SIGTERM else "interrupted"
        detail = printable(str(exc))
        print(f"{what}: {detail}" if detail else what, file=sys.stderr)
        return 128 + signum
    except OSError as exc:
        print(f"error: {_os_error_line(exc)}", file=sys.stderr)
        return 2
    finally:
        for s_, h in old.items():
            signal.signal(s_, h if h is not None else signal.SIG_DFL)
        logger.removeHandler(handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
