"""cml-dluls: Python port of the CML Dynamic Load/Unload/Shock simulator v5.1.

Layers (each a subpackage):

* :mod:`cml_dluls.io` -- file formats: legacy input readers/writers, output writers, tables
* :mod:`cml_dluls.geometry` -- slider geometry (recess, crown/camber/twist) and the grid
* :mod:`cml_dluls.airbearing` -- air-bearing solvers behind one interface (``fv``, ``fe``)
* :mod:`cml_dluls.structure` -- suspension (Newmark), disk, ramp, actuator, shock
* :mod:`cml_dluls.contact` -- asperity contact, bulk impact, intermolecular forces
* :mod:`cml_dluls.simulation` -- the time loop coupling them and writing outputs
* :mod:`cml_dluls.suspension_models` -- fileproc (ANSYS exports) and the HGA model builder
* :mod:`cml_dluls.api` -- ``steady(path)``: reads a run directory, picks the steady solver
* :mod:`cml_dluls.cli` / :mod:`cml_dluls.commands` -- the command line on top

Numerics profiles (``corrected`` default, ``legacy``) are in :mod:`cml_dluls.profiles`.
"""
from __future__ import annotations

__version__ = "0.1.0"

from .errors import InputError, NumericalError  # noqa: E402
from .profiles import NumericsProfile  # noqa: E402


def read_case(path="."):
    """Read every input file of a run directory into a :class:`~cml_dluls.case.Case`."""
    from .case import read_case as _read_case
    return _read_case(path)


def run(path=".", profile="corrected", tf=None, *, start="deck", **kwargs):
    """Run the dynamic simulation of a run directory; returns ``Results``.

    ``start``: ``"deck"`` (the deck's initial attitude, default) or ``"steady"`` (steady
    flight: the deck's steady balance, the suspension at rest in its static equilibrium)."""
    from .simulation import run as _run
    return _run(path, profile=profile, tf=tf, start=start, **kwargs)


def steady(path=".", **kwargs):
    """Solve the steady flying attitude directly; returns ``SteadyState``."""
    from .api import steady as _steady
    return _steady(path, **kwargs)


def sweep(file, client=None, **kwargs):
    """Run the design study of a study file on dask.distributed; returns a ``pandas.DataFrame``
    (one row per run).  Keyword options: see :func:`cml_dluls.studies.driver.sweep`."""
    from .studies.driver import sweep as _sweep
    return _sweep(file, client=client, **kwargs)


__all__ = ["InputError", "NumericalError", "NumericsProfile", "read_case", "run", "steady", "sweep",
           "__version__"]
