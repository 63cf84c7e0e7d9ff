# SPDX-License-Identifier: MIT
r"""Dynamic crack growth: the DDA implicit step (paper Eq. 8) with cohesive springs.

Each time step solves the DDA equation of motion at :math:`t_{n+1}` (constant acceleration
over the step, Eqs. 5–8) with the nonlinear cohesive forces :math:`q(a)`,

.. math::

    \tfrac{2}{\Delta t^2} M (a - a_n - \Delta t\, v_n) + K a + q(a) = f(t_{n+1}),

to convergence (not DDA's single update of the spring states per step, which lags the
crack): Newton with line search (:mod:`cdbbm_fx.solve.newton`) on the spring system of
:mod:`cdbbm_fx.solve.problem` with the effective base operator :math:`K + (2/\Delta t^2) M`
[N/mm] and the right-hand side :math:`b = f(t_{n+1}) + (2/\Delta t^2) M (a_n + \Delta t\,
v_n)` [N]; a stall whose best residual is below ``stall_tolerance`` (1e-8) × ‖b‖ is
accepted (a spring at a kink of its law can stop Newton a few digits short of its
1e-12); with contact inside the open–close iteration. The velocity is then
:math:`v_{n+1} = 2 (a_{n+1} - a_n)/\Delta t - v_n` (Eq. 7), and ``dynamic_ratio`` × that
is carried into the next step.

Step control (:mod:`cdbbm_fx.solve.stepsize`, rule ``DYNAMIC``): the base step is
``t_end / num_steps``. A step whose iteration fails is quartered (``max_cuts`` halvings at
most) and retried from the committed state; the inertia term :math:`2M/\Delta t^2` grows
as :math:`\Delta t` shrinks, so a local snap-back at the crack tip (a spring softening
faster than the arms can unload) that has no static equilibrium nearby becomes a resolved
dynamic event: the energy it releases goes into kinetic energy. After a cut the step
grows back by a factor 2 per accepted step of at most ``easy_iterations`` iterations.

*Relaxation at the last cut.* A crack jump that Newton cannot resolve at the smallest
allowed step is passed quasi-statically: the step's limit :math:`\Delta t \to \infty`,
:math:`K a + q(a) = f(t_{n+1})`, is solved by the quasi-static chain of
:mod:`cdbbm_fx.solve.nonlinear` (Newton; the snap-back trace from :math:`(a_n, t_n)`; the
secant iteration polished by Newton), and the velocity of the motion before the jump,
:math:`v_n`, is carried on (the jump is not in it). The energy the snap-back releases
(the area its path encloses) then leaves the balance, as in a quasi-static run. A
dynamic step evaluates the spring forces at its end, where a failed spring carries none,
yet books the spring's work to failure: a jump of several springs within one step
*creates* up to that work (a secant relaxation of the dynamic step created 39.6 N·mm,
with W = 44.3 N·mm, on the coarse dynamic ENF: docs/robustness.md).

Energies, every step (N·mm): the external work :math:`W` (trapezoidal rule on the
load–opening record, done by the plan), the elastic energy, the kinetic energy
:math:`\tfrac12 v^T M v` after the dynamic ratio, the energy the dynamic ratio removes,
:math:`\sum \tfrac12 (1 - r^2)\, \hat v^T M \hat v`, and the dissipation of the springs.
What is left, :math:`W - U - K - D - D_{ratio}`, is the scheme's own algorithmic
dissipation (:math:`\tfrac12 \Delta a^T K \Delta a` per step for a linear system: the
step is Newmark's with β = ½, γ = 1), the releases of relaxed jumps, and quadrature error.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve import (
    CounterAttribute,
    NewtonOptions,
    NonlinearSolver,
    SnapBackTrace,
    SolverCache,
    SolverCounters,
    SolverTotals,
    SpringProblem,
    StepFailure,
    StepRule,
    create_crack_backend,
    create_load_path,
    create_step_controller,
    iterate_open_close,
    newton,
)
from cdbbm_fx.solve.lowrank import compute_spring_directions, low_rank_applies
from cdbbm_fx.solve.problem import copy_with_ghosts
from cdbbm_fx.solve.system import SubBlockSystem, TermTimer
from cdbbm_fx.stepping.quasi_static import POLISH_BELOW, STALL_LIMIT
from cdbbm_fx.terms.base import Operator
from cdbbm_fx.terms.cohesive import CohesiveTerm
from cdbbm_fx.terms.contact import ContactTerm

__all__ = ["CACHED_LEVELS", "EASY_ITERATIONS", "STALL_TOLERANCE", "DynamicCrackState",
           "DynamicCrackStepper", "SolverTotals"]

#: Newton accepts a stall whose best residual is below this fraction of ‖b‖ (a spring at
#: a kink of its law can stop it a few digits short of its tolerance).
STALL_TOLERANCE = 1e-8
#: A step this easy (Newton iterations) lets the next one grow back.
EASY_ITERATIONS = 4
#: Serial: one Woodbury solver per step size is kept for the last this many sizes.
CACHED_LEVELS = 12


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
        residual_tolerance: Newton stops at ``‖r‖ ≤ residual_tolerance · ‖b‖``.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        timer: Where phase times go.
        contact: The contact term, or None: with contact, every step runs the open–close
            iteration around its nonlinear solve.
        max_open_close: Open–close rounds per attempt before the step is cut.

    Attributes:
        relaxations: Steps Newton did not solve at the last cut, relaxed quasi-statically
            (module docstring).
        trace_snap_backs: Whether that relaxation follows snap-backs along the path
            before its secant iteration.

    Serial runs solve with one LU + Woodbury solver (:mod:`cdbbm_fx.solve.lowrank`) per
    step size, since Δt enters the operator as 2M/Δt² (full rank), the last
    :data:`CACHED_LEVELS` of them kept; MPI runs GMRES on the last LU. Newton gives up a
    step after :data:`~cdbbm_fx.stepping.quasi_static.STALL_LIMIT` iterations without
    halving its best residual, unless that residual is below :data:`STALL_TOLERANCE`
    times ‖b‖ (``stall_accepts``); a step of at most :data:`EASY_ITERATIONS` iterations
    lets the next one grow back.
    """

    fallbacks = CounterAttribute()
    traced = CounterAttribute()
    polished = CounterAttribute()
    unpolished = CounterAttribute()
    stall_accepts = CounterAttribute()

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
        self.counters = SolverCounters()
        self.smallest_dt = self.dt
        self.relaxations = 0
        self.trace_snap_backs = True
        self.solver: SolverTotals | None = SolverTotals()

    # -- driver -----------------------------------------------------------------------------
    def run(self, on_step: Callable[[DynamicCrackState], None]) -> DynamicCrackState | None:
        """Step to :attr:`t_end`, calling ``on_step`` after every accepted step."""
        from petsc4py import PETSc

        sys_, coh = self.system, self.cohesive
        K = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
        M = sys_.assemble(sys_.create_matrix(), Operator.MASS)
        base = K.duplicate(copy=True)
        # the step's spring system on K + (2/h²) M, and its quasi-static limit on K (h → ∞);
        # both hold the cohesive springs' reference stiffness of K
        problem = SpringProblem(sys_, base, cohesive=coh, contact=self.contact,
                                timer=self.timer)
        still = SpringProblem(sys_, K, cohesive=coh, contact=self.contact, timer=self.timer)
        cache = self._create_cache()
        relaxation = self._create_relaxation(still)
        a, v, b, x, da, work, f = (sys_.create_vector() for _ in range(7))
        base_dt = np.nan
        t_done, step, last, damped = 0.0, 0, None, 0.0
        targets = [self.t_end * (n / self.num_steps) for n in range(1, self.num_steps + 1)]
        control = create_step_controller(StepRule.DYNAMIC, max_cuts=self.max_cuts,
                                         easy_iterations=EASY_ITERATIONS)
        try:
            for t_target in targets:
                while t_done < t_target * (1 - 1e-12):
                    h = min(self.dt * control.size, t_target - t_done)
                    problem.backend = cache.get(h if self._low_rank else 0.0)
                    if h != base_dt:  # base = K + (2/h²) M
                        self._set_base(K, M, base, h)
                        base_dt = h
                    if self.contact is not None:
                        self._begin_contact_step(a)
                    self._assemble_rhs(M, a, v, t_done, h, b, f, work)
                    ok, its, rounds = self._attempt(problem, a, b, x)
                    relaxed = False
                    if not ok and control.at_limit:
                        problem.reset_trial()
                        still.backend = cache.get(math.inf)  # (the cache may drop levels)
                        ok, more, rounds = self._relax(relaxation, a, f, x, t_done, h)
                        its += more
                        relaxed = ok
                        self.relaxations += ok
                    self.total_iterations += its
                    if not ok:
                        problem.reset_trial()
                        more = control.cut()
                        if not more:
                            raise StepFailure(
                                f"dynamic step {step + 1} (t = {t_done:.6g} ms): no "
                                f"converged state after {self.max_cuts} halvings of "
                                f"Δt = {self.dt:.4g} ms (solver.max_cuts, loading.steps)"
                            )
                        self.total_cuts += more
                        continue
                    problem.commit(x)
                    self.smallest_dt = min(self.smallest_dt, h)
                    if relaxed:  # the jump is not in v: the motion before it goes on
                        kinetic = self._kinetic(M, v, work)
                    else:  # v_{n+1} = 2Δa/Δt − v_n (Eq. 7), then the dynamic ratio
                        x.copy(da)
                        da.axpy(-1.0, a)
                        v.scale(-1.0)
                        v.axpy(2.0 / h, da)
                        raw = self._kinetic(M, v, work)
                        v.scale(self.ratio)
                        v.ghostUpdate(addv=PETSc.InsertMode.INSERT,
                                      mode=PETSc.ScatterMode.FORWARD)
                        damped += (1.0 - self.ratio**2) * raw
                        kinetic = self.ratio**2 * raw
                    copy_with_ghosts(x, a)
                    t_done += h
                    step += 1
                    with a.localForm() as loc:
                        unknowns = np.array(loc.array, copy=True)
                    last = DynamicCrackState(step, t_done, h, unknowns, its, control.cuts,
                                             kinetic, damped, rounds)
                    on_step(last)
                    control.accepted(its)
        finally:
            cache.clear()
            self.solver = cache.totals
            problem.destroy()
            still.destroy()
            for obj in (K, M, base, a, v, b, x, da, work, f):
                obj.destroy()
        return last

    def _create_cache(self) -> SolverCache:
        """One solver per step size (serial Woodbury), or one shared (GMRES under MPI)."""
        ctx, coh = self.system.ctx, self.cohesive
        self._low_rank = low_rank_applies(ctx, coh)
        directions = (compute_spring_directions(coh.initial, ctx.topology.centroids,
                                                ctx.cell_blocks) if self._low_rank else None)
        return SolverCache(
            lambda: create_crack_backend(ctx, coh, prefix=self.prefix,
                                         lu_package=self.lu_package, timer=self.timer,
                                         low_rank=self._low_rank, directions=directions),
            CACHED_LEVELS)

    def _create_relaxation(self, still: SpringProblem) -> NonlinearSolver:
        """The quasi-static chain (as :mod:`cdbbm_fx.stepping.quasi_static`) on the h → ∞ limit."""
        return NonlinearSolver(
            still, newton=NewtonOptions(self.max_iterations, self.residual_tolerance,
                                        STALL_LIMIT),
            trace=SnapBackTrace(self.max_iterations, self.residual_tolerance)
            if self.trace_snap_backs else None,
            secant_tolerance=self.tolerance, secant_iterations=self.max_iterations,
            monotone=False, polish_below=POLISH_BELOW, counters=self.counters)

    @staticmethod
    def _kinetic(M: Any, v: Any, work: Any) -> float:
        M.mult(v, work)
        return 0.5 * float(v.dot(work))

    # -- one step ---------------------------------------------------------------------------
    def _set_base(self, K: Any, M: Any, base: Any, h: float) -> None:
        """``base = K + (2/h²) M``."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        K.copy(base, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        # M holds a subset of K's nonzeros (AIJ squeezes unused preallocation at assembly)
        base.axpy(2.0 / h**2, M, structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
        self.timer.add("assemble:effective", time.perf_counter() - t0)

    def _assemble_rhs(self, M: Any, a: Any, v: Any, t: float, h: float, b: Any, f: Any,
                      work: Any) -> None:
        """``b = (2/h²) M (a_n + h v_n) + f(t+h)`` (Eq. 8), and ``f = f(t+h)``."""
        a.copy(work)
        work.axpy(h, v)
        M.mult(work, b)
        b.scale(2.0 / h**2)
        self.system.assemble_rhs(f, t + h)
        b.axpy(1.0, f)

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

    def _open_close(self, solve: Callable[[], bool], x: Any) -> tuple[bool, int]:
        result = iterate_open_close(self.contact, solve, x, max_rounds=self.max_open_close)
        self.penetration_exceeded += result.over_tolerance
        return result.converged, result.rounds

    def _attempt(self, problem: SpringProblem, a: Any, b: Any, x: Any
                 ) -> tuple[bool, int, int]:
        """Newton on the step from the committed ``a`` (inside the open–close iteration).

        From the committed state (extrapolating the velocity of a step that relaxed a
        snap-back pushes Newton into a branch with more damage); after an open–close
        change from the last iterate. Returns (converged, iterations, open–close rounds).
        """
        a.copy(x)
        its = 0
        options = NewtonOptions(self.max_iterations, self.residual_tolerance, STALL_LIMIT,
                                STALL_TOLERANCE)

        def solve() -> bool:
            nonlocal its
            self.cohesive.begin_attempt()  # fresh branch-switch counts per open–close round
            result = newton(problem, b, x, options)
            its += result.iterations
            self.stall_accepts += result.stall_accepted
            return result.converged

        ok, rounds = self._open_close(solve, x)
        return ok, its, rounds

    def _relax(self, relaxation: NonlinearSolver, a: Any, f: Any, x: Any, t: float,
               h: float) -> tuple[bool, int, int]:
        """Solve the step's quasi-static limit ``K x + q(x) = f(t + h)`` from ``a``.

        The chain of quasi-static steps (Newton, the snap-back trace from ``(a, t)``, the
        secant with Newton's polish) inside the open–close iteration. Returns
        (converged, iterations, open–close rounds).
        """
        start = relaxation.begin(a)
        a.copy(x)
        its = 0

        def solve() -> bool:
            nonlocal its
            ok, more = relaxation.solve(
                f, x, start, t_new=t + h,
                path=lambda: create_load_path(self.system, t, t + h))
            its += more
            return ok

        ok, rounds = self._open_close(solve, x)
        return ok, its, rounds
