"""structure layer (see cml_dluls/__init__.py): suspension, shock, actuator, ramp, disk.

Section numbers refer to ``docs/numerics.md``.

* :mod:`.suspension` -- reduced FE suspension: augmented Newmark-beta system with
  dimple/limiter and ramp multipliers, Rayleigh damping, static deflection under
  the gram load, initial state, impact/release conditions (section 9).
  Units: mm, mN, mN*mm, kg, s (the legacy mechanical system).
* :mod:`.suspension_params` -- its parameter and state records.
* :mod:`.shock` -- pulse shapes, the drive-frame angle, body forces (section 10).
* :mod:`.actuator` -- rotary actuator and spindle histories (sections 7.1, 7.2), SI.
* :mod:`.ramp` -- lift-tab ramp profile and the disk-ramp limiter (9.6, 11).
* :mod:`.linalg` -- the static solves and the Newmark block factorisation (9.4, 14).
* :mod:`.from_deck` -- parameter objects from a read ``Deck``.
"""
