"""airbearing layer (see cml_dluls/__init__.py).

* :mod:`.interface` -- the :class:`~.interface.AirBearing` seam used by the time loop;
* :mod:`.fv` -- the finite-volume Reynolds solver (legacy and Newton linear solvers);
* :mod:`.flow_factors` -- Poiseuille flow factors, iqpo 0-5 and the Fukui-Kaneko table;
* :mod:`.bearing` -- bearing numbers from disk speed, radius, skew and actuator motion;
* :mod:`.forces` -- air-bearing force, parts, centres and shear (``calc_ABS_force``).
"""


def _refresh_numba_cache() -> None:
    """Drop stale numba caches of this package.

    ``@njit(cache=True)`` re-validates a cached kernel only against its own source file,
    not against the kernels it calls in other modules (flow factors → coefficients →
    legacy/Newton solvers), so after an edit of one of those files a caller could keep
    running the old inlined code.  A hash of the kernel sources is kept beside the
    caches; when it changes, the package's cache files are removed (numba recompiles).
    """
    import hashlib
    from pathlib import Path

    here = Path(__file__).resolve().parent
    sources = [here / "flow_factors.py", here / "fv" / "discretisation.py",
               here / "fv" / "solver_legacy.py", here / "fv" / "solver_newton.py"]
    try:
        digest = hashlib.sha1(b"".join(p.read_bytes() for p in sources)).hexdigest()
        stamp = here / "__pycache__" / "numba_kernels.stamp"
        if stamp.is_file() and stamp.read_text() == digest:
            return
        for f in list(here.rglob("__pycache__/*.nbi")) + list(here.rglob("__pycache__/*.nbc")):
            try:
                f.unlink()
            except OSError:
                pass
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass


_refresh_numba_cache()
