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

from .system import ReusedFactorSolver, SubBlockSystem, TermTimer
from .terms.base import Operator
from .terms.cohesive import CohesiveTerm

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
    """

    step: int
    time: float
    unknowns: npt.NDArray[np.float64]
    iterations: int
    cuts: int


class QuasiStaticCrackStepper:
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
    ) -> None:
        self.system = system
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
        self.solver: ReusedFactorSolver | None = None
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
        coh.reset_trial()  # a resumed run: back to its committed stiffness (no-op otherwise)
        A = base.duplicate(copy=True)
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
                    ok, its = False, 0
                    if self.method == "newton":
                        ok, its = self._attempt_newton(t_new, base, reference, A, solver, b, x)
                        if not ok:  # a local snap-back: relax into the next stable state
                            self.fallbacks += 1
                            coh.reset_trial()
                            self._restore(x)
                    if not ok:
                        ok, more = self._attempt_secant(
                            t_new, base, reference, A, solver, b, x,
                            max_iterations=self.max_iterations * (10 if its else 1),
                        )
                        its += more
                    self.total_iterations += its
                    if ok:
                        coh.commit()
                        t_done = t_new
                        step += 1
                        with x.localForm() as loc:
                            unknowns = np.array(loc.array, copy=True)
                        last = CrackStepState(step, t_new, unknowns, its, cuts)
                        self.position, self._last = (index, t_new, step, cuts), last
                        on_step(last)
                        cuts = max(0, cuts - 1)  # let the step grow back after a cut
                        continue
                    coh.reset_trial()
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
            for obj in (solver, base, A, b, x, *self._work):
                obj.destroy()
        return last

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
            "counters": np.array([self.total_iterations, self.total_cuts, self.fallbacks],
                                 dtype=np.int64),
        }

    def load_state_dict(self, state: Any) -> None:
        """Continue from :meth:`state_dict` on the next :meth:`run`."""
        self._resume = {k: np.array(v) for k, v in state.items()}

    def _start_from_checkpoint(self, x: Any) -> tuple[int, float, int, int]:
        r = self._resume
        assert r is not None
        index, step, cuts = (int(v) for v in r["position"])
        self.total_iterations, self.total_cuts, self.fallbacks = (int(v) for v in r["counters"])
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
        solver: ReusedFactorSolver,
        b: Any,
        x: Any,
    ) -> tuple[bool, int]:
        """Newton with the consistent tangent: J Δa = f(t) − K_base a − q(a)."""
        sys_, coh, timer = self.system, self.cohesive, self.timer
        r, dx, q, committed = self._work
        x.copy(committed)
        sys_.assemble_rhs(b, t_new)
        b_norm = b.norm()
        r_norm = self._residual(x, base, b, r, q)
        for it in range(1, self.max_iterations + 1):
            if it > 1 and r_norm <= self.residual_tolerance * b_norm:
                x.copy(committed)  # the history at x is already the linearised one
                return True, it - 1
            coh.register_iterate()
            self._assemble_operator(A, base, reference)
            t0 = time.perf_counter()
            solver.solve(A, r, dx)
            timer.add("solve", time.perf_counter() - t0)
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
        return False, self.max_iterations

    def _assemble_operator(self, A: Any, base: Any, reference: Any) -> None:
        """``A = K_base + (current − reference) cohesive springs`` (same sparsity)."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        base.copy(A, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        self.cohesive.add_matrix_change(A, reference)
        A.assemble()
        self.timer.add("assemble:cohesive", time.perf_counter() - t0)

    def _residual(self, x: Any, base: Any, b: Any, r: Any, q: Any) -> float:
        """Linearise the cohesive springs at ``x``; ``r = f − K_base x − q(x)``; return |r|."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with x.localForm() as loc:
            q_local = self.cohesive.linearize(np.asarray(loc.array))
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
        solver: ReusedFactorSolver,
        b: Any,
        x: Any,
        *,
        max_iterations: int,
    ) -> tuple[bool, int]:

        sys_, coh, timer = self.system, self.cohesive, self.timer
        sys_.assemble_rhs(b, t_new)
        for it in range(1, max_iterations + 1):
            self._assemble_operator(A, base, reference)
            t0 = time.perf_counter()
            solver.solve(A, b, x, initial_guess=True)
            timer.add("solve", time.perf_counter() - t0)
            t0 = time.perf_counter()
            with x.localForm() as loc:
                change = coh.update(np.asarray(loc.array), monotone=self.monotone)
            timer.add("update:cohesive", time.perf_counter() - t0)
            if change <= self.tolerance:
                x.copy(self._work[3])
                return True, it
        return False, max_iterations
