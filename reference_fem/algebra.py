# SPDX-License-Identifier: MIT
"""PETSc linear algebra of the FE reference: one matrix whose pattern holds the pairs.

The node-pair springs couple DOFs that the bulk form does not connect (the arms share no
node). The form's sparsity pattern is extended with the pair couplings *before* the PETSc
matrix is created (:func:`create_pair_matrix`), so bulk and springs live in one matrix
without reallocation. PETSc AIJ drops preallocated but unset entries at the final
assembly, so explicit zeros are written at every pair entry before the first assembly;
the assembled bulk matrix ``K_b`` (with the Dirichlet rows) is then copied into the
operator with ``SAME_NONZERO_PATTERN`` at every Newton iteration and only the pair values
are added (vectorised, ``setValuesLocalCSR``).

Serial runs (:data:`CONDENSED`, the default) do their Newton iterations in the condensed
space of :mod:`reference_fem.condensed`: a reference operator factorized once per
reference (one for most runs), the iterate as coefficients over the solutions of the
load pattern and of the pairs that left their reference block, an iteration a Woodbury
solve in the pairs' space; no vector of the mesh's size is solved for in an iteration
(:meth:`PairSystem.step` gives :func:`reference_fem.newton.solve_step` its iterate
space: :class:`~reference_fem.condensed.CondensedStep`, or :class:`FullStep` on u).

With ``CONDENSED = False`` serial runs iterate on u and do not factorize the operator at
every Newton iteration either: the bulk is linear and only the pairs change, so the LU of
an earlier operator is kept and the pairs changed since enter by a Woodbury update, the
columns of new pairs solved together, and the solution for the fixed load pattern f̂ is
solved once per factorization. The operator is assembled only when it is refactorized
(:meth:`PairSystem.operator` fills it on demand).

* Laws diagonal per pair (the paper's criterion law):
  :class:`cdbbm_fx.solve.lowrank.SpringLowRankSolver`, each pair a rank-2 change on its
  four DOFs, refactorized when more than :data:`MAX_PAIRS` (24) pairs have changed.
  Measured on the default FE DCB: 6 factorizations instead of 221, the history within
  2e-9 of the direct solves. 48, 64 and 96 (issue #14, CPU s, loaded machine) halve the
  factorizations of the default MMB (85 → 44, 34, 23; 14.8 → 12.9, 12.7, 12.4 s) and of
  the quick report's τc = 4 MPa variant (49 → 23, 12, 3; 10.2 → 8.3, 8.6, 8.3 s), not
  its σc = 50, τc = 100 MPa one (58 → 46, 40, 34; 12.6 → 13.0, 14.5, 14.0 s), nor the
  default DCB and ENF (4.4–5.8 s either way): 24 is kept, the condensed path is faster.
* The coupled law, whose consistent tangent has normal–shear cross terms:
  :class:`reference_fem.lowrank.CoupledPairSolver`, each pair a full, non-symmetric 2×2
  block, refactorized when more than :data:`COUPLED_MAX_PAIRS` pairs have changed
  (issue #14). On the MMB at dx = 0.125 mm (σc = τc = 220 MPa) 60–130 pairs change in the
  iteration after a burst (most iterations change 1–26); to Δ = 0.9 mm (145 steps, 766
  Newton iterations) 64 pairs gave 59 factorizations and 135 s CPU, 128 pairs 41 and
  131 s, the same history (the larger update costs about what the factorizations it
  saves cost; 64 keeps Z at 81 MB), where the direct path factorizes 766 times. The whole
  run (2007 iterations): 78 factorizations, 303 s CPU against 1085 s, loads within 1.6e-9
  of the peak.

MPI runs factorize at every iteration (MUMPS), the factorization timed apart from the
solves (``factorize``) and counted (:attr:`PairSystem.factorizations`): the rule is one
rank → condensed, more → this direct path (the condensed columns are dense on one
process).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx._compat import import_dolfinx
from cdbbm_fx.laws.bilinear import CohesiveState

from .interface import InterfaceSprings, SpringResponse

__all__ = ["CONDENSED", "COUPLED_MAX_PAIRS", "MAX_PAIRS", "FullStep", "PairSystem",
           "create_pair_matrix"]

#: Serial runs iterate in the condensed space of the changed pairs
#: (:mod:`reference_fem.condensed`); False: on u, with the Woodbury updates below.
CONDENSED = True

#: Changed pairs above which the diagonal laws' Woodbury update refactorizes (module
#: docstring).
MAX_PAIRS = 24

#: Changed pairs above which the coupled law's Woodbury update refactorizes (0: factorize
#: at every Newton iteration, the direct path). Measured on the MMB at dx = 0.125 mm
#: (module docstring).
COUPLED_MAX_PAIRS = 64


def create_pair_matrix(a_form: Any, springs: InterfaceSprings) -> Any:
    """A PETSc matrix with the pattern of ``a_form`` plus the node-pair couplings.

    Args:
        a_form: The compiled bulk bilinear form.
        springs: The springs (their pairs give the extra block couplings).

    Returns:
        An unassembled ``PETSc.Mat`` (block size 2).
    """
    import_dolfinx()
    import dolfinx
    from dolfinx import fem

    pattern = fem.create_sparsity_pattern(a_form)
    lo, up = springs.pairs.lower, springs.pairs.upper
    for pair in np.column_stack([lo, up]).astype(np.int32):  # set-up only, not a hot path
        pattern.insert(pair, pair)
    pattern.finalize()
    comm = _form_comm(a_form)
    return dolfinx.cpp.la.petsc.create_matrix(comm, pattern)


def _form_comm(a_form: Any) -> Any:
    """The MPI communicator of a compiled form's mesh."""
    return a_form.mesh.comm


