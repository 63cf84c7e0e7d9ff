# SPDX-License-Identifier: MIT
"""Quasi-static crack growth: displacement-controlled steps with a secant iteration.

DDA updates the spring states once per time step; with softening springs that lags the
crack unless the steps are tiny (a prototype measured 13–22 % lag). Here every load step
iterates to equilibrium with the secant stiffness of the traction–separation law:

1. solve ``K(k_sec) a = f(t_{n+1})`` (prescribed displacements enter f through the
   load-point springs);
2. evaluate the law at the new openings, with histories that never fall below the
   previous iterate (*monotone* secant iteration: damage only grows, so it terminates);
3. stop when no spring's secant stiffness changed by more than ``solver.tolerance`` of its
   initial value; otherwise go to 1. After ``solver.max_iterations`` the step is halved
   (at most ``solver.max_cuts`` times) and retried from the committed state.

The matrix of the unchanged terms is assembled once; each iteration copies it and adds the
change of the cohesive springs only.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from .lowrank import SpringLowRankSolver, compute_spring_directions, low_rank_applies
from .snapback import SnapBackTracing
from .system import ReusedFactorSolver, SubBlockSystem, TermTimer
from .terms.base import Operator
from .terms.cohesive import CohesiveTerm
from .terms.contact import MAX_PENALTY_INCREASES, ContactTerm, penalty_factor

__all__ = ["CrackStepState", "QuasiStaticCrackStepper", "StepFailure"]


class StepFailure(RuntimeError):
    """A step did not converge within the allowed iterations and cuts."""


class CrackStepState(NamedTuple):
    """An accepted step.

    Attributes:
        step: Accepted step number (1-based).
        time: Time (pseudo-time of the displacement control) [ms].
        unknowns: Local DOF array (with ghosts).
        iterations: Secant iterations of this step (all attempts).
        cuts: Step halvings needed by this step.
        open_close: Open–close iterations of this step (0 without contact).
    """

    step: int
    time: float
    unknowns: npt.NDArray[np.float64]
    iterations: int
    cuts: int
    open_close: int = 0


class QuasiStaticCrackStepper(SnapBackTracing):
    """Displacement-controlled quasi-static stepping with a monotone secant iteration.

    Args:
        system: Terms and assembly.
        cohesive: The cohesive term of ``system``.
        times: Target times [ms] of the steps (increasing).
        max_iterations: Secant iterations per attempt.
        tolerance: Convergence threshold on the secant change (fraction of K0).
        max_cuts: Halvings allowed per step.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        timer: Where phase times go.
        contact: The contact term, or None (no contact search at all).
        max_open_close: Open–close iterations per attempt before the step is cut.
    """

    def __init__(
        self,
        system: SubBlockSystem,
        cohesive: CohesiveTerm,
        *,
        times: Sequence[float],
        max_iterations: int,
        tolerance: float,
        max_cuts: int,
        method: str = "newton",
        residual_tolerance: float = 1e-12,
        prefix: str,
        lu_package: str,
        timer: TermTimer,
        contact: ContactTerm | None = None,
        max_open_close: int = 20,
    ) -> None:
        self.system = system
        self.contact = contact
        self.max_open_close = max_open_close
        self.penetration_exceeded = 0
        self.cohesive = cohesive
        self.times = list(times)
        self.num_steps = len(self.times)
        self.max_iterations = max_iterations
        self.tolerance = tolerance
        self.max_cuts = max_cuts
        self.method = method
        # residual test |r| ≤ 1e-12 |f|: f holds the penalty forces of the prescribed
        # displacements (~k_fix·Δ), so this is ~1e-4 N on the DCB's ~40 N, well above the
        # round-off floor ε‖K‖‖a‖ (measured ~1e-14 |f|)
        self.residual_tolerance = residual_tolerance
        self.prefix = prefix
        self.lu_package = lu_package
        self.timer = timer
        self.total_iterations = 0
        self.total_cuts = 0
        self.fallbacks = 0
        self.monotone = False
        # Newton iterations in a row that do not halve the best residual before the step
        # is given up as a local snap-back (0 disables; each wasted iteration costs a solve)
        self.stall_limit = 3
        # secant fallback: try Newton from the iterate once its change is below this
        # (0 disables) and falling
        self.polish_below = 1e-3
        self.polished = 0
        # Newton's failures at a snap-back are first followed along the path
        # (cdbbm_fx.snapback); the secant relaxation is the fallback
        self.trace_snap_backs = True  # solver.snap_back = "trace"
        self.traced = 0
        self._t_committed = 0.0
        self.solver: ReusedFactorSolver | SpringLowRankSolver | None = None
        # serial runs solve with the LU of the last factorized operator plus a Woodbury
        # update of the changed cohesive springs (cdbbm_fx.lowrank); MPI runs, or False
        # here, use GMRES preconditioned by that LU
        self.low_rank = True
        # checkpoints: where the last accepted step left the loop, and a state to resume
        self.position: tuple[int, float, int, int] | None = None
        self._last: CrackStepState | None = None
        self._resume: dict[str, Any] | None = None

    def run(self, on_step: Callable[[CrackStepState], None]) -> CrackStepState | None:
        """Step through :attr:`times`, calling ``on_step`` after every accepted step."""
        sys_, coh = self.system, self.cohesive
        base = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
        reference = coh.springs  # the cohesive stiffness inside ``base``
        b, x = sys_.create_vector(), sys_.create_vector()
        self._work = (sys_.create_vector(), sys_.create_vector(), sys_.create_vector(),
                      sys_.create_vector())
        x.copy(self._work[3])  # the committed solution (zero)
        self._spare = sys_.create_vector()
        coh.reset_trial()  # a resumed run: back to its committed stiffness (no-op otherwise)
        A = base.duplicate(copy=True)
        solver: ReusedFactorSolver | SpringLowRankSolver
        # the Woodbury path knows only the cohesive springs' changes: any other term that
        # changes the operator during a step (contact) needs the generic GMRES path
        if self.low_rank and low_rank_applies(sys_.ctx, self.cohesive):
            directions = compute_spring_directions(
                coh.initial, sys_.ctx.topology.centroids, sys_.ctx.cell_blocks)
            solver = SpringLowRankSolver(sys_.ctx.comm, directions, prefix=self.prefix,
                                         lu_package=self.lu_package)
        else:
            solver = ReusedFactorSolver(sys_.ctx.comm, prefix=self.prefix,
                                        lu_package=self.lu_package)
        self.solver = solver
        t_done, step, last = 0.0, 0, None
        first, first_cuts = 0, 0
        if self._resume is not None:
            first, t_done, step, first_cuts = self._start_from_checkpoint(x)
        try:
            for index in range(first, self.num_steps):
                t_target = self.times[index]
                cuts = first_cuts if index == first else 0
                while t_done < t_target * (1 - 1e-12):
                    span = (t_target - t_done) / 2**cuts
                    t_new = t_done + span
                    if self.contact is not None:
                        base, A = self._begin_contact_step(base, A, reference)
                    self._t_committed = t_done
                    ok, its, oc = self._attempt(t_new, base, reference, A, solver, b, x)
                    self.total_iterations += its
                    if ok:
                        coh.commit()
                        if self.contact is not None:
                            with x.localForm() as loc:
                                self.contact.commit(np.asarray(loc.array))
                        x.copy(self._work[3])
                        t_done = t_new
                        step += 1
                        with x.localForm() as loc:
                            unknowns = np.array(loc.array, copy=True)
                        last = CrackStepState(step, t_new, unknowns, its, cuts, oc)
                        self.position, self._last = (index, t_new, step, cuts), last
                        on_step(last)
                        cuts = max(0, cuts - 1)  # let the step grow back after a cut
                        continue
                    coh.reset_trial()
                    if self.contact is not None:
                        self.contact.reset_trial()
                    self._restore(x)
                    cuts += 1
                    self.total_cuts += 1
                    if cuts > self.max_cuts:
                        raise StepFailure(
                            f"step {step + 1} (t = {t_new:.6g} ms): the {self.method} iteration "
                            f"did not converge in {self.max_iterations} iterations after "
                            f"{self.max_cuts} step halvings (solver.max_iterations, "
                            f"solver.max_cuts)"
                        )
        finally:
            for obj in (solver, base, A, b, x, *self._work, self._spare):
                obj.destroy()
        return last

    def _attempt(
        self, t_new: float, base: Any, reference: Any, A: Any, solver: ReusedFactorSolver,
        b: Any, x: Any,
    ) -> tuple[bool, int, int]:
        """One attempt at ``t_new``: the cohesive iteration inside the open–close loop.

        Returns (converged, cohesive iterations, open–close iterations).
        """
        coh, contact = self.cohesive, self.contact
        its_total, rounds, stiffenings = 0, 0, 0
        # a snap-back trace commits its sub-steps: a later failure goes back to here
        start = coh.save_committed()
        while True:
            ok, its = False, 0
            if self.method == "newton":
                ok, its = self._attempt_newton(t_new, base, reference, A, solver, b, x)
                if not ok and self.trace_snap_backs:  # a local snap-back: follow it
                    coh.restore_committed(start)  # the contact states stay as decided
                    self._restore(x)
                    ok, more = self._trace_snap_back(
                        self._t_committed, t_new, base, reference, A, solver, b, x)
                    its += more
                    self.traced += ok
                if not ok:  # relax into the next stable state
                    coh.restore_committed(start)
                    self._restore(x)
                    self.fallbacks += 1
            if not ok:
                ok, more = self._attempt_secant(
                    t_new, base, reference, A, solver, b, x,
                    max_iterations=self.max_iterations * (10 if its else 1),
                )
                its += more
            its_total += its
            if not ok:
                coh.restore_committed(start)
            if not ok or contact is None:
                return ok, its_total, rounds
            rounds += 1
            with x.localForm() as loc:
                changes = contact.check(np.asarray(loc.array))
            if changes == 0:
                with x.localForm() as loc:
                    penetration = contact.penetration(np.asarray(loc.array))
                if penetration <= contact.penetration_tolerance:
                    return True, its_total, rounds
                if stiffenings < MAX_PENALTY_INCREASES:  # too soft: raise the penalty, redo
                    stiffenings += 1
                    contact.stiffen(penalty_factor(penetration, contact.penetration_tolerance))
                    rounds = 0
                    continue
                self.penetration_exceeded += 1
                return True, its_total, rounds
            if rounds >= self.max_open_close:
                return False, its_total, rounds

    def _begin_contact_step(self, base: Any, A: Any, reference: Any) -> tuple[Any, Any]:
        """Detect contacts at the committed state; rebuild the matrices if pairs are new."""
        contact = self.contact
        assert contact is not None
        t0 = time.perf_counter()
        with self._work[3].localForm() as loc:
            contact.begin_step(np.asarray(loc.array))
        if contact.needs_new_pattern:  # a vertex slid onto an edge outside the reserved pairs
            contact.needs_new_pattern = False
            sys_ = self.system
            spare = self.cohesive.springs
            self.cohesive.springs = reference  # ``base`` holds the reference stiffness
            self.cohesive._entries = None
            base.destroy()
            A.destroy()
            base = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
            A = base.duplicate(copy=True)
            self.cohesive.springs = spare
            self.cohesive._entries = None
        self.timer.add("contact:detect", time.perf_counter() - t0)
        return base, A

    # -- checkpoints (cdbbm_fx.checkpoint) ----------------------------------------------
    def state_dict(self) -> dict[str, npt.NDArray[Any]]:
        """Loop position of the last accepted step, its unknowns and the counters."""
        if self.position is None or self._last is None:
            raise RuntimeError("no accepted step to checkpoint yet")
        index, t_done, step, cuts = self.position
        return {
            "position": np.array([index, step, cuts], dtype=np.int64),
            "time": np.array(t_done),
            "unknowns": self._last.unknowns.copy(),
            "counters": np.array([self.total_iterations, self.total_cuts, self.fallbacks,
                                  self.traced], dtype=np.int64),
        }

    def load_state_dict(self, state: Any) -> None:
        """Continue from :meth:`state_dict` on the next :meth:`run`."""
        self._resume = {k: np.array(v) for k, v in state.items()}

    def _start_from_checkpoint(self, x: Any) -> tuple[int, float, int, int]:
        r = self._resume
        assert r is not None
        index, step, cuts = (int(v) for v in r["position"])
        counters = [int(v) for v in r["counters"]]
        self.total_iterations, self.total_cuts, self.fallbacks = counters[:3]
        self.traced = counters[3] if len(counters) > 3 else 0  # older checkpoints: 3
        with x.localForm() as loc:
            if loc.array.shape != r["unknowns"].shape:
                raise ValueError(f"checkpoint holds {r['unknowns'].size} local unknowns, this "
                                 f"rank has {loc.array.size}")
            loc.array[:] = r["unknowns"]
        x.copy(self._work[3])  # the committed solution
        t_done = float(r["time"])
        self.position = (index, t_done, step, cuts)
        self._resume = None
        # the loop lets a cut step grow back by one halving after every accepted step
        return index, t_done, step, max(0, cuts - 1)

    def _restore(self, x: Any) -> None:
        """Reset ``x`` to the last committed solution (after a failed attempt)."""
        self._work[3].copy(x)

    def _attempt_newton(
        self,
        t_new: float,
        base: Any,
        reference: Any,
        A: Any,
        solver: ReusedFactorSolver | SpringLowRankSolver,
        b: Any,
        x: Any,
    ) -> tuple[bool, int]:
        """Newton with the consistent tangent: J Δa = f(t) − K_base a − q(a).

        Starts from ``x``: the committed state, the iterate of the last open–close round,
        or the secant iterate of :meth:`_attempt_secant`. The committed state itself is
        kept by :meth:`run` (``_work[3]``).
        """
        sys_, coh = self.system, self.cohesive
        r, dx, q, _ = self._work
        sys_.assemble_rhs(b, t_new)
        b_norm = b.norm()
        r_norm = self._residual(x, base, b, r, q)
        stalled, best = 0, r_norm
        for it in range(1, self.max_iterations + 1):
            if it > 1 and r_norm <= self.residual_tolerance * b_norm:
                return True, it - 1  # the history at x is already the linearised one
            if stalled >= self.stall_limit:  # no equilibrium nearby: a local snap-back
                return False, it - 1
            coh.register_iterate()
            self._solve_operator(A, base, reference, solver, r, dx)
            if not np.isfinite(dx.norm()):
                return False, it
            # backtracking line search on |r|: breaks the 2-cycles of springs that sit at
            # a kink of the law (onset, full opening, or the loading/unloading switch)
            alpha, previous = 1.0, r_norm
            x.axpy(alpha, dx)
            r_norm = self._residual(x, base, b, r, q)
            while r_norm > (1.0 - 1e-4 * alpha) * previous and alpha > 1.0 / 16:
                x.axpy(-0.5 * alpha, dx)
                alpha *= 0.5
                r_norm = self._residual(x, base, b, r, q)
            if r_norm < 0.5 * best:
                best, stalled = r_norm, 0
            else:
                stalled += 1
        return False, self.max_iterations

    def _solve_operator(
        self,
        A: Any,
        base: Any,
        reference: Any,
        solver: ReusedFactorSolver | SpringLowRankSolver,
        b: Any,
        x: Any,
        *,
        initial_guess: bool = False,
    ) -> None:
        """Solve ``A x = b`` with the current cohesive stiffness (A assembled if needed)."""
        if isinstance(solver, SpringLowRankSolver):
            kn, ks = self.cohesive.springs.k_normal, self.cohesive.springs.k_shear
            if solver.needs_factorization(kn, ks):
                self._assemble_operator(A, base, reference)
                t0 = time.perf_counter()
                solver.factor(A, kn, ks)
                self.timer.add("factorize", time.perf_counter() - t0)
            t0 = time.perf_counter()
            solver.solve(kn, ks, b, x)
        else:
            self._assemble_operator(A, base, reference)
            t0 = time.perf_counter()
            solver.solve(A, b, x, initial_guess=initial_guess)
        self.timer.add("solve", time.perf_counter() - t0)

    def _assemble_operator(self, A: Any, base: Any, reference: Any) -> None:
        """``A = K_base + (current − reference) cohesive springs`` (same sparsity)."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        base.copy(A, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        self.cohesive.add_matrix_change(A, reference)
        if self.contact is not None:
            self.contact.add_contact_matrix(A)
        A.assemble()
        self.timer.add("assemble:cohesive", time.perf_counter() - t0)

    def _residual(self, x: Any, base: Any, b: Any, r: Any, q: Any) -> float:
        """Linearise the cohesive springs at ``x``; ``r = f − K_base x − q(x)``; return |r|."""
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

    def _attempt_secant(
        self,
        t_new: float,
        base: Any,
        reference: Any,
        A: Any,
        solver: ReusedFactorSolver | SpringLowRankSolver,
        b: Any,
        x: Any,
        *,
        max_iterations: int,
    ) -> tuple[bool, int]:
        """Secant iteration; once it contracts, Newton polishes from its iterate.

        The secant iteration relaxes a snap-back at constant opening; past the instability
        it converges linearly (a factor ~0.4 per iteration, ~20 iterations to 1e-6). When
        its change has fallen below :attr:`polish_below` and keeps falling, Newton is tried
        from the iterate (quadratic, a few iterations); if it does not converge the secant
        iteration goes on from where it was.
        """
        coh, timer = self.cohesive, self.timer
        self._assemble_secant_rhs(b, t_new)
        previous, cooldown, its = np.inf, 0, 0
        for it in range(1, max_iterations + 1):
            self._solve_operator(A, base, reference, solver, b, x, initial_guess=True)
            t0 = time.perf_counter()
            with x.localForm() as loc:
                change = coh.update(np.asarray(loc.array), monotone=self.monotone)
            timer.add("update:cohesive", time.perf_counter() - t0)
            its += 1
            if change <= self.tolerance:
                return True, its
            cooldown -= 1
            if (self.polish_below > 0 and change < self.polish_below and change < previous
                    and cooldown <= 0 and self.method == "newton"):
                saved = coh.snapshot()
                x.copy(self._spare)
                ok, more = self._attempt_newton(t_new, base, reference, A, solver, b, x)
                its += more
                if ok:
                    self.polished += 1
                    return True, its
                coh.restore(saved)
                self._spare.copy(x)
                self._assemble_secant_rhs(b, t_new)  # Newton left its own b
                cooldown = 5
            previous = change
        return False, its

    def _assemble_secant_rhs(self, b: Any, t_new: float) -> None:
        """``b = f(t)`` plus, with contact, the contact springs' constant part and friction."""
        sys_ = self.system
        sys_.assemble_rhs(b, t_new)
        if self.contact is not None:
            from petsc4py import PETSc

            f_c = self._work[1]
            with f_c.localForm() as loc:
                loc.array[:] = -self.contact.internal_force(np.zeros(sys_.ctx.num_local_dofs))
            f_c.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            b.axpy(1.0, f_c)
