"""geometry layer (see cml_dluls/__init__.py): slider recess and grids.

* :mod:`.rails` - :func:`~.rails.prepare_geometry` turns a parsed ``rail.dat``
  (:class:`cml_dluls.io.rail.Rail`) into the normalised :class:`~.rails.SliderGeometry`
  (colinear removal, ramp planes, wall-profile bands); :func:`~.rails.rail_vertices`
  gives the normalised rail vertices (grid snapping).
* :mod:`.recess` - numba kernels: :func:`~.recess.point_recess` (``pointrecess``),
  :func:`~.recess.node_recess` and :func:`~.recess.face_recesses` (``gethx1``),
  :func:`~.recess.add_attitude` (``gethx``).  Units: x/L, y/L, heights / hm.
* :mod:`.cmlair` - CML Air's grids and boundary-nudged node sampling (``geom.dat``).
* :mod:`.grid`, :mod:`.adaptive` - the legacy grid generator, snapping, adaptation.

Physics modules take a ``Rail`` / ``SliderGeometry``; they never open files.
"""
