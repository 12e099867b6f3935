"""`cml-dluls validate [DIR]`: read and check every input file of a run directory.

Contract (docs/cli.md): prints a one-screen summary (dialect,
slider, grid, suspension size, options) and exits 0 when the inputs are
valid; an invalid input prints ``error: FILE:LINE: message`` to stderr (done
by :mod:`cml_dluls.cli` for the InputError raised by
:func:`cml_dluls.case.read_case`) and exits 2.
"""
from __future__ import annotations

from pathlib import Path

from ..case import Case, read_case

IQPO = {0: "continuum", 1: "first-order slip", 2: "second-order slip", 3: "asymptotic FK",
        4: "full FK series", 5: "FK database"}
IDISC = {1: "power law", 2: "central difference", 3: "upwind", 4: "hybrid", 5: "exponential"}
LULS = {0: "flying / shock", 1: "load", 2: "unload"}
SHOCK = {1: "half-sine pulse", 2: "square pulse", 3: "sine", 4: "decaying sine", 5: "user table"}
ICMOD = {0: "none", 1: "Greenwood-Williamson", 2: "elastic-plastic"}


def add_arguments(parser):
    parser.add_argument("dir", nargs="?", default=".", help="run directory (default: current directory)")


def _grid_line(case: Case) -> str:
    g = case.deck.grid
    if g.ioldgrid == 1:
        n = (len(case.grid[0]), len(case.grid[1])) if case.grid else (g.nx, g.ny)
        how = f"saved grid x.dat/y.dat ({n[0]} x {n[1]})"
    else:
        try:
            from ..geometry.grid import round_grid_size
            nx, ny = round_grid_size(g.nx), round_grid_size(g.ny)
        except ImportError:  # pragma: no cover - geometry layer absent
            nx, ny = g.nx, g.ny
        how = "generated" + (f", used as {nx} x {ny} (16k+2)" if (nx, ny) != (g.nx, g.ny) else "")
    adapt = "adaptive at t = 0" if g.iadapt == 1 else "not adapted"
    return f"{g.nx} x {g.ny}, {how}, {adapt}, {g.nsx} x {g.nsy} sections"


def summary(case: Case) -> list[str]:
    """The lines of the validate summary."""
    d = case.deck
    p, a, s = d.problem, d.actuator, d.suspension
    rail = case.rail
    dialect = "v5.1 (dynamics.def)" if case.dialect == "5.1" else "lulshock 6.4 (dynluls.def)"
    sus_files = ", ".join(Path(f).name for f in getattr(case.suspension, "files", ()))
    shock = SHOCK.get(d.shock.shk_mod, "none")
    if d.shock.shk_mod in SHOCK:
        shock += f" {d.shock.acc_amp:g} G from {d.shock.T_st:g} s for {d.shock.T_sh:g} s"
    disk = "off"
    if d.disk.disk_opt == 1:
        disk = "6.4 annular plate" + ("" if d.luls.luls_opt == 0 else " (unused: luls_opt != 0)")
    elif d.disk51.idmod == 1:
        disk = "v5.1 disk" + (" from disk_*.txt" if "disk_mass.txt" in case.files else " (default Table 6.1)")
    lines = [
        f"run directory  {case.directory}",
        f"deck           {case.deck.file_name}: {dialect}",
        f"slider         {Path(rail.path).name if getattr(rail, 'path', None) else 'rail.dat'}: "
        f"{p.xl * 1e3:.4g} x {p.yl * p.xl * 1e3:.4g} mm, {len(rail.rails)} rails, {len(rail.walls)} wall profiles",
        f"grid           {_grid_line(case)}",
        f"suspension     {case.suspension.n} DOFs ({sus_files}), slider DOFs {s.i_dofux}..{s.i_dofrotz}, "
        f"tab {s.i_doftab}, {len(s.elements)} contact elements",
        f"operation      {p.rpm:g} rpm, r = {p.ra * 1e3:g} mm, skew {a.skeID:g} deg (IDEMA), "
        f"load {p.f0 * 1e3:g} g, dt {p.dt:g} s, tf {p.tf:g} s",
        f"mode           {LULS[d.luls.luls_opt]} (luls_opt {d.luls.luls_opt}), actuator "
        f"{'rotary' if a.iact == 1 else 'fixed'}, ramp points {len(d.ramp.points)}",
        f"air bearing    iqpo {d.solution.iqpo} ({IQPO[d.solution.iqpo]}), idisc {d.solution.idisc} "
        f"({IDISC[d.solution.idisc]}), altitude {p.halt:g} m",
        f"options        shock: {shock}; contact: {ICMOD[d.contact.icmod]} ({len(d.contact.zones)} zones); "
        f"imf {d.imf.imf_opt}; disk model: {disk}",
    ]
    extras = [n for n in case.files if n not in ("x.dat", "y.dat")]
    if extras:
        lines.append(f"other files    {', '.join(sorted(extras))}")
    for w in case.warnings:
        lines.append(f"warning        {w}")
    if d.source and d.source.defaults:
        for what in d.source.defaults:
            lines.append(f"default        {what}")
    lines.append("valid")
    return lines


def surface_lines(case: Case) -> list[str]:
    """The disk and slider surfaces the run will build from the deck and the topography /
    roughness / track-profile files read with the case (a bad ``wave.def``, ``wN.dat`` or
    ``aN.dat`` is reported by :func:`~cml_dluls.case.read_case` with its file and line)."""
    from ..profiles import CORRECTED
    from ..simulation.setup import surfaces_from_case
    disk, slider, notes = surfaces_from_case(case, CORRECTED)
    t, r = case.deck.topography, case.deck.roughness
    lines = []
    if disk is not None or slider is not None:
        lines.append(f"surfaces       disk: {len(t.waves)} waviness, {len(t.zones)} zone, "
                     f"{len(t.asperities)} asperity rows, track profile "
                     f"{'on' if case.deck.track.inwave else 'off'}, flutter "
                     f"{'on' if case.deck.flutter.kft else 'off'}; slider: {len(r.waves)} "
                     f"waviness, {len(r.asperities)} asperity rows")
    lines += [f"warning        {n}" for n in notes]
    return lines


def run(args) -> int:
    case = read_case(args.dir)
    lines = summary(case)
    lines[-1:-1] = surface_lines(case)
    print("\n".join(lines))
    return 0
