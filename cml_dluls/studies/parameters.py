"""The parameters a study may vary: names, units, and where they live in the deck.

Each parameter is a name of the project's (the same for a ``dynamics.def`` v5.1 and
a ``dynluls.def`` 6.4 deck, since both are read into one
:class:`~cml_dluls.io.deck.Deck`) with its unit and a reader/writer on the deck.
Values are in the units listed, which are the deck's file units:

========================  ==========  ==============================================
name                      unit        deck field
========================  ==========  ==============================================
shock.amplitude           G           shock.acc_amp
shock.pulse_width         s           shock.T_sh
shock.start               s           shock.T_st
tf                        s           problem.tf
dt                        s           problem.dt
rpm                       rev/min     problem.rpm (and the first start/stop row)
radius                    m           problem.ra
skew                      deg         actuator.skeID (IDEMA sign)
gram_load                 kg          problem.f0 (both dialects hold kg)
actuator.speed            rad/s       actuator.vact
actuator.angle            rad         actuator.dact
ramp.scale                1           factor on every ramp-profile height (1 = deck)
pitch_static, roll_static rad         suspension.cp00, suspension.cr00
initial.fly_height        m           initial.hm
reynolds_tol              1           solution.akmax
coupling_tol              1           solution.emax
dimple.gap                mm          suspension.elements[0].gap
dimple.preload            mN          suspension.elements[0].preload
limiterK.gap, .preload    mm, mN      suspension.elements[K].gap / .preload
========================  ==========  ==============================================

The contact-element parameters exist for the elements the deck has (element 1 is
the dimple, elements 2.. are limiters 1..).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..io.deck import Deck, get_path, set_path

__all__ = ["Parameter", "parameters_of", "apply_parameters", "parameter_names", "parameter_unit"]


@dataclass(frozen=True)
class Parameter:
    """One study parameter: its name, unit, meaning, and access to the deck."""
    name: str
    unit: str
    doc: str
    get: Callable[[Deck], float]
    set: Callable[[Deck, float], None]


def _field(name: str, path: str, unit: str, doc: str) -> Parameter:
    return Parameter(name, unit, doc, lambda d: get_path(d, path),
                     lambda d, v: set_path(d, path, float(v)))


def _set_rpm(deck: Deck, value: float) -> None:
    deck.problem.rpm = float(value)
    if deck.start_stop.points:          # the start/stop profile starts at the disk speed
        deck.start_stop.points[0].rpm = float(value)


def _ramp_scale(deck: Deck) -> float:
    return 1.0


def _set_ramp_scale(deck: Deck, value: float) -> None:
    for p in deck.ramp.points:
        p.z = p.z * float(value)


_FIXED = (
    _field("shock.amplitude", "shock.acc_amp", "G", "shock amplitude"),
    _field("shock.pulse_width", "shock.T_sh", "s", "shock duration / half period"),
    _field("shock.start", "shock.T_st", "s", "shock start time"),
    _field("tf", "problem.tf", "s", "final time"),
    _field("dt", "problem.dt", "s", "coarse time step"),
    Parameter("rpm", "rev/min", "disk speed (also the first start/stop row)",
              lambda d: d.problem.rpm, _set_rpm),
    _field("radius", "problem.ra", "m", "initial radial position of the slider"),
    _field("skew", "actuator.skeID", "deg", "skew angle, IDEMA sign"),
    _field("gram_load", "problem.f0", "kg", "suspension gram load (kg in both deck dialects)"),
    _field("actuator.speed", "actuator.vact", "rad/s", "initial actuator angular velocity"),
    _field("actuator.angle", "actuator.dact", "rad", "initial actuator rotation angle"),
    Parameter("ramp.scale", "1", "factor on every ramp-profile height (1 = the deck's profile)",
              _ramp_scale, _set_ramp_scale),
    _field("pitch_static", "suspension.cp00", "rad", "pitch static angle"),
    _field("roll_static", "suspension.cr00", "rad", "roll static angle"),
    _field("initial.fly_height", "initial.hm", "m", "initial fly height at the trailing edge"),
    _field("reynolds_tol", "solution.akmax", "1", "residual tolerance of the Reynolds solver"),
    _field("coupling_tol", "solution.emax", "1", "relative tolerance of the coupling iteration"),
)


def _element_name(k: int) -> str:
    return "dimple" if k == 0 else f"limiter{k}"


def _element_label(k: int) -> str:
    return "the dimple" if k == 0 else f"limiter {k}"


def parameters_of(deck: Deck) -> dict[str, Parameter]:
    """Every parameter of ``deck`` by name (the contact elements the deck has)."""
    out = {p.name: p for p in _FIXED}
    for k in range(len(deck.suspension.elements)):
        what = _element_name(k)
        out[f"{what}.gap"] = _field(f"{what}.gap", f"suspension.elements[{k}].gap", "mm",
                                    f"initial gap of {_element_label(k)} (contact element {k + 1})")
        out[f"{what}.preload"] = _field(f"{what}.preload", f"suspension.elements[{k}].preload", "mN",
                                        f"preload of {_element_label(k)} (contact element {k + 1})")
    return out


def parameter_unit(name: str) -> str:
    """The unit of a parameter by name ('' for an unknown name)."""
    for p in _FIXED:
        if p.name == name:
            return p.unit
    what, _, attr = name.partition(".")
    if what == "dimple" or (what.startswith("limiter") and what[7:].isdigit()):
        return {"gap": "mm", "preload": "mN"}.get(attr, "")
    return ""


def parameter_names(deck: Deck) -> list[str]:
    return list(parameters_of(deck))


def apply_parameters(deck: Deck, values: dict[str, float]) -> None:
    """Set every named parameter on ``deck`` (in the order given).

    An unknown name raises KeyError; names are checked against the deck when the
    study file is read, so this does not happen for a checked study."""
    params = parameters_of(deck)
    for name, value in values.items():
        params[name].set(deck, value)
