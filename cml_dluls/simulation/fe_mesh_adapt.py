"""FE air-bearing meshes adapted at chosen attitudes (``cml-dluls fe-mesh``, docs/cli.md).

The time loop's FE film (docs/numerics.md §20) lives on one fixed mesh.  When the slider
comes closer to the disk than the dense-edge mesh resolves (a shock run whose clearance at
the trailing pad's step falls to a nanometre), the mesh is refined beforehand where the
film needs it: :func:`adapt_fe_mesh` starts from the deck's dense-edge mesh and refines it
by the forward criterion (``refine.FORWARD_CRITERION``, docs/numerics.md §21) at a sequence
of attitudes, each stage from the mesh of the one before, up to its node budget:

* ``steady``: the deck's steady balance (:func:`~.deck_steady.deck_equilibrium`) on the
  FE film of the current mesh;
* ``deck``: the deck's initial attitude (the attitude of a ``--start deck`` run at t = 0);
* a row of a run's ``fhhist.dat`` (docs/file-formats.md §7.1.1), e.g. that of the run's
  minimum clearance (:func:`attitude_from_fhhist_row`).

The film of each forward solve is the time loop's (``hold_floor``: nodes whose SUPG
undershoot asks for less than the solver's floor are held there), on a smooth disk, with
the deck's operating point at t = 0.  The result is a mesh for ``build_model(fe_mesh=...)``
(``run --fe-mesh FILE``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..airbearing.fe.bearing_fe import FEBearing
from ..airbearing.fe.mesh import FEMesh
from ..airbearing.fe.refine import FORWARD_CRITERION, ForwardStep, adapt_forward
from ..airbearing.types import Attitude
from ..profiles import NumericsProfile
from .setup import Model, build_model

__all__ = ["MeshStage", "StageResult", "AdaptedMesh", "adapt_fe_mesh",
           "attitude_from_fhhist_row", "nearest_row", "bearing_factory", "DEFAULT_MAX_NODES",
           "NAMED_ATTITUDES"]

#: node budget of a stage (that of ``refine.adapt_forward``)
DEFAULT_MAX_NODES = 40000


#: the named attitudes of a stage
NAMED_ATTITUDES = ("steady", "deck")


@dataclass(frozen=True)
class MeshStage:
    """One refinement stage: ``at`` the attitude, ``"steady"`` (the deck's steady balance
    on the mesh the stage starts from), ``"deck"`` (the deck's initial attitude) or an
    :class:`~..airbearing.types.Attitude`; ``max_nodes`` its node budget; ``label`` names
    it in the report (default: ``at``)."""

    at: object
    max_nodes: int = DEFAULT_MAX_NODES
    label: str = ""

    def __post_init__(self):
        if isinstance(self.at, str) and self.at not in NAMED_ATTITUDES:
            raise ValueError(f"unknown attitude {self.at!r} ({', '.join(NAMED_ATTITUDES)})")
        if not self.label:
            object.__setattr__(self, "label", self.at if isinstance(self.at, str) else "attitude")


@dataclass
class StageResult:
    """A finished stage: its attitude and the :class:`~..airbearing.fe.refine.ForwardStep`
    of every mesh it solved on (the last is the stage's mesh)."""

    stage: MeshStage
    attitude: Attitude
    steps: list


def attitude_from_fhhist_row(row, hm: float, xl: float) -> Attitude:
    """The air-bearing attitude of an ``fhhist.dat`` row (t, FH m, pitch rad, roll rad,
    ...): hmin = FH/h_m, hx0 = -pitch L/h_m, hy = -roll L/h_m (the reporting signs of
    docs/file-formats.md §7.1.1 back to the attitude's)."""
    return Attitude(float(row[1]) / hm, -float(row[2]) * xl / hm, -float(row[3]) * xl / hm)


def nearest_row(times: np.ndarray, t: float) -> int:
    """Index of the row nearest to ``t`` in the time column ``times``; ValueError when
    ``t`` lies outside the run (before its first or after its last row by more than half
    the mean row interval)."""
    times = np.asarray(times, float)
    if times.size == 0:
        raise ValueError("the run has no rows")
    half = 0.5 * (times[-1] - times[0]) / (times.size - 1) if times.size > 1 else 0.0
    if not (times[0] - half <= t <= times[-1] + half) or not np.isfinite(t):
        raise ValueError(f"t = {t:g} s is outside the run ({times[0]:g} .. {times[-1]:g} s)")
    return int(np.argmin(np.abs(times - t)))


def bearing_factory(model: Model) -> Callable[[FEMesh], FEBearing]:
    """``mesh -> FEBearing`` of the model's FE film (its geometry, operating point at
    t = 0, flow model, pivot height; the time loop's floor hold)."""
    ab = model.bearing
    fe, fv = ab.fe, ab.fv

    def make(mesh: FEMesh) -> FEBearing:
        return FEBearing(mesh, model.geom, fe.conditions, fv.settings.flow, hold_floor=True,
                         zg=fv.zg)
    return make


@dataclass
class AdaptedMesh:
    """What :func:`adapt_fe_mesh` made: the final ``mesh``, the ``start`` mesh and the
    :class:`StageResult` of every stage."""

    mesh: FEMesh
    start: FEMesh
    stages: list


def adapt_fe_mesh(case, profile: NumericsProfile, stages, *, mesh_options=None,
                  report: Optional[Callable[[MeshStage, ForwardStep], None]] = None,
                  on_attitude: Optional[Callable[[MeshStage, Attitude], None]] = None
                  ) -> AdaptedMesh:
    """Refine the deck's FE mesh stage by stage (module docstring).

    ``stages``: :class:`MeshStage` in order; ``mesh_options``: the start mesh's
    :class:`~..airbearing.fe.mesh.MeshOptions` (None: the time loop's default).
    ``on_attitude(stage, attitude)`` is called when a stage's attitude is known,
    ``report(stage, step)`` after every solve of the stage."""
    from .deck_steady import deck_equilibrium
    model = build_model(case, profile, air_bearing="fe", fe_mesh=mesh_options)
    make = bearing_factory(model)
    start = mesh = model.bearing.mesh
    done = []
    for stage in stages:
        if stage.at == "steady":
            att = deck_equilibrium(case, profile, air_bearing="fe", fe_mesh=mesh).attitude()
        elif stage.at == "deck":
            att = model.attitude0
        else:
            att = stage.at
        if on_attitude is not None:
            on_attitude(stage, att)
        made = []

        def make_kept(m: FEMesh) -> FEBearing:
            made.append(make(m))
            return made[-1]

        def step_done(st: ForwardStep, stage=stage) -> None:
            if report is not None:
                report(stage, st)

        steps = adapt_forward(make_kept, mesh, att, FORWARD_CRITERION[0],
                              forms=FORWARD_CRITERION[1], max_nodes=int(stage.max_nodes),
                              on_step=step_done)
        mesh = made[-1].mesh
        done.append(StageResult(stage, att, steps))
    return AdaptedMesh(mesh, start, done)
