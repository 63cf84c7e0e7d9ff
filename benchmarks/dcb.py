# SPDX-License-Identifier: MIT
"""Benchmark: the default DCB (2400 sub-blocks, 150 steps) — wall time and its split.

Prints figures; it asserts nothing (speed targets live here, not in unit tests).
Run: ``make benchmark`` or ``.venv/bin/python benchmarks/dcb.py [--set KEY=VALUE ...]``.
"""

import argparse
import json
import platform
import time

import cdbbm_fx  # noqa: F401  (imports the dolfinx wheel before petsc4py)
from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    scene = create_scene("dcb", args.overrides)
    t0 = time.perf_counter()
    model = CDBBMModel(scene)
    t_setup = time.perf_counter() - t0
    cpu0 = time.process_time()
    result = model.run(None)
    cpu = time.process_time() - cpu0
    s = result.summary
    t = s["timings_s"]
    groups = {
        "setup (mesh, terms, JIT)": t_setup,
        "assembly (all terms)": sum(v for k, v in t.items() if k.startswith("assemble:")),
        "factorizations (LU)": t.get("factorize", 0.0),
        "solves (LU + Woodbury; GMRES under MPI)": t.get("solve", 0.0),
        "spring updates (law, residual)": t.get("update:cohesive", 0.0),
    }
    print(f"machine: {platform.processor() or platform.machine()}, python "
          f"{platform.python_version()}")
    print(f"DCB: {s['sub_blocks']} sub-blocks, {s['steps']} steps, status {s['status']}")
    print(f"wall time {s['wall_time_s']:.2f} s (goal of issue #3: < 10 s on 2 cores); CPU time "
          f"of the run {cpu:.2f} s (the wall time exceeds it when other jobs share the cores)")
    for name, value in groups.items():
        print(f"  {name:<40} {value:8.2f} s")
    print(f"  nonlinear iterations {s['nonlinear_iterations']}, secant fallbacks "
          f"{s['secant_fallbacks']} (Newton polishes {s.get('newton_polishes', 0)}), step cuts "
          f"{s['step_cuts']}")
    print(f"  factorizations {s['factorizations']}, linear solves {s['linear_solves']}, "
          f"GMRES iterations {s['krylov_iterations']}")
    other = s["wall_time_s"] - sum(groups.values())
    print(f"  {'other (energies, history, Python)':<40} {other:8.2f} s")
    print(json.dumps({"wall_time_s": s["wall_time_s"], "cpu_time_s": cpu, **groups}))


if __name__ == "__main__":
    main()
