"""The time loop: output frames, final time, progress, interruption, failures.

``docs/numerics.md`` §12 (loop ``IF (t .LE. tf) GOTO 5``) and
``docs/file-formats.md`` section 7 (write schedules, groups A-D; every column of
every file).  :func:`output_writer` composes the row writers of the run's output
sets (:mod:`.output_rows`, :mod:`.v51_rows`) into the :class:`OutputWriter` the
stepper reports to; :func:`run_case` is the loop (the ``cml-dluls run`` command
and :func:`cml_dluls.run` call it).

Interruption: SIGINT sets a flag, the loop stops at the end of the current
step (every file then ends with a complete row of a completed step), the files
are closed and :class:`KeyboardInterrupt` propagates (CLI exit 130).  A second
SIGINT interrupts at once (rows are flushed as they are written, so the files
are still parseable to their last line).
"""
from __future__ import annotations

import math
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Optional

import numpy as np

from ..errors import NumericalError
from ..io.grid_files import write_grid_files
from ..io.outputs import (OutputSet, write_final_fields, write_floor_samples,
                          write_topog)
from ..profiles import NumericsProfile
from .output_rows import CommonRows, Rows64, disktop_rows
from .setup import Model, build_model
from .state import FineMaxima, MinClearance, RunState
from .stepper import Stepper
from .v51_rows import RowsV51

__all__ = ["OutputWriter", "output_writer", "Progress", "run_case", "run_model",
           "resolve_profile"]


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


class _Interrupt:
    """SIGINT -> flag (stop after the current step); a second SIGINT raises at once."""

    def __init__(self):
        self.requested = False
        self._old = None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._old = signal.getsignal(signal.SIGINT)
            signal.signal(signal.SIGINT, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __exit__(self, *exc):
        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
        return False


def run_model(model: Model, out_dir: Path, *, quiet: bool = True, max_steps: Optional[int] = None,
              progress_stream=None) -> dict:
    """Run the time loop of a built model, writing the legacy outputs into ``out_dir``.

    Returns timing statistics (steps, wall time, shares of air bearing, suspension and I/O).
    ``max_steps`` stops after that many coarse steps (benchmarks, tests).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    m = model
    t_start = time.perf_counter()
    c_start = time.process_time()
    if m.write_mesh:
        write_grid_files(out_dir, m.grid.x, m.grid.y)
    write_topog(out_dir / "topog.dat", -m.hm * m.hxy)
    topo = m.topography
    if topo is not None and (topo.disk.waves or topo.disk.asperities):
        # dtopog: sampled disk surfaces (docs/file-formats.md §7.2), at t = 0
        ra = m.bearing.numbers.ra / m.xl
        if topo.disk.waves:
            xf, h = topo.wave_samples(ra)
            write_floor_samples(out_dir, "wave", m.xl * xf, -m.hm * h)
        if topo.disk.asperities:
            xf, h = topo.asperity_samples(ra)
            write_floor_samples(out_dir, "asper", m.xl * xf, -m.hm * h)
    outputs = OutputSet(out_dir, m.output.options)
    writer = output_writer(m, outputs)
    stepper = Stepper(m, writer)
    progress = Progress(m, not quiet, progress_stream)
    st = None
    try:
        with _Interrupt() as intr:
            st = stepper.initial()
            while True:
                st = stepper.coarse_step(st)
                progress.update(st)
                if intr.requested:
                    raise KeyboardInterrupt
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
    finally:
        if st is not None:
            progress.update(st, force=True)
        progress.close()
        outputs.close()
    wall = time.perf_counter() - t_start
    cpu = time.process_time() - c_start
    return {"steps": st.step, "cpu": cpu, "fine_steps": st.fine_steps, "fine_intervals": st.fine_intervals,
            "t": st.t, "wall": wall, "io": writer.io_time, **stepper.timers}


def run_case(path=".", profile="corrected", tf=None, *, out=None, air_bearing: str = "fv",
             quiet: bool = True, solver: Optional[str] = None, max_steps: Optional[int] = None,
             disk_reaction: bool = False, start: str = "deck"):
    """Read the run directory ``path``, run it, write the outputs to ``out`` (default
    ``path``) and return the :class:`~cml_dluls.io.results.Results`.

    ``disk_reaction``: apply the slider's reaction to the FE disk (corrected profile only;
    the legacy disk is one-way coupled, see :mod:`.disk_coupling`).  ``start``: ``"deck"``
    (the deck's initial attitude) or ``"steady"`` (steady flight, see
    :func:`~.deck_steady.with_start`)."""
    from ..case import read_case
    from ..io.results import read_results
    from .deck_steady import with_start
    prof = resolve_profile(profile)
    case = read_case(path)
    model = build_model(case, prof, air_bearing=air_bearing, tf=tf, solver=solver,
                        disk_reaction=disk_reaction)
    model = with_start(case, model, start)
    out_dir = Path(path) if out is None else Path(out)
    stats = run_model(model, out_dir, quiet=quiet, max_steps=max_steps)
    res = read_results(out_dir)
    res.stats = stats
    return res
