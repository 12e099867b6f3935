"""Reduced FE suspension: augmented Newmark-beta system with contact elements
(dimple, limiters) and the lift-tab/ramp multiplier.

Units: the legacy mechanical system (``docs/numerics.md`` §2.4):
**mm, mN, mN*mm, kg, s** for everything in this module (displacements,
forces, moments, ramp heights, contact gaps, preloads).  Slider attitude
values (zc, hx0, hy) are in units of the height scale h_m = 1e-8 m as in the
air-bearing code; :func:`slider_loads_from_forces` converts SI slider forces.

Sections of ``docs/numerics.md``: 9 (9.1 augmented system, 9.2 static
deflection, 9.3 initial state, 9.4 Newmark matrices, 9.5 one solve, 9.6 ramp,
9.7 impact/release conditions), 10 (body forces, via
:mod:`cml_dluls.structure.shock`), 12 (how the time loop calls it), 14
(Gauss-Jordan), 16 item 16; switches ``newmark_drops_acceleration``,
``fine_step_ffac_unscaled``, ``load_attitude_from_unsolved_dofs``.
Parameters and states: :mod:`.suspension_params`.

How the time loop uses it (section 12)::

    model = SuspensionModel(matrices, params, profile)   # static deflection (9.2)
    init = model.initial_state(InitialAttitude(...), vact=..., dact=...)   # susp_0 (9.3)
    state = init.state
    trial = model.solve(state, loads, vact=..., aact=..., dact=..., shock=(ax, ay, az))
    # ... coupling iterations call solve() again with new loads (state untouched) ...
    state, events = model.advance(state, trial)      # impact/release (9.7), commit
    # fine stepping: solve(..., fine=True) / advance() per sub-step

Legacy time semantics the caller reproduces (sections 7.2, 12; the legacy
unload case agrees step by step): t is accumulated (t += dt);
the solve at t = 0 (``solve(state, loads)`` with dt = dtorig) only gives the
initial attitude and is *not* committed (a_0 = 0); a coarse step passes the
actuator values of t_n (``dact, vact, aact`` before ``advance_actuator``)
and the shock at t_{n+1}; fine sub-steps call ``solve(..., fine=True)`` and
``advance`` per sub-step (dt = dtorig/dtfac), followed by the predictor
``solve(..., fine=True)`` whose result is not committed; after the last
sub-step the next coarse ``solve`` picks the coarse factors again.

Factorisations are cached per (step size, contact/ramp status): a status
change costs one small Schur-complement factorisation, a step none.

The multipliers: DOF ``n + k`` (k = 0..nocele-1) of contact element k and DOF
``n + nocele`` of the ramp hold ``f_fac`` times the contact force (mN,
positive = compression), f_fac = 10/dt^2 (section 9.1).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.linalg as sla

from ..errors import InputError
from ..profiles import NumericsProfile
from .linalg import BlockFactor, solve_static
from .ramp import TAB_CONTACT_TOL_MM, ramp_height, ramp_target_step
from .shock import gravity, suspension_body_accelerations
from .suspension_params import (InitialAttitude, InitialState, LulsMode, NewmarkParams,
                                SliderLoads, StaticDeflection, StatusEvent, SuspensionParams,
                                SuspensionState, TrialStep)

__all__ = ["slider_loads_from_forces", "NewmarkSolver", "SuspensionModel",
           "CONTACT_CLOSE_TOL_MM", "RELEASE_FORCE_MN"]

#: a contact element closes when its gap falls to -1e-8 mm (section 9.7).
CONTACT_CLOSE_TOL_MM = 1.0e-8
#: a multiplier releases when its force is below -1e-3 mN (u < -f_fac/1000).
RELEASE_FORCE_MN = 1.0e-3


def slider_loads_from_forces(*, f, xf, yf, xg, yg, xl, ske, fcr=0.0, fcont=0.0, fvdw=0.0,
                             felecst=0.0, txr=0.0, tyr=0.0, fsctx=0.0, fscty=0.0, tshear=0.0,
                             rshear=0.0, yfvdw=0.0, xfvdw=0.0, telecst=0.0, relecst=0.0,
                             fshear=0.0, zshear=0.0, tzr=0.0, frcoe=0.0) -> SliderLoads:
    """Section 9.5 step 1: SI slider forces (N, N*m) -> suspension loads.

    F_z = 1e3 (f + fcr + fcont + fvdw + felecst);
    M_pitch = -1e6 (f (xf - xg) L + txr + fsctx + tshear + yfvdw + telecst);
    M_roll = -1e6 (f (yf - yg) L + tyr + fscty - rshear - xfvdw + relecst);
    F_x = 1e3 (fshear + (fcr + fcont) mu_f) cos ske, F_y = same sin ske;
    M_yaw = 1e6 (zshear + tzr).  (xf, yf, xg, yg dimensionless, L = xl in m.)
    """
    import math
    sfor = (f + fcr + fcont + fvdw + felecst) * 1e3
    sptor = -((f * (xf - xg)) * xl + txr + fsctx + tshear + yfvdw + telecst) * 1e6
    srtor = -((f * (yf - yg)) * xl + tyr + fscty - rshear - xfvdw + relecst) * 1e6
    sxfor = (fshear + (fcr + fcont) * frcoe) * math.cos(ske) * 1e3
    syfor = (fshear + (fcr + fcont) * frcoe) * math.sin(ske) * 1e3
    sztor = (zshear + tzr) * 1e6
    return SliderLoads(fx=sxfor, fy=syfor, fz=sfor, m_roll=srtor, m_pitch=sptor, m_yaw=sztor)


# ----------------------------------------------------------------------------
# generic augmented Newmark integrator
# ----------------------------------------------------------------------------
class NewmarkSolver:
    """Newmark-beta for ``M a + (alpha_m M + alpha_k K) v + K u = F`` (section 9.4/9.5).

    ``mass`` is the N x N augmented mass (zero on multiplier rows); the
    stiffness K is passed per call (its structural block ``K[:n, :n]`` must be
    the same in every call; only the multiplier rows/columns may change).
    Effective matrix ``A = M (1 + alpha_m gamma dt) + K (beta dt^2 + alpha_k
    gamma dt)``; its structural block is factored once per dt.

    ``drops_acceleration`` (``profile.newmark_drops_acceleration``):
    the displacement update ``u_{n+1} = u_n + dt v_n + 1/2 [...] dt^2`` with
    the Fortran integer 1/2 = 0 (the bracket is still multiplied by 0, so a
    NaN there propagates as in the Fortran); False = textbook Newmark.
    """

    def __init__(self, mass: np.ndarray, n_struct: int, params: NewmarkParams,
                 drops_acceleration: bool):
        self.mass = np.asarray(mass, dtype=float)
        self.n = int(n_struct)
        self.p = params
        self.drops_acceleration = bool(drops_acceleration)
        self._a11: dict[float, tuple] = {}

    #: structural factorisations kept (one per step size; a variable-step run may use many)
    MAX_CACHED_STEPS = 32

    def effective_matrix(self, k: np.ndarray, dt: float) -> np.ndarray:
        p = self.p
        return self.mass * (1.0 + p.alpha_m * p.gamma * dt) + k * (p.beta * dt * dt
                                                                  + p.alpha_k * p.gamma * dt)

    def factor(self, k: np.ndarray, dt: float) -> BlockFactor:
        """Block factors of the effective matrix for stiffness k and step dt."""
        a = self.effective_matrix(k, dt)
        n = self.n
        lu = self._a11.get(dt)
        if lu is None:
            if len(self._a11) >= self.MAX_CACHED_STEPS:
                self._a11.clear()
            lu = sla.lu_factor(a[:n, :n])
            self._a11[dt] = lu
        return BlockFactor(a, n, lu)

    def predictor(self, u, v, a, dt):
        """u~ = u + dt v + 1/2 (1 - 2 beta) dt^2 a;  v~ = v + (1 - gamma) dt a."""
        p = self.p
        ut = u + v * dt + 0.5 * ((1.0 - 2.0 * p.beta) * a) * dt * dt
        vt = v + (1.0 - p.gamma) * a * dt
        return ut, vt

    def internal_force(self, k, ut, vt):
        """-K (u~ + alpha_k v~) - alpha_m M v~ (section 9.5 step 4)."""
        p = self.p
        return -(k @ (ut + p.alpha_k * vt)) - self.mass @ (p.alpha_m * vt)

    def update(self, u, v, a, a1, dt):
        """New displacement and velocity (section 9.5 step 6)."""
        p = self.p
        bracket = (1.0 - 2.0 * p.beta) * a + 2.0 * p.beta * a1
        half = 0.0 if self.drops_acceleration else 0.5
        u1 = u + v * dt + half * bracket * dt * dt
        v1 = v + ((1.0 - p.gamma) * a + p.gamma * a1) * dt
        return u1, v1

    def step(self, k, fac: BlockFactor, u, v, a, f_ext, dt):
        """One step from (u, v, a) with external load f_ext: returns (u1, v1, a1, F)."""
        ut, vt = self.predictor(u, v, a, dt)
        f = self.internal_force(k, ut, vt) + f_ext
        a1 = fac.solve(f)
        u1, v1 = self.update(u, v, a, a1, dt)
        return u1, v1, a1, f


# ----------------------------------------------------------------------------
# the model
# ----------------------------------------------------------------------------
class SuspensionModel:
    """The augmented suspension system of section 9 with both numerics profiles.

    ``matrices`` needs ``mass`` (n, n, kg), ``stiffness`` (n, n, mN/mm),
    ``coords`` (n, 3, mm) and ``dof_type`` (n,) (the
    ``cml_dluls.io.suspension_files.SuspensionMatrices`` fields).
    """

    def __init__(self, matrices, params: SuspensionParams, profile: NumericsProfile):
        self.params = params
        self.profile = profile
        m = np.asarray(matrices.mass, dtype=float)
        k = np.asarray(matrices.stiffness, dtype=float)
        self.coords = np.asarray(matrices.coords, dtype=float).reshape(-1, 3)
        self.dof_type = np.asarray(matrices.dof_type).astype(int).ravel()
        self._validate(m, k)
        n = m.shape[0]
        nc = len(params.elements)
        self.n, self.nc, self.N = n, nc, n + nc + 1
        self.i_ramp = n + nc
        self.ffac_coarse = 10.0 / params.dt / params.dt
        self.mass_aug = np.zeros((self.N, self.N))
        self.mass_aug[:n, :n] = m
        self.k_struct = k
        d = params.dofs
        # row-sum lumped masses (section 9.1)
        self.m_tab = float(m[d.tab, :].sum())
        self.m_up = np.array([m[e.upper, :].sum() for e in params.elements])
        self.m_down = np.array([m[e.lower, :].sum() for e in params.elements])
        gaps = []
        for e in params.elements:
            g = e.gap
            if g < -10.0:
                g = (-self.coords[e.upper, self.dof_type[e.upper] - 1]
                     + self.coords[e.lower, self.dof_type[e.lower] - 1])
            gaps.append(g)
        self.gaps = np.array(gaps, dtype=float)
        self.preloads = np.array([e.preload for e in params.elements], dtype=float)
        self.solver = NewmarkSolver(self.mass_aug, n, params.newmark,
                                    profile.newmark_drops_acceleration)
        self._factors: dict[tuple, BlockFactor] = {}
        self.static = self.static_deflection()

    # -------------------------------------------------------------- checks
    def _validate(self, m, k):
        p = self.params
        file = "dynluls.def"
        if m.ndim != 2 or m.shape[0] != m.shape[1] or k.shape != m.shape:
            raise InputError("susp_M.dat", None,
                             f"mass {m.shape} and stiffness {k.shape} must be equal square matrices",
                             field="i_suspsize")
        n = m.shape[0]
        if self.coords.shape[0] != n or self.dof_type.shape[0] != n:
            raise InputError("susp_cords.dat", None,
                             f"{self.coords.shape[0]} coordinate rows for {n} DOFs", field="i_suspsize")
        names = ("i_dofux", "i_dofuy", "i_dofuz", "i_dofrotx", "i_dofroty", "i_dofrotz", "i_doftab")
        vals = p.dofs.slider + (p.dofs.tab,)
        for nm, i in zip(names, vals):
            if not 0 <= i < n:
                raise InputError(file, None, f"{nm} = {i + 1} outside 1..{n}", field=nm)
        if len(set(p.dofs.slider)) != 6:
            raise InputError(file, None, "the six slider DOFs must be distinct", field="i_dofux")
        if len(p.elements) > 9:
            raise InputError(file, None, f"at most 9 contact elements, got {len(p.elements)}",
                             field="i_nocele")
        for kk, e in enumerate(p.elements):
            for nm, i in (("i_dofcu", e.upper), ("i_dofcd", e.lower)):
                if not 0 <= i < n:
                    raise InputError(file, None, f"contact element {kk + 1}: {nm} = {i + 1} outside 1..{n}",
                                     field=nm)
            if e.upper == e.lower:
                raise InputError(file, None, f"contact element {kk + 1}: upper and lower DOF are equal",
                                 field="i_dofcu")
            if e.gap < -10.0:
                for i in (e.upper, e.lower):
                    if not 1 <= self.dof_type[i] <= 3:
                        raise InputError("susp_cords.dat", None,
                                         f"contact element {kk + 1}: gap from coordinates needs a "
                                         f"translational DOF type, DOF {i + 1} has type {self.dof_type[i]}",
                                         field="type")
        if p.mode in (LulsMode.LOAD, LulsMode.UNLOAD) and p.ramp is None:
            raise InputError(file, None, "load/unload runs need a ramp profile (nrp >= 2)", field="nrp")
        if not (p.dt > 0.0 and p.fine_factor >= 1):
            raise InputError(file, None, "dt must be > 0 and i_dtfac >= 1", field="dt")
        if not np.all(np.isfinite(m)) or not np.all(np.isfinite(k)):
            raise InputError("susp_K.dat", None, "suspension matrices contain non-finite values",
                             field="K")

    # -------------------------------------------------------------- matrices
    def ffac_for(self, fine: bool) -> float:
        """Multiplier scale f_fac: 10/dtorig^2; for the fine step 10/dt_f^2
        unless ``profile.fine_step_ffac_unscaled``."""
        if fine and not self.profile.fine_step_ffac_unscaled:
            return 10.0 / self.params.fine_dt / self.params.fine_dt
        return self.ffac_coarse

    def step_size(self, fine: bool) -> float:
        return self.params.fine_dt if fine else self.params.dt

    def stiffness(self, closed, ramp_on: bool, ffac: float) -> np.ndarray:
        """Augmented N x N stiffness with the contact/ramp entries (section 9.1)."""
        n = self.n
        kk = np.zeros((self.N, self.N))
        kk[:n, :n] = self.k_struct
        inv = 1.0 / ffac
        for i, e in enumerate(self.params.elements):
            c = n + i
            if closed[i]:
                kk[c, e.upper] = kk[e.upper, c] = -inv
                kk[c, e.lower] = kk[e.lower, c] = inv
            else:
                kk[c, c] = inv
        r, tab = self.i_ramp, self.params.dofs.tab
        if ramp_on:
            kk[r, tab] = kk[tab, r] = -inv
        else:
            kk[r, r] = inv
        return kk

    def _factor(self, closed, ramp_on, fine, matrix_dt=None):
        """(augmented stiffness, block factors) for a status, cached: a status
        change costs one Schur-complement factorisation, a step none.  ``matrix_dt``:
        the effective matrix of that step size with the coarse f_fac (variable steps),
        instead of the deck's coarse / fine step."""
        if matrix_dt is None:
            key = (fine, tuple(bool(c) for c in closed), bool(ramp_on))
        else:
            key = (float(matrix_dt), tuple(bool(c) for c in closed), bool(ramp_on))
        hit = self._factors.get(key)
        if hit is None:
            if len(self._factors) > 64:
                self._factors.clear()
            if matrix_dt is None:
                kk = self.stiffness(closed, ramp_on, self.ffac_for(fine))
                hit = (kk, self.solver.factor(kk, self.step_size(fine)))
            else:
                kk = self.stiffness(closed, ramp_on, self.ffac_coarse)
                hit = (kk, self.solver.factor(kk, float(matrix_dt)))
            self._factors[key] = hit
        return hit

    # -------------------------------------------------------------- 9.2
    def static_deflection(self) -> StaticDeflection:
        """Static deflection under the gram load (section 9.2).

        System of size n + nocele: dimple (element 0) closed, limiters open,
        no preloads, no gap; RHS F(uz) = f0 * 9.81 * 1e3 mN (single-precision
        9.81 in the legacy).  Legacy: Gauss-Jordan inverse (section 14).
        """
        n, nc = self.n, self.nc
        closed = tuple(i == 0 for i in range(nc))
        kk = self.stiffness(closed, False, self.ffac_coarse)[:n + nc, :n + nc]
        f = np.zeros(n + nc)
        d = self.params.dofs
        gram = self.params.gram_load_kg * gravity(self.profile) * 1e3
        f[d.uz] = gram
        u = solve_static(kk, f, self.profile)
        return StaticDeflection(ztab0=float(u[d.tab]), zslider0=float(u[d.uz]),
                                pslider0=float(u[d.roty]), rslider0=float(u[d.rotx]),
                                xslider0=float(u[d.ux]), yslider0=float(u[d.uy]),
                                yawslider0=float(u[d.rotz]), u=u,
                                dimple_force=float(u[n] / self.ffac_coarse) if nc else 0.0,
                                gram_force=float(gram))

    # -------------------------------------------------------------- 9.3
    def static_system(self, *, vact: float = 0.0, aact: float = 0.0):
        """The static system of ``susp_0`` (section 9.3) with the deck's contact statuses
        and the ramp off: ``(closed, ffac, K, f)`` with K the (n + nocele) augmented
        stiffness and f the contact gaps (closed elements), the preloads and the actuator
        inertia ``M g`` for (vact, aact) (:func:`~.shock.suspension_body_accelerations`)."""
        p = self.params
        n, nc = self.n, self.nc
        closed = tuple(e.closed for e in p.elements)
        ffac = self.ffac_coarse
        kk = self.stiffness(closed, False, ffac)[:n + nc, :n + nc]
        f = np.zeros(n + nc)
        for i, e in enumerate(p.elements):
            if closed[i]:
                f[n + i] = self.gaps[i] / ffac
            f[e.upper] = f[e.upper] - e.preload
            f[e.lower] = f[e.lower] + e.preload
        g = suspension_body_accelerations(self.dof_type, self.coords, vact, aact)
        f[:n] = f[:n] + self.mass_aug[:n, :n] @ g
        return closed, ffac, kk, f

    def initial_state(self, att: InitialAttitude, *, vact: float = 0.0, aact: float = 0.0,
                      dact: float = 0.0) -> InitialState:
        """``susp_0`` (section 9.3): consistent initial suspension configuration.

        Shock / unload: the six slider DOFs are prescribed from the attitude
        (plus the static offsets), load: the tab DOF at the ramp height for
        ``dact`` (InputError when the tab is off the table).  The rest is
        solved statically with the initial contact statuses, contact gaps,
        preloads and the actuator inertia ``M g`` (g = vact^2 x for type 1,
        aact x for type 2, aact for type 6).  The prescribed DOFs are
        eliminated by their own indices; the legacy eliminates index
        ``i_dofux`` six times, which is the same when the slider DOFs are
        consecutive ux..rotz (section 16 item 16; other numberings give garbage
        in the legacy and the intended result here).
        """
        p, s = self.params, self.static
        d = p.dofs
        n, nc = self.n, self.nc
        hm, xl = p.height_scale, p.slider_length
        closed, ffac, kk, f = self.static_system(vact=vact, aact=aact)
        if p.mode == LulsMode.LOAD:
            p.ramp.check_initial_on_ramp(dact)
            presc_idx = [d.tab]
            presc_val = [ramp_height(p.ramp, dact, s.ztab0, held=0.0)]
        else:
            presc_idx = list(d.slider)
            presc_val = [att.xdisp + s.xslider0,
                         att.ydisp + s.yslider0,
                         att.zc * 1e3 * hm + s.zslider0,
                         -att.hy * hm / xl + s.rslider0 - p.roll_static,
                         -att.hx0 * hm / xl + s.pslider0 - p.pitch_static,
                         att.zang + s.yawslider0]
        free = np.array([i for i in range(n + nc) if i not in set(presc_idx)], dtype=int)
        rhs = f[free].copy()
        for i, val in zip(presc_idx, presc_val):
            rhs = rhs - kk[free, i] * val
        sol = solve_static(kk[np.ix_(free, free)], rhs, self.profile)
        u = np.zeros(self.N)
        u[free] = sol
        u[presc_idx] = presc_val
        if p.mode == LulsMode.LOAD and self.profile.load_attitude_from_unsolved_dofs:
            u_att = np.zeros(n + nc)   # section 13: slider DOFs still zero when zc is formed
        else:
            u_att = u
        zc = (u_att[d.uz] - s.zslider0) * 1e-3 / hm
        hx0 = -(u_att[d.roty] - s.pslider0 + p.pitch_static) * xl / hm
        hy = -(u_att[d.rotx] - s.rslider0 + p.roll_static) * xl / hm
        if p.mode == LulsMode.UNLOAD:
            ramp_on, ramp_u = False, s.ztab0 + float(p.ramp.z[0])
        elif p.mode == LulsMode.LOAD:
            ramp_on, ramp_u = True, float(u[d.tab])
        else:
            ramp_on, ramp_u = False, 0.0
        z = np.zeros(self.N)
        st = SuspensionState(u=u, v=z.copy(), a=z.copy(), closed=closed, ramp_on=ramp_on,
                             ramp_u=ramp_u, ramp_v=0.0, ramp_a=0.0, ffac=ffac)
        return InitialState(st, zc=float(zc), hx0=float(hx0), hy=float(hy))

    # -------------------------------------------------------------- 9.5
    def _rescaled(self, st: SuspensionState, ffac: float) -> SuspensionState:
        if st.ffac == ffac:
            return st
        r = ffac / st.ffac
        u, v, a = st.u.copy(), st.v.copy(), st.a.copy()
        u[self.n:] *= r
        v[self.n:] *= r
        a[self.n:] *= r
        return replace(st, u=u, v=v, a=a, ffac=ffac)

    def solve(self, state: SuspensionState, loads: SliderLoads, *, vact: float = 0.0,
              aact: float = 0.0, dact: float = 0.0, shock=(0.0, 0.0, 0.0), fine: bool = False,
              dt: float | None = None, matrix_dt: float | None = None) -> TrialStep:
        """One suspension solve (``solve_susp``, section 9.5); state is not changed.

        ``shock`` = (a_x, a_y, a_z) mm/s^2 from
        :func:`~cml_dluls.structure.shock.suspension_shock_components`;
        ``dact, vact, aact`` the actuator values the step uses (time t_n in the
        legacy, section 7.2).  ``fine`` selects the fine-step matrix
        (dtorig/dtfac); ``dt`` the step size used in the predictor/update
        (default: the matrix step; the legacy uses the current dt, = dtorig at
        t = 0).  ``matrix_dt``: a step of that size with its own effective matrix and the
        coarse f_fac (the variable-step loop; ``fine`` and ``dt`` are then ignored).
        """
        p = self.params
        if matrix_dt is not None:
            dts = float(matrix_dt)
            ffac = self.ffac_coarse
        else:
            dts = self.step_size(fine) if dt is None else float(dt)
            ffac = self.ffac_for(fine)
        st = self._rescaled(state, ffac)
        kk, fac = self._factor(st.closed, st.ramp_on, fine, matrix_dt)
        n, d = self.n, p.dofs
        if p.mode in (LulsMode.LOAD, LulsMode.UNLOAD):
            dt_prev = None if self.profile.ramp_backward_difference or st.ramp_dt is None \
                else st.ramp_dt
            ru, rv, ra = ramp_target_step(p.ramp, dact, self.static.ztab0, st.ramp_u, st.ramp_v, dts,
                                          dt_prev)
        else:
            ru, rv, ra = st.ramp_u, st.ramp_v, st.ramp_a
        ut, vt = self.solver.predictor(st.u, st.v, st.a, dts)
        f = self.solver.internal_force(kk, ut, vt)
        for i, e in enumerate(p.elements):
            if st.closed[i]:
                f[n + i] = f[n + i] + self.gaps[i] / ffac
            f[e.upper] = f[e.upper] - e.preload
            f[e.lower] = f[e.lower] + e.preload
        ax, ay, az = shock
        g = suspension_body_accelerations(self.dof_type, self.coords, vact, aact, ax, ay, az)
        f[:n] = f[:n] + self.mass_aug[:n, :n] @ g
        if st.ramp_on:
            r = self.i_ramp
            f[r] = f[r] - ru / ffac - p.newmark.alpha_k * rv / ffac
        f[d.ux] += loads.fx
        f[d.uy] += loads.fy
        f[d.uz] += loads.fz
        f[d.rotx] += loads.m_roll
        f[d.roty] += loads.m_pitch
        f[d.rotz] += loads.m_yaw
        a1 = fac.solve(f)
        u1, v1 = self.solver.update(st.u, st.v, st.a, a1, dts)
        s = self.static
        hm, xl = p.height_scale, p.slider_length
        return TrialStep(u=u1, v=v1, a=a1, ramp_u=float(ru), ramp_v=float(rv), ramp_a=float(ra),
                         dt=dts, ffac=ffac, fine=fine, fldz=float(f[d.uz]), zang=float(u1[d.rotz]),
                         zc_susp=float((u1[d.uz] - s.zslider0) * 1e-3 / hm),
                         hx0_susp=float(-(u1[d.roty] - s.pslider0 + p.pitch_static) * xl / hm),
                         hy_susp=float(-(u1[d.rotx] - s.rslider0 + p.roll_static) * xl / hm),
                         rhs=f)

    # -------------------------------------------------------------- 9.7
    def advance(self, state: SuspensionState, trial: TrialStep
                ) -> tuple[SuspensionState, list[StatusEvent]]:
        """Impact/release conditions and commit (``advance_susp``, section 9.7).

        Ramp (load/unload runs only): off -> on when ``u_tab - u_r <= -1e-6``:
        v_tab <- previous ramp velocity, multiplier -= m_tab (a_tab - previous
        ramp acceleration), a_tab <- previous ramp acceleration; on -> off when
        the multiplier < -f_fac/1000: v_tab += dt u_r,n / (2 m_tab) / f_fac
        (multiplier of the previous step), a_tab -= u_r,n+1 / m_tab / f_fac,
        multiplier = 0.  Element k: open -> closed when ``u_cu - u_cd <=
        -gap - 1e-8``: multiplier -= m_d m_u / (m_d + m_u) (a_cu - a_cd);
        closed -> open when the multiplier < -f_fac/1000: multiplier = 0.
        These are the coded (Hughes et al. style) velocity/acceleration
        corrections, used in both profiles.  The new statuses take effect at the
        next :meth:`solve`.
        """
        p = self.params
        d = p.dofs
        ffac = trial.ffac
        prev = self._rescaled(state, ffac)
        u1, v1, a1 = trial.u.copy(), trial.v.copy(), trial.a.copy()
        closed = list(prev.closed)
        ramp_on = prev.ramp_on
        events: list[StatusEvent] = []
        thr = -ffac / 1.0e3
        r = self.i_ramp
        if p.mode in (LulsMode.LOAD, LulsMode.UNLOAD):
            if not ramp_on:
                if u1[d.tab] - trial.ramp_u <= -TAB_CONTACT_TOL_MM:
                    v1[d.tab] = prev.ramp_v
                    u1[r] = u1[r] - self.m_tab * (a1[d.tab] - prev.ramp_a)
                    a1[d.tab] = prev.ramp_a
                    ramp_on = True
                    events.append(StatusEvent("ramp", -1, True))
            else:
                if u1[r] < thr:
                    v1[d.tab] = v1[d.tab] + trial.dt * prev.u[r] / (2.0 * self.m_tab) / ffac
                    a1[d.tab] = a1[d.tab] - u1[r] / self.m_tab / ffac
                    u1[r] = 0.0
                    ramp_on = False
                    events.append(StatusEvent("ramp", -1, False))
        for k, e in enumerate(p.elements):
            c = self.n + k
            if not closed[k]:
                if u1[e.upper] - u1[e.lower] <= (-self.gaps[k] - CONTACT_CLOSE_TOL_MM):
                    md, mu = self.m_down[k], self.m_up[k]
                    u1[c] = u1[c] - md * mu / (md + mu) * (a1[e.upper] - a1[e.lower])
                    closed[k] = True
                    events.append(StatusEvent("contact", k, True))
            else:
                if u1[c] < thr:
                    u1[c] = 0.0
                    closed[k] = False
                    events.append(StatusEvent("contact", k, False))
        new = SuspensionState(u=u1, v=v1, a=a1, closed=tuple(closed), ramp_on=ramp_on,
                              ramp_u=trial.ramp_u, ramp_v=trial.ramp_v, ramp_a=trial.ramp_a,
                              ffac=ffac, ramp_dt=trial.dt)
        return new, events

    # -------------------------------------------------------------- outputs
    def contact_gaps(self, st: SuspensionState) -> np.ndarray:
        """u_cu - u_cd + gap per element (mm), as in cestatii.dat."""
        e = self.params.elements
        return np.array([st.u[x.upper] - st.u[x.lower] + self.gaps[k] for k, x in enumerate(e)])

    def contact_forces(self, st: SuspensionState) -> np.ndarray:
        """Contact forces (mN) = multiplier / f_fac, 0 when negative (cestatii.dat)."""
        mult = st.u[self.n:self.n + self.nc]
        return np.where(mult < 0.0, 0.0, mult / st.ffac)

    def ramp_force(self, st: SuspensionState) -> float:
        """Tab-ramp force (mN), 0 when the multiplier is negative (lultab.dat)."""
        x = st.u[self.i_ramp]
        return 0.0 if x < 0 else float(x / st.ffac)

    def slider_displacements(self, st: SuspensionState) -> np.ndarray:
        """slider.dat columns 3-8: the six slider DOFs minus the static offsets."""
        s, d = self.static, self.params.dofs
        u = st.u
        return np.array([u[d.ux] - s.xslider0, u[d.uy] - s.yslider0, u[d.uz] - s.zslider0,
                         u[d.rotx] - s.rslider0, u[d.roty] - s.pslider0, u[d.rotz] - s.yawslider0])

    def tab_displacement(self, st: SuspensionState) -> float:
        """lultab.dat column 3: u_tab - ztab0."""
        return float(st.u[self.params.dofs.tab] - self.static.ztab0)

    def beam_displacements(self, st: SuspensionState) -> np.ndarray:
        """beam.dat columns 2-5 (raw DOF values, no offsets)."""
        if self.params.output_dofs is None:
            return np.zeros(4)
        return st.u[list(self.params.output_dofs)].copy()
