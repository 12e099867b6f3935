"""Hostile-input campaign: every command on corrupted inputs.

Each case copies a valid run directory (an oracle case of ``../shared`` or one of the
examples) into ``tmp_path``, corrupts one input, runs ``validate`` and ``run --tf <2 steps>``
(or another command) in-process through :func:`cml_dluls.cli.main`, and checks the CLI
contract (docs/cli.md):

* bad input: exit 2 and exactly one ``error: FILE:LINE: ...`` line naming the corrupted
  file (and line, where one applies), no traceback;
* a value that is legal but unusual: exit 0 with a ``warning`` that names it;
* ``validate`` fails on input iff ``run`` does;
* every command finishes within a bound (a SIGALRM timer turns a hang into a failure).
"""
from __future__ import annotations

import math
import os
import re
import shutil
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

from cml_dluls.cli import main
from cml_dluls.io.deck import read_deck, set_path
from cml_dluls.io.deck.registry import DIALECTS

from conftest import ORACLE, REPO

BASES = {
    "fly": ORACLE / "flying",            # 6.4 deck, susp_*.dat
    "v51": ORACLE / "steady-98-v51",     # v5.1 deck, mass.txt ...
    "disk": ORACLE / "shock-disk",       # 6.4 deck with the FE disk
    "ex1": REPO / "example1",
    "ex2": REPO / "example2",
    "ex3": REPO / "example3",
    "ex4": REPO / "example4",
}
#: Wall-clock bound of one command (s); a hang is a failure, not a stuck CI job.
TIME_BOUND = 30
ERROR_LINE = re.compile(r"^error: (?P<file>[^:\s]+)(?::(?P<line>\d+))?: \S")


class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang("the command did not finish within the bound")


def cli(argv, capsys, bound=TIME_BOUND):
    """Run one command in-process; returns (exit status, stdout, stderr)."""
    capsys.readouterr()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, bound)
    try:
        rc = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        rc = exc.code
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    out, err = capsys.readouterr()
    return rc, out, err


# ------------------------------------------------------------------ corruption helpers
def copy_base(name: str, dst: Path) -> Path:
    src = BASES[name]
    dst.mkdir()
    for f in src.iterdir():
        if f.is_file() and f.name != "README.md":
            shutil.copy2(f, dst / f.name)
    return dst


def deck_file(d: Path) -> Path:
    return d / ("dynamics.def" if (d / "dynamics.def").exists() else "dynluls.def")


def raw_deck(d: Path):
    """The deck of ``d`` as the layout reads it, before the deck checks."""
    from cml_dluls.io.deck.layout import read_layout
    from cml_dluls.io.deck.v51 import LAYOUT_51
    from cml_dluls.io.deck.v64 import LAYOUT_64
    f = deck_file(d)
    if f.name == "dynamics.def":
        return read_layout(f, LAYOUT_51, "5.1", check_headers=True)[0]
    return read_layout(f, LAYOUT_64, "6.4", check_headers=False)[0]


def deck_line(d: Path, path: str) -> int:
    return raw_deck(d).line_of(path)


def edit_token(d: Path, path: str, token: str, raw: bytes | None = None) -> int:
    """Replace the token of deck field ``path`` by ``token`` (text edit; ``raw``: these bytes);
    returns its line."""
    deck = read_deck(d)
    line = deck.line_of(path)
    same = [p for p, ln in deck.source.lines.items() if ln == line
            and not re.match(r".*\.(xnt|nxt|dxr|ynt|nyt|dyr)$", p)]
    k = same.index(path)
    f = deck_file(d)
    lines = f.read_bytes().split(b"\n")
    toks = lines[line - 1].split()
    toks[k] = raw if raw is not None else token.encode()
    lines[line - 1] = b"  ".join(toks)
    f.write_bytes(b"\n".join(lines))
    return line


