# SPDX-License-Identifier: MIT
"""Interrupted runs lose nothing, and ``--resume`` completes them identically (issue #7).

A coarse DCB (dx = 0.5 mm, 30 steps, about 3 s) is run through the command line once
uninterrupted, then interrupted by SIGINT or SIGTERM (or killed by SIGKILL, a crash) after
a few steps, and resumed from its last checkpoint.
"""

import csv
import json
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest

from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene

COARSE = ["--set", "mesh.dx=0.5", "--set", "mesh.dy=0.25", "--set", "loading.steps=30",
          "--set", "output.checkpoint_every=4"]
#: Tolerances of a resumed (or interrupted) run against the uninterrupted one, relative to
#: each column's value: 1e-12 (issue #14: serial runs are bit-reproducible, a resumed one
#: reproduces the uninterrupted run to 1e-12; measured: identical, session 11). Before
#: issue #14 two uninterrupted runs differed by up to 2.6e-7 in the load (the reaction of
#: a stiff penalty spring) and these were 1e-8 and 1e-6. The energy residual W − U − D is
#: compared relative to W.
EXACT = ("step", "time", "crack_length", "damaged_springs", "failed_springs")
TIGHT = {"delta": 1e-12, "elastic_energy": 1e-12, "dissipated_energy": 1e-12,
         "load": 1e-12, "external_work": 1e-12}
CURVE = EXACT + tuple(TIGHT) + ("energy_residual",)

pytestmark = pytest.mark.usefixtures("serial_only")


def _cmd(*args):
    return [sys.executable, "-m", "cdbbm_fx.cli", "run", "dcb", *COARSE, *args]


