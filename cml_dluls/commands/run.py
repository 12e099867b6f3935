"""`cml-dluls run` (see ../shared/spec/cli.md). Not implemented yet."""
from __future__ import annotations

from ..errors import NotImplementedYet


def add_arguments(parser):
    parser.add_argument("rest", nargs="*", help="arguments (command not implemented yet)")


def run(args) -> int:
    raise NotImplementedYet("cml-dluls run")
