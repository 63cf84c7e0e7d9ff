# SPDX-License-Identifier: MIT
"""DDA steps of bodies in contact: the implicit step (Eq. 8) inside the open–close iteration.

Each step (paper Sec. 6, modules 2–3):

1. detect the contacts of the committed configuration a_n
   (:meth:`~cdbbm_fx.terms.contact.ContactTerm.begin_step`);
2. with the contact states frozen, solve the incremental DDA step

       (K + K_c + 2/Δt² M) Δa = f_{n+1} − K a_n − q_c(a_n) + (2/Δt) M v_n,

   q_c the contact springs' internal force minus friction (without inertia, M = 0 and
   the step is a static solve): one Newton step from a_n of the spring system of
   :mod:`cdbbm_fx.solve.problem` (its residual at a_n, where the inertia terms of Eq. 8
   cancel), exact since the contact forces are affine in a for frozen states;
3. check the states (:mod:`cdbbm_fx.solve.open_close`); if any changed, go back to 2.
   After ``max_open_close`` rounds the step is cut in half and retried from a_n (at most
   ``max_cuts`` times, :mod:`cdbbm_fx.solve.stepsize` rule ``CONTACT``), as the paper
   describes;
4. check the end of the step for a vertex that penetrates a side it had no contact with
   (:meth:`~cdbbm_fx.terms.contact.ContactTerm.missed_penetration`: it moved farther than
   the search distance in one step). Such a step is cut too; a static solve, which has
   no step to cut, fails with a message.

Dynamic runs cut a step whose contacts chatter (change state ``flip_limit`` times) rather
than freeze them, and freeze only at the last allowed cut: a frozen contact keeps sliding
with its first slip direction and may carry tension, so its friction can push the block
along (measured: a 1 mm drop onto a penalty of 100 E·B created 1.9 N·mm, 10⁴ times the
block's potential energy; docs/contact.md).

The operator is factorized again only when it changed (new contact states, penalty or
step size: :class:`~cdbbm_fx.solve.linear.DirectSolve`). The step accepted,
v_{n+1} = ratio·(2Δa/Δt − v_n) (Eq. 7 with the dynamic ratio); the energy the ratio
removes, ½ (1 − ratio²) v̂ᵀMv̂ per step, is booked as ``damped_energy``. The elastic
energy is the sum of the terms' own energies (strains and spring openings), not ½ aᵀKa,
whose round-off (ε‖K‖‖a‖², 1e-9 N·mm for a block translated by 1 mm on bonding springs
of 1e7 N/mm) would drown the weight of a small block.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve import (
    DirectSolve,
    SpringProblem,
    StepFailure,
    StepRule,
    create_step_controller,
    iterate_open_close,
)
from cdbbm_fx.solve.problem import copy_with_ghosts
from cdbbm_fx.solve.system import SubBlockSystem, TermTimer
from cdbbm_fx.terms.base import Operator
from cdbbm_fx.terms.contact import ContactTerm

__all__ = ["ContactStepState", "ContactStepper", "compute_load_magnitude"]


def compute_load_magnitude(system: SubBlockSystem, t: float) -> float:
    """Σ |f_x| + |f_y| of the external loads f(t) over the sub-blocks [N] (collective).

    The translational entries (u0, v0) of f(t): the weight of every sub-block and the
    point loads, without the cancellation of a resultant.
    """
    f = system.create_vector()
    try:
        system.assemble_rhs(f, t)
        owned = system.ctx.V.dofmap.index_map.size_local
        with f.localForm() as loc:
            local = float(np.abs(np.asarray(loc.array)[: owned * 6].reshape(-1, 6)[:, :2]).sum())
    finally:
        f.destroy()
    return float(system.ctx.comm.allreduce(local))


class ContactStepState(NamedTuple):
    """An accepted step (the fields of :class:`cdbbm_fx.stepping.linear.StepState` and more).

    Attributes:
        step: Accepted step number (1-based).
        time: Time [ms].
        unknowns: Local DOF array.
        external_work: Work of the applied loads so far [N·mm].
        elastic_energy: Strain energy of bulk, springs and contacts [N·mm].
        kinetic_energy: ½ vᵀMv [N·mm].
        open_close: Open–close rounds of this step.
        cuts: Step halvings of this step.
        damped_energy: Energy the dynamic ratio removed so far [N·mm].
    """

    step: int
    time: float
    unknowns: npt.NDArray[np.float64]
    external_work: float
    elastic_energy: float
    kinetic_energy: float
    open_close: int
    cuts: int
    damped_energy: float = 0.0


class ContactStepper:
    """DDA time steps (or one static solve) with the open–close iteration.

    Args:
        system: Terms and assembly (with the contact term among them).
        contact: The contact term.
        dt: Time step Δt [ms] (dynamic runs).
        t_end: End time [ms] (dynamic runs).
        dynamic_ratio: Velocity carried to the next step.
        max_open_close: Open–close rounds before a step is cut.
        max_cuts: Halvings allowed per step.
        prefix: PETSc options prefix.
        lu_package: Direct solver package.
        timer: Where phase times go.

    Attributes:
        solver: The linear solver of the last run (its ``factorizations``, ``solves``).
        penetration_exceeded: Steps accepted with the penetration over its tolerance.
        chatter_cuts: Steps cut because a contact chattered (dynamic runs).
        missed_contact_cuts: Steps cut because a vertex penetrated a side it had no
            contact with at the step start.
    """

    def __init__(
        self,
        system: SubBlockSystem,
        contact: ContactTerm,
        *,
        dt: float,
        t_end: float,
        dynamic_ratio: float,
        max_open_close: int,
        max_cuts: int,
        prefix: str,
        lu_package: str,
        timer: TermTimer,
    ) -> None:
        self.system = system
        self.contact = contact
        self.dynamic = system.has_mass
        self.dt = dt
        self.t_end = t_end if self.dynamic else 0.0
        self.num_steps = max(1, math.ceil(t_end / dt - 1e-9)) if self.dynamic else 1
        self.ratio = dynamic_ratio
        self.max_open_close = max_open_close
        self.max_cuts = max_cuts
        self.prefix = prefix
        self.lu_package = lu_package
        self.timer = timer
        self.total_cuts = 0
        self.penetration_exceeded = 0
        self.chatter_cuts = 0
        self.missed_contact_cuts = 0
        self.solver: DirectSolve | None = None

    def _matrices(self) -> tuple[Any, Any]:
        sys_ = self.system
        K = sys_.assemble(sys_.create_matrix(), Operator.STIFFNESS)
        M = sys_.assemble(sys_.create_matrix(), Operator.MASS) if self.dynamic else None
        return K, M

    def run(self, on_step: Callable[[ContactStepState], None]) -> ContactStepState:
        """Step to the end, calling ``on_step`` after every accepted step."""
        from petsc4py import PETSc

        sys_, contact = self.system, self.contact
        K, M = self._matrices()
        base = K.duplicate(copy=True) if M is not None else K
        self.solver = DirectSolve(sys_.ctx.comm, sys_.ctx.V, prefix=self.prefix,
                                  lu_package=self.lu_package, timer=self.timer)
        problem = SpringProblem(sys_, base, contact=contact, backend=self.solver,
                                timer=self.timer)
        a, v, da, x = (sys_.create_vector() for _ in range(4))
        f_old, f_new, work = (sys_.create_vector() for _ in range(3))
        sys_.assemble_rhs(f_old, 0.0)
        external, t_done, step, state, damped = 0.0, 0.0, 0, None, 0.0
        base_dt = math.nan
        control = create_step_controller(StepRule.CONTACT, max_cuts=self.max_cuts)
        try:
            while (step == 0) if not self.dynamic else (t_done < self.t_end * (1 - 1e-12)):
                t_target = min(self.t_end, t_done + self.dt)
                dt = (t_target - t_done) * control.size if self.dynamic else 0.0
                t_new = t_done + dt
                t0 = time.perf_counter()
                with a.localForm() as loc:
                    contact.begin_step(np.array(loc.array, copy=True))
                if contact.needs_new_pattern:
                    contact.needs_new_pattern = False
                    for mat in {id(m): m for m in (K, M, base) if m is not None}.values():
                        mat.destroy()
                    K, M = self._matrices()
                    base = K.duplicate(copy=True) if M is not None else K
                    problem.set_base(base)
                    base_dt = math.nan
                self.timer.add("contact:detect", time.perf_counter() - t0)
                if M is not None and dt != base_dt:  # base = K + (2/Δt²) M
                    K.copy(base, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
                    base.axpy(2.0 / dt**2, M,
                              structure=PETSc.Mat.Structure.SUBSET_NONZERO_PATTERN)
                    base_dt = dt
                sys_.assemble_rhs(f_new, t_new)

                def solve() -> bool:
                    # one Newton step from a_n with the current states: Δa = A⁻¹ r(a_n)
                    problem.residual(a, f_new, matrix=K)
                    if M is not None:
                        M.mult(v, work)
                        problem.r.axpy(2.0 / dt, work)
                    problem.solve(problem.r, da)
                    a.copy(x)
                    x.axpy(1.0, da)
                    return True

                # freeze chattering contacts only where no cut is left (module docstring)
                contact.freeze_chattering = not self.dynamic or control.at_limit
                result = iterate_open_close(contact, solve, x, max_rounds=self.max_open_close)
                failure = None if result.converged else self._unsettled(step, t_new)
                if failure is None:
                    with x.localForm() as loc:
                        missed = contact.missed_penetration(np.asarray(loc.array))
                    if missed > contact.penetration_tolerance:
                        failure = self._missed(step, t_new, dt, missed)
                if failure is not None:
                    problem.reset_trial()
                    self.total_cuts += 1
                    if not self.dynamic or not control.cut():
                        raise StepFailure(failure)
                    continue
                self.penetration_exceeded += result.over_tolerance
                external += 0.5 * float(f_old.dot(da) + f_new.dot(da))
                copy_with_ghosts(x, a)
                kinetic = 0.0
                if M is not None:
                    v.scale(-1.0)
                    v.axpy(2.0 / dt, da)  # v̂ = 2Δa/Δt − v_n (Eq. 7)
                    M.mult(v, work)
                    raw = 0.5 * float(v.dot(work))
                    v.scale(self.ratio)
                    v.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
                    kinetic = self.ratio**2 * raw
                    damped += raw - kinetic
                problem.commit(a)
                with a.localForm() as loc:
                    unknowns = np.array(loc.array, copy=True)
                elastic = sys_.stored_energy(unknowns, t_new)
                f_new.copy(f_old)
                step += 1
                t_done = t_new
                state = ContactStepState(step, t_new, unknowns, external, elastic, kinetic,
                                         result.rounds, control.cuts, damped)
                on_step(state)
                control.accepted()
        finally:
            self.solver.destroy()
            problem.destroy()
            for obj in {id(m): m for m in (K, M, base) if m is not None}.values():
                obj.destroy()
            for obj in (a, v, da, x, f_old, f_new, work):
                obj.destroy()
        assert state is not None
        return state

    def _unsettled(self, step: int, t_new: float) -> str:
        """Count a failed open–close iteration; the message if the step cannot be cut."""
        chatter = self.contact.chattering
        self.chatter_cuts += bool(chatter)
        why = (f"{chatter} contact(s) kept changing state (chattering)" if chatter else
               f"the open–close iteration did not settle in {self.max_open_close} rounds")
        return (f"step {step + 1} (t = {t_new:.6g} ms): {why}"
                + (f" after {self.max_cuts} step halvings" if self.dynamic else "")
                + " (contact.max_open_close, solver.max_cuts)")

    def _missed(self, step: int, t_new: float, dt: float, missed: float) -> str:
        """Count a step with a missed contact; the message if the step cannot be cut."""
        self.missed_contact_cuts += 1
        tol, reach = self.contact.penetration_tolerance, self.contact.search_distance
        fix = (f"after {self.max_cuts} step halvings (Δt = {dt:.4g} ms): reduce solver.dt or "
               "raise solver.max_cuts" if self.dynamic else
               "a static solve cannot follow a block that moves that far: close the gap, or "
               "run with effects.inertia = true")
        return (f"step {step + 1} (t = {t_new:.6g} ms): a vertex penetrated {missed:.3g} mm "
                f"(tolerance {tol:.3g} mm) into a side it had no contact with at the step "
                f"start (it moved farther than the contact search distance {reach:.3g} mm, "
                f"contact.search_distance) {fix}")
