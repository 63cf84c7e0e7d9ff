# SPDX-License-Identifier: MIT
r"""Solves with an LU factorization plus a low-rank update of the springs that changed.

During crack growth the operator differs from the last factorized one, :math:`A_0`, only in
the cohesive springs whose stiffness changed since. A spring's matrix is
:math:`k_n u_n u_n^T + k_s u_t u_t^T` (Eqs. 28–30), with the 12-vectors
:math:`u = G^T n` and :math:`u = G^T t` on the DOFs of its two sub-blocks, so

.. math::

    A = A_0 + U C U^T, \qquad C = \mathrm{diag}(\Delta k_n, \Delta k_s)

for the changed springs, and the Sherman–Morrison–Woodbury identity solves with the old LU:

.. math::

    A^{-1} b = y - Z C (I + U^T Z C)^{-1} U^T y, \qquad y = A_0^{-1} b,\ Z = A_0^{-1} U.

The columns of :math:`Z` are computed once per spring and factorization (one triangular
solve each) and kept; a solve then costs one triangular solve and a small dense system,
where GMRES preconditioned by the old LU needs about (rank + 1) of them. The operator is
refactorized when more than ``max_springs`` springs have changed since the last
factorization.

Serial only: the dense :math:`Z` block lives on one process. Under MPI the stepper uses
:class:`cdbbm_fx.solve.system.ReusedFactorSolver` instead.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve.system import check_nonsingular, create_lu_ksp
from cdbbm_fx.subblocks.kinematics import displacement_modes
from cdbbm_fx.subblocks.springs import NUM_UNKNOWNS, SpringSet

__all__ = ["SpringDirections", "SpringLowRankSolver", "compute_spring_directions",
           "solve_columns", "spring_blocks"]


def spring_blocks(dkn: npt.NDArray[np.float64], dks: npt.NDArray[np.float64],
                  kns: npt.NDArray[np.float64], ksn: npt.NDArray[np.float64]
                  ) -> npt.NDArray[np.float64]:
    """The Woodbury update's C for r springs' 2×2 blocks, interleaved (2r, 2r) [N/mm].

    Row and column 2i are spring i's normal force and opening, 2i + 1 its shear ones:
    ``[[Δk_n, k_ns], [k_sn, Δk_s]]`` per spring (``k_ns = ∂f_n/∂δ_s``), zero elsewhere.
    """
    r = dkn.size
    C = np.zeros((2 * r, 2 * r))
    i = np.arange(r)
    C[2 * i, 2 * i], C[2 * i, 2 * i + 1] = dkn, kns
    C[2 * i + 1, 2 * i], C[2 * i + 1, 2 * i + 1] = ksn, dks
    return C


def solve_columns(ksp: Any, E: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """``A⁻¹ E`` for dense columns ``E`` (n, j) with the LU of a set-up serial ``ksp``.

    One multiple-right-hand-side solve (``MatMatSolve``).

    Raises:
        RuntimeError: If the solution is not finite.
    """
    from petsc4py import PETSc

    n, j = E.shape
    B = PETSc.Mat().createDense((n, j), comm=PETSc.COMM_SELF)
    B.setUp()
    B.getDenseArray()[:] = E
    B.assemble()
    X = B.duplicate()
    ksp.getPC().getFactorMatrix().matSolve(B, X)
    Z = np.array(X.getDenseArray(readonly=True), dtype=np.float64, copy=True)
    B.destroy()
    X.destroy()
    if not np.all(np.isfinite(Z)):
        raise RuntimeError("LU solve of the spring columns is not finite")
    return Z


class SpringDirections:
    """The 12-vectors of a set of two-cell springs on their local DOFs.

    Attributes:
        dofs: ``(n, 12)`` local scalar DOFs (cell i, then cell j).
        normal: ``(n, 12)`` :math:`u_n` (opening δ_n = u_n · a).
        shear: ``(n, 12)`` :math:`u_t` (opening δ_s = u_t · a).
    """

    def __init__(self, dofs: npt.NDArray[np.int64], normal: npt.NDArray[np.float64],
                 shear: npt.NDArray[np.float64]) -> None:
        self.dofs, self.normal, self.shear = dofs, normal, shear


def compute_spring_directions(
    springs: SpringSet, centroids: npt.NDArray[np.float64], cell_blocks: npt.NDArray[np.int32]
) -> SpringDirections:
    """Directions ``u_n, u_t`` of every spring (two-cell springs only; sign irrelevant).

    Args:
        springs: The springs (their stiffness is not used).
        centroids: Barycentres of all local cells ``(num_local, 2)`` [mm].
        cell_blocks: DOF block of every local cell.
    """
    ci, cj = springs.cells[:, 0], springs.cells[:, 1]
    Ti = displacement_modes(springs.points, centroids[ci])  # (n, 2, 6)
    Tj = displacement_modes(springs.points, centroids[cj])
    G = np.concatenate([Ti, -Tj], axis=2)  # (n, 2, 12): relative displacement u_i − u_j
    n = springs.normals
    t = np.column_stack([-n[:, 1], n[:, 0]])
    local = np.arange(NUM_UNKNOWNS)
    dofs = np.concatenate([cell_blocks[ci][:, None] * NUM_UNKNOWNS + local,
                           cell_blocks[cj][:, None] * NUM_UNKNOWNS + local], axis=1)
    return SpringDirections(dofs.astype(np.int64), np.einsum("nki,nk->ni", G, n),
                            np.einsum("nki,nk->ni", G, t))


def low_rank_applies(ctx: Any, cohesive: Any) -> bool:
    """Whether the Woodbury path can follow a run.

    It needs one rank, no contact (contact changes the operator too) and a cohesive law
    whose tangent changes are diagonal in (n, t) (not the coupled law).
    """
    return (ctx.comm.size == 1 and not ctx.scene.effects.contact
            and not cohesive.law.coupled)


class SpringLowRankSolver:
    """LU of a reference operator, and Woodbury updates for the springs changed since.

    Args:
        comm: Communicator (one process).
        directions: The spring directions (:func:`compute_spring_directions`).
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        max_springs: Changed springs above which the operator is refactorized.
        batched: Solve the columns of the springs new to an update together (one
            multiple-right-hand-side solve) instead of one by one.
    """

    def __init__(self, comm: Any, directions: SpringDirections, *, prefix: str,
                 lu_package: str, max_springs: int = 24, batched: bool = False) -> None:
        if comm.size > 1:
            raise RuntimeError("SpringLowRankSolver is serial; use ReusedFactorSolver under MPI")
        self.ksp = create_lu_ksp(comm, prefix=prefix, lu_package=lu_package,
                                 detect_singular=True)
        self.directions = directions
        self.max_springs = max_springs
        self.batched = batched
        self._P: Any = None
        self._ref: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None = None
        self._Zbuf = np.zeros((0, 0))
        self._springs = np.zeros(0, dtype=np.int64)
        self._count = 0
        self._rhs: Any = None
        self._sol: Any = None
        self.factorizations = 0
        self.solves = 0
        self.krylov_iterations = 0  # none: kept for the summary's counters

    def changed(self, k_normal: npt.NDArray[np.float64],
                k_shear: npt.NDArray[np.float64]) -> npt.NDArray[np.int64]:
        """Springs whose stiffness differs from the factorized operator's."""
        if self._ref is None:
            return np.arange(k_normal.size)
        return np.flatnonzero((k_normal != self._ref[0]) | (k_shear != self._ref[1]))

    def needs_factorization(self, k_normal: npt.NDArray[np.float64],
                            k_shear: npt.NDArray[np.float64]) -> bool:
        """Whether :meth:`factor` must be called before :meth:`solve` with these springs.

        True before the first factorization and when the springs changed since the last
        one, with those already in the update, are more than ``max_springs``.
        """
        if self._ref is None:
            return True
        new = np.setdiff1d(self.changed(k_normal, k_shear), self._springs[: self._count])
        return self._count + new.size > self.max_springs

    def factor(self, A: Any, k_normal: npt.NDArray[np.float64],
               k_shear: npt.NDArray[np.float64]) -> None:
        """Factorize ``A``, the operator with spring stiffnesses ``k_normal, k_shear``."""
        if self._P is not None:
            self._P.destroy()
        self._P = A.duplicate(copy=True)
        self.ksp.setOperators(self._P)
        self.ksp.setUp()
        check_nonsingular(self.ksp)
        self._ref = (k_normal.copy(), k_shear.copy())
        if self._rhs is None:
            self._rhs, self._sol = self._P.createVecs()
            n = self._rhs.getLocalSize()
            # Z = A0⁻¹ U, two columns (normal, shear) per spring in the update
            self._Zbuf = np.zeros((n, 2 * self.max_springs))
        self._springs = np.zeros(self.max_springs, dtype=np.int64)
        self._count = 0
        self.batches: list[int] = []  # sizes of the batched column solves, in order
        self.factorizations += 1

    def _lu_solve(self, values: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        self._rhs.array[:] = values
        self.ksp.solve(self._rhs, self._sol)
        reason: Any = self.ksp.getConvergedReason()
        if reason < 0:
            raise RuntimeError(f"LU solve failed: KSP converged reason {reason}")
        return np.array(self._sol.array, copy=True)

    def lu_solve(self, b: Any) -> npt.NDArray[np.float64]:
        """``A_0⁻¹ b`` with the factorized operator (``b`` a PETSc vector)."""
        return self._lu_solve(b.array)

    def _add_springs(self, springs: npt.NDArray[np.int64]) -> None:
        """Compute the Z columns of the springs not in the update yet."""
        d, m = self.directions, self.max_springs
        if self.batched:
            self._add_springs_batched(np.setdiff1d(springs, self._springs[: self._count]))
            return
        for s in np.setdiff1d(springs, self._springs[: self._count]):
            if self._count >= m:
                raise RuntimeError("more changed springs than max_springs: factor() first")
            for col, u in ((self._count, d.normal[s]), (m + self._count, d.shear[s])):
                e = np.zeros(self._Zbuf.shape[0])
                np.add.at(e, d.dofs[s], u)
                self._Zbuf[:, col] = self._lu_solve(e)
            self._springs[self._count] = s
            self._count += 1

    def _add_springs_batched(self, new: npt.NDArray[np.int64]) -> None:
        d, m = self.directions, self.max_springs
        if new.size == 0:
            return
        if self._count + new.size > m:
            raise RuntimeError("more changed springs than max_springs: factor() first")
        n, j = self._Zbuf.shape[0], 2 * new.size
        E = np.zeros((n, j))
        for k, s in enumerate(new):
            np.add.at(E[:, 2 * k], d.dofs[s], d.normal[s])
            np.add.at(E[:, 2 * k + 1], d.dofs[s], d.shear[s])
        Z = solve_columns(self.ksp, E)
        self.batches.append(int(new.size))
        for k, s in enumerate(new):
            self._Zbuf[:, self._count] = Z[:, 2 * k]
            self._Zbuf[:, m + self._count] = Z[:, 2 * k + 1]
            self._springs[self._count] = s
            self._count += 1

    def update_state(self) -> dict[str, npt.NDArray[Any]]:
        """The reference stiffnesses and the update's springs, in their columns' order.

        For the batched solver; empty before the first factorization.
        """
        if self._ref is None:
            return {}
        return {"ref_normal": self._ref[0].copy(), "ref_shear": self._ref[1].copy(),
                "springs": self._springs[: self._count].copy(),
                "batches": np.array(self.batches, dtype=np.int64)}

    def replay(self, state: Any, A: Any) -> None:
        """Rebuild :meth:`update_state` (bit for bit, serial).

        Factorizes ``A`` (the operator at the reference stiffnesses) and solves the same
        batches of columns.
        """
        self.factor(A, np.asarray(state["ref_normal"]), np.asarray(state["ref_shear"]))
        springs = np.asarray(state["springs"], dtype=np.int64)
        sizes = np.asarray(state["batches"], dtype=np.int64)
        for batch in np.split(springs, np.cumsum(sizes)[:-1]) if sizes.size else []:
            self._add_springs_batched(batch)

    def solve(self, k_normal: npt.NDArray[np.float64], k_shear: npt.NDArray[np.float64],
              b: Any, x: Any, *, y: npt.NDArray[np.float64] | None = None) -> None:
        """Solve ``A x = b`` for the operator with spring stiffnesses ``k_normal, k_shear``.

        ``b`` and ``x`` are PETSc vectors (serial); ``y``: :meth:`lu_solve` of ``b`` if
        already known (a fixed right-hand side). Call :meth:`factor` first when
        :meth:`needs_factorization` says so. Springs of the update whose stiffness is back
        at the reference value have Δk = 0 and drop out.
        """
        from petsc4py import PETSc

        assert self._ref is not None, "factor() first"
        y = self._lu_solve(b.array) if y is None else np.array(y, copy=True)
        self._add_springs(self.changed(k_normal, k_shear))
        r, m = self._count, self.max_springs
        if r:
            sp, Uy, UZ = self._projections(y)
            c = np.concatenate([k_normal[sp] - self._ref[0][sp], k_shear[sp] - self._ref[1][sp]])
            w = c * np.linalg.solve(np.eye(c.size) + UZ * c[None, :], Uy)
            # einsum, not BLAS: a threaded GEMV stalls on a busy 2-core machine (measured
            # 10 ms against 1 ms); only the 2r columns in use
            y -= np.einsum("ij,j->i", self._Zbuf[:, :r], w[:r])
            y -= np.einsum("ij,j->i", self._Zbuf[:, m:m + r], w[r:])
        x.array[:] = y
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self.solves += 1

    def _projections(self, y: npt.NDArray[np.float64]) -> tuple[
            npt.NDArray[np.int64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """``(springs, Uᵀy, UᵀZ)`` of the update's springs (2r rows: normal, then shear)."""
        r, m = self._count, self.max_springs
        d, sp = self.directions, self._springs[:r]
        cols = np.concatenate([np.arange(r), m + np.arange(r)])
        dofs = np.concatenate([d.dofs[sp], d.dofs[sp]])  # (2r, DOFs of a spring)
        u = np.concatenate([d.normal[sp], d.shear[sp]])
        Uy = np.einsum("rk,rk->r", u, y[dofs])
        UZ = np.einsum("rk,rkc->rc", u, self._Zbuf[dofs][:, :, cols])  # Uᵀ Z (2r, 2r)
        return sp, Uy, UZ

    def destroy(self) -> None:
        """Free the KSP and the stored operator."""
        self.ksp.destroy()
        for obj in (self._P, self._rhs, self._sol):
            if obj is not None:
                obj.destroy()
