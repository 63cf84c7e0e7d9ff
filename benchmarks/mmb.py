# SPDX-License-Identifier: MIT
"""Benchmark: the MMB against the quadratic-criterion beam theory, and what it costs.

Issue #4's MMB figure (the peak and the propagation branch within 8 %) needs a short
process zone and a law that does not drop loaded springs (docs/contact.md). The default
here is the measured case: the coupled law, σc = τc = 220 MPa, dx = 0.125 mm, 300 steps
(754 s wall, 701 s CPU measured, the other core busy). Any ``--set`` is applied on top.

Prints figures; it asserts nothing. Run:
``.venv/bin/python benchmarks/mmb.py [--out DIR] [--set KEY=VALUE ...]``.
"""

import argparse
import time

import cdbbm_fx  # noqa: F401  (imports the dolfinx wheel before petsc4py)
from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene
from reference_fem.compare import mmb_branch_errors

CASE = ["cohesive.mixed_mode=coupled", "cohesive.sigma_c=220", "cohesive.tau_c=220",
        "mesh.dx=0.125"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--out", default=None, help="output folder (history as it goes)")
    args = parser.parse_args()
    scene = create_scene("mmb", CASE + args.overrides)
    cpu0, t0 = time.process_time(), time.perf_counter()
    result = CDBBMModel(scene).run(args.out, progress=True)
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    s = result.summary
    print(f"MMB: {s['sub_blocks']} sub-blocks, {s['steps']} steps, status {s['status']}, "
          f"wall {wall:.1f} s, CPU {cpu:.1f} s")
    print(f"  snap-backs traced {s.get('snap_back_traces', 0)}, secant fallbacks "
          f"{s['secant_fallbacks']}, nonlinear iterations {s['nonlinear_iterations']}, "
          f"largest penetration {s['contact']['max_penetration']:.2e} mm")
    for corrected in (False, True):
        e = mmb_branch_errors(scene, result.history, corrected=corrected)
        name = "corrected beam theory" if corrected else "beam theory (Eqs. 46-48)"
        lo, hi = e["load_at_delta"]
        print(f"  vs {name}: peak {100 * e['peak'][2]:+.1f} %, branch "
              f"{100 * lo:+.1f} ... {100 * hi:+.1f} % ({e['rows']} rows after the peak)")


if __name__ == "__main__":
    main()
