"""CML Air (static "Quick4" solver) variants of the steady air-bearing discretisation.

Spec: ``shared/spec/cmlair-vs-lulshock.md`` section 2.1.  The modules here are used by
``cml-dluls steady`` when the operating conditions come from a CML Air ``run.dat``:

* :mod:`.air` -- standard air (``mult.f90: setAlt``), slip models and CML Air's
  Fukui-Kaneko tables (``flow.f90``);
* :mod:`.faces` -- CML Air's face sampling (``misc.f90: ave_height``);
* :mod:`.reynolds` -- the one-conductance-per-face finite-volume residual
  (``reynolds.f90: GetReynoldsVariables``), its Newton Jacobian and attitude
  derivatives, forces (``force.f90: getfxp``, ``shear``);
* :mod:`.grid` -- CML Air's grid adaptation (``grid.f90``).
"""
