# SPDX-License-Identifier: MIT
"""Dynamic crack growth (DDA time steps, Eq. 8) under ``mpiexec -n 2``: the serial run.

A coarse DCB with inertia, isotropic with the seed's law and a ply with the coupled BK law's
energy mode mix. Until session 11 the committed unknowns of a dynamic step kept stale ghost
entries (``VecCopy`` copies the owned part): the elastic energy was 24 % too large on 2 ranks
from the first step and the energy check stopped the run at step 3–9, while loads and
openings agreed. Skips on one rank.
"""

import numpy as np
import pytest
from mpi4py import MPI

from cdbbm_fx.scene import create_scene

DYNAMIC = {"effects.inertia": True, "solver.max_cuts": 12, "mesh.dx": 1.0, "mesh.dy": 0.25,
           "loading.rate": 2e-3, "loading.steps": 40, "loading.max_delta": 0.8}
#: the ply is stiffer: it softens from Δ ≈ 0.91 mm and its first spring fails there
PLY_ENERGY = {"material.model": "orthotropic", "cohesive.criterion": "bk",
              "cohesive.bk_eta": 2.0, "cohesive.mixed_mode": "coupled",
              "cohesive.mode_mix": "energy", "loading.steps": 25, "loading.max_delta": 1.0}


@pytest.mark.mpi
@pytest.mark.parametrize("more", [{}, pytest.param(PLY_ENERGY, marks=pytest.mark.slow)],
                         ids=["isotropic", "ply-energy-mix"])
def test_dynamic_dcb_parallel_matches_serial(cdbbm_parallel_matches_serial, more):
    if MPI.COMM_WORLD.size == 1:
        pytest.skip("compares a parallel run with a serial one (run under mpiexec -n 2)")
    par, ser = cdbbm_parallel_matches_serial(create_scene("dcb", {**DYNAMIC, **more}))
    kinetic = np.array([r["kinetic_energy"] for r in ser])
    assert kinetic.max() > 0.0  # the mass matrix is in
    # slow loading: the kinetic energy is 1e-7 of the elastic one (ply), so it is held to
    # 1e-6 of the energies' scale, as the other energies are
    scale = max(r["elastic_energy"] for r in ser)
    assert np.max(np.abs([r["kinetic_energy"] for r in par] - kinetic)) <= 1e-6 * scale
    assert ser[-1]["dissipated_energy"] > 0.0  # the interface softened
