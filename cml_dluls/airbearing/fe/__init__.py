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
:mod:`.refine`      the six refinement criteria of dissertation section 4.4.4 and the adaptive loop.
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
* Refinement (:mod:`.refine`): the six criteria in standard a-posteriori forms (flux jump
  and residual = the edge and interior halves of the residual estimator, pressure gradient
  = gradient jump), Dörfler bulk marking (θ 0.5, ≥ 5 %) for all, no marking below
  H_MIN = 1e-3 L, Triangle re-meshing with area limits, local repair of a mesh whose film
  pins at P_FLOOR.  The default criterion of the steady FE solve is ``clearance``
  (:func:`~.steady_fe.steady_fe_from_run_dat`).  On TFC3 the FE solve reaches 2 % of the
  FV grid-converged answer (1281² rail-snapped grid) with 15 500 / 15 800 FE nodes
  (dense-edge start mesh + clearance / streamwise-clearance refinement) against 31 300 for
  the best FV grid (177² rail-snapped; CML Air's adaptive grids need 66 000; flux-jump
  refinement needs 37 000); benchmarks/bench_fe_tfc3.py.  The dissertation's ranking of
  the criteria (its Fig. 4.38: pressure gradient and flux jump fastest) is not reproduced:
  on TFC3 the geometric criteria (streamwise clearance, clearance) and the residual are
  fastest, flux jump fourth, pressure gradient and pressure stall at about 4 % fly-height
  error, with bulk and with fixed-fraction marking alike (benchmarks/bench_fe_refinement.py,
  BENCHMARKS.md).  The cause: at bearing numbers ~1e5 the pressure error is made at the
  clearance steps and carried downstream; the pressure-type criteria mark where it shows
  (76 % of it on the coarse mesh), which removes far less load error than refining the
  steps.
* A mesh too coarse for a thin film can make the SUPG undershoot reach P_FLOOR and the
  Newton iteration stall (reported as not converged); discontinuity capturing would fix it.
"""
