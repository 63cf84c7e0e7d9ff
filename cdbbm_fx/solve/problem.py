# SPDX-License-Identifier: MIT
r"""The spring system of one step: its residual, its operator and its solves.

A CDBBM step solves :math:`r(a) = 0` for the local sub-block unknowns a (six per
sub-block, paper Eqs. 1–2) with

.. math:: r(a) = b - K_{base}\, a - q(a) \quad [N],

- :math:`K_{base}` the matrix of the linear terms [N/mm]: elasticity, bonding springs
  (Eqs. 9–15), penalty supports and load points, the cohesive springs at a *reference*
  stiffness, and for a DDA time step (Eq. 8) the inertia :math:`2M/\Delta t^2`;
- b the external force (plus the inertia terms :math:`(2/\Delta t^2) M (a_n + \Delta t\,
  v_n)` of Eq. 8) [N];
- :math:`q(a)` the nonlinear spring forces [N]: the cohesive springs' internal force minus
  their reference part (bilinear law, Eqs. 31–34, with the mixed-mode criterion, Eqs.
  35–36), plus the internal force of the contact springs in their frozen open–close states
  (vertex–edge penalty springs and friction, paper Sec. 2.3).

Evaluating :math:`q(a)` also linearises the springs (:meth:`CohesiveTerm.linearize`), so
the operator of the next solve, :math:`A = K_{base} + (K_{coh} - K_{coh}^{ref}) + K_c`,
is the consistent tangent :math:`-\partial r/\partial a`. The spring forces are computed
per rank on owned and ghost DOFs; a ghost's contribution belongs to its owner, so the
local arrays are summed into the ghosted vector by a reverse scatter
(:func:`add_local_forces`) before :math:`r` is formed — a plain copy of the owned part
would drop the contributions of springs between a rank's cells and its ghosts.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve.linear import LinearBackend
from cdbbm_fx.solve.system import SubBlockSystem, TermTimer

__all__ = ["SpringProblem", "add_local_forces", "copy_with_ghosts"]


def add_local_forces(vector: Any, local: npt.NDArray[np.float64]) -> Any:
    """Set the ghosted ``vector`` to the rank-summed local force array ``local`` [N].

    Args:
        vector: A ghosted PETSc vector of the sub-block space (overwritten).
        local: Forces on this rank's owned and ghost DOFs.

    Returns:
        ``vector``, whose owned entries now hold the sum over ranks.
    """
    from petsc4py import PETSc

    with vector.localForm() as loc:
        loc.array[:] = local
    vector.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    return vector


def copy_with_ghosts(src: Any, dst: Any) -> None:
    """``dst = src`` on the owned and the ghost entries (``VecCopy`` copies the owned ones).

    For the committed unknowns of a step, whose ghosts the energies, the contact detection
    and the checkpoints read on every rank. A condensed vector's ``ghostUpdate`` does nothing.
    """
    from petsc4py import PETSc

    src.copy(dst)
    dst.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)


class SpringProblem:
    """Residual, operator and solves of the spring system of a stepper.

    Args:
        system: Terms and assembly (vectors, the context).
        base: :math:`K_{base}` (PETSc Mat; the caller owns it and may change its values,
            e.g. for a new Δt, or replace it with :meth:`set_base`).
        cohesive: The cohesive term, or None. Its current ``springs`` must be the
            reference stiffness held in ``base``.
        contact: The contact term, or None.
        backend: How the operator is solved (:mod:`cdbbm_fx.solve.linear`); may be swapped
            between solves (:attr:`backend`).
        timer: Where ``assemble:cohesive`` and ``update:cohesive`` times go (``:contact``
            without a cohesive term).

    Attributes:
        r: The residual of the last :meth:`residual` [N].
        dx: A work vector for corrections [mm].
        q: The spring forces of the last :meth:`residual` [N].
    """

    def __init__(self, system: SubBlockSystem, base: Any, *, cohesive: Any = None,
                 contact: Any = None, backend: LinearBackend | None = None,
                 timer: TermTimer) -> None:
        self.system = system
        self.cohesive = cohesive
        self.contact = contact
        self.backend = backend
        self.timer = timer
        self.reference = cohesive.springs if cohesive is not None else None
        self.base = base
        self.A = base.duplicate(copy=True)
        self.r, self.dx, self.q = (system.create_vector() for _ in range(3))
        self._spare: dict[str, Any] = {}
        self._abs_base: Any = None  # |K_base| entrywise, made on first residual_floor
        # phase names of the timer: the DCB benchmark splits by them
        springs = "cohesive" if cohesive is not None else "contact"
        self._keys = (f"update:{springs}", f"assemble:{springs}")

    @property
    def comm(self) -> Any:
        """The communicator of the unknowns."""
        return self.system.ctx.comm

    def vector(self, name: str) -> Any:
        """A work vector of the layout of the unknowns, made on first use of ``name``."""
        if name not in self._spare:
            self._spare[name] = self.system.create_vector()
        return self._spare[name]

    def set_base(self, base: Any) -> None:
        """Use a new :math:`K_{base}` (a new sparsity pattern); the caller owns ``base``."""
        self.A.destroy()
        self._drop_abs_base()
        self.base = base
        self.A = base.duplicate(copy=True)

    def _drop_abs_base(self) -> None:
        if self._abs_base is not None:
            self._abs_base.destroy()
            self._abs_base = None

    # -- the residual -------------------------------------------------------------------
    def residual(self, x: Any, b: Any, *, matrix: Any = None) -> float:
        r"""Linearise the springs at ``x``; :attr:`r` ``= b − K_base x − q(x)``; return ‖r‖.

        Args:
            x: The unknowns [mm] (its ghosts are updated here).
            b: The right-hand side [N].
            matrix: The linear terms' matrix if not :math:`K_{base}`: a DDA step's
                residual at its start :math:`a_n`, where the inertia terms cancel,
                is :math:`f - K a_n - q(a_n) + (2/\Delta t) M v_n` (Eq. 8 in increments).
        """
        from petsc4py import PETSc

        t0 = time.perf_counter()
        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with x.localForm() as loc:
            add_local_forces(self.q, self.spring_forces(np.asarray(loc.array)))
        r = self.r
        (self.base if matrix is None else matrix).mult(x, r)
        r.aypx(-1.0, b)
        r.axpy(-1.0, self.q)
        self.timer.add(self._keys[0], time.perf_counter() - t0)
        return float(r.norm())

    def residual_floor(self, x: Any, b: Any) -> float:
        r"""The round-off floor of ‖r‖ at ``x`` [N].

        :math:`\varepsilon\,\|\,|K_{base}|\,|x| + |b| + |q|\,\|` with entrywise
        absolute values: the componentwise bound of forming b − K x − q in float64.
        Measured, the residual Newton reaches is 2–4× below it: 1–5e-16‖b‖ on the
        laminate MMB (estimate 5–7e-16‖b‖), 1.4e-14‖b‖ on the ENF (estimate 5.6e-14‖b‖:
        large internal spring forces cancel in its bent arms). Call after
        :meth:`residual` at ``x`` (it uses :attr:`q`).
        """
        if self._abs_base is None:
            self._abs_base = self.base.duplicate(copy=True)
            indptr, indices, values = self._abs_base.getValuesCSR()
            self._abs_base.setValuesCSR(indptr, indices, np.abs(values))
            self._abs_base.assemble()
        xa, work, total = (self.vector(f"floor:{k}") for k in ("x", "work", "total"))
        x.copy(xa)
        xa.abs()
        self._abs_base.mult(xa, total)
        for vec in (b, self.q):
            vec.copy(work)
            work.abs()
            total.axpy(1.0, work)
        return float(np.finfo(np.float64).eps * total.norm())

    def spring_forces(self, unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """:math:`q(a)` on this rank's owned and ghost DOFs [N] (linearises the cohesive)."""
        q: npt.NDArray[np.float64] | None = None
        if self.cohesive is not None:
            q = self.cohesive.linearize(unknowns)
        if self.contact is not None:
            f = self.contact.internal_force(unknowns)
            q = f if q is None else q + f
        return np.zeros(self.system.ctx.num_local_dofs) if q is None else q

    def openings(self, x: Any) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Openings δ_n, δ_s [mm] of this rank's cohesive springs at ``x`` (ghosts updated)."""
        from petsc4py import PETSc

        x.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
        with x.localForm() as loc:
            return self.cohesive.openings(np.asarray(loc.array))

    def contact_load(self, out: Any) -> Any:
        """The constant part of the contact forces, ``−q_c(0)`` [N], into ``out``.

        The secant iteration solves :math:`A a = b - q_c(0)`: the contact springs' matrix
        is in A, their constant part (gap offsets, anchors, friction) goes to the right.
        """
        assert self.contact is not None
        zero = np.zeros(self.system.ctx.num_local_dofs)
        return add_local_forces(out, -self.contact.internal_force(zero))

    # -- the operator and its solves -----------------------------------------------------
    def assemble_operator(self) -> Any:
        """:math:`A = K_{base} + (K_{coh} - K^{ref}_{coh}) + K_c` (``base``'s sparsity)."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        A = self.A
        self.base.copy(A, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
        if self.cohesive is not None:
            self.cohesive.add_matrix_change(A, self.reference)
        if self.contact is not None:
            self.contact.add_contact_matrix(A)
        A.assemble()
        self.timer.add(self._keys[1], time.perf_counter() - t0)
        return A

    def solve(self, rhs: Any, out: Any, *, initial_guess: bool = False) -> None:
        """Solve ``A out = rhs`` with the current operator (assembled only if needed)."""
        assert self.backend is not None, "no linear backend"
        self.backend.solve(self.assemble_operator, rhs, out, initial_guess=initial_guess)

    # -- the springs' iteration state ------------------------------------------------------
    def register_iterate(self) -> None:
        """Count the springs' branch switches at the last linearisation (chord slopes)."""
        if self.cohesive is not None:
            self.cohesive.register_iterate()

    def secant_update(self, x: Any, *, monotone: bool) -> float:
        """Secant stiffnesses at ``x``; the largest change (fraction of the initial one)."""
        t0 = time.perf_counter()
        with x.localForm() as loc:
            change = self.cohesive.update(np.asarray(loc.array), monotone=monotone)
        self.timer.add(self._keys[0], time.perf_counter() - t0)
        return float(change)

    def commit(self, x: Any) -> None:
        """Accept the step at ``x``: the springs' trial histories and the contact states."""
        if self.cohesive is not None:
            self.cohesive.commit()
        if self.contact is not None:
            with x.localForm() as loc:
                self.contact.commit(np.asarray(loc.array))

    def reset_trial(self) -> None:
        """Discard a failed attempt: the committed springs and contact states again."""
        if self.cohesive is not None:
            self.cohesive.reset_trial()
        if self.contact is not None:
            self.contact.reset_trial()

    def destroy(self) -> None:
        """Free the operator copy and the work vectors (not ``base`` nor the backend)."""
        for obj in (self.A, self.r, self.dx, self.q, *self._spare.values()):
            obj.destroy()
        self._spare.clear()
        self._drop_abs_base()
