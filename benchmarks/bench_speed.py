"""Speed, start-up and memory of ``cml-dluls run``, fixed-step and adaptive, with accuracy.

For each case (oracle decks ``shock-steady``, ``steady-98``, ``unload-liftoff``,
``load-landing`` and the shipped ``example3``) the script runs, as one whole
``python -m cml_dluls run`` process per measurement (so start-up counts), interleaved:

* ``fixed``: the corrected profile at the deck's dt;
* ``fixed-dt/2``: the same at half the step (its metrics against ``fixed`` show the
  reference's own discretisation error);
* ``adaptive``: ``--time-step adaptive`` (only when ``run_case`` accepts ``time_step``;
  otherwise a note says it is skipped);
* ``legacy``: with ``--legacy-exe PATH``, an executable of the legacy code that reads
  ``dynluls.def`` in its working directory (6.4 decks only), run in a copy of the case.

It prints the CPU seconds (user + system of that process, ``os.wait4``) per simulated
millisecond, their ratios, the peak resident memory, and the accuracy metrics of each
case.  A start-up section times a one-step run of the ``--startup-cases`` the same way
(also the port of ``--compare-tree PATH``, another checkout, for a before/after), and the
per-step CPU without start-up: (CPU of the window - CPU of one step) / (steps - 1).

    python benchmarks/bench_speed.py [--cases a,b] [--tf S|full] [--repeat N]
        [--legacy-exe PATH] [--compare-tree PATH] [--tol X] [--startup-cases a,b]
        [--modes fixed,fixed-dt/2,adaptive]

``--tf`` defaults to a short window (5 us) so the script runs in minutes; the
acceptance figures use ``--tf full`` (each deck's own final time).  A ``--tf`` beyond a
deck's final time runs on (a long flight: ``--cases steady-98 --tf 1.7e-2 --modes
fixed,adaptive --startup-cases ''``).  The machine's load
average is printed: wall times scale with it, CPU times much less.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from cml_dluls.io.deck import find_deck, read_deck  # noqa: E402
from cml_dluls.io.results import read_results  # noqa: E402

ORACLE = REPO.parent / "shared" / "oracle"
CASES = {"shock-steady": ORACLE / "shock-steady", "steady-98": ORACLE / "steady-98",
         "unload-liftoff": ORACLE / "unload-liftoff", "load-landing": ORACLE / "load-landing",
         "example3": REPO / "example3", "flying": ORACLE / "flying"}
DEFAULT_CASES = "shock-steady,steady-98,unload-liftoff,load-landing,example3"
_TIME_LINE = re.compile(r"dt\(s\)\s+tf\(s\)")


# ------------------------------------------------------------------ one measurement
#: GNU time: a small process that forks the measured one, so the peak RSS it reports is
#: that program's own (a child forked from this Python process starts its high-water mark
#: at this process's size: Linux keeps the larger of the two across exec); without it the
#: figures come from ``os.wait4`` and a peak below this process's size is not seen
GNU_TIME = "/usr/bin/time" if Path("/usr/bin/time").is_file() else None


def _measure(cmd, cwd, env=None) -> dict:
    """Run ``cmd`` to its end: wall s, CPU s (user + system), peak RSS MiB, exit status."""
    stats = Path(cwd) / ".bench-time"
    if GNU_TIME:
        cmd = [GNU_TIME, "-o", str(stats), "-f", "%U %S %M", *cmd]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    proc.returncode = os.waitstatus_to_exitcode(status)
    cpu, rss = ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0
    if GNU_TIME and stats.is_file():
        words = stats.read_text().split()[-3:]
        cpu, rss = float(words[0]) + float(words[1]), float(words[2]) / 1024.0
        stats.unlink()
    return {"wall": wall, "cpu": cpu, "rss": rss, "rc": proc.returncode,
            "err": err.strip().splitlines()[-1:] if err.strip() else []}


def _deck_times(d: Path) -> tuple[float, float]:
    p = read_deck(d).problem
    return float(p.dt), float(p.tf)


def _copy_case(src: Path, dst: Path, dt=None, tf=None) -> Path:
    """The input files of ``src`` in ``dst``, the deck's dt / tf replaced when given (the
    line after the ``... dt(s) tf(s)`` header, both dialects)."""
    dst.mkdir(parents=True)
    for f in src.iterdir():
        if f.is_file() and f.name != "README.md":
            shutil.copy(f, dst / f.name)
    if dt is None and tf is None:
        return dst
    deck = find_deck(dst)[0]
    lines = deck.read_text().splitlines(keepends=True)
    for i, line in enumerate(lines):
        if _TIME_LINE.search(line):
            vals = lines[i + 1].split()
            if dt is not None:
                vals[2] = f"{dt:.6E}"
            if tf is not None:
                vals[3] = f"{tf:.6E}"
            lines[i + 1] = "  ".join(vals) + "\n"
            break
    else:
        raise SystemExit(f"{deck}: no 'dt(s) tf(s)' line")
    deck.write_text("".join(lines))
    return dst


def _port_cmd(d: Path, out: Path, tf: float, extra=()) -> list[str]:
    return [sys.executable, "-m", "cml_dluls", "run", str(d), "--quiet", "--tf", repr(tf),
            "--out", str(out), *extra]


def _env(tree: Path) -> dict:
    return {**os.environ, "PYTHONPATH": str(tree)}


def adaptive_supported() -> bool:
    """Whether ``run_case`` has a ``time_step`` option (asked in a child process, so this
    one stays small)."""
    code = ("import inspect; from cml_dluls.simulation.controller import run_case; "
            "print('time_step' in inspect.signature(run_case).parameters)")
    r = subprocess.run([sys.executable, "-c", code], env=_env(REPO), capture_output=True,
                       text=True)
    return r.stdout.strip() == "True"


# ------------------------------------------------------------------ accuracy metrics
def _mean_last(tab, col, window=50e-6):
    t = tab.t
    keep = t >= t[-1] - window
    return float(np.mean(tab[col][keep]))


def _first_time(t, mask):
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def metrics(case: str, out: Path, src: Path) -> dict:
    """The accuracy figures of one run (SI converted to nm, urad, us)."""
    r = read_results(out, lazy=True)
    fh = r["fhhist"]
    if len(fh) == 0:
        return {}
    nm, urad, us = 1e9, 1e6, 1e6
    if case == "shock-steady":
        m = {"FH min nm": fh["fh"].min() * nm, "pitch min urad": fh["pitch"].min() * urad,
             "pitch max urad": fh["pitch"].max() * urad,
             "clearance min nm": fh["clearance"].min() * nm}
        c = r["cestatii"]
        opened = _first_time(c.t, c["status1"] == 0.0) if c["status1"][0] == 1.0 else None
        m["dimple opens us"] = None if opened is None else opened * us
        return m
    if case in ("steady-98", "flying"):
        return {"FH last 50us nm": _mean_last(fh, "fh") * nm,
                "pitch last 50us urad": _mean_last(fh, "pitch") * urad}
    if case == "unload-liftoff":
        t = _first_time(fh.t, fh["fh"] > 100e-9)
        return {"lift-off (FH>100nm) us": None if t is None else t * us}
    if case == "load-landing":
        steady = _mean_last(fh, "fh")
        inside = np.abs(fh["fh"] - steady) <= 0.2 * steady
        outside = np.flatnonzero(~inside)
        t = None
        if outside.size and outside[-1] + 1 < len(fh):
            t = float(fh.t[outside[-1] + 1]) * us
        return {"landing us": t, "steady FH nm": steady * nm}
    if case == "example3":
        m = {"FH range nm": float(np.ptp(fh["fh"])) * nm}
        if "shock" in r:
            sh = r["shock"]
            shock = read_deck(src).shock
            end = float(getattr(shock, "T_st", 0.0)) + float(getattr(shock, "T_sh", 0.0))
            after = sh.t > end
            w = sh["disk_z"][after] if after.any() else sh["disk_z"]
            m["disk amplitude um"] = float(np.ptp(w)) / 2 * 1e3     # mm -> um
        return m
    return {}


def _fmt(v):
    return "-" if v is None else f"{v:.6g}"


# ------------------------------------------------------------------ sections
def startup(names, legacy_exe, compare_tree, repeat, tmp: Path) -> dict:
    """One-step runs: CPU, wall, peak RSS of each program (minimum over the repeats)."""
    progs = [("port", REPO)] + ([("port@compare", compare_tree)] if compare_tree else [])
    rows = {}
    for rep in range(repeat):
        for name in names:
            src = CASES[name]
            dt, _ = _deck_times(src)
            for label, tree in progs:
                d = _copy_case(src, tmp / f"su-{rep}-{name}-{label}")
                m = _measure(_port_cmd(d, d / "out", dt), d, _env(tree))
                rows.setdefault((name, label), []).append(m)
            if legacy_exe and find_deck(src)[0].name == "dynluls.def":
                d = _copy_case(src, tmp / f"su-{rep}-{name}-legacy", tf=dt)
                rows.setdefault((name, "legacy"), []).append(_measure([legacy_exe], d))
    print("\n== start-up: one-step run (min over repeats; CPU = user + system)")
    print(f"{'case':15s} {'program':13s} {'CPU s':>7s} {'wall s':>7s} {'peak MiB':>9s}")
    best = {}
    for (name, label), ms in rows.items():
        ok = [m for m in ms if m["rc"] == 0]
        if not ok:
            print(f"{name:15s} {label:13s} failed: {ms[-1]['err']}")
            continue
        b = {k: min(m[k] for m in ok) for k in ("cpu", "wall", "rss")}
        best[(name, label)] = b
        print(f"{name:15s} {label:13s} {b['cpu']:7.2f} {b['wall']:7.2f} {b['rss']:9.1f}")
    for name in names:
        leg = best.get((name, "legacy"))
        for label in [p[0] for p in progs]:
            b = best.get((name, label))
            if leg and b:
                print(f"{name:15s} {label} / legacy: CPU {b['cpu'] / leg['cpu']:.2f}x, "
                      f"wall {b['wall'] / leg['wall']:.2f}x, memory {b['rss'] / leg['rss']:.1f}x")
    return best


PORT_MODES = ("fixed", "fixed-dt/2", "adaptive")


def speed(names, tf_opt, legacy_exe, repeat, tol, tmp: Path, start_best: dict,
          port_modes=PORT_MODES):
    modes = [m for m in port_modes if m != "adaptive"]
    if "adaptive" in port_modes:
        if adaptive_supported():
            modes.append("adaptive")
        else:
            print("\nnote: run_case has no time_step option in this tree: adaptive runs skipped")
    if legacy_exe:
        modes.append("legacy")
    res = {}
    for rep in range(repeat):
        for name in names:
            src = CASES[name]
            dt, deck_tf = _deck_times(src)
            tf = deck_tf if tf_opt == "full" else float(tf_opt)
            for mode in modes:
                tag = f"{rep}-{name}-{mode.replace('/', '')}"
                if mode == "legacy":
                    if find_deck(src)[0].name != "dynluls.def":
                        continue
                    d = _copy_case(src, tmp / tag, tf=tf)
                    m = _measure([legacy_exe], d)
                    out = d
                else:
                    half = mode == "fixed-dt/2"
                    d = _copy_case(src, tmp / tag, dt=dt / 2 if half else None)
                    extra = ["--time-step", "adaptive"] if mode == "adaptive" else []
                    if mode == "adaptive" and tol is not None:
                        extra += ["--tol", repr(tol)]
                    out = d / "out"
                    m = _measure(_port_cmd(d, out, tf, extra), d, _env(REPO))
                if m["rc"] == 0:
                    m["metrics"] = metrics(name, out, src)
                m["tf"], m["steps"] = tf, round(tf / dt)
                res.setdefault((name, mode), []).append(m)
                shutil.rmtree(d, ignore_errors=True)
    print(f"\n== speed over the window (--tf {tf_opt}; min CPU over {repeat} repeat(s))")
    for name in names:
        print(f"\n{name}")
        print(f"  {'mode':11s} {'sim ms':>7s} {'CPU s':>8s} {'CPU s/ms':>9s} {'vs fixed':>9s} "
              f"{'wall s':>8s} {'peak MiB':>9s}  metrics")
        base = None
        for mode in modes:
            ms = [m for m in res.get((name, mode), []) if m["rc"] == 0]
            if not ms:
                fails = res.get((name, mode), [])
                if fails:
                    print(f"  {mode:11s} failed (exit {fails[-1]['rc']}): {fails[-1]['err']}")
                continue
            b = min(ms, key=lambda m: m["cpu"])
            sim_ms = b["tf"] * 1e3
            rate = b["cpu"] / sim_ms
            if mode == "fixed":
                base = rate
            ratio = f"{rate / base:9.2f}" if base else f"{'-':>9s}"
            met = ", ".join(f"{k} {_fmt(v)}" for k, v in b.get("metrics", {}).items())
            print(f"  {mode:11s} {sim_ms:7.4f} {b['cpu']:8.2f} {rate:9.2f} {ratio} "
                  f"{b['wall']:8.2f} {b['rss']:9.1f}  {met}")
        _per_step(name, res, start_best)


def _per_step(name, res, start_best):
    """CPU per coarse step without start-up, port fixed vs legacy."""
    out = []
    for mode, prog in (("fixed", "port"), ("legacy", "legacy")):
        ms = [m for m in res.get((name, mode), []) if m["rc"] == 0]
        one = start_best.get((name, prog))
        if ms and one and ms[0]["steps"] > 1:
            b = min(ms, key=lambda m: m["cpu"])
            out.append((prog, (b["cpu"] - one["cpu"]) / (b["steps"] - 1)))
    if out:
        txt = ", ".join(f"{p} {1e3 * v:.1f} ms" for p, v in out)
        if len(out) == 2 and out[1][1] > 0:
            txt += f"; port / legacy {out[0][1] / out[1][1]:.2f}"
        print(f"  CPU per step without start-up: {txt}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=DEFAULT_CASES,
                    help=f"comma-separated, of {', '.join(CASES)} (default: {DEFAULT_CASES})")
    ap.add_argument("--tf", default="5e-6",
                    help="simulated window (s), or 'full' for each deck's tf (default 5e-6)")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--legacy-exe", default=None, help="legacy executable to time side by side")
    ap.add_argument("--compare-tree", default=None,
                    help="another checkout of the port, timed in the start-up section")
    ap.add_argument("--tol", type=float, default=None, help="--tol of the adaptive runs")
    ap.add_argument("--startup-cases", default="flying,steady-98",
                    help="cases of the one-step start-up section ('' = none)")
    ap.add_argument("--no-speed", action="store_true", help="start-up section only")
    ap.add_argument("--modes", default=",".join(PORT_MODES),
                    help="port modes of the speed section, of fixed, fixed-dt/2, adaptive "
                         "(default all; e.g. fixed,adaptive for a long --tf)")
    a = ap.parse_args(argv)
    port_modes = [m for m in a.modes.split(",") if m]
    for m in port_modes:
        if m not in PORT_MODES:
            ap.error(f"unknown mode {m!r} (of {', '.join(PORT_MODES)})")
    if "fixed" not in port_modes:
        ap.error("--modes must include fixed (the reference of the ratios)")
    names = [c for c in a.cases.split(",") if c]
    su = [c for c in a.startup_cases.split(",") if c]
    for c in names + su:
        if c not in CASES or not CASES[c].is_dir():
            ap.error(f"unknown or missing case {c!r}")
    if a.tf != "full":
        float(a.tf)
    legacy = str(Path(a.legacy_exe).resolve()) if a.legacy_exe else None
    compare = Path(a.compare_tree).resolve() if a.compare_tree else None
    print(f"python {sys.version.split()[0]}, load average {os.getloadavg()[0]:.1f}, "
          f"{os.cpu_count()} CPUs; PYTHONDONTWRITEBYTECODE="
          f"{os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r}; measured with "
          f"{GNU_TIME or 'os.wait4 (no /usr/bin/time: peak RSS at least this process size)'}")
    # warm-up: the numba cache compiled and the bytecode of every tree written, untimed
    for tree in [REPO] + ([compare] if compare else []):
        subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "cml_dluls")],
                       stdout=subprocess.DEVNULL, check=False)
    with tempfile.TemporaryDirectory(prefix="bench-speed-") as tmp:
        tmp = Path(tmp)
        for tree in [REPO] + ([compare] if compare else []):
            for name in dict.fromkeys(su + names):
                dt, _ = _deck_times(CASES[name])
                d = _copy_case(CASES[name], tmp / f"warm-{tree.name}-{name}")
                _measure(_port_cmd(d, d / "out", dt), d, _env(tree))
        best = startup(su, legacy, compare, a.repeat, tmp) if su else {}
        if not a.no_speed:
            speed(names, a.tf, legacy, a.repeat, a.tol, tmp, best, port_modes)
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
