"""Rank-independent keys of the parallel crack-face contact (cdbbm_fx.contact.parallel)."""

from mpi4py import MPI

import numpy as np
import pytest

from cdbbm_fx.contact.parallel import _match, keep_rank_winners, location_keys


def test_match_finds_rows_and_reports_the_missing_ones():
    table = np.array([[0, 0], [5, 1], [2, 2]])
    keys = np.array([[2, 2], [9, 9], [0, 0], [5, 1]])
    assert _match(keys, table).tolist() == [2, -1, 0, 1]
    assert _match(np.zeros((0, 2), np.int64), table).size == 0
    assert _match(keys, np.zeros((0, 2), np.int64)).tolist() == [-1] * 4


def test_location_keys_join_coincident_vertices_only():
    keys = location_keys(np.array([[15.15, 0.0], [15.15 + 1e-13, 0.0], [15.756, 0.0]]), 1e-8)
    assert (keys[0] == keys[1]).all() and not (keys[0] == keys[2]).all()


@pytest.mark.mpi
def test_the_lowest_original_cells_win_a_location():
    comm = MPI.COMM_WORLD
    # every rank offers a contact at location (0, 0) with slave cell 10 + rank, and one at
    # its own location; at (0, 0) only rank 0's survives
    keys = np.array([[0, 0], [1, comm.rank]])
    order = np.array([[10 + comm.rank, 3], [7, 7]])
    keep = keep_rank_winners(comm, keys, order)
    assert keep.tolist() == [comm.rank == 0, True]
