"""Running a study on dask.distributed: :func:`sweep`.

The driver reads the study (:mod:`.definition`) and the run folder's input files,
plans the runs (every combination for a grid study; the bisection of
:mod:`.bisection` per combination for a threshold study), submits the runs that
have no row yet as tasks (:func:`.task.run_task`) and writes each finished row to
``STUDY/results.csv`` as it arrives.

* Cluster: an existing ``client``; else a scheduler by address; else a
  ``LocalCluster`` of single-threaded worker processes (one per core, or
  ``workers``), bound to 127.0.0.1, with the numba, OpenMP and BLAS thread counts
  set to 1 in every worker.
* Resumable: a run is keyed by a hash of the input files, the run options and its
  parameter values (:func:`run_id`); a run with a row in ``results.csv`` is not run
  again, so a second call runs only what is missing.
* Interruption (Ctrl-C): the pending tasks are cancelled and the finished rows
  stay; :class:`KeyboardInterrupt` propagates.
* A failed run is a row with its status; a task whose worker was lost is submitted
  once more, and a second loss is a row with status ``error``.
* At the end ``results.csv`` is rewritten in the study's order and, for a threshold
  study, ``thresholds.csv`` is written (the outer parameters, safe, unsafe, runs).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

from ..io.study_results import ResultsAppender, StudyLog, read_table_rows, write_table
from ..io.study_runs import files_digest, read_input_files, unpack_outputs
from .bisection import bisect_state
from .definition import Study, read_study
from .metrics import METRICS, empty_metrics
from .progress import StudyProgress
from .task import KEEP_CHOICES, run_task

__all__ = ["sweep", "run_id", "results_columns", "thresholds_columns", "study_folder",
           "WORKER_ENV", "RESULTS_CSV", "THRESHOLDS_CSV", "STUDY_LOG", "RUNS_FOLDER"]

RESULTS_CSV = "results.csv"
THRESHOLDS_CSV = "thresholds.csv"
STUDY_LOG = "study.log"
RUNS_FOLDER = "runs"
STATUS_COLUMNS = ("status", "message", "wall_s", "worker")
TEXT_COLUMNS = ("id", "status", "message", "worker")
#: environment of the worker processes of the default LocalCluster
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
              "MKL_NUM_THREADS": "1", "VECLIB_MAXIMUM_THREADS": "1", "NUMEXPR_NUM_THREADS": "1"}
WAIT_S = 0.5


def results_columns(study: Study) -> list[str]:
    return ["id", *study.parameter_columns, *METRICS, *STATUS_COLUMNS]


def thresholds_columns(study: Study) -> list[str]:
    return [*study.outer_names, "safe", "unsafe", "runs"]


def study_folder(study: Study, out=None) -> Path:
    """The study's output folder: ``out``, by default the study file's stem beside it."""
    return Path(out) if out is not None else study.file.parent / study.file.stem


def input_paths(study: Study) -> list[Path]:
    """The input files of the run folder (deck, rail.dat, suspension, option files)."""
    from ..case import read_case
    case = read_case(study.base)
    return [case.deck_path, case.directory / "rail.dat", *case.suspension.files, *case.files.values()]


def run_id(digest: dict, study: Study, values: dict) -> str:
    """The key of a run: a hash of the input files, the run options and the values."""
    payload = {"deck": study.deck_name, "files": digest, "options": study.run_options(),
               "values": {k: repr(float(v)) for k, v in values.items()}}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]


# ------------------------------------------------------------------ plans
class GridPlan:
    """Every combination of the parameters, each one run."""

    def __init__(self, study: Study, make_id):
        self.runs = []
        seen = set()
        for values in study.combinations():
            rid = make_id(values)
            if rid not in seen:
                seen.add(rid)
                self.runs.append((rid, values))

    def needed(self, rows: dict) -> list:
        return [(rid, v) for rid, v in self.runs if rid not in rows]

    def ordered(self, rows: dict) -> list:
        return [rows[rid] for rid, _ in self.runs if rid in rows]

    def total(self, rows: dict) -> int:
        return len(self.runs)

    def threshold_rows(self, rows: dict):
        return None


class _Outcomes:
    """The outcomes of one combination's runs, by value of the bisected parameter."""

    def __init__(self, plan: "ThresholdPlan", combo: dict, rows: dict):
        self.plan, self.combo, self.rows = plan, combo, rows

    def _row(self, v):
        return self.rows.get(self.plan.make_id(self.plan.values(self.combo, v)))

    def __contains__(self, v) -> bool:
        return self._row(v) is not None

    def __getitem__(self, v):
        row = self._row(v)
        if row is None:
            raise KeyError(v)
        if row.get("status") != "ok":
            return None
        return self.plan.criterion(row)


