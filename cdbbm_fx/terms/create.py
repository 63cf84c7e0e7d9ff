# SPDX-License-Identifier: MIT
"""The CDBBM terms of a scene, built from its specimen's setup: only what it calls for.

:func:`create_terms` is the one place that turns the method-neutral
:class:`~cdbbm_fx.specimens.Setup` into sub-block terms (DESIGN.md §2):

* sub-block elasticity, always; bonding springs on every interface that is neither
  cohesive nor pre-cracked (paper Sec. 3);
* cohesive springs on the potential-fracture interfaces (the setup's crack path, or a
  user mesh's ``regions.fracture*``) when ``effects.cohesive`` is on (Secs. 4–5);
* the displacement-controlled load pattern (:mod:`cdbbm_fx.terms.control`);
* supports as DDA fixed points: a point support is a penalty spring in each fixed
  direction at the sub-block holding the point, a boundary support one at each end of
  every facet of its region (with the prescribed displacement where it has one);
* boundary tractions, point loads, gravity and inertia when the scene has them;
* contact on the crack faces (and the outer boundary, ``contact.boundary``) when
  ``effects.contact`` is on (Sec. 6).

Penalty stiffnesses are ``supports.stiffness``·E·B (E: the reference modulus of
:mod:`cdbbm_fx.laws.elastic`, a ply's largest modulus).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.specimens import BoundarySupport, PointSupport
from cdbbm_fx.subblocks.context import SubBlockContext
from cdbbm_fx.subblocks.springs import GROUND, SpringSet
from cdbbm_fx.terms import (
    BodyForceTerm,
    BondingTerm,
    ElasticityTerm,
    FixedPointTerm,
    InertiaTerm,
    PointLoadTerm,
    TermBase,
    TractionTerm,
    create_bonding_springs,
)
from cdbbm_fx.terms.cohesive import CohesiveTerm, create_cohesive_law, create_cohesive_springs
from cdbbm_fx.terms.contact import ContactTerm, create_contact_term
from cdbbm_fx.terms.control import DisplacementControlTerm
from cdbbm_fx.terms.fixed_points import create_point_springs

__all__ = ["CDBBMTerms", "create_terms"]


class CDBBMTerms(NamedTuple):
    """The terms of a model and the ones its stepping and measuring need by name.

    Attributes:
        terms: Every active term, in assembly order.
        cohesive: The cohesive term, or None.
        contact: The contact term, or None.
        control: The displacement-controlled load, or None.
    """

    terms: list[TermBase]
    cohesive: CohesiveTerm | None
    contact: ContactTerm | None
    control: DisplacementControlTerm | None


def interface_masks(
    ctx: SubBlockContext,
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(potential-fracture, pre-cracked) masks over the interior facets."""
    md, interior, topo = ctx.mesh_data, ctx.topology.interior, ctx.topology
    none = np.zeros(interior.tags.size, bool)
    precrack = (interior.tags == md.precrack_tag) if md.precrack_tag >= 0 else none
    fracture = (interior.tags == md.fracture_facet_tag) if md.fracture_facet_tag >= 0 else none
    if md.fracture_cell_tag >= 0:  # every interface inside the D-domain
        in_d = topo.cell_tags == md.fracture_cell_tag
        fracture = fracture | (in_d[interior.cells[:, 0]] & in_d[interior.cells[:, 1]])
    return fracture & ~precrack, precrack


def _support_springs(
    ctx: SubBlockContext, support: PointSupport | BoundarySupport, k: float
) -> SpringSet:
    """Fixed points of a support: penalty k [N/mm] in each fixed direction."""
    fixed = set(support.components)
    # the spring's normal is the y direction where y is fixed (x otherwise); the shear
    # direction carries k where the other component is fixed too
    normal = np.array([0.0, 1.0]) if 1 in fixed else np.array([1.0, 0.0])
    k_shear = k if len(fixed) == 2 else 0.0
    if isinstance(support, PointSupport):
        springs, _ = create_point_springs(ctx, np.array([support.point]), normal[None, :],
                                          np.full(1, k), np.full(1, k_shear))
        return springs
    bnd = ctx.topology.boundary
    sel = np.flatnonzero(bnd.tags == ctx.mesh_data.region_tags[support.region])
    cells = np.repeat(bnd.cells[sel], 2)
    points = bnd.points[sel].reshape(-1, 2)
    n = points.shape[0]
    normals = (np.repeat(bnd.normals[sel], 2, axis=0) if len(fixed) == 2
               else np.tile(normal, (n, 1)))
    pairs = np.column_stack([cells, np.full(n, GROUND, dtype=np.int32)]).astype(np.int32)
    return SpringSet(pairs, points, normals, np.full(n, k), np.full(n, k_shear))


