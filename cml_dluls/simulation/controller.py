"""The time loop: output frames, final time, progress, interruption, failures.

``docs/numerics.md`` §12 (loop ``IF (t .LE. tf) GOTO 5``) and
``docs/file-formats.md`` section 7 (write schedules, groups A-D; every column of
every file).  :func:`output_writer` composes the row writers of the run's output
sets (:mod:`.output_rows`, :mod:`.v51_rows`) into the :class:`OutputWriter` the
stepper reports to; :func:`run_case` is the loop (the ``cml-dluls run`` command
and :func:`cml_dluls.run` call it).

Interruption: SIGINT or SIGTERM sets a flag, the loop stops at the end of the
current step (every file then ends with a complete row of a completed step), the
files are closed and :class:`RunInterrupted` (a :class:`KeyboardInterrupt`)
propagates (CLI exit 130 / 143).  A second signal interrupts at once (every row
is written in one piece, so the files still end with a complete row).  A signal
before the first step leaves the output files untouched: they are written only
once the t = 0 state is computed.
"""
from __future__ import annotations

import math
import os
import shutil
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import InputError, printable
from ..io.grid_files import write_grid_files
from ..io.outputs import (OutputSet, write_final_fields, write_floor_samples,
                          write_topog)
from ..profiles import NumericsProfile
from .output_rows import CommonRows, Rows64, disktop_rows
from .setup import Model, build_model
from .state import FineMaxima, MinClearance, RunState
from .adaptive import (FIXED_STEP_TIME_RULE, VARIABLE_STEP_TIME_RULE, AdaptiveSettings,
                       check_time_step)
from .stepper import Stepper
from .v51_rows import RowsV51

__all__ = ["OutputWriter", "output_writer", "Progress", "run_case", "run_model",
           "resolve_profile", "RunInterrupted", "OutputWriteError", "check_output_directory",
           "steps_to"]


def resolve_profile(profile) -> NumericsProfile:
    if isinstance(profile, NumericsProfile):
        return profile
    return NumericsProfile.from_name(str(profile))


class OutputWriter:
    """The row writers of a run's output sets, called at the stepper's write points.

    Each call goes to every part in turn (:class:`~.output_rows.CommonRows` and the
    dialect's layout set, see :func:`output_writer`); ``io_time`` adds up the time spent
    writing.
    """

    def __init__(self, parts):
        self.parts = tuple(parts)
        self.io_time = 0.0

    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        t0 = time.perf_counter()
        for p in self.parts:
            p.group_a(st, mc, fine)
        self.io_time += time.perf_counter() - t0

    def group_b(self, st: RunState, events) -> None:
        t0 = time.perf_counter()
        for p in self.parts:
            p.group_b(st, events)
        self.io_time += time.perf_counter() - t0

    def actuator(self, act) -> None:
        t0 = time.perf_counter()
        for p in self.parts:
            p.actuator(act)
        self.io_time += time.perf_counter() - t0

    def disk_atd(self, st: RunState) -> None:
        t0 = time.perf_counter()
        for p in self.parts:
            p.disk_atd(st)
        self.io_time += time.perf_counter() - t0

    def disktop_snapshot(self, t: float, dt: float, hfloor) -> None:
        t0 = time.perf_counter()
        for p in self.parts:
            p.disktop_snapshot(t, dt, hfloor)
        self.io_time += time.perf_counter() - t0


def output_writer(model: Model, out: OutputSet) -> OutputWriter:
    """The writers of the files ``out`` opened: the common files, then the 6.4 layouts of
    cpressures/imf/lultab or, for a run read from ``dynamics.def``, the v5.1 set."""
    layouts = RowsV51 if out.options.dialect == "5.1" else Rows64
    return OutputWriter((CommonRows(model, out), layouts(model, out)))


