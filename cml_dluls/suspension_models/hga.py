"""Parametric head-gimbal-assembly (HGA) model for ``cml-dluls hga``.

A 3-D frame model of a small-form-factor suspension (units mm, kg, s, mN;
origin at the actuator pivot, x along the arm toward the slider, +z away
from the disk, the slider's air-bearing surface in the plane z = 0, as
``docs/file-formats.md`` §5 expects):

* **hinge**: two spring legs, clamped at the mount (all six DOFs fixed);
* **load beam**: a tapered strip with formed side rails (a channel section),
  from the hinge to the front limiter station, then the **load/unload tab**;
* **dimple**: a short post under the load beam at the slider centre; its tip
  and the flexure tongue point below it form the dimple node pair, left
  *unconnected* (the simulator's contact element 1 joins them);
* **flexure / gimbal**: a thin strip welded to the load beam (weld post),
  two outrigger arms, a front cross-bar, a neck and the tongue; the tongue
  carries the slider and the flexure-side limiter nodes are on the cross-bar,
  the load-beam-side ones on load-beam cross arms above them (two limiter
  pairs, also unconnected: contact elements 2 and 3);
* **slider**: a rigid body (AlTiC block) whose six DOFs are referred to the
  centre of its air-bearing surface; it is bonded to the tongue at two points.

The model is Guyan-reduced (``K_r = K_mm - K_ms K_ss^-1 K_sm``,
``M_r = T^T M T``) to the master DOFs, in this order (1-based)::

    1-6   slider ux uy uz rotx roty rotz        (types 1..6)
    7     tab tip uz                            (dof tab)
    8, 9  dimple: load-beam tip uz, tongue uz   (contact 1: cu, cd; closed, gap 0)
    10,11 limiter +y: flexure uz, load-beam uz  (contact 2: cu, cd; open)
    12,13 limiter -y: flexure uz, load-beam uz  (contact 3)
    14..  monitoring DOFs: flexure arms uz, load-beam stations uy uz rotx roty

Contact sign convention (``docs/file-formats.md`` §2.17): the gap is
``u(cu) - u(cd) + gap``; for the dimple cu is the load beam (it closes when
the load beam moves down onto the tongue), for a limiter cu is the flexure
(it closes when the flexure drops ``gap`` below the load beam).

Defaults are representative of a 1-inch drive HGA (femto slider
0.85 x 0.70 x 0.23 mm, AlTiC 4.25e-6 kg/mm^3, gram load 1.25 g, slider
centre 13.45 mm from the pivot) and were calibrated (least squares on the
hinge-leg width, load-beam thickness, widths and rail height) so that the
first bending, first torsion and second bending modes of the clamped model
are near 320 Hz, 2.7 kHz and 3.1 kHz (dissertation section 6.5.1): they come
out at 320, 2721 and 3131 Hz, with a vertical stiffness of 13.7 N/m and
gimbal pitch/roll stiffnesses of 0.40/0.53 uN m/deg.  The mode names come
from :func:`classify_modes`.

Modelling decisions:

* the slider is bonded to the tongue at two points (rigid links); the tongue
  point under the dimple lies between them on flexible tongue elements, so
  the lower dimple DOF is independent of the slider DOFs (a master DOF that
  were a rigid function of other masters would make the reduced K singular);
* the dimple tip is a short stiff post under the load beam; both dimple
  nodes are coincident, the limiter nodes are ``limiter_gap`` apart in z, so
  each pair's coordinate difference equals its gap;
* the hinge-leg ends are rigidly attached to the load-beam root (the formed
  root is much stiffer than the hinge); the mount ends are clamped.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np
import scipy.linalg

from ..errors import InputError
from ..io.suspension_files import SuspensionMatrices
from .frame import FrameBuilder, Section, global_matrices, rigid_body_mass, rigid_link


@dataclass(frozen=True)
class HgaParameters:
    """Every dimension and material of the model (mm, kg, s, mN; angles rad)."""

    # materials: stainless steel (E 193 GPa, G 74 GPa, 7.9 g/cm^3); AlTiC slider
    e_steel: float = 1.93e8            # mN/mm^2
    g_steel: float = 7.4e7             # mN/mm^2
    rho_steel: float = 7.9e-6          # kg/mm^3
    rho_slider: float = 4.25e-6        # kg/mm^3 (AlTiC, 4.25 g/cm^3)
    # slider (femto)
    slider_length: float = 0.85
    slider_width: float = 0.70
    slider_thickness: float = 0.23
    slider_x: float = 13.45            # pivot to slider centre (the deck's xact, in mm)
    # mount and hinge
    mount_x: float = 3.50              # clamped edge of the base plate
    hinge_length: float = 0.45
    hinge_thickness: float = 0.030
    hinge_leg_width: float = 0.92
    hinge_leg_spacing: float = 1.40    # centre distance of the two legs
    # load beam
    lb_thickness: float = 0.035
    lb_width_root: float = 3.30
    lb_width_tip: float = 1.16
    lb_rail_height: float = 0.128
    lb_rail_start: float = 0.10        # from the hinge end
    lb_rail_end: float = 0.60          # distance before the slider centre where rails stop
    lb_elements: int = 16
    dimple_height: float = 0.06        # load beam mid-plane to tongue
    bond_gap: float = 0.02             # adhesive: slider top to tongue
    # load/unload tab
    tab_length: float = 1.35           # beyond the front limiter station
    tab_width: float = 0.40
    tab_rise: float = 0.0              # tab tip above the load-beam plane
    # flexure / gimbal
    flexure_thickness: float = 0.025
    flexure_nsm: float = 4.0e-8        # traces and cover layer, kg/mm of strip
    weld_offset: float = 1.60          # weld point before the slider centre
    arm_width: float = 0.15
    arm_spacing: float = 0.90          # centre distance of the outrigger arms
    front_offset: float = 0.80         # front cross-bar beyond the slider centre
    crossbar_width: float = 0.20
    neck_width: float = 0.20
    tongue_width: float = 0.50
    limiter_y: float = 0.30            # limiter pairs at +-limiter_y on the cross-bar
    limiter_gap: float = 0.06          # limiter clearance (mm)
    # operating values for the deck
    gram_load: float = 1.25e-3         # kg (1.25 g)
    pitch_static: float = 2.5e-3       # rad (PSA)
    roll_static: float = 0.0           # rad (RSA, IDEMA sign)
    damping_ratio: float = 0.02        # Rayleigh damping matched at f1 and damping_f2
    damping_f2: float = 5000.0         # Hz
    # master selection
    lb_stations: int = 8               # load-beam stations with uy uz rotx roty masters
    inplane_types: int = 1             # 1: slider ux/uy are types 1/2; 0: write type 0

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in fields(cls)]

    def with_overrides(self, items: list[str] | dict) -> "HgaParameters":
        """Apply ``NAME=VALUE`` strings (``--set``) or a dict; unknown names or
        non-numeric values raise ``InputError``."""
        if isinstance(items, dict):
            pairs = list(items.items())
        else:
            pairs = []
            for it in items:
                if "=" not in it:
                    raise InputError("--set", None, f"expected NAME=VALUE, got {it!r}")
                k, v = it.split("=", 1)
                pairs.append((k.strip(), v.strip()))
        types = {f.name: f.type for f in fields(self)}
        changes = {}
        for k, v in pairs:
            if k not in types:
                raise InputError("--set", None, f"unknown HGA parameter {k!r}; known: "
                                 + ", ".join(self.names()), k)
            want_int = types[k] in (int, "int")
            try:
                val = int(v) if want_int else float(str(v).replace("D", "E").replace("d", "e"))
            except ValueError:
                raise InputError("--set", None, f"{k}: {v!r} is not {'an integer' if want_int else 'a number'}",
                                 k) from None
            if not want_int and not math.isfinite(val):
                raise InputError("--set", None, f"{k}: value must be finite", k)
            changes[k] = val
        p = replace(self, **changes)
        p.check()
        return p

    def check(self) -> None:
        positive = [n for n in self.names() if n not in ("tab_rise", "pitch_static", "roll_static",
                                                         "flexure_nsm", "inplane_types", "lb_rail_height")]
        for n in positive:
            if not getattr(self, n) > 0:
                raise InputError("--set", None, f"{n} must be positive (got {getattr(self, n)!r})", n)
        if self.lb_rail_height < 0 or self.flexure_nsm < 0:
            raise InputError("--set", None, "lb_rail_height and flexure_nsm must not be negative")
        if self.inplane_types not in (0, 1):
            raise InputError("--set", None, "inplane_types must be 0 or 1", "inplane_types")
        if self.mount_x + self.hinge_length >= self.slider_x - self.weld_offset:
            raise InputError("--set", None, "the weld point must lie on the load beam "
                             "(slider_x - weld_offset > mount_x + hinge_length)")
        if self.limiter_y >= 0.5 * self.arm_spacing:
            raise InputError("--set", None, "limiter_y must be inside the outrigger arms")
        if self.lb_stations < 2 or self.lb_elements < 6:
            raise InputError("--set", None, "need lb_stations >= 2 and lb_elements >= 6")

    @property
    def slider_mass(self) -> float:
        return self.rho_slider * self.slider_length * self.slider_width * self.slider_thickness


@dataclass
class FEModel:
    """The assembled, constrained model before reduction."""

    coords: np.ndarray                 # (nodes, 3)
    node_names: dict[str, int]
    node_part: list[str]               # "loadbeam", "hinge", "tab", "flexure", "slider", "post"
    k: np.ndarray                      # independent DOFs (after clamp and rigid links)
    m: np.ndarray
    dof_node: np.ndarray               # node of each independent DOF
    dof_comp: np.ndarray               # 0..5 = ux..rotz
    index: dict[tuple[int, int], int]  # (node, comp) -> independent DOF
    lb_centre_nodes: list[int]         # load-beam centre-line nodes, root to tip
    lb_width: dict[int, float]         # load-beam width at each centre-line node
    k_flexure: np.ndarray = field(repr=False, default=None)   # stiffness of the flexure elements only


@dataclass
class Master:
    role: str
    node: int
    comp: int                          # 0..5
    dof_type: int                      # coords.txt type


@dataclass
class HgaModel:
    params: HgaParameters
    fe: FEModel
    masters: list[Master]
    reduced: SuspensionMatrices
    full_freqs: np.ndarray             # Hz, all modes of the unreduced model (first few)
    reduced_freqs: np.ndarray
    mode_names: list[str]              # classify_modes of the unreduced model
    full_modes: np.ndarray = field(repr=False, default=None)

    def named_frequency(self, name: str) -> float:
        return float(self.full_freqs[self.mode_names.index(name)])


# --------------------------------------------------------------------------- building
def build_fe_model(p: HgaParameters, clamp: bool = True) -> FEModel:
    """Nodes, elements, clamp and slider rigid body; returns the constrained K, M.

    ``clamp=False`` leaves the mount free (a check: K then has exactly the six
    rigid-body modes)."""
    E, G, R = p.e_steel, p.g_steel, p.rho_steel
    b = FrameBuilder()
    xs = p.slider_x
    z_f = p.slider_thickness + p.bond_gap            # flexure / tongue plane
    z_lb = z_f + p.dimple_height                     # load-beam plane
    x_h = p.mount_x + p.hinge_length
    x_front = xs + p.front_offset
    x_w = xs - p.weld_offset
    x_r0, x_r1 = x_h + p.lb_rail_start, xs - p.lb_rail_end

    def lb_width(x):
        s = (x - x_h) / (xs - x_h)
        return p.lb_width_root + (p.lb_width_tip - p.lb_width_root) * min(max(s, 0.0), 1.0)

    def lb_sec(x):
        rail = p.lb_rail_height if x_r0 <= x <= x_r1 else 0.0
        return Section.plate(lb_width(x), p.lb_thickness, E, G, R, rail)

    post = Section.rod(0.10, E, G, R)

    # hinge legs: roots clamped at the mount, ends rigidly attached to the load-beam root
    yl = 0.5 * p.hinge_leg_spacing
    hinge_sec = Section.plate(p.hinge_leg_width, p.hinge_thickness, E, G, R)
    root = b.node((x_h, 0.0, z_lb), "loadbeam", "lb_root")
    clamped, leg_ends = [], []
    for sgn in (1.0, -1.0):
        m0 = b.node((p.mount_x, sgn * yl, z_lb), "hinge")
        clamped.append(m0)
        m1 = b.node((x_h, sgn * yl, z_lb), "hinge")
        b.line(m0, m1, 3, lambda s: hinge_sec, "hinge")
        # the formed load-beam root is far stiffer than the hinge: the leg ends are
        # rigidly attached to the load-beam root node
        leg_ends.append(m1)

    # load-beam centre line: stations at the weld, the slider centre, the front cross-bar
    keypoints = sorted({x_h, x_w, xs, x_front})
    total = x_front - x_h
    chain = [root]
    for xa, xb in zip(keypoints[:-1], keypoints[1:]):
        n = max(1, round(p.lb_elements * (xb - xa) / total))
        end = b.node((xb, 0.0, z_lb), "loadbeam")
        seg = b.line(chain[-1], end, n, lambda s, xa=xa, xb=xb: lb_sec(xa + s * (xb - xa)), "loadbeam")
        chain.extend(seg[1:])
    lb_nodes = chain
    at = {round(float(b.xyz[i][0]), 9): i for i in lb_nodes}
    n_weld, n_mid_lb, n_front = at[round(x_w, 9)], at[round(xs, 9)], at[round(x_front, 9)]
    b.names.update(lb_weld=n_weld, lb_dimple_base=n_mid_lb, lb_front=n_front)

    # tab
    tab_sec = Section.plate(p.tab_width, p.lb_thickness, E, G, R)
    tab_tip = b.node((x_front + p.tab_length, 0.0, z_lb + p.tab_rise), "tab", "tab_tip")
    b.line(n_front, tab_tip, 3, lambda s: tab_sec, "tab")

    # dimple post: load-beam node -> dimple tip (upper node of the dimple pair)
    dimple_lb = b.node((xs, 0.0, z_f), "post", "dimple_lb")
    b.elems.append((n_mid_lb, dimple_lb, post))

    # load-beam cross arms above the limiters.  The load-beam-side limiter node sits
    # limiter_gap above the flexure-side one, so that the coordinate difference of
    # each contact pair is its gap (the legacy rule for f_cedist < -10, and the v5.1
    # rule when the deck gives no gap); the dimple pair is coincident (gap 0).
    arm_lb = Section.plate(0.25, p.lb_thickness, E, G, R)
    lim_lb = {}
    for sgn, tag in ((1.0, "p"), (-1.0, "m")):
        lim_lb[tag] = b.node((x_front, sgn * p.limiter_y, z_f + p.limiter_gap), "loadbeam",
                             f"limiter_lb_{tag}")
        b.elems.append((n_front, lim_lb[tag], arm_lb))

    # flexure: weld post, rear cross-bar, arms, front cross-bar, neck, tongue
    fx = p.flexure_thickness

    def fsec(w):
        return Section.plate(w, fx, E, G, R, 0.0, p.flexure_nsm)

    weld_f = b.node((x_w, 0.0, z_f), "flexure", "flexure_weld")
    b.elems.append((n_weld, weld_f, post))
    ya = 0.5 * p.arm_spacing
    arm_nodes = {}
    front_nodes = {}
    for sgn, tag in ((1.0, "p"), (-1.0, "m")):
        r0 = b.node((x_w, sgn * ya, z_f), "flexure")
        b.line(weld_f, r0, 2, lambda s: fsec(p.crossbar_width), "flexure")
        f0 = b.node((x_front, sgn * ya, z_f), "flexure")
        arm = b.line(r0, f0, 6, lambda s: fsec(p.arm_width), "flexure")
        arm_nodes[tag] = arm[len(arm) // 2]
        front_nodes[tag] = f0
    centre_front = b.node((x_front, 0.0, z_f), "flexure", "flexure_front")
    lim_f = {}
    for tag, sgn in (("p", 1.0), ("m", -1.0)):
        lim_f[tag] = b.node((x_front, sgn * p.limiter_y, z_f), "flexure", f"limiter_f_{tag}")
        b.line(centre_front, lim_f[tag], 1, lambda s: fsec(p.crossbar_width), "flexure")
        b.line(lim_f[tag], front_nodes[tag], 1, lambda s: fsec(p.crossbar_width), "flexure")
    b.names.update(flexure_arm_p=arm_nodes["p"], flexure_arm_m=arm_nodes["m"])
    half = 0.5 * p.slider_length - 0.05
    bond_front = b.node((xs + half, 0.0, z_f), "flexure", "bond_front")
    b.line(centre_front, bond_front, 2, lambda s: fsec(p.neck_width), "flexure")
    dimple_f = b.node((xs, 0.0, z_f), "flexure", "dimple_flexure")
    bond_rear = b.node((xs - half, 0.0, z_f), "flexure", "bond_rear")
    b.line(bond_front, dimple_f, 1, lambda s: fsec(p.tongue_width), "flexure")
    b.line(dimple_f, bond_rear, 1, lambda s: fsec(p.tongue_width), "flexure")

    # slider reference point (ABS centre)
    sl = b.node((xs, 0.0, 0.0), "slider", "slider")

    # ---------------------------------------------------------------- assembly
    nn = len(b.xyz)
    xyz = np.array(b.xyz)
    ndof = 6 * nn
    K = np.zeros((ndof, ndof))
    M = np.zeros((ndof, ndof))
    KF = np.zeros((ndof, ndof))
    for i, j, sec in b.elems:
        ke, me = global_matrices(sec, xyz[i], xyz[j])
        d = np.r_[6 * i:6 * i + 6, 6 * j:6 * j + 6]
        K[np.ix_(d, d)] += ke
        M[np.ix_(d, d)] += me
        if b.part[i] == "flexure" and b.part[j] == "flexure":
            KF[np.ix_(d, d)] += ke
    m_s = p.slider_mass
    L, W, T = p.slider_length, p.slider_width, p.slider_thickness
    i_cg = m_s / 12 * np.diag([W * W + T * T, L * L + T * T, L * L + W * W])
    ds = np.r_[6 * sl:6 * sl + 6]
    M[np.ix_(ds, ds)] += rigid_body_mass(m_s, i_cg, np.array([0.0, 0.0, 0.5 * T]))

    # constraints: clamp; bond nodes rigidly attached to the slider
    slaves = {bond_front: sl, bond_rear: sl, leg_ends[0]: root, leg_ends[1]: root}
    fixed = set(clamped) if clamp else set()
    indep: list[tuple[int, int]] = [(n, c) for n in range(nn) if n not in fixed and n not in slaves
                                    for c in range(6)]
    index = {nc: k for k, nc in enumerate(indep)}
    Tm = np.zeros((ndof, len(indep)))
    for (n, c), k in index.items():
        Tm[6 * n + c, k] = 1.0
    for s, mnode in slaves.items():
        link = rigid_link(xyz[s] - xyz[mnode])
        cols = [index[(mnode, c)] for c in range(6)]
        Tm[6 * s:6 * s + 6, cols] = link
    Kc = Tm.T @ K @ Tm
    Mc = Tm.T @ M @ Tm
    Kc = 0.5 * (Kc + Kc.T)
    Mc = 0.5 * (Mc + Mc.T)
    dof_node = np.array([n for n, _ in indep])
    dof_comp = np.array([c for _, c in indep])
    widths = {n: lb_width(float(xyz[n][0])) for n in lb_nodes}
    return FEModel(xyz, b.names, b.part, Kc, Mc, dof_node, dof_comp, index, lb_nodes, widths,
                   Tm.T @ KF @ Tm)


def select_masters(p: HgaParameters, fe: FEModel) -> list[Master]:
    """The master DOF list (module docstring order)."""
    nm = fe.node_names
    ms: list[Master] = []
    t12 = (1, 2) if p.inplane_types == 1 else (0, 0)
    types = (t12[0], t12[1], 3, 4, 5, 6)
    for c, role in enumerate(("slider_ux", "slider_uy", "slider_uz", "slider_rotx", "slider_roty",
                              "slider_rotz")):
        ms.append(Master(role, nm["slider"], c, types[c]))
    ms.append(Master("tab_uz", nm["tab_tip"], 2, 3))
    ms.append(Master("dimple_loadbeam_uz", nm["dimple_lb"], 2, 3))
    ms.append(Master("dimple_flexure_uz", nm["dimple_flexure"], 2, 3))
    for tag in ("p", "m"):
        ms.append(Master(f"limiter_{tag}_flexure_uz", nm[f"limiter_f_{tag}"], 2, 3))
        ms.append(Master(f"limiter_{tag}_loadbeam_uz", nm[f"limiter_lb_{tag}"], 2, 3))
    ms.append(Master("flexure_arm_p_uz", nm["flexure_arm_p"], 2, 3))
    ms.append(Master("flexure_arm_m_uz", nm["flexure_arm_m"], 2, 3))
    # load-beam stations, evenly spread over the centre line (root excluded: it is
    # next to the clamp; the dimple base is excluded: its uz is the dimple tip's)
    cl = fe.lb_centre_nodes
    avoid = {nm["lb_dimple_base"]}
    cand = [n for n in cl[1:] if n not in avoid]
    picks = np.unique(np.round(np.linspace(0, len(cand) - 1, p.lb_stations)).astype(int))
    for k in picks:
        n = cand[k]
        for c, lab in ((1, "uy"), (2, "uz"), (3, "rotx"), (4, "roty")):
            ms.append(Master(f"loadbeam_x{fe.coords[n][0]:.3f}_{lab}", n, c, c + 1))
    return ms


def guyan(k: np.ndarray, m: np.ndarray, masters: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Guyan (static) reduction to the ``masters`` (independent-DOF indices, in order)."""
    n = k.shape[0]
    mi = np.asarray(masters)
    si = np.setdiff1d(np.arange(n), mi)
    kss = k[np.ix_(si, si)]
    ksm = k[np.ix_(si, mi)]
    phi = -scipy.linalg.cho_solve(scipy.linalg.cho_factor(kss), ksm)
    t = np.zeros((n, len(mi)))
    t[mi, np.arange(len(mi))] = 1.0
    t[si, :] = phi
    kr = t.T @ k @ t
    mr = t.T @ m @ t
    return 0.5 * (kr + kr.T), 0.5 * (mr + mr.T)