def _join(springs: list[SpringSet]) -> SpringSet:
    """One spring set of several (in order)."""
    parts = {f: [getattr(s, f) for s in springs] for f in SpringSet._fields}
    return SpringSet(**{f: None if all(p is None for p in v) else np.concatenate(v)
                        for f, v in parts.items()})


def create_terms(ctx: SubBlockContext) -> CDBBMTerms:
    """The terms of the context's scene (module docstring), in assembly order."""
    scene, setup = ctx.scene, ctx.setup
    # penalties scale with the reference modulus: E, or a ply's largest modulus
    E, B = ctx.elastic.reference_modulus, scene.geometry.thickness
    k_fix = scene.supports.stiffness * E * B
    fracture, precrack = interface_masks(ctx)
    terms: list[TermBase] = [ElasticityTerm(ctx)]
    cohesive = None
    if scene.effects.cohesive:
        law = create_cohesive_law(scene)
        cohesive = CohesiveTerm(ctx, *create_cohesive_springs(ctx, fracture, law), law)
        bonded = ~fracture & ~precrack
    else:
        bonded = ~precrack
    terms.append(BondingTerm(ctx, create_bonding_springs(ctx, bonded)))
    if cohesive is not None:
        terms.append(cohesive)
    control = None
    if setup.control is not None:
        control = DisplacementControlTerm(ctx, setup.control, k_fix)
        terms.append(control)
    points = [s for s in setup.supports if isinstance(s, PointSupport)]
    if points:
        terms.append(FixedPointTerm(ctx, _join([_support_springs(ctx, s, k_fix)
                                                for s in points]), name="supports"))
    for support in setup.supports:
        if isinstance(support, BoundarySupport):
            terms.append(FixedPointTerm(ctx, _support_springs(ctx, support, k_fix),
                                        support.prescribed, name=support.name))
    for traction in setup.tractions:
        terms.append(TractionTerm(ctx, tag=ctx.mesh_data.region_tags[traction.region],
                                  total_load=traction.total_load,
                                  distribution=traction.distribution,
                                  load_factor=scene.load_factor))
    if scene.loading.point_loads:
        terms.append(PointLoadTerm(ctx, np.array(scene.loading.point_loads),
                                   scene.load_factor))
    if scene.effects.inertia:
        terms.append(InertiaTerm(ctx))
    if scene.effects.gravity:
        terms.append(BodyForceTerm(ctx, scene.load_factor))
    contact = None
    if scene.effects.contact:
        contact = _create_contact(ctx, fracture if cohesive is not None else None, precrack,
                                  cohesive)
        terms.append(contact)
    return CDBBMTerms(terms, cohesive, contact, control)


def _create_contact(
    ctx: SubBlockContext,
    fracture: npt.NDArray[np.bool_] | None,
    precrack: npt.NDArray[np.bool_],
    cohesive: CohesiveTerm | None,
) -> ContactTerm:
    """Contact on the outer boundary and the crack faces (pre-crack and failed springs)."""
    from cdbbm_fx.contact.surface import create_contact_surface

    interior = ctx.topology.interior
    # the crack faces of every local facet (a facet's cohesive springs live on the rank
    # that assembles it, its faces on every rank holding its two sub-blocks)
    potential = np.flatnonzero(fracture) if fracture is not None else np.zeros(0, np.int64)
    surface = create_contact_surface(
        ctx.topology, np.flatnonzero(precrack), potential, boundary=ctx.scene.contact.boundary
    )
    contact = create_contact_term(ctx, surface)
    if cohesive is not None and fracture is not None:
        rows = np.flatnonzero(fracture & interior.assemble)  # the cohesive springs' facets
        if ctx.scene.cohesive.layout == "vertex":
            rows = np.repeat(rows, 2)
        contact.link_cohesive(cohesive, rows)
    return contact
