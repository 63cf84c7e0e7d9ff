# SPDX-License-Identifier: MIT
"""The energy-gain guard of dynamic contact runs, and the singular-LU backstop."""

from mpi4py import MPI

import numpy as np
import pytest

import cdbbm_fx  # noqa: F401  (imports the dolfinx wheel before petsc4py)
from cdbbm_fx.run.guards import StabilityError, StepGuard
from cdbbm_fx.solve.system import SingularSystemError, check_nonsingular, create_lu_ksp


def _row(work, elastic, kinetic, dissipated=0.0):
    return {"external_work": work, "elastic_energy": elastic, "kinetic_energy": kinetic,
            "dissipated_energy": dissipated,
            "energy_residual": work - elastic - kinetic - dissipated}


def test_energy_gain_guard_sums_gains_step_by_step():
    guard = StepGuard(None, MPI.COMM_SELF, energy=False, energy_gain=0.01)
    # a fall (W = K), then an impact that dissipates almost everything: no gain
    guard.check(1, 0.5, _row(1.0, 0.0, 1.0))
    guard.check(2, 1.0, _row(2.0, 0.0, 2.0))
    guard.check(3, 1.5, _row(2.0, 0.0, 0.01))
    assert guard.energy_created == 0.0
    # a gain of 0.5 % of the scale (2 N·mm) passes; another 0.6 % is over 1 %, although
    # the total K + U + D − W is still far below its start (the impact's dissipation)
    guard.check(4, 2.0, _row(2.0, 0.0, 0.02))
    assert guard.energy_created == pytest.approx(0.01)
    with pytest.raises(StabilityError, match=r"^step 5 \(t = 2.5 ms\): check 'energy gain' "
                       r"failed: the DDA steps created 0.022 N·mm.*0.01 × the run's energy "
                       r"scale 2 N·mm.*solver.dt.*contact.stiffness"):
        guard.check(5, 2.5, _row(2.0, 0.0, 0.032))


def test_energy_gain_guard_floor_and_checkpoint():
    guard = StepGuard(None, MPI.COMM_SELF, energy=False, energy_gain=0.01)
    guard.energy_floor = 1.0  # tiny energies are measured against the floor
    guard.check(1, 0.5, _row(1e-11, 1e-11, 0.0))
    guard.check(2, 1.0, _row(1e-11, 1e-11, 1e-12))  # gains 1e-12 of an energy of 1e-11
    state = guard.state_dict()
    again = StepGuard(None, MPI.COMM_SELF, energy=False, energy_gain=0.01)
    again.load_state_dict(state)
    assert (again.energy_created, again.energy_scale) == (guard.energy_created, 1.0)
    with pytest.raises(StabilityError, match="energy gain"):
        again.check(3, 1.5, _row(1e-11, 1e-11, 0.02))


def _neumann_laplacian(comm, n):
    """The 1D Laplacian with free ends (singular: constants are its null space)."""
    from petsc4py import PETSc

    A = PETSc.Mat().createAIJ([n, n], nnz=3, comm=comm)
    start, end = A.getOwnershipRange()
    for i in range(start, end):
        cols = [j for j in (i - 1, i, i + 1) if 0 <= j < n]
        vals = [-1.0 if j != i else float(len(cols) - 1) for j in cols]
        A.setValues([i], cols, vals)
    A.assemble()
    return A


@pytest.mark.mpi
@pytest.mark.parametrize("shift, singular", [(0.0, True), (1e-3, False)])
def test_null_pivots_of_mumps_are_an_error(shift, singular):
    comm = MPI.COMM_WORLD
    A = _neumann_laplacian(comm, 40)
    A.shift(shift)
    ksp = create_lu_ksp(comm, prefix="test_null_pivot_", lu_package="mumps",
                        detect_singular=True)
    try:
        ksp.setOperators(A)
        ksp.setUp()
        if singular:
            with pytest.raises(SingularSystemError, match="1 null pivot"):
                check_nonsingular(ksp)
        else:
            check_nonsingular(ksp)
            b, x = A.createVecs()
            b.set(1.0)
            ksp.solve(b, x)
            assert np.isfinite(x.norm())
    finally:
        ksp.destroy()
        A.destroy()