def edit_deck(d: Path, **values) -> None:
    """Set deck fields through the deck API (``grid__nx=...`` for ``grid.nx``) and rewrite it."""
    deck = read_deck(d)
    for k, v in values.items():
        set_path(deck, k.replace("__", "."), v)
    DIALECTS[deck.source.dialect].write(deck, deck_file(d))


def edit_file_line(p: Path, line: int, text: str) -> None:
    lines = p.read_text().splitlines()
    lines[line - 1] = text
    p.write_text("\n".join(lines) + "\n")


def rail_vertex_line(d: Path, rail_no: int = 1, vertex: int = 1) -> int:
    from cml_dluls.io.rail import read_rail
    r = read_rail(d / "rail.dat")
    return r.rails[rail_no - 1].line + vertex


def susp_names(d: Path) -> tuple[str, str, str]:
    if (d / "mass.txt").exists():
        return "mass.txt", "stiffness.txt", "coords.txt"
    return "susp_M.dat", "susp_K.dat", "susp_cords.dat"


# ------------------------------------------------------------------ the cases
@dataclass
class Case:
    id: str
    base: str
    corrupt: Callable      # (dir) -> (file name, line or None) of the expected error, or None
    expect: str = "error"  # "error", "warning:<text>", "ok", "numerical"
    commands: tuple = ("validate", "run")
    says: str | None = None   #: the error line must contain this (case-insensitive)


def deck_value(path, token):
    def f(d):
        return deck_file(d).name, edit_token(d, path, token)
    return f


def deck_api(path_for_line, **values):
    def f(d):
        edit_deck(d, **values)
        return deck_file(d).name, (deck_line(d, path_for_line) if path_for_line else None)
    return f


CASES: list[Case] = []


def add(*a, **k):
    CASES.append(Case(*a, **k))


# --- dynluls.def (6.4) / dynamics.def (v5.1): values
add("deck-dt-inf", "fly", deck_value("problem.dt", "Inf"))
add("deck-dt-zero", "fly", deck_value("problem.dt", "0.0"))
add("deck-dt-tiny", "fly", deck_value("problem.dt", "1e-30"))
add("deck-tf-zero", "fly", deck_value("problem.tf", "0.0"))
add("deck-tf-negative", "v51", deck_value("problem.tf", "-1e-4"))
add("deck-tf-below-dt", "fly", deck_value("problem.tf", "1e-8"))
add("deck-rpm-zero", "fly", deck_value("problem.rpm", "0"))
add("deck-rpm-negative", "fly", deck_value("problem.rpm", "-10000"))
add("deck-rpm-inf", "fly", deck_value("problem.rpm", "Inf"))
add("deck-rpm-1e400", "v51", deck_value("problem.rpm", "1e400"))
add("deck-skew-90", "fly", deck_value("actuator.skeID", "90"))
add("deck-skew-1e6", "v51", deck_value("actuator.skeID", "1e6"))
add("deck-p0-zero", "fly", deck_value("air.p00", "0"))
add("deck-viscosity-negative", "fly", deck_value("air.amu0", "-1.806e-5"))
add("deck-viscosity-zero", "fly", deck_value("air.amu0", "0"))
add("deck-viscosity-negative-v51", "v51", deck_value("air.amu0", "-1.806e-5"))
add("deck-mfp-negative", "fly", deck_value("air.al0", "-6.35e-8"))
add("deck-gram-load-zero", "fly", deck_value("problem.f0", "0"), "warning:gram load")
add("deck-gram-load-negative", "v51", deck_value("problem.f0", "-8e-4"))
add("deck-ra-outside-flyable", "fly", deck_value("problem.ra", "0.05"))
add("deck-ra-negative", "v51", deck_value("problem.ra", "-0.027"))
add("deck-xl-inf", "fly", deck_value("problem.xl", "Inf"))
add("deck-hamaker-negative", "fly", deck_value("imf.ahc", "-1e-19"), "warning:Hamaker")
add("deck-young-negative", "fly", deck_value("contact.eyoung", "-1e11"))
add("deck-poisson-half", "fly", deck_value("contact.pratio", "0.5"))
add("deck-xnt-above-1", "fly", deck_api("grid.xnt[0]", grid__nsx=2, grid__xnt=[1.5],
                                        grid__nxt=[30], grid__dxr=[1.0, 1.0]))
