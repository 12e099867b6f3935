"""CML Air (static "Quick4" solver) variants of the steady air-bearing discretisation.

docs/numerics.md §18.2.1.  The modules here are used by ``cml-dluls steady`` when the
operating conditions come from a CML Air ``run.dat``:

* :mod:`.air` -- standard air (``mult.f90: setAlt``), slip models and CML Air's
  Fukui-Kaneko tables (``flow.f90``);
* :mod:`.faces` -- CML Air's face sampling (``misc.f90: ave_height``);
* :mod:`.reynolds` -- the one-conductance-per-face finite-volume residual
  (``reynolds.f90: GetReynoldsVariables``), its Newton Jacobian and attitude
  derivatives;
* :mod:`.forces` -- forces and moments (``force.f90: getfxp``, ``shear``);
* :mod:`.grid` -- CML Air's grid adaptation (``grid.f90``);
* :mod:`.problem` -- the steady problem of a rail.dat + run.dat on one grid;
* :mod:`.steady` -- the attitude solve, the adaptive sequence and the
  :class:`~cml_dluls.airbearing.steady_types.SteadyState` of a run.dat.

Where CML Air differs from the dynamic code (docs/numerics.md §18.1; the numbers are
that table's items), ``cml-dluls steady`` on a run.dat follows CML Air:

====  ==================================================================================
 1    grid sizes rounded to 16k+1 (33..993), ``get_grids`` sections, no initial snapping
 2    face sampling: 10 mid-points on constant-x faces, 20 on constant-y faces; min,
      max, mean; c = fraction at the *max* recess, 0.5 below 1e-5 hm
 4-7  one conductance per face with the c-weighted Q h^3, h- clamped at 2e-10 hm,
      convective flux from the mean recess, one Peclet number per face; CML Air's
      scheme codes (0 upwind, 1 hybrid, 3 central, other power law)
 8-9  slip codes: run.dat 3 = FK table of CML Air (linear tables in z), first order
      t1 = 6 lambda (no 1.25)
 10   standard air at ``temperature`` whenever ``use_standard_air`` (default) is on
 11   height scale hm = max(run.dat hm, 5 nm)
 12   bearing velocities with the skew at the slider centre, no actuator terms
 15   forces: midpoint rule, torques about the load point (0.5 + xf0, yl/2 + yf0),
      shear torques with the slider thickness as lever (``zl`` of rail.dat)
 17   targets f0, xfs, yfs (uN m) or PSA/RSA x stiffness updated with the attitude
 18   adaptation twice (initial attitude, approximate FH at 4 emax), backward
      gradients, min/max caps, refinement regions (with the repeated division by L),
      no taper term, snapping to rail vertices (``snapGridNonNested``)
 20   IMF per interior node with the west-face mean recess, levers about the load point
====  ==================================================================================

Not copied (items 14 and 16 allow it): the FAS multigrid (replaced by Newton with
a sparse direct solver, converged to akmax/10) and the quasi-Newton attitude search
(replaced by Newton on the coupled Reynolds / balance system, converged to emax/10).
Not implemented: contact (``icmodel`` 1/2, ``getrcf``), electrostatic force,
humidity, user-defined geometry beyond what ``geometry.rails`` reads, sensitivities.
"""