def eigen(k: np.ndarray, m: np.ndarray, count: int | None = None):
    """Natural frequencies (Hz) and mass-normalised modes of ``K x = w^2 M x``."""
    sub = None if count is None else (0, min(count, k.shape[0]) - 1)
    w2, v = scipy.linalg.eigh(k, m, subset_by_index=sub)
    return np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi), v


def first_frequency(k: np.ndarray, m: np.ndarray) -> float:
    """Lowest natural frequency (Hz) of ``K x = w^2 M x``, accurate to about 1e-9.

    Solved as the largest eigenvalue of the inverted pencil ``M x = (1/w^2) K x``: its
    error is set by the conditioning of M, not by the spread of the eigenvalues of K,
    which for a suspension model (9e11) leaves the lowest eigenvalue of the direct
    solve only about four digits, different on each BLAS build and thread count.
    """
    n = k.shape[0]
    mu = scipy.linalg.eigh(m, k, eigvals_only=True, subset_by_index=(n - 1, n - 1))[0]
    return float(np.sqrt(1.0 / mu) / (2 * np.pi))


def classify_modes(fe: FEModel, modes: np.ndarray) -> list[str]:
    """Name each mode: ``gimbal``, or ``bending``/``torsion``/``sway`` of the load beam.

    Decision (our definition; the dissertation does not define its names):
    a mode whose strain energy lies mostly (> 50 %) in the flexure elements
    is a ``gimbal`` mode (slider pitch, roll or bounce on the flexure).  The
    others are load-beam modes, named by the largest of the mean squares,
    over the load-beam centre line, of the vertical displacement ``uz``, of
    the twist ``rotx`` times the local half-width (the edge displacement it
    causes) and of the sway ``uy``.  Each kind is numbered in frequency order
    (``bending1``, ``bending2``, ...).
    """
    cl = fe.lb_centre_nodes
    idx = fe.index
    half_w = 0.5 * np.array([fe.lb_width[n] for n in cl])
    iz = [idx[(n, 2)] for n in cl]
    iy = [idx[(n, 1)] for n in cl]
    ix = [idx[(n, 3)] for n in cl]
    names, counters = [], {}
    for v in modes.T:
        total = float(v @ fe.k @ v)
        flex = float(v @ fe.k_flexure @ v) if fe.k_flexure is not None else 0.0
        if total > 0 and flex > 0.5 * total:
            kind = "gimbal"
        else:
            scores = [np.mean(v[iz] ** 2), np.mean((v[ix] * half_w) ** 2), np.mean(v[iy] ** 2)]
            kind = ("bending", "torsion", "sway")[int(np.argmax(scores))]
        counters[kind] = counters.get(kind, 0) + 1
        names.append(f"{kind}{counters[kind]}")
    return names


