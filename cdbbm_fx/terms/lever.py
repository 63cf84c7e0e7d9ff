# SPDX-License-Identifier: MIT
"""The MMB lever as a DDA-style penalty constraint on a linear combination of displacements.

The MMB lever (paper Sec. 7.4, Fig. 20) is far stiffer than the beam (E0 = 700 GPa against
70 GPa, and much deeper). Treated as rigid and massless, it is hinged to the upper arm at
the loaded end (0, h), rests on the beam at mid-span (L, h) and is loaded at distance c
beyond the saddle. Its kinematics make the load-point displacement a fixed combination

    V = (c/L)·v(0, h) − ((c+L)/L)·v(L, h)        (v: displacement in y; V > 0 opens)

and its statics load the beam with P·c/L up at (0, h) and P·(c+L)/L down at (L, h)
(P_I = (3c−L)/(4L)·P, P_II = (c+L)/L·P, Eq. 49). A penalty spring of stiffness k on the
combination, energy ``½ k (C a − V(t))²`` with ``C a = Σ w_k e_kᵀ T_k a_k``, prescribes V
as DDA prescribes a fixed point, and P = k (V(t) − C a). Both points sit on sub-blocks
of this rank: the term is serial-only.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar, override

import numpy as np
import numpy.typing as npt

from ..context import SubBlockContext
from ..kinematics import NUM_UNKNOWNS, displacement_modes
from .base import Operator, TermBase
from .spring_term import add_coo_to_petsc

__all__ = ["LeverTerm"]


class LeverTerm(TermBase):
    """Penalty on ``Σ w_k e_k·u(x_k) = V(t)`` (a rigid lever's load point).

    Args:
        ctx: The context.
        points: Material points x_k ``(m, 2)`` [mm].
        directions: Unit directions e_k ``(m, 2)``.
        weights: Weights w_k ``(m,)`` [-].
        stiffness: Penalty k [N/mm].
        prescribed: V(t) [mm] as a function of time [ms].
    """

    name: ClassVar[str] = "lever"
    operator: ClassVar[Operator] = Operator.STIFFNESS

    def __init__(
        self,
        ctx: SubBlockContext,
        points: npt.NDArray[np.float64],
        directions: npt.NDArray[np.float64],
        weights: npt.NDArray[np.float64],
        stiffness: float,
        prescribed: Callable[[float], float],
    ) -> None:
        super().__init__(ctx)
        from ..topology import locate_points

        if ctx.comm.size > 1:
            raise NotImplementedError(
                "the MMB lever couples points that may sit on different MPI ranks: run the "
                "MMB on one rank (without mpirun)"
            )
        hits = locate_points(ctx.msh, ctx.topology, np.asarray(points, dtype=np.float64))
        sel = np.flatnonzero(hits.unique)
        if sel.size != len(points):
            raise ValueError("the lever's points are not inside the mesh")
        order = np.argsort(hits.point_index[sel])
        self.cells = hits.cells[sel][order].astype(np.int32)
        self.points = np.asarray(points, dtype=np.float64)
        T = displacement_modes(self.points, ctx.topology.centroids[self.cells])  # (m, 2, 6)
        rows = np.einsum("m,mi,mij->mj", np.asarray(weights, float), np.asarray(directions),
                         T)  # (m, 6): C restricted to each point's sub-block
        self._rows = rows
        self.stiffness = float(stiffness)
        self._prescribed = prescribed
        dofs = ctx.cell_blocks[self.cells][:, None] * NUM_UNKNOWNS + np.arange(NUM_UNKNOWNS)
        self._dofs = dofs.ravel()
        self._c = rows.ravel()

    @override
    def coupled_cells(self) -> npt.NDArray[np.int32]:
        c = self.cells
        return np.array([[c[i], c[j]] for i in range(c.size) for j in range(i + 1, c.size)],
                        dtype=np.int32).reshape(-1, 2)

    @override
    def add_matrix(self, A: Any) -> None:
        rows = np.repeat(self._dofs, self._dofs.size).astype(np.int32)
        cols = np.tile(self._dofs, self._dofs.size).astype(np.int32)
        values = self.stiffness * np.outer(self._c, self._c).ravel()
        add_coo_to_petsc(A, rows, cols, values, self.ctx.num_local_dofs)

    @override
    def rhs(self, time: float) -> npt.NDArray[np.float64] | None:
        f = np.zeros(self.ctx.num_local_dofs)
        np.add.at(f, self._dofs, self.stiffness * self._prescribed(time) * self._c)
        return f

    def displacement(self, unknowns: npt.NDArray[np.float64]) -> float:
        """The lever load-point displacement C a [mm]."""
        return float(np.dot(self._c, unknowns[self._dofs]))

    def load(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        """The lever load P = k (V(t) − C a) [N]."""
        return self.stiffness * (self._prescribed(time) - self.displacement(unknowns))

    @override
    def energy(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        return 0.5 * self.stiffness * (self.displacement(unknowns) - self._prescribed(time)) ** 2

    @override
    def describe(self) -> dict[str, Any]:
        return {"points": self.points.tolist(), "stiffness": self.stiffness}
