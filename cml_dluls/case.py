"""A run directory as one object: :class:`Case` and :func:`read_case`.

A case is the deck (``dynamics.def`` v5.1 or ``dynluls.def`` 6.4), the slider
geometry (``rail.dat``), the suspension matrices (``mass.txt``... or
``susp_M.dat``...), the saved grid (``x.dat``/``y.dat``) when the deck
asks for it, and every other file the run reads: the user shock table, the
track and cross-section profiles (``wave.def``, ``wN.dat``, ``aN.dat``) and the v5.1
disk matrices (``disk_*.txt``) of a run with the disk in the loop.  The file
formats are docs/file-formats.md.  :func:`read_case` also checks what the legacy
program relies on across files (docs/file-formats.md §2.17, §5 and the option/file
table), every problem an InputError naming the deck line of the offending field:

* the files the options need are present;
* the suspension files have ``i_suspsize`` rows; the deck's DOF numbers and
  contact-element rows fit (docs/file-formats.md §2.17); gaps "from the coordinates"
  need translation DOF types;
* the ramp table of a load/unload run has at least two strictly increasing
  points, and a load starts on the ramp (docs/file-formats.md §2.17, "Tab is off the
  ramp initially");
* the slider length/width of the deck agree with rail.dat (docs/file-formats.md §2.1,
  §4);
* configurations that crash or NaN the legacy program are rejected:
  support system 0..3 without the disk model, shock direction (0,0,0),
  no disk-interface rows with the disk model, user shock table without the
  disk model.

Suspension DOFs of type 1/2 with the disk model off (NaN in the unpatched legacy build,
docs/numerics.md, switch `pivot_angle_zero_without_disk`) are accepted: the ``legacy`` profile reproduces the build
with that crash fixed, which runs them.  Softer issues (slider DOF types, a ramp starting
past the actuator position, actuator motion disabled by nap <= 1) become
``Case.warnings`` and the run log.

File reading is done by the io layer (readers of :mod:`cml_dluls.io`); the hub /
housing / base matrices of the 6.4 disk support (supp_opt 1-3) are read with
:func:`cml_dluls.io.support_files.read_support_files`, which also checks the deck's
support rows against them.
"""
from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import InputError
from .io.deck import Deck, read_deck
from .io.disk_files import DiskMatrices, read_disk_files
from .io.listdirected import check_input_file
from .io.topography_files import (RadialProfileFile, TrackProfileFile, read_radial_profile,
                                  read_wave_def)

log = logging.getLogger("cml_dluls.case")

#: Relative slider-size mismatch between deck and rail.dat that is an error
#: (a width in metres instead of width/xl gives a factor ~1000) / a warning.
SIZE_MISMATCH_ERROR = 1.0e-2
SIZE_MISMATCH_WARN = 1.0e-4
#: Expected DOF types of the slider and tab DOFs (docs/file-formats.md §5).
SLIDER_DOF_TYPES = {"i_dofux": 1, "i_dofuy": 2, "i_dofuz": 3, "i_dofrotx": 4, "i_dofroty": 5,
                    "i_dofrotz": 6, "i_doftab": 3}
V51_DISK_FILES = ("disk_mass.txt", "disk_stiffness.txt", "disk_coords.txt")
SUPPORT_FILES = {1: ("hub_M.dat", "hub_K.dat", "hub_cords.dat"),
                 2: ("hsng_M.dat", "hsng_K.dat", "hsng_cords.dat"),
                 3: ("base_M.dat", "base_K.dat", "base_cords.dat")}


