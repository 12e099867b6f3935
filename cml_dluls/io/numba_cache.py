"""numba's on-disk kernel cache of a package: the ``*.nbi`` / ``*.nbc`` files that
``@njit(cache=True)`` writes into the ``__pycache__`` folders beside the sources.

numba re-validates a cached kernel only against its own source file, not against the
kernels it inlines from other modules (flow factors, coefficients, solvers), so after an
edit of one of those a caller can keep running the old code until its cache is removed
(``cml-dluls cache --clear``).
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["numba_cache_files", "clear_numba_cache"]

PATTERNS = ("*.nbi", "*.nbc")


def numba_cache_files(root: str | Path) -> list[Path]:
    """The numba cache files under the ``__pycache__`` folders of ``root``, sorted."""
    root = Path(root)
    found = []
    for pattern in PATTERNS:
        found.extend(root.rglob(f"__pycache__/{pattern}"))
    return sorted(found)


def clear_numba_cache(root: str | Path) -> tuple[int, list[Path]]:
    """Remove the numba cache files under ``root``; returns (number removed, files that
    could not be removed)."""
    removed, failed = 0, []
    for f in numba_cache_files(root):
        try:
            f.unlink()
            removed += 1
        except FileNotFoundError:
            pass
        except OSError:
            failed.append(f)
    return removed, failed
