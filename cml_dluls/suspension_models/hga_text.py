"""Text and JSON views of the parametric HGA model (:mod:`.hga`) for ``cml-dluls hga``:
ready-to-paste suspension-menu lines for both deck dialects, the DOF map and model
summary, and the mode table."""
from __future__ import annotations

from dataclasses import asdict

from .hga import HgaModel, deck_values, static_properties

__all__ = ["menu_text", "dofmap_dict", "frequency_table"]


def _e(v: float) -> str:
    return f"{v:.6E}"


def menu_text(model: HgaModel) -> str:
    """Ready-to-paste menu lines for both deck dialects."""
    d = deck_values(model)
    c = d["contacts"]
    o = d["output_dofs"]
    lines = [
        "# Suspension-menu values for the HGA model written by cml-dluls hga",
        f"# gram load f0 = {_e(d['gram_load_kg'])} kg (problem definition menu); "
        f"xact = {_e(d['xact_m'])} m (pivot to slider centre)",
    ]
    if model.params.inplane_types == 1:
        lines += ["# slider ux/uy are written with types 1/2; the unpatched legacy program turns every type-1/2",
                  "# DOF into NaN when the disk model is off or during load/unload (docs/file-formats.md section 5):",
                  "# for such runs rebuild with --set inplane_types=0"]
    else:
        lines += ["# slider ux/uy are written with type 0 (inplane_types=0): no in-plane inertia loads"]
    lines += [
        "",
        "## dynluls.def (6.4): '*** Suspension model' menu",
        "*** Suspension model",
        "i_suspsize i_dtfac pitch_static(rad) roll_static(rad,IDEMA)",
        f"{d['suspsize']}  10  {_e(d['pitch_static_rad'])}  {_e(d['roll_static_rad'])}",
        "DOF: ux uy uz rotx roty rotz tab",
        "  ".join(str(d[k]) for k in ("dof_ux", "dof_uy", "dof_uz", "dof_rotx", "dof_roty", "dof_rotz",
                                       "dof_tab")),
        "n_contact flex_x flex_y lb_x lb_y (output DOFs)",
        f"{d['n_contact']}  {o['flex_x']}  {o['flex_y']}  {o['lb_x']}  {o['lb_y']}",
        "upper_dof lower_dof status gap(mm) preload(mN)",
    ]
    lines += [f"{e['cu']}  {e['cd']}  {e['status']}  {_e(e['gap_mm'])}  {_e(e['preload_mN'])}" for e in c]
    lines += [
        "Newmark beta, gamma/2",
        f"{_e(d['newmark_beta'])}  {_e(d['newmark_gamma'] / 2)}",
        "Rayleigh alpha(1/s) beta(s)",
        f"{_e(d['rayleigh_alpha'])}  {_e(d['rayleigh_beta'])}",
        "",
        "## dynamics.def (v5.1): lines of the '*** Dynamic L/UL' menu",
        "S.pitch(rad)  S.roll(rad)  I_ey(Pa)  I_ydst(Pa)",
        f"{_e(d['pitch_static_rad'])}  {_e(d['roll_static_rad'])}  1.000000E+11  1.000000E+10",
        "suspsz  dofux  dofuy  dofuz  dofrotx  dofroty  dofrotz  dofstab  dtfac",
        f"{d['suspsize']}  " + "  ".join(str(d[k]) for k in ("dof_ux", "dof_uy", "dof_uz", "dof_rotx",
                                                             "dof_roty", "dof_rotz", "dof_tab")) + "  10",
        "nocele",
        f"{d['n_contact']}",
        "dofcu  dofcd  constat  preload(mN)  gap(mm)",
    ]
    lines += [f"{e['cu']}  {e['cd']}  {e['status']}  {_e(e['preload_mN'])}  {_e(e['gap_mm'])}" for e in c]
    lines += [
        "# (the deck's nrp line and ramp table stay here, between the contact rows and beta gamma)",
        "beta  gamma",
        f"{_e(d['newmark_beta'])}  {_e(d['newmark_gamma'])}",
        "alpha(1/s)  betad(s)",
        f"{_e(d['rayleigh_alpha'])}  {_e(d['rayleigh_beta'])}",
    ]
    return "\n".join(lines) + "\n"


def dofmap_dict(model: HgaModel) -> dict:
    """The DOF map and model summary (written as JSON)."""
    labels = ("UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ")
    rows = []
    for i, ms in enumerate(model.masters, start=1):
        x, y, z = (float(v) for v in model.fe.coords[ms.node])
        rows.append({"row": i, "role": ms.role, "node": int(ms.node), "label": labels[ms.comp],
                     "type": int(ms.dof_type), "x": x, "y": y, "z": z})
    n = len(model.reduced_freqs)
    return {
        "units": "mm, kg, s, mN; origin at the actuator pivot, +z away from the disk",
        "parameters": asdict(model.params),
        "slider_mass_kg": model.params.slider_mass,
        "static": static_properties(model),
        "dofs": rows,
        "deck": deck_values(model),
        "modes": [{"mode": k + 1, "name": model.mode_names[k], "full_hz": float(model.full_freqs[k]),
                   "reduced_hz": float(model.reduced_freqs[k])} for k in range(min(n, len(model.full_freqs)))],
    }


def frequency_table(model: HgaModel, count: int = 6) -> str:
    out = ["mode  name        unreduced (Hz)   reduced (Hz)   difference"]
    for k in range(count):
        f, g = model.full_freqs[k], model.reduced_freqs[k]
        out.append(f"{k + 1:4d}  {model.mode_names[k]:<10s}  {f:14.2f}  {g:13.2f}  {100 * (g - f) / f:+9.3f} %")
    return "\n".join(out)