class ThresholdPlan:
    """For each combination of the outer parameters, the bisection of one parameter."""

    def __init__(self, study: Study, make_id):
        self.t = study.threshold
        self.criterion = self.t.criterion
        self.make_id = make_id
        self.combos = study.combinations()
        width = (self.t.high - self.t.low) / (self.t.rtol * max(abs(self.t.low), 1e-300))
        self.max_runs = 2 + max(0, math.ceil(math.log2(max(width, 1.0))))

    def values(self, combo: dict, v: float) -> dict:
        return {**combo, self.t.parameter: v}

    def state(self, combo: dict, rows: dict):
        return bisect_state(self.t.low, self.t.high, self.t.rtol, _Outcomes(self, combo, rows))

    def needed(self, rows: dict) -> list:
        out, seen = [], set()
        for combo in self.combos:
            for v in self.state(combo, rows).needed:
                values = self.values(combo, v)
                rid = self.make_id(values)
                if rid not in seen:
                    seen.add(rid)
                    out.append((rid, values))
        return out

    def ordered(self, rows: dict) -> list:
        out, seen = [], set()
        for combo in self.combos:
            st = self.state(combo, rows)
            for v in st.tried + st.needed:
                rid = self.make_id(self.values(combo, v))
                if rid in rows and rid not in seen:
                    seen.add(rid)
                    out.append(rows[rid])
        return out

    def total(self, rows: dict) -> int:
        n = 0
        for combo in self.combos:
            st = self.state(combo, rows)
            n += len(st.tried) if st.done else self.max_runs
        return n

    def threshold_rows(self, rows: dict) -> list:
        out = []
        for combo in self.combos:
            st = self.state(combo, rows)
            out.append({**combo, "safe": st.safe, "unsafe": st.unsafe, "runs": len(st.tried),
                        "_note": st.note})
        return out


# ------------------------------------------------------------------ the cluster
class _Runner:
    """The dask client of a study, started on first use; closes what it started."""

    def __init__(self, client=None, scheduler=None, workers=None, progress=None):
        self._client = client
        self._own = []
        self.scheduler = scheduler
        self.workers = workers
        self.progress = progress
        self.description = "the given client"

    @property
    def client(self):
        if self._client is None:
            from distributed import Client
            if self.scheduler:
                self._client = Client(self.scheduler)
                self._own.append(self._client)
                self.description = f"scheduler {self.scheduler}"
            else:
                import logging

                import dask
                from distributed import LocalCluster
                n = int(self.workers or os.cpu_count() or 1)
                with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
                    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                           env=dict(WORKER_ENV), silence_logs=logging.ERROR)
                self._own.append(cluster)
                self._client = Client(cluster)
                self._own.insert(0, self._client)
                self.description = f"LocalCluster of {n} single-threaded workers"
            services = self._client.scheduler_info().get("services", {})
            if "dashboard" in services and self.progress is not None:
                self.progress.message(f"dask dashboard: {self._client.dashboard_link}")
        return self._client

    def submit(self, args: tuple, key: str):
        return self.client.submit(run_task, *args, key=key, pure=False)

    def wait(self, futures, timeout: float) -> list:
        from distributed import wait
        try:
            done, _ = wait(list(futures), timeout=timeout, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return []
        return list(done)

    def cancel(self, futures) -> None:
        if self._client is not None and futures:
            try:
                self._client.cancel(list(futures))
            except Exception:           # the cluster may already be going down
                pass

    def close(self) -> None:
        for obj in self._own:
            try:
                obj.close()
            except Exception:
                pass
        self._own = []


def _lost_row(rid: str, values: dict, exc: BaseException) -> dict:
    return {"id": rid, **values, **empty_metrics(), "status": "error",
            "message": f"task lost twice ({type(exc).__name__}: {exc})", "wall_s": None,
            "worker": None}


def _describe(values: dict) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in values.items())


