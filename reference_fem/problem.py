# SPDX-License-Identifier: MIT
"""Build the discrete FE problem of a configuration: mesh, space, springs, loads, system.

:func:`create_problem` is the one place that wires the pieces together; the model
(:mod:`reference_fem.model`) drives it, and the unit tests inspect it.
"""

from __future__ import annotations

import time
from typing import Any, NamedTuple

from cdbbm_fx._compat import import_dolfinx

from .algebra import PairSystem
from .config import FEMConfig, apply_lu_defaults
from .elasticity import create_displacement_space, create_elasticity_form
from .interface import InterfaceSprings, NodePairs, locate_node_pairs
from .loading import Loading, create_loading
from .mesh import SplitMesh, create_split_mesh

__all__ = ["FEMProblem", "create_problem"]


class FEMProblem(NamedTuple):
    """The discrete problem on this rank.

    Attributes:
        config: The resolved settings.
        split: The split mesh.
        V: The displacement space.
        pairs: Node pairs assembled on this rank.
        springs: Their springs.
        loading: Supports, load pattern, delta measurement.
        system: Matrices, solver and residual.
        uh: The displacement Function (mm).
        timings: Set-up times (s): ``mesh``, ``setup``.
    """

    config: FEMConfig
    split: SplitMesh
    V: Any
    pairs: NodePairs
    springs: InterfaceSprings
    loading: Loading
    system: PairSystem
    uh: Any
    timings: dict[str, float]


def create_problem(config: FEMConfig, comm: Any) -> FEMProblem:
    """Create the FE problem of ``config`` on ``comm`` (collective).

    Args:
        config: The resolved FE settings.
        comm: MPI communicator.

    Returns:
        The problem, with the bulk matrix assembled and the solver set up.
    """
    import_dolfinx()
    from dolfinx import fem

    t0 = time.perf_counter()
    apply_lu_defaults(config)
    split = create_split_mesh(config, comm)
    t1 = time.perf_counter()
    V = create_displacement_space(split.msh, config)
    a_form, _ = create_elasticity_form(V, config)
    pairs = locate_node_pairs(V, split, config.thickness)
    springs = InterfaceSprings(pairs, config.law, config.contact_stiffness, comm)
    loading = create_loading(config, V, split)
    system = PairSystem(a_form, loading.bcs, springs, loading.constrained, loading.fhat,
                        lu_package=config.lu_package, prefix=config.petsc_prefix)
    uh = fem.Function(V, name="u")
    t2 = time.perf_counter()
    return FEMProblem(config, split, V, pairs, springs, loading, system, uh,
                      {"mesh": t1 - t0, "setup": t2 - t1})
