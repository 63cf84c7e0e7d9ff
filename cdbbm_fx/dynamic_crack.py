# SPDX-License-Identifier: MIT
r"""Dynamic crack growth: the DDA implicit step (paper Eq. 8) with cohesive springs.

Each time step solves the DDA equation of motion at :math:`t_{n+1}` (constant acceleration
over the step, Eqs. 5–8) with the nonlinear cohesive forces :math:`q(a)`,

.. math::

    \tfrac{2}{\Delta t^2} M (a - a_n - \Delta t\, v_n) + K a + q(a) = f(t_{n+1}),

to convergence (not DDA's single update of the spring states per step, which lags the
crack): Newton with the consistent tangent of the law and a backtracking line search, and
the monotone secant iteration as a fallback, exactly as the quasi-static solver
(:mod:`cdbbm_fx.crack_growth`) but with the effective base operator
:math:`K + (2/\Delta t^2) M`. The velocity is then
:math:`v_{n+1} = 2 (a_{n+1} - a_n)/\Delta t - v_n`, and ``dynamic_ratio`` × that is carried
into the next step.

The secant fallback's state is polished by Newton (its monotone iteration ratchets every
spring's history to the largest opening of any iterate, damage the converged state never
worked for). Newton also accepts a stall whose best residual is below
``stall_tolerance`` (1e-8) × |b|: a spring at a kink of its law (history reached, softening
or unloading) can stop it a few digits short of its 1e-12.

Step control: the base step is ``t_end / num_steps``. A step whose iteration fails is
halved (``max_cuts`` times at most) and retried from the committed state; the inertia term
:math:`2M/\Delta t^2` grows as :math:`\Delta t` shrinks, so a local snap-back at the crack
tip (a spring softening faster than the arms can unload) that has no static equilibrium
nearby becomes a resolved dynamic event: the energy it releases goes into kinetic energy.
After a cut the step grows back by a factor 2 per accepted step.

Energies, every step (N·mm): the external work :math:`W` (trapezoidal rule on the
load–opening record, done by the plan), the elastic energy, the kinetic energy
:math:`\tfrac12 v^T M v` after the dynamic ratio, the energy the dynamic ratio removes,
:math:`\sum \tfrac12 (1 - r^2)\, \hat v^T M \hat v`, and the dissipation of the springs.
What is left, :math:`W - U - K - D - D_{ratio}`, is the scheme's own algorithmic
dissipation (:math:`\tfrac12 \Delta a^T K \Delta a` per step for a linear system: the
step is Newmark's with β = ½, γ = 1) plus quadrature error.
"""

from __future__ import annotations

import math
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .lowrank import SpringLowRankSolver, compute_spring_directions, low_rank_applies
from .system import ReusedFactorSolver, SubBlockSystem, TermTimer
from .terms.base import Operator
from .terms.cohesive import CohesiveTerm
from .terms.contact import MAX_PENALTY_INCREASES, ContactTerm, penalty_factor

__all__ = ["DynamicCrackState", "DynamicCrackStepper", "SolverTotals"]

Solver = ReusedFactorSolver | SpringLowRankSolver


class DynamicCrackState(NamedTuple):
    """An accepted dynamic step.

    Attributes:
        step: Accepted step number (1-based).
        time: Time at the end of the step [ms].
        dt: Size of this step [ms].
        unknowns: Local DOF array (with ghosts).
        iterations: Newton (and secant) iterations of this step, all attempts.
        cuts: Step halvings below the base step of this step.
        kinetic_energy: ½ vᵀ M v after the dynamic ratio [N·mm].
        damped_energy: Energy removed by the dynamic ratio so far [N·mm].
        open_close: Open–close rounds of this step (0 without contact).
    """

    step: int
    time: float
    dt: float
    unknowns: npt.NDArray[np.float64]
    iterations: int
    cuts: int
    kinetic_energy: float
    damped_energy: float
    open_close: int = 0


@dataclass
class SolverTotals:
    """Linear-solver counts summed over the solvers of a run."""

    factorizations: int = 0
    solves: int = 0
    krylov_iterations: int = 0


