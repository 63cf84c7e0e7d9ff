# SPDX-License-Identifier: MIT
"""DDA fixed points: stiff springs from sub-block points to the ground (part of ``f_Γ``).

A fixed point ties the material point x of a sub-block to a prescribed displacement g(t)
with penalty stiffness k (DDA's fixed-point springs): energy ``½ k |T(x) a − g|²``, hence
``K += k Tᵀ T`` and ``f += k Tᵀ g``. With g = 0 the point is fixed; with g ≠ 0 the
displacement is prescribed.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, override

import numpy as np
import numpy.typing as npt

from ..context import SubBlockContext
from ..springs import GROUND, SpringSet, compute_spring_forces
from .base import Operator
from .spring_term import SpringTermBase

__all__ = ["FixedPointTerm", "create_fixed_points"]


def create_fixed_points(
    ctx: SubBlockContext, tag: int, stiffness: float
) -> SpringSet:
    """Fixed points at both ends of every boundary facet tagged ``tag`` (owned cells).

    Args:
        ctx: The context.
        tag: Facet tag of the supported boundary.
        stiffness: Penalty stiffness per point and direction [N/mm].
    """
    bnd = ctx.topology.boundary
    sel = np.flatnonzero(bnd.tags == tag)
    cells = np.repeat(bnd.cells[sel], 2)
    points = bnd.points[sel].reshape(-1, 2)
    n = points.shape[0]
    normals = np.repeat(bnd.normals[sel], 2, axis=0)
    k = np.full(n, stiffness)
    pairs = np.column_stack([cells, np.full(n, GROUND, dtype=np.int32)]).astype(np.int32)
    return SpringSet(pairs, points, normals, k, k.copy())


class FixedPointTerm(SpringTermBase):
    """Fixed points with optional prescribed displacements ``g(points, t)``."""

    name: ClassVar[str] = "fixed_points"
    operator: ClassVar[Operator] = Operator.STIFFNESS

    def __init__(
        self,
        ctx: SubBlockContext,
        springs: SpringSet,
        prescribed: Callable[[npt.NDArray[np.float64], float], npt.NDArray[np.float64]]
        | None = None,
    ) -> None:
        super().__init__(ctx, springs)
        self._prescribed = prescribed
        count = ctx.comm.allreduce(springs.size)
        if count == 0:
            raise ValueError("the supported boundary has no fixed points: check its facet tag")
        self._count = count

    @override
    def targets(self, time: float) -> npt.NDArray[np.float64] | None:
        if self._prescribed is None:
            return None
        return self._prescribed(self.springs.points, time)

    @override
    def rhs(self, time: float) -> npt.NDArray[np.float64] | None:
        g = self.targets(time)
        if g is None:
            return None
        return compute_spring_forces(
            self.springs, self.ctx.topology.centroids, self.ctx.cell_blocks, g,
            self.ctx.num_local_dofs,
        )

    @override
    def describe(self) -> dict[str, Any]:
        return {"points": self._count, "prescribed": self._prescribed is not None}
