"""The catalogue of the legacy output files: every file's columns, units and format.

Section numbers (§7.x) are those of ``docs/file-formats.md`` section 7 (the
output files); the v5.1 output set is described in ``docs/file-formats.md``
§3 ("v5.1 output set").

* :class:`FileSpec` names one time-history file: its Fortran unit, its
  write-schedule group (§7.0), its columns (:class:`Column`: name, unit,
  meaning) and its gfortran format.  Writers (:mod:`.writers`) and readers
  (:mod:`cml_dluls.io.results`, the ``mfiles_py`` figures) both take the
  column names from here.
* :data:`LEGACY_FILES` is the 6.4 set (§7.1), :data:`V51_FILES` the v5.1 set;
  :func:`cestatii_spec` and :func:`vector_spec` build the files whose width
  depends on the model; :func:`file_spec` finds a file by name and dialect.
* :data:`FIELD_FILES`: the formats of the field and snapshot files (§7.2).

Every value is listed in the file's own unit and sign convention.  Where a
v5.1 file and a 6.4 file share a name (``cpressures``, ``imf``, ``lultab``;
``cestatii`` has the same columns in both) the v5.1 layout belongs to runs
read from ``dynamics.def`` and the 6.4 layout to runs read from
``dynluls.def`` (``docs/file-formats.md`` §3).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..fortran_format import FortranFormat, fortran_format

__all__ = [
    "Column", "FileSpec", "LEGACY_FILES", "V51_FILES", "TIME_HISTORY_ORDER", "FIELD_FILES",
    "file_spec", "cestatii_spec", "cestatii_format", "vector_spec", "TIMESTEP_FILE",
    "FMT_101", "FMT_SLIDER", "FMT_LULTAB", "FMT_BEAM", "FMT_ACTUATOR", "FMT_WIDE", "FMT_INTF",
    "FMT_GRID", "FMT_FIELD", "FMT_DISKTOP_K", "FMT_FLOOR", "FMT_DISK_NODE", "FMT_DISK_ELEM",
    "FMT_V51",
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
    so it works for at most 9 elements (§7.6, item 9).
    """
    if not 0 <= n_elements <= 9:
        raise ValueError("cestatii.dat holds at most 9 contact elements (I1 count in the format)")
    return f"(E15.9,3X,{n_elements}(I1,3X,E16.9,3X,E16.9,3X),2(E16.9,3X))"


@dataclass(frozen=True)
class Column:
    """One column of an output file: short name, unit, meaning."""
    name: str
    unit: str
    description: str
    integer: bool = False


