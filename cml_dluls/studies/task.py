"""One run of a study, as a worker executes it: :func:`run_task`.

The task is a pure function of the input files' bytes, the deck's file name, the
parameter values and the study's run options: it lays the files out in a scratch
folder, applies the options and parameters to the deck, runs the simulation, and
returns the row of the results table (parameters, metrics, status, wall time,
worker) with the outputs as a compressed archive when they are to be kept.  A run
that fails is a row with its status (``input-error``, ``diverged`` or ``error``)
and the message; the metrics of a diverged run are those of the rows it wrote.
"""
from __future__ import annotations

import time
from pathlib import Path

from ..errors import InputError, NumericalError
from ..io.deck import read_deck_file
from ..io.results import read_results
from ..io.study_runs import copy_outputs, output_names, pack_outputs, scratch_run_folder, write_deck
from ..profiles import NumericsProfile
from .metrics import empty_metrics, first_contact, run_metrics
from .parameters import apply_parameters

__all__ = ["run_task", "KEEP_CHOICES", "OUTPUTS_FOLDER"]

KEEP_CHOICES = ("all", "none", "failed")
OUTPUTS_FOLDER = "out"


def _worker_name() -> str:
    try:
        from distributed import get_worker
        return str(get_worker().address)
    except (ImportError, ValueError):
        return "local"


def _prepare_deck(folder: Path, deck_name: str, values: dict, options: dict):
    deck = read_deck_file(folder / deck_name)
    if options.get("tf") is not None:
        deck.problem.tf = float(options["tf"])
    apply_parameters(deck, values)
    write_deck(deck, folder / deck_name)
    return deck


def run_task(files: dict, deck_name: str, values: dict, options: dict, run_id: str,
             keep: str = "failed", shared_runs: str | None = None) -> dict:
    """Run one case; returns ``{"row": ..., "archive": bytes | None, "run_s": float}``.

    ``keep``: ``all``, ``none`` or ``failed`` (the outputs of failed runs only).
    ``shared_runs``: a folder the worker can write (``STUDY/runs`` on a shared file
    system); the outputs are then copied to ``shared_runs/<id>/`` instead of archived.
    """
    from ..simulation import run

    t0 = time.perf_counter()
    row = {"id": run_id, **values, **empty_metrics(), "status": "ok", "message": None}
    archive, run_s = None, 0.0
    luls_opt = 0
    with scratch_run_folder(files) as folder:
        out = folder / OUTPUTS_FOLDER
        try:
            deck = _prepare_deck(folder, deck_name, values, options)
            luls_opt = deck.luls.luls_opt
            profile = NumericsProfile.from_name(options.get("profile") or "corrected")
            profile = profile.with_switches(options.get("switches") or [])
            kwargs = {k: options[k] for k in ("start", "time_step", "tol")
                      if options.get(k) not in (None, "fixed")}
            if options.get("stop_at_contact"):
                kwargs["stop_when"] = first_contact(options.get("metrics_from"))
            t_run = time.perf_counter()
            try:
                res = run(folder, profile=profile, out=out, quiet=True, **kwargs)
            finally:
                run_s = time.perf_counter() - t_run
            row.update(run_metrics(res, luls_opt, options.get("metrics_from")))
            stopped = (getattr(res, "stats", None) or {}).get("stopped")
            if stopped:
                row["message"] = f"stopped at the first {stopped} (t = {res.stats['t']:.6g} s)"
        except InputError as exc:
            row["status"], row["message"] = "input-error", str(exc)
        except NumericalError as exc:
            row["status"], row["message"] = "diverged", str(exc)
            try:
                row.update(run_metrics(read_results(out), luls_opt, options.get("metrics_from")))
            except (InputError, OSError, ValueError):
                pass
        except Exception as exc:        # any other failure is a row, never the end of a study
            row["status"], row["message"] = "error", f"{type(exc).__name__}: {exc}"
        failed = row["status"] != "ok"
        if (keep == "all" or (keep == "failed" and failed)) and out.is_dir():
            names = output_names(out, ())
            if shared_runs:
                copy_outputs(out, names, Path(shared_runs) / run_id)
            else:
                archive = pack_outputs(out, names)
    row["wall_s"] = time.perf_counter() - t0
    row["worker"] = _worker_name()
    return {"row": row, "archive": archive, "run_s": run_s}
