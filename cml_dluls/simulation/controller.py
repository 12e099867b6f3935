"""The time loop: output frames, final time, progress, interruption, failures.

``legacy-numerics.md`` section 12 (loop ``IF (t .LE. tf) GOTO 5``) and
``legacy-outputs.md`` (write schedules, groups A-D; every column of every file).
:class:`OutputWriter` turns a :class:`~.state.RunState` into the rows of the
legacy files at the points where the stepper reports them; :func:`run_case`
is the loop (the ``cml-dluls run`` command and :func:`cml_dluls.run` call it).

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
from ..io.outputs import (OutputSet, write_disktop, write_final_fields,
                          write_floor_samples, write_grid_files, write_topog)
from ..profiles import NumericsProfile
from .setup import Model, build_model
from .state import FineMaxima, MinClearance, RunState
from .stepper import Stepper
from .v51_rows import attitude_row, cpressures_v51, imf_v51, lultab_v51

__all__ = ["OutputWriter", "Progress", "run_case", "run_model", "resolve_profile"]


def resolve_profile(profile) -> NumericsProfile:
    if isinstance(profile, NumericsProfile):
        return profile
    return NumericsProfile.from_name(str(profile))


class OutputWriter:
    """Rows of the legacy output files from the run state (legacy-outputs.md section 1)."""

    def __init__(self, model: Model, out: OutputSet):
        self.m = model
        self.out = out
        self.io_time = 0.0
        self.rows = 0
        self._press_pending = set()
        if model.output.pressure_snapshots:
            self._press_pending = {1, 2, 3, 4}
        self.toutp = list(model.output.pressure_times)
        self.last_min = (0, 0)
        self.out_dir = Path(out.directory) if hasattr(out, "directory") else None
        # a run read from dynamics.def writes the v5.1 layouts (dynamics-def-v51.md)
        self.v51 = model.output.v51

    # group A: hpoint, hfloor, fhhist, wload, cpressures, contact, impact, imf, electro
    def group_a(self, st: RunState, mc: MinClearance, fine: Optional[FineMaxima]) -> None:
        t0 = time.perf_counter()
        m, o = self.m, self.out
        hm, xl, yl, xg = m.hm, m.xl, m.yl, m.xg
        a = st.attitude
        hmin = a.zc + a.hx0 * (1.0 - xg)
        hp = -a.hx0 * hm / xl
        hyy = a.hy * hm / xl
        t = st.t
        if fine is None and self._press_pending:
            for k in sorted(self._press_pending):
                if t >= self.toutp[k - 1]:
                    o.write_pressure_snapshot(k, (st.p - 1.0).T)
                    self._press_pending.discard(k)
        flht = [hmin * hm + hp * (1.0 - m.poi_x[i]) * xl
                - (a.hy * hm / xl) * (0.5 * yl - m.poi_y[i]) * xl + hm * m.thh[i] for i in range(4)]
        o["hpoint"].write(t, *flht)
        topo = m.topography
        if topo is None:
            o["hfloor"].write(t, -hm * 0.0, -hm * 0.0, -hm * 0.0, -hm * 0.0)
        else:
            # disk elevation under the POI at the new time level (dfx already advanced)
            b = m.bearing.numbers
            hloc = topo.point_floor(m.poi_x, m.poi_y, t, st.dfx, b.ra / xl, b.ske)
            o["hfloor"].write(t, *(-hm * hloc))
        if mc.value < 1.0e30:
            self.last_min = (mc.i, mc.j)
        i, j = self.last_min
        o["fhhist"].write(t, hmin * hm, hp, -hyy, a.zc * hm, mc.value * hm, m.grid.x[i] * xl,
                          m.grid.y[j] * xl)
        f = st.forces
        ab = f.abs
        fn = ab.fn
        if m.profile.electrostatic_in_negative_force:
            fn = fn + f.elec.force          # defect 7: N added to kgf
        o["wload"].write(t, ab.f, ab.xf, ab.yf, ab.fp * 9.81, ab.xp, ab.yp, fn * 9.81, ab.xn, ab.yn)
        if self.v51:
            o["cpressures"].write(*cpressures_v51(t, f.asperity.max_pressure,
                                                           f.impact.max_pressure,
                                                           m.conditions.p0))
            if st.step == 0 and "attitude" in o:
                o["attitude"].write(*attitude_row(t, m.susp, st.susp))
        else:
            o["cpressures"].write(t, f.asperity.max_pressure, f.impact.max_pressure)
        if fine is None:
            asp = f.asperity
            o["contact"].write(t, asp.force, asp.pitch_moment, asp.roll_moment, asp.area_ratio)
            o["impact"].write(t, 0.0, 0.0, 0.0, 0.0)
        else:
            o["contact"].write(t, *fine.contact)
            o["impact"].write(t, *fine.impact)
        if self.v51:
            o["imf"].write(*imf_v51(t, f.imf.force, f.imf.pitch_moment,
                                             f.imf.roll_moment, xl))
        else:
            o["imf"].write(t, f.imf.force, f.imf.pitch_moment, f.imf.roll_moment)
        o["electro"].write(t, f.elec.force, f.elec.pitch_moment, f.elec.roll_moment)
        self.rows += 1
        self.io_time += time.perf_counter() - t0

    def disktop_rows(self, hfloor) -> np.ndarray:
        """−h_m·hfloor on the user nodes (nx rows i x ny values j; igp1 index maps)."""
        g = self.m.grid
        return -self.m.hm * np.asarray(hfloor)[np.ix_(g.ixtr, g.jytr)]

    def disktop_snapshot(self, t: float, dt: float, hfloor) -> None:
        """disktop1..3.dat at the old time level t of a converged (sub-)step of size dt:
        the first k with t >= tout_k and t − tout_k < dt (``roughness.f: disktop``)."""
        if self.out_dir is None:
            return
        tout = self.m.topography.tout
        if not any(abs(t - tk) < dt for tk in tout):
            return
        for k, tk in enumerate(tout, start=1):
            if t >= tk and (t - tk) < dt:
                t0 = time.perf_counter()
                write_disktop(self.out_dir / f"disktop{k}.dat", self.disktop_rows(hfloor),
                              snapshot=True)
                self.io_time += time.perf_counter() - t0
                return

    # group B: slider, cestatii, lultab, beam (advance_susp)
    def group_b(self, st: RunState, events) -> None:
        t0 = time.perf_counter()
        m, o = self.m, self.out
        s, tr = m.susp, st.trial
        ss = st.susp
        o["slider"].write(st.t, tr.fldz, *s.slider_displacements(ss))
        gaps = s.contact_gaps(ss)
        forces = s.contact_forces(ss)
        vals = [st.t]
        for k in range(s.nc):
            vals += [1 if ss.closed[k] else 0, gaps[k], forces[k]]
        o["cestatii"].write(*vals)
        ztab0 = s.static.ztab0
        row = (st.t, 1 if ss.ramp_on else 0, s.tab_displacement(ss), s.ramp_force(ss),
               st.act.dact, ss.ramp_u - ztab0, ss.ramp_v, ss.ramp_a)
        if self.v51:
            o["lultab"].write(*lultab_v51(row))
            if "attitude" in o:
                o["attitude"].write(*attitude_row(st.t, s, ss))
        else:
            o["lultab"].write(*row)
        o["beam"].write(st.t, *s.beam_displacements(ss))
        self.io_time += time.perf_counter() - t0

    # group C: actuator (adv_actuator)
    def actuator(self, act) -> None:
        from ..structure.actuator import actuator_log_row
        t0 = time.perf_counter()
        self.out["actuator"].write(*actuator_log_row(self.m.actuator, act))
        self.io_time += time.perf_counter() - t0

    # group D: disk_atd (luls_opt = 0) and the v5.1 shock.dat; no disk model: zeros except
    # the acceleration (legacy-outputs.md 1.15, dynamics-def-v51.md "v5.1 output set")
    def disk_atd(self, st: RunState) -> None:
        from .disk_coupling import shock_row, ZERO_READING
        d = st.disk if st.disk is not None else ZERO_READING
        t0 = time.perf_counter()
        if "disk_atd" in self.out:
            self.out["disk_atd"].write(st.t, -st.acc_val, d.w, d.slope_x, d.slope_y, d.ramp)
        if "shock" in self.out:
            self.out["shock"].write(*shock_row(st.t, st.acc_val, d, self.m.profile))
        if "w_disk" in self.out and self.m.disk is not None:
            # legacy-outputs.md 1.16: t, then every disk DOF (4 per node, SI)
            self.out["w_disk"].write(st.t, *self.m.disk.plate.w)
        self.io_time += time.perf_counter() - t0


class Progress:
    """A one-line progress bar on stderr: simulated time, steps, current fly height."""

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

    def update(self, st: RunState, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self.last < 0.5:
            return
        self.last = now
        frac = min(1.0, st.t / self.tf) if self.tf > 0 else 1.0
        n = 30
        bar = "#" * int(frac * n) + "-" * (n - int(frac * n))
        fh = st.attitude.hmin(self.xg) * self.hm * 1e9
        rate = st.step / max(now - self.start, 1e-9)
        self.stream.write(f"\r[{bar}] t = {st.t * 1e6:9.2f} us  step {st.step}/{self.n_total}"
                          f"  FH {fh:8.3f} nm  {rate:6.1f} steps/s ")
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
        # dtopog: sampled disk surfaces (legacy-outputs.md section 2), at t = 0
        ra = m.bearing.numbers.ra / m.xl
        if topo.disk.waves:
            xf, h = topo.wave_samples(ra)
            write_floor_samples(out_dir, "wave", m.xl * xf, -m.hm * h)
        if topo.disk.asperities:
            xf, h = topo.asperity_samples(ra)
            write_floor_samples(out_dir, "asper", m.xl * xf, -m.hm * h)
    outputs = OutputSet(out_dir, m.output.options)
    writer = OutputWriter(m, outputs)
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
            disktop = writer.disktop_rows(stepper.last_hfloor)   # the last get_toth's floor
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
             disk_reaction: bool = False):
    """Read the run directory ``path``, run it, write the outputs to ``out`` (default
    ``path``) and return the :class:`~cml_dluls.io.results.Results`.

    ``disk_reaction``: apply the slider's reaction to the FE disk (corrected profile only;
    the legacy disk is one-way coupled, see :mod:`.disk_coupling`)."""
    from ..case import read_case
    from ..io.results import read_results
    prof = resolve_profile(profile)
    case = read_case(path)
    model = build_model(case, prof, air_bearing=air_bearing, tf=tf, solver=solver,
                        disk_reaction=disk_reaction)
    out_dir = Path(path) if out is None else Path(out)
    stats = run_model(model, out_dir, quiet=quiet, max_steps=max_steps)
    res = read_results(out_dir)
    res.stats = stats
    return res
