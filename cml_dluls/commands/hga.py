"""`cml-dluls hga --out DIR [--set NAME=VALUE ...]` (``docs/cli.md``).

Builds the parametric head-gimbal-assembly model of
:mod:`cml_dluls.suspension_models.hga`, Guyan-reduces it and writes, all or
nothing, into DIR:

* ``mass.txt``, ``stiffness.txt``, ``coords.txt`` (v5.1 names) and
  ``susp_M.dat``, ``susp_K.dat``, ``susp_cords.dat`` (6.4 names), same content;
* ``hga_dofmap.json``: every master DOF (row, role, node, label, type,
  coordinates), the parameters, the deck values and the modal table;
* ``suspension_menu.txt``: the suspension-menu lines for ``dynluls.def`` and
  ``dynamics.def`` (DOF numbers, contact rows, static attitude, damping).

Prints the first eigenfrequencies of the unreduced and the reduced model.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.suspension_files import FILE_SETS, coords_text, matrix_text, write_texts_atomically
from ..suspension_models.fileproc import check_definiteness
from ..suspension_models.hga import HgaParameters, build_hga, deck_values, static_properties
from ..suspension_models.hga_text import dofmap_dict, frequency_table, menu_text

TARGETS = {"bending1": 320.0, "torsion1": 2700.0, "bending2": 3120.0}

#: unit and meaning of every HgaParameters field, for ``--list`` (the model's units:
#: mm, kg, s, mN; "-" for counts and flags)
PARAMETER_UNITS = {
    "e_steel": ("mN/mm^2", "Young's modulus of the steel (1.93e8 = 193 GPa)"),
    "g_steel": ("mN/mm^2", "shear modulus of the steel (7.4e7 = 74 GPa)"),
    "rho_steel": ("kg/mm^3", "density of the steel (7.9e-6 = 7.9 g/cm^3)"),
    "rho_slider": ("kg/mm^3", "density of the slider (AlTiC)"),
    "slider_length": ("mm", "slider length"),
    "slider_width": ("mm", "slider width"),
    "slider_thickness": ("mm", "slider thickness"),
    "slider_x": ("mm", "pivot to slider centre (the deck's xact)"),
    "mount_x": ("mm", "pivot to the clamped edge of the base plate"),
    "hinge_length": ("mm", "hinge (spring) length"),
    "hinge_thickness": ("mm", "hinge thickness"),
    "hinge_leg_width": ("mm", "width of one hinge leg"),
    "hinge_leg_spacing": ("mm", "centre distance of the two hinge legs"),
    "lb_thickness": ("mm", "load-beam thickness"),
    "lb_width_root": ("mm", "load-beam width at the hinge"),
    "lb_width_tip": ("mm", "load-beam width at the tip"),
    "lb_rail_height": ("mm", "height of the formed side rails"),
    "lb_rail_start": ("mm", "side rails start, from the hinge end"),
    "lb_rail_end": ("mm", "side rails stop, before the slider centre"),
    "lb_elements": ("-", "number of load-beam elements"),
    "dimple_height": ("mm", "load-beam mid-plane to tongue"),
    "bond_gap": ("mm", "adhesive gap, slider top to tongue"),
    "tab_length": ("mm", "L/UL tab length beyond the front limiter station"),
    "tab_width": ("mm", "L/UL tab width"),
    "tab_rise": ("mm", "tab tip above the load-beam plane"),
    "flexure_thickness": ("mm", "flexure thickness"),
    "flexure_nsm": ("kg/mm", "non-structural mass of the flexure (traces, cover layer)"),
    "weld_offset": ("mm", "flexure weld point before the slider centre"),
    "arm_width": ("mm", "width of an outrigger arm"),
    "arm_spacing": ("mm", "centre distance of the outrigger arms"),
    "front_offset": ("mm", "front cross-bar beyond the slider centre"),
    "crossbar_width": ("mm", "cross-bar width"),
    "neck_width": ("mm", "neck width"),
    "tongue_width": ("mm", "tongue width"),
    "limiter_y": ("mm", "limiter pairs at +-limiter_y on the cross-bar"),
    "limiter_gap": ("mm", "limiter clearance"),
    "gram_load": ("kg", "gram load (1.25e-3 = 1.25 g)"),
    "pitch_static": ("rad", "pitch static angle (PSA) for the deck"),
    "roll_static": ("rad", "roll static angle (RSA, IDEMA sign) for the deck"),
    "damping_ratio": ("-", "Rayleigh damping ratio, matched at f1 and damping_f2"),
    "damping_f2": ("Hz", "second frequency of the Rayleigh damping match"),
    "lb_stations": ("-", "load-beam stations with uy uz rotx roty master DOFs"),
    "inplane_types": ("-", "1: slider ux/uy written as DOF types 1/2; 0: as type 0"),
}


def add_arguments(parser):
    parser.add_argument("--out", help="output directory (created if missing)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a model parameter (repeatable); --list shows them")
    parser.add_argument("--list", action="store_true", help="list the parameters and their defaults")
    parser.add_argument("--modes", type=int, default=6, help="modes to print (default 6)")


def list_text() -> str:
    """The ``--list`` table: name, default, unit, meaning."""
    lines = [f"{'parameter':20s} {'default':>12s}  {'unit':8s} meaning"]
    for name, value in vars(HgaParameters()).items():
        unit, meaning = PARAMETER_UNITS.get(name, ("?", ""))
        lines.append(f"{name:20s} {value:>12.10g}  {unit:8s} {meaning}")
    return "\n".join(lines)


def run(args) -> int:
    if args.list:
        print(list_text())
        return 0
    if not args.out:
        raise InputError("--out", None, "give the output directory with --out DIR")
    params = HgaParameters().with_overrides(args.set)
    model = build_hga(params, n_modes=max(args.modes, 6))
    red = model.reduced
    for a, what in ((red.mass, "mass"), (red.stiffness, "stiffness")):
        if not np.array_equal(a, a.T):
            raise InputError("--set", None, f"the reduced {what} matrix is not symmetric")
        msg = check_definiteness(Path(args.out), a, what, True)
        if msg:
            raise InputError("--set", None, f"reduced model: {msg}")
    out = Path(args.out)
    texts = (matrix_text(red.mass), matrix_text(red.stiffness), coords_text(red.coords, red.dof_type))
    files = {}
    for key in ("v51", "v64"):
        for fname, text in zip(FILE_SETS[key], texts):
            files[out / fname] = text
    files[out / "hga_dofmap.json"] = json.dumps(dofmap_dict(model), indent=1) + "\n"
    files[out / "suspension_menu.txt"] = menu_text(model)
    written = write_texts_atomically(files)

    n = min(args.modes, len(model.reduced_freqs))
    print(f"HGA model: {model.fe.k.shape[0]} DOFs after clamping, reduced to {red.n} master DOFs "
          f"(slider mass {params.slider_mass:.4g} kg)")
    print(frequency_table(model, n))
    worst = max(abs(model.reduced_freqs[k] / model.full_freqs[k] - 1) for k in range(6))
    if worst > 0.01:
        print(f"warning: the reduced model's first 6 frequencies differ by up to {100 * worst:.2f} % "
              "from the unreduced model; raise lb_stations", file=sys.stderr)
    named = []
    for name, target in TARGETS.items():
        if name in model.mode_names:
            named.append(f"{name} {model.named_frequency(name):.0f} Hz (reference {target:.0f})")
    print("named modes: " + "; ".join(named))
    st = static_properties(model)
    print(f"static: vertical stiffness {st['vertical_stiffness_N_per_m']:.3g} N/m (gram-load bend "
          f"{st['gram_load_deflection_mm']:.3g} mm); gimbal pitch "
          f"{st['gimbal_pitch_stiffness_mNmm_per_rad'] * np.pi / 180:.3g}, roll "
          f"{st['gimbal_roll_stiffness_mNmm_per_rad'] * np.pi / 180:.3g} uN m/deg")
    d = deck_values(model)
    print(f"deck: suspension size {d['suspsize']}; slider DOFs {d['dof_ux']}-{d['dof_rotz']}; tab {d['dof_tab']}; "
          + "; ".join(f"{c['name']} {c['cu']}/{c['cd']}" for c in d["contacts"])
          + f"; gram load {d['gram_load_kg']:g} kg; see suspension_menu.txt")
    print("wrote " + ", ".join(p.name for p in written) + f" in {out}")
    return 0
