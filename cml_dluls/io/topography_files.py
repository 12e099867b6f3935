"""Track-profile and roughness-profile files: ``wave.def``, ``wN.dat``, ``aN.dat``.

Format: docs/file-formats.md (track profile and roughness files; docs/file-formats.md
§2.6, §2.7 for the deck rows that ask for them).  Both are read with list-directed ``READ``
(:class:`~cml_dluls.io.listdirected.ListDirectedFile`), in the file's units
(metres); the normalisation (x / xl, h / h_m) is the caller's.

* ``wave.def`` (``roughness.f: fl_ms``): ``nfx`` records ``x h`` -- circumferential
  position along the track and disk height.  Records after the ``nfx``-th are
  ignored, as the legacy loop reads exactly ``nfx``.
* ``wN.dat`` / ``aN.dat`` (``roughness.f: wasp``, ``aasp``): a first record ``n``
  (number of points), then ``n`` records ``r h`` -- radial distance from the
  asperity centre and height.

Checks (the legacy reads without checks and produces NaN or reads past
its arrays): every value must be finite; the abscissae must increase strictly (the
legacy ``locate`` bisection assumes a monotonic table); ``wave.def`` needs ``nfx >= 2``
and a positive last x (the period of the profile: ``DMOD`` by zero is NaN); a profile
file needs ``n >= 1`` and radii ``>= 0``.  More than 50 profile points (the legacy array
size ``nwtp4``/``natp4``) are accepted with a warning.  Every problem is an
:class:`~cml_dluls.errors.InputError` naming the file, the line and the field.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError, log
from .listdirected import ListDirectedFile

__all__ = ["TrackProfileFile", "RadialProfileFile", "read_wave_def", "read_radial_profile",
           "LEGACY_MAX_PROFILE_POINTS"]

#: ``common.f``: nwtp4 = natp4 = 50 points per type-4 profile
LEGACY_MAX_PROFILE_POINTS = 50


@dataclass(frozen=True)
class TrackProfileFile:
    """``wave.def``: positions ``x`` (m) and disk heights ``h`` (m), as in the file."""

    x: np.ndarray
    h: np.ndarray
    path: str | None = field(default=None, compare=False)


@dataclass(frozen=True)
class RadialProfileFile:
    """``wN.dat`` / ``aN.dat``: radii ``r`` (m) from the asperity centre, heights ``h`` (m)."""

    r: np.ndarray
    h: np.ndarray
    path: str | None = field(default=None, compare=False)


def _pairs(f: ListDirectedFile, n: int, names: tuple[str, str], what: str):
    a = np.empty(n)
    b = np.empty(n)
    first_line = None
    for k in range(n):
        if f.at_end():
            raise f.error(f"{what}: {n} records expected, the file ends after {k}", f.line_no,
                          names[0])
        va, vb = f.read([(names[0], float), (names[1], float)])
        lines = f.last_lines
        for v, name, line in ((va, names[0], lines[0]), (vb, names[1], lines[1])):
            if not math.isfinite(v):
                raise f.error(f"'{name}' must be finite, found {v!r}", line, name)
        if k > 0 and not va > a[k - 1]:
            raise f.error(f"'{names[0]}' must increase strictly ({va!r} after {a[k - 1]!r})",
                          lines[0], names[0])
        a[k], b[k] = va, vb
        if k == 0:
            first_line = lines[0]
    return a, b, first_line


def read_wave_def(path: str | Path, nfx: int) -> TrackProfileFile:
    """Read the ``nfx`` records ``x h`` of ``wave.def`` (m, m)."""
    f = ListDirectedFile(path)
    if nfx < 2:
        raise InputError(path, None, f"the track profile needs at least 2 points, the deck's nfx is {nfx}",
                         "nfx")
    x, h, _ = _pairs(f, int(nfx), ("x", "h"), "track profile")
    if not x[-1] > 0.0:
        raise f.error(f"the last x (the period of the profile) must be > 0, found {x[-1]!r}",
                      f.last_lines[0], "x")
    return TrackProfileFile(x, h, str(path))


def read_radial_profile(path: str | Path) -> RadialProfileFile:
    """Read a type-4 cross-section profile ``wN.dat`` / ``aN.dat`` (count, then ``r h`` rows)."""
    f = ListDirectedFile(path)
    line = f.line_no
    n = f.read_one("n", int)
    if n < 1:
        raise f.error(f"the number of profile points must be >= 1, found {n}", line, "n")
    if n > LEGACY_MAX_PROFILE_POINTS:
        log.warning("%s: %d profile points; the legacy program holds at most %d", f.name, n,
                    LEGACY_MAX_PROFILE_POINTS)
    r, h, first = _pairs(f, n, ("r", "h"), "profile")
    if r[0] < 0.0:
        raise f.error(f"radii must be >= 0, found {r[0]!r}", first, "r")
    return RadialProfileFile(r, h, str(path))