# ------------------------------------------------------------------ sweep
def sweep(file, client=None, *, workers: int | None = None, scheduler: str | None = None,
          out=None, keep_outputs: str = "failed", shared: bool = False, progress: bool = False):
    """Run the study of ``file`` and return its results table (one row per run).

    ``client``: a ``distributed.Client`` to use; otherwise ``scheduler`` (an address
    such as ``tcp://host:8786``), otherwise a LocalCluster of ``workers`` (default:
    one per core) single-threaded worker processes.  ``out``: the study folder
    (default: the file's stem beside it).  ``keep_outputs``: ``all``, ``none`` or
    ``failed``.  ``shared``: the study folder is on a file system the workers see at
    the same path (they write ``runs/<id>/`` themselves).  ``progress``: a progress
    bar on stderr.  Returns a ``pandas.DataFrame``; its ``attrs`` hold ``folder``, ``run_s``
    (the seconds each run of this call spent in the simulation, by id) and, for a threshold
    study, ``thresholds`` (with the bisection's ``note`` per combination).
    """
    import pandas as pd

    if keep_outputs not in KEEP_CHOICES:
        raise ValueError(f"keep_outputs must be one of {', '.join(KEEP_CHOICES)}")
    study = read_study(file)
    folder = study_folder(study, out)
    files = read_input_files(input_paths(study))
    digest = files_digest(files)
    columns = results_columns(study)
    rows = {r["id"]: r for r in read_table_rows(folder / RESULTS_CSV, columns, TEXT_COLUMNS)}

    def make_id(values):
        return run_id(digest, study, values)

    plan = ThresholdPlan(study, make_id) if study.threshold else GridPlan(study, make_id)
    options = study.run_options()
    shared_runs = str((folder / RUNS_FOLDER).resolve()) if shared else None
    bar = StudyProgress(progress)
    runner = _Runner(client, scheduler, workers, bar)
    slog = StudyLog(folder / STUDY_LOG)
    pending: dict = {}             # run id -> (future, values, attempt)
    run_seconds: dict = {}         # run id -> seconds in the simulation (runs of this call)
    failed = sum(1 for r in rows.values() if r.get("status") != "ok")
    done_before = len(rows)
    slog.write(f"study {study.file} (base {study.base}, {study.deck_name}); "
               f"{len(rows)} rows already in {RESULTS_CSV}")
    try:
        with ResultsAppender(folder / RESULTS_CSV, columns) as table:
            while True:
                for rid, values in plan.needed(rows):
                    if rid not in pending:
                        args = (files, study.deck_name, values, options, rid, keep_outputs, shared_runs)
                        pending[rid] = (runner.submit(args, f"cml-dluls-run-{rid}-0"), values, 0)
                        if len(pending) == 1 and not bar.done_here:
                            slog.write(f"running on {runner.description}")
                if not pending:
                    break
                by_future = {f: rid for rid, (f, _, _) in pending.items()}
                for fut in runner.wait(by_future, WAIT_S):
                    rid = by_future[fut]
                    _, values, attempt = pending.pop(rid)
                    try:
                        result = fut.result()
                    except Exception as exc:      # worker lost, task killed or cancelled
                        if attempt < 1:
                            slog.write(f"{rid}: task lost ({type(exc).__name__}: {exc}); retried once")
                            args = (files, study.deck_name, values, options, rid, keep_outputs,
                                    shared_runs)
                            pending[rid] = (runner.submit(args, f"cml-dluls-run-{rid}-1"), values, 1)
                            continue
                        result = {"row": _lost_row(rid, values, exc), "archive": None}
                    row = result["row"]
                    rows[rid] = row
                    run_seconds[rid] = result.get("run_s")
                    table.append(row)
                    if result.get("archive"):
                        unpack_outputs(result["archive"], folder / RUNS_FOLDER / rid)
                    failed += row["status"] != "ok"
                    bar.done_here += 1
                    msg = f" ({row['message']})" if row.get("message") else ""
                    wall = f"{row['wall_s']:.2f} s" if row.get("wall_s") is not None else "-"
                    slog.write(f"{rid} {row['status']}: {_describe(values)}; {wall} on "
                               f"{row.get('worker')}{msg}")
                bar.update(len(rows), plan.total(rows), failed, len(pending))
    except KeyboardInterrupt:
        runner.cancel([f for f, _, _ in pending.values()])
        bar.close()
        slog.write(f"interrupted: {len(rows)} rows kept in {RESULTS_CSV} "
                   f"({len(rows) - done_before} new), {len(pending)} runs cancelled")
        slog.close()
        runner.close()
        raise
    except BaseException:
        runner.close()
        slog.close()
        raise
    runner.close()
    bar.update(len(rows), plan.total(rows), failed, 0, force=True)
    bar.close()
    ordered = plan.ordered(rows)
    stale = len(rows) - len(ordered)
    write_table(folder / RESULTS_CSV, columns, ordered)
    if stale:
        slog.write(f"{stale} rows of runs that are not in this study were dropped from {RESULTS_CSV}")
    trows = plan.threshold_rows(rows)
    if trows is not None:
        write_table(folder / THRESHOLDS_CSV, thresholds_columns(study), trows)
        for tr in trows:
            if tr["_note"]:
                where = _describe({k: tr[k] for k in study.outer_names}) or "the single combination"
                slog.write(f"threshold at {where}: {tr['_note']}")
                bar.message(f"warning: threshold at {where}: {tr['_note']}")
    slog.write(f"finished: {len(ordered)} runs, {failed} failed, {len(rows) - done_before} run now")
    slog.close()
    df = pd.DataFrame(ordered, columns=columns)
    df.attrs["folder"] = str(folder)
    df.attrs["run_s"] = run_seconds
    if trows is not None:
        df.attrs["thresholds"] = pd.DataFrame(trows, columns=[*thresholds_columns(study), "_note"]
                                              ).rename(columns={"_note": "note"})
    return df
