# SPDX-License-Identifier: MIT
"""Crack-face contact across MPI ranks: the serial contacts, split by slave owner.

A serial run keeps one contact per vertex location (:func:`detect_contacts`: the lowest
original slave cell, then master cell, wins). On several ranks each rank detects the
contacts whose slave vertex lies on a sub-block it owns, so a vertex on the partition
boundary gets a candidate from every rank owning a sub-block around it. This module makes
the ranks agree, with rank-independent keys only (original cell indices, coordinates):

* :class:`PairLayout`: which (slave, master) pairs the parallel matrix can hold, the
  diagonal neighbours across the partition included (a crack-tip vertex against the edge
  of the sub-block across the crack and across the cut);
* :func:`keep_rank_winners`: at a location with candidates on several ranks, the serial
  winner stays, the others are dropped;
* :func:`share_location_states`: the committed state of every location reaches all ranks
  (the winner of a location may move to another rank when new crack faces open);
* :func:`gather_facet_keys`: interfaces whose cohesive springs failed on the rank that
  assembles them open on every rank that holds the facet.

Every function here is collective.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.subblocks.topology import SubBlockTopology

__all__ = ["PairLayout", "facet_keys", "gather_facet_keys", "keep_rank_winners",
           "location_keys", "share_location_states"]


def _allgather(comm: Any, values: npt.NDArray[Any]) -> npt.NDArray[Any]:
    """Rows of ``values`` ``(n, ...)`` from every rank, in rank order."""
    parts = comm.allgather(np.ascontiguousarray(values))
    return np.concatenate(parts) if parts else values


def cell_owners(topology: SubBlockTopology, comm: Any) -> npt.NDArray[np.int32]:
    """Owning rank of every local cell ``(num_local,)``, from the global cell numbering.

    The owned cells of rank r have the contiguous global indices
    ``[start_r, start_r + num_owned_r)`` (dolfinx index maps).
    """
    start = int(topology.global_cells[0]) if topology.num_owned else np.iinfo(np.int64).max
    starts = np.array(comm.allgather(start), dtype=np.int64)
    counts = np.array(comm.allgather(topology.num_owned), dtype=np.int64)
    order = np.argsort(starts)
    rank = np.searchsorted(starts[order], topology.global_cells, side="right") - 1
    owners = order[rank]
    assert np.all(topology.global_cells < starts[owners] + counts[owners])
    return owners.astype(np.int32)


class PairLayout:
    """The (slave, master) cell pairs a parallel contact matrix can hold.

    A contact assembled here adds the 12×12 block of its two sub-blocks; the master's rows
    go to the master's owner, which must hold the slave's unknowns as ghosts. With
    ``GhostMode.shared_facet`` a sub-block is a ghost on every rank owning one of its facet
    neighbours. So a pair is held when both cells are owned here, when they are facet
    neighbours, or when an owned cell is a ghost on the other cell's owner (a diagonal
    neighbour: the crack-tip vertex against the edge across the crack and the cut).

    Args:
        topology: This rank's sub-block topology.
        comm: Its communicator.
    """

    def __init__(self, topology: SubBlockTopology, comm: Any) -> None:
        self.num_owned = topology.num_owned
        self.num_local = n = topology.num_local
        self.size = comm.size
        c = topology.interior.cells.astype(np.int64)
        self.neighbours = np.unique(np.concatenate([c[:, 0] * n + c[:, 1],
                                                    c[:, 1] * n + c[:, 0]]))
        self.owners = cell_owners(topology, comm).astype(np.int64)
        # (owned cell, rank holding it as a ghost): the owners of its facet neighbours
        both = np.concatenate([c, c[:, ::-1]])
        owned = both[:, 0] < self.num_owned
        self.ghosted = np.unique(both[owned, 0] * self.size + self.owners[both[owned, 1]])

    def _ghosted_on(self, cell: npt.NDArray[np.int64],
                    other: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
        """Whether ``cell`` (owned) is a ghost on the owner of ``other``."""
        return (cell < self.num_owned) & np.isin(cell * self.size + self.owners[other],
                                                 self.ghosted)

    def __call__(self, slave: npt.NDArray[np.int32],
                 master: npt.NDArray[np.int32]) -> npt.NDArray[np.bool_]:
        """Which pairs ``(n,)`` the layout holds (symmetric in its arguments)."""
        s, m = slave.astype(np.int64), master.astype(np.int64)
        both_owned = (s < self.num_owned) & (m < self.num_owned)
        facet = np.isin(s * self.num_local + m, self.neighbours)
        return both_owned | facet | self._ghosted_on(s, m) | self._ghosted_on(m, s)


def location_keys(points: npt.NDArray[np.float64], tolerance: float) -> npt.NDArray[np.int64]:
    """Rank-independent key ``(n, 2)`` of vertex positions ``(n, 2)`` [mm] (rounded)."""
    return np.round(np.asarray(points) / tolerance).astype(np.int64).reshape(-1, 2)


def _match(keys: npt.NDArray[np.int64], table: npt.NDArray[np.int64]
           ) -> npt.NDArray[np.int64]:
    """Row of ``table`` ``(m, k)`` equal to every row of ``keys`` ``(n, k)``, −1 if none."""
    _, inverse = np.unique(np.concatenate([table, keys]), axis=0, return_inverse=True)
    inverse = inverse.ravel()
    row = np.full(int(inverse.max(initial=-1)) + 1, -1, np.int64)
    row[inverse[: len(table)][::-1]] = np.arange(len(table))[::-1]  # first row wins
    return row[inverse[len(table):]]


def keep_rank_winners(comm: Any, keys: npt.NDArray[np.int64],
                      order: npt.NDArray[np.int64]) -> npt.NDArray[np.bool_]:
    """Which of this rank's contacts win their location over all ranks.

    Args:
        comm: The communicator.
        keys: :func:`location_keys` of this rank's contacts ``(n, 2)`` (one per location
            here).
        order: Rank-independent priority ``(n, 2)`` of each contact (original slave and
            master cell; the smallest wins, as in a serial run).

    Returns:
        ``(n,)``: True where no other rank has a contact of higher priority there.
    """
    rows = np.column_stack([keys, order]).astype(np.int64)
    every = _allgather(comm, rows.reshape(-1, 4))
    srt = every[np.lexsort((every[:, 3], every[:, 2], every[:, 1], every[:, 0]))]
    first = np.r_[True, np.any(srt[1:, :2] != srt[:-1, :2], axis=1)]
    winners = srt[first]
    hit = _match(rows[:, :2], winners[:, :2])
    return np.all(winners[hit, 2:] == rows[:, 2:], axis=1)


def share_location_states(
    comm: Any, keys: npt.NDArray[np.int64], values: npt.NDArray[np.float64],
    table: npt.NDArray[np.int64],
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    """The committed per-contact ``values`` of all ranks, at this rank's locations.

    Args:
        comm: The communicator.
        keys: :func:`location_keys` of this rank's contacts ``(n, 2)``.
        values: Their values ``(n, k)`` (state, shear force, slip sign).
        table: :func:`location_keys` of this rank's vertex locations ``(n_loc, 2)``.

    Returns:
        Local location ids and the values there (every rank's contacts at a location
        this rank has).
    """
    every_keys = _allgather(comm, keys.reshape(-1, 2).astype(np.int64))
    every_values = _allgather(comm, values.astype(np.float64))
    loc = _match(every_keys, table) if len(table) else np.full(len(every_keys), -1)
    here = loc >= 0
    return loc[here], every_values[here]


def facet_keys(topology: SubBlockTopology,
               rows: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """Rank-independent key ``(n, 2)`` of interior facets: their sorted original cells."""
    cells = topology.original_cells[topology.interior.cells[np.asarray(rows, np.int64)]]
    return np.sort(cells.reshape(-1, 2), axis=1)


def gather_facet_keys(comm: Any, topology: SubBlockTopology,
                      rows: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """The interior-facet rows here whose facet is in ``rows`` of some rank."""
    every = _allgather(comm, facet_keys(topology, rows))
    if every.size == 0 or topology.interior.cells.size == 0:
        return np.zeros(0, np.int64)
    all_rows = np.arange(topology.interior.cells.shape[0])
    return all_rows[_match(facet_keys(topology, all_rows), every) >= 0]