class Progress:
    """A one-line progress bar on stderr: simulated time, steps, current fly height.

    The line fits the terminal's width (``shutil.get_terminal_size``, read at each refresh,
    one column short of it so that it never wraps): the bar shrinks first, then the
    rightmost fields (steps per second, then the step count) are left out.
    """

    #: bar length when the terminal is wide enough, and the shortest bar drawn
    BAR = 30
    MIN_BAR = 8

    def __init__(self, model: Model, enabled: bool, stream=None):
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.tf = model.tf
        self.dt = model.dt
        self.n_total = max(1, int(round(model.tf / model.dt)))
        self.last = 0.0
        self.start = time.perf_counter()
        self.xg = model.xg
        self.hm = model.hm

    def line(self, st: RunState, now: float, width: int) -> str:
        """The progress line for a terminal ``width`` columns wide (at most ``width - 1``)."""
        frac = min(1.0, st.t / self.tf) if self.tf > 0 else 1.0
        fh = st.attitude.hmin(self.xg) * self.hm * 1e9
        rate = st.step / max(now - self.start, 1e-9)
        fields = [f"t = {st.t * 1e6:9.2f} us", f"step {st.step}/{self.n_total}",
                  f"FH {fh:8.3f} nm", f"{rate:6.1f} steps/s"]
        room = max(width - 1, 1)
        info = "  ".join(fields)
        while len(fields) > 2 and len(info) + 3 + self.MIN_BAR > room:
            fields.pop(1 if len(fields) == 3 else -1)    # steps/s, then the step count
            info = "  ".join(fields)
        n = min(self.BAR, room - len(info) - 3)
        if n >= self.MIN_BAR:
            filled = int(frac * n)
            info = f"[{'#' * filled}{'-' * (n - filled)}] {info}"
        return info[:room].ljust(room)

    def update(self, st: RunState, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.5:
            return
        self.last = now
        import shutil

        width = shutil.get_terminal_size((80, 24)).columns
        self.stream.write("\r" + self.line(st, now, width))
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


class RunInterrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM stopped the run; ``signum`` names the signal (CLI exit 128 + signum).

    ``str()`` says where the run stopped and what the outputs hold."""

    def __init__(self, signum: int, message: str = ""):
        super().__init__(message)
        self.signum = signum


class OutputWriteError(Exception):
    """An output file could not be written mid-run (a full disk); the files hold every
    complete row written before (CLI exit 3)."""


_SIGNALS = tuple(s for s in (getattr(signal, "SIGINT", None), getattr(signal, "SIGTERM", None))
                 if s is not None)


class _Interrupt:
    """SIGINT / SIGTERM -> flag (stop after the current step); a second one raises at once."""

    def __init__(self):
        self.signum: Optional[int] = None
        self._old: dict = {}

    @property
    def requested(self) -> bool:
        return self.signum is not None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for s in _SIGNALS:
                self._old[s] = signal.getsignal(s)
                signal.signal(s, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.requested:
            raise RunInterrupted(signum, "stopped at once (second signal); the outputs hold "
                                         "every complete row")
        self.signum = signum

    def __exit__(self, *exc):
        for s, old in self._old.items():
            signal.signal(s, old)
        return False


def check_output_directory(out_dir: Path) -> None:
    """The output directory can be written: not a file, created if missing, writable.

    Raises InputError (exit 2) naming the directory; nothing is written into it."""
    shown = printable(str(out_dir))
    for p in (out_dir, *out_dir.parents):
        if p.exists():
            if not p.is_dir():
                what = "" if p == out_dir else f", so the output directory {shown} cannot be created"
                raise InputError(p, None, f"is a file, not a directory{what}")
            break
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(out_dir, None, f"cannot create the output directory {shown} "
                                        f"({exc.strerror or exc})") from None
    if not os.access(out_dir, os.W_OK | os.X_OK):
        raise InputError(out_dir, None, f"the output directory {shown} is not writable")


def _check_output_files(out_dir: Path, names, need_bytes: int) -> None:
    """Every output file can be opened for writing and the disk holds the rows of the run."""
    freed = 0
    for name in names:
        p = out_dir / name
        if not os.path.lexists(p):
            continue
        if p.is_dir():
            raise InputError(p, None, "an output file is a directory")
        if not os.access(p, os.W_OK):
            raise InputError(p, None, "the output file is not writable (permission denied)")
        freed += p.stat().st_size
    free = shutil.disk_usage(out_dir).free + freed
    if need_bytes > free:
        raise InputError(out_dir, None, f"not enough free space: the run writes about "
                                        f"{need_bytes / 1e6:.3g} MB, {free / 1e6:.3g} MB are free")


def _start_fields(m: Model, out_dir: Path) -> dict:
    """The field files written before the first step (name -> writer of that file)."""
    fields = {"topog.dat": lambda: write_topog(out_dir / "topog.dat", -m.hm * m.hxy)}
    if m.write_mesh:
        fields["x.dat"] = lambda: write_grid_files(out_dir, m.grid.x, m.grid.y)
        fields["y.dat"] = None
    topo = m.topography
    if topo is not None and (topo.disk.waves or topo.disk.asperities):
        # dtopog: sampled disk surfaces (docs/file-formats.md §7.2), at t = 0
        ra = m.bearing.numbers.ra / m.xl
        if topo.disk.waves:
            xf, h = topo.wave_samples(ra)
            fields["xfw.dat"] = lambda: write_floor_samples(out_dir, "wave", m.xl * xf, -m.hm * h)
            fields["wave3d.dat"] = None
        if topo.disk.asperities:
            xf_a, h_a = topo.asperity_samples(ra)
            fields["xfa.dat"] = lambda: write_floor_samples(out_dir, "asper", m.xl * xf_a, -m.hm * h_a)
            fields["asper3d.dat"] = None
    return fields


#: files written at the end (their size counts in the free-space check)
_END_FIELDS = ("presf_ABS.dat", "presf_cont.dat", "disktop.dat")


def run_model(model: Model, out_dir: Path, *, quiet: bool = True, max_steps: Optional[int] = None,
              progress_stream=None, adaptive: Optional["AdaptiveSettings"] = None,
              stop_when=None) -> dict:
    """Run the time loop of a built model, writing the legacy outputs into ``out_dir``.

    Returns timing statistics (steps, wall time, shares of air bearing, suspension and I/O).
    ``max_steps`` stops after that many coarse steps (benchmarks, tests); with
    ``adaptive`` (error-controlled steps, docs/numerics.md §19) it is the number of rows
    of the output grid.  ``stop_when(state, stepper)``, called after every step, ends the
    run early when it returns a reason (a string, reported as ``stats["stopped"]``), e.g.
    a study whose outcome is decided at the first contact.

    The output files are checked (writable, room for the rows) before any is touched, and
    written only once the t = 0 state is computed: a run that fails or is stopped before
    its first step leaves the files of an earlier run as they were.
    """
    out_dir = Path(out_dir)
    check_output_directory(out_dir)
    m = model
    t_start = time.perf_counter()
    c_start = time.process_time()
    outputs = OutputSet(out_dir, m.output.options, staged=True)
    fields = _start_fields(m, out_dir)
    n_steps = min(max_steps or math.inf, math.ceil(m.tf / m.dt) + 1)
    if adaptive is not None:
        n_steps = min(max_steps or math.inf, math.ceil(m.tf / adaptive.output_dt) + 1)
    _check_output_files(out_dir, outputs.filenames + list(fields) + list(_END_FIELDS),
                        n_steps * outputs.bytes_per_step())
    writer = output_writer(m, outputs)
    if hasattr(m.bearing, "time_rule"):
        # the squeeze term's time rule of this run (docs/numerics.md §19.7)
        m.bearing.time_rule = FIXED_STEP_TIME_RULE if adaptive is None else VARIABLE_STEP_TIME_RULE
    stepper = Stepper(m, writer)
    progress = Progress(m, not quiet, progress_stream)
    topo = m.topography
    st = None
    stopped = None
    try:
        with _Interrupt() as intr:
            st = stepper.initial()
            if intr.requested:
                raise RunInterrupted(intr.signum, "stopped before the first step; the output "
                                                  "files were not touched")
            for write in fields.values():
                if write is not None:
                    write()
            outputs.commit(keep=list(fields))
            loop = None if adaptive is None else adaptive.loop(m, stepper, writer, out_dir, max_steps)
            while True:
                st = stepper.coarse_step(st) if loop is None else loop.step(st)
                progress.update(st)
                if intr.requested:
                    raise RunInterrupted(intr.signum, f"stopped after step {st.step} (t = {st.t:.9g} s); "
                                                      "the outputs hold every row up to it")
                if stop_when is not None:
                    why = stop_when(st, stepper)
                    if why:
                        stopped = why
                        break
                if loop is not None:
                    if loop.done:
                        break
                    continue
                if not st.t <= m.tf:
                    break
                if max_steps is not None and st.step >= max_steps:
                    break
        asp = st.forces.asperity.pressure
        pc = np.zeros_like(st.p) if asp is None else asp
        disktop = None
        if topo is not None and topo.disk_analytic and stepper.last_hfloor is not None:
            disktop = disktop_rows(m, stepper.last_hfloor)   # the last get_toth's floor
        write_final_fields(out_dir, (st.p - 1.0).T, pc.T, disktop)
    except OSError as exc:
        if not outputs.committed:
            raise
        where = f"step {st.step + 1}, t = {st.t:.9g} s" if st is not None else "t = 0"
        path = exc.filename if exc.filename is not None else "an output file"
        raise OutputWriteError(f"{where}: cannot write {path}: {exc.strerror or exc}; the outputs "
                               "hold every complete row written before") from exc
    finally:
        if st is not None:
            progress.update(st, force=True)
        progress.close()
        outputs.close()
        if adaptive is not None:
            adaptive.close()
    wall = time.perf_counter() - t_start
    cpu = time.process_time() - c_start
    extra = {} if adaptive is None else adaptive.stats()
    return {"steps": st.step, "cpu": cpu, "fine_steps": st.fine_steps, "fine_intervals": st.fine_intervals,
            "t": st.t, "wall": wall, "io": writer.io_time, **stepper.timers, **extra,
            "coupling_passes": stepper.counts["passes"], "reynolds_iterations": stepper.counts["reynolds"],
            "stiffness_evaluations": (None if stepper.newton is None
                                      else stepper.newton.stats["stiffness"]),
            "stopped": stopped,
            "fe_unconverged": getattr(m.bearing, "unconverged", None),
            "fe_nodes": getattr(getattr(m.bearing, "mesh", None), "n_nodes", None)}


def steps_to(tf: float, dt: float) -> int:
    """Coarse steps that reach ``tf``: round(tf/dt) when tf/dt is that integer within a
    relative 1e-9 (never one more for the rounding of the sum of the steps), else the first
    step past tf."""
    r = tf / dt
    n = round(r)
    return max(1, int(n if abs(r - n) <= 1e-9 * r else math.ceil(r)))


def run_case(path=".", profile="corrected", tf=None, *, out=None, air_bearing: str = "fv",
             quiet: bool = True, solver: Optional[str] = None, max_steps: Optional[int] = None,
             disk_reaction: bool = False, start: str = "deck", time_step: str = "fixed",
             tol: Optional[float] = None, dt_max: Optional[float] = None,
             output_dt: Optional[float] = None, stop_when=None, fe_mesh=None):
    """Read the run directory ``path``, run it, write the outputs to ``out`` (default
    ``path``) and return the :class:`~cml_dluls.io.results.Results`.

    ``tf`` overrides the deck's final time: the run then takes :func:`steps_to` steps
    (the deck's tf keeps the legacy loop ``IF (t .LE. tf)``, which may take one step more
    when the sum of the steps rounds below tf).  ``stats`` of the result add ``setup``
    (reading, grid, steady solve and kernel compilation, s) and ``total`` (s).

    ``disk_reaction``: apply the slider's reaction to the FE disk (corrected profile only;
    the legacy disk is one-way coupled, see :mod:`.disk_coupling`).  ``start``: ``"deck"``
    (the deck's initial attitude) or ``"steady"`` (steady flight, see
    :func:`~.deck_steady.with_start`).  ``time_step``: ``"fixed"`` (the deck's dt) or
    ``"adaptive"`` (error-controlled steps of tolerance ``tol`` up to ``dt_max`` s, the
    outputs on the grid of ``output_dt``, default the deck's dt; corrected profile only,
    docs/numerics.md §19).  ``stop_when``: see :func:`run_model`.  ``fe_mesh``: the FE
    film's mesh options or a ready mesh under ``air_bearing="fe"`` (:func:`~.setup.build_model`;
    the run's statistics give its node count as ``fe_nodes``)."""
    from ..case import read_case
    from ..io.deck.checks import MAX_STEPS
    from ..io.results import read_results
    from .deck_steady import with_start
    t0 = time.perf_counter()
    prof = resolve_profile(profile)
    check_time_step(time_step, prof, air_bearing, tol, dt_max, output_dt)
    out_dir = Path(path) if out is None else Path(out)
    case = read_case(path)
    check_output_directory(out_dir)
    if tf is not None:
        tf = float(tf)
        dt = float(case.deck.problem.dt)
        if not (math.isfinite(tf) and tf > 0.0):
            raise InputError("--tf", None, f"the final time must be a finite number > 0 s, got {tf!r}")
        if tf / dt > MAX_STEPS:
            raise InputError("--tf", None, f"tf = {tf:g} s needs {tf / dt:.3g} steps of dt = {dt:g} s "
                                           f"(more than {MAX_STEPS:g})")
        n = steps_to(tf, dt if output_dt is None else float(output_dt))
        max_steps = n if max_steps is None else min(max_steps, n)
    model = build_model(case, prof, air_bearing=air_bearing, tf=tf, solver=solver,
                        disk_reaction=disk_reaction, fe_mesh=fe_mesh)
    model = with_start(case, model, start)
    setup = time.perf_counter() - t0
    adaptive = None
    if time_step == "adaptive":
        adaptive = AdaptiveSettings.for_model(model, tol=tol, dt_max=dt_max, output_dt=output_dt)
    stats = run_model(model, out_dir, quiet=quiet, max_steps=max_steps, adaptive=adaptive,
                      stop_when=stop_when)
    res = read_results(out_dir, lazy=True)
    res.stats = {**stats, "setup": setup, "total": time.perf_counter() - t0}
    return res
