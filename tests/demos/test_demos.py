# SPDX-License-Identifier: MIT
"""The demos run as scripts, serially and on two ranks (dolfinx python/demo/test.py)."""

import subprocess
import sys
from pathlib import Path

import pytest

DEMOS = Path(__file__).resolve().parents[2] / "demos"
MPIEXEC = Path(sys.executable).with_name("mpiexec")


@pytest.mark.parametrize(("name", "marker"), [("cantilever.py", "||v||_2"),
                                              ("dcb.py", "final load P"),
                                              ("enf.py", "final crack length"),
                                              ("mmb.py", "final crack length")])
def test_demo_serial(name, marker, tmp_path, serial_only):
    proc = subprocess.run([sys.executable, str(DEMOS / name)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert marker in proc.stdout


@pytest.mark.parametrize("name", ["cantilever.py"])
def test_demo_parallel_gives_the_serial_norm(name, tmp_path, serial_only):
    if not MPIEXEC.exists():
        pytest.skip("no mpiexec next to the interpreter")
    runs = []
    for cmd in ([sys.executable], [str(MPIEXEC), "-n", "2", sys.executable]):
        proc = subprocess.run([*cmd, str(DEMOS / name)], cwd=tmp_path, capture_output=True,
                              text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        line = next(x for x in proc.stdout.splitlines() if x.startswith("||v||_2"))
        runs.append(float(line.split("=")[1]))
    assert abs(runs[0] - runs[1]) <= 1e-8 * abs(runs[0]), runs
