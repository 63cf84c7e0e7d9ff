# SPDX-License-Identifier: MIT
r"""One attempt at a step of the spring system: Newton, the snap-back trace, the secant.

The strategies of :mod:`cdbbm_fx.solve` in the order every CDBBM crack stepper uses them
(:class:`NonlinearSolver`):

1. Newton with line search (:mod:`~cdbbm_fx.solve.newton`) from the start value;
2. if it fails: back to the step's start, and the snap-back trace
   (:mod:`~cdbbm_fx.solve.trace`) when the right-hand side is affine in the load
   parameter;
3. if that fails too: back to the step's start, and the secant iteration
   (:mod:`~cdbbm_fx.solve.secant`), which relaxes the step at constant load, polished by
   Newton once it contracts.

``method = SECANT`` skips 1–2 (and the polish). A failed attempt leaves the committed
cohesive state as it was at the step's start (the trace commits its sub-steps); the
caller restores ``x``. The quasi-static stepper runs this chain on every step; the
dynamic stepper runs Newton on the DDA step and this chain on the step's quasi-static
limit where a crack jump is not resolved at its smallest time step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum
from typing import Any, NamedTuple

from cdbbm_fx.solve.newton import NewtonOptions, newton
from cdbbm_fx.solve.secant import polish, secant
from cdbbm_fx.solve.trace import LoadPath, SnapBackTrace

__all__ = ["CounterAttribute", "Method", "NonlinearSolver", "SolverCounters", "StepStart"]


class Method(Enum):
    """The nonlinear iteration tried first (``solver.nonlinear``)."""

    NEWTON = "newton"
    SECANT = "secant"


@dataclass
class SolverCounters:
    """What the nonlinear core did over a run (the summary's counts).

    Attributes:
        fallbacks: Secant iterations run after Newton (and the trace) failed.
        traced: Snap-backs followed to the step's target.
        polished: Secant iterations ended by Newton's polish.
        unpolished: Secant iterations that converged by themselves (their state is the
            secant's, to the secant tolerance).
        stall_accepts: Newton stalls accepted below ``stall_tolerance``·‖b‖.
        tightening_solves: Solves of Newton's tightening of converged iterates
            (:func:`~cdbbm_fx.solve.newton.tighten`; not in the steps' iterations).
    """

    fallbacks: int = 0
    traced: int = 0
    polished: int = 0
    unpolished: int = 0
    stall_accepts: int = 0
    tightening_solves: int = 0


class CounterAttribute:
    """An attribute of a stepper kept in its ``counters`` (:class:`SolverCounters`).

    Example::

        class Stepper:
            fallbacks = CounterAttribute()  # reads and writes self.counters.fallbacks
    """

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, obj: Any, owner: type | None = None) -> int:
        return int(getattr(obj.counters, self.name))

    def __set__(self, obj: Any, value: int) -> None:
        setattr(obj.counters, self.name, value)


class StepStart(NamedTuple):
    """Where a step attempt began.

    Attributes:
        x: The committed unknowns (PETSc vector, not modified) [mm].
        committed: The cohesive term's :meth:`save_committed` at the step's start.
    """

    x: Any
    committed: Any


class NonlinearSolver:
    """Newton → snap-back trace → secant (+ polish) on one spring system.

    Args:
        problem: The spring system (:class:`~cdbbm_fx.solve.problem.SpringProblem`) with
            its cohesive term.
        newton: Newton's limits (also those of the polish and of the trace's finish).
        method: The iteration tried first.
        trace: The snap-back trace, or None (no tracing).
        secant_tolerance: The secant iteration's threshold (fraction of K0) [-].
        secant_iterations: Its iterations allowed, ×10 after a failed Newton [-].
        monotone: Whether the secant histories never fall below the previous iterate's.
        polish_below: The secant change below which Newton's polish is tried (0: never)
            [-].
        counters: Where the counts go (shared with the stepper).
    """

    def __init__(
        self,
        problem: Any,
        *,
        newton: NewtonOptions,
        method: Method = Method.NEWTON,
        trace: SnapBackTrace | None = None,
        secant_tolerance: float,
        secant_iterations: int,
        monotone: bool,
        polish_below: float = 0.0,
        counters: SolverCounters,
    ) -> None:
        self.problem = problem
        self.newton_options = newton
        self.method = method
        self.tracer = trace
        self.secant_tolerance = secant_tolerance
        self.secant_iterations = secant_iterations
        self.monotone = monotone
        self.polish_below = polish_below
        self.counters = counters

    def begin(self, x_committed: Any) -> StepStart:
        """Mark the step's start (before the open–close rounds of one attempt)."""
        return StepStart(x_committed, self.problem.cohesive.save_committed())

    def restore(self, start: StepStart, x: Any) -> None:
        """Back to the step's start: committed cohesive state and ``x``."""
        self.problem.cohesive.restore_committed(start.committed)
        start.x.copy(x)

    def newton(self, b: Any, x: Any) -> tuple[bool, int]:
        """Newton from ``x`` (counts an accepted stall)."""
        result = newton(self.problem, b, x, self.newton_options)
        self.counters.stall_accepts += result.stall_accepted
        self.counters.tightening_solves += result.tightened
        return result.converged, result.iterations

    def solve(
        self,
        b: Any,
        x: Any,
        start: StepStart,
        *,
        path: Callable[[], LoadPath | None] | None = None,
        t_new: float = 0.0,
    ) -> tuple[bool, int]:
        """One attempt: ``r(x) = b − K x − q(x) = 0`` from the value in ``x``.

        Args:
            b: Newton's right-hand side [N] (not modified).
            x: The start on entry (the committed state, or the last open–close iterate);
                the solution on success [mm].
            start: The step's start (:meth:`begin`).
            path: Makes the step's right-hand side b(t) for the trace (None: no trace).
            t_new: The step's target load parameter for the trace [ms].

        Returns:
            (converged, iterations).
        """
        ok, its = False, 0
        tried_newton = self.method is Method.NEWTON
        if tried_newton:
            ok, its = self.newton(b, x)
            if ok:
                return ok, its
            if self.tracer is not None and path is not None:
                self.restore(start, x)  # the contact states stay as decided
                ok, more = self._trace(b, x, path, t_new)
                its += more
                self.counters.traced += ok
            if not ok:  # relax into the next stable state
                self.restore(start, x)
                self.counters.fallbacks += 1
        if not ok:
            ok, more = self._secant(b, x, tried_newton)
            its += more
        if not ok:
            self.problem.cohesive.restore_committed(start.committed)
        return ok, its

    def _trace(self, b: Any, x: Any, make_path: Callable[[], LoadPath | None],
               t_new: float) -> tuple[bool, int]:
        assert self.tracer is not None
        path = make_path()
        if path is None:
            return False, 0
        try:
            return self.tracer.trace(self.problem, path, t_new, x,
                                     finish=lambda xx: self.newton(b, xx))
        finally:
            path.destroy()

    def _polish(self, b: Any, x: Any) -> Any:
        """Newton from the secant state in ``x`` (counts an accepted stall)."""
        result = polish(self.problem, b, x, self.newton_options)
        self.counters.stall_accepts += result.stall_accepted
        self.counters.tightening_solves += result.tightened
        return result

    def _secant(self, b: Any, x: Any, tried_newton: bool) -> tuple[bool, int]:
        problem, counters = self.problem, self.counters
        b_secant = b
        if problem.contact is not None:  # the contact springs' constant part
            b_secant = problem.vector("secant:b")
            b.copy(b_secant)
            b_secant.axpy(1.0, problem.contact_load(problem.vector("secant:contact")))
        ok, its, polished = secant(
            problem, b_secant, x,
            max_iterations=self.secant_iterations * (10 if tried_newton else 1),
            tolerance=self.secant_tolerance, monotone=self.monotone,
            polish_below=self.polish_below if tried_newton else 0.0,
            try_polish=lambda: self._polish(b, x))
        counters.polished += polished
        counters.unpolished += ok and not polished
        return ok, its
