# SPDX-License-Identifier: MIT
r"""Newton's method with a backtracking line search on the spring system.

Solves :math:`r(a) = b - K_{base} a - q(a) = 0` (:mod:`cdbbm_fx.solve.problem`) from the
start value in ``x``: per iteration the springs are linearised at :math:`a_k` (the
consistent tangent of the bilinear law, Eqs. 31–34: the softening slope for a loading
spring, the secant otherwise, zero once failed),

.. math:: A(a_k)\, \Delta a = r(a_k), \qquad a_{k+1} = a_k + \alpha\, \Delta a,

with :math:`\alpha = 1, \tfrac12, \dots, \tfrac1{16}` halved while
:math:`|r(a_{k+1})| > (1 - 10^{-4}\alpha)\,|r(a_k)|` (Armijo's rule on the residual norm).
The line search breaks the 2-cycles of springs at a kink of the law (the onset, the full
opening, the loading/unloading switch); a spring that switches branch twice gets the chord
through its last two iterates (:meth:`CohesiveTerm.register_iterate`).

Convergence: :math:`|r| \le \text{tol}\cdot|b|` (``residual_tolerance``, 1e-12 by default:
b holds the penalty forces of the prescribed displacements, so this is ~1e-4 N on the
DCB's ~40 N, well above the round-off floor :math:`\varepsilon\|K\|\|a\|` ≈ 1e-14 ‖b‖).
A *stall*, ``stall_limit`` iterations in a row that do not halve the best ‖r‖, means no
equilibrium nearby (a local snap-back): Newton gives up early, each wasted iteration
costing a solve; with ``stall_tolerance`` > 0 a stall whose best iterate is below
``stall_tolerance``·‖b‖ is accepted at that iterate instead (a spring at a kink of its
law can stop Newton a few digits short of 1e-12; the dynamic stepper's choice).

*Tightening* (``tighten_tolerance`` > 0, the quasi-static stepper's 1e-15): a converged
iterate gets up to ``tighten_iterations`` more full Newton steps while
:math:`|r| > \text{tighten\_tolerance}\cdot|b|`, each kept only if it lowers |r|
(:func:`tighten`). Where a penalty force dominates b (a prescribed lever displacement:
k·V·C with k = supports.stiffness·E·B: ‖b‖ ≈ 1e9–3e10 N on the laminate MMB) 1e-12‖b‖ is
1e-3–3e-2 N, and the load read from the penalty spring is off by about ‖r‖: measured, GMRES
on an old LU (the parallel path) leaves one-iteration elastic steps at 1e-14–1e-12‖b‖,
loads scattered by up to ~4e-4 N, 2–8e-6 of the peak; one more step takes them to the
floor (1–8e-16‖b‖).
A blanket 1e-15 instead would fail a step whose floor is above it (the ENF's is
1.4e-14‖b‖); tightening never does: it stops at the floor's estimate, and a step that
does not lower |r| is undone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

__all__ = ["NewtonOptions", "NewtonResult", "newton", "tighten"]


@dataclass(frozen=True)
class NewtonOptions:
    """Limits and tolerances of :func:`newton`.

    Attributes:
        max_iterations: Linear solves allowed [-].
        residual_tolerance: Converged at ``|r| ≤ residual_tolerance · |b|`` [-].
        stall_limit: Iterations in a row without halving the best |r| before Newton gives
            up (0: never) [-].
        stall_tolerance: Accept a stall whose best |r| is at most this times |b|, at its
            best iterate (0: never) [-].
        tighten_tolerance: After convergence, more full Newton steps while
            ``|r| > tighten_tolerance · |b|``, each kept only if it lowers |r|
            (:func:`tighten`; 0: none) [-].
        tighten_iterations: Those extra solves at most [-].
    """

    max_iterations: int
    residual_tolerance: float = 1e-12
    stall_limit: int = 3
    stall_tolerance: float = 0.0
    tighten_tolerance: float = 0.0
    tighten_iterations: int = 2


class NewtonResult(NamedTuple):
    """Outcome of :func:`newton`.

    Attributes:
        converged: Whether ``x`` holds an accepted solution.
        iterations: Linear solves done to convergence.
        stall_accepted: Converged by accepting a stall (``stall_tolerance``).
        tightened: Linear solves of the tightening after convergence (:func:`tighten`).
    """

    converged: bool
    iterations: int
    stall_accepted: bool = False
    tightened: int = 0


def line_search(problem: Any, b: Any, x: Any, dx: Any, r_norm: float) -> float:
    """Take ``x += α dx`` with α backtracked on |r| (module docstring); return the new |r|."""
    alpha, previous = 1.0, r_norm
    x.axpy(alpha, dx)
    r_norm = problem.residual(x, b)
    while r_norm > (1.0 - 1e-4 * alpha) * previous and alpha > 1.0 / 16:
        x.axpy(-0.5 * alpha, dx)
        alpha *= 0.5
        r_norm = problem.residual(x, b)
    return r_norm


def tighten(problem: Any, b: Any, x: Any, r_norm: float, b_norm: float,
            options: NewtonOptions) -> int:
    r"""Full Newton steps from a converged ``x`` while they lower |r|; the solves done.

    Up to ``options.tighten_iterations`` steps while |r| is above both
    :math:`\text{tighten\_tolerance}\cdot|b|` and the problem's round-off floor
    (``problem.residual_floor(x, b)`` where it has one:
    :meth:`~cdbbm_fx.solve.problem.SpringProblem.residual_floor`). A step that does not
    lower |r| is undone (``x``, :attr:`r` and the springs' trial state back to the
    previous iterate) and ends the tightening, so the result is never worse than the
    converged iterate; one that lowers |r| but does not halve it is kept and ends it (the
    floor is near). No line search: near the floor it would only backtrack.

    Args:
        problem: The spring system, linearised at ``x`` with :attr:`r` its residual.
        b: The right-hand side [N].
        x: The converged iterate (updated in place) [mm].
        r_norm: ``|r(x)|`` [N].
        b_norm: ``|b|`` [N].
        options: ``tighten_tolerance`` and ``tighten_iterations``.
    """
    target = options.tighten_tolerance * b_norm
    if options.tighten_tolerance <= 0.0 or r_norm <= target:
        return 0
    floor = getattr(problem, "residual_floor", None)
    if floor is not None:  # a step below the round-off floor would not lower |r|
        target = max(target, floor(x, b))
    done = 0
    while done < options.tighten_iterations and r_norm > target:
        previous, r_previous = problem.vector("tighten:x"), problem.vector("tighten:r")
        x.copy(previous)
        problem.r.copy(r_previous)
        cohesive = getattr(problem, "cohesive", None)
        saved = cohesive.snapshot() if cohesive is not None else None
        problem.register_iterate()
        problem.solve(problem.r, problem.dx)
        done += 1
        x.axpy(1.0, problem.dx)
        new_norm = problem.residual(x, b)
        if not new_norm < r_norm:  # the round-off floor (or a NaN): keep the previous
            previous.copy(x)
            r_previous.copy(problem.r)
            if cohesive is not None:
                cohesive.restore(saved)
            break
        halved = new_norm <= 0.5 * r_norm
        r_norm = new_norm
        if not halved:  # kept, but the floor is near: another step would not pay
            break
    return done


def newton(problem: Any, b: Any, x: Any, options: NewtonOptions) -> NewtonResult:
    """Solve ``r(x) = 0`` from the value in ``x`` (updated in place).

    Args:
        problem: The spring system (:class:`cdbbm_fx.solve.problem.SpringProblem`, or any
            object with its ``residual``, ``solve``, ``register_iterate``, ``r``, ``dx``
            and ``vector``).
        b: The right-hand side [N].
        x: Start value on entry, last (or accepted) iterate on return [mm].
        options: Limits and tolerances.

    Returns:
        Whether it converged, and the linear solves done. The springs are left linearised
        at ``x``.
    """
    b_norm = b.norm()
    r_norm = problem.residual(x, b)
    stalled, best = 0, r_norm
    keep_best = options.stall_tolerance > 0.0
    if keep_best:
        best_x = problem.vector("newton:best")
        best_kept = r_norm
        x.copy(best_x)
    n = options.max_iterations
    for it in range(1, n + 1):
        problem.register_iterate()
        problem.solve(problem.r, problem.dx)
        if not np.isfinite(problem.dx.norm()):
            return NewtonResult(False, it)
        r_norm = line_search(problem, b, x, problem.dx, r_norm)
        if r_norm < 0.5 * best:
            best, stalled = r_norm, 0
        else:
            stalled += 1
        if keep_best and r_norm < best_kept:
            best_kept = r_norm
            x.copy(best_x)
        # an iterate is tested only while solves remain: the last solve's iterate is not
        if it < n and r_norm <= options.residual_tolerance * b_norm:
            return NewtonResult(True, it,
                                tightened=tighten(problem, b, x, r_norm, b_norm, options))
        if options.stall_limit and stalled >= options.stall_limit:
            if keep_best and best_kept <= options.stall_tolerance * b_norm:
                best_x.copy(x)
                problem.residual(x, b)  # the springs' state of that iterate
                return NewtonResult(True, it, stall_accepted=True)
            return NewtonResult(False, it)
    return NewtonResult(False, n)
