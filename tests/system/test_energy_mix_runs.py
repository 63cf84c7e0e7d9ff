# SPDX-License-Identifier: MIT
"""The coupled BK law's energy mode mix in a CDBBM run: resume and ``mpiexec -n 2``.

A coarse laminate MMB (its springs are sheared and opened, so the mode-II ledger the rule
keeps in ``CohesiveState.failure_energy`` matters) with a checkpoint every 5 steps runs to
its end (19 steps with its cuts, springs softening from step 11, failing at 19); a copy
marked interrupted resumes from the last checkpoint (step 15) and must repeat the rest to
1e-12 (issue #14's serial resume). Serial only: under two ranks a resumed run's
dissipation differs by 1.2–1.3e-8 (relative) with either mode mix (measured; the MPI
solve path's iterative tolerance, not the law), above the 1e-8 of ``test_resume_mpi.py``.
``test_laminate_mpi.py`` compares the law's parallel run with its serial one.
"""

import json
import shutil

import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene

from .conftest import RESUME_TOLERANCES, assert_resumed_history_matches

MMB_ENERGY = {"material.model": "orthotropic", "cohesive.criterion": "bk",
              "cohesive.mixed_mode": "coupled", "cohesive.mode_mix": "energy",
              "cohesive.sigma_c": 57.0, "cohesive.tau_c": 85.06,
              "mesh.dx": 1.0, "mesh.dy": 0.25, "mesh.fine_dx": 0.5,
              "loading.steps": 12, "loading.max_delta": 0.6, "output.checkpoint_every": 5}


pytestmark = pytest.mark.usefixtures("serial_only")


def test_energy_mode_mix_resumes_from_its_checkpoint(tmp_path):
    from mpi4py import MPI

    comm = MPI.COMM_SELF
    scene = create_scene("mmb", MMB_ENERGY)
    full = CDBBMModel(scene, comm).run(tmp_path / "full")
    assert full.summary["status"] == "completed"
    ck = full.summary["checkpoint"]["step"]
    at_ck = full.history[ck - 1]
    # softening springs at the checkpoint, which fail after it on the saved ledger
    assert at_ck["dissipated_energy"] > 0.0 and at_ck["failed_springs"] == 0
    assert full.history[-1]["failed_springs"] > 0
    part = tmp_path / "part"
    shutil.copytree(tmp_path / "full", part)
    summary = json.loads((part / "summary.json").read_text())
    (part / "summary.json").write_text(json.dumps({**summary, "status": "interrupted"}))
    resumed = CDBBMModel(scene, comm).run(part, resume=True)
    assert resumed.summary["resumed_from_step"] == ck
    # serial: the uninterrupted run to 1e-12 (issue #14), the counts exactly
    assert_resumed_history_matches(resumed.history, full.history,
                                   dict.fromkeys(RESUME_TOLERANCES, 1e-12))
    for count in ("nonlinear_iterations", "step_cuts", "secant_fallbacks", "snap_back_traces",
                  "newton_polishes", "newton_tightening_solves"):  # the checkpoint keeps them
        assert resumed.summary[count] == full.summary[count], count
