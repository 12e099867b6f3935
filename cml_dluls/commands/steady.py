"""``cml-dluls steady [DIR] [--json] [--nx N --ny N] [--uniform] [--air-bearing fv|fe]``.

docs/cli.md.  Solves the steady flying attitude directly (no time
stepping) from ``rail.dat`` + ``run.dat`` (CML Air operating conditions, CML Air's
discretisation and grid adaptation) or from a dynamics deck (the reduced
suspension's static attitude and stiffness balance the air bearing).  Prints the fly
height at the trailing-edge centre, the minimum clearance and its location, pitch,
roll, forces and the air-bearing stiffness; ``--json`` prints one JSON object
(keys of :meth:`cml_dluls.airbearing.steady_types.SteadyState.as_json`); the solve is
:func:`cml_dluls.api.steady`.

Exit status: 0 solved; 2 bad input (or ``--air-bearing fe`` for a dynamics deck);
3 numerical failure (no convergence, crash).
"""
from __future__ import annotations

import json

from ..errors import InputError

__all__ = ["add_arguments", "run", "format_text", "json_object", "SI_UNITS"]

#: units of the ``stiffness.si`` matrix of ``--json``: rows load, pitch torque, roll torque;
#: columns height, pitch, roll (as ``stiffness.rows`` / ``stiffness.cols`` name them)
SI_UNITS = (("N/m", "N/rad", "N/rad"),
            ("N m/m", "N m/rad", "N m/rad"),
            ("N m/m", "N m/rad", "N m/rad"))


def add_arguments(parser):
    parser.add_argument("dir", nargs="?", default=".",
                        help="run directory: rail.dat + run.dat, or a dynamics deck (default: .)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--nx", type=int, default=None, help="grid nodes along the length")
    parser.add_argument("--ny", type=int, default=None, help="grid nodes across the width")
    parser.add_argument("--uniform", action="store_true",
                        help="fixed uniform grid (no adaptation)")
    parser.add_argument("--air-bearing", choices=("fv", "fe"), default="fv",
                        help="air-bearing solver (default fv)")
    from .run import add_fe_mesh_argument
    add_fe_mesh_argument(parser)


def format_text(st) -> str:
    """The human-readable summary."""
    s = st.stiffness
    lines = [
        f"steady flying attitude ({st.source}; grid {st.grid['nx']} x {st.grid['ny']}"
        f"{', adaptive' if st.grid.get('adaptive') else ''}; {st.iterations} iterations)",
        f"  fly height at trailing-edge centre  {st.fh_tec_m * 1e9:12.5f} nm",
        f"  minimum clearance                   {st.min_clearance_m * 1e9:12.5f} nm"
        f"  at x = {st.min_x_m * 1e3:.4f} mm, y = {st.min_y_m * 1e3:.4f} mm",
        f"  pitch                               {st.pitch_rad * 1e6:12.5f} urad",
        f"  roll                                {st.roll_rad * 1e6:12.5f} urad",
        f"  positive force                      {st.force_pos_n / 9.81e-3:12.6f} g",
        f"  negative force                      {st.force_neg_n / 9.81e-3:12.6f} g",
    ]
    if st.force_imf_n:
        lines.append(f"  intermolecular force                {st.force_imf_n / 9.81e-3:12.6f} g")
    if st.shear_x_n or st.shear_y_n:
        lines.append(f"  shear force x, y                    {st.shear_x_n / 9.81e-3:12.6f} g"
                     f" {st.shear_y_n / 9.81e-3:12.6f} g")
    lines.append(f"  balance error                       {st.error:12.3e}")
    for q in st.poi:
        lines.append(f"  spacing at ({q['x_m'] * 1e3:.3f}, {q['y_m'] * 1e3:.3f}) mm"
                     f"        {q['spacing_m'] * 1e9:12.5f} nm")
    lines.append("  air-bearing stiffness (CML Air layout):")
    lines.append(f"    {'':16s}{'height(nm)':>14s}{'pitch(urad)':>14s}{'roll(urad)':>14s}")
    for name, row in zip(("load(g)", "p-torque(uN m)", "r-torque(uN m)"), s):
        lines.append(f"    {name:16s}" + "".join(f"{v:14.6e}" for v in row))
    return "\n".join(lines)


def json_object(st) -> dict:
    """The ``--json`` object: :meth:`SteadyState.as_json` with the units of the SI stiffness."""
    obj = st.as_json()
    obj["stiffness"]["si_units"] = [list(row) for row in SI_UNITS]
    return obj


def run(args) -> int:
    from ..api import steady
    for name in ("nx", "ny"):
        v = getattr(args, name)
        if v is not None and v < 5:
            raise InputError(None, None, f"--{name} must be at least 5, got {v}", name)
    from .run import fe_mesh_options
    st = steady(args.dir, nx=args.nx, ny=args.ny, uniform=args.uniform,
                air_bearing=args.air_bearing, fe_mesh=fe_mesh_options(args.fe_mesh))
    if args.json:
        print(json.dumps(json_object(st)))
    else:
        print(format_text(st))
    return 0
