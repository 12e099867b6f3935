"""Finite-volume (Patankar) solver of the generalised Reynolds equation (docs/numerics.md §6).

* :mod:`.discretisation` -- coefficients of every ``idisc`` scheme, two-height faces,
  squeeze term, the legacy residual norm;
* :mod:`.solver_legacy` -- the legacy Picard / ADI + block correction / additive-correction
  multigrid iteration with its counts and stopping rules;
* :mod:`.solver_newton` -- Newton + SuperLU on the same discrete equations (fast default);
* :mod:`.reynolds` -- steady and transient entry points on plain arrays
  (:class:`~.reynolds.ReynoldsSolver`, :class:`~.reynolds.Clearance`,
  :class:`~.reynolds.ReynoldsSettings`);
* :mod:`.clearance` -- attitude + recesses (+ floor) -> clearances (``gethx``, ``get_toth``);
* :mod:`.bearing_fv` -- :class:`~.bearing_fv.FVAirBearing`, the
  :class:`~cml_dluls.airbearing.interface.AirBearing` implementation.
"""
