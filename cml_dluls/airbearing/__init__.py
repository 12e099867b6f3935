"""airbearing layer (see cml_dluls/__init__.py).

* :mod:`.interface` -- the :class:`~.interface.AirBearing` seam used by the time loop;
* :mod:`.fv` -- the finite-volume Reynolds solver (legacy and Newton linear solvers);
* :mod:`.flow_factors` -- Poiseuille flow factors, iqpo 0-5 and the Fukui-Kaneko table;
* :mod:`.bearing` -- bearing numbers from disk speed, radius, skew and actuator motion;
* :mod:`.forces` -- air-bearing force, parts, centres and shear (``calc_ABS_force``);
* :mod:`.fe` -- the finite-element air bearing (transient and adaptive steady);
* :mod:`.cmlair` -- CML Air's steady problem and its attitude solve (``steady`` on a run.dat);
* :mod:`.steady_types` -- :class:`~.steady_types.SteadyState`, the result of every steady solve.
"""

