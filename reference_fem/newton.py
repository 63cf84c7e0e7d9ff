# SPDX-License-Identifier: MIT
r"""Newton's method for one load step with a linear path-following constraint.

Unknowns: the displacement :math:`u` and the generalized force :math:`\lambda`. Equations:

.. math::

    r(u, \lambda) = K_b u + f_s(u) - \lambda \hat f = 0, \qquad
    g(u, \lambda) = \alpha\, c^T u + \beta \lambda - \gamma = 0,

with :math:`f_s` the spring forces, :math:`(\alpha, \beta, \gamma)` set by the load
control (:mod:`reference_fem.control`) and :math:`c` the load pattern :math:`\hat f`
(displacement and dissipation control) or one spring's opening (opening control). Each
iteration solves the bordered system by two solves with the same factorization,
:math:`K a = \hat f` and :math:`K b = r`:
:math:`\Delta\lambda = (-g + \alpha c^T b)/(\alpha c^T a + \beta)`,
:math:`\Delta u = -b + \Delta\lambda\, a` (the CDBBM's bordered Newton uses the same
:func:`cdbbm_fx.solve.constraint.bordered_increment`).

Robustness:

* :math:`K` is the consistent tangent of the springs (softening slope where a spring loads
  on its softening branch). A spring that flips regime twice in one step (elastic or
  softening at the onset kink, loading or unloading, open or closed) uses the chord
  between its last two iterates from then on (:func:`_chord_stiffness`); when a line
  search cannot reduce the residual, the springs that just changed regime get chords, or,
  if none did, every spring uses its secant (the damped fallback) for the rest of the
  step; a failed solve also switches to secants.
* When a full step changes only the contact set (pre-cracked pairs opening or closing),
  it is taken whole, an active-set (semi-smooth) Newton step, up to
  :data:`MAX_CONTACT_STEPS` times.
* The step stops early (and is cut by the caller) when the residual stagnates: it has not
  halved over :data:`STAGNATION_WINDOW` iterations while the contact set stood still.
* A backtracking line search halves the step until :math:`\|r\|` decreases (Armijo,
  :math:`c = 10^{-4}`), keeping the best trial after :data:`MAX_LINE_SEARCH` halvings.
  Taken whole are: the first step (the predictor that satisfies the constraint), chord
  steps (a secant iteration on kinks need not decrease :math:`\|r\|` monotonically) and
  contact-only steps.
* A spring that fails in an accepted iterate stays failed for the rest of the step
  (:func:`latch_failures`); an iterate whose history the law rejects (a wild predictor
  that fails the whole ligament) stops the solve, which is then cut. At convergence its
  history is booked at the converged openings, like every other spring's
  (:func:`_book_failures_at_converged`), so it does not depend on the Newton path.
* Convergence: :math:`\|r\|_2 \le \mathrm{tol}\cdot\max(|\lambda|\,\|\hat f\|, F_0)` and
  :math:`|g| \le \mathrm{tol}\cdot|g_0|`, with :math:`g_0` the mismatch at the start of the
  step (the increment asked for).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from cdbbm_fx.laws.bilinear import CohesiveState
from cdbbm_fx.solve.constraint import bordered_increment

from .algebra import PairSystem
from .interface import SpringResponse

__all__ = ["MAX_LINE_SEARCH", "Constraint", "StepOutcome", "latch_failures", "solve_step"]

#: Halvings of the line search before the best trial is taken.
MAX_LINE_SEARCH = 6

#: Stagnation: stop when ||r|| has not fallen below this factor of its value
#: :data:`STAGNATION_WINDOW` iterations earlier (the step is then cut).
STAGNATION_FACTOR = 0.5
STAGNATION_WINDOW = 5

#: Whole Newton steps allowed per solve while only the contact set changes.
MAX_CONTACT_STEPS = 12

_EPS = float(np.finfo(np.float64).eps)


def _all_ranks(system: PairSystem, flag: bool) -> bool:
    """Logical AND of ``flag`` over the ranks of ``system``."""
    from mpi4py import MPI

    return bool(system.V.mesh.comm.allreduce(bool(flag), op=MPI.LAND))


def _any_ranks(system: PairSystem, flag: bool) -> bool:
    """Logical OR of ``flag`` over the ranks of ``system``."""
    from mpi4py import MPI

    return bool(system.V.mesh.comm.allreduce(bool(flag), op=MPI.LOR))


def _softening_changed(new: SpringResponse, old: SpringResponse) -> np.ndarray:
    """Pairs whose cohesive springs changed between elastic/unloading and softening.

    Contact changes (open/closed) are left to the active-set Newton iteration itself.
    """
    return np.asarray((new.regime & 3) != (old.regime & 3))


def _chord_stiffness(
    resp: SpringResponse,
    openings: tuple[np.ndarray, np.ndarray],
    prev: tuple[SpringResponse, tuple[np.ndarray, np.ndarray]],
    mask: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-pair stiffness with chords ``Δf/Δδ`` between the last two iterates where ``mask``.

    For a spring whose regime flips (elastic/softening at the onset kink δ0,
    loading/unloading, open/closed), the chord between the last two iterates of its
    piecewise-linear force–opening curve replaces the tangent: a one-dimensional secant
    (regula falsi) step, which does not oscillate across the kink. Chords are clipped to
    the range of the two tangents; where the opening did not change, the tangent is kept.
    """
    n = resp.normal_tangent.size
    f_old, (dn_old, ds_old) = prev[0].force_value, prev[1]
    out = []
    for k, (d_now, d_old, t_now, t_old) in enumerate((
        (openings[0], dn_old, resp.normal_tangent, prev[0].normal_tangent),
        (openings[1], ds_old, resp.shear_tangent, prev[0].shear_tangent),
    )):
        f_now_k = resp.force_value[2 * k * n: (2 * k + 1) * n]
        f_old_k = f_old[2 * k * n: (2 * k + 1) * n]
        dd = d_now - d_old
        scale = np.maximum(np.abs(d_now), np.abs(d_old))
        ok = mask & (np.abs(dd) > 1e-12 * np.maximum(scale, 1e-300))
        slope = np.divide(f_now_k - f_old_k, dd, out=np.zeros(n), where=ok)
        slope = np.clip(slope, np.minimum(t_now, t_old), np.maximum(t_now, t_old))
        out.append(np.where(ok, slope, t_now))
    return out[0], out[1]


