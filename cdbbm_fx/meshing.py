# SPDX-License-Identifier: MIT
"""Build the dolfinx mesh and its region tags for a scene.

Region tags (facets): :data:`FIXED` for the supported boundary, :data:`LOADED` for the loaded
one. Region tags (cells): :data:`CONTINUUM` (C) and :data:`FRACTURE` (D). A user mesh read
from a gmsh ``.msh`` file keeps its own physical-group numbers, named by ``regions.*``.

Meshes are created with ``GhostMode.shared_facet``: every owned sub-block sees all of its
facet neighbours, which the spring terms need under MPI.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ._compat import import_dolfinx, shared_facet_partitioner
from .scene import Scene, SceneError

__all__ = [
    "CONTINUUM",
    "FIXED",
    "FRACTURE",
    "LOADED",
    "MeshData",
    "create_mesh",
]

FIXED = 1
LOADED = 2
CONTINUUM = 1
FRACTURE = 2


class MeshData(NamedTuple):
    """A mesh with its region tags.

    Attributes:
        msh: The dolfinx mesh (2D, quadrilateral or triangular cells).
        cell_tags: Region tags of cells (C/D), or None when the mesh has none.
        facet_tags: Region tags of boundary facets.
        fixed_tag: Facet tag value of the supported boundary.
        loaded_tag: Facet tag value of the loaded boundary.
    """

    msh: Any
    cell_tags: Any
    facet_tags: Any
    fixed_tag: int
    loaded_tag: int


def _hash_unit(points: npt.NDArray[np.float64], seed: int) -> npt.NDArray[np.float64]:
    """Deterministic pseudo-random numbers in [-1, 1] from node coordinates.

    The same node gets the same number on every MPI rank, so a distorted mesh is identical
    in serial and in parallel.
    """
    v = np.sin(points[:, 0] * 12.9898 + points[:, 1] * 78.233 + 37.719 * (seed + 1)) * 43758.5453
    return 2.0 * (v - np.floor(v)) - 1.0


def create_mesh(scene: Scene, comm: Any) -> MeshData:
    """Create the mesh of ``scene`` on ``comm`` with its region tags.

    Args:
        scene: The scene; ``mesh.*`` and ``geometry.*`` decide the mesh.
        comm: MPI communicator.

    Returns:
        The mesh and its tags.
    """
    if scene.mesh.type == "file":
        return _read_msh(scene, comm)
    if scene.case != "cantilever":
        raise SceneError(f"case {scene.case}: {scene.definition.available}")
    return _cantilever_mesh(scene, comm)


def _cantilever_mesh(scene: Scene, comm: Any) -> MeshData:
    dolfinx = import_dolfinx()
    from dolfinx import mesh as dmesh

    g, m = scene.geometry, scene.mesh
    length, depth = g.length, g.height
    nx = max(1, round(length / m.dx))
    ny = max(1, round(depth / m.dy))
    cell_type = dmesh.CellType.triangle if m.type == "triangle" else dmesh.CellType.quadrilateral
    msh = dmesh.create_rectangle(
        comm,
        [np.array([0.0, -depth / 2]), np.array([length, depth / 2])],
        [nx, ny],
        cell_type=cell_type,
        ghost_mode=dmesh.GhostMode.shared_facet,
    )
    x = msh.geometry.x
    hx, hy = length / nx, depth / ny
    tol = 1e-9 * max(length, depth)
    interior_x = (x[:, 0] > tol) & (x[:, 0] < length - tol)
    if m.type == "skew":
        # Alternate the slant of vertical grid lines row by row: interior cells become
        # parallelograms (paper Fig. 8 uses two different quadrilateral meshes).
        row = np.rint((x[:, 1] + depth / 2) / hy).astype(np.int64)
        x[interior_x, 0] += 0.25 * hx * np.where(row[interior_x] % 2 == 0, 1.0, -1.0)
    if m.distortion > 0.0:
        interior = interior_x & (np.abs(np.abs(x[:, 1]) - depth / 2) > tol)
        r0 = _hash_unit(x[:, :2], m.seed)
        r1 = _hash_unit(x[:, 1::-1].copy(), m.seed + 7)
        x[interior, 0] += m.distortion * hx * r0[interior]
        x[interior, 1] += m.distortion * hy * r1[interior]
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, msh.topology.dim)
    left = dmesh.locate_entities_boundary(msh, fdim, lambda p: np.isclose(p[0], 0.0))
    right = dmesh.locate_entities_boundary(msh, fdim, lambda p: np.isclose(p[0], length))
    facets = np.concatenate([left, right]).astype(np.int32)
    values = np.concatenate(
        [np.full(left.size, FIXED, np.int32), np.full(right.size, LOADED, np.int32)]
    )
    order = np.argsort(facets)
    facet_tags = dmesh.meshtags(msh, fdim, facets[order], values[order])
    num_cells = msh.topology.index_map(msh.topology.dim).size_local
    num_cells += msh.topology.index_map(msh.topology.dim).num_ghosts
    cells = np.arange(num_cells, dtype=np.int32)
    values = np.full(num_cells, CONTINUUM, np.int32)
    cell_tags = dmesh.meshtags(msh, msh.topology.dim, cells, values)
    del dolfinx
    return MeshData(msh, cell_tags, facet_tags, FIXED, LOADED)


def _read_msh(scene: Scene, comm: Any) -> MeshData:
    import_dolfinx()
    from dolfinx.io import gmsh as dgmsh

    path = scene.mesh_file()
    partitioner = shared_facet_partitioner()
    data = dgmsh.read_from_msh(str(path), comm, rank=0, gdim=2, partitioner=partitioner)
    msh = data.mesh
    if msh.topology.dim != 2:
        raise SceneError(f"mesh.file = {path}: expected a 2D mesh, got dimension "
                         f"{msh.topology.dim}")
    facet_tags = data.facet_tags
    if facet_tags is None:
        raise SceneError(
            f"mesh.file = {path} has no facet physical groups; tag the supported boundary "
            f"(regions.fixed = {scene.regions.fixed}) and the loaded boundary "
            f"(regions.loaded = {scene.regions.loaded})"
        )
    for name in ("fixed", "loaded"):
        tag = getattr(scene.regions, name)
        count = comm.allreduce(int(np.count_nonzero(facet_tags.values == tag)))
        if count == 0:
            local = [int(v) for v in np.unique(facet_tags.values)]
            present = sorted({v for part in comm.allgather(local) for v in part})
            raise SceneError(
                f"regions.{name} = {tag}: no facet of {path} carries this physical tag "
                f"(facet tags present: {present})"
            )
    return MeshData(msh, data.cell_tags, facet_tags, scene.regions.fixed, scene.regions.loaded)