class DynamicCrackStepper:
    """DDA time stepping (Eq. 8) with cohesive springs, converged within every step.

    Args:
        system: Terms and assembly; must contain the inertia term.
        cohesive: The cohesive term of ``system``.
        t_end: End time [ms].
        num_steps: Number of base steps (base Δt = t_end / num_steps) [-].
        dynamic_ratio: Fraction of the velocity carried to the next step [-].
        max_iterations: Newton iterations per attempt (the secant fallback gets 10×).
        tolerance: Secant convergence threshold (fraction of a spring's initial stiffness).
        max_cuts: Halvings of the base step allowed before the run stops.
        residual_tolerance: Newton stops at ``|r| ≤ residual_tolerance · |b|``.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        timer: Where phase times go.
        contact: The contact term, or None: with contact, every step runs the open–close
            iteration of :mod:`cdbbm_fx.crack_growth` around its Newton iteration.
        max_open_close: Open–close rounds per attempt before the step is cut.
    """

    def __init__(
        self,
        system: SubBlockSystem,
        cohesive: CohesiveTerm,
        *,
        t_end: float,
        num_steps: int,
        dynamic_ratio: float,
        max_iterations: int,
        tolerance: float,
        max_cuts: int,
        residual_tolerance: float = 1e-12,
        prefix: str,
        lu_package: str,
        timer: TermTimer,
        contact: ContactTerm | None = None,
        max_open_close: int = 20,
    ) -> None:
        if not system.has_mass:
            raise ValueError("dynamic crack growth needs the inertia term (effects.inertia)")
        if not (t_end > 0 and num_steps >= 1):
            raise ValueError(f"need t_end > 0 and num_steps ≥ 1, got {t_end}, {num_steps}")
        self.system = system
        self.cohesive = cohesive
        self.contact = contact
        self.max_open_close = max_open_close
        self.penetration_exceeded = 0
        self.t_end = t_end
        self.num_steps = num_steps
        self.dt = t_end / num_steps
        self.ratio = dynamic_ratio
        self.max_iterations = max_iterations
        self.tolerance = tolerance
        self.max_cuts = max_cuts
        self.residual_tolerance = residual_tolerance
        self.prefix = prefix
        self.lu_package = lu_package
        self.timer = timer
        self.total_iterations = 0
        self.total_cuts = 0
        self.fallbacks = 0
        self.polished = 0  # secant fallbacks made consistent by Newton
        self.unpolished = 0  # secant fallbacks whose Newton polish failed (kept as solved)
        self.smallest_dt = self.dt
        self.stall_limit = 3  # Newton iterations without halving the best |r|: cut
        # ... unless the best |r| is below stall_tolerance·|b|: accepted (stall_accepts)
        self.stall_tolerance = 1e-8
        self.stall_accepts = 0
        self._best: Any = None
        self.easy_iterations = 4  # a step this easy lets the next one double
        # serial: one LU + Woodbury solver (cdbbm_fx.lowrank) per step size, since Δt
        # enters the operator as 2M/Δt² (full rank); the least recently used beyond
        # cached_levels is dropped. MPI: GMRES on the last LU (ReusedFactorSolver).
        self.low_rank = True
        self.cached_levels = 12
        self.solver: SolverTotals | None = SolverTotals()

    # -- driver -----------------------------------------------------------------------------
    def run(self, on_step: Callable[[DynamicCrackState], None]) -> DynamicCrackState | None:
        """Step to :attr:`t_end`, calling ``on_step`` after every accepted step."""
        from petsc4py import PETSc

        sys_, coh = self.system, self.cohesive
        K = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
        M = sys_.assemble(sys_.create_matrix(), Operator.MASS)
        reference = coh.springs  # the cohesive stiffness inside K
        vec = [sys_.create_vector() for _ in range(9)]
        a, v, b, x, r, dx, q, work, f = vec
        base = K.duplicate(copy=True)
        A = K.duplicate(copy=True)
        self._levels: OrderedDict[float, Solver] = OrderedDict()
        self._directions = None
        if self.low_rank and low_rank_applies(sys_.ctx, self.cohesive):
            self._directions = compute_spring_directions(
                coh.initial, sys_.ctx.topology.centroids, sys_.ctx.cell_blocks)
        self._ops = (K, M, base, A, reference)
        self._vecs = (b, x, r, dx, q, work, f)
        self._base_dt = math.nan
        t_done, step, last, damped = 0.0, 0, None, 0.0
        targets = [self.t_end * (n / self.num_steps) for n in range(1, self.num_steps + 1)]
        try:
            cuts = 0
            for t_target in targets:
                while t_done < t_target * (1 - 1e-12):
                    h = min(self.dt / 2**cuts, t_target - t_done)
                    solver = self._solver_for(h)
                    if self.contact is not None:
                        self._begin_contact_step(a)
                    ok, its, rounds = self._attempt_with_contact(
                        a, v, t_done, h, solver, secant=cuts >= self.max_cuts)
                    self.total_iterations += its
                    if not ok:
                        coh.reset_trial()
                        if self.contact is not None:
                            self.contact.reset_trial()
                        if cuts >= self.max_cuts:
                            from .crack_growth import StepFailure

                            raise StepFailure(
                                f"dynamic step {step + 1} (t = {t_done:.6g} ms): no "
                                f"converged state after {self.max_cuts} halvings of "
                                f"Δt = {self.dt:.4g} ms (solver.max_cuts, loading.steps)"
                            )
                        # quarter the step (two halvings): a crack jump needs Δt two to
                        # three decades below the base step, the last attempt is exact
                        more = min(2, self.max_cuts - cuts)
                        cuts += more
                        self.total_cuts += more
                        continue
                    coh.commit()
                    if self.contact is not None:
                        with x.localForm() as loc:
                            self.contact.commit(np.asarray(loc.array))
                    self.smallest_dt = min(self.smallest_dt, h)
                    # v_{n+1} = 2Δa/Δt − v_n (Eq. 7), then the dynamic ratio
                    x.copy(dx)
                    dx.axpy(-1.0, a)
                    v.scale(-1.0)
                    v.axpy(2.0 / h, dx)
                    raw = self._kinetic(M, v, work)
                    v.scale(self.ratio)
                    v.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
                    damped += (1.0 - self.ratio**2) * raw
                    x.copy(a)
                    t_done += h
                    step += 1
                    with a.localForm() as loc:
                        unknowns = np.array(loc.array, copy=True)
                    last = DynamicCrackState(step, t_done, h, unknowns, its, cuts,
                                             self.ratio**2 * raw, damped, rounds)
                    on_step(last)
                    if its <= self.easy_iterations:  # grow back after a cut, while easy
                        cuts = max(0, cuts - 1)
        finally:
            self._retire(keep=0)
            for obj in (K, M, base, A, *vec):
                obj.destroy()
        return last

    def _solver_for(self, h: float) -> Solver:
        """The solver of step size ``h`` (serial: one per Δt level; MPI: a shared one)."""
        key = h if self._directions is not None else 0.0
        if key in self._levels:
            self._levels.move_to_end(key)
            return self._levels[key]
        self._retire(keep=self.cached_levels - 1)
        comm = self.system.ctx.comm
        solver: Solver
        if self._directions is not None:
            solver = SpringLowRankSolver(comm, self._directions, prefix=self.prefix,
                                         lu_package=self.lu_package)
        else:
            solver = ReusedFactorSolver(comm, prefix=self.prefix, lu_package=self.lu_package)
        self._levels[key] = solver
        return solver

    def _retire(self, *, keep: int) -> None:
        """Destroy the least recently used solvers beyond ``keep``, keeping their counts."""
        totals = self.solver
        assert totals is not None
        while len(self._levels) > keep:
            _, old = self._levels.popitem(last=False)
            totals.factorizations += old.factorizations
            totals.solves += old.solves
            totals.krylov_iterations += old.krylov_iterations
            old.destroy()

    def _solve(self, solver: Solver, A: Any, base: Any, reference: Any, b: Any, x: Any,
               *, initial_guess: bool = False) -> None:
        """Solve with the current cohesive stiffness (A assembled only when needed)."""
        if isinstance(solver, SpringLowRankSolver):
            kn, ks = self.cohesive.springs.k_normal, self.cohesive.springs.k_shear
            if solver.needs_factorization(kn, ks):
                self._operator(A, base, reference)
                solver.factor(A, kn, ks)
            t0 = time.perf_counter()
            solver.solve(kn, ks, b, x)
        else:
            self._operator(A, base, reference)
            t0 = time.perf_counter()
            solver.solve(A, b, x, initial_guess=initial_guess)
        self.timer.add("solve", time.perf_counter() - t0)

    @staticmethod
    def _kinetic(M: Any, v: Any, work: Any) -> float:
        M.mult(v, work)
        return 0.5 * float(v.dot(work))

    # -- one step ---------------------------------------------------------------------------
    def _set_base(self, h: float) -> None:
        """``base = K + (2/h²) M`` (rebuilt only when the step size changes)."""
        from petsc4py import PETSc

        if h == self._base_dt:
            return
        K, M, base, _, _ = self._ops
        t0 = time.perf_counter()
        K.copy(base, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        # M holds a subset of K's nonzeros (AIJ squeezes unused preallocation at assembly)
        base.axpy(2.0 / h**2, M, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        self.timer.add("assemble:effective", time.perf_counter() - t0)
        self._base_dt = h

    def _begin_contact_step(self, a: Any) -> None:
        """Detect the contacts of the committed state ``a``."""
        contact = self.contact
        assert contact is not None
        t0 = time.perf_counter()
        with a.localForm() as loc:
            contact.begin_step(np.asarray(loc.array))
        if contact.needs_new_pattern:
            raise RuntimeError(
                "dynamic crack growth: a contact joined sub-blocks outside the reserved "
                "matrix pattern (a vertex slid past its neighbour's edge); rebuilding the "
                "pattern is implemented for the quasi-static solver only"
            )
        self.timer.add("contact:detect", time.perf_counter() - t0)

    def _attempt_with_contact(self, a: Any, v: Any, t: float, h: float, solver: Solver,
                              *, secant: bool) -> tuple[bool, int, int]:
        """:meth:`_attempt` inside the open–close iteration (as the quasi-static solver).

        Returns (converged, iterations, open–close rounds).
        """
        contact = self.contact
        ok, its = self._attempt(a, v, t, h, solver, secant=secant)
        if contact is None or not ok:
            return ok, its, 0
        x = self._vecs[1]
        rounds, stiffenings = 0, 0
        while True:
            rounds += 1
            with x.localForm() as loc:
                changes = contact.check(np.asarray(loc.array))
            if changes == 0:
                with x.localForm() as loc:
                    penetration = contact.penetration(np.asarray(loc.array))
                if penetration <= contact.penetration_tolerance:
                    return True, its, rounds
                if stiffenings >= MAX_PENALTY_INCREASES:
                    self.penetration_exceeded += 1
                    return True, its, rounds
                stiffenings += 1
                contact.stiffen(penalty_factor(penetration, contact.penetration_tolerance))
            if rounds >= self.max_open_close:
                return False, its, rounds
            ok, more = self._attempt(a, v, t, h, solver, secant=secant, restart=False)
            its += more
            if not ok:
                return False, its, rounds

    def _attempt(self, a: Any, v: Any, t: float, h: float, solver: Solver,
                 *, secant: bool, restart: bool = True) -> tuple[bool, int]:
        """Solve the step ``t → t + h`` from the committed ``(a, v)``; the result is in x.

        Newton first; the secant fallback (which relaxes a snap-back at constant load,
        losing the energy it releases) only when ``secant`` (the last allowed cut).
        """
        _, M, base, A, reference = self._ops
        b, x, r, dx, q, work, f = self._vecs
        self._set_base(h)
        self.system.assemble_rhs(f, t + h)
        # b = f(t+h) + (2/h²) M (a_n + h v_n): the inertia part of Eq. 8
        a.copy(work)
        work.axpy(h, v)
        M.mult(work, b)
        b.scale(2.0 / h**2)
        b.axpy(1.0, f)
        # start from the committed state: extrapolating the velocity of a step that relaxed
        # a snap-back pushes Newton into a branch with more damage (``restart=False``: from
        # the last iterate, after an open–close change)
        if restart:
            a.copy(x)
        ok, its = self._newton(base, A, reference, b, x, r, dx, q, solver)
        if ok or not secant:
            return ok, its
        self.fallbacks += 1
        self.cohesive.reset_trial()
        a.copy(x)
        secant_rhs = b
        if self.contact is not None:  # the secant solves A x = b + f_c
            from petsc4py import PETSc

            with f.localForm() as loc:
                loc.array[:] = -self.contact.internal_force(
                    np.zeros(self.system.ctx.num_local_dofs))
            f.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            f.axpy(1.0, b)
            secant_rhs = f
        ok, more = self._secant(base, A, reference, secant_rhs, x, solver,
                                max_iterations=10 * self.max_iterations)
        its += more
        if ok:
            # The monotone iteration ratchets the histories: a spring keeps the largest
            # opening of any iterate, more than the converged state has, and that damage
            # was never worked for (it shows as energy created in W - U - K - D). Newton
            # from the secant's state, with the histories taken from the committed step
            # again, finds the consistent equilibrium next to it.
            saved = self.cohesive.snapshot()
            x.copy(work)
            polished, more = self._newton(base, A, reference, b, x, r, dx, q, solver)
            its += more
            if polished:
                self.polished += 1
            else:
                self.cohesive.restore(saved)
                work.copy(x)
                self.unpolished += 1
        return ok, its

    def _newton(self, base: Any, A: Any, reference: Any, b: Any, x: Any, r: Any, dx: Any,
                q: Any, solver: Solver) -> tuple[bool, int]:
        """Newton with the consistent tangent and a backtracking line search on |r|."""
        coh = self.cohesive
        coh.begin_attempt()
        b_norm = b.norm()
        r_norm = self._residual(x, base, b, r, q)
        stalled, best = 0, r_norm
        best_kept = r_norm
        if self._best is None:
            self._best = x.duplicate()
        x.copy(self._best)
        for it in range(1, self.max_iterations + 1):
            if it > 1 and r_norm <= self.residual_tolerance * b_norm:
                return True, it - 1
            coh.register_iterate()
            self._solve(solver, A, base, reference, r, dx)
            if not np.isfinite(dx.norm()):
                return False, it
            alpha, previous = 1.0, r_norm
            x.axpy(alpha, dx)
            r_norm = self._residual(x, base, b, r, q)
            while r_norm > (1.0 - 1e-4 * alpha) * previous and alpha > 1.0 / 16:
                x.axpy(-0.5 * alpha, dx)
                alpha *= 0.5
                r_norm = self._residual(x, base, b, r, q)
            # a step with no equilibrium nearby (a snap-back the inertia of this Δt does not
            # hold) shows as a residual that stops falling: give up early, the step is cut
            if r_norm < 0.5 * best:
                best, stalled = r_norm, 0
            else:
                stalled += 1
            if r_norm < best_kept:
                best_kept = r_norm
                x.copy(self._best)
            if stalled >= self.stall_limit:
                if best_kept <= self.stall_tolerance * b_norm:
                    # a spring at a kink of its law (softening/unloading at its history)
                    # stops Newton a few digits short: the best iterate is in equilibrium
                    # to stall_tolerance, far below what the energies resolve
                    self._best.copy(x)
                    self._residual(x, base, b, r, q)  # the springs' state of that iterate
                    self.stall_accepts += 1
                    return True, it
                return False, it
        return False, self.max_iterations

    def _secant(self, base: Any, A: Any, reference: Any, b: Any, x: Any,
                solver: Solver, *, max_iterations: int) -> tuple[bool, int]:
        """Monotone secant iteration on the same equation (always terminates)."""
        coh = self.cohesive
        for it in range(1, max_iterations + 1):
            self._solve(solver, A, base, reference, b, x, initial_guess=True)
            t0 = time.perf_counter()
            with x.localForm() as loc:
                change = coh.update(np.asarray(loc.array), monotone=True)
            self.timer.add("update:cohesive", time.perf_counter() - t0)
            if change <= self.tolerance:
                return True, it
        return False, max_iterations

    def _operator(self, A: Any, base: Any, reference: Any) -> None:
        """``A = base + (current − reference) cohesive springs`` (same sparsity)."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        base.copy(A, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        self.cohesive.add_matrix_change(A, reference)
        if self.contact is not None:
            self.contact.add_contact_matrix(A)
        A.assemble()
        self.timer.add("assemble:cohesive", time.perf_counter() - t0)

    def _residual(self, x: Any, base: Any, b: Any, r: Any, q: Any) -> float:
        """Linearise the springs at ``x``; ``r = b − base x − q(x)``; return |r|."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with x.localForm() as loc:
            q_local = self.cohesive.linearize(np.asarray(loc.array))
            if self.contact is not None:
                q_local = q_local + self.contact.internal_force(np.asarray(loc.array))
        with q.localForm() as loc:
            loc.array[:] = q_local
        q.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
        base.mult(x, r)
        r.aypx(-1.0, b)
        r.axpy(-1.0, q)
        self.timer.add("update:cohesive", time.perf_counter() - t0)
        return float(r.norm())
