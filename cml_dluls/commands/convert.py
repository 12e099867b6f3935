"""`cml-dluls convert IN OUT`: dynamics.def (v5.1) <-> dynluls.def (6.4).

``IN`` is a deck file (or a run directory, whose deck is found as ``run``
finds it).  ``OUT`` is

* a file named ``dynamics.def`` (-> v5.1) or ``dynluls.def`` (-> 6.4);
* any other name ending in ``.def``, or any existing file: the deck is
  written there, in the other dialect of ``IN``;
* an existing directory, or a name that does not exist and does not end in
  ``.def``: a directory (created when missing, with its parents) that
  receives the deck under the other dialect's standard name.

Two lists are printed: the fields of the input the target cannot hold (with
the input line they came from; they are not written), and the fields the
target holds that the input's dialect has no place for, written with their
default values (``docs/file-formats.md`` §3).  Exit 0 on success, 2 on an
input error.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..io.deck import DECK_NAMES, DIALECTS, find_deck, read_deck_file
from ..io.deck.compare import leaf_items, path_pattern
from ..io.deck.v51 import LAYOUT_51, V51_MAPPED, V51_PATHS, _layout_patterns
from ..io.deck.v64 import LAYOUT_64

OTHER = {"5.1": "6.4", "6.4": "5.1"}
LABEL = {"5.1": "v5.1 dynamics.def", "6.4": "6.4 dynluls.def"}


def add_arguments(parser):
    parser.add_argument("input", metavar="IN", help="deck to read (dynamics.def or dynluls.def, or a run directory)")
    parser.add_argument("output", metavar="OUT",
                        help="deck to write: dynluls.def or dynamics.def (the target dialect), another "
                             "NAME.def, or a directory (created when missing; an OUT that does not "
                             "exist and does not end in .def is a directory)")


def target_of(out: Path, source_dialect: str) -> tuple[Path, str]:
    """Output path and dialect for ``OUT`` given the input's dialect."""
    name = out.name.lower()
    if out.is_dir() or not (out.exists() or name.endswith(".def")):
        dialect = OTHER[source_dialect]
        return out / DECK_NAMES[dialect], dialect
    for dialect, std in DECK_NAMES.items():
        if name == std:
            return out, dialect
    return out, OTHER[source_dialect]


def _held_patterns(dialect: str) -> set[str]:
    """Deck path patterns a deck of ``dialect`` gives values to."""
    if dialect == "5.1":
        return set(V51_PATHS) | set(V51_MAPPED)
    return _layout_patterns(LAYOUT_64)


def defaulted_fields(deck, source_dialect: str, target_dialect: str) -> list[str]:
    """``menu: name = value, ...`` lines: the fields the target writes that a deck of the
    source dialect has no place for (so they hold the deck's defaults)."""
    source = _held_patterns(source_dialect)
    target = set(V51_PATHS) if target_dialect == "5.1" else _layout_patterns(LAYOUT_64)
    menus: dict[str, list[str]] = {}
    for key, value in leaf_items(deck).items():
        pat = path_pattern(key)
        if pat in target and pat not in source:
            menu, _, name = key.partition(".")
            menus.setdefault(menu, []).append(f"{name} = {value!r}")
    return [f"{menu}: " + ", ".join(items) for menu, items in menus.items()]


def convert(src: Path, out: Path) -> tuple[Path, str, str, list[str], list[str]]:
    """Convert; returns (written path, source dialect, target dialect, lost fields,
    defaulted fields as :func:`defaulted_fields` gives them)."""
    if src.is_dir():
        src, _ = find_deck(src)
    deck = read_deck_file(src)
    source_dialect = deck.source.dialect
    path, dialect = target_of(out, source_dialect)
    if path.exists() and path.resolve() == src.resolve():
        raise InputError(path, None, "output would overwrite the input deck")
    try:
        if path != out:                 # OUT is a directory
            out.mkdir(parents=True, exist_ok=True)
        if not path.parent.is_dir():
            raise InputError(path, None, f"output directory {path.parent} does not exist")
        lost = DIALECTS[dialect].write(deck, path)
    except OSError as exc:
        raise InputError(path, None, f"cannot write: {exc}") from None
    return path, source_dialect, dialect, lost, defaulted_fields(deck, source_dialect, dialect)


def run(args) -> int:
    path, src_d, dst_d, lost, defaulted = convert(Path(args.input), Path(args.output))
    print(f"wrote {path} ({LABEL[dst_d]}, from a {LABEL[src_d]})")
    if lost:
        print(f"{len(lost)} field(s) the {LABEL[dst_d]} cannot hold (not written; the target's defaults apply):")
        for item in lost:
            print(f"  {item}")
    else:
        print(f"every value of the input is held by the {LABEL[dst_d]}")
    if defaulted:
        print(f"fields of the {LABEL[dst_d]} that a {LABEL[src_d]} has no place for, "
              "written with their defaults:")
        for item in defaulted:
            print(f"  {item}")
    return 0
