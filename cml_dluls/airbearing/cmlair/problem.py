"""The CML Air steady problem of a rail.dat + run.dat on one grid.

:func:`cmlair_problem` gathers what a steady solve needs (docs/numerics.md §18.2.1):
CML Air's rail interpretation and height scale, its grid (sections rounded to 16k+1,
or the x.dat / y.dat values of ``ioldgrid = 1``), standard air and slip model, face
sampling, bearing velocities referred to the slider centre, the Reynolds residual
(:class:`~.reynolds.CMLReynolds`), the force parameters and the load targets.  The
inputs are data already read (rail, run.dat, user geometries, old-grid values); nothing
here opens a file.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import InputError, log
from ...geometry.cmlair import cmlair_grid_size, cmlair_height_scale, cmlair_initial_grid
from ...geometry.rails import CMLAIR_OPTIONS, prepare_geometry
from .air import CMLFlow, cmlair_air
from .faces import cmlair_faces
from .forces import ForceParams, cml_forces
from .reynolds import CMLReynolds

__all__ = ["CMLAirProblem", "cmlair_problem", "bearing_velocities", "old_grid_size"]


@dataclass
class CMLAirProblem:
    """Everything a steady solve of a CML Air run.dat needs, on one grid.

    ``solver`` a :class:`~.reynolds.CMLReynolds`; ``fp`` the
    :class:`~.forces.ForceParams`; targets ``f0`` (kg), ``xfs``, ``yfs``
    (kg L) or, with ``use_stiffness``, PSA/RSA and the pitch/roll stiffnesses.
    """

    geom: object
    x: np.ndarray
    y: np.ndarray
    faces: object
    bx: np.ndarray
    by: np.ndarray
    solver: object
    fp: object
    f0: float
    xfs: float
    yfs: float
    use_stiffness: bool
    psa: float
    rsa: float
    kp: float
    kr: float
    emax: float
    akmax: float
    theta0: np.ndarray
    adaptive: bool = False

    @property
    def hm(self) -> float:
        return self.fp.hm

    @property
    def xl(self) -> float:
        return self.fp.xl

    def targets(self, theta):
        """(f0, xfs, yfs) at attitude ``theta`` (``UpdateSuspensionTorques``) and their
        derivatives d(xfs, yfs)/d(hx0, hy)."""
        if not self.use_stiffness:
            return self.f0, self.xfs, self.yfs, 0.0, 0.0
        s = self.xl * 9.81
        pitch = -theta[1] * self.hm / self.xl
        roll = theta[2] * self.hm / self.xl
        xfs = (self.psa - pitch) * self.kp / s
        yfs = (self.rsa - roll) * self.kr / s
        return self.f0, xfs, yfs, self.kp * self.hm / self.xl / s, -self.kr * self.hm / self.xl / s

    def forces(self, p, theta):
        hn = self.solver.plane(*theta)
        return cml_forces(self.fp, self.x, self.y, p, hn, self.faces, self.bx, self.by)


def bearing_velocities(x, y, yl, xl, ra, rpm, skew_deg):
    """``calc_bearing_number``: disk velocity / L at the nodes, skew at the slider centre."""
    twopi = 2.0 * math.pi
    u0 = twopi * ra * rpm / 60.0
    ske = skew_deg * twopi / 360.0
    rad = ra / xl
    xs0 = 0.5 - np.asarray(x)[:, None]
    yc0 = yl / 2.0 - np.asarray(y)[None, :]
    yc1 = rad - yc0 * math.cos(ske) - xs0 * math.sin(ske)
    yc2 = xs0 * math.cos(ske) - yc0 * math.sin(ske)
    rnew1 = np.sqrt(yc1 * yc1 + yc2 * yc2) / rad
    skettl = ske - np.arctan(yc2 / yc1)
    bx = u0 * np.cos(skettl) * rnew1 / xl
    by = -u0 * np.sin(skettl) * rnew1 / xl
    return bx, by


def old_grid_size(run, nx=None, ny=None):
    """Sizes of the x.dat / y.dat values read for ``ioldgrid = 1``: CML Air's nx, ny
    (``nx``, ``ny`` override run.dat's) rounded to 16k+1 values."""
    return (cmlair_grid_size(run.nx if nx is None else nx),
            cmlair_grid_size(run.ny if ny is None else ny))


def _old_grid(run, geom, old_grid):
    """``ioldgrid = 1`` (``InitialGridGen``): the x.dat / y.dat values read beside
    run.dat (normalised coordinates, :func:`old_grid_size` values) as the initial grid.

    Decision: the grid must start at 0, end at 1 (x) and W/L (y) within 1e-6 and
    increase strictly; CML Air reads whatever is there.
    """
    d = Path(run.path).parent if run.path else Path(".")
    if old_grid is None:
        raise InputError(run.path or "run.dat", None, "ioldgrid = 1 needs x.dat and y.dat "
                         f"in {d}", "ioldg")
    x, y = old_grid
    for name, c, end in (("x.dat", x, 1.0), ("y.dat", y, geom.yl)):
        if abs(c[0]) > 1e-6 or abs(c[-1] - end) > 1e-6 or not np.all(np.diff(c) > 0.0):
            raise InputError(d / name, None, f"the grid must increase strictly from 0 to "
                             f"{end:.6g} (normalised by the slider length)", name[0])
    x = x.copy()
    y = y.copy()
    x[0], x[-1], y[0], y[-1] = 0.0, 1.0, 0.0, geom.yl
    return x, y


def _idisc_checked(run) -> int:
    """CML Air's scheme code as read (0 upwind, 1 hybrid, 3 central, else power law;
    docs/numerics.md §18.1 item 6: the codes are CML Air's, not the dynamic code's)."""
    return int(run.ischeme)


def cmlair_problem(rail, run, *, x=None, y=None, nx=None, ny=None, uniform=False,
                   user_geometry=(), old_grid=None, case_index=(0, 0, 0)) -> CMLAirProblem:
    """Set up the CML Air steady problem of ``rail`` + ``run`` on a grid.

    Grid: ``x``, ``y`` given (normalised), else CML Air's grid of run.dat's sections
    (``uniform``: one section of ratio 1) with ``nx``, ``ny`` (default run.dat's)
    rounded to 16k+1 as CML Air does; with ``ioldgrid = 1`` (and not ``uniform``) the
    initial grid is ``old_grid``, the (x, y) values of x.dat / y.dat (``None``: the
    files are missing).  ``user_geometry``: the user-defined geometries beside rail.dat.
    ``case_index`` = (radius, rpm, altitude) index.
    """
    where = run.path or "run.dat"
    hm = cmlair_height_scale(run.hm)
    geom = prepare_geometry(rail, hm=hm, options=CMLAIR_OPTIONS, user_geometry=user_geometry)
    xl, yl = geom.xl, geom.yl
    if x is None and run.ioldgrid == 1 and not uniform:
        x, y = _old_grid(run, geom, old_grid)
    if x is None:
        nx = cmlair_grid_size(run.nx if nx is None else nx)
        ny = cmlair_grid_size(run.ny if ny is None else ny)
        x, y = cmlair_initial_grid(nx, ny, xl, yl, None if uniform else run)
    x = np.ascontiguousarray(x, dtype=float)
    y = np.ascontiguousarray(y, dtype=float)
    ir, iw, ia = case_index
    air = cmlair_air(run, run.altitudes[ia])
    try:
        flow = CMLFlow.from_run(run.imodel, air.mfp, hm, run.slip_beta, run.slip_gamma)
    except ValueError as exc:
        raise InputError(where, None, str(exc), "imodel") from None
    if air.p0 <= 0 or air.mu <= 0 or air.mfp <= 0:
        raise InputError(where, None, "air pressure, mean free path and viscosity must be "
                         "positive", "p0")
    faces = cmlair_faces(geom, x, y)
    bx, by = bearing_velocities(x, y, yl, xl, run.radii[ir], run.rpms[iw], run.skews[ir])
    f2p = air.p0 * hm * hm / xl / xl / air.mu / 12.0
    solver = CMLReynolds(x, y, yl, faces, bx, by, f2p, _idisc_checked(run), flow)
    acc = run.accommodation if run.accommodation is not None else 1.0
    if run.icmodel in (1, 2) or (run.elecpot or 0.0) != 0.0:
        # decision: warn rather than refuse; a flying slider far above the asperities
        # carries no contact force, so the answer is unaffected there
        log.warning("steady: the asperity contact model and the electrostatic force of "
                    "run.dat are not modelled (no contact / electrostatic force)")
    use_imf = bool(run.use_imf) or run.icmodel == 3
    hb = run.hamaker_b if run.hamaker_b is not None else 0.0
    if use_imf and run.icmodel not in (0, 3):
        hb = 0.0
    zl = (rail.thickness / xl) if rail.thickness else 0.0
    fp = ForceParams(xl=xl, yl=yl, zl=zl, hm=hm, p0=air.p0, mu=air.mu, al=flow.al,
                     xf0=run.load_x / xl, yf0=run.load_y / xl, accommodation=acc,
                     use_imf=use_imf, hamaker_a=run.hamaker_a or 0.0, hamaker_b=hb)
    s = 1.0e-6 / xl / 9.81
    theta0 = np.array([run.hm / hm, -run.pitch * xl / hm, run.roll * xl / hm])
    return CMLAirProblem(geom, x, y, faces, bx, by, solver, fp, run.load,
                         run.pitch_torque * s, run.roll_torque * s, bool(run.use_stiffness),
                         run.psa or 0.0, run.rsa or 0.0, run.pitch_stiffness or 0.0,
                         run.roll_stiffness or 0.0, run.emax, run.akmax, theta0)
