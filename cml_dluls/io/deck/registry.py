"""The deck dialects, registered in one place, and how a deck file is found and read.

:data:`DIALECTS` maps a dialect name (``"5.1"``, ``"6.4"``) to its
:class:`Dialect`: the standard file name and the reader, parser, formatter
and writer of :mod:`.v51` / :mod:`.v64`.  :func:`find_deck`,
:func:`read_deck`, :func:`read_deck_file` and ``convert`` pick the dialect
through it, by file name and, for another name, by content
(:func:`deck_dialect`).
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ...errors import InputError
from ..listdirected import check_input_file, read_input_text
from .layout import log
from .schema import Deck
from .v51 import (fields_lost_in_51, format_dynamics_def, parse_dynamics_def, read_dynamics_def,
                  write_dynamics_def)
from .v64 import fields_lost_in_64, format_dynluls_def, parse_dynluls_def, read_dynluls_def, write_dynluls_def


@dataclass(frozen=True)
class Dialect:
    """One deck dialect: its standard file name and its readers and writers."""
    name: str                    #: "5.1" or "6.4"
    file_name: str               #: the standard deck name of a run directory
    label: str                   #: the name in messages ("v5.1", "6.4")
    read: Callable               #: path -> Deck
    parse: Callable              #: (text, path) -> Deck
    format: Callable             #: Deck -> text
    write: Callable              #: (Deck, path) -> fields the dialect cannot hold
    fields_lost: Callable        #: Deck -> fields the dialect cannot hold


DIALECTS = {
    "5.1": Dialect("5.1", "dynamics.def", "v5.1", read_dynamics_def, parse_dynamics_def,
                   format_dynamics_def, write_dynamics_def, fields_lost_in_51),
    "6.4": Dialect("6.4", "dynluls.def", "6.4", read_dynluls_def, parse_dynluls_def,
                   format_dynluls_def, write_dynluls_def, fields_lost_in_64),
}
#: Standard deck file name of each dialect.
DECK_NAMES = {name: d.file_name for name, d in DIALECTS.items()}


def find_deck(dirpath: str | Path) -> tuple[Path, str]:
    """The deck file of a run directory and its dialect.

    Decision: when both ``dynamics.def`` and ``dynluls.def`` exist, the v5.1
    ``dynamics.def`` is used (cml-dluls ports v5.1; docs/cli.md names it first)
    and the choice is logged as a warning.
    """
    d = Path(dirpath)
    if d.exists() and not d.is_dir():
        raise InputError(d, None, "not a directory: give the run directory that holds the deck "
                         "(dynamics.def or dynluls.def), not a file")
    v51, v64 = d / DECK_NAMES["5.1"], d / DECK_NAMES["6.4"]
    for p in (v51, v64):
        if os.path.lexists(p):
            check_input_file(p, "the deck")
    if v51.is_file():
        if v64.is_file():
            log.warning("%s: both dynamics.def and dynluls.def present; using dynamics.def (v5.1)", d)
        return v51, "5.1"
    if v64.is_file():
        return v64, "6.4"
    raise InputError(v64, None, f"no deck in {d}: need dynamics.def (v5.1) or dynluls.def (6.4)")


def read_deck(dirpath: str | Path = ".") -> Deck:
    """Read the deck of a run directory (``dynamics.def`` or ``dynluls.def``).

    The deck's ``source`` says which file and dialect were used (also logged).
    """
    path, dialect = find_deck(dirpath)
    log.info("reading %s (%s deck)", path, DIALECTS[dialect].label)
    return DIALECTS[dialect].read(path)


def read_deck_file(path: str | Path) -> Deck:
    """Read a deck file by name: ``dynamics.def`` -> v5.1, anything else -> 6.4.

    A file with another name is recognised by its content (a v5.1 deck's second
    record is a ``*`` menu title, a 6.4 deck's third record holds numbers).
    """
    p = Path(path)
    return DIALECTS[deck_dialect(p)].read(p)


def deck_dialect(path: str | Path) -> str:
    """The dialect of a deck file: by its standard name, else by its content."""
    p = Path(path)
    for name, d in DIALECTS.items():
        if p.name.lower() == d.file_name:
            return name
    lines = read_input_text(p, "the deck").splitlines()
    if len(lines) > 2 and lines[1].lstrip().startswith("*") and lines[2].strip()[:1].isalpha():
        return "5.1"
    return "6.4"
