# SPDX-License-Identifier: MIT
"""Terms and measured quantities of the fracture specimens (DCB, ENF, MMB).

All three are a beam [0, 2L] × [−h, h] with a pre-crack from the loaded end x = 0 to
x = a0 on y = 0, cohesive springs on the rest of the crack plane and bonding springs
elsewhere. Supports and loads are DDA fixed points (penalty springs to the ground, stiffness
``supports.stiffness``·E·B), which is what a DDA user would set up:

* **DCB** (Sec. 7.2, Fig. 10): the load points (0, ±h) get opposite prescribed
  displacements ±Δ(t)/2 in y (springs acting in y only); (2L, 0) is fixed against rigid
  motion (by symmetry it carries no load). ``delta`` is the opening between the load
  points, ``load`` their reaction P. No contact: the arms separate.
* **ENF** (Sec. 7.3, Fig. 16): supports at the bottom corners, (0, −h) a roller (y only)
  and (2L, −h) a pin; the loading nose at (L, h) is a prescribed displacement −Δ(t) in y.
  ``delta`` is the mid-span deflection under the nose, ``load`` the nose force. Contact
  acts on the pre-crack faces and on every interface whose cohesive spring has failed.
* **MMB** (Sec. 7.4, Fig. 20): the ENF supports and the lever as a rigid-lever constraint
  (:mod:`cdbbm_fx.terms.lever`) whose load point moves by V(t) = rate·t; ``delta`` is the
  crack-mouth opening at the loaded end (the paper's Eqs. 46–48), ``lever_displacement``
  the lever load-point displacement, ``load`` the lever load P.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .context import SubBlockContext
from .post import PointDisplacement
from .terms import BondingTerm, ElasticityTerm, FixedPointTerm, InertiaTerm, TermBase
from .terms.bonding import create_bonding_springs
from .terms.cohesive import CohesiveTerm, create_cohesive_law, create_cohesive_springs
from .terms.contact import ContactTerm, create_contact_term
from .terms.fixed_points import create_point_springs
from .terms.lever import LeverTerm

__all__ = ["FractureSpecimen", "create_dcb", "create_enf", "create_mmb", "create_specimen"]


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
        contact: The contact term, or None when ``effects.contact`` is off.
        extra: Further history columns: name → f(unknowns, t).
    """

    terms: list[TermBase]
    cohesive: CohesiveTerm | None
    load_points: TermBase
    delta: Callable[[npt.NDArray[np.float64]], float]
    load: Callable[[npt.NDArray[np.float64], float], float]
    a0: float
    contact: ContactTerm | None = None
    extra: dict[str, Callable[[npt.NDArray[np.float64], float], float]] = field(
        default_factory=dict
    )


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


def _create_interfaces(
    ctx: SubBlockContext,
) -> tuple[list[TermBase], CohesiveTerm | None, ContactTerm | None]:
    """Elasticity, bonding and cohesive springs, and contact when the scene calls for it."""
    scene = ctx.scene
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
    contact = None
    if scene.effects.contact:
        contact = _create_contact(ctx, fracture if cohesive is not None else None, precrack,
                                  cohesive)
    return terms, cohesive, contact


def _create_contact(
    ctx: SubBlockContext,
    fracture: npt.NDArray[np.bool_] | None,
    precrack: npt.NDArray[np.bool_],
    cohesive: CohesiveTerm | None,
) -> ContactTerm:
    """Contact on the outer boundary and the crack faces (pre-crack and failed springs)."""
    from .contact.surface import create_contact_surface

    c = ctx.scene.contact
    interior = ctx.topology.interior
    potential = np.flatnonzero(fracture & interior.assemble) if fracture is not None else (
        np.zeros(0, np.int64))
    surface = create_contact_surface(
        ctx.topology, np.flatnonzero(precrack), potential, boundary=c.boundary
    )
    contact = create_contact_term(ctx, surface)
    if cohesive is not None and fracture is not None:
        rows = potential
        if ctx.scene.cohesive.layout == "vertex":
            rows = np.repeat(potential, 2)
        contact.link_cohesive(cohesive, rows)
    return contact



