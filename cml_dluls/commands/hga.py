"""`cml-dluls hga --out DIR [--set NAME=VALUE ...]` (docs/cli.md).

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


def add_arguments(parser):
    parser.add_argument("--out", help="output directory (created if missing)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a model parameter (repeatable); --list shows them")
    parser.add_argument("--list", action="store_true", help="list the parameters and their defaults")
    parser.add_argument("--modes", type=int, default=6, help="modes to print (default 6)")


def run(args) -> int:
    if args.list:
        for name, value in vars(HgaParameters()).items():
            print(f"{name:20s} {value!r}")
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
