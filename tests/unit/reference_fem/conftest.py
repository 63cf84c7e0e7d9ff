# SPDX-License-Identifier: MIT
"""Shared helpers of the FE reference's unit tests."""

from mpi4py import MPI

import pytest


def _direct(A, b):
    """``A⁻¹ b`` by a fresh MUMPS LU (serial), as a NumPy array."""
    from petsc4py import PETSc

    ksp = PETSc.KSP().create(MPI.COMM_SELF)
    ksp.setOperators(A)
    ksp.setType("preonly")
    ksp.getPC().setType("lu")
    ksp.getPC().setFactorSolverType("mumps")
    x = b.duplicate()
    ksp.solve(b, x)
    ksp.destroy()
    return x.array.copy()


@pytest.fixture
def direct_solve():
    """The direct solve ``(A, b) -> A⁻¹ b`` that the Woodbury solves are checked against."""
    return _direct
