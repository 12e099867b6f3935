"""`cml-dluls compare RESULT_DIR REFERENCE_DIR [--rtol R] [--atol A] [--files F...] [--until S]`.

Compares legacy-format output files column by column (rules and decisions:
:mod:`cml_dluls.compare`; contract: ``docs/cli.md``).  Prints one line
per file and per column; the last line is
``max relative deviation X in FILE column N``.  Exit status 0 when every
compared column is within tolerance, 1 otherwise; input problems (missing
directory, unreadable file) exit 2 through the CLI's InputError handling.
"""
from __future__ import annotations

import argparse

from ..compare import DEFAULT_ATOL, DEFAULT_RTOL, compare_dirs, report_lines


def _nonneg_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not v >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0: {text!r}")
    return v


def add_arguments(parser):
    parser.add_argument("result_dir", metavar="RESULT_DIR", help="directory with the files to check")
    parser.add_argument("reference_dir", metavar="REFERENCE_DIR", help="directory with the reference files")
    parser.add_argument("--rtol", type=_nonneg_float, default=DEFAULT_RTOL,
                        help=f"allowed relative deviation max|a-b|/max|b| per column (default {DEFAULT_RTOL:g})")
    parser.add_argument("--atol", type=_nonneg_float, default=DEFAULT_ATOL,
                        help="allowed absolute deviation for columns identically zero in the reference "
                             f"(default {DEFAULT_ATOL:g})")
    parser.add_argument("--files", nargs="+", metavar="F",
                        help="files to compare (default: every legacy time-history file in REFERENCE_DIR)")
    parser.add_argument("--until", type=float, metavar="S", default=None,
                        help="compare rows with t <= S (seconds) only")


def run(args) -> int:
    cmp = compare_dirs(args.result_dir, args.reference_dir, rtol=args.rtol, atol=args.atol,
                       files=args.files, until=args.until)
    for line in report_lines(cmp):
        print(line)
    return 0 if cmp.ok else 1
