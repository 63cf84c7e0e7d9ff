# SPDX-License-Identifier: MIT
"""One writer per run folder: an advisory lock held for the whole run.

Two runs writing one folder (a study resumed while a run it started long ago still
writes, or two shells given the same ``--out``) would rename each other's temporary files
and interleave the history. Rank 0 holds an exclusive ``flock`` on ``<out>/.lock`` for the
run; a second run on that folder stops before it writes anything, with a message naming
the folder. The lock goes with the process, so a killed run leaves none behind. POSIX
only; elsewhere (no :mod:`fcntl`) the folder is not locked.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None  # type: ignore[assignment]

__all__ = ["LOCK_NAME", "FolderBusy", "folder_lock"]

#: The lock file in a run folder.
LOCK_NAME = ".lock"


class FolderBusy(RuntimeError):
    """Another process is writing the run folder."""


@contextmanager
def folder_lock(out: Path | None, comm: Any) -> Iterator[None]:
    """Hold the run folder ``out`` (created on rank 0) for the duration; collective.

    Raises:
        FolderBusy: On every rank, when another process holds the folder.
    """
    handle = None
    busy = False
    if out is not None and comm.rank == 0 and fcntl is not None:
        out.mkdir(parents=True, exist_ok=True)
        handle = open(out / LOCK_NAME, "a")  # held open until the run ends
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            handle, busy = None, True
    if out is not None and comm.bcast(busy, root=0):
        raise FolderBusy(f"{out}: another run is writing this folder (it holds "
                         f"{out / LOCK_NAME}); wait for it to end, or give another --out")
    try:
        yield
    finally:
        if handle is not None:
            handle.close()  # closing releases the lock
