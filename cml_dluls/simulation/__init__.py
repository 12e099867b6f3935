"""The coupled time loop: state, setup, stepper, controller.

* :mod:`.setup` -- pre-processing (grid, air bearing, suspension, t = 0 state);
* :mod:`.state` -- the time-varying state (dataclasses);
* :mod:`.stepper` -- one coarse step with the coupling iteration, fine stepping;
* :mod:`.controller` -- the loop, output schedules, progress, interruption;
* :mod:`.disk_coupling` -- the disk in the loop; :mod:`.v51_rows` -- v5.1 rows.

``run(path, profile="corrected", tf=None) -> Results`` is the Python API of
docs/cli.md.
"""
from __future__ import annotations


def run(path=".", profile="corrected", tf=None, **kwargs):
    """Run the simulation of a run directory; returns :class:`~cml_dluls.io.results.Results`.

    ``profile``: ``"corrected"`` (default), ``"legacy"`` or a
    :class:`~cml_dluls.profiles.NumericsProfile`; ``tf`` overrides the final time (s);
    keyword options: ``out`` (output directory, default ``path``), ``air_bearing``
    (``"fv"``), ``quiet`` (default True), ``solver`` (Reynolds solver ``"legacy"`` /
    ``"newton"``), ``max_steps``, ``disk_reaction`` (corrected profile: the slider's
    reaction loads the FE disk, see :mod:`.disk_coupling`; default False = one-way),
    ``start`` (``"deck"``: the deck's initial attitude, default; ``"steady"``: steady
    flight, see :func:`.deck_steady.with_start`), ``time_step`` (``"fixed"``, the deck's
    dt, default; ``"adaptive"``: error-controlled steps, docs/numerics.md §19) with ``tol``,
    ``dt_max`` and ``output_dt``, ``fe_mesh`` (the FE film's mesh options under
    ``air_bearing="fe"``).
    """
    from .controller import run_case
    return run_case(path, profile=profile, tf=tf, **kwargs)


__all__ = ["run"]