class PairSystem:
    """Bulk matrix, operator, direct solver and residual of the split specimen.

    Args:
        a_form: Compiled bulk bilinear form.
        bcs: Homogeneous Dirichlet conditions.
        springs: Interface springs assembled on this rank.
        constrained: Mask over local unrolled DOFs fixed by ``bcs``.
        fhat: Load pattern (dolfinx Function).
        lu_package: PETSc direct solver package (``mumps``, ``superlu_dist``, ``petsc``).
        prefix: PETSc options prefix of the solver.
    """

    def __init__(
        self,
        a_form: Any,
        bcs: list[Any],
        springs: InterfaceSprings,
        constrained: npt.NDArray[np.bool_],
        fhat: Any,
        *,
        lu_package: str,
        prefix: str,
    ) -> None:
        import_dolfinx()
        from petsc4py import PETSc

        import scipy.sparse as sp
        from dolfinx import fem
        from dolfinx.fem import petsc as fpetsc

        self._sp = sp
        self._PETSc = PETSc
        V = fhat.function_space
        self.V = V
        imap = V.dofmap.index_map
        self.n_local = (imap.size_local + imap.num_ghosts) * 2
        self.n_owned = imap.size_local * 2
        self.springs = springs
        self.fhat = fhat
        self.constrained = constrained
        keep = ~(constrained[springs.rows] | constrained[springs.cols])
        self._rows = springs.rows[keep]
        self._cols = springs.cols[keep]
        self._keep = keep
        self._force_keep = ~constrained[springs.force_index]
        self._owned_constrained = np.flatnonzero(constrained[: self.n_owned]).astype(np.int32)

        A = create_pair_matrix(a_form, springs)
        A.zeroEntries()
        self._add_values(A, np.zeros(int(np.count_nonzero(keep))))
        fpetsc.assemble_matrix(A, a_form, bcs)  # type: ignore[arg-type]  # PETSc.Mat overload
        A.assemble()
        self.Kb = A.copy()
        self.A = A
        self.fspring = fem.Function(V)
        self.residual_fn = fem.Function(V)
        self.work = fem.Function(V)
        self.sol_a = fem.Function(V)
        self.sol_b = fem.Function(V)
        self.control = fem.Function(V)  # the opening control's functional (control.py)

        ksp = PETSc.KSP().create(V.mesh.comm)
        ksp.setOptionsPrefix(prefix)
        ksp.setOperators(A)
        ksp.setType("preonly")
        pc = ksp.getPC()
        pc.setType("lu")
        pc.setFactorSolverType(lu_package)
        ksp.setFromOptions()
        self.ksp = ksp
        self.fhat_norm = fhat.x.petsc_vec.norm()
        self.timings = {"springs": 0.0, "residual": 0.0, "assemble": 0.0, "factorize": 0.0,
                        "solve": 0.0}
        self._solves = 0
        # serial: the LU of an earlier operator and a Woodbury update of the pairs changed
        # since (module docstring); the coupled law's full 2×2 blocks by CoupledPairSolver
        self.lowrank: Any = None
        self._k: tuple[Any, ...] | None = None  # the operator's (k_n, k_s[, k_ns, k_sn])
        self._factorizations = 0  # of the direct path (the Woodbury path counts its own)
        self._refactor = False  # the direct path: the operator changed since its LU
        self._pending: npt.NDArray[np.float64] | None = None  # the Woodbury path's entries
        self.condensed: Any = None  # serial: the condensed Newton (reference_fem.condensed)
        if V.mesh.comm.size == 1 and CONDENSED:
            from cdbbm_fx.solve.system import create_lu_ksp

            from .condensed import CondensedPairs

            self.condensed = CondensedPairs(
                self, self.pair_directions(),
                create_lu_ksp(V.mesh.comm, prefix=prefix, lu_package=lu_package))
        elif V.mesh.comm.size == 1 and (COUPLED_MAX_PAIRS or not springs.law.coupled):
            from cdbbm_fx.solve.lowrank import SpringLowRankSolver

            from .lowrank import CoupledPairSolver

            directions = self.pair_directions()
            if springs.law.coupled:
                self.lowrank = CoupledPairSolver(
                    V.mesh.comm, directions, prefix=prefix, lu_package=lu_package,
                    max_springs=COUPLED_MAX_PAIRS, batched=True)
            else:
                self.lowrank = SpringLowRankSolver(
                    V.mesh.comm, directions, prefix=prefix, lu_package=lu_package,
                    max_springs=MAX_PAIRS, batched=True)
        self._fhat_solution: npt.NDArray[np.float64] | None = None  # A_0⁻¹ f̂

    def pair_directions(self) -> Any:
        """Every pair's unit opening directions on its four DOFs (fixed DOFs zero).

        A :class:`~cdbbm_fx.solve.lowrank.SpringDirections`: DOFs ``(lower normal, upper
        normal, lower shear, upper shear)``, ``δ_n = normal · u``, ``δ_s = shear · u``.
        """
        from cdbbm_fx.solve.lowrank import SpringDirections

        ls, ln, us, un = self.springs.pair_dofs_arrays()
        free = ~self.constrained
        dofs = np.column_stack([ln, un, ls, us]).astype(np.int64)
        one = np.ones(ln.size)
        normal = np.column_stack([-one * free[ln], one * free[un], 0 * one, 0 * one])
        shear = np.column_stack([0 * one, 0 * one, -one * free[ls], one * free[us]])
        return SpringDirections(dofs, normal, shear)

    def step(self, u: Any, state: CohesiveState, functional: Any) -> Any:
        """The iterate space of one Newton solve from ``u`` (:mod:`reference_fem.newton`).

        Serial runs iterate on the condensed coefficients
        (:class:`~reference_fem.condensed.CondensedStep`), others on u itself.

        Args:
            u: Displacement Function at the start (the solve's end on return).
            state: Converged cohesive history.
            functional: The constraint's vector c (a Function), None for f̂.
        """
        if self.condensed is not None:
            from .condensed import CondensedStep

            return CondensedStep(self.condensed, u, state, functional)
        return FullStep(self, u, functional)

    def evaluate(self, u: Any, state: CohesiveState) -> SpringResponse:
        """Spring response at ``u`` (local array with ghosts) from the converged ``state``."""
        t = time.perf_counter()
        resp = self.springs.evaluate(u.x.array, state)
        self.timings["springs"] += time.perf_counter() - t
        return resp

    def _add_values(self, A: Any, values: npt.NDArray[np.float64]) -> None:
        csr = self._sp.csr_matrix(
            (values, (self._rows, self._cols)), shape=(self.n_local, self.n_local)
        )
        itype = self._PETSc.IntType
        A.setValuesLocalCSR(csr.indptr.astype(itype), csr.indices.astype(itype), csr.data,
                            addv=self._PETSc.InsertMode.ADD_VALUES)

    def residual(self, u: Any, lam: float, resp: SpringResponse) -> tuple[Any, float]:
        """Out-of-balance force ``K_b u + f_springs(u) - λ f̂`` (N), zero on fixed DOFs.

        Args:
            u: Displacement Function (ghosts up to date).
            lam: Generalized force λ (N).
            resp: Spring response at ``u``.

        Returns:
            ``(r, ||r||_2)``: the residual Function (owned values valid) and its norm.
        """
        from dolfinx import la

        t = time.perf_counter()
        fs = self.fspring
        idx = self.springs.force_index[self._force_keep]
        vals = resp.force_value[self._force_keep]
        fs.x.array[:] = np.bincount(idx, weights=vals, minlength=self.n_local)
        fs.x.scatter_reverse(la.InsertMode.add)
        r = self.residual_fn
        rv = r.x.petsc_vec
        self.Kb.mult(u.x.petsc_vec, rv)
        rv.axpy(1.0, fs.x.petsc_vec)
        rv.axpy(-lam, self.fhat.x.petsc_vec)
        r.x.array[self._owned_constrained] = 0.0
        norm = rv.norm()
        self.timings["residual"] += time.perf_counter() - t
        return r, norm

    def assemble_operator(
        self,
        resp: SpringResponse,
        normal: npt.NDArray[np.float64] | None = None,
        shear: npt.NDArray[np.float64] | None = None,
    ) -> None:
        """Operator = bulk + spring stiffness (consistent tangent unless given per pair).

        Args:
            resp: Spring response at the current iterate.
            normal: Normal stiffness per pair (N/mm), or None for the tangent.
            shear: Shear stiffness per pair (N/mm), or None for the tangent.
        """
        t = time.perf_counter()
        values = self.springs.stiffness_values(resp, normal, shear)[self._keep]
        if self.lowrank is not None:  # assembled and factorized in solve, when the update is full
            self._pending = values
            self._k = (np.array(resp.normal_tangent if normal is None else normal,
                                dtype=np.float64),
                       np.array(resp.shear_tangent if shear is None else shear,
                                dtype=np.float64))
            if self.springs.law.coupled:  # the cross terms in the operator (stiffness_values)
                consistent = normal is None and shear is None
                zero = np.zeros_like(self._k[0])
                self._k += (np.array(resp.normal_shear_tangent) if consistent else zero,
                            np.array(resp.shear_normal_tangent) if consistent else zero)
        else:
            self._fill_operator(values)
            self.ksp.setOperators(self.A)
            self._refactor = True
        self.timings["assemble"] += time.perf_counter() - t

    def operator(self) -> Any:
        """The operator of the last :meth:`assemble_operator` as a PETSc matrix (``A``).

        The Woodbury path fills ``A`` only when it refactorizes; this fills it now.
        """
        if self.lowrank is not None and self._pending is not None:
            self._fill_operator(self._pending)
        return self.A

    def _fill_operator(self, values: npt.NDArray[np.float64]) -> None:
        """``A`` = the bulk ``K_b`` plus the pair entries ``values`` (at the kept entries)."""
        self.Kb.copy(self.A, structure=self._PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        self._add_values(self.A, values)
        self.A.assemble()

    def solve(self, rhs: Any, out: Any) -> bool:
        """Solve ``A out = rhs`` with the current operator; ghosts of ``out`` updated.

        Returns:
            Whether PETSc reports success and the solution is finite.
        """
        t = time.perf_counter()
        if self.lowrank is not None:
            assert self._k is not None and self._pending is not None, "assemble_operator() first"
            kn, ks, *cross = self._k
            if self.lowrank.needs_factorization(kn, ks, *cross):
                t0 = time.perf_counter()
                self._fill_operator(self._pending)
                t = time.perf_counter()
                self.timings["assemble"] += t - t0
                self.lowrank.factor(self.A, kn, ks, *cross)
                self._fhat_solution = None
                t1 = time.perf_counter()
                self.timings["factorize"] += t1 - t
                t = t1
            try:
                y = None
                if rhs is self.fhat:  # the fixed load pattern: A_0⁻¹ f̂ once per LU
                    if self._fhat_solution is None:
                        self._fhat_solution = self.lowrank.lu_solve(rhs.x.petsc_vec)
                    y = self._fhat_solution
                cross_kw = {"k_ns": cross[0], "k_sn": cross[1]} if cross else {}
                self.lowrank.solve(kn, ks, rhs.x.petsc_vec, out.x.petsc_vec, y=y, **cross_kw)
                ok = True
            except RuntimeError:
                ok = False
        else:
            if self._refactor:  # the LU of the new operator, timed apart from the solves
                self.ksp.setUp()
                self._refactor = False
                self._factorizations += 1
                t1 = time.perf_counter()
                self.timings["factorize"] += t1 - t
                t = t1
            self.ksp.solve(rhs.x.petsc_vec, out.x.petsc_vec)
            ok = int(self.ksp.getConvergedReason()) > 0  # type: ignore[call-overload]
        out.x.scatter_forward()
        self._solves += 1
        self.timings["solve"] += time.perf_counter() - t
        finite = bool(np.all(np.isfinite(out.x.array)))
        return bool(_all_ranks(self.V.mesh.comm, ok and finite))

    @property
    def factorizations(self) -> int:
        """LU factorizations so far (of the references, or of every operator)."""
        if self.condensed is not None:
            return int(self.condensed.factorizations)
        return int(self.lowrank.factorizations if self.lowrank is not None
                   else self._factorizations)

    @property
    def solves(self) -> int:
        """Linear solves so far (two per Newton iteration; condensed: in its space)."""
        return int(self.condensed.solves if self.condensed is not None else self._solves)

    def solver_state(self) -> dict[str, npt.NDArray[Any]]:
        """What a resumed run needs to solve as this one goes on, for a checkpoint.

        The condensed reference or the Woodbury path's factorized reference and update;
        empty otherwise.
        """
        if self.condensed is not None:
            return self.condensed.state()
        if self.lowrank is None:
            return {}
        return self.lowrank.update_state()

    def restore_solver(self, state: Any) -> None:
        """Rebuild :meth:`solver_state` (a resumed run continues bit for bit, serial)."""
        if self.condensed is not None:
            if "condensed_blocks" in state:
                self.condensed.replay(state)
            return
        if self.lowrank is None or "ref_normal" not in state:
            return
        t = time.perf_counter()
        cross = ((np.asarray(state["ref_normal_shear"]), np.asarray(state["ref_shear_normal"]))
                 if "ref_normal_shear" in state else None)
        self._fill_operator(self.springs.stiffness_values(
            None, np.asarray(state["ref_normal"]),  # type: ignore[arg-type]
            np.asarray(state["ref_shear"]), cross=cross)[self._keep])
        self.lowrank.replay(state, self.A)
        self._fhat_solution = None
        self.timings["factorize"] += time.perf_counter() - t

    def generalized_displacement(self, u: Any) -> float:
        """``V = f̂^T u`` (mm)."""
        return float(self.fhat.x.petsc_vec.dot(u.x.petsc_vec))

    def bulk_energy(self, u: Any) -> float:
        """Elastic energy of the bulk ``½ u^T K_b u`` (N·mm), global."""
        w = self.work.x.petsc_vec
        self.Kb.mult(u.x.petsc_vec, w)
        return 0.5 * float(w.dot(u.x.petsc_vec))

    def destroy(self) -> None:
        """Free the PETSc objects."""
        self.ksp.destroy()
        if self.lowrank is not None:
            self.lowrank.destroy()
        if self.condensed is not None:
            self.condensed.ksp.destroy()
        self.A.destroy()
        self.Kb.destroy()


class FullStep:
    """One Newton solve of :func:`reference_fem.newton.solve_step` on u itself.

    The interface of :class:`~reference_fem.condensed.CondensedStep` on the
    displacement Function (local arrays with ghosts) and the system's solves.

    Args:
        system: The pair system.
        u: Displacement Function (the iterate, updated in place).
        functional: The constraint's vector c (a Function), None for f̂.
    """

    def __init__(self, system: PairSystem, u: Any, functional: Any) -> None:
        self.system, self.u = system, u
        self._c = (system.fhat if functional is None else functional).x.petsc_vec
        self.fhat_norm = system.fhat_norm
        self._r: Any = None

    def iterate(self) -> npt.NDArray[np.float64]:
        """The current iterate (a copy of the local array)."""
        return self.u.x.array.copy()

    def set_iterate(self, x: npt.NDArray[np.float64]) -> None:
        """Move to the iterate ``x``."""
        self.u.x.array[:] = x

    def measure(self) -> float:
        """``cᵀu`` at the iterate (mm or -)."""
        return float(self._c.dot(self.u.x.petsc_vec))

    def evaluate(self, state: CohesiveState) -> SpringResponse:
        """The springs at the iterate."""
        return self.system.evaluate(self.u, state)

    def residual(self, lam: float, resp: SpringResponse) -> float:
        """The residual at the iterate (kept for :meth:`solve`); its norm (N)."""
        self._r, norm = self.system.residual(self.u, lam, resp)
        return norm

    def openings(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Openings of every pair at the iterate (mm)."""
        return self.system.springs.openings(self.u.x.array)

    def assemble_operator(self, resp: SpringResponse,
                          normal: npt.NDArray[np.float64] | None = None,
                          shear: npt.NDArray[np.float64] | None = None) -> None:
        """:meth:`PairSystem.assemble_operator`."""
        self.system.assemble_operator(resp, normal, shear)

    def solve(self) -> tuple[bool, Any, Any, float, float]:
        """``a = A⁻¹f̂``, ``b = A⁻¹r`` (local arrays), ``cᵀa``, ``cᵀb``; whether both solved."""
        system = self.system
        a, b = system.sol_a, system.sol_b
        if not (system.solve(system.fhat, a) and system.solve(self._r, b)):
            return False, None, None, 0.0, 0.0
        return (True, a.x.array, b.x.array, float(self._c.dot(a.x.petsc_vec)),
                float(self._c.dot(b.x.petsc_vec)))

    def finish(self) -> None:
        """Nothing: u is the iterate."""


def _all_ranks(comm: Any, flag: bool) -> bool:
    """Logical AND of ``flag`` over ``comm``."""
    from mpi4py import MPI

    return bool(comm.allreduce(bool(flag), op=MPI.LAND))
