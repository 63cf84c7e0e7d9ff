# SPDX-License-Identifier: MIT
"""Build the dolfinx mesh and its region tags for a scene.

Region tags (facets): :data:`FIXED` for the supported boundary, :data:`LOADED` for the loaded
one. Region tags (cells): :data:`CONTINUUM` (C) and :data:`FRACTURE` (D). A user mesh read
from a gmsh ``.msh`` file keeps its own physical-group numbers, named by ``regions.*``.

Meshes are created with ``GhostMode.shared_facet``: every owned sub-block sees all of its
facet neighbours, which the spring terms need under MPI.
"""

from __future__ import annotations

import itertools
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ._compat import import_dolfinx, shared_facet_partitioner
from .scene import Scene, SceneError

__all__ = [
    "CONTINUUM",
    "FIXED",
    "FRACTURE",
    "FRACTURE_FACETS",
    "LOADED",
    "PRECRACK",
    "MeshData",
    "create_mesh",
]

FIXED = 1
LOADED = 2
FRACTURE_FACETS = 3
PRECRACK = 4
CONTINUUM = 1
FRACTURE = 2


class MeshData(NamedTuple):
    """A mesh with its region tags.

    Attributes:
        msh: The dolfinx mesh (2D, quadrilateral or triangular cells).
        cell_tags: Region tags of cells (C/D), or None when the mesh has none.
        facet_tags: Region tags of boundary facets.
        fixed_tag: Facet tag value of the supported boundary (-1: none).
        loaded_tag: Facet tag value of the loaded boundary (-1: none).
        fracture_facet_tag: Facet tag of potential-fracture interfaces (-1: none).
        precrack_tag: Facet tag of pre-cracked interfaces (-1: none).
        fracture_cell_tag: Cell tag of the potential-fracture region D (-1: none).
    """

    msh: Any
    cell_tags: Any
    facet_tags: Any
    fixed_tag: int
    loaded_tag: int
    fracture_facet_tag: int = -1
    precrack_tag: int = -1
    fracture_cell_tag: int = -1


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
    if scene.case == "cantilever":
        return _cantilever_mesh(scene, comm)
    if scene.case == "blocks":
        return _blocks_mesh(scene, comm)
    return _specimen_mesh(scene, comm)


def _blocks_mesh(scene: Scene, comm: Any) -> MeshData:
    """The blocks case: one grid of quadrilateral sub-blocks per ``geometry.blocks`` entry.

    Every block has its own vertices, so separate blocks share no facet and meet only in
    contact. Facets on the lowest bottom line are tagged :data:`FIXED`.
    """
    import_dolfinx()
    import basix.ufl
    import ufl
    from dolfinx import mesh as dmesh

    boxes = np.array(scene.geometry.blocks, dtype=np.float64).reshape(-1, 4)
    m = scene.mesh
    if m.type != "rect":
        raise SceneError(f"mesh.type = {m.type!r}: the blocks case meshes rectangles (rect)")
    xs, cells, offset = [], [], 0
    for x0, y0, x1, y1 in boxes:
        nx = max(1, round((x1 - x0) / m.dx))
        ny = max(1, round((y1 - y0) / m.dy))
        gx, gy = np.meshgrid(np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1))
        xs.append(np.column_stack([gx.ravel(), gy.ravel()]))
        i, j = np.meshgrid(np.arange(nx), np.arange(ny))
        v0 = (j * (nx + 1) + i).ravel() + offset
        # dolfinx's quadrilateral vertex order: (0,0), (1,0), (0,1), (1,1)
        cells.append(np.column_stack([v0, v0 + 1, v0 + nx + 1, v0 + nx + 2]))
        offset += (nx + 1) * (ny + 1)
    if comm.rank == 0:
        x, c = np.concatenate(xs), np.concatenate(cells).astype(np.int64)
    else:
        x, c = np.empty((0, 2)), np.empty((0, 4), dtype=np.int64)
    domain = ufl.Mesh(basix.ufl.element("Lagrange", "quadrilateral", 1, shape=(2,)))
    msh = dmesh.create_mesh(comm, c, domain, x, partitioner=shared_facet_partitioner())
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, msh.topology.dim)
    ymin = float(boxes[:, 1].min())
    tol = 1e-9 * float(np.ptp(boxes[:, [0, 2]]) + np.ptp(boxes[:, [1, 3]]))
    bottom = dmesh.locate_entities_boundary(msh, fdim, lambda p: np.abs(p[1] - ymin) < tol)
    facet_tags = dmesh.meshtags(msh, fdim, np.sort(bottom).astype(np.int32),
                                np.full(bottom.size, FIXED, np.int32))
    return MeshData(msh, None, facet_tags, FIXED, -1)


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


