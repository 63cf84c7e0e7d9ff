# SPDX-License-Identifier: MIT
"""Small MPI helpers: element-wise array reductions (buffer-based, not pickled)."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["allreduce_array"]


def allreduce_array(comm: Any, values: npt.ArrayLike, op: str = "sum") -> npt.NDArray[Any]:
    """Element-wise reduction of a NumPy array over ``comm``.

    Args:
        comm: mpi4py communicator.
        values: Array with the same shape and dtype on every rank.
        op: ``"sum"``, ``"min"`` or ``"max"``.
    """
    from mpi4py import MPI

    send = np.ascontiguousarray(values)
    if comm.size == 1:
        return send.copy()
    recv = np.empty_like(send)
    comm.Allreduce(send, recv, op={"sum": MPI.SUM, "min": MPI.MIN, "max": MPI.MAX}[op])
    return recv