def latch_failures(state: CohesiveState, trial: CohesiveState,
                   newly_failed: np.ndarray) -> CohesiveState:
    """``state`` with the springs ``newly_failed`` in ``trial`` marked failed (frozen).

    Within one step, a spring that fails in an accepted iterate stays failed for the
    remaining iterations (its history and failure energy are taken from ``trial``), so
    the residual of a mixed-mode failure, whose traction drops to zero before the final
    opening, does not switch back and forth between iterations.
    """
    nf = np.asarray(newly_failed, dtype=np.bool_)
    assert state.failure_energy is not None and trial.failure_energy is not None

    def pick(name: str) -> np.ndarray:
        return np.where(nf, getattr(trial, name), getattr(state, name))

    # the other springs keep the step's start (openings: the start of their opening path)
    return CohesiveState(
        kappa_normal=pick("kappa_normal"), kappa_shear=pick("kappa_shear"),
        failed=state.failed | nf, failure_energy=pick("failure_energy"),
        normal_opening=pick("normal_opening"), shear_opening=pick("shear_opening"),
        damage=pick("damage"), dissipated=pick("dissipated"),
    )


def _book_failures_at_converged(system: PairSystem, space: Any, start: CohesiveState,
                                 state: CohesiveState, resp: SpringResponse) -> SpringResponse:
    """The converged response with the step's latched failures booked at the converged point.

    :func:`latch_failures` freezes a spring at the first iterate in which it fails, so its
    history (κ, failure energy) would depend on the Newton path, not only on the converged
    displacement: for the coupled law, whose failure energy follows the mode mix along the
    step, that made a parallel run (another round-off, another iterate) book a failure
    differently from a serial one. A latched spring that the law, evaluated from the
    step's start at the converged openings, also finds failed takes that history instead;
    one that it finds intact (its opening fell back below the final opening after the
    latch) keeps the iterate's. Failed springs carry no cohesive traction, so the forces
    and the residual do not change.
    """
    latched = np.asarray(state.failed & ~start.failed, dtype=np.bool_)
    if not _any_ranks(system, bool(np.any(latched))):
        return resp
    final = space.evaluate(start)
    rebook = latched & np.asarray(final.cohesive.newly_failed, dtype=np.bool_)
    if not _any_ranks(system, bool(np.any(rebook))):
        return resp
    return space.evaluate(latch_failures(state, final.trial, rebook))


