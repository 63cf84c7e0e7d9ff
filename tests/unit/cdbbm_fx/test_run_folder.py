# SPDX-License-Identifier: MIT
"""One writer per run folder, and an interrupted study leaves no run behind.

A study interrupted right after one run finished once left the next run starting
unregistered; it went on writing its folder while the resumed study ran the same folder
again (a checkpoint's temporary file renamed by the other process; CI, session 10).
"""

import fcntl
import subprocess
import sys
import time

import pytest
from mpi4py import MPI

from cdbbm_fx.run.folder_lock import LOCK_NAME, FolderBusy, folder_lock
from verification.runner import _LiveRuns


def test_a_held_folder_refuses_a_second_writer_and_is_free_afterwards(tmp_path):
    out = tmp_path / "run"
    with folder_lock(out, MPI.COMM_SELF):
        assert (out / LOCK_NAME).exists()
        with pytest.raises(FolderBusy, match="another run is writing this folder"):
            with folder_lock(out, MPI.COMM_SELF):
                pass
    with folder_lock(out, MPI.COMM_SELF):  # released on leaving
        pass


def test_the_cli_names_the_busy_folder_before_it_writes(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    with open(out / LOCK_NAME, "a") as held:  # another process's run
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        done = subprocess.run([sys.executable, "-m", "cdbbm_fx.cli", "run", "dcb", "--set",
                               "mesh.dx=1", "--set", "mesh.dy=0.5", "--set",
                               "loading.steps=2", "--out", str(out), "--quiet"],
                              capture_output=True, text=True, timeout=300)
    assert done.returncode == 2
    assert f"{out}: another run is writing this folder" in done.stderr
    assert sorted(p.name for p in out.iterdir()) == [LOCK_NAME]  # nothing written


def test_stopped_runs_are_killed_and_waited_for_and_no_more_start():
    live = _LiveRuns()
    proc = live.start([sys.executable, "-c", "import time; time.sleep(60)"],
                      subprocess.DEVNULL)
    assert proc is not None
    t0 = time.perf_counter()
    live.stop()
    assert proc.poll() is not None and time.perf_counter() - t0 < 30  # killed, reaped
    assert live.start([sys.executable, "-c", "pass"], subprocess.DEVNULL) is None
