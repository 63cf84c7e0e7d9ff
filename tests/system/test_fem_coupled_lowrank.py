# SPDX-License-Identifier: MIT
"""The FE reference with the coupled law keeps its LU: condensed and Woodbury paths.

The coupled law's consistent tangent has normal–shear cross terms, so a changed pair is a
non-symmetric 2×2 block. The coarse coupled MMB of ``test_fem_mmb.py`` with 30 nominal
steps up to Δ = 0.9 mm (39 steps, 266 Newton iterations, past the peak, four pair
failures, 15 opening steps; a few s CPU a run) on three paths: the serial default, the
Newton condensed onto the changed pairs (:mod:`reference_fem.condensed`); the Woodbury
update on u (``CONDENSED = False``, :mod:`reference_fem.lowrank`); and the direct path
(``COUPLED_MAX_PAIRS = 0`` too, an LU every Newton iteration). The same steps, the same
failures, loads within 1e-6 of the peak, and 17 factorizations (Woodbury) or 1
(condensed) instead of 267.
"""

import json
import shutil

from mpi4py import MPI

import numpy as np
import pytest

import reference_fem.algebra as algebra
import reference_fem.condensed as condensed
from cdbbm_fx.scene import create_scene
from reference_fem.model import FEMModel

SHORT_COUPLED = {"mesh.dx": 0.5, "mesh.dy": 0.25, "fem.steps": 30, "loading.max_delta": 0.9,
                 "cohesive.mixed_mode": "coupled", "cohesive.sigma_c": 220.0,
                 "cohesive.tau_c": 220.0, "output.checkpoint_every": 10}


def _history(result):
    keys = ("delta", "load", "dissipated_energy", "crack_length", "lever_displacement")
    return np.array([[row[k] for k in keys] for row in result.history])


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """``(scene, folder, woodbury, direct)``: the two paths of the same scene."""
    if MPI.COMM_WORLD.size > 1:
        pytest.skip("the Woodbury path is serial")
    scene = create_scene("mmb", SHORT_COUPLED)
    folder = tmp_path_factory.mktemp("coupled") / "condensed"
    condensed = FEMModel(scene, MPI.COMM_SELF).run(folder)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(algebra, "CONDENSED", False)
        woodbury = FEMModel(scene, MPI.COMM_SELF).run(folder.parent / "woodbury")
        mp.setattr(algebra, "COUPLED_MAX_PAIRS", 0)
        direct = FEMModel(scene, MPI.COMM_SELF).run(None)
    return scene, folder, woodbury, direct, condensed


def test_coupled_path_does_not_refactorize_every_iteration(runs):
    _, _, woodbury, direct, _ = runs
    w, d = woodbury.summary, direct.summary
    assert w["status"] == d["status"] == "completed"
    assert w["newton_iterations"] == d["newton_iterations"] > 100
    # the direct path: one LU per operator (every Newton iteration, and the probe's)
    assert d["factorizations"] >= d["newton_iterations"]
    # the Woodbury path: an LU only when more than COUPLED_MAX_PAIRS pairs changed
    assert 1 <= w["factorizations"] <= d["factorizations"] // 5
    assert w["linear_solves"] == d["linear_solves"]


def test_coupled_woodbury_path_follows_the_direct_path(runs):
    _, _, woodbury, direct, _ = runs
    _assert_same_path(woodbury, direct)


def test_condensed_path_follows_the_direct_path(runs):
    # one factorization (the reference of the probe's start: no pair is ever dropped on
    # this short run). The accepted steps are the same; a wild predictor (85 pairs
    # failed at once, step 30) stops at once on its rejected history instead of
    # stagnating for 12 iterations, so there are fewer iterations in rejected attempts
    _, _, _, direct, condensed = runs
    c = condensed.summary
    assert c["status"] == "completed"
    assert c["factorizations"] == 1
    assert c["linear_solves"] <= direct.summary["linear_solves"]
    _assert_same_path(condensed, direct, iterations=False)


@pytest.fixture(scope="module")
def rebuilt(runs):
    """The condensed path with a new reference wherever 2 active pairs are linear again."""
    scene, folder = runs[0], runs[1]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(condensed, "MAX_DROPPED", 2)
        return FEMModel(scene, MPI.COMM_SELF).run(folder.parent / "rebuilt")


def test_condensed_path_with_new_references_follows_the_direct_path(runs, rebuilt):
    # each new reference factorizes the operator at a step start, its state column the
    # start itself (with the openings its history was made with): the same steps and
    # loads (the round-off of another reference moves one step's Newton iterations, 7
    # instead of 5, measured)
    direct, once = runs[3], runs[4]
    assert rebuilt.summary["status"] == "completed"
    assert rebuilt.summary["factorizations"] > once.summary["factorizations"] + 2
    _assert_same_path(rebuilt, direct, iterations=False)


def test_condensed_path_with_new_references_resumes_bit_for_bit(runs, rebuilt):
    scene, folder = runs[0], runs[1]
    part = folder.parent / "part-rebuilt"
    shutil.copytree(folder.parent / "rebuilt", part)
    status = json.loads((part / "summary.json").read_text())
    (part / "summary.json").write_text(json.dumps({**status, "status": "interrupted"}))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(condensed, "MAX_DROPPED", 2)
        resumed = FEMModel(scene, MPI.COMM_SELF).run(part, resume=True)
    assert resumed.summary["resumed_from_step"] == 30
    a, b = _history(resumed), _history(rebuilt)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))


def _assert_same_path(woodbury, direct, iterations=True):
    assert len(woodbury.history) == len(direct.history)
    assert [r["failed_springs"] for r in woodbury.history] == [
        r["failed_springs"] for r in direct.history]
    if iterations:
        assert [r["iterations"] for r in woodbury.history] == [
            r["iterations"] for r in direct.history]
    assert woodbury.history[-1]["failed_springs"] >= 3  # past the peak, cracking
    a, b = _history(woodbury), _history(direct)
    assert np.max(np.abs(a - b), axis=0)[1] <= 1e-6 * np.max(np.abs(b[:, 1]))
    assert np.all(np.max(np.abs(a - b), axis=0) <= 1e-6 * np.max(np.abs(b), axis=0))


@pytest.mark.parametrize("path", ["woodbury", "condensed"])
def test_coupled_paths_resume_bit_for_bit(runs, path):
    # Woodbury: the checkpoint keeps the factorized reference with its cross terms and
    # the update's pairs; condensed: the reference's blocks, its state column and the
    # batches of pairs. A resume refactorizes and replays the same column batches.
    scene, folder, woodbury, _, condensed = runs
    run = {"woodbury": woodbury, "condensed": condensed}[path]
    assert run.summary["checkpoint"]["step"] == 30 < len(run.history)
    part = folder.parent / f"part-{path}"
    shutil.copytree(folder.parent / path, part)
    status = json.loads((part / "summary.json").read_text())
    (part / "summary.json").write_text(json.dumps({**status, "status": "interrupted"}))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(algebra, "CONDENSED", path == "condensed")
        resumed = FEMModel(scene, MPI.COMM_SELF).run(part, resume=True)
    assert resumed.summary["resumed_from_step"] == 30
    a, b = _history(resumed), _history(run)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))
