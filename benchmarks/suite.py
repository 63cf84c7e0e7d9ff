# SPDX-License-Identifier: MIT
"""Benchmark suite of issue #14: each case's process time, its ratio to the yardstick, the split.

Every case runs as its own process (``cdbbm run CASE --quiet``, as a user runs it: imports,
JIT and output included), one after the other. The yardstick
(:mod:`benchmarks.yardstick`) is measured before and after each case and the smaller of
the two is the case's unit: the machines are shared, and only a ratio measured in the
same minute compares runs.

Cases (``--cases``): ``dcb`` (default DCB, 2400 sub-blocks, 150 steps), ``mmb`` (default
MMB, contact on), ``enf`` (default ENF, contact on; not in the default list),
``mmb-fine`` (the MMB of ``benchmarks/mmb.py``: coupled law, σc = τc = 220 MPa,
dx = 0.125 mm; only with ``--fine``), each with the CDBBM and the FE reference
(``--methods``). Printed per run:

- process time: CPU (user + system, all ranks) and wall of the whole process [s];
- the ratios wall / yardstick (the issue's measure) and CPU / yardstick;
- the split of the run's wall time by the run's own timers (``summary.json``):
  assembly, factorization, solves, law (spring updates), other (the rest of the process:
  imports, mesh, energies, output). The FE reference times its factorizations apart from
  its solves on every path and counts them (``factorizations`` in its summary).

The solve paths the cases take (measured in issue #14): a serial CDBBM crack run is
condensed onto the springs that can change (``cdbbm_fx.solve.condensed``: one
factorization, a Woodbury solve in the springs' space per iteration); with contact (the
MMB, the ENF) the closed crack-face contacts join that solve as springs on six
unit-force columns per sub-block they join (``cdbbm_fx.solve.condensed_contact``). Under
MPI the DCB is condensed too, while a run with contact takes GMRES preconditioned by an
old LU, refactorized when GMRES needs more than 12 iterations. The serial FE reference is
condensed the same way (``reference_fem.condensed``: a reference operator factorized once
per reference, 1–7 in these cases, the Newton iterations on coefficients over the
solutions of the load pattern and of the pairs that left their reference block; issue
#14 measured ``mmb-fine`` at 11.5 s process CPU, 198 steps and 2 factorizations, against
193 s on the Woodbury path on u that ``reference_fem.algebra.CONDENSED = False`` keeps);
under MPI it factorizes every Newton iteration.

Two ranks (``--np 2``) against one, measured in session 10 on the idle 2-core machine, the
DCB at dx = 0.125, dy = 0.05 mm (9600 sub-blocks, 300 steps; issue #14 asks ≥ 1.6×):

- CDBBM: 10.9 s wall serial, 11.7 s on 2 ranks (0.93×; 168 s and 909 s when the issue
  was filed). Not reached. What bounds it: the condensed path's cost per Newton
  iteration is fixed, not the mesh's: 2107 iterations of ≈ 5 ms, the law on the springs
  that changed (7.4 s serial, 9.2 s the slower rank on 2: NumPy calls on short arrays,
  whose number does not fall with the springs per rank) and the Woodbury solve in the
  springs' space (4.8 s, 5.7 s: replicated on every rank, plus its collectives). Only the
  mesh-sized work divides among ranks, and it is about 1 s here.
- FE: 6.5 s serial, 73 s on 2 ranks (284 distributed MUMPS factorizations, one per
  Newton iteration; the condensed path is serial). GMRES on an old LU instead (the
  CDBBM's parallel path, tried) took 110 s: 103 factorizations, and 81 s in the Krylov
  iterations' distributed triangular solves. A condensed FE path under MPI is what would
  change this.

It asserts nothing (speed targets live here, not in unit tests). Run: ``make benchmark``
or ``.venv/bin/python benchmarks/suite.py [--fine] [--np 2] [--cases dcb,mmb]
[--methods cdbbm,fem] [--set KEY=VALUE ...] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from yardstick import yardstick

ROOT = Path(__file__).resolve().parent.parent
CASES: dict[str, tuple[str, list[str], list[str]]] = {
    # name: (built-in case, --set for both methods, extra --set for the FE reference)
    "dcb": ("dcb", [], []),
    "mmb": ("mmb", [], []),
    "enf": ("enf", [], []),
    "mmb-fine": ("mmb", ["cohesive.mixed_mode=coupled", "cohesive.sigma_c=220",
                         "cohesive.tau_c=220", "mesh.dx=0.125"], ["mesh.dy=0.05"]),
}
#: The run's timers that make each part of the split, by method.
SPLIT = {
    "cdbbm": {
        "assembly": ("assemble:", "setup:matrix", "rhs:"),
        "factorization": ("factorize",),
        "solves": ("solve", "condense"),
        "law": ("update:cohesive", "update:contact"),
    },
    "fem": {
        "assembly": ("assemble", "residual"),
        "factorization": ("factorize",),
        "solves": ("solve",),
        "law": ("springs",),
    },
}


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _split(method: str, timings: dict[str, float], wall: float) -> dict[str, float]:
    parts: dict[str, float] = {}
    for name, keys in SPLIT[method].items():
        parts[name] = sum(v for k, v in timings.items()
                          if any(k == p or (p.endswith(":") and k.startswith(p)) for p in keys))
    parts["other"] = wall - sum(parts.values())
    return parts


def run_case(name: str, method: str, overrides: list[str], ranks: int,
             out: Path) -> dict[str, object]:
    """Run one case as a process; its times, yardstick and split."""
    case, common, fem_only = CASES[name]
    sets = common + (fem_only if method == "fem" else []) + overrides
    cmd = [sys.executable, "-m", "cdbbm_fx.cli", "run", case, "--method", method,
           "--out", str(out), "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    if ranks > 1:
        mpiexec = shutil.which("mpiexec", path=str(Path(sys.executable).parent)) or "mpiexec"
        cmd = [mpiexec, "-n", str(ranks), *cmd]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT), env.get("PYTHONPATH")]))
    y0 = yardstick()
    cpu0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=ROOT)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    y1 = yardstick()
    row: dict[str, object] = {"case": name, "method": method, "ranks": ranks, "sets": sets,
                              "wall_s": wall, "cpu_s": cpu, "yardstick_s": min(y0, y1),
                              "yardstick_before_after_s": [y0, y1]}
    if proc.returncode != 0:
        row["status"] = f"failed ({proc.returncode}): {proc.stderr.strip()[-400:]}"
        return row
    summary = json.loads((out / "summary.json").read_text())
    row.update(status=summary["status"], steps=summary["steps"],
               cells=summary.get("sub_blocks", summary.get("cells")),
               run_wall_s=summary["wall_time_s"],
               split_s=_split(method, summary["timings_s"], wall))
    for key in ("nonlinear_iterations", "newton_iterations", "factorizations",
                "linear_solves", "krylov_iterations"):
        if key in summary:
            row[key] = summary[key]
    return row


def _print(row: dict[str, object]) -> None:
    y = float(row["yardstick_s"])  # type: ignore[arg-type]
    head = (f"{row['case']:<9} {row['method']:<5} {row['ranks']} rank(s)")
    if not str(row.get("status", "")).startswith(("completed", "stopped")):
        print(f"{head}: {row.get('status')}")
        return
    wall, cpu = float(row["wall_s"]), float(row["cpu_s"])  # type: ignore[arg-type]
    print(f"{head}: {row['cells']} cells, {row['steps']} steps, {row['status']}; "
          f"process wall {wall:.2f} s, CPU {cpu:.2f} s; yardstick {y:.3f} s -> "
          f"{wall / y:.1f}x wall, {cpu / y:.1f}x CPU")
    split = row["split_s"]
    assert isinstance(split, dict)
    print("    split [s]: " + ", ".join(f"{k} {v:.2f}" for k, v in split.items()))
    counts = {k: row[k] for k in ("nonlinear_iterations", "newton_iterations",
                                  "factorizations", "linear_solves", "krylov_iterations")
              if k in row}
    if counts:
        print("    " + ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in counts.items()))


def main() -> None:
    sys.stdout.reconfigure(line_buffering=True)  # type: ignore[union-attr]  # lines as they come
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", default="dcb,mmb",
                        help="comma-separated: " + ", ".join(CASES) + " (default dcb,mmb)")
    parser.add_argument("--fine", action="store_true", help="add mmb-fine (long)")
    parser.add_argument("--methods", default="cdbbm,fem", help="cdbbm, fem or both")
    parser.add_argument("--np", type=int, default=1, help="MPI ranks of every run")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--json", help="also write the rows to this file")
    args = parser.parse_args()
    cases = [c for c in args.cases.split(",") if c]
    if args.fine and "mmb-fine" not in cases:
        cases.append("mmb-fine")
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        parser.error(f"unknown case(s) {unknown}; known: {list(CASES)}")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}; load average "
          f"{os.getloadavg()[0]:.1f} (other jobs inflate wall times and the yardstick)")
    rows = []
    with tempfile.TemporaryDirectory(prefix="cdbbm-bench-") as tmp:
        for case in cases:
            for method in [m for m in args.methods.split(",") if m]:
                row = run_case(case, method, args.overrides, args.np,
                               Path(tmp) / f"{case}-{method}")
                _print(row)
                rows.append(row)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
