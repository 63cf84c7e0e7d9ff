# SPDX-License-Identifier: MIT
"""cdbbm compare end to end: both methods, the same numbers as runs by hand, reuse."""

import json
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.usefixtures("serial_only")

#: Two coarse levels of the DCB (a few seconds each).
SWEEP = "mesh.dx,mesh.dy=1.0,0.5;0.5,0.25"
COMMON = ["--set", "loading.steps=40", "--set", "fem.steps=40"]


def _cdbbm(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "cdbbm_fx.cli", *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare") / "dcb"
    proc = _cdbbm("compare", "dcb", "--sweep", SWEEP, *COMMON, "--jobs", "2", "--out",
                  str(out))
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_writes_the_table_curves_pareto_plot_and_json(study):
    out, proc = study
    for name in ("compare.md", "compare.html", "compare.json", "curves.png",
                 "accuracy_cost.png"):
        assert (out / name).stat().st_size > 0, name
    data = json.loads((out / "compare.json").read_text())
    assert data["reference"] == "analytical curves of the report"
    assert set(data["methods_summary"]) == {"cdbbm", "fem"}
    for summary in data["methods_summary"].values():
        assert len(summary["rows"]) == 2 and summary["pareto"]
        assert set(summary["time_to_reach"]) == {"0.05", "0.02", "0.01"}
    assert all(r["cdbbm_fem_distance"] is not None
               for r in data["methods_summary"]["cdbbm"]["rows"])
    assert proc.stdout.count(" completed ") == 4  # a progress line per finished run


def test_its_numbers_are_those_of_the_same_runs_by_hand(study, tmp_path):
    out, _ = study
    data = json.loads((out / "compare.json").read_text())
    for method in ("cdbbm", "fem"):
        row = data["methods_summary"][method]["rows"][0]  # dx = 1.0, dy = 0.5
        hand = tmp_path / method
        proc = _cdbbm("run", "dcb", "--method", method, "--set", "mesh.dx=1.0", "--set",
                      "mesh.dy=0.5", *COMMON, "--quiet", "--out", str(hand))
        assert proc.returncode == 0, proc.stderr
        summary = json.loads((hand / "summary.json").read_text())
        assert (row["steps"], row["cells"]) == (summary["steps"], summary["cells"])
        assert row["peak_load"] == summary["peak_load"]
        study_rows = np.loadtxt(f"{row['folder']}/history.csv", delimiter=",", skiprows=1)
        hand_rows = np.loadtxt(hand / "history.csv", delimiter=",", skiprows=1)
        np.testing.assert_array_equal(study_rows[:, :4], hand_rows[:, :4])


def test_a_second_run_reuses_every_completed_run(study):
    out, _ = study
    proc = _cdbbm("compare", "dcb", "--sweep", SWEEP, *COMMON, "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.count(" reused ") == 4
    data = json.loads((out / "compare.json").read_text())
    assert all(r["reused"] for s in data["methods_summary"].values() for r in s["rows"])


gmsh = pytest.importorskip("gmsh")


def _write_dcb_msh(path, *, a0=9.0, length=30.0, h=1.0, nx=30, ny=1):
    """A DCB of two arms meshed by gmsh, the crack plane tagged: pre-crack and ligament."""
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("dcb")
        occ = gmsh.model.occ
        parts = [occ.addRectangle(x, y, 0.0, w, h)  # four rectangles: four corners each
                 for x, w in ((0.0, a0), (a0, length - a0)) for y in (-h, 0.0)]
        occ.fragment([(2, parts[0])], [(2, p) for p in parts[1:]])
        occ.synchronize()
        crack, ligament = [], []
        for dim, tag in gmsh.model.getEntities(1):
            x0, y0, _, x1, y1, _ = gmsh.model.getBoundingBox(dim, tag)  # padded by 1e-7
            if abs(y0) < 1e-6 and abs(y1) < 1e-6:
                (crack if x1 <= a0 + 1e-6 else ligament).append(tag)
            horizontal = abs(y1 - y0) < 1e-6
            n = max(1, round((x1 - x0) / length * nx)) if horizontal else ny
            gmsh.model.mesh.setTransfiniteCurve(tag, n + 1)
        for _, s in gmsh.model.getEntities(2):
            gmsh.model.mesh.setTransfiniteSurface(s)
            gmsh.model.mesh.setRecombine(2, s)
        gmsh.model.addPhysicalGroup(1, crack, 21, name="precrack")
        gmsh.model.addPhysicalGroup(1, ligament, 22, name="ligament")
        gmsh.model.addPhysicalGroup(2, [s for _, s in gmsh.model.getEntities(2)], 1)
        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


def test_a_user_scene_with_a_gmsh_mesh_against_its_finest_run(tmp_path):
    _write_dcb_msh(tmp_path / "dcb.msh")
    scene = tmp_path / "dcb.toml"
    scene.write_text('case = "dcb"\n[mesh]\ntype = "file"\nfile = "dcb.msh"\ndy = 1.0\n'
                     "[regions]\nprecrack = 21\nfracture_facets = 22\n"
                     "[loading]\nmax_delta = 1.0\n")
    out = tmp_path / "study"
    proc = _cdbbm("compare", str(scene), "--method", "cdbbm", "--sweep",
                  "loading.steps=10,20,40", "--reference", "finest", "--out", str(out),
                  cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "compare.json").read_text())
    assert data["reference"] == "the finest cdbbm run (steps=40)"
    rows = data["methods_summary"]["cdbbm"]["rows"]
    assert [r["status"] for r in rows] == ["completed"] * 3, [r.get("reason") for r in rows]
    assert rows[2]["error"] == 0.0  # the reference itself
    assert rows[0]["error"] > 0.0
    assert rows[0]["cells"] == 60  # the file's mesh: 30 columns, one row per arm


def test_a_failed_run_is_a_result_with_its_reason(tmp_path):
    """The secant iteration alone cannot pass this coarse DCB's crack jump at step 11 (40
    iterations, 8 halvings); Newton with the trace can. The failed run is a row like the
    others, with its status and reason, and the study completes."""
    out = tmp_path / "study"
    proc = _cdbbm("compare", "dcb", "--method", "cdbbm", "--sweep",
                  "solver.nonlinear=secant,newton", "--set", "mesh.dx=1.0", "--set",
                  "mesh.dy=0.5", "--set", "loading.steps=10", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((out / "compare.json").read_text())["methods_summary"]["cdbbm"]["rows"]
    assert [r["status"] for r in rows] == ["failed", "completed"]
    assert "did not converge" in rows[0]["reason"] and rows[1]["reason"] is None
    assert "failed (step " in (out / "compare.md").read_text()


def test_an_interrupted_study_continues_where_it_stopped(tmp_path):
    """SIGINT after the first finished run: the rerun reuses it and makes the rest."""
    import signal

    out = tmp_path / "study"
    # the second run is long (2000 steps, a few seconds) so that the interrupt lands in it
    # even on a loaded machine, where the short runs and the plots could finish before
    # this test reads the first progress line
    args = [sys.executable, "-m", "cdbbm_fx.cli", "compare", "dcb", "--method", "cdbbm",
            "--sweep", "loading.steps=20,2000,40", "--set", "mesh.dx=1.0", "--set",
            "mesh.dy=0.5", "--jobs", "1", "--out", str(out)]
    # SIGINT's default action in the child even when pytest itself runs with SIGINT
    # ignored (a background job of a non-interactive shell), which Python would inherit
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    for line in proc.stdout:
        if " completed " in line:
            proc.send_signal(signal.SIGINT)
            break
    proc.communicate(timeout=300)
    assert proc.returncode != 0 and not (out / "compare.json").exists()
    again = subprocess.run(args, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    lines = [line for line in again.stdout.splitlines() if "/3]" in line]
    reused = sum(" reused " in line for line in lines)
    assert len(lines) == 3 and 1 <= reused < 3  # the finished ones reused, the rest made
    rows = json.loads((out / "compare.json").read_text())["methods_summary"]["cdbbm"]["rows"]
    assert [r["status"] for r in rows] == ["completed"] * 3, [r.get("reason") for r in rows]
