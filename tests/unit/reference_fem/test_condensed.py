# SPDX-License-Identifier: MIT
"""The FE reference's condensed space (reference_fem.condensed) against full-space algebra:
its Woodbury solve against a direct LU of the assembled operator, its residual against the
residual of the formed displacement, and a replayed space against the original."""

from mpi4py import MPI

import numpy as np
import pytest

from cdbbm_fx.scene import create_scene
from reference_fem.config import create_fem_config
from reference_fem.problem import create_problem

#: A short coupled-law MMB (49 pairs, Q2), as in test_lowrank.py.
SMALL = {"geometry.length": 6.0, "geometry.a0": 2.0, "mesh.dx": 0.5, "mesh.dy": 0.5,
         "cohesive.mixed_mode": "coupled"}


@pytest.fixture
def problem(serial_only):
    pb = create_problem(create_fem_config(create_scene("mmb", SMALL)), MPI.COMM_SELF)
    yield pb
    pb.system.destroy()


def _forces(space):
    import scipy.sparse as sp

    return sp.hstack(space._forces, format="csr")


def test_condensed_solve_is_the_changed_operators(problem, direct_solve):
    """Pairs softened with unequal cross terms and one failed: the coefficient-space
    Woodbury solve is the direct solve of the operator assembled with those blocks, and
    the changed pairs got columns."""
    system, springs = problem.system, problem.springs
    space = system.condensed
    assert space is not None
    space.rebuild(None, springs.initial_state())
    assert space.factorizations == 1 and space.size == 1  # f̂ only: every pair linear
    kn, ks, kns, ksn = (b.copy() for b in space.ref.blocks)
    rng = np.random.default_rng(7)
    pick = np.flatnonzero(kn > 0.0)[[2, 6, 7, 12, 15]]
    kn[pick] *= rng.uniform(0.05, 0.9, pick.size)
    ks[pick] *= rng.uniform(0.05, 0.9, pick.size)
    k0 = float(np.max(kn))
    kns[pick] = rng.uniform(-0.3, 0.3, pick.size) * k0
    ksn[pick] = rng.uniform(-0.3, 0.3, pick.size) * k0
    kn[pick[0]] = ks[pick[0]] = kns[pick[0]] = ksn[pick[0]] = 0.0  # failed
    c = np.zeros(space.size)
    c[space.fhat_column] = 1.0
    (x,) = space.solve((kn, ks, kns, ksn), [c])
    assert np.all(space.pair_column[pick] >= 0)  # activated (with their neighbours)
    system._fill_operator(springs.stiffness_values(None, kn, ks, cross=(kns, ksn))
                          [system._keep])
    b = system.A.createVecLeft()
    b.array[:] = _forces(space) @ space.pad(c)
    ref = direct_solve(system.A, b)
    u = space._X[:, : space.size] @ space.pad(x)
    assert np.max(np.abs(u - ref)) <= 1e-8 * np.max(np.abs(ref))
    # dropping the cross terms is another operator: the solve sees them
    (y,) = space.solve((kn, ks, 0 * kns, 0 * ksn), [c])
    uy = space._X[:, : space.size] @ space.pad(y)
    assert np.max(np.abs(uy - ref)) > 1e-3 * np.max(np.abs(ref))
    b.destroy()


def test_condensed_residual_is_the_formed_residual(problem):
    """At u = X c past the onset of some pairs, the coefficient residual formed (B r) is
    K_b u + f_s(u) − λ f̂ of the formed u, to round-off of its terms."""
    system, springs, uh = problem.system, problem.springs, problem.uh
    space = system.condensed
    state = springs.initial_state()
    space.rebuild(None, state)
    c = np.zeros(space.size)
    lam = 1.0
    c[space.fhat_column] = lam
    (x,) = space.solve(space.ref.blocks, [c])  # the linear response to f̂
    dn, _ = space.openings(x)
    tip = np.max(dn[springs.cohesive])
    x = x * (1.5 * springs.law.normal.onset_opening / tip)  # the pairs at the tip soften
    resp = space.evaluate(x, state)
    assert np.count_nonzero(space.pair_column >= 0) > 0
    x = space.pad(x)
    r, norm = space.residual(x, lam, resp)
    uh.x.array[:] = space._X[:, : space.size] @ x
    full = system.evaluate(uh, state)
    r_full, norm_full = system.residual(uh, lam, full)
    scale = np.max(np.abs(system.Kb.createVecLeft().array)) + np.linalg.norm(
        full.force_value) + lam * system.fhat_norm
    formed = _forces(space) @ r
    assert np.max(np.abs(formed - r_full.x.array)) <= 1e-9 * max(scale, norm_full)
    assert abs(norm - norm_full) <= 1e-9 * max(scale, norm_full)


def test_condensed_space_replays_bit_for_bit(problem):
    """A space rebuilt from :meth:`state` has the same columns and probes, bit for bit."""
    system, springs = problem.system, problem.springs
    space = system.condensed
    space.rebuild(None, springs.initial_state())
    space.activate(np.array([5, 12]))
    space.activate(np.array([16]))
    X, W, size = space._X[:, : space.size].copy(), space._W[:, : space.size].copy(), space.size
    state = space.state()
    space.replay(state)
    assert space.factorizations == 2 and space.size == size
    assert np.array_equal(space._X[:, :size], X) and np.array_equal(space._W[:, :size], W)
