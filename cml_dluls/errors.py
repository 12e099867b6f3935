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


class InputError(Exception):
    """A problem with an input file: names the file, the line and the field."""

    def __init__(self, file, line=None, message="", field=None):
        self.file = str(Path(file).name) if file is not None else None
        self.path = str(file) if file is not None else None
        self.line = line
        self.field = field
        self.message = message
        super().__init__(self.render())

    def render(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        msg = self.message
        if self.field and self.field not in msg:
            msg = f"field '{self.field}': {msg}"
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
