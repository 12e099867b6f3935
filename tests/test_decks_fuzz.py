"""Fuzz the deck readers: mutated valid decks raise only InputError naming file and line.

Mutations (dynluls.def and dynamics.def): delete, duplicate or truncate a
line, replace a number by text, change a count.  Either the mutated deck is
still valid (and then round-trips), or the reader raises InputError whose
message names the file and a 1-based line.  Example counts are modest so the
fast set stays well under 30 s.
"""
from __future__ import annotations

import re

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cml_dluls.errors import InputError
from cml_dluls.io.deck import format_dynamics_def, format_dynluls_def, parse_dynamics_def, parse_dynluls_def

from conftest import ORACLE
from test_decks import _rich_deck_lines

BASES_64 = [
    (ORACLE / "steady-98" / "dynluls.def").read_text().splitlines(),
    (ORACLE / "unload" / "dynluls.def").read_text().splitlines(),
    _rich_deck_lines(),
]
BASE_51 = (ORACLE / "steady-98-v51" / "dynamics.def").read_text().splitlines()
NUMBER = re.compile(r"[-+]?\d[\d.]*(?:[eEdD][-+]?\d+)?")
COUNT_LINE = re.compile(r"^\s*\d+\s*$")

mutation = st.tuples(
    st.sampled_from(["delete", "duplicate", "truncate", "text", "count", "swap"]),
    st.integers(min_value=0, max_value=10_000),
    st.integers(min_value=0, max_value=10_000),
    st.sampled_from(["abc", "1.0", "-1", "***", "", "/", "1e999", "NaN", "99999", "2*3"]),
)


def mutate(lines: list[str], ops) -> list[str]:
    lines = list(lines)
    for kind, a, b, word in ops:
        if not lines:
            break
        i = a % len(lines)
        if kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        elif kind == "truncate":
            lines[i] = lines[i][: b % (len(lines[i]) + 1)]
        elif kind == "text":
            nums = list(NUMBER.finditer(lines[i]))
            if nums:
                m = nums[b % len(nums)]
                lines[i] = lines[i][:m.start()] + word + lines[i][m.end():]
        elif kind == "count":
            counts = [k for k, ln in enumerate(lines) if COUNT_LINE.match(ln)]
            if counts:
                k = counts[a % len(counts)]
                lines[k] = str(b % 12 - 2)
        elif kind == "swap":
            j = b % len(lines)
            lines[i], lines[j] = lines[j], lines[i]
    return lines


def _check(parse, fmt, text: str, name: str):
    try:
        deck = parse(text, name)
    except InputError as exc:
        assert exc.file == name
        assert isinstance(exc.line, int) and exc.line >= 1, str(exc)
        assert str(exc).startswith(f"{name}:{exc.line}:")
        return
    # still valid: it must round-trip
    assert parse(fmt(deck), name) == deck


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(base=st.sampled_from(range(len(BASES_64))), ops=st.lists(mutation, min_size=1, max_size=3))
def test_fuzz_dynluls_def(base, ops):
    _check(parse_dynluls_def, format_dynluls_def, "\n".join(mutate(BASES_64[base], ops)) + "\n",
           "dynluls.def")


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(ops=st.lists(mutation, min_size=1, max_size=3))
def test_fuzz_dynamics_def(ops):
    _check(parse_dynamics_def, format_dynamics_def, "\n".join(mutate(BASE_51, ops)) + "\n", "dynamics.def")


def test_mutations_do_find_errors():
    """The fuzz is not vacuous: deleting a data line of each base deck is an error."""
    for lines, parse, name in ([(b, parse_dynluls_def, "dynluls.def") for b in BASES_64]
                               + [(BASE_51, parse_dynamics_def, "dynamics.def")]):
        try:
            parse("\n".join(lines[:2] + lines[3:]) + "\n", name)
        except InputError as exc:
            assert exc.line is not None
        else:  # pragma: no cover - would be a reader bug
            raise AssertionError(f"{name}: deleting line 3 was not detected")
