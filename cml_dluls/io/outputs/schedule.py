"""Which output files a run writes (§7.3) and when each gets a row (§7.0).

Section numbers (§7.x) are those of ``docs/file-formats.md``.

* :class:`OutputOptions`: the deck options that decide the file set;
  :func:`files_for_options` lists the time-history files they open.
* :func:`writes_at`: whether a file gets a row at one of the time stepper's
  write :data:`EVENTS` (schedule groups A-D).
"""
from __future__ import annotations

from dataclasses import dataclass

from .catalogue import LEGACY_FILES, V51_FILES, FileSpec, cestatii_spec, file_spec, vector_spec

__all__ = ["OutputOptions", "files_for_options", "EVENTS", "writes_at"]


@dataclass(frozen=True)
class OutputOptions:
    """The deck options that decide which output files exist (§7.3).

    ``dialect`` is ``"6.4"`` for a run read from ``dynluls.def`` and ``"5.1"``
    for one read from ``dynamics.def``.  The ``n_*`` sizes fix the width of
    the files whose row length depends on the model.
    """
    dialect: str = "6.4"
    luls_opt: int = 0
    outp_opt: int = 0
    disk_opt: int = 0
    data_opt_disk: int = 0
    supp_opt: int = 0
    data_opt_supp: int = 0
    n_contact_elements: int = 1
    n_disk_dofs: int = 0
    n_disk_intf_dofs: int = 0
    n_fdb_values: int = 0

    def __post_init__(self):
        if self.dialect not in ("6.4", "5.1"):
            raise ValueError(f"dialect must be '6.4' or '5.1', not {self.dialect!r}")

    @classmethod
    def from_deck(cls, deck, n_disk_dofs: int = 0, n_disk_intf_dofs: int = 0,
                  n_fdb_values: int = 0) -> "OutputOptions":
        """Options of a :class:`~cml_dluls.io.deck.Deck` (dialect from ``deck.source``).

        The model sizes (disk DOFs, interface DOFs, fluid-bearing values) are
        known only once the models are built, so they are passed in.
        """
        src = getattr(deck, "source", None)
        dialect = getattr(src, "dialect", None) or "6.4"
        luls, disk, supp = deck.luls, deck.disk, deck.support
        return cls(dialect=dialect, luls_opt=int(luls.luls_opt), outp_opt=int(luls.outp_opt),
                   disk_opt=int(disk.disk_opt), data_opt_disk=int(disk.data_opt_disk),
                   supp_opt=int(supp.supp_opt), data_opt_supp=int(supp.data_opt_supp),
                   n_contact_elements=len(deck.suspension.elements),
                   n_disk_dofs=n_disk_dofs, n_disk_intf_dofs=n_disk_intf_dofs,
                   n_fdb_values=n_fdb_values)


def files_for_options(opts: OutputOptions) -> list[FileSpec]:
    """Time-history files opened by a run with these options (§7.3).

    Every 6.4 run opens hpoint, hfloor, fhhist, wload, cpressures, contact,
    impact, imf, electro, slider, cestatii, lultab, beam and actuator;
    ``luls_opt = 0`` adds disk_atd; w_disk needs also ``disk_opt = 1`` and
    ``data_opt_disk = 1``; disk_intf and w_FDB need ``supp_opt != 0`` and
    ``data_opt_supp = 1`` (init.f opens them whatever disk_opt is; §7.6.10).
    A v5.1 run writes the same set (cpressures, imf and lultab in their v5.1
    layouts) plus attitude.dat, and shock.dat when ``luls_opt = 0`` (the
    shock.dat row of §7.4, "only when luls_opt = 0").
    """
    d = opts.dialect
    specs = [file_spec(s, d) for s in ("hpoint", "hfloor", "fhhist", "wload", "cpressures",
                                        "contact", "impact", "imf", "electro", "slider")]
    specs.append(cestatii_spec(opts.n_contact_elements))
    specs += [file_spec(s, d) for s in ("lultab", "beam", "actuator")]
    if opts.luls_opt == 0:
        specs.append(LEGACY_FILES["disk_atd"])
        if opts.disk_opt == 1 and opts.data_opt_disk == 1:
            specs.append(vector_spec("w_disk", opts.n_disk_dofs))
        if opts.supp_opt != 0 and opts.data_opt_supp == 1:
            specs.append(vector_spec("disk_intf", 3 * opts.n_disk_intf_dofs))
            specs.append(vector_spec("w_FDB", opts.n_fdb_values))
    if d == "5.1":
        specs.append(V51_FILES["attitude"])
        if opts.luls_opt == 0:
            specs.append(V51_FILES["shock"])
    return specs


# ----------------------------------------------------------------------------
# write schedule (§7.0, "Write schedule groups")
# ----------------------------------------------------------------------------

#: the moments at which the time stepper writes rows
EVENTS = ("start", "coarse", "substep", "interval_end")

_SCHEDULE = {
    # group: events written
    "A": {"start", "coarse", "interval_end"},        # one row per coarse interval in fine mode
    "B": {"coarse", "substep"},                      # no t = 0 row; every fine sub-step
    "C": {"start", "coarse", "substep"},
    "D": {"start", "coarse", "interval_end"},        # disk_atd (and v5.1 shock.dat)
}
_SCHEDULE_D = {
    "w_disk": {"coarse", "interval_end"},            # no t = 0 row
    "disk_intf": {"coarse"},                         # coarse steps only
    "w_FDB": {"coarse"},
}


def writes_at(spec: FileSpec, event: str) -> bool:
    """Whether a file gets a row at ``event`` (§7.0).

    Events: ``"start"`` (the t = 0 row), ``"coarse"`` (a normal step of size
    dt), ``"substep"`` (one fine sub-step after a crash/non-convergence),
    ``"interval_end"`` (the end of a fine-stepped coarse interval, after its
    last sub-step).  Group A: t = 0, coarse steps and one row per fine
    interval; B: coarse steps and every sub-step, no t = 0 row; C: t = 0,
    coarse steps and every sub-step; D: disk_atd (v5.1 shock.dat) t = 0,
    coarse, once per fine interval; w_disk coarse and once per fine interval;
    disk_intf and w_FDB coarse steps only.
    """
    if event not in EVENTS:
        raise ValueError(f"event must be one of {EVENTS}, not {event!r}")
    events = _SCHEDULE_D.get(spec.stem) or _SCHEDULE[spec.group]
    return event in events


