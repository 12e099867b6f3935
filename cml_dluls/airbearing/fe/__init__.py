"""Finite-element air bearing (dissertation chapters 4-5).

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
:mod:`.indicators`  the dissertation's six refinement indicators (eqs. 4.59-4.64).
:mod:`.refine`      the standard forms of the six criteria, marking and the adaptive loops.
:mod:`.transient`   rigid slider on suspension springs coupled to the FE film, free
                    vibration and the linearised eigen-model (dissertation section 5.4).
:mod:`.air_bearing` :class:`FEAirBearing`, the FE solver behind the ``AirBearing``
                    interface of the time loop (FV grid for clearance/contact/outputs).
:mod:`.steady_fe`   the CML Air steady problem on the FE air bearing (``steady --air-bearing fe``).

The BEM impact model of chapter 3 is :mod:`cml_dluls.contact.bem`.

Scope and limits
----------------
* Entry points: ``run --air-bearing fe`` (the model set-up of :mod:`cml_dluls.simulation`
  wraps its FV bearing in :class:`~.air_bearing.FEAirBearing`), ``steady --air-bearing
  fe`` for rail.dat + run.dat (:func:`~.steady_fe.steady_fe_from_run_dat`) and for a
  dynamics deck (the deck balance of :mod:`cml_dluls.simulation.deck_steady` on the FE
  film, also the start of ``run --air-bearing fe --start steady``).
* The film's stiffness for a coupling is the FE one: ``FEAirBearing.force_sensitivity``
  (``FEBearing.load_stiffness``, for a time step its algorithmic stiffness).
* Disk topography and slider roughness enter the FE film at its Gauss points and nodes
  (``FEAirBearing.film_floor``); the time loop's bulk impact force is the BEM model on the
  FE nodes (:mod:`cml_dluls.contact.fe_impact`); docs/numerics.md §20.
* Refinement (:mod:`.refine`): two sets of the six criteria, standard a-posteriori forms
  and the dissertation's eqs. 4.59-4.64 (:mod:`.indicators`); Dörfler bulk or fixed-fraction
  marking, no marking below H_MIN = 1e-3 L, Triangle re-meshing with area limits, local
  repair of a mesh whose film pins at P_FLOOR; :func:`~.refine.adapt` (inverse problem) and
  :func:`~.refine.adapt_forward` (fixed attitude).  Defaults from the measurements in
  BENCHMARKS.md: ``clearance`` (standard) for the steady inverse problem, ``pressure_gradient``
  (eq. 4.61) for forward solves (``refine.STEADY_CRITERION``, ``refine.FORWARD_CRITERION``).
* A mesh too coarse for a thin film can make the SUPG undershoot reach P_FLOOR and the
  Newton iteration stall (reported as not converged); the optional discontinuity-capturing
  term (``FEReynolds.dc``, off by default) removes the undershoot.
"""
