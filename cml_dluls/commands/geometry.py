"""``cml-dluls geometry [DIR] --nx N --ny N [--uniform] --out FILE`` (``docs/cli.md``).

Samples the slider recess of ``DIR/rail.dat`` on a grid and writes it in the
layout of CML Air's geometry output (``geom.dat`` of an ``isolv = 2`` run): one
line per y node, one value per x node, ``-recess`` in metres (crown, camber,
twist included, no attitude), format ``e23.15``.

Grid:

* ``--uniform``: CML Air's uniform grid (``get_grids`` with one section of ratio 1),
  nx x ny nodes over 0..1 and 0..W/L;
* ``--old-grid``: the saved grid ``DIR/x.dat``, ``DIR/y.dat`` (e.g. CML Air's final,
  adapted grid), nx/ny values of each (default: all values in the files);
* otherwise the sectioned grid of ``DIR/run.dat`` (grid-control section: nsx, nsy,
  isymm, section ends, indices and ratios), as CML Air builds it before any
  adaptation (``grid.f90: get_grids``); ``--nx``/``--ny`` default to run.dat's values.

The sizes are used as given (decision: CML Air would round them to 16k+1; a
sampling tool should not change the requested grid).

``--variant`` selects the recess rules (``docs/file-formats.md`` §4.6):
``cmlair`` (default; the quick solver: taper applied, boundary nodes sampled 1e-8
inside, CML Air's colinear removal, height scale = run.dat hm floored at 5 nm,
``UsergeomNN.dat`` files of DIR added),
``legacy`` (the dynamic code's ``pointrecess`` at the exact nodes: no taper,
legacy colinear scan, hm = 10 nm) or ``corrected`` (exact nodes, taper applied,
complete colinear removal).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError, log

__all__ = ["add_arguments", "run", "sample_geometry"]


def add_arguments(parser):
    parser.add_argument("dir", nargs="?", default=".", help="run directory holding rail.dat (default: .)")
    parser.add_argument("--nx", type=int, default=None, help="number of x nodes")
    parser.add_argument("--ny", type=int, default=None, help="number of y nodes")
    parser.add_argument("--uniform", action="store_true", help="uniform grid (else run.dat's sections)")
    parser.add_argument("--old-grid", action="store_true",
                        help="sample on DIR/x.dat and DIR/y.dat (sizes: --nx/--ny or all values)")
    parser.add_argument("--out", required=True, help="output file (geom.dat layout)")
    parser.add_argument("--variant", choices=("cmlair", "legacy", "corrected"), default="cmlair",
                        help="recess rules: CML Air quick solver (default), dynamic legacy code, corrected")
    parser.add_argument("--grid-dir", default=None,
                        help="also write x.dat and y.dat (CML Air format) into this directory")


def sample_geometry(rail, nx: int, ny: int, *, variant: str = "cmlair", run=None,
                    uniform: bool = True, user_geometry=(), grid=None):
    """Grid and sampled recess (m, positive away from the disk) for ``rail``.

    Returns ``(x, y, recess)`` with ``x``/``y`` normalised by the slider length and
    ``recess[i, j]`` in metres.  ``run`` (a :class:`~cml_dluls.io.rundat.RunDat`) gives
    the height scale and, unless ``uniform``, the grid sections.  ``user_geometry``:
    CML Air ``UsergeomNN.dat`` tables (used by the ``cmlair`` variant only).  ``grid``:
    explicit ``(x, y)`` node coordinates (normalised), overriding ``uniform``/``run``.
    """
    from ..geometry.cmlair import cmlair_height_scale, cmlair_initial_grid, cmlair_node_recess
    from ..geometry.rails import CMLAIR_OPTIONS, LEGACY_HM, GeometryOptions, prepare_geometry
    from ..geometry.recess import node_recess

    if variant == "cmlair":
        hm = cmlair_height_scale(run.hm) if run is not None else LEGACY_HM
        geom = prepare_geometry(rail, hm=hm, options=CMLAIR_OPTIONS, user_geometry=user_geometry)
    elif variant == "legacy":
        geom = prepare_geometry(rail, hm=LEGACY_HM, options=GeometryOptions("legacy", False))
    elif variant == "corrected":
        geom = prepare_geometry(rail, hm=LEGACY_HM, options=GeometryOptions("all", True))
    else:
        raise ValueError(f"unknown variant {variant!r}")
    xl, yl = geom.xl, geom.yl
    if grid is not None:
        x, y = (np.asarray(v, dtype=np.float64) for v in grid)
    else:
        x, y = cmlair_initial_grid(nx, ny, xl, yl, None if uniform else run)
    if variant == "cmlair":
        h = cmlair_node_recess(geom, x, y)
    else:
        h = node_recess(geom, x, y)
    return x, y, h * geom.hm


#: float64 arrays of nx * ny values assumed at the sampling's peak: an upper bound (about 3.5
#: above the imports' memory measured on a 2001 x 2001 grid, doubled for rails with more
#: candidates)
ARRAYS_AT_PEAK = 8


def _available_memory() -> int | None:
    """Bytes of physical memory free now, or None where the system does not say."""
    import os
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _check_memory(nx: int, ny: int) -> None:
    """Refuse a grid whose sampling cannot fit in the free memory (an input error, not a
    MemoryError half-way)."""
    need = ARRAYS_AT_PEAK * 8 * int(nx) * int(ny)
    free = _available_memory()
    if free is not None and need > free:
        raise InputError("--nx/--ny", None, f"a {nx} x {ny} grid needs about {need / 2**30:.1f} GiB of "
                                     f"memory to sample, {free / 2**30:.1f} GiB are free: use a "
                                     "smaller --nx/--ny", "nx")


def run(args) -> int:
    from ..io.grid_files import write_geometry_file, write_grid_files
    from ..io.rail import read_rail, read_user_geometries
    from ..io.rundat import read_run_dat

    d = Path(args.dir)
    rail = read_rail(d / "rail.dat")
    run_path = d / "run.dat"
    rd = read_run_dat(run_path) if run_path.is_file() else None
    grid = None
    if args.old_grid:
        from ..io.grid_files import read_grid_file
        from ..io.listdirected import ListDirectedFile

        def _count(p):
            return sum(len(line.split()) for line in ListDirectedFile(p).lines)

        nx = args.nx if args.nx is not None else _count(d / "x.dat")
        ny = args.ny if args.ny is not None else _count(d / "y.dat")
        for name, n in (("nx", nx), ("ny", ny)):
            if n < 2:
                raise InputError(d / f"{name[1]}.dat", None, f"{name} must be at least 2, got {n}", name)
        grid = (read_grid_file(d / "x.dat", nx, "x"), read_grid_file(d / "y.dat", ny, "y"))
    else:
        if not args.uniform and rd is None:
            raise InputError(d, None, _no_run_dat(d, "has no run.dat to take the grid sections "
                                                  "from: give --uniform --nx N --ny N, or --old-grid "
                                                  "to sample on x.dat/y.dat"))
        nx = args.nx if args.nx is not None else (rd.nx if rd is not None else None)
        ny = args.ny if args.ny is not None else (rd.ny if rd is not None else None)
        if nx is None or ny is None:
            raise InputError(d, None, _no_run_dat(d, "has no run.dat to take the grid size from: "
                                                  "give --nx N and --ny N"))
        for name, n in (("nx", nx), ("ny", ny)):
            if n < 2:
                raise InputError(None, None, f"--{name} must be at least 2, got {n}", name)
    _check_memory(nx, ny)
    udg = read_user_geometries(d) if args.variant == "cmlair" else []
    if udg:
        log.info("geometry: %d user geometry file(s) Usergeom*.dat applied", len(udg))
    x, y, r = sample_geometry(rail, nx, ny, variant=args.variant, run=rd, uniform=args.uniform,
                              user_geometry=udg, grid=grid)
    write_geometry_file(args.out, -r)
    if args.grid_dir:
        gd = Path(args.grid_dir)
        try:
            gd.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(gd, None, f"cannot create the grid directory: {exc}") from None
        write_grid_files(gd, x, y, style="cmlair")
    wrote = f"wrote {args.out} ({nx} x {ny} nodes, {args.variant} recess rules)"
    if args.grid_dir:
        wrote += f", x.dat and y.dat in {args.grid_dir}"
    print(wrote)
    return 0


def _no_run_dat(d: Path, message: str) -> str:
    """``message``, saying that a dynamics deck in ``d`` does not give the grid."""
    from ..io.deck import DECK_NAMES

    decks = [name for name in DECK_NAMES.values() if (d / name).is_file()]
    if decks:
        message += f" ({decks[0]} is a dynamics deck; geometry takes the grid from CML Air's run.dat only)"
    return message