@dataclass(frozen=True)
class FileSpec:
    """One legacy output file: name, Fortran unit, write-schedule group, columns, format."""
    filename: str
    unit: int | None
    group: str            # write schedule 'A', 'B', 'C', 'D' (§7.0)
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
    ), FMT_101, "flying attitude (§7.1.1)"),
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
    ), FMT_101, "air-bearing force (§7.1.2)"),
    FileSpec("cpressures.dat", 53, "A", _cols(
        T,
        ("p_contact_max", "p0", "maximum asperity contact pressure f_maxcrp (units of p0)"),
        ("p_impact_max", "kPa", "maximum impact pressure f_maximp (raw BEM pressure)"),
    ), FMT_101, "maximum contact pressures (§7.1.3)"),
    FileSpec("contact.dat", 54, "A", _cols(
        T,
        ("f", "N", "asperity contact force fcr"),
        ("pitch_moment", "N m", "txr, about the pivot incl. friction lever"),
        ("roll_moment", "N m", "tyr, about the pivot"),
        ("area_ratio", "1", "aratio, real/apparent contact area"),
    ), FMT_101, "asperity (GW) contact (§7.1.4)"),
    FileSpec("impact.dat", 55, "A", _cols(
        T,
        ("f", "N", "bulk interference force fcont"),
        ("pitch_moment", "N m", "fsctx (defective, docs/numerics.md §8.5)"),
        ("roll_moment", "N m", "fscty (defective, docs/numerics.md §8.5)"),
        ("area_ratio", "1", "aratio1 (always 0)"),
    ), FMT_101, "bulk interference (BEM) force (§7.1.5)"),
    FileSpec("imf.dat", 56, "A", _cols(
        T,
        ("f", "N", "intermolecular force fvdw, positive = repulsive"),
        ("pitch_moment", "N m", "yfvdw, lever x from the leading edge"),
        ("roll_moment", "N m", "xfvdw, lever y - W/2"),
    ), FMT_101, "intermolecular force (§7.1.6)"),
    FileSpec("electro.dat", 57, "A", _cols(
        T,
        ("f", "N", "electrostatic force felecst (<= 0)"),
        ("pitch_moment", "N m", "telecst, about the pivot x"),
        ("roll_moment", "N m", "relecst, about y = W/2 + yg"),
    ), FMT_101, "electrostatic force (§7.1.7)"),
    FileSpec("hpoint.dat", 41, "A", _cols(
        T, *[(f"h{k}", "m", f"slider spacing above the mean disk plane at POI {k}")
             for k in range(1, 5)]), FMT_101, "spacing at the 4 points of interest (§7.1.8)"),
    FileSpec("hfloor.dat", 42, "A", _cols(
        T, *[(f"floor{k}", "m", f"disk surface elevation under POI {k}")
             for k in range(1, 5)]), FMT_101, "disk floor under the POIs (§7.1.9)"),
    FileSpec("slider.dat", 61, "B", _cols(
        T,
        ("fldz", "mN", "right-hand side of the uz DOF in the Newmark solve"),
        ("ux", "mm", "ux - xslider0"),
        ("uy", "mm", "uy - yslider0"),
        ("uz", "mm", "uz - zslider0"),
        ("rotx", "rad", "rotx - rslider0"),
        ("roty", "rad", "roty - pslider0"),
        ("rotz", "rad", "rotz - yawslider0"),
    ), FMT_SLIDER, "suspension slider DOFs (§7.1.10)"),
    FileSpec("lultab.dat", 63, "B", _cols(
        T,
        Column("ramp_status", "-", "1 on ramp", integer=True),
        ("tab_z", "mm", "u_tab - ztab0"),
        ("ramp_force", "mN", "ramp contact force (0 if tensile)"),
        ("dact", "rad", "actuator angle used during the step"),
        ("ramp_z", "mm", "ramp height under the tab - ztab0"),
        ("ramp_v", "mm/s", "ramp-profile velocity"),
        ("ramp_a", "mm/s^2", "ramp-profile acceleration"),
    ), FMT_LULTAB, "L/UL tab and ramp (§7.1.12)"),
    FileSpec("beam.dat", 64, "B", _cols(
        T,
        ("flex_x", "mm", "displacement of DOF i_dofflx"),
        ("flex_y", "mm", "displacement of DOF i_doffly"),
        ("beam_x", "mm", "displacement of DOF i_doflbx"),
        ("beam_y", "mm", "displacement of DOF i_doflby"),
    ), FMT_BEAM, "load beam / flexure DOFs (§7.1.13)"),
    FileSpec("actuator.dat", 65, "C", _cols(
        T,
        ("ra", "m", "radius"),
        ("v", "m/s", "vact*xact"),
        ("a", "m/s^2", "aact*xact"),
        ("skew", "deg", "skew, internal sign = -IDEMA"),
        ("skew_eff", "deg", "effective skew skeeft, internal sign"),
        ("rpm", "rpm", "disk speed"),
    ), FMT_ACTUATOR, "actuator (§7.1.14)"),
    FileSpec("disk_atd.dat", 71, "D", _cols(
        T,
        ("acc", "m/s^2", "-acc_val, applied acceleration"),
        ("w", "m", "disk displacement under the slider w_trn"),
        ("slope_x", "rad", "Dw_x_susp, disk slope along the suspension x axis"),
        ("slope_y", "rad", "Dw_y_susp, disk slope along the suspension y axis"),
        ("ramp_contact", "model", "ramp_cntf, disk-ramp limiter contact multiplier"),
    ), FMT_101, "disk attitude (§7.1.15)"),
]:
    _add(_s, LEGACY_FILES)

