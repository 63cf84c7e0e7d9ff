# SPDX-License-Identifier: MIT
"""Assemble the sub-block system (Eq. 3) from its terms and solve it with PETSc.

The matrix layout comes from dolfinx: the sparsity pattern of the bulk UFL forms (one 6×6
block per sub-block) is extended with the sub-block pairs the spring terms couple
(``SparsityPattern.insert``) before the PETSc matrix is created. A term that couples
blocks of different ranks that are no ghosts of each other (a load pattern's points,
:meth:`TermBase.remote_couplings`) gets them preallocated through a column index map with
those blocks as extra ghosts. Vectors are dolfinx ghosted PETSc vectors.
"""

from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve.stepsize import StepFailure
from cdbbm_fx.subblocks.context import SubBlockContext
from cdbbm_fx.terms.base import Operator, TermBase, UFLTermBase

__all__ = [
    "ExtendedResidual",
    "LinearSolver",
    "ReusedFactorSolver",
    "SingularSystemError",
    "SubBlockSystem",
    "TermTimer",
    "check_nonsingular",
    "create_lu_ksp",
]

#: MPI tag of the index map that adds remote columns (:meth:`SubBlockSystem.create_matrix`).
INDEX_MAP_TAG = 4217


class SingularSystemError(StepFailure):
    """The LU found the operator singular (MUMPS null pivots): no meaningful solution."""


def create_lu_ksp(comm: Any, *, prefix: str, lu_package: str,
                  configure: Callable[[Any], None] | None = None,
                  detect_singular: bool = False) -> Any:
    """A PETSc KSP preconditioned by a direct LU of ``lu_package``, options from ``prefix``.

    Args:
        comm: Communicator.
        prefix: PETSc options prefix (e.g. ``cdbbm_``: ``-cdbbm_ksp_view``).
        lu_package: ``mumps``, ``superlu_dist`` or ``petsc``.
        configure: Sets the Krylov method (default: ``preonly``, a plain direct solve),
            called before the options database is read.
        detect_singular: Turn on MUMPS's null-pivot detection (``ICNTL(24) = 1``, under
            ``prefix`` unless the options database sets it) for :func:`check_nonsingular`.
    """
    from petsc4py import PETSc

    if detect_singular and lu_package == "mumps":
        options = PETSc.Options()
        if not options.hasName(f"{prefix}mat_mumps_icntl_24"):
            options.setValue(f"{prefix}mat_mumps_icntl_24", 1)
    ksp = PETSc.KSP().create(comm)
    ksp.setOptionsPrefix(prefix)
    ksp.setType("preonly")
    if configure is not None:
        configure(ksp)
    pc = ksp.getPC()
    pc.setType("lu")
    if lu_package != "petsc":
        pc.setFactorSolverType(lu_package)
    ksp.setFromOptions()
    return ksp


def check_nonsingular(ksp: Any) -> None:
    """Raise :class:`SingularSystemError` if the LU of ``ksp`` met null pivots (collective).

    MUMPS with ``ICNTL(24) = 1`` (:func:`create_lu_ksp` ``detect_singular``) counts the
    pivots below its threshold in ``INFOG(28)`` and solves around them, returning one of
    many solutions; a body nothing holds gives three (its rigid motions). Without the
    detection it divides by round-off instead (a floating block: −1.9e5 mm). Other
    packages are not checked.
    """
    pc = ksp.getPC()
    if pc.getType() != "lu" or pc.getFactorSolverType() != "mumps":
        return
    nulls = int(pc.getFactorMatrix().getMumpsInfog(28))
    if nulls > 0:
        raise SingularSystemError(
            f"the stiffness matrix is singular: the LU (MUMPS) found {nulls} null pivot(s), "
            "e.g. a body that no support, contact or inertia holds; its solution would be "
            "meaningless (check the supports, or run with effects.inertia = true)")


