"""Writers of the legacy output files (``../shared/spec/legacy-outputs.md``).

Two kinds of files:

* **time histories** (spec section 1, plus the v5.1 set of
  ``dynamics-def-v51.md`` "v5.1 output set"): one row per write, first value
  the time.  :class:`OutputSet` opens the files a run needs (spec section 3),
  hands out one :class:`TimeHistoryWriter` per file, and every row is flushed
  as soon as it is written, so an interrupted run leaves valid files up to
  the last step.  Each file's columns are named (:class:`FileSpec`), so a
  caller may write positionally or by name.
* **field and snapshot files** (spec section 2): whole arrays written at one
  moment (grid, topography, pressure snapshots, disk mesh): the ``write_*``
  functions at the end of this module.

The writers take numbers only: every value is passed already in the file's
unit and sign convention (listed per column below, from the spec); unit
conversions, sign flips, clamps and index maps are the caller's (physics)
business.  Formatting is exact gfortran output (:mod:`.fortran_format`).

Where a v5.1 file and a 6.4 file share a name (``cpressures``, ``imf``,
``lultab``; ``cestatii`` has the same columns in both) the v5.1 layout is
written for runs read from ``dynamics.def`` and the 6.4 layout for runs read
from ``dynluls.def`` (dynamics-def-v51.md, last paragraph).
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Sequence

import numpy as np

from .fortran_format import FortranFormat, fortran_format

__all__ = [
    "Column", "FileSpec", "OutputOptions", "TimeHistoryWriter", "OutputSet",
    "LEGACY_FILES", "V51_FILES", "TIME_HISTORY_ORDER", "FIELD_FILES",
    "file_spec", "cestatii_spec", "vector_spec", "files_for_options", "EVENTS", "writes_at",
    "write_field", "write_grid_files", "write_topog", "write_pressure_field",
    "write_final_fields", "write_disktop", "write_floor_samples", "write_disk_mesh",
]

FMT_101 = "(E16.9,9(3X,E16.9))"          # dynamics.f format 101
FMT_SLIDER = "(E16.9,7(3x,E16.9))"       # suspension.f format 201
FMT_LULTAB = "(E16.9,3x,I1,6(3x,E16.9))"  # suspension.f format 202
FMT_BEAM = "(E16.9,4(3x,E16.9))"         # suspension.f format 203
FMT_ACTUATOR = "(E16.9,6(3X,E16.9))"     # dynamics.f format 102
FMT_WIDE = "(25000(E16.9,3X))"           # w_disk.dat, w_FDB.dat
FMT_INTF = "(100(E16.9,3X))"             # disk_intf.dat (wraps after 100 values)
FMT_GRID = "(1500(E16.9,3X))"            # x.dat, y.dat
FMT_FIELD = "(1010(E16.9,1X))"           # topog, press1-4, presf_*, disktop
FMT_DISKTOP_K = "(300(E16.9,1X))"        # disktop1-3 (wrap after 300 values)
FMT_FLOOR = "(300(E12.3,1X))"            # xfw, wave3d, xfa, asper3d
FMT_DISK_NODE = "(E12.6E2,3X,E12.6E2)"
FMT_DISK_ELEM = "(4(I6,3X))"
FMT_V51 = "(E16.9,100(3X,E16.9))"        # v5.1 files: E16.9 then 3X,E16.9 per value


def cestatii_format(n_elements: int) -> str:
    """Run-time format of cestatii.dat (suspension.f advance_susp).

    The legacy code writes the element count with ``I1`` into the format text,
    so it works for at most 9 elements (spec section 6, item 9).
    """
    if not 0 <= n_elements <= 9:
        raise ValueError("cestatii.dat holds at most 9 contact elements (I1 count in the format)")
    return f"(E15.9,3X,{n_elements}(I1,3X,E16.9,3X,E16.9,3X),2(E16.9,3X))"


# ----------------------------------------------------------------------------
# file descriptions
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Column:
    """One column of an output file: short name, unit, meaning (from the spec)."""
    name: str
    unit: str
    description: str
    integer: bool = False


@dataclass(frozen=True)
class FileSpec:
    """One legacy output file: name, Fortran unit, write-schedule group, columns, format."""
    filename: str
    unit: int | None
    group: str            # write schedule 'A', 'B', 'C', 'D' (spec section 0)
    columns: tuple[Column, ...]
    fmt: str
    description: str = ""
    dialect: str = "6.4"

    @property
    def stem(self) -> str:
        return self.filename[:-4] if self.filename.endswith(".dat") else self.filename

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.columns)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(c.unit for c in self.columns)

    def index(self, name: str) -> int:
        """0-based position of a column name."""
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(f"{self.filename} has no column {name!r}; columns: "
                           f"{', '.join(self.names)}") from None

    @property
    def format(self) -> FortranFormat:
        return fortran_format(self.fmt)


def _cols(*items) -> tuple[Column, ...]:
    out = []
    for it in items:
        if isinstance(it, Column):
            out.append(it)
        else:
            out.append(Column(*it))
    return tuple(out)


T = ("t", "s", "time after the step")

LEGACY_FILES: dict[str, FileSpec] = {}


def _add(spec: FileSpec, table: dict[str, FileSpec]) -> None:
    table[spec.stem] = spec


for _s in [
    FileSpec("fhhist.dat", 51, "A", _cols(
        T,
        ("fh", "m", "nominal FH hmin*hm: zero-recess plane spacing at the trailing-edge centre"),
        ("pitch", "rad", "pitch hp"),
        ("roll", "rad", "roll, IDEMA sign (-hyy)"),
        ("zc", "m", "zc*hm: reference-plane spacing at the pivot"),
        ("clearance", "m", "minimum node clearance (1e22 when no node is below 1e30)"),
        ("x_clearance", "m", "x of the minimum clearance, from the leading-edge inner corner"),
        ("y_clearance", "m", "y of the minimum clearance"),
    ), FMT_101, "flying attitude (spec 1.1)"),
    FileSpec("wload.dat", 52, "A", _cols(
        T,
        ("f", "N", "net ABS force"),
        ("xf", "1", "force centre x from the leading edge / L"),
        ("yf", "1", "force centre y from the centre line / L"),
        ("fp", "N", "positive force fp*9.81"),
        ("xfp", "1", "positive-force centre x / L"),
        ("yfp", "1", "positive-force centre y / L"),
        ("fn", "N", "negative force fn*9.81 (includes electrostatic force*9.81)"),
        ("xfn", "1", "negative-force centre x / L"),
        ("yfn", "1", "negative-force centre y / L"),
    ), FMT_101, "air-bearing force (spec 1.2)"),
    FileSpec("cpressures.dat", 53, "A", _cols(
        T,
        ("p_contact_max", "p0", "maximum asperity contact pressure f_maxcrp (units of p0)"),
        ("p_impact_max", "kPa", "maximum impact pressure f_maximp (raw BEM pressure)"),
    ), FMT_101, "maximum contact pressures (spec 1.3)"),
    FileSpec("contact.dat", 54, "A", _cols(
        T,
        ("f", "N", "asperity contact force fcr"),
        ("pitch_moment", "N m", "txr, about the pivot incl. friction lever"),
        ("roll_moment", "N m", "tyr, about the pivot"),
        ("area_ratio", "1", "aratio, real/apparent contact area"),
    ), FMT_101, "asperity (GW) contact (spec 1.4)"),
    FileSpec("impact.dat", 55, "A", _cols(
        T,
        ("f", "N", "bulk interference force fcont"),
        ("pitch_moment", "N m", "fsctx (defective, N 8.5)"),
        ("roll_moment", "N m", "fscty (defective, N 8.5)"),
        ("area_ratio", "1", "aratio1 (always 0)"),
    ), FMT_101, "bulk interference (BEM) force (spec 1.5)"),
    FileSpec("imf.dat", 56, "A", _cols(
        T,
        ("f", "N", "intermolecular force fvdw, positive = repulsive"),
        ("pitch_moment", "N m", "yfvdw, lever x from the leading edge"),
        ("roll_moment", "N m", "xfvdw, lever y - W/2"),
    ), FMT_101, "intermolecular force (spec 1.6)"),
    FileSpec("electro.dat", 57, "A", _cols(
        T,
        ("f", "N", "electrostatic force felecst (<= 0)"),
        ("pitch_moment", "N m", "telecst, about the pivot x"),
        ("roll_moment", "N m", "relecst, about y = W/2 + yg"),
    ), FMT_101, "electrostatic force (spec 1.7)"),
    FileSpec("hpoint.dat", 41, "A", _cols(
        T, *[(f"h{k}", "m", f"slider spacing above the mean disk plane at POI {k}")
             for k in range(1, 5)]), FMT_101, "spacing at the 4 points of interest (spec 1.8)"),
    FileSpec("hfloor.dat", 42, "A", _cols(
        T, *[(f"floor{k}", "m", f"disk surface elevation under POI {k}")
             for k in range(1, 5)]), FMT_101, "disk floor under the POIs (spec 1.9)"),
    FileSpec("slider.dat", 61, "B", _cols(
        T,
        ("fldz", "mN", "right-hand side of the uz DOF in the Newmark solve"),
        ("ux", "mm", "ux - xslider0"),
        ("uy", "mm", "uy - yslider0"),
        ("uz", "mm", "uz - zslider0"),
        ("rotx", "rad", "rotx - rslider0"),
        ("roty", "rad", "roty - pslider0"),
        ("rotz", "rad", "rotz - yawslider0"),
    ), FMT_SLIDER, "suspension slider DOFs (spec 1.10)"),
    FileSpec("lultab.dat", 63, "B", _cols(
        T,
        Column("ramp_status", "-", "1 on ramp", integer=True),
        ("tab_z", "mm", "u_tab - ztab0"),
        ("ramp_force", "mN", "ramp contact force (0 if tensile)"),
        ("dact", "rad", "actuator angle used during the step"),
        ("ramp_z", "mm", "ramp height under the tab - ztab0"),
        ("ramp_v", "mm/s", "ramp-profile velocity"),
        ("ramp_a", "mm/s^2", "ramp-profile acceleration"),
    ), FMT_LULTAB, "L/UL tab and ramp (spec 1.12)"),
    FileSpec("beam.dat", 64, "B", _cols(
        T,
        ("flex_x", "mm", "displacement of DOF i_dofflx"),
        ("flex_y", "mm", "displacement of DOF i_doffly"),
        ("beam_x", "mm", "displacement of DOF i_doflbx"),
        ("beam_y", "mm", "displacement of DOF i_doflby"),
    ), FMT_BEAM, "load beam / flexure DOFs (spec 1.13)"),
    FileSpec("actuator.dat", 65, "C", _cols(
        T,
        ("ra", "m", "radius"),
        ("v", "m/s", "vact*xact"),
        ("a", "m/s^2", "aact*xact"),
        ("skew", "deg", "skew, internal sign = -IDEMA"),
        ("skew_eff", "deg", "effective skew skeeft, internal sign"),
        ("rpm", "rpm", "disk speed"),
    ), FMT_ACTUATOR, "actuator (spec 1.14)"),
    FileSpec("disk_atd.dat", 71, "D", _cols(
        T,
        ("acc", "m/s^2", "-acc_val, applied acceleration"),
        ("w", "m", "disk displacement under the slider w_trn"),
        ("slope_x", "rad", "Dw_x_susp, disk slope along the suspension x axis"),
        ("slope_y", "rad", "Dw_y_susp, disk slope along the suspension y axis"),
        ("ramp_contact", "model", "ramp_cntf, disk-ramp limiter contact multiplier"),
    ), FMT_101, "disk attitude (spec 1.15)"),
]:
    _add(_s, LEGACY_FILES)

V51_FILES: dict[str, FileSpec] = {}
_DOF = ("x", "y", "z", "rotx", "roty", "rotz")
_DOF_UNIT = ("mm", "mm", "mm", "rad", "rad", "rad")
for _s in [
    # Decision: attitude.dat follows schedule C (a t = 0 row, then every
    # accepted coarse step and every fine sub-step): legacy-outputs.md section 4
    # lists "no t = 0 row" as a difference of the public slider.dat from it.
    FileSpec("attitude.dat", None, "C", _cols(
        T,
        *[(f"u{n}" if not n.startswith("rot") else n, u, f"slider {n} displacement")
          for n, u in zip(_DOF, _DOF_UNIT)],
        *[(f"v{n}" if not n.startswith("rot") else f"v_{n}", u + "/s", f"slider {n} velocity")
          for n, u in zip(_DOF, _DOF_UNIT)],
        *[(f"a{n}" if not n.startswith("rot") else f"a_{n}", u + "/s^2", f"slider {n} acceleration")
          for n, u in zip(_DOF, _DOF_UNIT)],
    ), FMT_V51, "slider DOFs with velocities and accelerations (v5.1)", "5.1"),
    FileSpec("cpressures.dat", None, "A", _cols(
        T,
        ("p_contact_max", "atm", "maximum contact pressure"),
        ("p_impact_max", "atm", "maximum impact pressure"),
    ), FMT_V51, "maximum contact pressures (v5.1 units)", "5.1"),
    FileSpec("imf.dat", None, "A", _cols(
        T,
        ("f", "mN", "intermolecular force"),
        ("pitch_moment", "mN mm", "pitch moment about the slider centre"),
        ("roll_moment", "mN mm", "roll moment about the slider centre"),
    ), FMT_V51, "intermolecular force (v5.1 units)", "5.1"),
    FileSpec("lultab.dat", None, "B", _cols(
        T,
        Column("ramp_status", "-", "ramp contact status", integer=True),
        ("tab_z", "mm", "tab displacement"),
        ("ramp_force", "mN", "ramp contact force"),
        ("dact", "rad", "actuator angle"),
        ("ramp_z", "mm", "ramp height at dact"),
    ), "(E16.9,3X,I1,4(3X,E16.9))", "L/UL tab and ramp (v5.1)", "5.1"),
    FileSpec("shock.dat", None, "D", _cols(
        T,
        ("acc", "G", "acceleration magnitude"),
        ("disk_z", "mm", "disk z displacement"),
        ("disk_roll", "rad", "disk roll"),
        ("disk_pitch", "rad", "disk pitch"),
    ), FMT_V51, "shock and disk motion (v5.1)", "5.1"),
]:
    _add(_s, V51_FILES)

# Decision (dynamics-def-v51.md "v5.1 output set"): the v5.1 lultab.dat row
# has an integer status; the page gives the number format as "E16.9, then
# 3X,E16.9 per value", but the status is an integer flag in both versions, so
# it is written with the 6.4 tab format's I1 (the 6.4 file's layout, minus the
# two ramp-profile columns).

#: canonical order of the time-history files (spec section 1, then v5.1 additions)
TIME_HISTORY_ORDER: tuple[str, ...] = (
    "fhhist", "wload", "cpressures", "contact", "impact", "imf", "electro",
    "hpoint", "hfloor", "slider", "cestatii", "lultab", "beam", "actuator",
    "disk_atd", "w_disk", "disk_intf", "w_FDB", "attitude", "shock",
)

#: field / snapshot files (spec section 2) and their formats
FIELD_FILES: dict[str, str] = {
    "x": FMT_GRID, "y": FMT_GRID, "topog": FMT_FIELD,
    "press1": FMT_FIELD, "press2": FMT_FIELD, "press3": FMT_FIELD, "press4": FMT_FIELD,
    "presf_ABS": FMT_FIELD, "presf_cont": FMT_FIELD, "disktop": FMT_FIELD,
    "disktop1": FMT_DISKTOP_K, "disktop2": FMT_DISKTOP_K, "disktop3": FMT_DISKTOP_K,
    "xfw": FMT_FLOOR, "wave3d": FMT_FLOOR, "xfa": FMT_FLOOR, "asper3d": FMT_FLOOR,
    "disk_node": FMT_DISK_NODE, "disk_elem": FMT_DISK_ELEM,
}


def cestatii_spec(n_elements: int) -> FileSpec:
    """cestatii.dat for ``n_elements`` contact elements (spec 1.11; same in v5.1)."""
    cols = [Column(*T)]
    for k in range(1, n_elements + 1):
        what = "dimple" if k == 1 else f"limiter {k - 1}"
        cols.append(Column(f"status{k}", "-", f"element {k} ({what}) 1 closed, 0 open", integer=True))
        cols.append(Column(f"spacing{k}", "mm", f"element {k} spacing u_cu - u_cd + f_cedist"))
        cols.append(Column(f"force{k}", "mN", f"element {k} contact force (negative printed as 0)"))
    return FileSpec("cestatii.dat", 62, "B", tuple(cols), cestatii_format(n_elements),
                    "dimple/limiter contact elements (spec 1.11)")


def vector_spec(stem: str, n_values: int) -> FileSpec:
    """w_disk.dat / disk_intf.dat / w_FDB.dat with ``n_values`` values after t (spec 1.16-1.17)."""
    if stem == "w_disk":
        unit, fmt, desc = 72, FMT_WIDE, "all disk DOFs (spec 1.16)"
    elif stem == "disk_intf":
        unit, fmt, desc = 73, FMT_INTF, "disk-hub interface displacements (spec 1.17)"
    elif stem == "w_FDB":
        unit, fmt, desc = 74, FMT_WIDE, "fluid-bearing node DOFs (spec 1.17)"
    else:
        raise KeyError(stem)
    cols = (Column(*T),) + tuple(Column(f"dof{k}", "SI", f"value {k}") for k in range(1, n_values + 1))
    return FileSpec(f"{stem}.dat", unit, "D", cols, fmt, desc)


def file_spec(name: str, dialect: str = "6.4", n_contact_elements: int | None = None,
              n_values: int | None = None) -> FileSpec:
    """The :class:`FileSpec` of a time-history file (``'fhhist'`` or ``'fhhist.dat'``)."""
    stem = name[:-4] if name.endswith(".dat") else name
    if stem == "cestatii":
        if n_contact_elements is None:
            raise ValueError("cestatii.dat needs the number of contact elements")
        return cestatii_spec(n_contact_elements)
    if stem in ("w_disk", "disk_intf", "w_FDB"):
        if n_values is None:
            raise ValueError(f"{stem}.dat needs the number of values per row")
        return vector_spec(stem, n_values)
    if dialect == "5.1" and stem in V51_FILES:
        return V51_FILES[stem]
    if stem in LEGACY_FILES:
        return LEGACY_FILES[stem]
    if stem in V51_FILES:
        return V51_FILES[stem]
    raise KeyError(f"unknown output file {name!r}")


# ----------------------------------------------------------------------------
# which files a run writes (spec section 3)
# ----------------------------------------------------------------------------

@dataclass(frozen=True)
class OutputOptions:
    """The deck options that decide which output files exist (spec section 3).

    ``dialect`` is ``"6.4"`` for a run read from ``dynluls.def`` and ``"5.1"``
    for one read from ``dynamics.def``.  The ``n_*`` sizes fix the width of
    the files whose row length depends on the model.
    """
    dialect: str = "6.4"
    luls_opt: int = 0
    outp_opt: int = 0
    disk_opt: int = 0
    data_opt_disk: int = 0
    supp_opt: int = 0
    data_opt_supp: int = 0
    n_contact_elements: int = 1
    n_disk_dofs: int = 0
    n_disk_intf_dofs: int = 0
    n_fdb_values: int = 0

    def __post_init__(self):
        if self.dialect not in ("6.4", "5.1"):
            raise ValueError(f"dialect must be '6.4' or '5.1', not {self.dialect!r}")

    @classmethod
    def from_deck(cls, deck, n_disk_dofs: int = 0, n_disk_intf_dofs: int = 0,
                  n_fdb_values: int = 0) -> "OutputOptions":
        """Options of a :class:`~cml_dluls.io.deck.Deck` (dialect from ``deck.source``).

        The model sizes (disk DOFs, interface DOFs, fluid-bearing values) are
        known only once the models are built, so they are passed in.
        """
        src = getattr(deck, "source", None)
        dialect = getattr(src, "dialect", None) or "6.4"
        luls, disk, supp = deck.luls, deck.disk, deck.support
        return cls(dialect=dialect, luls_opt=int(luls.luls_opt), outp_opt=int(luls.outp_opt),
                   disk_opt=int(disk.disk_opt), data_opt_disk=int(disk.data_opt_disk),
                   supp_opt=int(supp.supp_opt), data_opt_supp=int(supp.data_opt_supp),
                   n_contact_elements=len(deck.suspension.elements),
                   n_disk_dofs=n_disk_dofs, n_disk_intf_dofs=n_disk_intf_dofs,
                   n_fdb_values=n_fdb_values)


def files_for_options(opts: OutputOptions) -> list[FileSpec]:
    """Time-history files opened by a run with these options (spec section 3).

    Every 6.4 run opens hpoint, hfloor, fhhist, wload, cpressures, contact,
    impact, imf, electro, slider, cestatii, lultab, beam and actuator;
    ``luls_opt = 0`` adds disk_atd; w_disk needs also ``disk_opt = 1`` and
    ``data_opt_disk = 1``; disk_intf and w_FDB need ``supp_opt != 0`` and
    ``data_opt_supp = 1`` (init.f opens them whatever disk_opt is; spec 6.10).
    A v5.1 run writes the same set plus attitude.dat, and shock.dat when
    ``luls_opt = 0`` (the shock.dat row of spec section 4 "only when
    luls_opt = 0").
    """
    d = opts.dialect
    specs = [file_spec(s, d) for s in ("hpoint", "hfloor", "fhhist", "wload", "cpressures",
                                        "contact", "impact", "imf", "electro", "slider")]
    specs.append(cestatii_spec(opts.n_contact_elements))
    specs += [file_spec(s, d) for s in ("lultab", "beam", "actuator")]
    if opts.luls_opt == 0:
        specs.append(LEGACY_FILES["disk_atd"])
        if opts.disk_opt == 1 and opts.data_opt_disk == 1:
            specs.append(vector_spec("w_disk", opts.n_disk_dofs))
        if opts.supp_opt != 0 and opts.data_opt_supp == 1:
            specs.append(vector_spec("disk_intf", 3 * opts.n_disk_intf_dofs))
            specs.append(vector_spec("w_FDB", opts.n_fdb_values))
    if d == "5.1":
        specs.append(V51_FILES["attitude"])
        if opts.luls_opt == 0:
            specs.append(V51_FILES["shock"])
    return specs


# ----------------------------------------------------------------------------
# write schedule (spec section 0, "Write schedule groups")
# ----------------------------------------------------------------------------

#: the moments at which the time stepper writes rows
EVENTS = ("start", "coarse", "substep", "interval_end")

_SCHEDULE = {
    # group: events written
    "A": {"start", "coarse", "interval_end"},        # one row per coarse interval in fine mode
    "B": {"coarse", "substep"},                      # no t = 0 row; every fine sub-step
    "C": {"start", "coarse", "substep"},
    "D": {"start", "coarse", "interval_end"},        # disk_atd (and v5.1 shock.dat)
}
_SCHEDULE_D = {
    "w_disk": {"coarse", "interval_end"},            # no t = 0 row
    "disk_intf": {"coarse"},                         # coarse steps only
    "w_FDB": {"coarse"},
}


def writes_at(spec: FileSpec, event: str) -> bool:
    """Whether a file gets a row at ``event`` (spec section 0).

    Events: ``"start"`` (the t = 0 row), ``"coarse"`` (a normal step of size
    dt), ``"substep"`` (one fine sub-step after a crash/non-convergence),
    ``"interval_end"`` (the end of a fine-stepped coarse interval, after its
    last sub-step).  Group A: t = 0, coarse steps and one row per fine
    interval; B: coarse steps and every sub-step, no t = 0 row; C: t = 0,
    coarse steps and every sub-step; D: disk_atd (v5.1 shock.dat) t = 0,
    coarse, once per fine interval; w_disk coarse and once per fine interval;
    disk_intf and w_FDB coarse steps only.
    """
    if event not in EVENTS:
        raise ValueError(f"event must be one of {EVENTS}, not {event!r}")
    events = _SCHEDULE_D.get(spec.stem) or _SCHEDULE[spec.group]
    return event in events


# ----------------------------------------------------------------------------
# streaming writers
# ----------------------------------------------------------------------------

class TimeHistoryWriter:
    """One open time-history file; every :meth:`write` appends one ``WRITE`` and flushes.

    ``write(t, a, b, ...)`` takes the values in column order;
    ``write_named(t=..., fh=...)`` takes them by column name (all required).
    Integer columns (status flags) are written with ``I1``.  Vector files
    (w_disk, ...) accept ``write(t, array)``.
    """

    def __init__(self, path: str | os.PathLike, spec: FileSpec, flush: bool = True):
        self.path = Path(path)
        self.spec = spec
        self._fmt = spec.format
        self._n = len(spec.columns)
        self._flush = flush
        self._int_cols = tuple(i for i, c in enumerate(spec.columns) if c.integer)
        self._fh: IO[str] | None = open(self.path, "w", newline="\n", encoding="ascii")
        self.rows = 0

    def _line(self, values: Sequence) -> str:
        if len(values) != self._n:
            if len(values) == 2 and self.spec.group == "D" and self.spec.stem in ("w_disk", "disk_intf", "w_FDB"):
                values = [values[0], *np.asarray(values[1], dtype=float).ravel().tolist()]
            if len(values) != self._n:
                raise ValueError(f"{self.spec.filename}: {len(values)} values, expected {self._n} "
                                 f"({', '.join(self.spec.names)})")
        if self._int_cols:
            values = list(values)
            for i in self._int_cols:
                values[i] = int(values[i])
        return self._fmt.write(values)

    def write(self, *values) -> None:
        """Append one row (values in column order, in the column units)."""
        if self._fh is None:
            raise ValueError(f"{self.spec.filename} is closed")
        self._fh.write(self._line(values) + "\n")
        self.rows += 1
        if self._flush:
            self._fh.flush()

    def write_named(self, **values) -> None:
        """Append one row given by column name."""
        names = self.spec.names
        missing = [n for n in names if n not in values]
        extra = [k for k in values if k not in names]
        if missing or extra:
            raise KeyError(f"{self.spec.filename}: missing columns {missing}, unknown {extra}")
        self.write(*[values[n] for n in names])

    def write_rows(self, rows: np.ndarray) -> None:
        """Append many rows at once (a 2-D array, columns in order)."""
        if self._fh is None:
            raise ValueError(f"{self.spec.filename} is closed")
        arr = np.asarray(rows, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != self._n:
            raise ValueError(f"{self.spec.filename}: rows must be N x {self._n}")
        if arr.shape[0] == 0:
            return
        text = "\n".join(self._fmt.write_rows(arr)) + "\n"
        self._fh.write(text)
        self.rows += arr.shape[0]
        if self._flush:
            self._fh.flush()

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    @property
    def closed(self) -> bool:
        return self._fh is None


class OutputSet:
    """The legacy output files of one run, open for writing (spec sections 1 and 3).

    ``OutputSet(directory, OutputOptions(...))`` creates (truncates) every file
    the options call for, as the legacy ``initws`` does with STATUS='UNKNOWN'
    and REWIND; files opened but never written stay empty.  Access a file's
    writer with ``out["fhhist"]`` (or ``out["fhhist.dat"]``) and write rows
    with ``out["fhhist"].write(t, ...)`` or ``out.write("fhhist", t, ...)``.
    The write schedule (groups A-D of spec section 0: which step writes which
    file) is the time stepper's; :attr:`GROUPS` lists the files per group.

    Use as a context manager, or call :meth:`close`.  Rows are flushed as they
    are written.
    """

    def __init__(self, directory: str | os.PathLike, options: OutputOptions | None = None,
                 flush: bool = True):
        self.directory = Path(directory)
        self.options = options or OutputOptions()
        self.directory.mkdir(parents=True, exist_ok=True)
        self.writers: dict[str, TimeHistoryWriter] = {}
        try:
            for spec in files_for_options(self.options):
                self.writers[spec.stem] = TimeHistoryWriter(self.directory / spec.filename, spec, flush)
            # pressure snapshots press1..4: created when outp_opt != 0 (init.f),
            # filled (and closed) by write_pressure_snapshot when outp_opt = 1
            self._press_pending: set[int] = set()
            if self.options.outp_opt != 0:
                for k in range(1, 5):
                    (self.directory / f"press{k}.dat").open("w").close()
                    self._press_pending.add(k)
        except BaseException:
            self.close()
            raise

    # -- access -------------------------------------------------------------
    def __getitem__(self, name: str) -> TimeHistoryWriter:
        stem = name[:-4] if name.endswith(".dat") else name
        try:
            return self.writers[stem]
        except KeyError:
            raise KeyError(f"output file {name!r} is not written by this run "
                           f"(open: {', '.join(self.writers)})") from None

    def __contains__(self, name: str) -> bool:
        stem = name[:-4] if name.endswith(".dat") else name
        return stem in self.writers

    def __iter__(self):
        return iter(self.writers)

    def write(self, name: str, *values) -> None:
        self[name].write(*values)

    def write_named(self, name: str, **values) -> None:
        self[name].write_named(**values)

    def due(self, event: str) -> list[str]:
        """The open files that get a row at ``event`` (:func:`writes_at`)."""
        return [stem for stem, w in self.writers.items() if writes_at(w.spec, event)]

    @property
    def groups(self) -> dict[str, list[str]]:
        """Open files per write-schedule group ('A', 'B', 'C', 'D')."""
        out: dict[str, list[str]] = {}
        for stem, w in self.writers.items():
            out.setdefault(w.spec.group, []).append(stem)
        return out

    # -- snapshots ------------------------------------------------------------
    def write_pressure_snapshot(self, k: int, rows: np.ndarray) -> None:
        """Fill press{k}.dat once (spec section 2): ny rows x nx values of P - 1."""
        if k not in (1, 2, 3, 4):
            raise ValueError("pressure snapshots are press1..press4")
        if self.options.outp_opt != 1:
            raise ValueError("press1-4.dat are filled only with outp_opt = 1")
        if k not in self._press_pending:
            raise ValueError(f"press{k}.dat was already written")
        write_pressure_field(self.directory / f"press{k}.dat", rows)
        self._press_pending.discard(k)

    def close(self) -> None:
        for w in self.writers.values():
            w.close()

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# ----------------------------------------------------------------------------
# field and snapshot files (spec section 2)
# ----------------------------------------------------------------------------

def write_field(path: str | os.PathLike, rows, fmt: str = FMT_FIELD) -> None:
    """Write one ``WRITE`` per row of ``rows`` with the Fortran format ``fmt``.

    ``rows`` is a 2-D array (or a sequence of 1-D arrays of any lengths); a
    1-D array is one row.  Long rows wrap as the format's reversion dictates.
    """
    f = fortran_format(fmt)
    if isinstance(rows, np.ndarray) and rows.ndim == 1:
        rows = rows[None, :]
    lines: list[str]
    if isinstance(rows, np.ndarray) and rows.ndim == 2:
        lines = f.write_rows(rows)
    else:
        lines = [f.write(list(np.asarray(r).ravel().tolist())) for r in rows]
    with open(path, "w", newline="\n", encoding="ascii") as fh:
        if lines:
            fh.write("\n".join(lines) + "\n")


def write_grid_files(directory: str | os.PathLike, x, y) -> None:
    """x.dat and y.dat: normalised grid coordinates, one line each (written when ioldgrid = 0)."""
    d = Path(directory)
    write_field(d / "x.dat", np.asarray(x, dtype=float)[None, :], FMT_GRID)
    write_field(d / "y.dat", np.asarray(y, dtype=float)[None, :], FMT_GRID)


def write_topog(path: str | os.PathLike, rows) -> None:
    """topog.dat: nx rows (x index i) x ny values (y index j) of -hm*recess (m)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_FIELD)