def _rows(path):
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = [dict(zip(header, map(float, r), strict=True)) for r in reader]
    return header, rows


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "run"
    proc = subprocess.run(_cmd("--out", str(out), "--quiet"), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    header, rows = _rows(out / "history.csv")
    assert len(rows) == 30
    return header, rows


def _interrupt_after(args, step, sig, pattern="step {step}/"):
    """Start a run, send ``sig`` once its progress line for ``step`` is printed."""
    proc = subprocess.Popen(_cmd(*args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    seen = []
    for line in proc.stdout:
        seen.append(line)
        if pattern.format(step=step) in line:
            proc.send_signal(sig)
            break
    out, err = proc.communicate(timeout=120)
    return proc.returncode, "".join(seen) + out, err


def _assert_same_curve(rows, reference_rows, *, prefix=False):
    """Every row matches the uninterrupted run's row of the same step (see TIGHT)."""
    if prefix:
        assert 0 < len(rows) <= len(reference_rows)
    else:
        assert len(rows) == len(reference_rows)
    worst = {}
    for got, want in zip(rows, reference_rows, strict=False):
        for c in EXACT:
            assert got[c] == want[c], (c, got, want)
        for c, tol in TIGHT.items():
            diff = abs(got[c] - want[c]) / max(abs(want[c]), 1e-300)
            worst[c] = max(worst.get(c, 0.0), diff)
            assert diff <= tol, (c, diff, got, want)
        diff = abs(got["energy_residual"] - want["energy_residual"]) / want["external_work"]
        assert diff <= TIGHT["external_work"], ("energy_residual", diff)  # W's noise
    return worst


@pytest.mark.parametrize(
    "sig", [signal.SIGINT, pytest.param(signal.SIGTERM, marks=pytest.mark.slow)],
    ids=["SIGINT", "SIGTERM"],
)
def test_interrupted_run_keeps_a_prefix_and_resumes_identically(tmp_path, reference, sig):
    header, ref = reference
    out = tmp_path / "run"
    code, _stdout, err = _interrupt_after(["--out", str(out)], 9, sig)
    assert code == 130, err  # interrupted (cdbbm_fx.run.status)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    got_header, rows = _rows(out / "history.csv")
    assert got_header == header
    assert len(rows) >= 9 and summary["steps"] == len(rows)
    _assert_same_curve(rows, ref, prefix=True)  # the uninterrupted run's first rows
    assert (out / "checkpoint.rank0.npz").is_file()

    proc = subprocess.run(_cmd("--resume", str(out), "--quiet"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed"
    assert summary["resumed_from_step"] in range(4, len(rows) + 1, 4)
    _, resumed = _rows(out / "history.csv")
    assert [r["step"] for r in resumed] == list(range(1, 31))
    _assert_same_curve(resumed, ref)


def test_a_killed_run_leaves_readable_files_and_resumes(tmp_path, reference):
    """SIGKILL stands for a crash: nothing is cleaned up, yet every file parses."""
    _, ref = reference
    out = tmp_path / "run"
    code, _, _ = _interrupt_after(["--out", str(out)], 10, signal.SIGKILL)
    assert code == -signal.SIGKILL
    summary = json.loads((out / "summary.json").read_text())  # valid JSON (atomic writes)
    assert summary["status"] == "running"
    _, rows = _rows(out / "history.csv")  # every row complete: all columns parse
    _assert_same_curve(rows, ref, prefix=True)
    proc = subprocess.run(_cmd("--resume", str(out), "--quiet"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    _, resumed = _rows(out / "history.csv")
    _assert_same_curve(resumed, ref)


def test_a_failed_run_leaves_readable_files_and_names_the_step(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run(_cmd("--out", str(out), "--quiet", "--set", "solver.max_iterations=2",
                               "--set", "solver.max_cuts=1"),
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 3  # cdbbm_fx.run.status: failed
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    assert summary["failure"]["step"] == 4 and summary["failure"]["check"] == "convergence"
    assert summary["failure"]["message"].startswith("step 4 (t = 175 ms): the newton "
                                                    "iteration did not converge")
    _, rows = _rows(out / "history.csv")
    assert len(rows) == summary["steps"] == 3


@pytest.mark.slow
@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--set", "cohesive.sigma_c=60"], "cohesive.sigma_c = 60.0 differs from the "
         "checkpointed run's 70.0; resume with the same scene"),
        (["--method", "fem"], "method = 'fem' differs from the checkpointed run's 'cdbbm'"),
        (["--out", "elsewhere"], "writes into that folder: drop --out"),
    ],
)
def test_resume_refuses_another_scene(tmp_path, reference, extra, message):
    out = tmp_path / "run"
    code, _, _ = _interrupt_after(["--out", str(out)], 5, signal.SIGINT)
    assert code == 130
    proc = subprocess.run(_cmd("--resume", str(out), "--quiet", *extra), capture_output=True,
                          text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr


@pytest.mark.slow
def test_resume_needs_a_checkpoint_and_an_unfinished_run(tmp_path, reference):
    empty = tmp_path / "empty"
    empty.mkdir()
    proc = subprocess.run(_cmd("--resume", str(empty)), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 2 and "no checkpoint for rank 0 of 1" in proc.stderr
    done = tmp_path / "done"
    subprocess.run(_cmd("--out", str(done), "--quiet"), check=True, capture_output=True,
                   timeout=300)
    proc = subprocess.run(_cmd("--resume", str(done)), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 2 and "that run completed; nothing to resume" in proc.stderr


def _history(result):
    return np.array([[r[c] for c in sorted(r)] for r in result.history])


def test_dynamic_cantilever_resumes_velocities_identically(tmp_path):
    """The DDA stepper checkpoints a, v and W: a run resumed from step 20 of 23 gives the
    uninterrupted run's rows (Python API)."""
    over = {"mesh.dx": 1.0, "mesh.dy": 0.5, "effects.inertia": True, "solver.dt": 0.05,
            "solver.t_end": 1.15, "loading.ramp_time": 0.5, "output.checkpoint_every": 10}
    scene = create_scene("cantilever", over)
    full = CDBBMModel(scene).run(tmp_path / "full")
    assert full.summary["status"] == "completed" and len(full.history) == 23
    assert full.summary["checkpoint"] == {"step": 20, "every": 10}
    part = tmp_path / "part"
    shutil.copytree(tmp_path / "full", part)
    status = json.loads((part / "summary.json").read_text())
    (part / "summary.json").write_text(json.dumps({**status, "status": "interrupted"}))
    resumed = CDBBMModel(scene).run(str(part), resume=True)  # a str folder works too
    assert resumed.summary["resumed_from_step"] == 20
    assert len(resumed.history) == 23
    a, b = _history(full), _history(resumed)
    assert np.max(np.abs(a - b) / np.maximum(np.abs(a), 1e-300)) <= 1e-8
    assert any(r["kinetic_energy"] > 0 for r in full.history[20:])
    _, rows = _rows(part / "history.csv")
    assert [r["step"] for r in rows] == list(range(1, 24))


def test_fem_run_interrupted_keeps_its_rows_and_resumes_identically(tmp_path):
    """The FE reference goes through the same run driver: SIGINT leaves status
    "interrupted" and the rows so far; ``--resume`` completes it as the uninterrupted run."""
    # 240 nominal steps (~180 taken, ~3 s of stepping after the signal at step 12)
    fem = ["--method", "fem", "--set", "fem.steps=240"]
    ref = tmp_path / "ref"
    subprocess.run(_cmd(*fem, "--out", str(ref), "--quiet"), check=True, capture_output=True,
                   timeout=300)
    _, want = _rows(ref / "history.csv")
    out = tmp_path / "run"
    code, _, err = _interrupt_after([*fem, "--out", str(out)], 12, signal.SIGINT)
    summary = json.loads((out / "summary.json").read_text())
    # a run launched from a background shell inherits SIGINT ignored: the driver installs
    # its own handler
    assert summary["status"] != "completed", "the FE run ignored SIGINT"
    assert code == 130, err
    assert summary["status"] == "interrupted"
    _, rows = _rows(out / "history.csv")
    assert 12 <= len(rows) == summary["steps"] < len(want)
    for got, exp in zip(rows, want, strict=False):
        assert got["step"] == exp["step"]
        for c in ("delta", "load", "crack_length"):
            assert abs(got[c] - exp[c]) <= 1e-12 * max(abs(exp[c]), 1e-12), (c, got, exp)
    assert summary["checkpoint"]["step"] == 12 - 12 % 4
    proc = subprocess.run(_cmd(*fem, "--resume", str(out), "--quiet"), capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    _, resumed = _rows(out / "history.csv")
    assert len(resumed) == len(want)
    for got, exp in zip(resumed, want, strict=True):
        assert got["step"] == exp["step"]
        for c in ("delta", "load", "crack_length", "dissipated_energy", "external_work"):
            assert abs(got[c] - exp[c]) <= 1e-12 * max(abs(exp[c]), 1e-12), (c, got, exp)
