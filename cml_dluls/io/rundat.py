"""``run.dat``: CML Air (static "quick" solver) operating conditions.

Described in ``docs/file-formats.md`` §4.7; the reader follows (CML Air ``init.f90: READRUN``, ``OptionalParams.f90``).  The file is
positional: header and label lines are skipped by count, and in four places the
number of values read depends on the number of **words of the label line** above
them (Runs: ``sort`` if >= 4 words; Load: ``psa rsa usestiff`` and ``skp skr`` if
>= 4; Reynolds: ``accommodation`` if >= 6, ``mgnest`` if >= 7; Contact: Hamaker
``A B`` if >= 4, ``elecpot`` if >= 4).  :class:`RunDat` keeps those optional
values as ``None`` when absent, which is also how :func:`write_run_dat` decides
which label to write.  Values are in file units (SI; torques in uN*m; load in kg).

Extensions and decisions:

* the flying-td ``SBL_params`` block (3 lines after ``frcoe pratio``, read only by
  the modified quick code of ``cml-berkeley/flying-td``) is recognised by its
  header text and kept in :attr:`RunDat.sbl_params`; stock CML Air would misread it;
* count-driven lists (radii, skews, rpms, altitudes, grid sections, refinement
  regions) may continue on following lines, but the last line read must not hold
  extra values; fixed records ignore extra values as Fortran does;
* in "Additional Parameters" a names line and a values line of different length
  is an error (CML Air prints a warning and stops reading parameters).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

from ..errors import shown
from .listdirected import ListDirectedFile, _tokenize_record, format_list, parse_fortran_float, parse_fortran_int

__all__ = ["RunDat", "read_run_dat", "write_run_dat", "format_run_dat"]


@dataclass
class RunDat:
    """All values of a CML Air run.dat (``docs/file-formats.md`` §4.7), file units.

    Solution control: ``istiff`` (1 = stiffness matrix), ``isolv`` (0 fixed attitude,
    1 fly-height solution, 2 geometry only, 3 gap extrapolation), ``ioldgrid``,
    ``iadpt`` (0 fixed, 1 adaptive, 2 adaptive with new grid each case), ``isave``.
    Initial attitude: ``hm`` (m), ``pitch``, ``roll`` (rad).
    Runs: ``radii`` (m), ``skews`` (deg), ``rpms``, ``altitudes`` (m), ``radii_sort``.
    Air: ``p0`` (Pa), ``mean_free_path`` (m), ``viscosity`` (Pa s) - ignored by CML
    Air unless :attr:`use_standard_air` is 0.
    Load: ``load`` (kg), ``load_x``, ``load_y`` (m, offset of the load point from the
    slider centre), ``psa``, ``rsa`` (rad), ``use_stiffness``; ``pitch_torque``,
    ``roll_torque`` (uN m), ``emax``, ``pitch_stiffness``, ``roll_stiffness``.
    Grid: ``nx``, ``ny`` (CML Air rounds to 16k+1), ``nsx``, ``nsy``, ``isymm``,
    ``xnt``/``nxt`` (nsx-1 section end coordinates (m) / indices), ``dxr`` (nsx
    ratios), likewise ``ynt``, ``nyt``, ``dyr``.
    Adaptive grid: ``difmax_x``, ``decay_x``, ``ipmax_x``, ``iadaptmode_x``,
    ``difmax_y``, ``decay_y``, ``ipmax_y``.
    Mesh refinement: ``x_refine``, ``y_refine``: lists of ``(lower, upper, amount)``.
    Reynolds: ``ischeme``, ``imodel`` (1, 2 slip, 3 Fukui-Kaneko), ``akmax``,
    ``slip_beta``, ``slip_gamma``, ``accommodation``, ``mg_nest``.
    Contact: ``icmodel``, ``asp_std`` (m), ``asp_density`` (1/m^2), ``hamaker_a``,
    ``hamaker_b``, ``asp_radius`` (m), ``young``, ``yield_strength`` (Pa),
    ``elecpot`` (V), ``friction``, ``poisson``.
    Sensitivities: ``crown_inc``, ``camber_inc``, ``twist_inc`` (m),
    ``taper_length_inc`` (m), ``taper_angle_inc`` (rad), ``load_inc`` (kg),
    ``pitch_torque_inc``, ``roll_torque_inc`` (uN m), ``recess_inc`` (m), ``iwscale``.
    ``additional``: the "Additional Parameters" name -> value pairs, file order.
    ``comments``: the text after the Comments header (``None``: no such section).
    """

    title: str = "CML Version 6.056  RUN.DAT  4.24"
    subtitle: str = "REPORT BUGS TO INFO@CML.ME.BERKELEY.EDU"
    istiff: int = 0
    isolv: int = 1
    ioldgrid: int = 0
    iadpt: int = 1
    isave: int = 1
    hm: float = 1.0e-8
    pitch: float = 1.0e-4
    roll: float = 0.0
    radii: list[float] = field(default_factory=lambda: [0.027])
    skews: list[float] = field(default_factory=lambda: [0.0])
    rpms: list[float] = field(default_factory=lambda: [10000.0])
    altitudes: list[float] = field(default_factory=lambda: [0.0])
    radii_sort: int | None = 0
    p0: float = 101325.0
    mean_free_path: float = 6.35e-8
    viscosity: float = 1.806e-5
    load: float = 0.0025
    load_x: float = 0.0
    load_y: float = 0.0
    psa: float | None = 0.0
    rsa: float | None = 0.0
    use_stiffness: int | None = 0
    pitch_torque: float = 0.0
    roll_torque: float = 0.0
    emax: float = 1.0e-4
    pitch_stiffness: float | None = 0.0
    roll_stiffness: float | None = 0.0
    nx: int = 193
    ny: int = 193
    nsx: int = 1
    nsy: int = 1
    isymm: int = 0
    xnt: list[float] = field(default_factory=list)
    nxt: list[int] = field(default_factory=list)
    dxr: list[float] = field(default_factory=lambda: [1.0])
    ynt: list[float] = field(default_factory=list)
    nyt: list[int] = field(default_factory=list)
    dyr: list[float] = field(default_factory=lambda: [1.0])
    difmax_x: float = 100.0
    decay_x: float = 50.0
    ipmax_x: int = 0
    iadaptmode_x: int = 1
    difmax_y: float = 40.0
    decay_y: float = 50.0
    ipmax_y: int = 0
    x_refine: list[tuple[float, float, float]] = field(default_factory=list)
    y_refine: list[tuple[float, float, float]] = field(default_factory=list)
    ischeme: int = 2
    imodel: int = 3
    akmax: float = 1.0e-7
    slip_beta: float = 6.0
    slip_gamma: float = 6.0
    accommodation: float | None = 1.0
    mg_nest: int | None = 4
    icmodel: int = 0
    asp_std: float = 3.0e-10
    asp_density: float = 1.0e12
    hamaker_a: float | None = 1.0e-19
    hamaker_b: float | None = 1.0e-76
    asp_radius: float = 1.0e-8
    young: float = 1.0e10
    yield_strength: float = 1.0e12
    elecpot: float | None = 0.0
    friction: float = 0.3
    poisson: float = 0.3
    sbl_params: dict[str, float] | None = None
    crown_inc: float = 0.0
    camber_inc: float = 0.0
    twist_inc: float = 0.0
    taper_length_inc: float = 0.0
    taper_angle_inc: float = 0.0
    load_inc: float = 0.0
    pitch_torque_inc: float = 0.0
    roll_torque_inc: float = 0.0
    recess_inc: float = 0.0
    iwscale: int = 1
    additional: dict[str, float] = field(default_factory=dict)
    comments: str | None = None
    path: str | None = field(default=None, compare=False, repr=False)

    # -- optional parameters with CML Air's defaults (InitOptionalParams) --------
    def _param(self, key: str, default: float) -> float:
        # CML Air matches names by substring (ProcessParameter); 'do_humidity' is
        # tested before 'humidity'.
        for name, value in self.additional.items():
            if key == "humidity" and "do_humidity" in name:
                continue
            if key in name:
                return value
        return default

    @property
    def use_standard_air(self) -> bool:
        """CML Air default True: p0/mean free path/viscosity from the standard atmosphere."""
        return self._param("standard_air", 1.0) != 0.0

    @property
    def use_imf(self) -> bool:
        return self._param("use_imf", 0.0) != 0.0

    @property
    def output_shear(self) -> bool:
        return self._param("output_shear", 0.0) != 0.0

    @property
    def do_humidity(self) -> bool:
        return self._param("do_humidity", 0.0) != 0.0

    @property
    def temperature(self) -> float:
        """Air temperature (deg C), default 25."""
        return self._param("temperature", 25.0)

    @property
    def humidity(self) -> float:
        """Relative humidity (%), default 50."""
        return self._param("humidity", 50.0)


# ------------------------------------------------------------------ reading
class _R:
    def __init__(self, f: ListDirectedFile):
        self.f = f

    def header(self, what: str) -> str:
        return self.f.skip(what)

    def label_words(self, what: str) -> int:
        return len(self.f.skip(what).split())

    def _conv(self, tok, typ, name, line):
        try:
            v = parse_fortran_int(tok) if typ is int else parse_fortran_float(tok)
        except ValueError:
            kind = "an integer" if typ is int else "a number"
            raise self.f.error(f"'{name}' must be {kind}, found {shown(tok)}", line, name) from None
        if typ is float and not math.isfinite(v):
            raise self.f.error(f"'{name}' must be a finite number, found {shown(tok)}", line, name)
        return v

    def values(self, specs: Sequence[tuple[str, type]], what: str, exact: bool = False) -> list:
        """One list-directed READ; with ``exact`` the last line must hold no extra values."""
        f = self.f
        out: list = []
        if not specs:
            f.skip(what)
            return out
        while len(out) < len(specs):
            if f.at_end():
                name = specs[len(out)][0]
                raise f.error(f"{what}: missing value for '{name}' (end of file)", f.line_no, name)
            line = f.line_no
            tokens, _ = _tokenize_record(f.skip(what))
            need = len(specs) - len(out)
            if exact and len(tokens) > need:
                raise f.error(f"{what}: expected {len(specs)} value(s), found {len(out) + len(tokens)} "
                              "(does a count not match the values that follow?)", line, specs[-1][0])
            for tok in tokens[:need]:
                name, typ = specs[len(out)]
                out.append(self._conv(tok, typ, name, line))
        return out

    def one(self, names: str, what: str, typ=float) -> list:
        return self.values([(n, typ) for n in names.split()], what)

    def n_values(self, n: int, name: str, what: str, typ=float) -> list:
        return self.values([(f"{name}[{i + 1}]", typ) for i in range(n)], what, exact=True)


def _check_count(f, value, name, line, minimum=0):
    if value < minimum:
        raise f.error(f"'{name}' must be >= {minimum}, found {value}", line, name)


def _read(f: ListDirectedFile) -> RunDat:
    r = _R(f)
    d: dict[str, Any] = {}
    d["title"] = r.header("title line")
    d["subtitle"] = r.header("second header line")
    r.header("'Solution Control' header")
    r.header("'istiff isolv ...' label")
    d["istiff"], d["isolv"], d["ioldgrid"], d["iadpt"], d["isave"] = r.values(
        [("istiff", int), ("isolv", int), ("ioldg", int), ("iadpt", int), ("isave", int)],
        "solution control")
    r.header("'Initial Attitude' header")
    r.header("'hm pitch roll' label")
    d["hm"], d["pitch"], d["roll"] = r.one("hm pitch roll", "initial attitude")
    r.header("'Runs' header")
    nw = r.label_words("'irad irpm ialt [sort]' label")
    line = f.line_no
    if nw < 4:
        irad, irpm, ialt = r.values([("irad", int), ("irpm", int), ("ialt", int)], "run counts")
        d["radii_sort"] = None
    else:
        irad, irpm, ialt, d["radii_sort"] = r.values(
            [("irad", int), ("irpm", int), ("ialt", int), ("sort", int)], "run counts")
    _check_count(f, irad, "irad", line, 1)
    _check_count(f, irpm, "irpm", line, 1)
    _check_count(f, ialt, "ialt", line, 0)
    r.header("'radii' label")
    d["radii"] = r.n_values(irad, "radii", "radii")
    r.header("'skews' label")
    d["skews"] = r.n_values(irad, "skews", "skews")
    r.header("'RPMs' label")
    d["rpms"] = r.n_values(irpm, "rpms", "RPMs")
    r.header("'altitudes' label")
    if ialt >= 1:
        d["altitudes"] = r.n_values(ialt, "altitudes", "altitudes")
    else:
        r.header("altitudes line (ialt = 0)")
        d["altitudes"] = []
    r.header("'Air Parameters' header")
    r.header("'p0 al vis' label")
    d["p0"], d["mean_free_path"], d["viscosity"] = r.one("p0 al vis", "air parameters")
    r.header("'Load Parameters' header")
    nw = r.label_words("'f0 xf0 yf0 ...' label")
    if nw < 4:
        d["load"], d["load_x"], d["load_y"] = r.one("f0 xf0 yf0", "load")
        d["psa"] = d["rsa"] = d["use_stiffness"] = None
        r.header("'xfs yfs emax' label")
        d["pitch_torque"], d["roll_torque"], d["emax"] = r.one("xfs yfs emax", "torques")
        d["pitch_stiffness"] = d["roll_stiffness"] = None
    else:
        (d["load"], d["load_x"], d["load_y"], d["psa"], d["rsa"],
         d["use_stiffness"]) = r.values([("f0", float), ("xf0", float), ("yf0", float),
                                         ("psa", float), ("rsa", float), ("usestiff", int)], "load")
        r.header("'xfs yfs emax skp skr' label")
        (d["pitch_torque"], d["roll_torque"], d["emax"], d["pitch_stiffness"],
         d["roll_stiffness"]) = r.one("xfs yfs emax skp skr", "torques and stiffnesses")
    r.header("'Grid Control' header")
    r.header("'nx ny' label")
    line = f.line_no
    d["nx"], d["ny"] = r.values([("nx", int), ("ny", int)], "grid size")
    _check_count(f, d["nx"], "nx", line, 1)
    _check_count(f, d["ny"], "ny", line, 1)
    r.header("'nsx nsy isymm' label")
    line = f.line_no
    d["nsx"], d["nsy"], d["isymm"] = r.values([("nsx", int), ("nsy", int), ("isymm", int)],
                                              "grid sections")
    _check_count(f, d["nsx"], "nsx", line, 1)
    _check_count(f, d["nsy"], "nsy", line, 1)
    for ax in ("x", "y"):
        ns = d[f"ns{ax}"]
        r.header(f"'{ax}nt' label")
        if ns > 1:
            d[f"{ax}nt"] = r.n_values(ns - 1, f"{ax}nt", f"{ax} section ends")
            r.header(f"'n{ax}t' label")
            d[f"n{ax}t"] = r.n_values(ns - 1, f"n{ax}t", f"{ax} section end indices", int)
        else:
            r.header(f"{ax} section ends line (ns{ax} = 1)")
            r.header(f"'n{ax}t' label")
            r.header(f"{ax} section end indices line (ns{ax} = 1)")
            d[f"{ax}nt"], d[f"n{ax}t"] = [], []
        r.header(f"'d{ax}r' label")
        d[f"d{ax}r"] = r.n_values(ns, f"d{ax}r", f"{ax} expansion ratios")
    r.header("'Adaptive Grid' header")
    r.header("'difmax_x ...' label")
    d["difmax_x"], d["decay_x"], d["ipmax_x"], d["iadaptmode_x"] = r.values(
        [("difmax_x", float), ("decay_x", float), ("ipmax_x", int), ("iadaptmode_x", int)],
        "x adaptive grid")
    r.header("'difmax_y ...' label")
    d["difmax_y"], d["decay_y"], d["ipmax_y"] = r.values(
        [("difmax_y", float), ("decay_y", float), ("ipmax_y", int)], "y adaptive grid")
    for ax in ("x", "y"):
        r.header(f"'Mesh Refinement in {ax.upper()}' header")
        r.header("'numRegions' label")
        line = f.line_no
        (n,) = r.values([(f"num{ax.upper()}Regions", int)], "refinement regions")
        _check_count(f, n, f"num{ax.upper()}Regions", line, 0)
        r.header("'Lower Upper Amount' label")
        regs = []
        for i in range(n):
            lo, up, am = r.values([("lower", float), ("upper", float), ("amount", float)],
                                  f"{ax} refinement region {i + 1}", exact=True)
            regs.append((lo, up, am))
        d[f"{ax}_refine"] = regs
    r.header("'Reynolds Equation' header")
    nw = r.label_words("'ischeme imodel akmax beta gamma ...' label")
    specs = [("ischeme", int), ("imodel", int), ("akmax", float), ("beta", float), ("gamma", float)]
    d["accommodation"] = d["mg_nest"] = None
    if nw < 6:
        vals = r.values(specs, "Reynolds parameters")
    elif nw < 7:
        vals = r.values(specs + [("accommodation", float)], "Reynolds parameters")
        d["accommodation"] = vals[5]
    else:
        vals = r.values(specs + [("accommodation", float), ("mgnest", int)], "Reynolds parameters")
        d["accommodation"], d["mg_nest"] = vals[5], vals[6]
    d["ischeme"], d["imodel"], d["akmax"], d["slip_beta"], d["slip_gamma"] = vals[:5]
    r.header("'Partial Contact' header")
    nw = r.label_words("'icmodel stdasp dnsasp ...' label")
    specs = [("icmodel", int), ("stdasp", float), ("dnsasp", float)]
    if nw < 4:
        d["icmodel"], d["asp_std"], d["asp_density"] = r.values(specs, "contact parameters")
        d["hamaker_a"] = d["hamaker_b"] = None
    else:
        (d["icmodel"], d["asp_std"], d["asp_density"], d["hamaker_a"],
         d["hamaker_b"]) = r.values(specs + [("ConstantA", float), ("ConstantB", float)],
                                    "contact parameters")
    nw = r.label_words("'rdsasp eyoung yldstr [elecpot]' label")
    if nw < 4:
        d["asp_radius"], d["young"], d["yield_strength"] = r.one("rdsasp eyoung yldstr", "asperities")
        d["elecpot"] = None
    else:
        d["asp_radius"], d["young"], d["yield_strength"], d["elecpot"] = r.one(
            "rdsasp eyoung yldstr elecpot", "asperities")
    r.header("'frcoe pratio' label")
    d["friction"], d["poisson"] = r.one("frcoe pratio", "friction and Poisson ratio")
    d["sbl_params"] = None
    nxt = f.peek()
    if nxt is not None and "SBL_params" in nxt:
        # flying-td modified quick code only (``docs/file-formats.md`` §4.7)
        r.header("'SBL_params' header")
        line = f.line_no
        names = f.skip("SBL_params names").split()
        vline = f.line_no
        toks, _ = _tokenize_record(f.skip("SBL_params values"))
        if len(toks) != len(names):
            raise f.error(f"SBL_params: {len(names)} names (line {line}) but {len(toks)} values",
                          vline, "SBL_params")
        d["sbl_params"] = {n: r._conv(t, float, n, vline) for n, t in zip(names, toks)}
    r.header("'Sensitivities' header")
    r.header("'crowninc camberinc twistinc' label")
    d["crown_inc"], d["camber_inc"], d["twist_inc"] = r.one("crowninc camberinc twistinc",
                                                            "sensitivities")
    r.header("'tlnginc tanginc loadinc' label")
    d["taper_length_inc"], d["taper_angle_inc"], d["load_inc"] = r.one(
        "tlnginc tanginc loadinc", "sensitivities")
    r.header("'ptrqinc rtrqinc recessinc' label")
    d["pitch_torque_inc"], d["roll_torque_inc"], d["recess_inc"] = r.one(
        "ptrqinc rtrqinc recessinc", "sensitivities")
    r.header("'iwscale' label")
    (d["iwscale"],) = r.values([("iwscale", int)], "iwscale")
    # optional sections (OptionalParams.f90: GetOptionalParameters)
    d["additional"] = {}
    d["comments"] = None
    while not f.at_end():
        text = f.skip("section header")
        if "End of Input Data" in text:
            break
        if "omments" in text:
            d["comments"] = "\n".join(f.lines[f.pos:])
            f.pos = len(f.lines)
            break
        if "dditional" not in text and "arameters" not in text:
            if text.strip():
                break
            continue
        while not f.at_end():
            nline = f.line_no
            names_text = f.peek()
            if "****" in names_text:
                break
            f.skip("parameter names")
            names = names_text.split()
            if not names:
                continue
            if f.at_end():
                raise f.error("additional parameters: names line without a values line", nline,
                              names[0])
            vline = f.line_no
            toks = f.skip("parameter values").split()
            if len(toks) != len(names):
                raise f.error(f"additional parameters: {len(names)} names on line {nline} but "
                              f"{len(toks)} values", vline, names[0])
            for n, t in zip(names, toks):
                d["additional"][n] = r._conv(t, float, n, vline)
    return RunDat(**d, path=str(f.path))


def read_run_dat(path: str | Path) -> RunDat:
    """Read a CML Air ``run.dat``.  Raises :class:`InputError` naming file, line, field."""
    return _read(ListDirectedFile(path))


def parse_run_dat_text(text: str, name: str = "run.dat") -> RunDat:
    return _read(ListDirectedFile(name, text=text, name=name))


# ------------------------------------------------------------------ writing
def format_run_dat(rd: RunDat) -> str:
    """Text of a run.dat with ``rd``'s values, in CML Air's layout (round-trips)."""
    L = format_list
    out = [rd.title, rd.subtitle,
           "***************Solution Control***************",
           "istiff isolv   ioldg   iadpt   isave",
           L([rd.istiff, rd.isolv, rd.ioldgrid, rd.iadpt, rd.isave]),
           "***************Intial Attitude***************",
           "hm(m)          pitch(rad)     roll(rad)",
           L([float(rd.hm), float(rd.pitch), float(rd.roll)]),
           "***************Runs***************"]
    if rd.radii_sort is None:
        out += ["irad           irpm           ialt",
                L([len(rd.radii), len(rd.rpms), len(rd.altitudes)])]
    else:
        out += ["irad           irpm           ialt         sort",
                L([len(rd.radii), len(rd.rpms), len(rd.altitudes), rd.radii_sort])]
    if len(rd.skews) != len(rd.radii):
        raise ValueError("run.dat: as many skews as radii are needed")
    out += ["radii(m)", L([float(v) for v in rd.radii]), "skews(deg)", L([float(v) for v in rd.skews]),
            "RPMs", L([float(v) for v in rd.rpms]), "altitudes(m)",
            L([float(v) for v in rd.altitudes]),
            "***************Air Parameters***************",
            "p0(pa)         al(m)          vis(nsm^-2)",
            L([float(rd.p0), float(rd.mean_free_path), float(rd.viscosity)]),
            "***************Load Parameters***************"]
    if rd.psa is None:
        out += ["f0(kg)         xf0(m)         yf0(m)",
                L([float(rd.load), float(rd.load_x), float(rd.load_y)]),
                "xfs(uNM)       yfs(uNM)       emax",
                L([float(rd.pitch_torque), float(rd.roll_torque), float(rd.emax)])]
    else:
        out += ["f0(kg)         xf0(m)         yf0(m)         psa            rsa            usestiff",
                L([float(rd.load), float(rd.load_x), float(rd.load_y), float(rd.psa),
                   float(rd.rsa), int(rd.use_stiffness or 0)]),
                "xfs(uNM)       yfs(uNM)       emax           skp            skr",
                L([float(rd.pitch_torque), float(rd.roll_torque), float(rd.emax),
                   float(rd.pitch_stiffness or 0.0), float(rd.roll_stiffness or 0.0)])]
    out += ["***************Grid Control***************", "nx      ny", L([rd.nx, rd.ny]),
            "nsx      nsy     isymm", L([rd.nsx, rd.nsy, rd.isymm])]
    for ax in ("x", "y"):
        ends, idx, rat = getattr(rd, f"{ax}nt"), getattr(rd, f"n{ax}t"), getattr(rd, f"d{ax}r")
        out += [f"{ax}nt(i), i = 2, ns{ax}", L([float(v) for v in ends]),
                f"n{ax}t(i), i = 2, ns{ax}", L([int(v) for v in idx]),
                f"d{ax}r(i), i = 1, ns{ax}", L([float(v) for v in rat])]
    out += ["**************Adaptive Grid****************",
            "difmax_x        decay_x        ipmax_x      iadaptmode_x",
            L([float(rd.difmax_x), float(rd.decay_x), rd.ipmax_x, rd.iadaptmode_x]),
            "difmax_y        decay_y        ipmax_y",
            L([float(rd.difmax_y), float(rd.decay_y), rd.ipmax_y])]
    for ax, regs in (("X", rd.x_refine), ("Y", rd.y_refine)):
        out += [f"********Mesh Refinement in {ax} Direction*******", f"num{ax}Regions", L([len(regs)]),
                "Lower         Upper          Amount"]
        out += [L([float(a), float(b), float(c)]) for a, b, c in regs]
    out.append("***************Reynolds Equation***************")
    vals = [rd.ischeme, rd.imodel, float(rd.akmax), float(rd.slip_beta), float(rd.slip_gamma)]
    label = "ischeme        imodel         akmax         beta           gamma"
    if rd.accommodation is not None:
        vals.append(float(rd.accommodation))
        label += "         accommodation"
        if rd.mg_nest is not None:
            vals.append(int(rd.mg_nest))
            label += "   mgnest"
    out += [label, L(vals), "***************Partial Contact***************"]
    if rd.hamaker_a is None:
        out += ["icmodel        stdasp(m)      dnsasp(m^-2)",
                L([rd.icmodel, float(rd.asp_std), float(rd.asp_density)])]
    else:
        out += ["icmodel        stdasp(m)      dnsasp(m^-2)   ConstantA      ConstantB",
                L([rd.icmodel, float(rd.asp_std), float(rd.asp_density), float(rd.hamaker_a),
                   float(rd.hamaker_b if rd.hamaker_b is not None else 0.0)])]
    if rd.elecpot is None:
        out += ["rdsasp(m)      eyoung(pa)     yldstr(pa)",
                L([float(rd.asp_radius), float(rd.young), float(rd.yield_strength)])]
    else:
        out += ["rdsasp(m)      eyoung(pa)     yldstr(pa)     elecpot(v)",
                L([float(rd.asp_radius), float(rd.young), float(rd.yield_strength), float(rd.elecpot)])]
    out += ["frcoe          pratio", L([float(rd.friction), float(rd.poisson)])]
    if rd.sbl_params is not None:
        out += ["********************SBL_params**********************",
                "  ".join(rd.sbl_params), L([float(v) for v in rd.sbl_params.values()])]
    out += ["***************Sensitivities***************",
            "crowninc(m)    camberinc(m)   twistinc(m)",
            L([float(rd.crown_inc), float(rd.camber_inc), float(rd.twist_inc)]),
            "tlnginc(m)     tanginc(rad)   loadinc(kg)",
            L([float(rd.taper_length_inc), float(rd.taper_angle_inc), float(rd.load_inc)]),
            "ptrqinc(uNM)   rtrquinc(uNM)  recessinc(m)",
            L([float(rd.pitch_torque_inc), float(rd.roll_torque_inc), float(rd.recess_inc)]),
            "iwscale", L([rd.iwscale])]
    if rd.additional:
        out.append("***********************Additional Parameters*******************")
        items = list(rd.additional.items())
        for i in range(0, len(items), 3):
            chunk = items[i:i + 3]
            out.append("  " + "  ".join(n for n, _ in chunk))
            out.append("  " + L([float(v) for _, v in chunk]))
    if rd.comments is not None:
        out.append("***************Comments***************")
        out.append(rd.comments)
    return "\n".join(out) + "\n"


def write_run_dat(rd: RunDat, path: str | Path) -> None:
    """Write ``rd`` as a run.dat that :func:`read_run_dat` reads back to equal values."""
    Path(path).write_text(format_run_dat(rd))
