"""``cml-dluls cache [--clear]``: numba's compiled-kernel cache of the installed package.

Without options, lists how many cache files (``*.nbi`` / ``*.nbc`` under the package's
``__pycache__`` folders) there are; ``--clear`` removes them, so every kernel is
compiled afresh on its next use (needed after editing a kernel that other kernels
inline: numba checks a cached kernel against its own source file only).

Exit status: 0; 1 when some cache file could not be removed.
"""
from __future__ import annotations

import sys
from pathlib import Path

from ..io.numba_cache import clear_numba_cache, numba_cache_files

__all__ = ["add_arguments", "run", "package_root"]


def add_arguments(parser):
    parser.add_argument("--clear", action="store_true",
                        help="remove the package's numba cache files (*.nbi, *.nbc)")


def package_root() -> Path:
    """The folder of the installed ``cml_dluls`` package."""
    return Path(__file__).resolve().parent.parent


def run(args) -> int:
    root = package_root()
    if not args.clear:
        n = len(numba_cache_files(root))
        print(f"{n} numba cache file{'s' if n != 1 else ''} under {root}")
        return 0
    removed, failed = clear_numba_cache(root)
    print(f"removed {removed} numba cache file{'s' if removed != 1 else ''} under {root}")
    for f in failed:
        print(f"error: could not remove {f}", file=sys.stderr)
    return 1 if failed else 0
