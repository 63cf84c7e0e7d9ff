# SPDX-License-Identifier: MIT
"""The nonlinear core of the CDBBM: one implementation for every stepper.

A CDBBM step solves the spring system :math:`r(a) = b - K_{base} a - q(a) = 0` (the
sub-block equilibrium of Eq. 3, or the DDA step of Eq. 8 with its inertia in
:math:`K_{base}` and b; q the cohesive springs of Eqs. 16–36 and the contact springs). The
steppers (:mod:`cdbbm_fx.stepping.quasi_static`, :mod:`cdbbm_fx.stepping.dynamic`,
:mod:`cdbbm_fx.stepping.contact`) are drivers over these modules, one job each:

- :mod:`~cdbbm_fx.solve.problem`: the residual (ghost-correct spring forces), the
  operator and its solves (:class:`SpringProblem`);
- :mod:`~cdbbm_fx.solve.linear`: the solve dispatch (Woodbury on an old LU, GMRES on an
  old LU, LU refactorized only when the operator changed) and a per-Δt cache;
- :mod:`~cdbbm_fx.solve.newton`: Newton with backtracking line search, and the
  tightening of a converged iterate;
- :mod:`~cdbbm_fx.solve.secant`: the (monotone) secant iteration and Newton's polish;
- :mod:`~cdbbm_fx.solve.constraint`: a linear constraint α cᵀa + β λ = γ and the
  bordered increment (shared with the FE reference);
- :mod:`~cdbbm_fx.solve.trace`: bordered Newton and the snap-back trace (local arc
  length, Alfano & Crisfield 2003);
- :mod:`~cdbbm_fx.solve.nonlinear`: one attempt at a step, Newton → trace → secant;
- :mod:`~cdbbm_fx.solve.open_close`: the open–close iteration around a solve;
- :mod:`~cdbbm_fx.solve.stepsize`: the step-size controller (shared with the FE
  reference).
"""

from cdbbm_fx.solve.constraint import LinearConstraint, bordered_increment
from cdbbm_fx.solve.linear import (
    DirectSolve,
    KrylovSolve,
    LinearBackend,
    SolverCache,
    SolverTotals,
    WoodburySolve,
    create_crack_backend,
)
from cdbbm_fx.solve.newton import NewtonOptions, NewtonResult, newton, tighten
from cdbbm_fx.solve.nonlinear import (
    CounterAttribute,
    Method,
    NonlinearSolver,
    SolverCounters,
    StepStart,
)
from cdbbm_fx.solve.open_close import OpenCloseResult, iterate_open_close
from cdbbm_fx.solve.problem import SpringProblem, add_local_forces
from cdbbm_fx.solve.secant import polish, secant
from cdbbm_fx.solve.stepsize import (
    StepFailure,
    StepRule,
    StepSizeController,
    create_step_controller,
)
from cdbbm_fx.solve.trace import (
    BorderedResult,
    LoadPath,
    SnapBackTrace,
    bordered_newton,
    create_load_path,
    create_opening_control,
)

__all__ = [
    "BorderedResult",
    "CounterAttribute",
    "DirectSolve",
    "KrylovSolve",
    "LinearBackend",
    "LinearConstraint",
    "LoadPath",
    "Method",
    "NewtonOptions",
    "NewtonResult",
    "NonlinearSolver",
    "OpenCloseResult",
    "SnapBackTrace",
    "SolverCache",
    "SolverCounters",
    "SolverTotals",
    "SpringProblem",
    "StepFailure",
    "StepRule",
    "StepSizeController",
    "StepStart",
    "WoodburySolve",
    "add_local_forces",
    "bordered_increment",
    "bordered_newton",
    "create_crack_backend",
    "create_load_path",
    "create_opening_control",
    "create_step_controller",
    "iterate_open_close",
    "newton",
    "polish",
    "secant",
    "tighten",
]
