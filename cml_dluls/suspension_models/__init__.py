"""suspension_models layer: reduced suspension models for the simulator.

* :func:`~cml_dluls.suspension_models.fileproc.fileproc` -- ANSYS substructure
  printouts (and HB / Matrix Market / DMIG / Abaqus exports) to suspension files
  (``../shared/spec/ansys-substructure.md``);
* :func:`~cml_dluls.suspension_models.hga.build_hga` -- the parametric
  head-gimbal-assembly frame model, Guyan-reduced (``cml-dluls hga``).
"""
from __future__ import annotations


def fileproc(*args, **kwargs):
    """See :func:`cml_dluls.suspension_models.fileproc.fileproc`."""
    from .fileproc import fileproc as _f
    return _f(*args, **kwargs)


def build_hga(*args, **kwargs):
    """See :func:`cml_dluls.suspension_models.hga.build_hga`."""
    from .hga import build_hga as _b
    return _b(*args, **kwargs)


__all__ = ["fileproc", "build_hga"]