@dataclass
class Case:
    """Everything a run directory holds (file units; see :mod:`cml_dluls.units`).

    Attributes:
        directory: the run directory.
        deck: the run parameters (:class:`~cml_dluls.io.deck.Deck`).
        dialect: ``"5.1"`` (dynamics.def) or ``"6.4"`` (dynluls.def).
        rail: the slider geometry (:class:`cml_dluls.io.rail.Rail`).
        suspension: the suspension matrices
            (:class:`cml_dluls.io.suspension_files.SuspensionMatrices`).
        grid: ``(x, y)`` nondimensional saved grid when ``ioldgrid = 1``, else None.
        files: the other input files the options use (name -> path), e.g.
            ``wave.def``, ``w1.dat``, ``shock_data.dat``, hub/disk matrices.
        shock_table: the user shock profile (``shock_data.dat``,
            :class:`cml_dluls.io.shock_data.ShockTable`) when ``shk_mod = 5`` uses it.
        track_profile: ``wave.def`` (:class:`~cml_dluls.io.topography_files.TrackProfileFile`)
            when ``inwave != 0``, else None.
        wave_profiles, asperity_profiles: the type-4 cross-section profiles ``wN.dat`` /
            ``aN.dat`` by file index N
            (:class:`~cml_dluls.io.topography_files.RadialProfileFile`).
        disk_matrices: the v5.1 disk matrices (``disk_*.txt``,
            :class:`~cml_dluls.io.disk_files.DiskMatrices`) when the disk is in the loop
            and the files are present, else None (the built-in disk).
        support_matrices: the disk-support bodies (``"hub"``, ``"housing"``, ``"base"`` ->
            :class:`~cml_dluls.io.support_files.BodyMatrices`) supp_opt 1-3 needs, else {}.
        warnings: non-fatal findings (also logged).
    """
    directory: Path
    deck: Deck
    dialect: str
    rail: Any
    suspension: Any
    grid: tuple | None = None
    files: dict = field(default_factory=dict)
    shock_table: Any = None
    track_profile: TrackProfileFile | None = None
    wave_profiles: dict[int, RadialProfileFile] = field(default_factory=dict)
    asperity_profiles: dict[int, RadialProfileFile] = field(default_factory=dict)
    disk_matrices: DiskMatrices | None = None
    support_matrices: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)

    @property
    def deck_path(self) -> Path:
        return Path(self.deck.source.path)


# =========================================================================== checks on the deck alone
def disk_is_modelled(deck: Deck) -> bool:
    """Disk in the loop: 6.4 ``disk_opt = 1`` or v5.1 ``idmod = 1``, with ``luls_opt = 0``."""
    if int(deck.luls.luls_opt) != 0:
        return False
    if getattr(deck.source, "dialect", "6.4") == "5.1":
        return int(deck.disk51.idmod) == 1
    return int(deck.disk.disk_opt) == 1


def check_configuration(deck: Deck) -> list[str]:
    """Reject the configurations that crash or NaN the legacy program; return warnings."""
    warnings: list[str] = []
    p, s, d = deck.problem, deck.shock, deck.disk
    if not p.xl > 0.0:
        raise deck.error("problem.xl", f"slider length xl must be > 0, found {p.xl!r}")
    if not p.dt > 0.0:
        raise deck.error("problem.dt", f"time step dt must be > 0, found {p.dt!r}")
    disk_on = d.disk_opt == 1 and deck.luls.luls_opt == 0
    if 0 <= deck.support.supp_opt <= 3 and not disk_on:
        raise deck.error("support.supp_opt", (
            f"supp_opt = {deck.support.supp_opt} needs the disk model (disk_opt = 1 with luls_opt = 0); "
            "without it use supp_opt = -1 (the legacy program crashes, docs/file-formats.md §2.18)"))
    if s.sx == 0.0 and s.sy == 0.0 and s.sz == 0.0:
        raise deck.error("shock.sx", "shock direction (0, 0, 0) cannot be normalised (NaN in the legacy program)",
                         "sx")
    if disk_on and not deck.hub.disk_intf:
        raise deck.error("len(hub.disk_intf)", (
            "the disk model needs no_disk_intf_dofs >= 1 (the disk-centre displacement is averaged "
            "over these rows; 0 gives NaN)"), "no_disk_intf_dofs")
    if s.shk_mod == 5 and deck.luls.luls_opt == 0 and not disk_on:
        raise deck.error("shock.shk_mod", (
            "shk_mod = 5 (shock_data.dat) needs the disk model (disk_opt = 1, luls_opt = 0): the legacy "
            "program reads the table only then and uses an empty table otherwise"))
    if deck.luls.luls_opt != 0 and s.shk_mod in (1, 2, 3, 4, 5):
        warnings.append(f"shock (shk_mod = {s.shk_mod}) is switched off during load/unload (luls_opt != 0)")
    if deck.luls.luls_opt == 1 and deck.grid.iadapt == 0:
        warnings.append("load (luls_opt = 1) with iadapt = 0: the legacy initial attitude uses the slider z "
                        "DOF before it is set (docs/numerics.md, switch `load_attitude_from_unsolved_dofs`); "
                        "the initial crash check may stop the legacy run")
    return warnings


