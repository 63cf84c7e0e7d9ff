# SPDX-License-Identifier: MIT
"""Quasi-static crack growth: displacement-controlled steps solved to equilibrium.

DDA updates the spring states once per time step; with softening springs that lags the
crack unless the steps are tiny (a prototype measured 13–22 % lag). Here every load step
is solved to equilibrium by the nonlinear core (:mod:`cdbbm_fx.solve`): at the target
time t of a step (the prescribed displacements enter f(t) through the load-point springs)

1. Newton with line search on ``r(a) = f(t) − K_base a − q(a)``
   (:mod:`cdbbm_fx.solve.newton`; with ``solver.nonlinear = "secant"`` the secant
   iteration alone);
2. where Newton finds no equilibrium near the committed state (a local snap-back), the
   path is followed on the opening of the spring nearest to failure
   (:mod:`cdbbm_fx.solve.trace`, ``solver.snap_back = "trace"``);
3. failing that, the secant iteration relaxes the step at constant opening, polished by
   Newton once it contracts (:mod:`cdbbm_fx.solve.secant`);
4. with contact, all of this inside the open–close iteration
   (:mod:`cdbbm_fx.solve.open_close`).

A step that fails is halved (at most ``solver.max_cuts`` times) and retried from the
committed state; after an accepted step the size grows back by one halving
(:mod:`cdbbm_fx.solve.stepsize`, rule ``QUASI_STATIC``; sizes are fractions of what
remains to the step's target). The matrix of the unchanged terms is assembled once; each
solve adds the change of the cohesive springs (and the contact springs) to a copy of it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve import (
    CounterAttribute,
    Method,
    NewtonOptions,
    NonlinearSolver,
    SnapBackTrace,
    SolverCounters,
    SpringProblem,
    StepFailure,
    StepRule,
    create_crack_backend,
    create_load_path,
    create_step_controller,
    iterate_open_close,
)
from cdbbm_fx.solve.condensed import (
    Batch,
    CondensedProblem,
    CondensedSpace,
    CondensedVector,
    Kind,
    condensation_applies,
)
from cdbbm_fx.solve.condensed_contact import CondensedContact
from cdbbm_fx.solve.linear import KrylovSolve, WoodburySolve
from cdbbm_fx.solve.problem import copy_with_ghosts
from cdbbm_fx.solve.system import SubBlockSystem, TermTimer
from cdbbm_fx.terms.base import Operator
from cdbbm_fx.terms.cohesive import CohesiveTerm
from cdbbm_fx.terms.contact import ContactTerm

__all__ = ["POLISH_BELOW", "STALL_LIMIT", "TIGHTEN_BELOW", "CrackStepState",
           "QuasiStaticCrackStepper", "StepFailure"]

#: The :class:`~cdbbm_fx.solve.nonlinear.SolverCounters` a checkpoint keeps one array each
#: of (``counter_<name>``); ``fallbacks`` and ``traced`` are in its ``counters`` array.
_EXTRA_COUNTERS = ("polished", "unpolished", "stall_accepts", "tightening_solves")

#: Newton iterations in a row that do not halve the best residual before a step is given
#: up as a local snap-back (each wasted iteration costs a solve).
STALL_LIMIT = 3
#: The secant fallback tries Newton from its iterate once its change is below this
#: (fraction of a spring's initial stiffness) and falling.
POLISH_BELOW = 1e-3
#: A converged Newton iterate is tightened (:func:`cdbbm_fx.solve.newton.tighten`: full
#: steps kept while they lower ‖r‖) down to this times ‖b‖.
TIGHTEN_BELOW = 1e-15


class CrackStepState(NamedTuple):
    """An accepted step.

    Attributes:
        step: Accepted step number (1-based).
        time: Time (pseudo-time of the displacement control) [ms].
        unknowns: Local DOF array (with ghosts).
        iterations: Nonlinear iterations of this step (all attempts).
        cuts: Step halvings needed by this step.
        open_close: Open–close iterations of this step (0 without contact).
    """

    step: int
    time: float
    unknowns: npt.NDArray[np.float64]
    iterations: int
    cuts: int
    open_close: int = 0


class QuasiStaticCrackStepper:
    """Displacement-controlled quasi-static stepping, each step solved to equilibrium.

    Args:
        system: Terms and assembly.
        cohesive: The cohesive term of ``system``.
        times: Target times [ms] of the steps (increasing).
        max_iterations: Newton (and secant) iterations per attempt.
        tolerance: Convergence threshold of the secant iteration (fraction of K0).
        max_cuts: Halvings allowed per step.
        method: ``"newton"`` (Newton, trace, secant) or ``"secant"`` (secant only).
        residual_tolerance: Newton converges at ``|r| ≤ residual_tolerance · |f|``.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        timer: Where phase times go.
        contact: The contact term, or None (no contact search at all).
        max_open_close: Open–close iterations per attempt before the step is cut.

    Attributes:
        trace_snap_backs: Follow Newton's failures along the path (``solver.snap_back``).
        on_substep: Called with every committed sub-step of a traced snap-back, as
            ``on_substep(t, x)`` (:class:`~cdbbm_fx.solve.trace.SnapBackTrace`), or None.

    Runs are condensed onto the springs that change (:mod:`cdbbm_fx.solve.condensed`:
    the linear part factorized once, the cohesive springs and, serially, the closed
    contacts as Woodbury terms); otherwise (the condensation switched off, or contact
    under MPI) serial runs without contact solve with the LU of the last factorized
    operator plus a Woodbury update of the changed cohesive springs, the others use GMRES
    preconditioned by that LU. Newton gives up a step as a local snap-back after
    :data:`STALL_LIMIT` iterations that do not halve its best residual; the secant fallback
    (its histories free to fall back, not monotone) tries Newton once its change is below
    :data:`POLISH_BELOW`.
    """

    fallbacks = CounterAttribute()
    traced = CounterAttribute()
    polished = CounterAttribute()
    stall_accepts = CounterAttribute()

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
        self.residual_tolerance = residual_tolerance
        self.prefix = prefix
        self.lu_package = lu_package
        self.timer = timer
        self.total_iterations = 0
        self.total_cuts = 0
        self.counters = SolverCounters()
        self.trace_snap_backs = True  # solver.snap_back = "trace"
        self.on_substep: Callable[[float, Any], None] | None = None
        self.condense = True  # solver.linear = "condensed", where it applies
        self.solver: WoodburySolve | KrylovSolve | CondensedSpace | None = None
        self._space: Any = system  # makes the step's vectors and right-hand sides
        # checkpoints: where the last accepted step left the loop, and a state to resume
        self.position: tuple[int, float, int, int] | None = None
        self._last: CrackStepState | None = None
        self._resume: dict[str, Any] | None = None
        self._last_coefficients: npt.NDArray[np.float64] | None = None

    def _create_core(self, base: Any) -> tuple[SpringProblem | CondensedProblem,
                                               NonlinearSolver]:
        """The spring system over ``base`` and the nonlinear solver of this stepper.

        Condensed onto the cohesive springs and the contacts' sub-blocks
        (:mod:`cdbbm_fx.solve.condensed`, :mod:`cdbbm_fx.solve.condensed_contact`) where
        that applies; otherwise in the full space, with the Woodbury backend (serial, no
        contact) or GMRES on an old LU.
        """
        sys_, coh = self.system, self.cohesive
        problem: SpringProblem | CondensedProblem
        if self.condense and condensation_applies(sys_, self.contact):
            space = CondensedSpace(sys_, base, coh, prefix=self.prefix,
                                   lu_package=self.lu_package, timer=self.timer)
            self.solver = self._space = space
            problem = CondensedProblem(
                space, timer=self.timer,
                contact=None if self.contact is None else CondensedContact(space,
                                                                           self.contact))
        else:
            # the Woodbury path knows only the cohesive springs' changes: any other term
            # that changes the operator during a step (contact) needs the GMRES path
            self.solver = create_crack_backend(sys_.ctx, coh, prefix=self.prefix,
                                               lu_package=self.lu_package, timer=self.timer)
            problem = SpringProblem(sys_, base, cohesive=coh, contact=self.contact,
                                    backend=self.solver, timer=self.timer)
        newton = Method(self.method) is Method.NEWTON
        options = NewtonOptions(self.max_iterations, self.residual_tolerance, STALL_LIMIT,
                                tighten_tolerance=TIGHTEN_BELOW)
        solver = NonlinearSolver(
            problem, newton=options, method=Method(self.method),
            trace=SnapBackTrace(self.max_iterations, self.residual_tolerance,
                                on_substep=self.on_substep)
            if newton and self.trace_snap_backs else None,
            secant_tolerance=self.tolerance, secant_iterations=self.max_iterations,
            monotone=False, polish_below=POLISH_BELOW, counters=self.counters)
        return problem, solver

    def run(self, on_step: Callable[[CrackStepState], None]) -> CrackStepState | None:
        """Step through :attr:`times`, calling ``on_step`` after every accepted step."""
        sys_, coh = self.system, self.cohesive
        base = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
        problem, core = self._create_core(base)  # its reference: the springs in ``base``
        space = self._space
        b, x, committed = space.create_vector(), space.create_vector(), space.create_vector()
        coh.reset_trial()  # a resumed run: back to its committed stiffness (no-op otherwise)
        control = create_step_controller(StepRule.QUASI_STATIC, max_cuts=self.max_cuts)
        t_done, step, last = 0.0, 0, None
        first, first_cuts = 0, 0
        if self._resume is not None:
            first, t_done, step, first_cuts = self._start_from_checkpoint(x)
        copy_with_ghosts(x, committed)
        try:
            for index in range(first, self.num_steps):
                t_target = self.times[index]
                control.set_cuts(first_cuts if index == first else 0)
                while t_done < t_target * (1 - 1e-12):
                    t_new = t_done + (t_target - t_done) * control.size
                    if self.contact is not None:
                        self._begin_contact_step(problem, committed)
                    space.assemble_rhs(b, t_new)
                    ok, its, rounds = self._attempt(core, b, x, committed, t_done, t_new)
                    self.total_iterations += its
                    if ok:
                        problem.commit(x)
                        copy_with_ghosts(x, committed)  # the contact detection reads them
                        t_done = t_new
                        step += 1
                        with x.localForm() as loc:
                            unknowns = np.array(loc.array, copy=True)
                        last = CrackStepState(step, t_new, unknowns, its, control.cuts, rounds)
                        self.position, self._last = (index, t_new, step, control.cuts), last
                        coefficients = getattr(x, "coefficients", None)  # condensed
                        self._last_coefficients = (None if coefficients is None
                                                   else np.array(coefficients, copy=True))
                        on_step(last)
                        control.accepted()
                        continue
                    problem.reset_trial()
                    copy_with_ghosts(committed, x)
                    self.total_cuts += 1
                    if not control.cut():
                        raise StepFailure(
                            f"step {step + 1} (t = {t_new:.6g} ms): the {self.method} iteration "
                            f"did not converge in {self.max_iterations} iterations after "
                            f"{self.max_cuts} step halvings (solver.max_iterations, "
                            f"solver.max_cuts)"
                        )
        finally:
            for obj in (self.solver, getattr(problem, "base", base), b, x, committed):
                if obj is not None:
                    obj.destroy()
            problem.destroy()
        return last

    def _attempt(self, core: NonlinearSolver, b: Any, x: Any, committed: Any, t_done: float,
                 t_new: float) -> tuple[bool, int, int]:
        """One attempt at ``t_new``: the nonlinear core inside the open–close iteration.

        Returns (converged, nonlinear iterations, open–close rounds).
        """
        start = core.begin(committed)  # a snap-back trace commits sub-steps: come back here
        its = 0

        def solve() -> bool:
            nonlocal its
            ok, more = core.solve(
                b, x, start, t_new=t_new,
                path=lambda: create_load_path(self._space, t_done, t_new))
            its += more
            return ok

        condensed = isinstance(core.problem, CondensedProblem) and self.contact is not None
        result = iterate_open_close(
            self.contact, solve, x, max_rounds=self.max_open_close,
            unknowns=core.problem.contact_unknowns if condensed else None)
        self.penetration_exceeded += result.over_tolerance
        return result.converged, its, result.rounds

    def _begin_contact_step(self, problem: SpringProblem | CondensedProblem,
                            committed: Any) -> None:
        """Detect contacts at the committed state; rebuild the matrices if pairs are new.

        A condensed run has no contact entries in its matrix: new pairs change nothing.
        """
        contact = self.contact
        assert contact is not None
        t0 = time.perf_counter()
        if isinstance(problem, CondensedProblem):
            contact.begin_step(problem.contact_unknowns(committed))
            contact.needs_new_pattern = False
        else:
            with committed.localForm() as loc:
                contact.begin_step(np.asarray(loc.array))
        if contact.needs_new_pattern:  # a vertex slid onto an edge outside the reserved pairs
            assert isinstance(problem, SpringProblem)
            contact.needs_new_pattern = False
            sys_, coh = self.system, self.cohesive
            current, reference = coh.springs, problem.reference
            assert reference is not None
            coh.springs = reference  # the base matrix holds the reference stiffness
            coh._entries = None
            problem.base.destroy()
            problem.set_base(sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS))
            coh.springs = current
            coh._entries = None
        self.timer.add("contact:detect", time.perf_counter() - t0)

    # -- checkpoints (cdbbm_fx.run.checkpoint) -------------------------------------------
    def state_dict(self) -> dict[str, npt.NDArray[Any]]:
        """Loop position of the last accepted step, its unknowns and the counters."""
        if self.position is None or self._last is None:
            raise RuntimeError("no accepted step to checkpoint yet")
        index, t_done, step, cuts = self.position
        state = {
            "position": np.array([index, step, cuts], dtype=np.int64),
            "time": np.array(t_done),
            "unknowns": self._last.unknowns.copy(),
            "counters": np.array([self.total_iterations, self.total_cuts, self.fallbacks,
                                  self.traced], dtype=np.int64),
        }
        for name in _EXTRA_COUNTERS:  # the rest of the nonlinear core's counts
            state[f"counter_{name}"] = np.array(getattr(self.counters, name), dtype=np.int64)
        if isinstance(self._space, CondensedSpace) and self._last_coefficients is not None:
            # the condensed state itself and the order its columns were made in: a resumed
            # run rebuilds them and goes on bit for bit
            batches = self._space.batches
            state["condensed_coefficients"] = self._last_coefficients.copy()
            state["condensed_springs"] = (np.concatenate(batches) if batches
                                          else np.zeros(0, dtype=np.int64))
            state["condensed_batches"] = np.array([b.size for b in batches], dtype=np.int64)
            # what each batch stands for (springs or contact cells; older checkpoints:
            # springs only)
            state["condensed_kinds"] = np.array([int(k) for k in self._space.batch_kinds],
                                                dtype=np.int64)
        return state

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
        for name in _EXTRA_COUNTERS:  # older checkpoints: none, counted from the resume
            if f"counter_{name}" in r:
                setattr(self.counters, name, int(r[f"counter_{name}"]))
        if isinstance(x, CondensedVector):
            space = self._space
            if r["unknowns"].shape != (space.num_local,):
                raise ValueError(f"checkpoint holds {r['unknowns'].size} local unknowns, this "
                                 f"rank has {space.num_local}")
            if "condensed_coefficients" in r and len(space.batches) == 0:
                sizes = r["condensed_batches"].astype(np.int64)
                springs = r["condensed_springs"].astype(np.int64)
                kinds = [Batch(int(k)) for k in r.get("condensed_kinds",
                                                      np.zeros(sizes.size, np.int64))]
                space.replay(np.split(springs, np.cumsum(sizes)[:-1]) if sizes.size else [],
                             kinds)
                x.kind, x.coefficients = Kind.DISP, r["condensed_coefficients"].copy()
            else:  # a checkpoint of the full-space path: its unknowns as a column
                space.add_state(r["unknowns"]).copy(x)
        else:
            with x.localForm() as loc:
                if loc.array.shape != r["unknowns"].shape:
                    raise ValueError(f"checkpoint holds {r['unknowns'].size} local unknowns, "
                                     f"this rank has {loc.array.size}")
                loc.array[:] = r["unknowns"]
        t_done = float(r["time"])
        self.position = (index, t_done, step, cuts)
        self._resume = None
        # the loop lets a cut step grow back by one halving after every accepted step
        return index, t_done, step, max(0, cuts - 1)
