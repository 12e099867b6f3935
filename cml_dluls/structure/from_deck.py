"""Build the structure-layer parameter objects from a read :class:`~cml_dluls.io.deck.Deck`.

The deck holds the file's units; the conversions happen here (``docs/file-formats.md``
§2: cr00 negated, skew IDEMA, shock amplitude negated by
:class:`~cml_dluls.structure.shock.ShockParams`, gamma = 2 nb_2).  Errors name the deck line through ``deck.error``.
"""
from __future__ import annotations

import math

import numpy as np

from .actuator import ActuatorParams
from .ramp import RampProfile
from .shock import ShockParams
from .suspension_params import (ContactElementSpec, LulsMode, NewmarkParams, SliderDofMap,
                                SuspensionParams)

__all__ = ["suspension_params_from_deck", "actuator_params_from_deck", "shock_params_from_deck",
           "ramp_profile_from_deck", "base_angle_rad", "initial_attitude_from_deck"]


def ramp_profile_from_deck(deck) -> RampProfile | None:
    """The lift-tab ramp table, or None when it has no points."""
    pts = deck.ramp.points
    if not pts:
        return None
    line = deck.line_of("ramp.points[0].theta")
    name = deck.source.path if deck.source else "dynluls.def"
    return RampProfile.from_table([p.theta for p in pts], [p.z for p in pts], file=name,
                                  line=line)


def suspension_params_from_deck(deck) -> SuspensionParams:
    """:class:`SuspensionParams` (legacy mechanical units) from the deck."""
    s = deck.suspension
    elems = []
    for k, e in enumerate(s.elements):
        if int(e.constat) not in (0, 1):
            raise deck.error(f"suspension.elements[{k}].constat",
                             f"contact element {k + 1}: status must be 0 or 1, got {e.constat}",
                             "i_constat")
        elems.append(ContactElementSpec(int(e.dofcu) - 1, int(e.dofcd) - 1, int(e.constat) == 1,
                                        float(e.gap), float(e.preload)))
    luls = int(deck.luls.luls_opt)
    if luls not in (0, 1, 2):
        raise deck.error("luls.luls_opt", f"luls_opt must be 0, 1 or 2, got {luls}", "luls_opt")
    # the ramp table only matters (and is only validated) for load/unload runs
    ramp = ramp_profile_from_deck(deck) if luls != 0 else None
    out = (s.i_dofflx, s.i_doffly, s.i_doflbx, s.i_doflby)
    out0 = tuple(int(i) - 1 for i in out) if all(1 <= int(i) <= s.i_suspsize for i in out) else None
    return SuspensionParams(
        dofs=SliderDofMap.from_one_based(s.i_dofux, s.i_dofuy, s.i_dofuz, s.i_dofrotx, s.i_dofroty,
                                         s.i_dofrotz, s.i_doftab),
        elements=tuple(elems),
        newmark=NewmarkParams.from_deck(s.susp_nb_1, s.susp_nb_2, s.susp_M_damp, s.susp_K_damp),
        dt=float(deck.problem.dt), fine_factor=int(s.i_dtfac), gram_load_kg=float(deck.problem.f0),
        pitch_static=float(s.cp00), roll_static=-float(s.cr00), mode=LulsMode(luls), ramp=ramp,
        slider_length=float(deck.problem.xl), output_dofs=out0)


def actuator_params_from_deck(deck) -> ActuatorParams:
    """:class:`ActuatorParams` (SI) from the deck (problem, actuator, nap, nsp menus)."""
    a, p = deck.actuator, deck.problem
    acc = np.array([[q.t, q.aact] for q in deck.track_access.points], dtype=float).reshape(-1, 2)
    spd = np.array([[q.t, q.rpm] for q in deck.start_stop.points], dtype=float).reshape(-1, 2)
    return ActuatorParams(iact=int(a.iact), xact=float(a.xact), dact0=float(a.dact),
                          vact0=float(a.vact), skew_idema_deg=float(a.skeID), ra0=float(p.ra),
                          ra_inner=float(p.ra_if), ra_outer=float(p.ra_of), rpm=float(p.rpm),
                          accel_table=acc, speed_table=spd)


def shock_params_from_deck(deck, user_table=None) -> ShockParams:
    """:class:`ShockParams` from the deck; ``user_table`` a
    :class:`~cml_dluls.io.shock_data.ShockTable` (or (k, 2) array) for shk_mod 5."""
    sh = deck.shock
    tab = None
    if user_table is not None:
        if hasattr(user_table, "t"):
            tab = np.column_stack([np.asarray(user_table.t, float), np.asarray(user_table.a, float)])
        else:
            tab = np.asarray(user_table, float).reshape(-1, 2)
    return ShockParams(shk_mod=int(sh.shk_mod), direction=(float(sh.sx), float(sh.sy), float(sh.sz)),
                       t_start=float(sh.T_st), t_shock=float(sh.T_sh), amplitude_g=float(sh.acc_amp),
                       t_const=float(sh.T_cnst), user_table=tab)


def base_angle_rad(deck, pi: float = math.pi) -> float:
    """``base_ang`` deg -> rad (the legacy multiplies by pi/180 with its
    single-precision pi; pass :data:`~cml_dluls.structure.shock.PI_SINGLE`)."""
    return float(deck.base.base_ang) * (pi / 180.0)



def initial_attitude_from_deck(deck):
    """:class:`~cml_dluls.structure.suspension_params.InitialAttitude` from the initial-condition line.

    hmin = hm / 1e-8, hx0 = -hp L / h_m, hy = hs L / h_m with hs = -hsID (IDEMA
    roll negated), zc = hmin - hx0 (1 - xg) (spacing at the pivot,
    docs/numerics.md §3); xdisp, ydisp m -> mm.
    """
    from .suspension_params import HEIGHT_SCALE, InitialAttitude
    ic, p = deck.initial, deck.problem
    hm = HEIGHT_SCALE
    hmin = ic.hm / hm
    hx0 = -ic.hp * p.xl / hm
    hy = (-ic.hsID) * p.xl / hm
    zc = hmin - hx0 * (1.0 - p.xg)
    return InitialAttitude(zc=zc, hx0=hx0, hy=hy, xdisp=ic.xdisp * 1.0e3, ydisp=ic.ydisp * 1.0e3,
                           zang=ic.zang)
