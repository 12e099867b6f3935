"""Python API on top of the layers: ``steady(path)`` (``cml_dluls.steady``, ``cml-dluls steady``).

:func:`steady` reads the input files of a run directory and hands them to the solver of
the problem they describe:

* ``rail.dat`` + ``run.dat``: the CML Air problem (docs/numerics.md §18.2.1), on the
  finite-volume air bearing (:func:`~cml_dluls.airbearing.cmlair.steady.steady_from_run_dat`)
  or the FE air bearing (:func:`~cml_dluls.airbearing.fe.steady_fe.steady_fe_from_run_dat`);
* otherwise a dynamics deck, whose reduced suspension balances the air bearing
  (docs/numerics.md §18.2.2, :func:`~cml_dluls.simulation.deck_steady.steady_from_deck`).
"""
from __future__ import annotations

from pathlib import Path

from .airbearing.cmlair.problem import old_grid_size
from .airbearing.cmlair.steady import steady_from_run_dat
from .airbearing.fe.steady_fe import steady_fe_from_run_dat
from .airbearing.steady_types import SteadyState
from .errors import InputError
from .io.grid_files import read_grid_files
from .io.rail import read_rail, read_user_geometries
from .io.rundat import read_run_dat
from .simulation.deck_steady import steady_from_deck

__all__ = ["steady"]


def steady(path=".", *, nx=None, ny=None, uniform=False, air_bearing="fv",
           profile="corrected", fe_mesh=None) -> SteadyState:
    """Steady flying attitude of the run directory ``path``.

    ``profile`` (decks only): the numerics profile of the dynamic code whose steady
    state is wanted (``"corrected"`` default, ``"legacy"``, ``"oracle-corrected"`` or a
    :class:`~cml_dluls.profiles.NumericsProfile`); it decides the deck's grid and the
    legacy force quirks exactly as in ``cml-dluls run``.

    With ``rail.dat`` + ``run.dat`` the CML Air problem is solved (its rules,
    docs/numerics.md §18.2.1); otherwise the dynamics deck's reduced suspension balances
    the air bearing (§18.2.2).  ``fe_mesh`` (decks, ``air_bearing="fe"``): the FE film's
    :class:`~cml_dluls.airbearing.fe.mesh.MeshOptions` or a ready mesh (default: the time
    loop's mesh).
    """
    if air_bearing not in ("fv", "fe"):
        raise InputError(None, None, f"unknown air-bearing model {air_bearing!r}", "air-bearing")
    d = Path(path)
    if not d.is_dir():
        raise InputError(d, None, "not a directory")
    if (d / "run.dat").is_file() and (d / "rail.dat").is_file():
        if fe_mesh is not None:
            raise InputError(d / "run.dat", None, "--fe-mesh applies to a dynamics deck; a rail.dat "
                             "+ run.dat case refines its own FE mesh", "fe-mesh")
        rail = read_rail(d / "rail.dat")
        run = read_run_dat(d / "run.dat")
        if air_bearing == "fe":
            return _steady_fe(rail, run, nx, ny, uniform)
        return steady_from_run_dat(rail, run, nx=nx, ny=ny, uniform=uniform,
                                   user_geometry=read_user_geometries(d),
                                   old_grid=_old_grid(d, run, nx, ny, uniform))
    return steady_from_deck(d, nx=nx, ny=ny, uniform=uniform, profile=profile,
                            air_bearing=air_bearing, fe_mesh=fe_mesh)


def _old_grid(d, run, nx, ny, uniform):
    """The x.dat / y.dat values beside run.dat that ``ioldgrid = 1`` starts from
    (``None`` when not used or when a file is missing: the solver reports it)."""
    if run.ioldgrid != 1 or uniform:
        return None
    if not ((d / "x.dat").is_file() and (d / "y.dat").is_file()):
        return None
    return read_grid_files(d, *old_grid_size(run, nx, ny))


def _steady_fe(rail, run, nx, ny, uniform) -> SteadyState:
    """``--air-bearing fe``: the adaptive FE solve of the CML Air problem.

    Decision: ``--nx``/``--ny``/``--uniform`` describe a finite-volume grid and are
    refused with the FE air bearing (its mesh is adapted by its own error indicator).
    """
    if nx is not None or ny is not None or uniform:
        raise InputError(None, None, "--nx/--ny/--uniform set the finite-volume grid; the FE "
                         "air bearing adapts its own mesh", "air-bearing")
    return steady_fe_from_run_dat(rail, run)
