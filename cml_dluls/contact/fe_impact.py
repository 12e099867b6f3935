"""Bulk-interference (impact) force of the FE air bearing: the boundary-element model of
dissertation chapter 3 on the nodes of the FE mesh.

Under ``--air-bearing fe`` the time loop's impact force comes from :class:`FEImpactModel`
instead of the 10 × 10 sampled model of :mod:`.impact` (docs/numerics.md §8.5): the
interference at every FE node is minus its film clearance (the FE film of the crashed
attitude, disk floor and slider roughness included), each node carries the lumped area
of its dual cell, the elastic half-space influence coefficients are those of
:func:`~.bem.nodal_influence` (radius of effect ``radius``), and the active set of
:func:`~.bem.solve_nodal_contact` drops tensile nodes.  Force and moments are returned
as :class:`~.impact.ImpactResult` with the corrected impact model's signs: the force
pushes the slider away from the disk, the moments are about the pivot with the sign of
the air bearing's f·(x_f − x_g)·L.

Decisions: the full kernel while at most ``dense_limit`` nodes overlap (exact for the
nodal model), the radius of effect ``radius`` (units of L) beyond (sparser coefficients,
a force over-estimated by the truncation, :func:`~.bem.radius_of_effect_error`); the disk
is the elastic body with the deck's modulus and Poisson ratio
(E* = E/(1 − ν²), the rigid counter-face of the corrected grid model); a grid clearance
without its FE film (a clearance from elsewhere) is handed to the grid model ``fallback``.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from .bem import effective_modulus, solve_nodal_contact
from .impact import ImpactResult, require_impact_modulus

__all__ = ["FEImpactModel"]


class FEImpactModel:
    """Impact force on FE nodes ``nodes`` (N, 2, units of L) with lumped ``areas``
    (N, units of L²); called as the time loop calls :class:`~.impact.BulkImpactModel`."""

    def __init__(self, nodes: np.ndarray, areas: np.ndarray, youngs_modulus: float,
                 poisson: float, *, radius: Optional[float] = 0.1, dense_limit: int = 1500,
                 fallback=None, source: tuple = (None, None)):
        self.nodes = np.asarray(nodes, float)
        self.areas = np.asarray(areas, float)
        self.youngs_modulus = float(youngs_modulus)
        self.poisson = float(poisson)
        self.radius = radius
        self.dense_limit = int(dense_limit)
        self.fallback = fallback
        self.source = source

    def __call__(self, *, x, y, h, hm, xl, yl, xg, yg, clearance=None) -> ImpactResult:
        fe = getattr(clearance, "fe", None)
        if fe is None:
            return self.fallback(x=x, y=y, h=h, hm=hm, xl=xl, yl=yl, xg=xg, yg=yg)
        d = -np.asarray(fe.h_nodes, float) * hm          # interference (m), > 0 overlapping
        res = ImpactResult()
        if not (d > 0.0).any():
            return res
        require_impact_modulus(self.youngs_modulus, self.source)
        e_star = effective_modulus(self.youngs_modulus, self.poisson)
        pts = self.nodes * xl
        sparse = self.radius is not None and int((d > 0.0).sum()) > self.dense_limit
        sol = solve_nodal_contact(pts, self.areas * xl * xl, d, e_star,
                                  self.radius * xl if sparse else None)
        f = sol.p * self.areas * xl * xl                  # nodal forces (N)
        res.force = float(f.sum())
        res.max_pressure = float(sol.p.max()) * 1e-3
        res.n_contact = int(sol.active.sum())
        res.pitch_moment = float((f * (self.nodes[:, 0] - xg)).sum() * xl)
        res.roll_moment = float((f * (self.nodes[:, 1] - (0.5 * yl + yg))).sum() * xl)
        return res
