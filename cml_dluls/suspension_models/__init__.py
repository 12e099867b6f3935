"""suspension_models layer: reduced suspension models for the simulator.

(submodules, not re-exported: the names would clash with the modules)

* :func:`~cml_dluls.suspension_models.fileproc.fileproc` -- ANSYS substructure
  printouts (and HB / Matrix Market / DMIG / Abaqus exports) to suspension files
  (``../shared/spec/ansys-substructure.md``);
* :func:`~cml_dluls.suspension_models.hga.build_hga` -- the parametric
  head-gimbal-assembly frame model, Guyan-reduced (``cml-dluls hga``).
"""
from __future__ import annotations