V51_FILES: dict[str, FileSpec] = {}
_DOF = ("x", "y", "z", "rotx", "roty", "rotz")
_DOF_UNIT = ("mm", "mm", "mm", "rad", "rad", "rad")
for _s in [
    # attitude.dat follows schedule C (a t = 0 row, then every accepted coarse
    # step and every fine sub-step): §7.4 lists "no t = 0 row" as a difference
    # of the public slider.dat from it.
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

# The v5.1 lultab.dat row has an integer status: docs/file-formats.md §3 gives
# the number format as "E16.9, then 3X,E16.9 per value", but the status is an
# integer flag in both versions, so it is written with the 6.4 tab format's I1
# (the 6.4 file's layout, minus the two ramp-profile columns).

#: canonical order of the time-history files (§7.1, then the v5.1 additions)
TIME_HISTORY_ORDER: tuple[str, ...] = (
    "fhhist", "wload", "cpressures", "contact", "impact", "imf", "electro",
    "hpoint", "hfloor", "slider", "cestatii", "lultab", "beam", "actuator",
    "disk_atd", "w_disk", "disk_intf", "w_FDB", "attitude", "shock",
)

#: field / snapshot files (§7.2) and their formats
FIELD_FILES: dict[str, str] = {
    "x": FMT_GRID, "y": FMT_GRID, "topog": FMT_FIELD,
    "press1": FMT_FIELD, "press2": FMT_FIELD, "press3": FMT_FIELD, "press4": FMT_FIELD,
    "presf_ABS": FMT_FIELD, "presf_cont": FMT_FIELD, "disktop": FMT_FIELD,
    "disktop1": FMT_DISKTOP_K, "disktop2": FMT_DISKTOP_K, "disktop3": FMT_DISKTOP_K,
    "xfw": FMT_FLOOR, "wave3d": FMT_FLOOR, "xfa": FMT_FLOOR, "asper3d": FMT_FLOOR,
    "disk_node": FMT_DISK_NODE, "disk_elem": FMT_DISK_ELEM,
}


#: timestep.dat (§7.7): one row per accepted step of a variable-step run (``--time-step
#: adaptive``), not part of the legacy set
TIMESTEP_FILE = FileSpec("timestep.dat", 80, "S", _cols(
    ("t", "s", "time after the accepted step"),
    ("dt", "s", "size of the accepted step"),
    ("error", "-", "scaled Zienkiewicz-Xie local error estimate of the step"),
    ("passes", "-", "coupling passes (suspension solves) of the accepted step"),
    ("reynolds", "-", "Reynolds iterations of the accepted step"),
    ("rejected", "-", "rejected attempts before the step was accepted"),
), "(E16.9,5(3X,E16.9))", "step-size history of a variable-step run (§7.7)")


def cestatii_spec(n_elements: int) -> FileSpec:
    """cestatii.dat for ``n_elements`` contact elements (§7.1.11; same in v5.1)."""
    cols = [Column(*T)]
    for k in range(1, n_elements + 1):
        what = "dimple" if k == 1 else f"limiter {k - 1}"
        cols.append(Column(f"status{k}", "-", f"element {k} ({what}) 1 closed, 0 open", integer=True))
        cols.append(Column(f"spacing{k}", "mm", f"element {k} spacing u_cu - u_cd + f_cedist"))
        cols.append(Column(f"force{k}", "mN", f"element {k} contact force (negative printed as 0)"))
    return FileSpec("cestatii.dat", 62, "B", tuple(cols), cestatii_format(n_elements),
                    "dimple/limiter contact elements (§7.1.11)")


def vector_spec(stem: str, n_values: int) -> FileSpec:
    """w_disk.dat / disk_intf.dat / w_FDB.dat with ``n_values`` values after t (§7.1.16-7.1.17)."""
    if stem == "w_disk":
        unit, fmt, desc = 72, FMT_WIDE, "all disk DOFs (§7.1.16)"
    elif stem == "disk_intf":
        unit, fmt, desc = 73, FMT_INTF, "disk-hub interface displacements (§7.1.17)"
    elif stem == "w_FDB":
        unit, fmt, desc = 74, FMT_WIDE, "fluid-bearing node DOFs (§7.1.17)"
    else:
        raise KeyError(stem)
    cols = (Column(*T),) + tuple(Column(f"dof{k}", "SI", f"value {k}") for k in range(1, n_values + 1))
    return FileSpec(f"{stem}.dat", unit, "D", cols, fmt, desc)


def file_spec(name: str, dialect: str = "6.4", n_contact_elements: int | None = None,
              n_values: int | None = None) -> FileSpec:
    """The :class:`FileSpec` of a time-history file (``'fhhist'`` or ``'fhhist.dat'``)."""
    stem = name[:-4] if name.endswith(".dat") else name
    if stem == "timestep":
        return TIMESTEP_FILE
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
