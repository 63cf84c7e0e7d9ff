# SPDX-License-Identifier: MIT
"""A ply with the BK criterion under ``mpiexec -n 2``: the serial result to 1e-6 (issue #15).

The FE reference on a coarse MMB (mixed mode, so BK's mode ratio matters) with the
criterion law and the coupled law (both mode mixes); the CDBBM with the coupled law
(both mode mixes) on a coarse DCB and on a coarse MMB whose lever's two load points the
partition puts on different ranks (the narrower columns of ``mesh.fine_dx`` on the crack
path move the cut left of mid-span), and the report's quick MMB-BK. Skips on one rank.
"""

from mpi4py import MPI

import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene
from verification.mmb_bk import QUICK, ratio_overrides

PLY_BK = {"material.model": "orthotropic", "cohesive.criterion": "bk",
          "cohesive.bk_eta": 2.0, "mesh.dx": 1.0, "mesh.dy": 0.25, "loading.steps": 30}


@pytest.mark.mpi
@pytest.mark.parametrize(("case", "more"), [
    ("dcb", {}),
    ("mmb", {"mesh.fine_dx": 0.5, "loading.max_delta": 0.3}),
    ("mmb", {"mesh.fine_dx": 0.5, "loading.max_delta": 0.3, "cohesive.mode_mix": "energy"}),
])
def test_cdbbm_ply_bk_parallel_matches_serial(cdbbm_parallel_matches_serial, case, more):
    comm = MPI.COMM_WORLD
    if comm.size == 1:
        pytest.skip("compares a parallel run with a serial one (run under mpiexec -n 2)")
    scene = create_scene(case, {**PLY_BK, "cohesive.mixed_mode": "coupled", **more})
    model = CDBBMModel(scene, comm)
    if case == "mmb":
        assert model.parts.control.split  # the lever couples two ranks
    _, serial = cdbbm_parallel_matches_serial(scene, model)
    assert serial[-1]["dissipated_energy"] > 0.0  # the interface did soften


@pytest.mark.mpi
@pytest.mark.parametrize("more", [
    {},
    {"cohesive.mixed_mode": "coupled"},
    {"cohesive.mixed_mode": "coupled", "cohesive.mode_mix": "energy"},
])
def test_fem_ply_bk_parallel_matches_serial(fem_parallel_matches_serial, more):
    """The FE MMB with BK on 2 ranks.

    The coupled law's traction mode mix differed from serial in the dissipated energy by
    1.1e-6 of its largest value (one failure at step 17, latched at another Newton iterate
    on 2 ranks: its κ 0.28064 mm against 0.28108 mm) until failures were booked at the
    converged openings (:func:`reference_fem.newton._book_failures_at_converged`):
    1.5e-9 since. The energy mode mix drifted 1.8e-4 of the largest delta while its
    sub-interval count was the largest over the rank's springs only (now over all ranks:
    ``reduce_max`` of ``evaluate_cohesive``).
    """
    fem_parallel_matches_serial(create_scene("mmb", {**PLY_BK, "fem.steps": 30, **more}))


@pytest.mark.mpi
@pytest.mark.parametrize("loading", [
    # elastic, with crack-face contact: 0.2 mm lever steps solved in one Newton iteration
    {"loading.max_delta": 0.6, "loading.steps": 3},
    # the report's quick run past the peak (2 ranks: ~15 s wall on an idle machine)
    pytest.param({"loading.max_delta": 2.2, "loading.steps": 22}, marks=pytest.mark.slow),
])
def test_cdbbm_quick_mmb_bk_parallel_matches_serial(cdbbm_parallel_matches_serial, loading):
    """The report's quick MMB-BK at β = 0.5 (:data:`verification.mmb_bk.QUICK`).

    Under MPI it takes the full-space Newton (GMRES on an old LU: the contact condensation
    is serial), where |b| is the lever's penalty force (1e9–3e10 N): converged at 1e-12 |b|,
    the load was off by up to ~4e-4 N, 2–8e-6 of the peak, before Newton tightened its
    converged iterates (:func:`cdbbm_fx.solve.newton.tighten`); the serial run is
    condensed and exact.
    """
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel run with a serial one (run under mpiexec -n 2)")
    scene = create_scene("mmb", {**ratio_overrides(0.5), **QUICK["cdbbm"], **loading})
    _, serial = cdbbm_parallel_matches_serial(scene)
    if loading["loading.steps"] > 3:
        assert serial[-1]["failed_springs"] > 0  # past the peak: the crack grew
