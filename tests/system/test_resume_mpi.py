# SPDX-License-Identifier: MIT
"""Resume through the Python API, on one rank and under ``mpiexec -n 2`` (issue #7).

A coarse DCB with a checkpoint every 5 steps runs to its end; its folder is copied and
marked interrupted, and the copy resumes from step 10 to 12. Tolerances as in
``test_interrupt_resume.py``: the load carries ~7 digits (penalty reaction).
"""

import json
import shutil

import numpy as np
import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene

from .conftest import assert_resumed_history_matches

OVER = {"mesh.dx": 0.5, "mesh.dy": 0.25, "loading.steps": 12, "loading.max_delta": 0.6,
        "output.checkpoint_every": 5}


@pytest.mark.mpi
def test_dcb_resumes_from_its_checkpoint(tempdir):
    from mpi4py import MPI

    comm = MPI.COMM_WORLD
    scene = create_scene("dcb", OVER)
    full = CDBBMModel(scene).run(tempdir / "full")
    assert full.summary["status"] == "completed" and full.summary["checkpoint"]["step"] == 10
    assert any(r["damaged_springs"] for r in full.history)  # the springs have state
    part = tempdir / "part"
    if comm.rank == 0:
        shutil.copytree(tempdir / "full", part)
        summary = json.loads((part / "summary.json").read_text())
        (part / "summary.json").write_text(json.dumps({**summary, "status": "interrupted"}))
    comm.Barrier()
    resumed = CDBBMModel(scene).run(part, resume=True)
    assert resumed.summary["resumed_from_step"] == 10
    assert [r["step"] for r in resumed.history] == list(range(1, 13))
    assert_resumed_history_matches(resumed.history, full.history)
    assert np.isfinite(resumed.summary["peak_load"])