def check_ramp(deck: Deck) -> list[str]:
    """Ramp table checks for load/unload runs (docs/file-formats.md §2.17)."""
    warnings: list[str] = []
    pts = deck.ramp.points
    if deck.luls.luls_opt == 0:
        return warnings
    if len(pts) < 2:
        raise deck.error("len(ramp.points)", (
            f"load/unload (luls_opt = {deck.luls.luls_opt}) needs a ramp table of at least 2 points, "
            f"nrp = {len(pts)}"), "nrp")
    for k in range(1, len(pts)):
        if not pts[k].theta > pts[k - 1].theta:
            raise deck.error(f"ramp.points[{k}].theta", (
                f"ramp points must be strictly increasing in -dact: point {k + 1} ({pts[k].theta!r}) "
                f"after {pts[k - 1].theta!r}"), "f_rloc1")
    pos = -deck.actuator.dact
    if deck.luls.luls_opt == 1 and pos > pts[-1].theta:
        raise deck.error("actuator.dact", (
            f"the tab is off the ramp initially for loading: -dact = {pos!r} beyond the last ramp point "
            f"{pts[-1].theta!r}"), "dact")
    if pts[0].theta > pos:
        warnings.append(f"the first ramp point ({pts[0].theta!r} rad) exceeds the initial -dact = {pos!r}")
    return warnings


# =========================================================================== cross-file checks
def _need(deck: Deck, d: Path, name: str, path_in_deck: str, why: str) -> Path:
    f = d / name
    if os.path.lexists(f):
        check_input_file(f, name)
    if not f.is_file():
        raise deck.error(path_in_deck, f"{why} needs the file {name}, which is missing in {d}")
    return f


def required_files(deck: Deck, d: Path) -> dict[str, Path]:
    """The option-dependent input files (docs/file-formats.md), checked for presence."""
    from .io.deck import file_index
    files: dict[str, Path] = {}
    if deck.grid.ioldgrid == 1:
        for n in ("x.dat", "y.dat"):
            files[n] = _need(deck, d, n, "grid.ioldgrid", "ioldgrid = 1")
    if deck.track.inwave != 0:
        files["wave.def"] = _need(deck, d, "wave.def", "track.inwave", f"inwave = {deck.track.inwave}")
    for k, w in enumerate(deck.topography.waves):
        if w.ftype == 4.0:
            n = f"w{file_index(w.fmag)}.dat"
            files[n] = _need(deck, d, n, f"topography.waves[{k}].fmag", f"disk wave row {k + 1} (ftype 4)")
    for k, a in enumerate(deck.topography.asperities):
        if a.fatype == 4.0:
            n = f"a{file_index(a.famag)}.dat"
            files[n] = _need(deck, d, n, f"topography.asperities[{k}].famag",
                             f"disk asperity row {k + 1} (fatype 4)")
    disk_on = deck.disk.disk_opt == 1 and deck.luls.luls_opt == 0
    if deck.shock.shk_mod == 5 and disk_on:
        files["shock_data.dat"] = _need(deck, d, "shock_data.dat", "shock.shk_mod", "shk_mod = 5")
    if disk_on:
        for level in range(1, max(deck.support.supp_opt, 0) + 1):
            for n in SUPPORT_FILES[level]:
                files[n] = _need(deck, d, n, "support.supp_opt", f"supp_opt = {deck.support.supp_opt}")
    if deck.disk51.idmod == 1:
        present = [n for n in V51_DISK_FILES if (d / n).is_file()]
        if present and len(present) < 3:
            missing = [n for n in V51_DISK_FILES if n not in present][0]
            raise deck.error("disk51.idmod", f"idmod = 1 with {', '.join(present)} but {missing} missing")
        for n in present:
            files[n] = d / n
        if not present:
            log.info("idmod = 1 without disk_*.txt: the default disk of Table 6.1 is built")
    return files


def check_rail_size(deck: Deck, rail) -> list[str]:
    """Deck xl, yl*xl against rail.dat's length and width."""
    warnings = []
    xl = deck.problem.xl
    for what, deck_v, rail_v, path in (("length", xl, rail.length, "problem.xl"),
                                       ("width", deck.problem.yl * xl, rail.width, "problem.yl")):
        if not (rail_v > 0.0 and math.isfinite(rail_v)):
            continue
        rel = abs(deck_v - rail_v) / rail_v
        if rel > SIZE_MISMATCH_ERROR:
            hint = " (yl must be the width divided by xl)" if what == "width" else ""
            raise deck.error(path, (
                f"slider {what} {deck_v!r} m from the deck differs from rail.dat's {rail_v!r} m{hint}"))
        if rel > SIZE_MISMATCH_WARN:
            warnings.append(f"slider {what}: deck {deck_v!r} m, rail.dat {rail_v!r} m (relative {rel:.2g})")
    return warnings


