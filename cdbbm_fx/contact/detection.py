# SPDX-License-Identifier: MIT
"""Contact detection between sub-block vertices and edges (paper Sec. 6, module 2).

As in DDA, every contact is a vertex of one sub-block against an edge of another:

* **broad phase**: a k-d tree of the current side midpoints; only pairs within
  (longest half side + search distance) are examined, so the cost grows like
  n log n with the number of contact sides, not n²;
* **narrow phase**: the vertex's projection parameter s on the edge, the signed gap
  g = (x_p − x_1)·n (n the edge's current outward normal, g < 0 is penetration), and an
  *entrance* test: the vertex's own side must face the edge (n_vertex·n_edge < −½), which
  excludes neighbours on the same surface (two top faces of a beam sharing a corner);
* **vertex–vertex** contacts, where the vertex lies past an end of the edge (s outside
  [0, 1] by at most the search distance), are kept with s clamped, so a corner meeting a
  corner is caught too; each vertex then keeps its best edge: inside its span first, then
  the smallest absolute gap;
* one contact per vertex *location*: sub-blocks bonded around a vertex (and the two faces
  of a crack, which share mesh vertices) would otherwise put several coincident contacts
  at one point. The vertex of the sub-block first in the mesh input wins (then its master
  first in the input): the same contact on any number of ranks
  (:mod:`cdbbm_fx.contact.parallel`).

Everything is vectorised over the candidate pairs.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.contact.surface import ContactSurface
from cdbbm_fx.subblocks.kinematics import evaluate_displacement

__all__ = ["ContactPairs", "detect_contacts", "vertex_locations"]


class ContactPairs(NamedTuple):
    """Detected vertex–edge contacts, shape ``(n,)`` unless stated.

    Attributes:
        location: Vertex-location id of the slave vertex (stable between steps).
        slave_cell: Sub-block of the vertex (local cell, int32).
        master_cell: Sub-block of the edge (local cell, int32).
        master_side: Side index of the edge in the surface.
        slave_side: Side index the vertex entry came from.
        slave_point: Reference position of the vertex ``(n, 2)`` [mm].
        master_point: Reference position of the vertex's projection on the edge
            ``(n, 2)`` [mm] (a material point of the master sub-block).
        normal: Current outward unit normal of the edge ``(n, 2)``.
        gap: Current signed gap [mm] (negative: penetration).
        edge_length: Reference edge length [mm].
    """

    location: npt.NDArray[np.int64]
    slave_cell: npt.NDArray[np.int32]
    master_cell: npt.NDArray[np.int32]
    master_side: npt.NDArray[np.int64]
    slave_side: npt.NDArray[np.int64]
    slave_point: npt.NDArray[np.float64]
    master_point: npt.NDArray[np.float64]
    normal: npt.NDArray[np.float64]
    gap: npt.NDArray[np.float64]
    edge_length: npt.NDArray[np.float64]

    @property
    def size(self) -> int:
        """Number of contacts."""
        return int(self.location.size)


def vertex_locations(surface: ContactSurface, tolerance: float) -> npt.NDArray[np.int64]:
    """Location id ``(n_sides, 2)`` of every side end: equal ids for coincident vertices."""
    keys = np.round(surface.ends.reshape(-1, 2) / tolerance).astype(np.int64)
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return inverse.reshape(-1, 2).astype(np.int64)


def _current_ends(
    surface: ContactSurface,
    sides: npt.NDArray[np.int64],
    centroids: npt.NDArray[np.float64],
    cell_unknowns: npt.NDArray[np.float64],
) -> npt.NDArray[np.float64]:
    """Current end points ``(n, 2, 2)`` of ``sides`` (reference + affine sub-block field)."""
    cells = np.repeat(surface.cells[sides], 2)
    X = surface.ends[sides].reshape(-1, 2)
    u = evaluate_displacement(X, centroids[cells], cell_unknowns[cells])
    return (X + u).reshape(-1, 2, 2)


def detect_contacts(
    surface: ContactSurface,
    locations: npt.NDArray[np.int64],
    centroids: npt.NDArray[np.float64],
    cell_unknowns: npt.NDArray[np.float64],
    search_distance: float,
    slave_cells: npt.NDArray[np.bool_] | None = None,
    pair_filter: Callable[[npt.NDArray[np.int32], npt.NDArray[np.int32]],
                          npt.NDArray[np.bool_]] | None = None,
    cell_order: npt.NDArray[np.int64] | None = None,
) -> ContactPairs:
    """Vertex–edge contacts of the active sides in the current configuration.

    Args:
        surface: The contact surface.
        locations: :func:`vertex_locations` of the surface.
        centroids: Barycentres of the local cells [mm].
        cell_unknowns: Sub-block unknowns ``(num_local, 6)``.
        search_distance: Largest gap [mm] (and overlap past an edge end) still detected.
        slave_cells: Cells whose vertices may be slaves (owned cells), or None for all.
        pair_filter: ``f(slave_cells, master_cells)`` → which candidate pairs may carry a
            contact (parallel runs keep pairs the matrix layout can hold), or None.
        cell_order: Rank-independent index of every local cell (``original_cells``):
            at a location the smallest slave, then master, index wins; None: the lowest
            side index wins (the local numbering).

    Returns:
        At most one contact per vertex location.
    """
    from scipy.spatial import cKDTree

    sides = np.flatnonzero(surface.active)
    empty = ContactPairs(*(np.zeros(0, np.int64),) * 5, np.zeros((0, 2)), np.zeros((0, 2)),
                         np.zeros((0, 2)), np.zeros(0), np.zeros(0))
    if sides.size < 2:
        return empty
    cur = _current_ends(surface, sides, centroids, cell_unknowns)  # (ns, 2, 2)
    mid = cur.mean(axis=1)
    edge = cur[:, 1] - cur[:, 0]
    length = np.linalg.norm(edge, axis=1)
    tangent = edge / length[:, None]
    normal = np.column_stack([tangent[:, 1], -tangent[:, 0]])
    normal[np.einsum("ij,ij->i", normal, surface.normals[sides]) < 0] *= -1.0
    # slave vertex entries: both ends of every active side
    v_side = np.repeat(np.arange(sides.size), 2)
    v_end = np.tile(np.array([0, 1]), sides.size)
    v_pos = cur.reshape(-1, 2)
    v_cell = surface.cells[sides][v_side]
    if slave_cells is not None:
        keep = slave_cells[v_cell]
        v_side, v_end, v_pos, v_cell = v_side[keep], v_end[keep], v_pos[keep], v_cell[keep]
    if v_side.size == 0:
        return empty
    # broad phase: vertex within (half the longest side + search distance) of a midpoint
    radius = 0.5 * float(length.max()) + search_distance
    pairs = cKDTree(v_pos).sparse_distance_matrix(
        cKDTree(mid), radius, output_type="ndarray"
    )
    vi, mi = pairs["i"].astype(np.int64), pairs["j"].astype(np.int64)
    # narrow phase
    ok = v_cell[vi] != surface.cells[sides][mi]
    if pair_filter is not None:
        ok &= pair_filter(v_cell[vi], surface.cells[sides][mi])
    facing = np.einsum("ij,ij->i", normal[v_side[vi]], normal[mi]) < -0.5
    ok &= facing
    vi, mi = vi[ok], mi[ok]
    rel = v_pos[vi] - cur[mi, 0]
    s = np.einsum("ij,ij->i", rel, tangent[mi]) / length[mi]
    gap = np.einsum("ij,ij->i", rel, normal[mi])
    outside = np.maximum(np.maximum(-s, s - 1.0), 0.0) * length[mi]
    ok = (outside <= search_distance) & (gap < search_distance) & (gap > -search_distance)
    vi, mi, s, gap, outside = vi[ok], mi[ok], s[ok], gap[ok], outside[ok]
    if vi.size == 0:
        return empty
    # each vertex entry keeps its best edge: inside the span first, then the smallest |g|
    order = np.lexsort((np.abs(gap), outside > 0.0, vi))
    first = order[np.r_[True, vi[order][1:] != vi[order][:-1]]]
    vi, mi, s, gap = vi[first], mi[first], s[first], gap[first]
    # one contact per vertex location (cell_order, then the lowest side index, wins)
    loc = locations[sides[v_side[vi]], v_end[vi]]
    if cell_order is None:
        order = np.lexsort((sides[v_side[vi]], loc))
    else:
        order = np.lexsort((sides[v_side[vi]], cell_order[surface.cells[sides[mi]]],
                            cell_order[v_cell[vi]], loc))
    first = order[np.r_[True, loc[order][1:] != loc[order][:-1]]]
    vi, mi, s, gap, loc = vi[first], mi[first], s[first], gap[first], loc[first]
    s = np.clip(s, 0.0, 1.0)
    ref = surface.ends[sides[mi]]
    master_point = ref[:, 0] + s[:, None] * (ref[:, 1] - ref[:, 0])
    slave_side = sides[v_side[vi]]
    return ContactPairs(
        location=loc,
        slave_cell=v_cell[vi].astype(np.int32),
        master_cell=surface.cells[sides[mi]].astype(np.int32),
        master_side=sides[mi],
        slave_side=slave_side,
        slave_point=surface.ends[slave_side, v_end[vi]],
        master_point=master_point,
        normal=normal[mi],
        gap=gap,
        edge_length=np.linalg.norm(ref[:, 1] - ref[:, 0], axis=1),
    )
