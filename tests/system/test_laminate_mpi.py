# SPDX-License-Identifier: MIT
"""A ply with the BK criterion under ``mpiexec -n 2``: the serial result to 1e-6 (issue #15).

The FE reference on a coarse MMB (mixed mode, so BK's mode ratio matters) with the
criterion law (with the coupled law: a known drift, slow); the CDBBM with the coupled law
(both mode mixes) on a coarse DCB and on a coarse MMB whose lever's two load points the
partition puts on different ranks (the narrower columns of ``mesh.fine_dx`` on the crack
path move the cut left of mid-span). Skips on one rank.
"""

from mpi4py import MPI

import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene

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


#: measured on 2 ranks (fem.steps = 30): the FE's coupled law drifts from the serial run as
#: the zone grows, traction mode mix 1.1e-6 of the largest dissipated energy, energy mode
#: mix 1.8e-4 of the largest delta (the serial Woodbury path against the parallel direct
#: one, Newton accepted at fem.tolerance = 1e-8; not understood yet, issue #15)
_FE_COUPLED_DRIFT = [pytest.mark.slow,
                     pytest.mark.xfail(strict=True, reason="the FE coupled law on 2 ranks "
                                       "drifts from serial beyond 1e-6 (issue #15)")]


@pytest.mark.mpi
@pytest.mark.parametrize("more", [
    {},
    pytest.param({"cohesive.mixed_mode": "coupled"}, marks=_FE_COUPLED_DRIFT),
    {"cohesive.mixed_mode": "coupled", "cohesive.mode_mix": "energy"},
])
def test_fem_ply_bk_parallel_matches_serial(fem_parallel_matches_serial, more):
    fem_parallel_matches_serial(create_scene("mmb", {**PLY_BK, "fem.steps": 30, **more}))