def check_suspension(deck: Deck, susp) -> list[str]:
    """Suspension size, DOF types and gap-from-coordinates rows against the matrices."""
    s = deck.suspension
    n = int(susp.n)
    if n != s.i_suspsize:
        names = [Path(p).name for p in getattr(susp, "files", ())]
        raise deck.error("suspension.i_suspsize", (
            f"i_suspsize = {s.i_suspsize} but the suspension files ({', '.join(names) or 'matrices'}) "
            f"hold {n} DOFs"))
    types = [int(t) for t in susp.dof_type]
    warnings = []
    for name, expected in SLIDER_DOF_TYPES.items():
        dof = getattr(s, name)
        t = types[dof - 1]
        if t != expected and not (expected in (1, 2) and t == 0):
            warnings.append(f"{name} = {dof} has DOF type {t} in the coordinates file (expected {expected})")
    for k, e in enumerate(s.elements):
        if e.gap < -10.0:
            for attr in ("dofcu", "dofcd"):
                t = types[getattr(e, attr) - 1]
                if t not in (1, 2, 3):
                    raise deck.error(f"suspension.elements[{k}].gap", (
                        f"contact element {k + 1}: gap from the coordinates needs translation DOFs, "
                        f"but {attr} = {getattr(e, attr)} has DOF type {t}"), "gap")
    return warnings


# =========================================================================== read_case
def read_case(dirpath: str | Path = ".") -> Case:
    """Read and check every input file of a run directory.

    Raises InputError (file, line, field) for the first problem found.
    """
    d = Path(dirpath)
    if d.exists() and not d.is_dir():
        raise InputError(d, None, "not a directory: give the run directory that holds the deck, "
                                  "not a file")
    if not d.is_dir():
        raise InputError(d, None, "run directory not found")
    deck = read_deck(d)
    warnings = check_configuration(deck)
    warnings += check_ramp(deck)
    files = required_files(deck, d)

    from .io.rail import read_rail
    rail_path = d / "rail.dat"
    check_input_file(rail_path, "rail.dat (slider geometry)")
    rail = read_rail(rail_path)
    warnings += check_rail_size(deck, rail)

    from .io.suspension_files import read_suspension
    # each dialect reads its own file names (v5.1: mass.txt...; 6.4: susp_*.dat); a
    # directory holding only the other set is read with a note in the run log
    from .io.suspension_files import FILE_SETS
    dialect = deck.source.dialect
    own = "v51" if dialect == "5.1" else "v64"
    if all((d / f).is_file() for f in FILE_SETS[own]):
        susp = read_suspension(d, names=own)
    else:
        susp = read_suspension(d)
        if susp.names != own:
            log.info("%s deck with the %s suspension file names", dialect, susp.names)
    warnings += check_suspension(deck, susp)

    grid = None
    if deck.grid.ioldgrid == 1:
        from .io.grid_files import read_saved_grid
        grid = read_saved_grid(d, deck.grid.nx, deck.grid.ny)

    shock_table = None
    if "shock_data.dat" in files:
        from .io.shock_data import read_shock_data
        shock_table = read_shock_data(files["shock_data.dat"])

    track, waves, asps = read_surface_files(deck, files)
    disk_matrices = None
    if disk_is_modelled(deck) and deck.source.dialect == "5.1" \
            and all(n in files for n in V51_DISK_FILES):
        disk_matrices = read_disk_files([files[n] for n in V51_DISK_FILES],
                                        int(deck.disk51.disksize))
    support = {}
    if disk_is_modelled(deck) and deck.source.dialect == "6.4" and deck.support.supp_opt >= 1:
        from .io.support_files import read_support_files
        support = read_support_files(d, deck)

    for w in warnings:
        log.warning("%s: %s", deck.file_name, w)
    return Case(directory=d, deck=deck, dialect=deck.source.dialect, rail=rail, suspension=susp,
                grid=grid, files=files, shock_table=shock_table, track_profile=track,
                wave_profiles=waves, asperity_profiles=asps, disk_matrices=disk_matrices,
                support_matrices=support, warnings=warnings)


def read_surface_files(deck: Deck, files: dict[str, Path]):
    """The track profile (``wave.def``, ``inwave != 0``) and the type-4 cross-section
    profiles (``wN.dat`` of the disk waves, ``aN.dat`` of the disk asperities) the deck
    asks for: ``(track or None, {N: wave profile}, {N: asperity profile})``."""
    from .io.deck import file_index
    t = deck.topography
    waves = {file_index(w.fmag): read_radial_profile(files[f"w{file_index(w.fmag)}.dat"])
             for w in t.waves if w.ftype == 4.0}
    asps = {file_index(a.famag): read_radial_profile(files[f"a{file_index(a.famag)}.dat"])
            for a in t.asperities if a.fatype == 4.0}
    track = read_wave_def(files["wave.def"], int(deck.track.nfx)) if deck.track.inwave != 0 \
        else None
    return track, waves, asps


__all__ = ["Case", "read_case", "read_surface_files", "disk_is_modelled", "check_configuration",
           "check_ramp", "required_files", "check_rail_size", "check_suspension"]
