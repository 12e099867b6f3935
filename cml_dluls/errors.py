"""Errors and the run log.

Every malformed input raises :class:`InputError`, which names the file, the line
(1-based, when it applies) and the field.  The CLI prints it as
``error: FILE:LINE: message`` and exits with status 2.  Numerical failures raise
:class:`NumericalError` (exit status 3).
"""
from __future__ import annotations

import logging
from pathlib import Path

log = logging.getLogger("cml_dluls")


#: Longest echo of file text in a message (characters), see :func:`shown`.
SHOWN_MAX = 40
#: Longest rendered message (characters); longer ones are cut with "...".
MESSAGE_MAX = 400


def printable(text: str) -> str:
    """``text`` with every character that is not printable shown as an escape (``\\x1b``,
    ``\\ufffd`` for undecodable bytes), so that a message stays one readable line."""
    out = []
    for c in str(text):
        if c.isprintable() and c != "\ufffd":
            out.append(c)
        else:
            out.append(c.encode("unicode_escape", "backslashreplace").decode("ascii")
                       if ord(c) < 0x10000 else f"\\U{ord(c):08x}")
    return "".join(out)


def shown(text, limit: int = SHOWN_MAX) -> str:
    """File text quoted for a message: escaped (:func:`printable`) and cut to ``limit``
    characters (``'abc...'``)."""
    t = printable(text)
    if len(t) > limit:
        t = t[:limit] + "..."
    return "'" + t.replace("'", "\\'") + "'"


class InputError(Exception):
    """A problem with an input file: names the file, the line and the field.

    ``field`` is the variable name (``amu0``, ``K(2,2)``); ``heading`` the field's name as
    the file's heading line writes it (``viscosity (Ns/m^2)``), shown in the message in
    its place when given.
    """

    def __init__(self, file, line=None, message="", field=None, heading=None):
        self.file = str(Path(file).name) if file is not None else None
        self.path = str(file) if file is not None else None
        self.line = line
        self.field = field
        self.heading = heading
        self.message = message
        super().__init__(self.render())

    def render(self) -> str:
        where = printable(self.file) if self.file else "<input>"
        if self.line is not None:
            where += f":{self.line}"
        msg = self.message
        name = self.heading or self.field
        if name and name not in msg and not (self.field and self.field in msg):
            msg = f"{name}: {msg}" if self.heading else f"field '{name}': {msg}"
        msg = printable(msg)
        if len(msg) > MESSAGE_MAX:
            msg = msg[:MESSAGE_MAX] + "..."
        return f"{where}: {msg}"


class NumericalError(Exception):
    """The simulation failed numerically (NaN, divergence); names the time and reason."""

    def __init__(self, message, time=None, step=None):
        self.time = time
        self.step = step
        self.message = message
        where = []
        if step is not None:
            where.append(f"step {step}")
        if time is not None:
            where.append(f"t = {time:.9g} s")
        super().__init__((", ".join(where) + ": " if where else "") + message)


class NotImplementedYet(Exception):
    """A command or option that the port does not implement (CLI exit 2)."""