def build_hga(params: HgaParameters | None = None, n_modes: int = 12) -> HgaModel:
    """Build, reduce and analyse the HGA model."""
    p = params or HgaParameters()
    p.check()
    fe = build_fe_model(p)
    masters = select_masters(p, fe)
    mdofs = [fe.index[(ms.node, ms.comp)] for ms in masters]
    if len(set(mdofs)) != len(mdofs):
        raise InputError("--set", None, "two master DOFs coincide; change lb_stations")
    kr, mr = guyan(fe.k, fe.m, mdofs)
    f_full, v_full = eigen(fe.k, fe.m, n_modes)
    f_red, _ = eigen(kr, mr, min(n_modes, len(mdofs)))
    coords = np.array([fe.coords[ms.node] for ms in masters])
    types = np.array([ms.dof_type for ms in masters], int)
    red = SuspensionMatrices(mr, kr, coords, types)
    return HgaModel(p, fe, masters, red, f_full, f_red, classify_modes(fe, v_full), v_full)


# --------------------------------------------------------------------------- deck values
def rayleigh(zeta: float, f1: float, f2: float) -> tuple[float, float]:
    """Rayleigh ``C = alpha M + beta K`` with damping ratio ``zeta`` at f1 and f2 (Hz)."""
    w1, w2 = 2 * np.pi * f1, 2 * np.pi * f2
    return 2 * zeta * w1 * w2 / (w1 + w2), 2 * zeta / (w1 + w2)


