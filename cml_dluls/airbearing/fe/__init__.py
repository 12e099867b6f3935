"""Finite-element air bearing (issue 9; dissertation chapters 4-5).

Modules
-------
:mod:`.mesh`        conforming dense-edge triangular meshes of rail.dat (Triangle), cleaned
                    PSLG, re-meshing with element area limits, greedy element walk and
                    coarse-to-fine prolongation.
:mod:`.reynolds`    SUPG Petrov-Galerkin residual and exact Newton Jacobian of the
                    generalised Reynolds equation (flow factors shared with the FV solver),
                    projected line-search Newton, SuperLU or RCM + ILU-GMRES solves.
:mod:`.bearing_fe`  geometry sampling at the Gauss points, bearing numbers, forces,
                    attitude stiffness (three extra solves), squeeze damping, time steps
                    (trapezoidal / backward Euler) and the algorithmic stiffness.
:mod:`.inverse`     steady attitude: method 1 (Newton over forward solves + Broyden) and
                    method 2 (arrowhead (P, θ) Newton system).
:mod:`.refine`      the six refinement criteria of section 4.4.4 and the adaptive loop.
:mod:`.transient`   rigid slider on suspension springs coupled to the FE film, free
                    vibration and the linearised eigen-model (section 5.4).
:mod:`.air_bearing` :class:`FEAirBearing`, the FE solver behind the ``AirBearing``
                    interface of the time loop (FV grid for clearance/contact/outputs).
:mod:`.steady_fe`   the CML Air steady problem on the FE air bearing (``steady --air-bearing fe``).

The BEM impact model of chapter 3 is :mod:`cml_dluls.contact.bem`.

Status / what remains (for the next session)
--------------------------------------------
* Wiring: ``simulation/setup.py: build_model`` and ``airbearing/steady.py: steady`` still
  raise NotImplementedYet for ``fe`` (other helpers' files).  setup.py should wrap its FV
  bearing: ``FEAirBearing(fv_bearing, geom)``; steady.py should call
  ``steady_fe_from_run_dat(rail, run, ...)`` for rail.dat + run.dat runs.
* The time loop's coupling passes treat the air bearing as a black box; the FE
  algorithmic stiffness (``FEBearing.load_stiffness`` of a step) is not used there yet.
* The disk floor (topography) is not in the FE film; the BEM impact model is not yet
  called by the time loop (``contact/impact.py`` is the legacy model).
* Refinement ranking on TFC3 differs from the dissertation's Fig. 4.38 (residual and
  streamwise-clearance fastest, see benchmarks/bench_fe_refinement.py); the criteria are
  the standard forms of the named quantities, not the dissertation's formulas.
* A mesh too coarse for a thin film can make the SUPG undershoot reach P_FLOOR and the
  Newton iteration stall (reported as not converged); discontinuity capturing would fix it.
"""
