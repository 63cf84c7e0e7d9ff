# SPDX-License-Identifier: MIT
r"""Passing a snap-back of quasi-static crack growth by following it (local arc length).

Under displacement control a cohesive spring that fails can release more energy than the
structure takes up: the equilibrium path turns back (load *and* control displacement
fall) and at the new control value there is no equilibrium near the committed one, so
Newton stalls. The secant iteration relaxes such a step at fixed control, but it converges
linearly and, at a long snap-back (the ENF crack jump), creeps: its change stays at ~1e-5
for hundreds of iterations.

Here the path itself is followed with the control taken over by the opening of the spring
that fails next (the *local arc-length* of Alfano & Crisfield 2003, Int. J. Numer. Meth.
Engng 58: 999–1048; the same idea as the crack-mouth opening control of experiments). Per
sub-step the control spring k (the intact spring nearest to failure by its criterion) and
its opening direction :math:`e = (x_n, x_s)/|x|` (openings in units of the onsets,
:math:`x = \delta/\delta_0`) at the committed state give a linear functional of the
unknowns,

.. math:: w(a) = e_n\,\delta_{n,k}(a)/\delta_{n0} + e_s\,\delta_{s,k}(a)/\delta_{s0},

and the sub-step solves :math:`r(a, t) = f(t) - K a - q(a) = 0` with
:math:`w(a) = w_0 + \Delta w` for the unknowns *and* the pseudo-time t (the load factor:
f is affine in t). Bordered Newton: :math:`J y_1 = r`, :math:`J y_2 = \partial f/\partial t`,
:math:`\Delta t = (w_0 + \Delta w - w(a) - w(y_1))/w(y_2)`, :math:`\Delta a = y_1 + \Delta t
\, y_2` — two solves with one operator. Every converged sub-step is committed (the springs'
histories follow the traced path), until t rises past the step's target again on the
stable branch, where a plain Newton solve at the target finishes the step.

Where the discrete crack leaves several equilibria at the target (one spring more or less
failed), the trace keeps the first one on the path. So a sub-step is redone with half the
increment when it may have crossed the target unseen: when t passed a maximum inside it
that may reach the target (its slopes dt/dw at the two ends change sign), or when two
springs failed in it (between two failures the path may rise past the target and fall).
The increment grows ×1.5 after an easy sub-step and halves after a failed one.

The traced states are equilibria, so the springs dissipate exactly what the path asks for;
the energy of the snap-back (the area the path encloses, which a displacement-controlled
test releases dynamically) shows as the step's energy release, as with the secant.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .laws import opening_direction

__all__ = ["SnapBackTracing"]

Functional = Callable[[Any], float]


class SnapBackTracing:
    """Mixin of :class:`cdbbm_fx.crack_growth.QuasiStaticCrackStepper`: trace snap-backs.

    Uses the stepper's ``system``, ``cohesive``, ``_work`` vectors, ``_residual``,
    ``_solve_operator``, ``_attempt_newton``, ``max_iterations`` and
    ``residual_tolerance``.
    """

    #: sub-steps allowed for one snap-back before the step falls back to the secant
    max_substeps = 400
    #: smallest control increment (onset openings) before a sub-step is given up
    min_increment = 1e-3
    #: iterations of one trace, in units of ``max_iterations``, before it is given up
    trace_iterations = 25

    def _trace_snap_back(
        self, t_start: float, t_new: float, base: Any, reference: Any, A: Any, solver: Any,
        b: Any, x: Any,
    ) -> tuple[bool, int]:
        """Follow the path from the committed state at ``t_start`` to ``t_new``.

        ``x`` holds the committed solution. Returns (converged at ``t_new``, iterations).
        The sub-steps are committed as they converge (``commit_substep``); on failure the
        caller goes back to the step's start (``restore_committed`` and ``x``).
        """
        sys_, coh = self.system, self.cohesive  # type: ignore[attr-defined]
        rate = self._load_rate(t_start, t_new)
        if rate is None:
            return False, 0
        b_start, b_rate = rate
        saved_x = x.duplicate()
        t, its, increment = t_start, 0, None
        slope = np.nan  # dt/dw at the last committed sub-step
        budget = self.trace_iterations * self.max_iterations  # type: ignore[attr-defined]
        try:
            for _ in range(self.max_substeps):
                if its > budget:
                    return False, its
                control = self._control_functional()
                if control is None:  # nothing softens: not a snap-back of a spring
                    return False, its
                w0 = control(x)
                if increment is None:
                    increment = max(0.5, 0.5 * abs(w0))
                x.copy(saved_x)
                coh.begin_attempt()
                ok, t_try, n, (rise, fall) = self._bordered_newton(
                    control, w0 + increment, t, t_start, b_start, b_rate, base, reference,
                    A, solver, b, x)
                its += n
                if np.isfinite(slope):
                    rise = slope
                if ok and coh.newly_failed_count() > 1 and increment > self.min_increment:
                    # between two failures the path may have risen past the target and
                    # fallen again, unseen by the slopes at the ends: one failure per sub-step
                    ok = False
                peak = t_try
                if ok and rise > 0.0 > fall:
                    # t passed a maximum inside the sub-step: with slopes varying linearly
                    # in w it is t + rise·w*/2 at w* = increment·rise/(rise − fall); if
                    # it may reach the target, the path may have crossed it twice
                    peak = max(t_try, t + 0.5 * rise * increment * rise / (rise - fall))
                if ok and peak >= t_new:  # the path crossed the target, rising
                    coh.reset_trial()
                    saved_x.copy(x)
                    done, n = self._attempt_newton(  # type: ignore[attr-defined]
                        t_new, base, reference, A, solver, b, x)
                    its += n
                    if done:
                        return True, its
                    ok = False  # approach the target closer from below
                if not ok:
                    coh.reset_trial()
                    saved_x.copy(x)
                    increment *= 0.5
                    if increment < self.min_increment:
                        return False, its
                    continue
                coh.commit_substep()
                t, slope = t_try, fall
                if n <= 4:
                    increment *= 1.5
            return False, its
        finally:
            for vector in (saved_x, b_start, b_rate):
                vector.destroy()
            sys_.assemble_rhs(b, t_new)

    def _load_rate(self, t_start: float, t_new: float) -> tuple[Any, Any] | None:
        """``(f(t_start), ∂f/∂t)``, or None when f is not affine in t (a load ramp)."""
        sys_ = self.system  # type: ignore[attr-defined]
        f0, f1, fm = (sys_.create_vector() for _ in range(3))
        sys_.assemble_rhs(f0, t_start)
        sys_.assemble_rhs(f1, t_new)
        sys_.assemble_rhs(fm, 0.5 * (t_start + t_new))
        f1.axpy(-1.0, f0)
        scale = f0.norm() + f1.norm()
        fm.axpy(-1.0, f0)
        fm.axpy(-0.5, f1)  # f(mid) − (f0 + f1)/2 (f1 now holds the difference)
        affine = fm.norm() <= 1e-10 * max(scale, 1e-300)
        fm.destroy()
        if not affine or scale == 0.0:
            f0.destroy()
            f1.destroy()
            return None
        f1.scale(1.0 / (t_new - t_start))
        return f0, f1

    def _control_functional(self) -> Functional | None:
        """``w`` of the intact spring nearest to failure (module docstring), or None."""
        from mpi4py import MPI

        coh = self.cohesive  # type: ignore[attr-defined]
        comm = self.system.ctx.comm  # type: ignore[attr-defined]
        progress = coh.committed_progress()
        local = float(progress.max()) if progress.size else -1.0
        best, owner = comm.allreduce((local, comm.rank), op=MPI.MAXLOC)
        if best <= 0.0:
            return None
        weights = (0.0, 0.0)
        k = -1
        if comm.rank == owner:
            k = int(np.argmax(progress))
            weights = opening_direction(coh.law, coh.state.normal_opening[k],
                                        coh.state.shear_opening[k])

        def w(vector: Any) -> float:
            from petsc4py import PETSc

            vector.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
            value = 0.0
            if k >= 0:
                with vector.localForm() as loc:
                    dn, ds = coh.openings(np.asarray(loc.array))
                value = float(weights[0] * dn[k] + weights[1] * ds[k])
            return float(comm.allreduce(value))

        return w

    def _bordered_newton(
        self, control: Functional, target: float, t: float, t_start: float, b_start: Any,
        b_rate: Any, base: Any, reference: Any, A: Any, solver: Any, b: Any, x: Any,
    ) -> tuple[bool, float, int, tuple[float, float]]:
        """Solve ``r(x, t) = 0``, ``w(x) = target`` from ``(x, t)``.

        Returns (ok, t, iterations, (dt/dw near the start, dt/dw near the solution)): the
        path's slopes, whose signs tell whether t passed a maximum within the sub-step.
        The first is taken at the first iterate, not at ``x``: there the springs sit on
        their history and the tangent is the unloading one; the second at the last
        iterate before convergence.
        """
        coh = self.cohesive  # type: ignore[attr-defined]
        r, dx, q, _ = self._work  # type: ignore[attr-defined]
        y = dx.duplicate()
        slope_start = sensitivity = np.nan
        try:
            best, stalled = np.inf, 0
            for it in range(1, self.max_iterations + 1):  # type: ignore[attr-defined]
                b_start.copy(b)
                b.axpy(t - t_start, b_rate)
                r_norm = self._residual(x, base, b, r, q)  # type: ignore[attr-defined]
                if it > 1 and r_norm <= self.residual_tolerance * b.norm():  # type: ignore[attr-defined]
                    # the slope of the last iterate's linearisation (saves a solve)
                    return True, t, it - 1, (slope_start, 1.0 / sensitivity)
                if it == 1:  # an equilibrium at the old control: nothing to compare yet
                    pass
                elif r_norm < 0.5 * best:
                    best, stalled = r_norm, 0
                else:
                    stalled += 1
                    if stalled >= 3:
                        return False, t, it - 1, (slope_start, np.nan)
                coh.register_iterate()
                self._solve_operator(A, base, reference, solver, r, dx)  # type: ignore[attr-defined]
                self._solve_operator(A, base, reference, solver, b_rate, y)  # type: ignore[attr-defined]
                sensitivity = control(y)
                if not np.isfinite(dx.norm()) or abs(sensitivity) < 1e-300:
                    return False, t, it, (slope_start, np.nan)
                if it <= 2:  # at it = 1 the springs sit on their history: unloading slope
                    slope_start = 1.0 / sensitivity
                dt = (target - control(x) - control(dx)) / sensitivity
                x.axpy(1.0, dx)
                x.axpy(dt, y)
                t += dt
            return False, t, self.max_iterations, (slope_start, np.nan)  # type: ignore[attr-defined]
        finally:
            y.destroy()
