"""Numerics profiles: ``corrected`` (default), ``legacy`` and ``oracle-corrected``.

Every place where the public legacy Fortran's numbers differ from the methods
as the dissertation describes them is ONE named switch here (a field of
:class:`NumericsProfile`, ``True`` = reproduce the legacy behaviour).  Physics
code receives the profile object and asks for the switch by name; nothing
else decides legacy-versus-corrected.  Each switch is described in
``docs/numerics.md`` under its exact name (the defect list of section 16).

``legacy`` reproduces the crash-fixed legacy build (its pivot-angle, impact
and out-of-bounds fixes are part of the switches' legacy behaviour): it has
every switch on.  ``corrected`` has every switch off.  A user may start from
either and flip single switches
(``NumericsProfile.from_name("legacy").with_(newmark_drops_acceleration=False)``),
which is how the legacy numerics with only the textbook Newmark update are
reproduced: see :data:`ORACLE_CORRECTED`.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class NumericsProfile:
    name: str = "corrected"
    #: the Newmark displacement update multiplies its dt^2/2 term by the integer 1/2 = 0
    newmark_drops_acceleration: bool = False
    #: the actuator pivot angle is 0 when the disk-centre distance is 0 (shock read in the suspension frame)
    pivot_angle_zero_without_disk: bool = False
    #: the coupling iteration converges on relative changes of zc, hx0, hy (a NaN counts as converged)
    coupling_relative_convergence: bool = False
    #: the contact force factor f_fac = 10/dt^2 is not rescaled for the fine sub-steps
    fine_step_ffac_unscaled: bool = False
    #: the elastic-plastic asperity model's Romberg routine never assigns its output
    elastic_plastic_qromb_defect: bool = False
    #: the GW local spacing is scaled by h_m/sigma twice where the face height is the minimum
    gw_double_scaling: bool = False
    #: the impact model accumulates its compliance matrix, uses a one-sided stencil and mixed-unit moments
    impact_model_defects: bool = False
    #: the electrostatic force (N) is added to the negative air-bearing force (kgf)
    electrostatic_in_negative_force: bool = False
    #: the intermolecular force takes moments about the wrong points, one h^3 term and a lagged spacing
    imf_defects: bool = False
    #: the shear uses a hard-coded mu = 1.85e-5, U = omega*ra and (y - 0.5)
    shear_hardcoded: bool = False
    #: the boundary nodes never receive the disk floor or the slider roughness
    boundary_nodes_without_floor: bool = False
    #: the slider roughness is not recomputed after adaptive re-gridding
    roughness_not_regridded: bool = False
    #: the ramp height and bearing numbers lag one step; the actuator velocity uses the reference skew
    actuator_lags: bool = False
    #: the user shock table's pivot index starts before the first row (the table is m/s^2 in both profiles)
    user_shock_defects: bool = False
    #: the decaying sine decays with the absolute t instead of t - T_start
    decaying_sine_absolute_time: bool = False
    #: the fixed-disk model's shock ignores the direction and the air-bearing force is not applied to the disk
    disk_model_defects: bool = False
    #: susp_0 for loading forms the initial zc/hx0/hy from the slider DOFs before they are solved (zero)
    load_attitude_from_unsolved_dofs: bool = False
    #: the Gauss-Jordan pivot search keeps the signed value of the running largest element
    gauss_jordan_signed_pivot: bool = False
    #: the Reynolds iteration clips negative pressures to 0.05, only in the sweep after the V-cycle
    reynolds_clip_post_multigrid: bool = False
    #: the exponential scheme divides 0/0 (NaN) at Peclet number 0 instead of taking the limit A = 1
    exponential_scheme_pe0_nan: bool = False
    #: the Reynolds tridiagonal work arrays sized by nx serve the y lines, so the solver refuses ny > nx
    reynolds_ny_le_nx: bool = False
    #: the Reynolds equation is solved by the ADI/multigrid iteration to O(akmax), not by Newton to round-off
    reynolds_legacy_iteration: bool = False
    #: the old grid (x.dat/y.dat) sizes are not checked and the last point is overwritten by a midpoint
    oldgrid_midpoint_quirk: bool = False
    #: the adaptive taper loop does not count a round with taper index < nx/12 (it may not end)
    adaptive_taper_round_quirk: bool = False
    #: the colinear-vertex scan starts at the third vertex
    colinear_scan_quirk: bool = False
    #: the taper height ht is read but never applied
    taper_height_ignored: bool = False
    #: the track profile adds dfinit (m) to the nondimensional track coordinate without dividing by xl
    track_dfinit_unnormalised: bool = False
    #: the constants the Fortran writes as single-precision literals (9.81, pi, ...) keep float32 values
    single_precision_literals: bool = False
    #: the coupling iteration of a coarse step is the fixed point, not Newton with the algorithmic stiffness
    coupling_fixed_point: bool = False
    #: the ramp target's acceleration divides its velocity change by the current step only
    ramp_backward_difference: bool = False

    # ------------------------------------------------------------------
    @classmethod
    def from_name(cls, name: str) -> "NumericsProfile":
        if name == "corrected":
            return CORRECTED
        if name == "legacy":
            return LEGACY
        if name == "oracle-corrected":
            return ORACLE_CORRECTED
        raise ValueError(f"unknown numerics profile {name!r} (corrected, legacy)")

    def with_(self, **changes) -> "NumericsProfile":
        return replace(self, **changes)

    @classmethod
    def switch_names(cls) -> list[str]:
        return [f.name for f in fields(cls) if f.name != "name"]

    def with_switches(self, items) -> "NumericsProfile":
        """This profile with single switches flipped: each item is ``NAME=legacy`` (reproduce
        the legacy behaviour) or ``NAME=fixed`` (also ``on``/``off``, ``true``/``false``).
        The result is named ``<name>+NAME=value,...``.  A bad item raises ValueError naming it.
        """
        if not items:
            return self
        values = {"legacy": True, "on": True, "true": True,
                  "fixed": False, "off": False, "false": False}
        names = self.switch_names()
        changes = {}
        for item in items:
            name, sep, value = str(item).partition("=")
            name, value = name.strip(), value.strip().lower()
            if not sep or name not in names or value not in values:
                raise ValueError(
                    f"bad numerics switch {item!r}: expected NAME=legacy or NAME=fixed with NAME "
                    f"one of: {', '.join(names)}")
            changes[name] = values[value]
        label = ",".join(f"{k}={'legacy' if v else 'fixed'}" for k, v in changes.items())
        return replace(self, name=f"{self.name}+{label}", **changes)

    def differences(self, other: "NumericsProfile") -> list[str]:
        return [n for n in self.switch_names() if getattr(self, n) != getattr(other, n)]


CORRECTED = NumericsProfile()
LEGACY = NumericsProfile(name="legacy", **{n: True for n in NumericsProfile.switch_names()})
#: The legacy numerics with only the textbook Newmark displacement update.
ORACLE_CORRECTED = LEGACY.with_(name="oracle-corrected", newmark_drops_acceleration=False)