def deck_values(model: HgaModel) -> dict:
    """The suspension-menu values for ``dynluls.def`` / ``dynamics.def``."""
    p = model.params
    pos = {ms.role: i + 1 for i, ms in enumerate(model.masters)}
    # the damping is matched at the first mode, taken from the accurate solve so that the
    # printed values are the same on any BLAS
    alpha, beta = rayleigh(p.damping_ratio, first_frequency(model.fe.k, model.fe.m), p.damping_f2)
    contacts = [
        {"name": "dimple", "cu": pos["dimple_loadbeam_uz"], "cd": pos["dimple_flexure_uz"],
         "status": 1, "gap_mm": 0.0, "preload_mN": 0.0},
        {"name": "limiter +y", "cu": pos["limiter_p_flexure_uz"], "cd": pos["limiter_p_loadbeam_uz"],
         "status": 0, "gap_mm": p.limiter_gap, "preload_mN": 0.0},
        {"name": "limiter -y", "cu": pos["limiter_m_flexure_uz"], "cd": pos["limiter_m_loadbeam_uz"],
         "status": 0, "gap_mm": p.limiter_gap, "preload_mN": 0.0},
    ]
    lb_uz = [i + 1 for i, ms in enumerate(model.masters) if ms.role.startswith("loadbeam") and ms.role.endswith("_uz")]
    return {
        "suspsize": model.reduced.n,
        "dof_ux": pos["slider_ux"], "dof_uy": pos["slider_uy"], "dof_uz": pos["slider_uz"],
        "dof_rotx": pos["slider_rotx"], "dof_roty": pos["slider_roty"], "dof_rotz": pos["slider_rotz"],
        "dof_tab": pos["tab_uz"],
        "n_contact": len(contacts),
        "output_dofs": {"flex_x": pos["flexure_arm_p_uz"], "flex_y": pos["dimple_flexure_uz"],
                        "lb_x": pos["dimple_loadbeam_uz"], "lb_y": lb_uz[len(lb_uz) // 2]},
        "contacts": contacts,
        "pitch_static_rad": p.pitch_static, "roll_static_rad": p.roll_static,
        "gram_load_kg": p.gram_load,
        "xact_m": p.slider_x * 1e-3,
        "newmark_beta": 0.25, "newmark_gamma": 0.5,
        "rayleigh_alpha": alpha, "rayleigh_beta": beta,
    }


def static_properties(model: HgaModel) -> dict:
    """Static stiffnesses a suspension designer quotes (mN/mm = N/m; mN mm/rad).

    * ``vertical_stiffness``: force / deflection at the load-beam dimple point
      (reduced model, dimple open);
    * ``gram_load_deflection_mm``: the gram load over that stiffness (the
      preload bend the suspension needs);
    * ``gimbal_pitch_stiffness`` / ``gimbal_roll_stiffness``: moment / rotation
      of the slider about the dimple with the load beam held fixed and the
      tongue pinned vertically at the dimple (full model).
    """
    red = model.reduced
    pos = {ms.role: i for i, ms in enumerate(model.masters)}
    kinv = np.linalg.inv(red.stiffness)
    kv = 1.0 / kinv[pos["dimple_loadbeam_uz"], pos["dimple_loadbeam_uz"]]
    fe = model.fe
    held = np.array([fe.node_part[n] in ("loadbeam", "hinge", "tab", "post") for n in fe.dof_node])
    held[fe.index[(fe.node_names["dimple_flexure"], 2)]] = True
    free = np.flatnonzero(~held)
    kf = fe.k[np.ix_(free, free)]
    out = {"vertical_stiffness_N_per_m": float(kv),
           "gram_load_deflection_mm": float(model.params.gram_load * 9.81e3 / kv)}
    for comp, name in ((4, "gimbal_pitch_stiffness_mNmm_per_rad"), (3, "gimbal_roll_stiffness_mNmm_per_rad")):
        j = int(np.flatnonzero(free == fe.index[(fe.node_names["slider"], comp)])[0])
        rhs = np.zeros(len(free))
        rhs[j] = 1.0
        out[name] = float(1.0 / np.linalg.solve(kf, rhs)[j])
    return out
