# SPDX-License-Identifier: MIT
"""Shared test fixtures: MPI-safe temporary folders and collective teardown."""

import gc
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

import cdbbm_fx  # noqa: F401  (imports the dolfinx wheel's bootstrap before petsc4py)

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _comm():
    from mpi4py import MPI

    return MPI.COMM_WORLD


@pytest.fixture
def tempdir(request):
    """A temporary folder shared by all ranks (created on rank 0, removed at the end)."""
    comm = _comm()
    path = tempfile.mkdtemp(prefix="cdbbm-test-") if comm.rank == 0 else None
    path = Path(comm.bcast(path, root=0))
    yield path
    comm.Barrier()
    if comm.rank == 0:
        shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(autouse=True)
def collective_teardown():
    """Collect garbage and synchronise ranks after every test (PETSc objects are collective)."""
    yield
    gc.collect()
    _comm().Barrier()


@pytest.fixture
def serial_only():
    """Skip the test when run on more than one rank."""
    if _comm().size > 1:
        pytest.skip("serial-only test")