add("deck-garbage-bytes", "fly", lambda d: (deck_file(d).name,
                                            edit_token(d, "problem.rpm", "", b"\x00\x1b[31m\xff\xfe" * 30)))
add("deck-shock-decaying-sine-zero-tau", "ex3", deck_api("shock.T_cnst", shock__shk_mod=4,
                                                         shock__T_cnst=0.0))
add("deck-shock-vibration-zero-width", "ex4", deck_api("shock.T_sh", shock__T_sh=0.0))
add("deck-dtfac-huge", "v51", deck_value("suspension.i_dtfac", "999999999"))
add("deck-akmax-negative", "fly", deck_value("solution.akmax", "-1e-6"))
add("deck-newmark-beta-negative", "fly", deck_value("suspension.susp_nb_1", "-0.25"))
add("deck-nsp-count-huge", "fly", deck_value("len(start_stop.points)", "99999999"))
add("deck-crlf", "v51", lambda d: (deck_file(d).write_bytes(deck_file(d).read_bytes().replace(b"\n", b"\r\n")),
                                   None)[1], "ok", ("validate",))
add("deck-int-field-real", "fly", deck_value("grid.nx", "66.0"))
add("deck-directory", "fly", lambda d: ((d / "dynluls.def").unlink(), (d / "dynluls.def").mkdir(),
                                        ("dynluls.def", None))[2], says="directory")
add("deck-rpm-zero-fixed-grid", "fly", deck_api(None, grid__iadapt=0, problem__rpm=0.0), "warning:stands still")
add("disk-ra-outside-disk", "disk", deck_value("disk.ro_disk", "0.02"))
add("deck-empty", "fly", lambda d: (deck_file(d).write_text(""), (deck_file(d).name, 1))[1])
add("deck-bom", "fly", lambda d: (deck_file(d).write_bytes(b"\xef\xbb\xbf" + deck_file(d).read_bytes()),
                                  None)[1], "ok", ("validate",))
add("deck-truncated", "v51", lambda d: (deck_file(d).write_text(
    "\n".join(deck_file(d).read_text().splitlines()[:20]) + "\n"), (deck_file(d).name, 21))[1])
# --- FE disk (6.4 disk model)
add("disk-zero-radial-elements", "disk", deck_api("disk.no_rad_elem", disk__no_rad_elem=0))
add("disk-thickness-negative", "disk", deck_value("disk.t_disk", "-1e-3"))
add("disk-young-negative", "disk", deck_value("disk.E_disk", "-7e10"))
add("disk-poisson-half", "disk", deck_value("disk.nu_disk", "0.5"))
add("disk-ro-below-ri", "disk", deck_value("disk.ro_disk", "1e-3"))
add("disk-supp-opt-negative", "disk", deck_value("support.supp_opt", "-1"))


# --- rail.dat
def rail_bom(d):
    p = d / "rail.dat"
    p.write_bytes(b"\xef\xbb\xbf" + p.read_bytes())


add("rail-bom", "fly", lambda d: rail_bom(d), "ok", ("validate",))
add("rail-directory", "fly", lambda d: ((d / "rail.dat").unlink(), (d / "rail.dat").mkdir(),
                                        ("rail.dat", None))[2], says="directory")
add("rail-symlink-loop", "fly", lambda d: ((d / "rail.dat").unlink(), (d / "rail.dat").symlink_to(d / "rail.dat"),
                                           ("rail.dat", None))[2], says="loop")
