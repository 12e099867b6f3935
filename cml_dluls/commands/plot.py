"""``cml-dluls plot [DIR] --what NAME [--range N1 N2] [--out FILE.png]`` (``docs/cli.md``), and
``cml-dluls plot STUDY --what safe-shock`` / ``--what sweep --x PARAM --y METRIC [--hue PARAM]``
for a study folder written by ``cml-dluls sweep``.

Draws one of the legacy post-processing figures of :mod:`mfiles_py` from the output files
of a run directory and writes it as a PNG.  Rendering is headless (Agg) unless ``--show``
asks for a window.  A folder without any output file, or a missing or empty output file of
the figure, is an input error (exit status 2).  Rows holding NaN/Inf are drawn as gaps and
reported as a warning (how many, from which row and time).

``docs/cli.md`` names ``--out`` as optional without a default; without ``--out`` the
figure is written to ``NAME.png`` in the run directory.
"""
from __future__ import annotations

from pathlib import Path

NAMES = ("displaceLUL", "displaceSHOCK", "force", "cestat", "lulbehav", "actmot", "timestep")
#: figures of a study folder (DIR = STUDY written by cml-dluls sweep): mfiles_py.studies
STUDY_NAMES = ("safe-shock", "sweep")


def add_arguments(parser):
    parser.add_argument("dir", nargs="?", default=".", metavar="DIR",
                        help="run directory holding the output files (default: current directory)")
    parser.add_argument("--what", required=True, choices=NAMES + STUDY_NAMES, metavar="NAME",
                        help="figure: " + ", ".join(NAMES) + "; of a study folder: "
                             + ", ".join(STUDY_NAMES))
    parser.add_argument("--range", nargs=2, type=int, default=(0, 0), metavar=("N1", "N2"),
                        help="rows N1..N2 of the figure's primary file (1-based; 0 0 = all)")
    parser.add_argument("--out", metavar="FILE.png", default=None,
                        help="PNG file to write (default: DIR/NAME.png)")
    parser.add_argument("--dpi", type=int, default=100,
                        help="resolution of the PNG (default 100: 1300 x 900 pixels)")
    parser.add_argument("--show", action="store_true",
                        help="also show the figure in a window (interactive matplotlib backend)")
    parser.add_argument("--comment", action="append", default=[], metavar="TEXT",
                        help="displaceLUL only: a comment line under the title (up to 4)")
    parser.add_argument("--x", default=None, metavar="PARAM", help="sweep: parameter on the x axis")
    parser.add_argument("--y", default=None, metavar="METRIC", help="sweep: metric on the y axis")
    parser.add_argument("--hue", default=None, metavar="PARAM", help="sweep: one line per value")


def run(args) -> int:
    import mfiles_py

    from ..errors import InputError
    from ..io.outputs import TIME_HISTORY_ORDER

    run_dir = Path(args.dir)
    if not run_dir.is_dir():
        raise InputError(run_dir, None, "run directory not found")
    if not 10 <= args.dpi <= 1000:
        raise InputError(None, None, f"--dpi {args.dpi} is outside 10..1000", field="--dpi")
    out = Path(args.out) if args.out else run_dir / f"{args.what}.png"
    if args.what in STUDY_NAMES:
        return _plot_study(args, run_dir, out)
    if not any((run_dir / f"{stem}.dat").is_file() for stem in TIME_HISTORY_ORDER):
        raise InputError(run_dir, None, "no output files of a run here: run `cml-dluls run DIR` "
                         "first, or give the --out folder of the run")
    func = mfiles_py.timestep if args.what == "timestep" else mfiles_py.FIGURES[args.what]
    n1, n2 = args.range
    extra = ()
    if args.comment:
        if args.what != "displaceLUL":
            raise InputError(None, None, "--comment applies to displaceLUL only", field="--comment")
        if len(args.comment) > 4:
            raise InputError(None, None, "at most 4 comments", field="--comment")
        extra = tuple(args.comment)
    fig = func(n1, n2, *extra, path=run_dir, save=out, dpi=args.dpi, show=args.show)
    print(f"wrote {out}")  # after the window (if any) is closed
    if args.show:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return 0


def _plot_study(args, study_dir: Path, out: Path) -> int:
    from mfiles_py.studies import STUDY_FIGURES

    from ..errors import InputError

    kwargs = {}
    if args.what == "sweep":
        if not args.x or not args.y:
            raise InputError(None, None, "--what sweep needs --x PARAM and --y METRIC", field="--x")
        kwargs = {"x": args.x, "y": args.y, "hue": args.hue}
    fig = STUDY_FIGURES[args.what](study_dir, save=out, dpi=args.dpi, show=args.show, **kwargs)
    print(f"wrote {out}")
    if args.show:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return 0
