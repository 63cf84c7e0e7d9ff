# SPDX-License-Identifier: MIT
"""Fixtures shared by the system tests."""

from mpi4py import MPI

import numpy as np
import pytest

#: Relative tolerances of a resumed run against the uninterrupted one under MPI: the load
#: carries ~7 digits there (penalty reaction, the parallel solve's round-off).
RESUME_TOLERANCES = {"delta": 1e-8, "elastic_energy": 1e-8, "dissipated_energy": 1e-8,
                     "load": 1e-6}


def assert_resumed_history_matches(resumed, full, tolerances=None):
    """A resumed run's history rows equal the uninterrupted run's, row by row.

    Counts and times exactly; the quantities of ``tolerances`` (key: relative tolerance,
    default :data:`RESUME_TOLERANCES`) to that tolerance.
    """
    for got, want in zip(resumed, full, strict=True):
        for key in ("crack_length", "damaged_springs", "failed_springs", "time"):
            assert got[key] == want[key]
        for key, tol in (tolerances or RESUME_TOLERANCES).items():
            assert abs(got[key] - want[key]) <= tol * max(abs(want[key]), 1e-12), (key, got)


def _parallel_matches_serial(create_model, scene, parallel=None):
    """Run ``scene`` on all ranks and on rank 0 alone; check the histories agree.

    Loads, openings and energies agree to 1e-6 relative (the direct solver's round-off
    over the path), the same pairs fail in the same steps and the crack lengths (pair
    positions) agree to round-off. Skips on one rank.

    Args:
        create_model: The method's model class, called as ``create_model(scene, comm)``.
        scene: The scene.
        parallel: The model on all ranks if the test made it already (else made here).

    Returns:
        The parallel and serial histories (the serial one broadcast to every rank).
    """
    comm = MPI.COMM_WORLD
    if comm.size == 1:
        pytest.skip("compares a parallel run with a serial one (run under mpiexec -n 2)")
    par = (parallel or create_model(scene, comm)).run(None).history
    ser = create_model(scene, MPI.COMM_SELF).run(None).history if comm.rank == 0 else None
    ser = comm.bcast(ser, root=0)
    assert len(par) == len(ser)
    for key in ("delta", "load", "dissipated_energy", "elastic_energy"):
        a = np.array([r[key] for r in par])
        b = np.array([r[key] for r in ser])
        assert np.max(np.abs(a - b)) <= 1e-6 * np.max(np.abs(b)), key
    assert np.allclose([r["crack_length"] for r in par],
                       [r["crack_length"] for r in ser], rtol=0.0, atol=1e-12)
    assert [r["failed_springs"] for r in par] == [r["failed_springs"] for r in ser]
    return par, ser


@pytest.fixture
def fem_parallel_matches_serial():
    """``check(scene)``: an FE run on all ranks follows the serial run of the same scene
    (:func:`_parallel_matches_serial`)."""
    from reference_fem.model import FEMModel

    return lambda scene: _parallel_matches_serial(FEMModel, scene)


@pytest.fixture
def cdbbm_parallel_matches_serial():
    """``check(scene, parallel=None)``: the same for a CDBBM run
    (:func:`_parallel_matches_serial`)."""
    from cdbbm_fx.model import CDBBMModel

    return lambda scene, parallel=None: _parallel_matches_serial(CDBBMModel, scene, parallel)