add("rail-fifo", "fly", lambda d: ((d / "rail.dat").unlink(), os.mkfifo(d / "rail.dat"), ("rail.dat", None))[2],
    says="FIFO")
add("rail-missing", "fly", lambda d: ((d / "rail.dat").unlink(), ("rail.dat", None))[1])
add("rail-garbage-title", "fly", lambda d: (edit_file_line(d / "rail.dat", 1, "\x7fELF\x02\x01" + "\ufffd" * 300),
                                            ("rail.dat", 1))[1])
def rail_nan_vertex(d):
    line = rail_vertex_line(d)
    edit_file_line(d / "rail.dat", line, "NaN 0 0")
    return "rail.dat", line


add("rail-nan-vertex", "fly", rail_nan_vertex)


def rail_text_edit(fn):
    def f(d):
        from cml_dluls.io.rail import read_rail, write_rail
        r = read_rail(d / "rail.dat")
        line = fn(r)
        write_rail(r, d / "rail.dat")
        return "rail.dat", (read_rail(d / "rail.dat").rails[line].line if line is not None else None)
    return f


def _self_intersect(r):
    p = r.rails[0]
    p.x[0], p.x[1] = p.x[1], p.x[0]
    if len(p.x) == 3:
        p.x.append(p.x[0]); p.y.append(p.y[2]); p.wall.append(0)
    p.x[1], p.x[2] = p.x[2], p.x[1]
    p.y[1], p.y[2] = p.y[2], p.y[1]
    return None


def _outside(r):
    r.rails[0].x[0] = 5 * r.length
    return None


add("rail-self-intersecting", "fly", rail_text_edit(_self_intersect), "warning:intersect")
add("rail-vertex-outside-slider", "fly", rail_text_edit(_outside), "warning:outside")
add("rail-length-mismatch", "ex1", lambda d: (edit_file_line(d / "rail.dat", 3, "1.0e-3 1.0e-3 3e-4"),
                                              (deck_file(d).name, deck_line(d, "problem.xl")))[1])
add("rail-negative-count", "ex2", lambda d: (edit_file_line(d / "rail.dat", 4, "-1 0"), ("rail.dat", 4))[1])


# --- suspension files
def susp_edit(which, fn):
    def f(d):
        from cml_dluls.io.suspension_files import read_suspension
        names = susp_names(d)
        s = read_suspension(d, names="v51" if names[0] == "mass.txt" else "v64")
        p = d / names[which]
        lines = p.read_text().splitlines()
        res = fn(s, lines)
        p.write_text("\n".join(lines) + "\n")
        return names[which], res
    return f


def _neg_mass_diag(s, lines):
    row = lines[0].split()
    row[0] = repr(-abs(float(s.mass[0, 0])) - 1.0)
    lines[0] = " ".join(row)
    return 1


def _neg_stiffness(s, lines):
    for i, ln in enumerate(lines):
        lines[i] = " ".join(repr(-float(v)) for v in s.stiffness[i])
    return None


def _unsym_stiffness(s, lines):
    import numpy as np
    row = lines[0].split()
    row[1] = repr(float(s.stiffness[0, 1]) + 1e-3 * float(np.max(np.abs(s.stiffness))))
    lines[0] = " ".join(row)
    return 1


def _extra_coord_row(s, lines):
    lines.append(lines[-1])
    return len(lines)


add("susp-mass-negative-diagonal", "fly", susp_edit(0, _neg_mass_diag))
add("susp-mass-negative-diagonal-v51", "ex1", susp_edit(0, _neg_mass_diag))
add("susp-stiffness-negative-definite", "fly", susp_edit(1, _neg_stiffness))
add("susp-stiffness-unsymmetric", "v51", susp_edit(1, _unsym_stiffness), "warning:symmetric")
add("susp-coords-extra-row", "v51", susp_edit(2, _extra_coord_row))
add("susp-coords-extra-row-64", "fly", susp_edit(2, _extra_coord_row))
add("susp-mass-missing", "ex2", lambda d: ((d / "mass.txt").unlink(), ("mass.txt", None))[1])
add("susp-stiffness-text", "ex3", susp_edit(1, lambda s, lines: (lines.__setitem__(1, "abc def"), 2)[1]))
add("susp-coords-type-real", "fly", susp_edit(2, lambda s, lines: (
    lines.__setitem__(0, " ".join(lines[0].split()[:3] + ["1.0"])), 1)[1]))
