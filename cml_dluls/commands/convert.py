"""`cml-dluls convert IN OUT`: dynamics.def (v5.1) <-> dynluls.def (6.4).

``IN`` is a deck file (or a run directory, whose deck is found as ``run``
finds it).  The target dialect comes from the name of ``OUT``
(``dynamics.def`` -> v5.1, ``dynluls.def`` -> 6.4); for any other name, or
when ``OUT`` is a directory (the deck is then written into it under the
target's standard name), the target is the other dialect of ``IN``.  The
fields the target cannot hold are listed (with the input line they came
from); they are not written, and the target's defaults apply when the result
is read (``docs/file-formats.md`` §3).  Exit 0 on success, 2 on an
input error.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..io.deck import DECK_NAMES, DIALECTS, find_deck, read_deck_file

OTHER = {"5.1": "6.4", "6.4": "5.1"}
LABEL = {"5.1": "v5.1 dynamics.def", "6.4": "6.4 dynluls.def"}


def add_arguments(parser):
    parser.add_argument("input", metavar="IN", help="deck to read (dynamics.def or dynluls.def, or a run directory)")
    parser.add_argument("output", metavar="OUT", help="deck to write (dynluls.def or dynamics.def, or a directory)")


def target_of(out: Path, source_dialect: str) -> tuple[Path, str]:
    """Output path and dialect for ``OUT`` given the input's dialect."""
    if out.is_dir():
        dialect = OTHER[source_dialect]
        return out / DECK_NAMES[dialect], dialect
    name = out.name.lower()
    for dialect, std in DECK_NAMES.items():
        if name == std:
            return out, dialect
    return out, OTHER[source_dialect]


def convert(src: Path, out: Path) -> tuple[Path, str, str, list[str]]:
    """Convert; returns (written path, source dialect, target dialect, lost fields)."""
    if src.is_dir():
        src, _ = find_deck(src)
    deck = read_deck_file(src)
    source_dialect = deck.source.dialect
    path, dialect = target_of(out, source_dialect)
    if path.exists() and path.resolve() == src.resolve():
        raise InputError(path, None, "output would overwrite the input deck")
    if not path.parent.is_dir():
        raise InputError(path, None, f"output directory {path.parent} does not exist")
    try:
        lost = DIALECTS[dialect].write(deck, path)
    except OSError as exc:
        raise InputError(path, None, f"cannot write: {exc}") from None
    return path, source_dialect, dialect, lost


def run(args) -> int:
    path, src_d, dst_d, lost = convert(Path(args.input), Path(args.output))
    print(f"wrote {path} ({LABEL[dst_d]}, from a {LABEL[src_d]})")
    if lost:
        print(f"{len(lost)} field(s) the {LABEL[dst_d]} cannot hold (not written; the target's defaults apply):")
        for item in lost:
            print(f"  {item}")
    else:
        print(f"every field of the input is held by the {LABEL[dst_d]}")
    return 0
