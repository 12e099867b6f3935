"""Write the input files of example1 ... example4 (project-designed, not copied from anywhere).

    python tools/make_examples.py            # all examples
    python tools/make_examples.py example1   # one

The sliders are the project's own designs for a 1-inch drive, all on the outline of the
"CD-F1" femto slider (0.85 x 0.70 x 0.23 mm, base recess 1.5 um): the two-rail step slider
CD-R2 (about 59 nm at 5400 rpm) for the load/unload examples 1 and 2, the 6-nm slider CD-S6
(3600 rpm) for the shock and vibration examples 3 and 4.  The suspension comes from
``cml-dluls hga`` (the project's HGA model builder).
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cml_dluls.io.rail import Rail, RailPolygon, write_rail

ROOT = Path(__file__).resolve().parents[1]
UM = 1e-6
MM = 1e-3


def _m(v_mm):
    """mm -> m, rounded so the file shows the design value (0.14 mm -> 0.00014)."""
    return round(v_mm * MM, 12)


def _box(x0, x1, y0, y1, recess):
    """Rectangular step rail, vertices counter-clockwise, vertical walls (mm, m)."""
    xs = [_m(x0), _m(x1), _m(x1), _m(x0)]
    ys = [_m(y0), _m(y0), _m(y1), _m(y1)]
    return RailPolygon(x=xs, y=ys, wall=[0, 0, 0, 0], kind=1, recess=[recess])


def _poly(pts_mm, recess):
    return RailPolygon(x=[_m(p[0]) for p in pts_mm], y=[_m(p[1]) for p in pts_mm],
                       wall=[0] * len(pts_mm), kind=1, recess=[recess])


def cd_f1_slider() -> Rail:
    """The example slider (later rails lie on top of earlier ones)."""
    step = 0.18 * UM          # shallow step depth
    rails = [
        # leading-edge step pad, U-shaped so that a sub-ambient pocket forms behind it
        _poly([(0.000, 0.040), (0.140, 0.040), (0.140, 0.120), (0.060, 0.120),
               (0.060, 0.580), (0.140, 0.580), (0.140, 0.660), (0.000, 0.660)], step),
        # side rails (shallow step) running back along both edges
        _box(0.060, 0.560, 0.040, 0.110, step),
        _box(0.060, 0.560, 0.590, 0.660, step),
        # centre trailing step pad
        _box(0.640, 0.845, 0.260, 0.440, step),
        # front ABS pads (zero recess) on the leading-edge step
        _box(0.020, 0.120, 0.060, 0.250, 0.0),
        _box(0.020, 0.120, 0.450, 0.640, 0.0),
        # trailing ABS pad with the read/write element
        _box(0.700, 0.835, 0.290, 0.410, 0.0),
    ]
    return Rail(title="CML Version 7.0  RAIL.DAT  4.26",
                subtitle="REPORT BUGS TO INFO@CML.ME.BERKELEY.EDU",
                length=0.85 * MM, width=0.70 * MM, thickness=0.23 * MM,
                rails=rails, walls=[], taper_length=0.0, taper_angle=0.0,
                base_recess=1.5 * UM, crown=10e-9, camber=3e-9, twist=0.0,
                poi_x=[0.830 * MM, 0.830 * MM, 0.100 * MM, 0.100 * MM],
                poi_y=[0.350 * MM, 0.300 * MM, 0.150 * MM, 0.550 * MM])


# ----------------------------------------------------------------------- decks
#: Rayleigh damping ``C = alpha M + beta K`` of the example decks, (alpha (1/s), beta (s)):
#: 2 % (``HgaParameters.damping_ratio``) at the hga model's first mode (320.137 Hz) and at
#: ``damping_f2`` (5 kHz), to the digits the decks print.  Fixed numbers, not the ones
#: ``deck_values`` gives: that first mode comes from a dense generalized eigen-solve of the
#: unreduced model, whose eigenvalues spread over 9e11, so its lowest one carries a relative
#: error of about 1e-4 that differs with the BLAS build and its thread count.  These lie
#: within 3.1e-5 of the damping at the accurate first mode (:func:`first_frequency`), which
#: ``tests/test_examples.py`` checks.
EXAMPLE_RAYLEIGH = (75.615261, 1.196625e-06)


def first_frequency(fe) -> float:
    """Lowest natural frequency (Hz) of the unreduced hga model ``fe`` (an ``FEModel``),
    accurate to about 1e-9: the largest eigenvalue of the inverted pencil
    ``M x = (1/w^2) K x``, whose error is set by the conditioning of M (2e7), not by the
    spread of the eigenvalues."""
    import scipy.linalg
    n = fe.k.shape[0]
    mu = scipy.linalg.eigh(fe.m, fe.k, eigvals_only=True, subset_by_index=(n - 1, n - 1))[0]
    return float(np.sqrt(1.0 / mu) / (2 * np.pi))


def base_deck(hga_values: dict, *, tf: float, dt: float = 1e-7) -> "Deck":
    """A v5.1 deck for the CD-F1 slider on the hga suspension, flying at r = 12 mm."""
    from cml_dluls.io.deck import ContactElement, Deck, RampPoint

    d = Deck()
    s = cd_f1_slider()
    p = d.problem
    p.xl, p.yl = s.length, round(s.width / s.length, 7)
    p.xg, p.yg, p.zg = 0.5, 0.0, round(s.thickness / s.length, 7)
    p.f0 = hga_values["gram_load_kg"]
    p.xf0, p.yf0 = p.xg, p.yg
    p.halt, p.rpm, p.dt, p.tf = 0.0, 5400.0, dt, tf     # a 1-inch drive spins slowly
    p.ra = 12.0e-3
    a = d.actuator
    a.iact, a.xact, a.dact, a.vact, a.skeID = 0, hga_values["xact_m"], 0.0, 0.0, 2.0
    i = d.initial
    i.hm, i.hp, i.hsID = 12e-9, 150e-6, 0.0
    sol = d.solution
    sol.iqpo, sol.akmax, sol.emax, sol.idisc = 5, 1e-6, 1e-4, 1
    g = d.grid
    g.iadapt, g.ioldgrid, g.nx, g.ny = 1, 0, 66, 66
    sm = d.suspension
    sm.i_suspsize = hga_values["suspsize"]
    sm.i_dtfac = 10
    sm.cp00, sm.cr00 = hga_values["pitch_static_rad"], hga_values["roll_static_rad"]
    sm.i_dofux, sm.i_dofuy, sm.i_dofuz = (hga_values[k] for k in ("dof_ux", "dof_uy", "dof_uz"))
    sm.i_dofrotx, sm.i_dofroty, sm.i_dofrotz = (hga_values[k] for k in ("dof_rotx", "dof_roty", "dof_rotz"))
    sm.i_doftab = hga_values["dof_tab"]
    sm.elements = [ContactElement(dofcu=c["cu"], dofcd=c["cd"], constat=c["status"],
                                  gap=c["gap_mm"], preload=c["preload_mN"])
                   for c in hga_values["contacts"]]
    sm.susp_nb_1 = hga_values["newmark_beta"]
    sm.susp_nb_2 = hga_values["newmark_gamma"] / 2
    sm.susp_M_damp, sm.susp_K_damp = EXAMPLE_RAYLEIGH
    # a flat ramp far below the tab: unused unless a load/unload run says so
    d.ramp.points = [RampPoint(theta=0.0, z=-0.5), RampPoint(theta=1.0, z=-0.5)]
    return d


def ramp_profile(z_start_mm: float, rise_mm_per_rad: float, start_rad: float):
    """Tab height against -dact: flat until ``start_rad``, then a linear rise (lift)."""
    from cml_dluls.io.deck import RampPoint
    top = z_start_mm + rise_mm_per_rad * 0.02
    return [RampPoint(theta=-1.0, z=z_start_mm), RampPoint(theta=start_rad, z=z_start_mm),
            RampPoint(theta=start_rad + 0.02, z=round(top, 6)), RampPoint(theta=1.0, z=round(top, 6))]


#: simulated times of the load / unload examples (s): a fraction of a millisecond, so that
#: each runs in a few minutes (the ramps are steeper than a drive's, see the READMEs)
LOAD_TF = 0.6e-3
UNLOAD_TF = 0.45e-3
#: their time step (s): 0.2 us, still 600 steps per slider transit (0.85 mm at 6.8 m/s)
LUL_DT = 2.0e-7
#: pitch static angle of the load example (rad), see example1
LOAD_PITCH_STATIC = 6.0e-3


def lul_deck(hga_values: dict, *, tf: float) -> "Deck":
    """Deck of the load/unload examples: CD-R2 (CD-F1 has no flying state at 6.8 m/s, see
    :func:`cd_r2_slider`), an impact model for the case of contact (E = 110 GPa, yield
    8 GPa, as the shock examples), dt = 0.2 us."""
    d = base_deck(hga_values, tf=tf, dt=LUL_DT)
    d.contact.eyoung, d.contact.ydst = 1.1e11, 8.0e9
    return d


def example_decks(hga_values):
    """The four example decks: 1 load at 8 rad/s, 2 unload at 4 rad/s, 3/4 shocks."""
    decks = {}
    # example1: loading -- the tab starts on the ramp, the actuator turns inwards at 8 rad/s.
    # The hga model is built flat: with the tab held at ztab0 + 0.104 mm the slider just
    # touches the disk, and the gram load builds up as the tab goes down from there to ztab0
    # (where it leaves the ramp; the ramp bottoms out 30 um lower).  Start: tab at ztab0 +
    # 0.11 mm (-dact = 2.8 mrad on a 50 mm/rad ramp, 0.4 m/s at the tab), the slider about
    # 3.4 um above the disk.  The pitch static angle is raised to 6 mrad so that the slider
    # meets the disk nose-up (about 2 mrad) instead of leading edge first (with the hga's
    # 2.5 mrad it comes down 1.2 mrad nose-down).
    d = lul_deck(hga_values, tf=LOAD_TF)
    d.luls.luls_opt = 1
    d.actuator.iact, d.actuator.vact, d.actuator.dact = 1, 8.0, -2.8e-3
    d.ramp.points = ramp_profile(-0.03, 50.0, 0.0)
    d.initial.hm, d.initial.hp = 4.0e-6, 2.0e-3
    d.suspension.cp00 = LOAD_PITCH_STATIC
    decks["example1"] = d
    # example2: unloading -- flying at CD-R2's steady attitude, the
    # actuator turns outwards at 4 rad/s onto the ramp: the ramp is 5 um below the flying
    # tab up to -dact = 0.2 mrad, then rises by 100 mm/rad (0.4 m/s of lift at the tab); the
    # tab meets it after about 60 us, the slider leaves the disk when the tab is about
    # 0.1 mm up.
    d = lul_deck(hga_values, tf=UNLOAD_TF)
    d.luls.luls_opt = 2
    d.actuator.iact, d.actuator.vact = 1, -4.0
    d.ramp.points = ramp_profile(-0.005, 100.0, 2.0e-4)
    # start: CD-R2's steady attitude rounded (58 nm, 60 urad); the steady solve of this deck
    # adapts its grid at this attitude and converges from it (`cml-dluls steady example2`)
    d.initial.hm, d.initial.hp = 58e-9, 60e-6
    decks["example2"] = d
    # example3: 125 G, 0.2 ms half-sine operational shock with the built-in disk
    d = shock_deck(hga_values, tf=SHOCK_TF)
    d.shock.shk_mod, d.shock.T_st, d.shock.T_sh, d.shock.acc_amp = 1, SHOCK_START, 0.2e-3, 125.0
    decks["example3"] = d
    # example4: 10 G sinusoidal vibration at 2 kHz (shmod 3: period 2 T_sh = 0.5 ms)
    d = shock_deck(hga_values, tf=VIBRATION_TF)
    d.shock.shk_mod, d.shock.T_st, d.shock.T_sh, d.shock.acc_amp = 3, SHOCK_START, 0.25e-3, 10.0
    decks["example4"] = d
    return decks


# ------------------------------------------------------------- shock examples (3, 4)
#: simulated times of the shock / vibration examples (s)
SHOCK_TF = 0.7e-3
VIBRATION_TF = 1.0e-3
#: the shock / vibration starts after the 0.1 ms in which the start-up transient has
#: decayed (the first suspension solve is not in equilibrium with the deck's attitude: the
#: slider drops onto the disk within 1 us, bounces and settles back to within 3 nm of its
#: steady fly height)
SHOCK_START = 0.1e-3
#: disk speed of the shock examples (rpm): the 1-inch drive of the dissertation's Table 6.2
#: (4.5 m/s at r = 12 mm)
SHOCK_RPM = 3600.0
#: their time step (s): 0.2 us, 22 steps per period of CD-S6's stiffest air-bearing mode
#: (pitch-heave, 229 kHz; roll 90 kHz, heave-pitch 110 kHz, from the steady solve's 3 x 3
#: stiffness and the slider mass), which a contact excites
SHOCK_DT = 2.0e-7
#: their air-bearing grid (nx = ny): 98 x 98.  A time step costs 2.3 times as much CPU on
#: 130 x 130 (0.23 s against 0.10 s, measured side by side); the steady fly height differs by
#: 0.14 nm (6.23 / 6.37 nm, minimum clearance 3.29 / 3.43 nm), small against the shock's
#: fly-height excursions
SHOCK_GRID = 98


def cd_r2_slider() -> Rail:
    """The load/unload examples' slider "CD-R2": CD-F1's outline (0.85 x 0.70 x 0.23 mm,
    crown, camber, base recess 1.5 um) with two 0.15 mm side rails, each with a 0.1 mm
    leading-edge step of 0.18 um: a positive-pressure bearing.

    Decision: CD-F1's closed sub-ambient pocket pulls it onto the disk at a 1-inch drive's
    6.8 m/s (net air force -10 mN at 12 nm, none positive between 5 and 60 nm), so it has
    no flying state to load onto or unload from.  CD-R2 flies at 59 nm, 60 urad pitch on
    the hga suspension at r = 12 mm, 5400 rpm (``cml-dluls steady example2``).
    """
    s = cd_f1_slider()
    step = 0.18 * UM
    s.rails = [_box(0.000, 0.100, 0.030, 0.180, step), _box(0.000, 0.100, 0.520, 0.670, step),
               _box(0.100, 0.850, 0.030, 0.180, 0.0), _box(0.100, 0.850, 0.520, 0.670, 0.0)]
    # points of interest on the rails: trailing and leading ends of both rails
    s.poi_x = [0.830 * MM, 0.830 * MM, 0.120 * MM, 0.120 * MM]
    s.poi_y = [0.105 * MM, 0.595 * MM, 0.105 * MM, 0.595 * MM]
    return s


def cd_s6_slider() -> Rail:
    """The shock examples' 6-nm slider "CD-S6", for the 1-inch drive of the dissertation's
    Table 6.2 (3600 rpm, r = 12 mm, 4.5 m/s, 1.25 g, PSA 2.5 mrad): CD-F1's outline
    (0.85 x 0.70 x 0.23 mm, crown 10 nm, camber 3 nm, base recess 1.5 um) with two front
    step pads (0.2 mm wide, a 0.1 mm leading step of 0.18 um ahead of a 0.11 mm ABS pad) and
    a centre trailing pad carrying the read/write element (0.155 x 0.07 mm ABS pad on a
    0.195 x 0.15 mm step of 0.18 um that ends 15 um ahead of the trailing edge).  The cavity
    between the pads is open to the sides, so the bearing is positive-pressure (-1 mN
    sub-ambient against +13 mN).

    The front pads set the pitch, the trailing pad the fly height.  On the hga suspension
    (skew 2 deg) it flies at 6.2-6.4 nm, 58 urad pitch, -3.4 urad roll; the minimum
    clearance, 3.3-3.4 nm, lies at the trailing edge of the trailing pad, inner corner (the
    3 nm camber lowers the trailing-edge centre below the nominal fly height); air-bearing
    stiffness 4.5e5 N/m (``cml-dluls steady example3``, 98 x 98 and 130 x 130).  At this
    spacing the steady solve needs ``akmax`` 1e-8: at 1e-6 / 1e-7 the noise of the
    Reynolds solve in the air force (about 0.5e-4 of the gram load) stalls the attitude
    iteration just above its 1e-4 acceptance.
    """
    s = cd_f1_slider()
    step = 0.18 * UM
    s.rails = [
        # front step pads: leading-edge step, ABS pad behind it
        _box(0.000, 0.210, 0.030, 0.230, step), _box(0.100, 0.210, 0.030, 0.230, 0.0),
        _box(0.000, 0.210, 0.470, 0.670, step), _box(0.100, 0.210, 0.470, 0.670, 0.0),
        # centre trailing step pad and the ABS pad with the read/write element
        _box(0.685, 0.835, 0.2525, 0.4475, step),
        _box(0.765, 0.835, 0.2725, 0.4275, 0.0),
    ]
    # points of interest: read/write element (trailing pad, centre), trailing pad inner
    # corner (minimum clearance), the two front ABS pads
    s.poi_x = [_m(0.830), _m(0.830), _m(0.110), _m(0.110)]
    s.poi_y = [_m(0.350), _m(0.2725), _m(0.130), _m(0.570)]
    return s


def shock_deck(hga_values: dict, *, tf: float) -> "Deck":
    """Deck of the shock examples: CD-S6 flying at about 6 nm at 3600 rpm (the drive of the
    dissertation's Table 6.2), the built-in Table 6.1 disk (idmod = 1 without disk files),
    an impact model for the case of contact (silicon-like slider on a glass disk:
    E = 110 GPa, yield 8 GPa).  The initial attitude is CD-S6's steady one rounded
    (6.3 nm, 58 urad); akmax 1e-8 (see :func:`cd_s6_slider`)."""
    d = base_deck(hga_values, tf=tf, dt=SHOCK_DT)
    d.problem.rpm = SHOCK_RPM
    d.initial.hm, d.initial.hp = 6.3e-9, 58e-6
    d.solution.akmax = 1e-8
    d.grid.nx = d.grid.ny = SHOCK_GRID
    d.contact.eyoung, d.contact.ydst = 1.1e11, 8.0e9
    d.disk51.idmod = 1
    return d


#: the slider written into each example directory (default: CD-F1)
SLIDERS = {"example1": cd_r2_slider, "example2": cd_r2_slider, "example3": cd_s6_slider,
           "example4": cd_s6_slider}


def main(names):
    from cml_dluls.io.deck import write_dynamics_def
    from cml_dluls.io.suspension_files import write_suspension
    from cml_dluls.suspension_models.hga import build_hga, deck_values

    model = build_hga()
    values = deck_values(model)
    decks = example_decks(values)
    for name in names:
        d = ROOT / name
        d.mkdir(exist_ok=True)
        write_rail(SLIDERS.get(name, cd_f1_slider)(), d / "rail.dat")
        write_suspension(d, model.reduced, names="v51")
        write_dynamics_def(decks[name], d / "dynamics.def")
        print(f"wrote {name}: rail.dat, mass.txt, stiffness.txt, coords.txt, dynamics.def")


if __name__ == "__main__":
    main(sys.argv[1:] or ["example1", "example2", "example3", "example4"])
