"""suspension_models layer: reduced suspension models for the simulator.

(submodules, not re-exported: the names would clash with the modules)

* :func:`~cml_dluls.suspension_models.fileproc.fileproc` -- ANSYS substructure
  printouts (and HB / Matrix Market / DMIG / Abaqus exports) to suspension files
  (``docs/file-formats.md`` §8);
* :func:`~cml_dluls.suspension_models.hga.build_hga` -- the parametric
  head-gimbal-assembly frame model, Guyan-reduced (``cml-dluls hga``), on the frame
  elements of :mod:`.frame`; :mod:`.hga_text` writes its deck-menu lines and DOF map.
"""
from __future__ import annotations
