"""Numerical kernels shared by several physics layers (below geometry, beside units,
profiles and errors; imports none of the physics layers).

* :mod:`.gauss_jordan` -- the legacy Gauss-Jordan inverse with its signed pivot search,
  used by the static suspension solves (structure) and the impact solve (contact).
"""
