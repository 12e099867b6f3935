"""The run-parameter deck: ``dynluls.def`` (6.4) and ``dynamics.def`` (v5.1).

Modules, each importing only those above it in this list:

* :mod:`.checks` -- the field checks both dialects share, and the legacy array limits;
* :mod:`.schema` -- the deck as data: one dataclass per menu, :class:`Deck`;
* :mod:`.layout` -- the layout engine: one reader and one writer driven by a
  layout table per dialect;
* :mod:`.compare` -- a deck as flat ``{path: value}`` items, and the fields a
  dialect cannot hold;
* :mod:`.v64`, :mod:`.v51` -- the two dialects (layout table and mapping);
* :mod:`.registry` -- the dialects registered in one place; finding and reading
  the deck of a run directory.

The names below are the public interface; import them from ``cml_dluls.io.deck``.
"""
from __future__ import annotations

from .checks import (MAX_CONTACT_ELEMENTS, MAX_CONTACT_ZONES, MAX_GRID_POINTS, MAX_GRID_SECTIONS,
                     check_deck, file_index)
from .compare import leaf_items, same_value
from .layout import get_path, set_path
from .registry import DECK_NAMES, DIALECTS, Dialect, deck_dialect, find_deck, read_deck, read_deck_file
from .schema import (GAP_FROM_COORDS, GAP_FROM_COORDS_BELOW, AccelPoint, Actuator, Air, BaseInterfaceNode,
                     BasePlate, BearingNode, Contact, ContactElement, ContactZoneMenu, Deck, DeckSource, Disk,
                     DiskAsperity, DiskInterfaceRow, DiskStation, DiskTopography, DiskV51, DiskWave, DiskZone,
                     FlutterMenu, GridControl, Housing, InitialCondition, Intermolecular, LoadUnload, Problem,
                     Ramp, RampPoint, RotorHub, Shock, SliderAsperity, SliderRoughness, SliderWave,
                     SolutionControl, SpeedPoint, SpindleMotor, StartStop, SupportSystem, SuspensionMenu,
                     TrackAccessing, TrackProfileMenu, describe_fields)
from .v51 import (LAYOUT_51, fields_lost_in_51, format_dynamics_def, held_view, parse_dynamics_def,
                  read_dynamics_def, write_dynamics_def)
from .v64 import (LAYOUT_64, fields_lost_in_64, format_dynluls_def, parse_dynluls_def, read_dynluls_def,
                  write_dynluls_def)

__all__ = [
    # limits and checks
    "MAX_CONTACT_ELEMENTS", "MAX_CONTACT_ZONES", "MAX_GRID_POINTS", "MAX_GRID_SECTIONS",
    "check_deck", "file_index",
    # the deck
    "GAP_FROM_COORDS", "GAP_FROM_COORDS_BELOW", "AccelPoint", "Actuator", "Air", "BaseInterfaceNode",
    "BasePlate", "BearingNode", "Contact", "ContactElement", "ContactZoneMenu", "Deck", "DeckSource",
    "Disk", "DiskAsperity", "DiskInterfaceRow", "DiskStation", "DiskTopography", "DiskV51", "DiskWave",
    "DiskZone", "FlutterMenu", "GridControl", "Housing", "InitialCondition", "Intermolecular",
    "LoadUnload", "Problem", "Ramp", "RampPoint", "RotorHub", "Shock", "SliderAsperity",
    "SliderRoughness", "SliderWave", "SolutionControl", "SpeedPoint", "SpindleMotor", "StartStop",
    "SupportSystem", "SuspensionMenu", "TrackAccessing", "TrackProfileMenu", "describe_fields",
    # paths and comparison
    "get_path", "set_path", "leaf_items", "same_value",
    # dialects
    "LAYOUT_51", "read_dynamics_def", "parse_dynamics_def", "format_dynamics_def", "write_dynamics_def",
    "held_view", "fields_lost_in_51",
    "LAYOUT_64", "read_dynluls_def", "parse_dynluls_def", "format_dynluls_def", "write_dynluls_def",
    "fields_lost_in_64",
    "DECK_NAMES", "DIALECTS", "Dialect", "deck_dialect", "find_deck", "read_deck", "read_deck_file",
]