class TermTimer:
    """Wall time spent per term and per phase [s] (summed over calls on this rank)."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    def add(self, key: str, seconds: float) -> None:
        """Add ``seconds`` to ``key``."""
        self.seconds[key] += seconds

    def max_over_ranks(self, comm: Any) -> dict[str, float]:
        """The per-key maximum over ranks (the figure that bounds wall time)."""
        keys = sorted(set().union(*comm.allgather(set(self.seconds))))
        from mpi4py import MPI

        return {k: comm.allreduce(self.seconds.get(k, 0.0), op=MPI.MAX) for k in keys}


class SubBlockSystem:
    """Matrices and vectors of the terms of one model.

    Args:
        ctx: The context.
        terms: The active terms (only those the scene calls for).
        timer: Where assembly times go.
    """

    def __init__(self, ctx: SubBlockContext, terms: Sequence[TermBase], timer: TermTimer) -> None:
        self.ctx = ctx
        self.terms = list(terms)
        self.timer = timer
        self._pattern_forms = [
            t.bilinear_form for t in self.terms if isinstance(t, UFLTermBase) and t.bilinear_form
        ]
        if not self._pattern_forms:
            raise ValueError("the sub-block system needs at least one bulk (UFL) term")
        self.has_mass = any(t.operator is Operator.MASS for t in self.terms)

    def create_matrix(self) -> Any:
        """A PETSc matrix with room for every term's couplings.

        The bulk forms' pattern (one 6×6 block per sub-block) extended with the cell pairs
        of :meth:`TermBase.coupled_cells`, and, where a term couples blocks of other ranks
        (:meth:`TermBase.remote_couplings`), with those (:meth:`_remote_pattern`).
        """
        from dolfinx import cpp as _cpp
        from dolfinx import fem

        t0 = time.perf_counter()
        comm = self.ctx.comm
        remote = np.concatenate([t.remote_couplings() for t in self.terms]
                                + [np.zeros((0, 2), np.int64)])
        if comm.size > 1 and comm.allreduce(remote.shape[0]) > 0:
            pattern = self._remote_pattern(remote)
        else:
            pattern = fem.create_sparsity_pattern(self._pattern_forms[0])
        pairs = [t.coupled_cells() for t in self.terms]
        pairs_all = np.concatenate([p for p in pairs if p.size] or [np.zeros((0, 2), np.int32)])
        if pairs_all.size:
            blocks = self.ctx.cell_blocks[pairs_all]
            blocks = np.unique(np.sort(blocks, axis=1), axis=0).astype(np.int32)
            for bi, bj in blocks:  # one-off set-up; assembly itself is vectorised
                pattern.insert(np.array([bi, bj], np.int32), np.array([bi, bj], np.int32))
        pattern.finalize()
        A = _cpp.la.petsc.create_matrix(comm, pattern)
        A.setOption(A.Option.NEW_NONZERO_ALLOCATION_ERR, True)
        self.timer.add("setup:matrix", time.perf_counter() - t0)
        return A

    def _remote_pattern(self, remote: npt.NDArray[np.int64]) -> Any:
        """The bulk pattern with room for the global block pairs ``remote`` ``(n, 2)``.

        Its column index map is the sub-block space's with the column blocks that are not
        local here as extra ghosts, appended after the space's own: the local indices of
        the space stay valid for the other terms (``setValuesLocal``), and the remote
        columns count as off-diagonal entries of their rows in the preallocation.
        """
        from dolfinx import cpp as _cpp
        from dolfinx import fem

        comm, V = self.ctx.comm, self.ctx.V
        im, bs = V.dofmap.index_map, V.dofmap.index_map_bs
        columns = np.unique(remote[:, 1])
        extra = columns[im.global_to_local(columns) < 0]
        starts = np.array(comm.allgather(int(im.local_range[0])), dtype=np.int64)
        owners = (np.searchsorted(starts, extra, side="right") - 1).astype(np.int32)
        column_map = _cpp.common.IndexMap(
            comm, im.size_local, np.concatenate([im.ghosts, extra]).astype(np.int64),
            np.concatenate([im.owners, owners]).astype(np.int32), INDEX_MAP_TAG)
        pattern = _cpp.la.SparsityPattern(comm, [im, column_map], [bs, bs])
        fem.build_sparsity_pattern(pattern, self._pattern_forms[0])
        rows = im.global_to_local(remote[:, 0])
        cols = column_map.global_to_local(remote[:, 1])
        if np.any(rows < 0) or np.any(rows >= im.size_local):
            raise RuntimeError("a remote coupling's row block is not owned by its rank")
        for row, col in zip(rows, cols, strict=True):  # a few pairs, once
            pattern.insert(np.array([row], np.int32), np.array([col], np.int32))
        return pattern

    def assemble(self, A: Any, operator: Operator) -> Any:
        """Zero ``A`` and assemble every term of ``operator`` into it."""
        A.zeroEntries()
        for term in self.terms:
            if term.operator is operator:
                t0 = time.perf_counter()
                term.add_matrix(A)
                self.timer.add(f"assemble:{term.name}", time.perf_counter() - t0)
        A.assemble()
        return A

    def stored_energy(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        """Energy stored in every stiffness term at ``unknowns`` [N·mm] (collective).

        Each term's own :meth:`~cdbbm_fx.terms.base.TermBase.energy` (strains, spring
        openings): free of the round-off of ½ aᵀKa under large rigid motions.
        """
        return sum(self.ctx.comm.allreduce(term.energy(unknowns, time)) for term in self.terms
                   if term.operator is Operator.STIFFNESS)

    def create_vector(self) -> Any:
        """A ghosted PETSc vector in the layout of the sub-block space."""
        from dolfinx.fem import petsc as fem_petsc

        return fem_petsc.create_vector(self.ctx.V)

    def assemble_rhs(self, b: Any, t: float) -> Any:
        """Assemble the external right-hand side f(t) [N] into the ghosted vector ``b``."""
        from petsc4py import PETSc

        local = np.zeros(self.ctx.num_local_dofs)
        for term in self.terms:
            t0 = time.perf_counter()
            contribution = term.rhs(t)
            if contribution is not None:
                local += contribution
                self.timer.add(f"rhs:{term.name}", time.perf_counter() - t0)
        with b.localForm() as loc:
            loc.array[:] = local
        b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        return b


class ExtendedResidual:
    """Residual ``b − A x`` of the owned rows, summed in extended precision.

    Penalty springs (k ≈ 10³ E·B) make the sub-block system ill-conditioned (κ ≈ 1e9–1e11,
    measured), so a plain LU solution carries relative errors of ~1e-7 that differ between
    serial and parallel runs (different orderings). Refining with residuals computed in
    ``numpy.longdouble`` (80-bit on x86-64) drives the solution to its correctly rounded
    value (classic mixed-precision iterative refinement; Higham, *Accuracy and Stability of
    Numerical Algorithms*, ch. 12), so serial and ``mpirun -n N`` agree to ~1e-11.

    Columns of another rank that are no ghosts here (a control's remote couplings,
    :meth:`TermBase.remote_couplings`) take their values by a scatter of the vector.

    Args:
        A: Assembled PETSc matrix (MPIAIJ or SeqAIJ).
        V: The dolfinx function space of its rows and columns.
    """

    def __init__(self, A: Any, V: Any) -> None:
        from petsc4py import PETSc

        import scipy.sparse as sp

        indptr, cols, vals = A.getValuesCSR()
        im, bs = V.dofmap.index_map, V.dofmap.index_map_bs
        n_blocks = im.size_local + im.num_ghosts
        local_globals = im.local_to_global(np.arange(n_blocks, dtype=np.int32))
        scalar_globals = (local_globals[:, None] * bs + np.arange(bs)).ravel()
        order = np.argsort(scalar_globals)
        pos = np.searchsorted(scalar_globals[order], cols)
        pos = np.minimum(pos, order.size - 1)
        local = scalar_globals[order][pos] == cols
        index = order[pos]
        # the remote columns go after the local ones, in the order of their global index
        self._remote = np.unique(cols[~local]).astype(PETSc.IntType)
        index[~local] = n_blocks * bs + np.searchsorted(self._remote, cols[~local])
        self._scatter: Any = None
        if A.getComm().tompi4py().allreduce(int(self._remote.size)) > 0:  # collective
            template = A.createVecRight()
            self._gathered = PETSc.Vec().createSeq(self._remote.size, comm=PETSc.COMM_SELF)
            wanted = PETSc.IS().createGeneral(self._remote, comm=PETSc.COMM_SELF)
            self._scatter = PETSc.Scatter().create(template, wanted, self._gathered, None)
            template.destroy()
            wanted.destroy()
        self.num_owned = im.size_local * bs
        self.matrix = sp.csr_matrix(
            (vals.astype(np.longdouble), index, indptr),
            shape=(self.num_owned, n_blocks * bs + self._remote.size),
        )

    def compute(self, b_owned: Any, x_local: Any, x: Any = None) -> Any:
        """``b − A x`` on the owned rows, rounded to float64 (collective with remote columns).

        Args:
            b_owned: The right-hand side's owned entries.
            x_local: The solution's owned and ghost entries (local form).
            x: The solution's PETSc vector, needed where the matrix has remote columns.
        """
        values = x_local
        if self._scatter is not None:
            from petsc4py import PETSc

            if x is None:
                raise ValueError("this matrix couples remote columns: pass the vector x")
            self._scatter.scatter(x, self._gathered, addv=PETSc.InsertMode.INSERT,
                                  mode=PETSc.ScatterMode.FORWARD)
            values = np.concatenate([x_local, self._gathered.array])
        r = b_owned.astype(np.longdouble) - self.matrix @ values.astype(np.longdouble)
        return r.astype(np.float64)


class LinearSolver:
    """A PETSc KSP with an options prefix; direct LU by default (factorization reused).

    Each solve is polished by mixed-precision iterative refinement (:class:`ExtendedResidual`)
    with the same factorization. The options database can change the solver, e.g.
    ``-cdbbm_ksp_type cg -cdbbm_pc_type gamg``.

    Args:
        comm: Communicator.
        A: The assembled operator.
        V: The function space of A (for the refinement residual).
        prefix: PETSc options prefix.
        lu_package: ``mumps``, ``superlu_dist`` or ``petsc``.
        refinement_sweeps: Maximum refinement sweeps per solve (0 disables).
    """

    def __init__(
        self,
        comm: Any,
        A: Any,
        V: Any,
        *,
        prefix: str,
        lu_package: str,
        refinement_sweeps: int = 3,
    ) -> None:

        self.ksp = create_lu_ksp(comm, prefix=prefix, lu_package=lu_package,
                                 detect_singular=True)
        self.V = V
        self.refinement_sweeps = refinement_sweeps
        self.solves = 0
        self.refinements = 0
        self.set_operator(A)

    def set_operator(self, A: Any) -> None:
        """Use a new (or changed) operator: the next solve refactorizes."""
        self.ksp.setOperators(A)
        self._residual = ExtendedResidual(A, self.V) if self.refinement_sweeps else None

    def solve(self, b: Any, x: Any) -> None:
        """Solve ``A x = b`` (then refine); raise if PETSc reports divergence."""
        from petsc4py import PETSc

        self.ksp.solve(b, x)
        self._check()
        check_nonsingular(self.ksp)
        if self._residual is not None:
            r, dx = b.duplicate(), b.duplicate()
            for _ in range(self.refinement_sweeps):
                x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
                with x.localForm() as x_local:
                    r.array[:] = self._residual.compute(b.array, x_local.array, x)
                self.ksp.solve(r, dx)
                self._check()
                x.axpy(1.0, dx)
                self.refinements += 1
                if dx.norm() <= 1e-15 * x.norm():
                    break
            r.destroy()
            dx.destroy()
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self.solves += 1

    def _check(self) -> None:
        reason = self.ksp.getConvergedReason()
        if reason < 0:
            raise RuntimeError(f"linear solve failed: KSP converged reason {reason}")

    def destroy(self) -> None:
        """Free the KSP."""
        self.ksp.destroy()


class ReusedFactorSolver:
    """Solve with a changing operator, reusing the LU factorization of an earlier one.

    The operator of crack growth differs from the last factorized one only in the few
    springs whose state changed since: a low-rank change. GMRES preconditioned by the old
    LU converges in at most (rank of the change + 1) iterations; when it needs more than
    ``max_krylov`` iterations (or fails), the current operator is factorized instead.

    Args:
        comm: Communicator.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        max_krylov: GMRES iterations above which the operator is refactorized.
        rtol: GMRES relative tolerance.
    """

    def __init__(
        self, comm: Any, *, prefix: str, lu_package: str, max_krylov: int = 25,
        rtol: float = 1e-12,
    ) -> None:

        def gmres(ksp: Any) -> None:
            ksp.setType("gmres")
            ksp.setTolerances(rtol=rtol, atol=0.0, max_it=max_krylov)
            ksp.setGMRESRestart(max_krylov + 1)

        self.ksp = create_lu_ksp(comm, prefix=prefix, lu_package=lu_package, configure=gmres,
                                 detect_singular=True)
        self.max_krylov = max_krylov
        self._P: Any = None
        self.factorizations = 0
        self.factor_seconds = 0.0  # time of the factorizations [s]
        self.krylov_iterations = 0
        self.solves = 0

    def _refactor(self, A: Any) -> None:
        t0 = time.perf_counter()
        if self._P is not None:
            self._P.destroy()
        self._P = A.duplicate(copy=True)
        self.ksp.getPC().setReusePreconditioner(False)
        self.ksp.setOperators(A, self._P)
        self.ksp.setUp()
        check_nonsingular(self.ksp)
        self.ksp.getPC().setReusePreconditioner(True)
        self.factorizations += 1
        self.factor_seconds += time.perf_counter() - t0

    def solve(self, A: Any, b: Any, x: Any, *, initial_guess: bool = False) -> None:
        """Solve ``A x = b``; x starts from zero, or from its value with ``initial_guess``."""
        from petsc4py import PETSc

        if self._P is None:
            self._refactor(A)
        self.ksp.setOperators(A, self._P)
        self.ksp.setInitialGuessNonzero(initial_guess)
        if not initial_guess:
            x.set(0.0)
        self.ksp.solve(b, x)
        its = self.ksp.getIterationNumber()
        self.krylov_iterations += its
        if self.ksp.getConvergedReason() < 0:
            self._refactor(A)
            self.ksp.setInitialGuessNonzero(False)
            x.set(0.0)
            self.ksp.solve(b, x)
            self.krylov_iterations += self.ksp.getIterationNumber()
            reason = self.ksp.getConvergedReason()
            if reason < 0:
                raise RuntimeError(f"linear solve failed after refactorization: reason {reason}")
        elif its > self.max_krylov // 2:
            self._refactor(A)  # the next solves start from a fresh factorization
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        self.solves += 1

    def destroy(self) -> None:
        """Free the KSP and the stored operator."""
        self.ksp.destroy()
        if self._P is not None:
            self._P.destroy()
