"""A study as the program uses it: :class:`Study`, read and checked by :func:`read_study`.

The keys of a study file (read by :mod:`cml_dluls.io.study_file`):

* ``base`` -- the run folder with the deck, relative to the study file (default ".");
* ``profile`` (``corrected``, ``legacy``, ``oracle-corrected``), ``switches``
  (``["NAME=legacy", ...]``, as ``cml-dluls run --switch``);
* ``time_step`` (``"fixed"``, the deck's dt, or ``"adaptive"``, error-controlled steps)
  and ``tol`` (the error tolerance of adaptive steps), passed to the run when it has
  those options; ``tf`` (s, the final time), an optional override of the deck (the
  deck's own dt is the parameter ``dt``);
* ``start`` -- the start of each run (passed to the run when it has that option);
* ``metrics_from`` (s) -- metrics over ``t >= metrics_from``;
* ``stop_at_contact`` (true/false) -- end each run at its first contact at or after
  ``metrics_from`` (the metrics of such a run cover the rows up to it).  Default: true
  in a threshold study whose criterion a contact decides (``contact``, ``contact or
  ...``), false otherwise; true with any other criterion is an input error;
* ``[parameters]`` -- a list of values per parameter (:mod:`.parameters` names),
  run as the cartesian product in file order;
* ``[threshold]`` -- ``parameter``, ``low``, ``high``, ``rtol`` (default 0.05) and
  ``criterion`` (:mod:`.criterion`): for each combination, the bisection of
  :mod:`.bisection`.

Every problem is an InputError naming the study file and the line of the key (or,
for a bad deck, the deck's file and line).
"""
from __future__ import annotations

import inspect
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from ..io.deck import find_deck, read_deck_file
from ..io.study_file import StudyText, read_study_file
from ..profiles import NumericsProfile
from .criterion import Criterion, CriterionError
from .metrics import METRICS
from .parameters import parameters_of

__all__ = ["Study", "Threshold", "read_study", "study_from_text", "TOP_KEYS", "THRESHOLD_KEYS"]

TOP_KEYS = ("base", "profile", "switches", "start", "tf", "time_step", "tol", "metrics_from",
            "stop_at_contact")
THRESHOLD_KEYS = ("parameter", "low", "high", "rtol", "criterion")
TABLES = ("parameters", "threshold")
DEFAULT_RTOL = 0.05


@dataclass(frozen=True)
class Threshold:
    parameter: str
    low: float
    high: float
    rtol: float
    criterion: Criterion


@dataclass
class Study:
    """A checked study: the run folder, the run options, the parameters and the threshold."""
    file: Path
    base: Path
    deck_name: str
    dialect: str
    profile: str = "corrected"
    switches: tuple = ()
    start: str | None = None
    tf: float | None = None
    time_step: str | None = None
    tol: float | None = None
    metrics_from: float | None = None
    stop_at_contact: bool = False
    parameters: dict = field(default_factory=dict)      # name -> list of values, file order
    threshold: Threshold | None = None
    units: dict = field(default_factory=dict)           # parameter name -> unit

    @property
    def name(self) -> str:
        return self.file.stem

    @property
    def outer_names(self) -> list[str]:
        return list(self.parameters)

    @property
    def parameter_columns(self) -> list[str]:
        """The parameter columns of the results table: outer ones, then the bisected one."""
        cols = list(self.parameters)
        if self.threshold is not None:
            cols.append(self.threshold.parameter)
        return cols

    def combinations(self) -> list[dict]:
        """Every combination of the outer parameters (cartesian product, file order)."""
        names = list(self.parameters)
        return [dict(zip(names, vals)) for vals in itertools.product(*self.parameters.values())]

    def run_options(self) -> dict:
        """What every run of the study shares besides the input files and parameters
        (``stop_at_contact`` only when set, so that the runs of other studies keep their keys)."""
        opts = {"profile": self.profile, "switches": list(self.switches), "start": self.start,
                "tf": self.tf, "time_step": self.time_step, "tol": self.tol,
                "metrics_from": self.metrics_from}
        if self.stop_at_contact:
            opts["stop_at_contact"] = True
        return opts