def write_pressure_field(path: str | os.PathLike, rows) -> None:
    """press1-4.dat / presf_ABS.dat / presf_cont.dat: ny rows (j) x nx values (i)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_FIELD)


def write_final_fields(directory: str | os.PathLike, p_minus_1_rows, p_contact_rows,
                       disktop_rows=None) -> None:
    """End-of-run fields: presf_ABS.dat, presf_cont.dat and (with disk roughness) disktop.dat."""
    d = Path(directory)
    write_pressure_field(d / "presf_ABS.dat", p_minus_1_rows)
    write_pressure_field(d / "presf_cont.dat", p_contact_rows)
    if disktop_rows is not None:
        write_field(d / "disktop.dat", np.asarray(disktop_rows, dtype=float), FMT_FIELD)


def write_disktop(path: str | os.PathLike, rows, snapshot: bool = False) -> None:
    """disktop.dat (``1010(E16.9,1X)``) or, with ``snapshot``, disktop1-3.dat (``300(E16.9,1X)``)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_DISKTOP_K if snapshot else FMT_FIELD)


def write_floor_samples(directory: str | os.PathLike, kind: str, abscissae, elevation_rows) -> None:
    """xfw.dat + wave3d.dat (kind 'wave') or xfa.dat + asper3d.dat (kind 'asper'), ``300(E12.3,1X)``."""
    d = Path(directory)
    names = {"wave": ("xfw.dat", "wave3d.dat"), "asper": ("xfa.dat", "asper3d.dat")}[kind]
    write_field(d / names[0], np.asarray(abscissae, dtype=float)[None, :], FMT_FLOOR)
    write_field(d / names[1], np.asarray(elevation_rows, dtype=float), FMT_FLOOR)


def write_disk_mesh(directory: str | os.PathLike, r, theta, elements) -> None:
    """disk_node.dat (r, theta per line, ``E12.6E2,3X,E12.6E2``) and disk_elem.dat (``4(I6,3X)``)."""
    d = Path(directory)
    nodes = np.column_stack([np.asarray(r, dtype=float), np.asarray(theta, dtype=float)])
    write_field(d / "disk_node.dat", nodes, FMT_DISK_NODE)
    write_field(d / "disk_elem.dat", np.asarray(elements, dtype=np.int64), FMT_DISK_ELEM)