def create_specimen(ctx: SubBlockContext) -> FractureSpecimen:
    """The specimen of the scene's case (dcb, enf or mmb)."""
    makers = {"dcb": create_dcb, "enf": create_enf, "mmb": create_mmb}
    return makers[ctx.scene.case](ctx)


def create_dcb(ctx: SubBlockContext) -> FractureSpecimen:
    """Terms of the DCB scene: only what its effects call for."""
    scene = ctx.scene
    g, m = scene.geometry, scene.material
    E, B, h, length = m.E, g.thickness, g.half_height, g.length
    terms, cohesive, contact = _create_interfaces(ctx)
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

    return FractureSpecimen(terms, cohesive, load_points, delta, load, g.a0, contact)


def _three_point_supports(ctx: SubBlockContext, k_fix: float) -> FixedPointTerm:
    """ENF/MMB supports: (0, −h) roller in y, (2L, −h) pin."""
    g = ctx.scene.geometry
    springs, _ = create_point_springs(
        ctx, np.array([[0.0, -g.half_height], [g.length, -g.half_height]]),
        np.array([[0.0, 1.0], [0.0, 1.0]]), np.full(2, k_fix), np.array([0.0, k_fix]),
    )
    return FixedPointTerm(ctx, springs, name="supports")


def create_enf(ctx: SubBlockContext) -> FractureSpecimen:
    """Terms of the ENF scene: three-point bending with a pre-crack at one end."""
    scene = ctx.scene
    g, m = scene.geometry, scene.material
    k_fix = scene.supports.stiffness * m.E * g.thickness
    half, h = 0.5 * g.length, g.half_height
    terms, cohesive, contact = _create_interfaces(ctx)
    nose_xy = np.array([[half, h]])
    springs, _ = create_point_springs(
        ctx, nose_xy, np.array([[0.0, 1.0]]), np.full(1, k_fix), np.zeros(1)
    )
    rate = scene.loading.rate

    def prescribed(points: npt.NDArray[np.float64], t: float) -> npt.NDArray[np.float64]:
        return np.column_stack([np.zeros(len(points)), np.full(len(points), -rate * t)])

    nose = FixedPointTerm(ctx, springs, prescribed, name="loading_nose")
    terms += [nose, _three_point_supports(ctx, k_fix)]
    if scene.effects.inertia:
        terms.append(InertiaTerm(ctx))
    probe = PointDisplacement(ctx, nose_xy)

    def delta(unknowns: npt.NDArray[np.float64]) -> float:
        return float(-probe.compute(unknowns)[0, 1])

    def load(unknowns: npt.NDArray[np.float64], t: float) -> float:
        f = nose.forces(unknowns, t)
        return float(ctx.comm.allreduce(float(-np.sum(f[:, 1]))))

    return FractureSpecimen(terms, cohesive, nose, delta, load, g.a0, contact)


def create_mmb(ctx: SubBlockContext) -> FractureSpecimen:
    """Terms of the MMB scene: ENF supports and the lever as a rigid-lever constraint."""
    scene = ctx.scene
    g, m = scene.geometry, scene.material
    k_fix = scene.supports.stiffness * m.E * g.thickness
    half, h, c = 0.5 * g.length, g.half_height, g.lever_c
    terms, cohesive, contact = _create_interfaces(ctx)
    rate = scene.loading.rate
    lever = LeverTerm(
        ctx, np.array([[0.0, h], [half, h]]), np.array([[0.0, 1.0], [0.0, 1.0]]),
        np.array([c / half, -(c + half) / half]), k_fix, lambda t: rate * t,
    )
    terms += [lever, _three_point_supports(ctx, k_fix)]
    if scene.effects.inertia:
        terms.append(InertiaTerm(ctx))
    mouth = PointDisplacement(ctx, np.array([[0.0, h], [0.0, -h]]))

    def delta(unknowns: npt.NDArray[np.float64]) -> float:
        u = mouth.compute(unknowns)
        return float(u[0, 1] - u[1, 1])

    return FractureSpecimen(
        terms, cohesive, lever, delta, lever.load, g.a0, contact,
        extra={"lever_displacement": lambda a, t: lever.displacement(a)},
    )
