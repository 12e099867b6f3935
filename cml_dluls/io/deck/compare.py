"""Comparison helpers: a deck as flat ``{path: value}`` items, and what a dialect drops.

:func:`leaf_items` flattens a deck for comparisons (round trips, the v5.1
view); :func:`lost_fields` lists the non-default values of a deck outside
what a dialect holds, naming the input line of each (for ``convert``).
"""
from __future__ import annotations

import math
import re
from dataclasses import fields, is_dataclass
from typing import Any

from .schema import Deck


def leaf_items(obj, prefix: str = "") -> dict[str, Any]:
    """Flatten a deck (or menu) into ``{path: value}`` (lists of rows flattened too)."""
    out: dict[str, Any] = {}
    if is_dataclass(obj):
        for f in fields(obj):
            if f.name == "source":
                continue
            out.update(leaf_items(getattr(obj, f.name), f"{prefix}{f.name}."))
        return out
    if isinstance(obj, list):
        if obj and (is_dataclass(obj[0]) or isinstance(obj[0], list)):
            out[prefix.rstrip(".") + ".len"] = len(obj)
            for k, item in enumerate(obj):
                sub = leaf_items(item, f"{prefix.rstrip('.')}[{k}].")
                out.update(sub)
            return out
        out[prefix.rstrip(".")] = list(obj)
        return out
    out[prefix.rstrip(".")] = obj
    return out


def same_value(a, b) -> bool:
    """Equality that treats NaN as equal to NaN (round-trip comparisons)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same_value(x, y) for x, y in zip(a, b))
    return a == b


def path_pattern(path: str) -> str:
    """A leaf path with every row index replaced by ``[*]`` (``contact.zones[*].ceta``)."""
    return re.sub(r"\[\d+\]", "[*]", path)


def _describe(deck: Deck, path: str, value) -> str:
    line = deck.line_of(path) or deck.line_of(path + "[0]")
    where = f" ({deck.file_name} line {line})" if line else ""
    return f"{path} = {value!r}{where}"


def lost_fields(deck: Deck, keep) -> list[str]:
    """Non-default leaf values of ``deck`` for which ``keep(pattern)`` is false.

    A list of rows is reported once ("N rows") instead of value by value.
    """
    default = leaf_items(Deck())
    lost = []
    row_lists = set()
    for k, v in leaf_items(deck).items():
        pat = path_pattern(k)
        if keep(pat):
            continue
        if k.endswith(".len"):
            base = k[:-4]
            if v != default.get(k, 0):
                row_lists.add(base)
                line = deck.line_of(f"len({base})")
                where = f" ({deck.file_name} line {line})" if line else ""
                lost.append(f"{base}: {v} row(s){where}")
            continue
        m = re.match(r"^(.*?)\[\d+\]", k)
        if m and m.group(1) in row_lists:
            continue
        if k in default and same_value(default[k], v):
            continue
        lost.append(_describe(deck, k, v))
    return lost
