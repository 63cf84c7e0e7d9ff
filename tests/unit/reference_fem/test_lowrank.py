# SPDX-License-Identifier: MIT
"""The Woodbury update of full, non-symmetric 2×2 pair blocks (reference_fem.lowrank)
against a direct LU of the changed operator."""

from mpi4py import MPI

import numpy as np

import reference_fem.algebra as algebra
from cdbbm_fx.scene import create_scene
from reference_fem.config import create_fem_config
from reference_fem.lowrank import CoupledPairSolver
from reference_fem.problem import create_problem

#: A short coupled-law MMB (49 pairs, Q2).
SMALL = {"geometry.length": 6.0, "geometry.a0": 2.0, "mesh.dx": 0.5, "mesh.dy": 0.5,
         "cohesive.mixed_mode": "coupled"}


def test_coupled_update_solves_the_changed_operator(serial_only, monkeypatch, direct_solve):
    """A reference with cross terms, then some pairs softened with new, unequal cross
    terms and one failed: the update solves the operator assembled with them."""
    monkeypatch.setattr(algebra, "CONDENSED", False)  # the Woodbury update on u
    pb = create_problem(create_fem_config(create_scene("mmb", SMALL)), MPI.COMM_SELF)
    system, springs = pb.system, pb.springs
    solver = system.lowrank
    assert isinstance(solver, CoupledPairSolver)
    rng = np.random.default_rng(7)
    n = springs.size
    k0 = springs.law.normal.stiffness * pb.pairs.area_cohesive.max()
    kn, ks = np.full(n, k0), np.full(n, 0.5 * k0)
    kns, ksn = np.zeros(n), np.zeros(n)
    kns[:3], ksn[:3] = 0.1 * k0, -0.2 * k0  # the reference is not symmetric either

    def operator(*blocks):
        system._fill_operator(system.springs.stiffness_values(
            None, blocks[0], blocks[1], cross=(blocks[2], blocks[3]))[system._keep])
        return system.A.duplicate(copy=True)

    A0 = operator(kn, ks, kns, ksn)
    solver.factor(A0, kn, ks, kns, ksn)
    pick = rng.choice(n, 6, replace=False)
    kn1, ks1, kns1, ksn1 = kn.copy(), ks.copy(), kns.copy(), ksn.copy()
    kn1[pick] *= rng.uniform(0.05, 0.9, pick.size)
    ks1[pick] *= rng.uniform(0.05, 0.9, pick.size)
    kns1[pick] = rng.uniform(-0.3, 0.3, pick.size) * k0
    ksn1[pick] = rng.uniform(-0.3, 0.3, pick.size) * k0
    kn1[pick[0]] = ks1[pick[0]] = kns1[pick[0]] = ksn1[pick[0]] = 0.0  # failed
    assert not solver.needs_factorization(kn1, ks1, kns1, ksn1)
    assert set(solver.changed(kn1, ks1, kns1, ksn1)) == set(pick)
    A1 = operator(kn1, ks1, kns1, ksn1)
    b = A1.createVecLeft()
    b.array[:] = rng.standard_normal(b.array.size)
    b.array[pb.loading.constrained[: b.array.size]] = 0.0
    x = b.duplicate()
    solver.solve(kn1, ks1, b, x, k_ns=kns1, k_sn=ksn1)
    ref = direct_solve(A1, b)
    # both carry ~κ·ε of the penalty springs: the difference relative to the solution
    assert np.max(np.abs(x.array - ref)) <= 1e-8 * np.max(np.abs(ref))
    # a block with its cross terms dropped is another operator: the update sees them
    y = b.duplicate()
    solver.solve(kn1, ks1, b, y)
    assert np.max(np.abs(y.array - ref)) > 1e-3 * np.max(np.abs(ref))
    state = solver.update_state()
    assert set(state) >= {"ref_normal_shear", "ref_shear_normal", "springs", "batches"}
    system.destroy()
    for m in (A0, A1):
        m.destroy()
