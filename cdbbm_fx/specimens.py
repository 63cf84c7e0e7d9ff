# SPDX-License-Identifier: MIT
"""Terms and measured quantities of the fracture specimens (DCB; ENF and MMB follow).

The DCB (paper Sec. 7.2, Fig. 10): a beam [0, 2L] × [−h, h] with a pre-crack from the
loaded end x = 0 to x = a0 on y = 0. The two load points (0, ±h) get opposite prescribed
displacements ±Δ(t)/2 in y through DDA fixed-point springs that act in y only; the point
(2L, 0) is fixed against rigid motion (by symmetry it carries no load). ``delta`` is the
opening between the load points, ``load`` their reaction P.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .context import SubBlockContext
from .post import PointDisplacement
from .terms import BondingTerm, ElasticityTerm, FixedPointTerm, InertiaTerm, TermBase
from .terms.bonding import create_bonding_springs
from .terms.cohesive import CohesiveTerm, create_cohesive_law, create_cohesive_springs
from .terms.fixed_points import create_point_springs

__all__ = ["FractureSpecimen", "create_dcb"]


@dataclass
class FractureSpecimen:
    """The terms of a specimen and how to measure it.

    Attributes:
        terms: Active terms.
        cohesive: The cohesive term, or None when ``effects.cohesive`` is off.
        load_points: The prescribed-displacement springs.
        delta: Measured load-point quantity Δ [mm] from the local unknowns (collective).
        load: Measured load P [N] (collective).
        a0: Pre-crack length [mm].
    """

    terms: list[TermBase]
    cohesive: CohesiveTerm | None
    load_points: FixedPointTerm
    delta: Callable[[npt.NDArray[np.float64]], float]
    load: Callable[[npt.NDArray[np.float64], float], float]
    a0: float


def _interface_masks(ctx: SubBlockContext) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(cohesive, pre-cracked) masks over the interior facets."""
    md, interior, topo = ctx.mesh_data, ctx.topology.interior, ctx.topology
    precrack = (interior.tags == md.precrack_tag) if md.precrack_tag >= 0 else np.zeros(
        interior.tags.size, bool
    )
    fracture = (interior.tags == md.fracture_facet_tag) if md.fracture_facet_tag >= 0 else (
        np.zeros(interior.tags.size, bool)
    )
    if md.fracture_cell_tag >= 0:  # every interface inside the D-domain
        in_d = topo.cell_tags == md.fracture_cell_tag
        fracture |= in_d[interior.cells[:, 0]] & in_d[interior.cells[:, 1]]
    return fracture & ~precrack, precrack


def create_dcb(ctx: SubBlockContext) -> FractureSpecimen:
    """Terms of the DCB scene: only what its effects call for."""
    scene = ctx.scene
    g, m = scene.geometry, scene.material
    E, B, h, length = m.E, g.thickness, g.half_height, g.length
    fracture, precrack = _interface_masks(ctx)
    terms: list[TermBase] = [ElasticityTerm(ctx)]
    cohesive = None
    if scene.effects.cohesive:
        law = create_cohesive_law(ctx)
        cohesive = CohesiveTerm(ctx, *create_cohesive_springs(ctx, fracture, law), law)
        bonded = ~fracture & ~precrack
    else:
        bonded = ~precrack
    terms.append(BondingTerm(ctx, create_bonding_springs(ctx, bonded)))
    if cohesive is not None:
        terms.append(cohesive)
    k_fix = scene.supports.stiffness * E * B
    load_xy = np.array([[0.0, h], [0.0, -h]])
    springs, _ = create_point_springs(
        ctx, load_xy, np.array([[0.0, 1.0]] * 2), np.full(2, k_fix), np.zeros(2)
    )
    rate = scene.loading.rate

    def prescribed(points: npt.NDArray[np.float64], t: float) -> npt.NDArray[np.float64]:
        return np.column_stack([np.zeros(len(points)), np.sign(points[:, 1]) * 0.5 * rate * t])

    load_points = FixedPointTerm(ctx, springs, prescribed, name="load_points")
    support, _ = create_point_springs(
        ctx, np.array([[length, 0.0]]), np.array([[1.0, 0.0]]), np.full(1, k_fix),
        np.full(1, k_fix),
    )
    terms += [load_points, FixedPointTerm(ctx, support, name="support")]
    if scene.effects.inertia:
        terms.append(InertiaTerm(ctx))
    probe = PointDisplacement(ctx, load_xy)

    def delta(unknowns: npt.NDArray[np.float64]) -> float:
        u = probe.compute(unknowns)
        return float(u[0, 1] - u[1, 1])

    def load(unknowns: npt.NDArray[np.float64], t: float) -> float:
        f = load_points.forces(unknowns, t)
        top = float(np.sum(f[load_points.springs.points[:, 1] > 0, 1]))
        bottom = float(np.sum(f[load_points.springs.points[:, 1] < 0, 1]))
        top, bottom = ctx.comm.allreduce(top), ctx.comm.allreduce(bottom)
        return 0.5 * (top - bottom)

    return FractureSpecimen(terms, cohesive, load_points, delta, load, g.a0)