add("susp-mass-directory", "ex1", lambda d: ((d / "mass.txt").unlink(), (d / "mass.txt").mkdir(),
                                             ("mass.txt", None))[2], says="directory")
add("susp-stiffness-huge", "ex2", susp_edit(1, lambda s, lines: (lines.__setitem__(
    0, " ".join(["1e308"] * s.n)), None)[1]))
add("susp-coords-fifo", "ex3", lambda d: ((d / "coords.txt").unlink(), os.mkfifo(d / "coords.txt"),
                                          ("coords.txt", None))[2], says="FIFO")


# --- x.dat / y.dat
def old_grid(xvals=None, yvals=None, base_ny=None):
    def f(d):
        import numpy as np
        deck = read_deck(d)
        nx, ny = deck.grid.nx, deck.grid.ny
        edit_deck(d, grid__ioldgrid=1)
        x = np.linspace(0, 1, nx) if xvals is None else xvals(nx)
        y = np.linspace(0, deck.problem.yl, ny) if yvals is None else yvals(ny)
        (d / "x.dat").write_text(" ".join(str(v) for v in x) + "\n")
        (d / "y.dat").write_text(" ".join(str(v) for v in y) + "\n")
        return ("x.dat" if xvals is not None else "y.dat"), 1
    return f


add("xdat-not-ascending", "fly", old_grid(xvals=lambda n: [0.0, 0.5, 0.4] + [i / (n - 1) for i in range(3, n)]))
add("xdat-short", "fly", old_grid(xvals=lambda n: [i / n for i in range(n // 2)]))
add("xdat-outside-slider", "fly", old_grid(xvals=lambda n: [2.0 * i / (n - 1) for i in range(n)]))
add("ydat-text", "fly", old_grid(yvals=lambda n: ["y"] * n))
add("xdat-garbage-bytes", "fly", lambda d: (old_grid()(d), (d / "x.dat").write_bytes(b"\xff\xfe\x00" * 200),
                                            ("x.dat", 1))[2])
add("xdat-missing", "fly", lambda d: (edit_deck(d, grid__ioldgrid=1), (deck_file(d).name,
                                                                       deck_line(d, "grid.ioldgrid")))[1])


# --- shock_data.dat (shk_mod 5 with the FE disk)
def shock_table(text, line):
    def f(d):
        edit_deck(d, shock__shk_mod=5)
        (d / "shock_data.dat").write_text(text)
        return "shock_data.dat", line
    return f


add("shock-data-text-row", "disk", shock_table("0 0\n1e-4 10\nx 5\n", 3))
add("shock-data-decreasing", "disk", lambda d: (edit_deck(d, shock__shk_mod=5),
                                                (d / "shock_data.dat").write_text("0 0\n2e-4 1\n1e-4 2\n"),
                                                ("shock_data.dat", 3))[2])
add("shock-data-empty", "disk", lambda d: (edit_deck(d, shock__shk_mod=5),
                                           (d / "shock_data.dat").write_text("\n"),
                                           ("shock_data.dat", 1))[2])
add("shock-data-inf", "disk", lambda d: (edit_deck(d, shock__shk_mod=5),
                                         (d / "shock_data.dat").write_text("0 0\n1e-4 inf\n"),
                                         ("shock_data.dat", 2))[2])


# --- wave.def / wN.dat
def track_profile(text, nfx=3):
    def f(d):
        edit_deck(d, track__inwave=1, track__nfx=nfx)
        (d / "wave.def").write_text(text)
        return "wave.def", next(i for i, ln in enumerate(text.splitlines() + [""], 1) if "!" in ln)
    return f


add("wave-def-not-increasing", "fly", track_profile("0 0\n2e-3 1e-9\n1e-3 0 !\n"))
add("wave-def-short", "fly", track_profile("0 0\n1e-3 1e-9\n!", nfx=5))
add("wave-def-garbage", "fly", track_profile("0 0\n\x1b[2J\x07 ! 1\n2e-3 0\n"))
add("wave-def-directory", "fly", lambda d: (edit_deck(d, track__inwave=1, track__nfx=3), (d / "wave.def").mkdir(),
                                            ("wave.def", None))[2], says="directory")


def disk_wave(text):
    def f(d):
        from cml_dluls.io.deck import DiskWave
        deck = read_deck(d)
        deck.topography.waves = [DiskWave(ftype=4.0, fmag=1.0, fang=0.0, fxwlth=1e-4, fywlth=1e-4,
                                          fxdm=1e-4, fydm=1e-4, fras=0.0, frae=1.0)]
        DIALECTS[deck.source.dialect].write(deck, deck_file(d))
        if text is not None:
            (d / "w1.dat").write_text(text)
            return "w1.dat", next(i for i, ln in enumerate(text.splitlines(), 1) if "!" in ln)
        return deck_file(d).name, read_deck(d).line_of("topography.waves[0].fmag")
    return f


add("wN-negative-radius", "fly", disk_wave("2\n-1e-5 1e-9 !\n1e-5 0\n"))
add("wN-count-text", "fly", disk_wave("two !\n0 1e-9\n1e-5 0\n"))
add("wN-missing", "fly", disk_wave(None))

# --- other commands
add("steady-rpm-zero", "fly", deck_value("problem.rpm", "0"), commands=("validate", "steady"))
add("steady-viscosity-negative", "v51", deck_value("air.amu0", "-1e-5"), commands=("validate", "steady"))
add("convert-bad-deck", "fly", deck_value("air.amu0", "-1e-5"), commands=("validate", "convert"))
add("convert-out-is-dir-file", "fly", lambda d: ((d / "out").write_text("x"), None)[1], "cmd-error:out",
    commands=("convert-to-file-dir",))
add("geometry-rail-nan", "ex1", lambda d: (edit_file_line(d / "rail.dat", 3, "nan 1e-3 3e-4"),
                                           ("rail.dat", 3))[1], commands=("geometry",))
add("run-dir-is-file", "fly", lambda d: None, "cmd-error:not a directory", commands=("validate-file", "run-file"))
add("run-tf-nan", "fly", lambda d: None, "cmd-error:--tf", commands=("run-tf-nan",))
add("run-tf-inf", "fly", lambda d: None, "cmd-error:--tf", commands=("run-tf-inf",))
add("run-tf-negative", "fly", lambda d: None, "cmd-error:--tf", commands=("run-tf-negative",))
add("run-out-unwritable", "fly", lambda d: ((d / "blocker").write_text("x"), None)[1], "cmd-error:blocker",
    commands=("run-out-blocked",))
add("plot-no-outputs", "ex1", lambda d: None, "cmd-error:any", commands=("plot",))
add("compare-missing-ref", "ex1", lambda d: None, "cmd-error:any", commands=("compare",))
add("fileproc-missing", "ex1", lambda d: None, "cmd-error:any", commands=("fileproc",))
add("fileproc-garbage-super", "ex1", lambda d: ((d / "Super123.txt").write_bytes(b"\x00\xff garbage\n" * 50),
                                                (d / "coords123.txt").write_text("1 0 0 0\n"), None)[2],
    "cmd-error:Super123.txt", commands=("fileproc",))
add("fileproc-empty-super", "ex1", lambda d: ((d / "Super123.txt").write_text(""),
                                              (d / "coords123.txt").write_text(""), None)[2],
    "cmd-error:123.txt", commands=("fileproc",))
add("hga-bad-set", "ex1", lambda d: None, "cmd-error:any", commands=("hga",))

#: Cases whose fix lies outside the io layer: case id -> the exact fix needed.
XFAIL: dict[str, str] = {}


def _argv(cmd, d: Path, tmp: Path, dt: float):
    two = f"{2 * dt:.6g}"
    out = tmp / "out"
    table = {
        "validate": ["validate", d],
        "run": ["run", d, "--tf", two, "--quiet", "--out", out],
        "steady": ["steady", d],
        "convert": ["convert", d, tmp / "converted.def"],
        "convert-to-file-dir": ["convert", deck_file(d), d / "out" / "dynamics.def"],
        "geometry": ["geometry", d, "--nx", "34", "--ny", "34", "--uniform", "--out", tmp / "geom.dat"],
        "validate-file": ["validate", deck_file(d)],
        "run-file": ["run", deck_file(d), "--tf", two, "--quiet"],
        "run-tf-nan": ["run", d, "--tf", "nan", "--quiet", "--out", out],
        "run-tf-inf": ["run", d, "--tf", "inf", "--quiet", "--out", out],
        "run-tf-negative": ["run", d, "--tf", "-1", "--quiet", "--out", out],
        "run-out-blocked": ["run", d, "--tf", two, "--quiet", "--out", d / "blocker" / "out"],
        "plot": ["plot", d, "--what", "displaceLUL", "--out", tmp / "fig.png"],
        "compare": ["compare", d, tmp / "no-such-reference"],
        "fileproc": ["fileproc", "123", "--dir", d, "--out", tmp / "fp"],
        "hga": ["hga", "--set", "no_such_parameter=1", "--out", tmp / "hga"],
    }
    return table[cmd]


def _one_error(err: str):
    assert "Traceback" not in err, err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, f"expected one error line, got: {err!r}"
    assert len(lines[0]) < 600, lines[0]
    assert lines[0].isprintable(), repr(lines[0])
    return lines[0]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_input(case: Case, tmp_path, capsys, request):
    if case.id in XFAIL:
        request.applymarker(pytest.mark.xfail(reason=XFAIL[case.id], strict=True))
    base_dt = read_deck(BASES[case.base]).problem.dt
    d = copy_base(case.base, tmp_path / "case")
    where = case.corrupt(d)
    results = {}
    for cmd in case.commands:
        rc, out, err = cli(_argv(cmd, d, tmp_path, base_dt), capsys)
        results[cmd] = (rc, out, err)
        assert "Traceback" not in err
        if case.expect == "error":
            assert rc == 2, f"{cmd}: exit {rc}, stderr {err!r}, stdout {out[-400:]!r}"
            line = _one_error(err)
            m = ERROR_LINE.match(line)
            assert m, line
            fname, ln = where
            assert m.group("file") == fname, line
            if ln is not None:
                assert m.group("line") == str(ln), line
            if case.says:
                assert case.says.lower() in line.lower(), line
        elif case.expect.startswith("warning:"):
            assert rc == 0, f"{cmd}: exit {rc}, stderr {err!r}"
            if cmd == "validate":
                text = case.expect.split(":", 1)[1]
                assert text.lower() in (out + err).lower(), (out, err)
        elif case.expect == "ok":
            assert rc == 0, f"{cmd}: exit {rc}, stderr {err!r}"
        elif case.expect == "numerical":
            assert rc in (0, 3), err
        elif case.expect.startswith("cmd-error:"):
            assert rc == 2, f"{cmd}: exit {rc}, stderr {err!r}"
            line = _one_error(err)
            want = case.expect.split(":", 1)[1]
            if want not in ("any", "notadir"):
                assert want in line, line
    if {"validate", "run"} <= set(results):
        assert (results["validate"][0] == 2) == (results["run"][0] == 2)
