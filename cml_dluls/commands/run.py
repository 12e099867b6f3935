"""`cml-dluls run [DIR] [--profile corrected|legacy] [--air-bearing fv|fe] [--tf S] [--out OUTDIR]
[--quiet]` (docs/cli.md), plus ``--switch NAME=legacy|fixed`` (repeatable) to flip
single numerics switches of the profile.

Exit status: 0 done; 2 input error; 3 numerical failure (time and reason);
130 interrupted (outputs flushed and valid up to the last written step).
"""
from __future__ import annotations

import sys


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
    parser.add_argument("--tf", type=float, default=None, help="final time (s), overrides the deck")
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


def run(args) -> int:
    from ..errors import InputError
    from ..profiles import NumericsProfile
    from ..simulation.controller import run_case
    try:
        profile = NumericsProfile.from_name(args.profile).with_switches(args.switch)
    except ValueError as exc:
        raise InputError("--switch", None, str(exc)) from None
    res = run_case(args.dir, profile=profile, tf=args.tf, out=args.out,
                   air_bearing=args.air_bearing, quiet=args.quiet, solver=args.solver,
                   disk_reaction=args.disk_reaction, start=args.start)
    st = res.stats
    if not args.quiet:
        print(f"done: {st['steps']} steps to t = {st['t']:.9g} s ({st['fine_intervals']} "
              f"fine-stepped intervals) in {st['wall']:.1f} s", file=sys.stderr)
    return 0