class Constraint(NamedTuple):
    r"""Linear step constraint :math:`\alpha\, c^T u + \beta\lambda = \gamma`.

    Attributes:
        alpha: Coefficient of :math:`c^T u` (N or -).
        beta: Coefficient of the generalized force λ (mm or -).
        gamma: Right-hand side (mm, N, N·mm or -).
        kind: ``"displacement"``, ``"dissipation"``, ``"opening"`` or ``"force"``.
        functional: The vector :math:`c` (a dolfinx Function, owned values valid), or
            None for the load pattern :math:`\hat f` (then :math:`c^T u = V`). The
            opening control (:func:`reference_fem.interface.opening_functional`) measures
            one spring's normalised opening.
    """

    alpha: float
    beta: float
    gamma: float
    kind: str
    functional: Any = None


class StepOutcome(NamedTuple):
    """Result of one Newton solve.

    Attributes:
        converged: Whether both tolerances were met.
        lam: Generalized force at the end (N).
        iterations: Linear solves (tangent factorizations) used.
        residual: Final residual norm (N).
        response: Spring response at the end point.
        secant: Whether the all-secant fallback was used.
        line_searches: Iterations in which the line search shortened the step.
        reason: Why it stopped, for messages.
    """

    converged: bool
    lam: float
    iterations: int
    residual: float
    response: SpringResponse
    secant: bool
    line_searches: int
    reason: str