def _specimen_mesh(scene: Scene, comm: Any) -> MeshData:
    """DCB/ENF/MMB specimen: [0, 2L] × [−h, h], crack plane y = 0, pre-crack x < a0.

    Interior facets on the crack plane are tagged :data:`PRECRACK` (midpoint x < a0) or
    :data:`FRACTURE_FACETS` (the potential-fracture interfaces: the D-domain of the built-in
    specimens is the layer of interfaces on the crack plane).
    """
    import_dolfinx()
    from dolfinx import mesh as dmesh

    g, m = scene.geometry, scene.mesh
    length, h = g.length, g.half_height
    nx = max(1, round(length / m.dx))
    ny = max(2, round(2.0 * h / m.dy))
    if ny % 2:
        raise SceneError(
            f"mesh.dy = {m.dy:g}: the specimen height 2h = {2 * h:g} mm must hold an even "
            f"number of sub-block rows so that the crack plane y = 0 is a row boundary"
        )
    if m.type not in ("rect", "triangle"):
        raise SceneError(f"mesh.type = {m.type!r}: fracture specimens support rect or triangle")
    cell_type = dmesh.CellType.triangle if m.type == "triangle" else dmesh.CellType.quadrilateral
    lines = specimen_x_lines(scene)
    if lines is not None:
        nx = lines.size - 1
    msh = dmesh.create_rectangle(
        comm, [np.array([0.0, -h]), np.array([length, h])], [nx, ny], cell_type=cell_type,
        ghost_mode=dmesh.GhostMode.shared_facet,
    )
    hx = length / nx
    if lines is not None:  # the uniform columns moved onto the band's lines (node by node)
        x = msh.geometry.x
        x[:, 0] = np.interp(x[:, 0], np.linspace(0.0, length, nx + 1), lines)
        hx = float(np.min(np.diff(lines)))
    if m.distortion > 0.0:
        _distort(msh.geometry.x, m.distortion, m.seed, hx, 2.0 * h / ny,
                 x_fixed=(0.0, length), y_fixed=(-h, 0.0, h))
    fdim = msh.topology.dim - 1
    msh.topology.create_connectivity(fdim, msh.topology.dim)
    tol = 1e-9 * length
    plane = dmesh.locate_entities(msh, fdim, lambda p: np.abs(p[1]) < tol)
    mid = dmesh.compute_midpoints(msh, fdim, plane)
    values = np.where(mid[:, 0] < g.a0, PRECRACK, FRACTURE_FACETS).astype(np.int32)
    order = np.argsort(plane)
    facet_tags = dmesh.meshtags(msh, fdim, plane[order].astype(np.int32), values[order])
    return MeshData(msh, None, facet_tags, -1, -1, FRACTURE_FACETS, PRECRACK, -1)


def specimen_x_lines(scene: Scene) -> npt.NDArray[np.float64] | None:
    """Column lines x [mm] of a specimen with a crack-path band, or None without one.

    ``mesh.dx`` on [0, a0] and [fine_to, 2L], ``mesh.fine_dx`` on [a0, fine_to] (each
    segment of length ℓ gets round(ℓ/spacing) equal columns, at least one); the mid-span L
    is a line too. Shared by the CDBBM and the FE reference, so both refine alike.
    """
    g, m = scene.geometry, scene.mesh
    if m.fine_dx <= 0.0:
        return None
    length, end = g.length, scene.band_end()
    breaks = sorted({0.0, g.a0, end, 0.5 * length, length})
    spacings = [m.fine_dx if g.a0 <= lo and hi <= end else m.dx
                for lo, hi in itertools.pairwise(breaks)]
    return mesh_lines(breaks, spacings)


def mesh_lines(
    breaks: npt.ArrayLike, spacing: float | npt.ArrayLike
) -> npt.NDArray[np.float64]:
    """Equally spaced lines in each segment between consecutive ``breaks``.

    Each segment of length ``ℓ`` gets ``max(1, round(ℓ/spacing))`` equal intervals.

    Args:
        breaks: Increasing positions that must be mesh lines (mm), shape ``(m,)``.
        spacing: Target spacing (mm), > 0: one for all segments or one per segment.

    Returns:
        The lines, increasing, including every break (mm).
    """
    b = np.asarray(breaks, dtype=np.float64)
    spacings = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (max(b.size - 1, 0),))
    parts = [b[:1]]
    for (lo, hi), h in zip(itertools.pairwise(b), spacings, strict=True):
        n = max(1, round((hi - lo) / h))
        parts.append(np.linspace(lo, hi, n + 1)[1:])
    return np.concatenate(parts)


def _distort(
    x: npt.NDArray[np.float64],
    fraction: float,
    seed: int,
    hx: float,
    hy: float,
    *,
    x_fixed: tuple[float, ...],
    y_fixed: tuple[float, ...],
) -> None:
    """Move nodes by up to ``fraction`` of the cell size, in place (``mesh.distortion``).

    A node on a line ``x = c`` (``c`` in ``x_fixed``) keeps its x, one on ``y = c`` keeps
    its y: boundaries and the crack plane stay straight. The numbers come from the node
    coordinates (:func:`_hash_unit`), so every rank moves a shared node alike.
    """
    tol = 1e-9 * max(hx, hy)
    free_x = np.all([np.abs(x[:, 0] - c) > tol for c in x_fixed], axis=0)
    free_y = np.all([np.abs(x[:, 1] - c) > tol for c in y_fixed], axis=0)
    r0 = _hash_unit(x[:, :2], seed)
    r1 = _hash_unit(x[:, 1::-1].copy(), seed + 7)
    x[free_x, 0] += fraction * hx * r0[free_x]
    x[free_y, 1] += fraction * hy * r1[free_y]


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
    r = scene.regions
    return MeshData(
        msh, data.cell_tags, facet_tags, r.fixed, r.loaded, r.fracture_facets, r.precrack,
        r.fracture,
    )