def _number(text: StudyText, table: str, key: str, value, *, positive=False, nonneg=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise text.error(table, key, f"{key} must be a finite number, found {value!r}")
    if positive and not value > 0:
        raise text.error(table, key, f"{key} must be > 0, found {value!r}")
    if nonneg and value < 0:
        raise text.error(table, key, f"{key} must be >= 0, found {value!r}")
    return float(value)


def run_accepts(option: str) -> bool:
    """Whether the simulation's run function has the keyword ``option``."""
    from ..simulation.controller import run_case
    return option in inspect.signature(run_case).parameters


def run_accepts_start() -> bool:
    """Whether the simulation's run function has a ``start`` option."""
    return run_accepts("start")


def _top(text: StudyText, study_kw: dict) -> None:
    top = text.top
    for key in top:
        if key not in TOP_KEYS:
            raise text.error("", key, f"unknown key {key!r} (keys: {', '.join(TOP_KEYS)}; "
                                      f"tables: {', '.join(TABLES)})")
    if "profile" in top:
        prof = top["profile"]
        if not isinstance(prof, str):
            raise text.error("", "profile", f"profile must be a string, found {prof!r}")
        try:
            NumericsProfile.from_name(prof)
        except ValueError as exc:
            raise text.error("", "profile", str(exc)) from None
        study_kw["profile"] = prof
    if "switches" in top:
        sw = top["switches"]
        if not isinstance(sw, list) or not all(isinstance(s, str) for s in sw):
            raise text.error("", "switches", f"switches must be a list of strings, found {sw!r}")
        try:
            NumericsProfile.from_name(study_kw.get("profile", "corrected")).with_switches(sw)
        except ValueError as exc:
            raise text.error("", "switches", str(exc)) from None
        study_kw["switches"] = tuple(sw)
    if "tf" in top:
        study_kw["tf"] = _number(text, "", "tf", top["tf"], positive=True)
    if "time_step" in top:
        mode = top["time_step"]
        if mode not in ("fixed", "adaptive"):
            raise text.error("", "time_step", f"time_step must be \"fixed\" or \"adaptive\", "
                                              f"found {mode!r}")
        if mode != "fixed" and not run_accepts("time_step"):
            raise text.error("", "time_step", f"time_step = {mode!r} is not supported yet "
                                              "(the run has fixed steps only)")
        study_kw["time_step"] = mode
    if "tol" in top:
        study_kw["tol"] = _number(text, "", "tol", top["tol"], positive=True)
        if not run_accepts("tol"):
            raise text.error("", "tol", "tol (the adaptive step's error tolerance) is not "
                                        "supported yet (the run has fixed steps only)")
    if "metrics_from" in top:
        study_kw["metrics_from"] = _number(text, "", "metrics_from", top["metrics_from"], nonneg=True)
    if "start" in top:
        start = top["start"]
        if not isinstance(start, str):
            raise text.error("", "start", f"start must be a string, found {start!r}")
        if not run_accepts_start():
            raise text.error("", "start", f"start = {start!r} is not supported yet "
                                          "(the run has no start option)")
        study_kw["start"] = start


def _stop_at_contact(text: StudyText, study_kw: dict, threshold) -> None:
    decided = threshold is not None and threshold.criterion.decided_by_contact()
    value = text.top.get("stop_at_contact", decided)
    if not isinstance(value, bool):
        raise text.error("", "stop_at_contact", f"stop_at_contact must be true or false, found {value!r}")
    if value and not decided:
        raise text.error("", "stop_at_contact", "stop_at_contact = true needs a threshold study whose "
                                                "criterion a contact decides (\"contact\" or \"contact or ...\")")
    study_kw["stop_at_contact"] = value


def _parameters(text: StudyText, known: dict) -> dict:
    table = text.tables.get("parameters", {})
    out = {}
    for name, values in table.items():
        if name not in known:
            raise text.error("parameters", name, f"unknown parameter {name!r} "
                                                 "(cml-dluls sweep --list-parameters DIR lists them)")
        if not isinstance(values, list) or not values:
            raise text.error("parameters", name, f"parameter {name!r} needs a non-empty list of values, "
                                                 f"found {values!r}")
        out[name] = [_number(text, "parameters", name, v) for v in values]
    return out


def _threshold(text: StudyText, known: dict, outer: dict) -> Threshold | None:
    if "threshold" not in text.tables:
        return None
    t = text.tables["threshold"]
    tab = "threshold"
    for key in t:
        if key not in THRESHOLD_KEYS:
            raise text.error(tab, key, f"unknown key {key!r} in [threshold] "
                                       f"(keys: {', '.join(THRESHOLD_KEYS)})")
    for key in ("parameter", "low", "high", "criterion"):
        if key not in t:
            raise InputError(text.path, text.line(tab), f"[threshold] needs {key!r}", key)
    name = t["parameter"]
    if not isinstance(name, str) or name not in known:
        raise text.error(tab, "parameter", f"unknown parameter {name!r} "
                                           "(cml-dluls sweep --list-parameters DIR lists them)")
    if name in outer:
        raise text.error(tab, "parameter", f"{name!r} is bisected and cannot also be in [parameters]")
    low = _number(text, tab, "low", t["low"])
    high = _number(text, tab, "high", t["high"])
    if not low < high:
        raise text.error(tab, "high", f"bad bracket: low = {low!r} must be below high = {high!r}")
    rtol = _number(text, tab, "rtol", t.get("rtol", DEFAULT_RTOL), positive=True)
    if not rtol < 1.0:
        raise text.error(tab, "rtol", f"rtol must be below 1, found {rtol!r}")
    crit = t["criterion"]
    if not isinstance(crit, str):
        raise text.error(tab, "criterion", f"criterion must be a string, found {crit!r}")
    try:
        criterion = Criterion(crit, METRICS)
    except CriterionError as exc:
        raise text.error(tab, "criterion", str(exc)) from None
    return Threshold(name, low, high, rtol, criterion)


def study_from_text(text: StudyText) -> Study:
    """Check a parsed study file against its run folder's deck."""
    for name in text.tables:
        if name not in TABLES:
            raise InputError(text.path, text.line(name), f"unknown table [{name}] "
                                                         f"(tables: {', '.join(TABLES)})")
    base_txt = text.top.get("base", ".")
    if not isinstance(base_txt, str):
        raise text.error("", "base", f"base must be a string (a folder), found {base_txt!r}")
    base = (text.path.parent / base_txt).resolve()
    if not base.is_dir():
        raise text.error("", "base", f"run folder {base_txt!r} not found (relative to the study file)")
    try:
        deck_path, dialect = find_deck(base)
    except InputError as exc:
        raise text.error("", "base", f"run folder {base_txt!r}: {exc.message}") from None
    deck = read_deck_file(deck_path)
    kw: dict = {}
    _top(text, kw)
    known = parameters_of(deck)
    params = _parameters(text, known)
    threshold = _threshold(text, known, params)
    _stop_at_contact(text, kw, threshold)
    units = {n: known[n].unit for n in list(params) + ([threshold.parameter] if threshold else [])}
    return Study(file=text.path, base=base, deck_name=deck_path.name, dialect=dialect,
                 parameters=params, threshold=threshold, units=units, **kw)


def read_study(path) -> Study:
    """Read and check a study file (InputError naming the file and line on any problem)."""
    return study_from_text(read_study_file(path))