def solve_step(
    system: PairSystem,
    u: Any,
    lam: float,
    state: CohesiveState,
    constraint: Constraint,
    *,
    max_iterations: int,
    tolerance: float,
    force_floor: float,
    monitor: Callable[[int, float, float, SpringResponse], None] | None = None,
    max_contact_steps: int = MAX_CONTACT_STEPS,
) -> StepOutcome:
    """Solve one step from ``(u, lam)``; ``u`` is updated in place.

    Args:
        system: The assembled system.
        u: Displacement Function: the start (the last converged state) on entry, the
            last iterate on return (the caller restores it if not converged).
        lam: Generalized force at the start (N).
        state: Converged cohesive history (not modified).
        constraint: The step constraint.
        max_iterations: Largest number of linear solves.
        tolerance: Relative tolerance.
        force_floor: Force scale ``F_0`` below which the residual is measured absolutely
            (N).
        max_contact_steps: Whole (active-set) steps allowed while only the contact set
            changes.
        monitor: Called as ``monitor(iteration, ||r||, g, response)`` at every iterate
            (diagnostics).

    Returns:
        The outcome.
    """
    springs = system.springs
    alpha, beta, gamma = constraint.alpha, constraint.beta, constraint.gamma
    space = system.step(u, state, constraint.functional)
    start = state  # the converged history; ``state`` takes the step's latched failures
    resp = space.evaluate(state)
    rn = space.residual(lam, resp)
    n = springs.size
    flips = np.zeros(n, dtype=np.int32)
    chord = np.zeros(n, dtype=np.bool_)
    prev: tuple[SpringResponse, tuple[np.ndarray, np.ndarray]] | None = None
    secant_all = False
    line_searches = 0
    contact_steps = 0
    contact_moving = False
    history: list[float] = []
    reason = "maximum iterations"
    for it in range(max_iterations + 1):
        V = space.measure()
        g = alpha * V + beta * lam - gamma
        f_ref = max(abs(lam) * space.fhat_norm, force_floor)
        # The initial mismatch g0 (the increment asked for) is the scale of g; the terms
        # of g only bound its round-off (they cancel in the dissipation constraint).
        if it == 0:
            g0 = abs(g)
        g_ref = max(g0, 1e3 * _EPS * (abs(alpha * V) + abs(beta * lam) + abs(gamma)), 1e-300)
        if monitor is not None:
            monitor(it, rn, g, resp)
        if not np.isfinite(rn):
            reason = "non-finite residual"
            break
        if rn <= tolerance * f_ref and abs(g) <= tolerance * g_ref:
            resp = _book_failures_at_converged(system, space, start, state, resp)
            space.finish()
            return StepOutcome(True, lam, it, rn, resp, secant_all, line_searches, "converged")
        history.append(rn)
        if (it >= STAGNATION_WINDOW + 2 and not contact_moving
                and rn > STAGNATION_FACTOR * history[-1 - STAGNATION_WINDOW]):
            reason = "stagnation"
            break
        if it == max_iterations:
            break
        openings = space.openings()
        if secant_all:
            space.assemble_operator(resp, resp.normal_secant, resp.shear_secant)
        elif prev is not None and np.any(chord):
            kn, ks = _chord_stiffness(resp, openings, prev, chord)
            space.assemble_operator(resp, kn, ks)
        else:
            space.assemble_operator(resp)
        ok, a, b, fa, fb = space.solve()
        if not ok:
            if secant_all:
                reason = "linear solve failed"
                break
            secant_all = True
            continue
        dlam = bordered_increment(g, alpha, beta, fa, fb)
        if dlam is None:
            reason = "singular constraint"
            break
        du = dlam * a - b
        base = space.iterate()
        s, best = 1.0, None
        changed_full = np.zeros(n, dtype=np.bool_)
        # The predictor, and chord steps (a secant method on the kinks), are taken whole.
        full = it == 0 or _any_ranks(system, bool(np.any(chord)))
        for k_ls in range(MAX_LINE_SEARCH + 1):
            space.set_iterate(base + s * du)
            trial = space.evaluate(state)
            rnt = space.residual(lam + s * dlam, trial)
            if k_ls == 0:
                changed_full = _softening_changed(trial, resp)
                # Only the contact set changed: a semi-smooth (active-set) Newton step,
                # taken whole while the contact set keeps changing.
                contact_only = (not _any_ranks(system, bool(np.any(changed_full)))) and (
                    _any_ranks(system, bool(np.any((trial.regime & 4) != (resp.regime & 4)))))
                if contact_only and contact_steps < max_contact_steps:
                    contact_steps += 1
                    best = (s, trial, rnt)
                    break
            if full or (np.isfinite(rnt) and rnt <= (1.0 - 1e-4 * s) * rn):
                best = (s, trial, rnt)
                break
            if best is None or (np.isfinite(rnt) and rnt < best[2]):
                best = (s, trial, rnt)
            s *= 0.5
        assert best is not None
        s, new, rn_new = best
        if s < 1.0:
            line_searches += 1
        changed = _softening_changed(new, resp)
        if rn_new >= rn and not full:
            # No descent along the tangent step: chords for the springs that the full step
            # moved to another regime, or secants everywhere if it moved none (damped
            # fallback).
            if _any_ranks(system, bool(np.any(changed_full & ~chord))):
                chord |= changed_full
            else:
                secant_all = True
        contact_moving = not _all_ranks(
            system, bool(np.all((new.regime & 4) == (resp.regime & 4))))
        prev = (resp, openings)
        resp = new
        space.set_iterate(base + s * du)
        lam = lam + s * dlam
        rn = space.residual(lam, resp)
        flips += changed
        chord |= flips >= 2
        if _any_ranks(system, bool(np.any(resp.cohesive.newly_failed))):
            try:
                latched: CohesiveState | None = latch_failures(
                    state, resp.trial, resp.cohesive.newly_failed)
            except ValueError:  # a wild iterate (a singular predictor): not a history
                latched = None
            if not _all_ranks(system, latched is not None):
                reason = "invalid spring history"
                break
            assert latched is not None
            state = latched
            resp = space.evaluate(state)
            rn = space.residual(lam, resp)
    space.finish()
    return StepOutcome(False, lam, it, rn, resp, secant_all, line_searches, reason)
