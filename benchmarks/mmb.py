# SPDX-License-Identifier: MIT
"""Benchmark: the MMB against the quadratic-criterion beam theory, and what it costs.

Issue #4's MMB figure (the peak and the propagation branch within 8 %) needs a short
process zone and a law that does not drop loaded springs (docs/contact.md). The default
here is the measured case: the coupled law, σc = τc = 220 MPa, dx = 0.125 mm, 300 steps
(754 s wall, 701 s CPU measured, the other core busy; 19–25 s CPU since issue #14's
condensed contact path, against 952–997 s CPU before it, measured the same day on a
loaded machine; the FE reference 11.5 s CPU since its condensed path, 193 s on the
Woodbury path on u, 1085 s with an LU every iteration, loaded machine:
docs/reference_fem.md, Sec. 2).
Any ``--set`` is applied on top.
``--method fem`` runs the FE reference on the same scene (dy = 0.05 mm there: its
interface stiffness K0 = E/dy and its element rows follow dy; opening control follows
the pair failures), ``--method both`` runs the two one after the other.

Prints figures; it asserts nothing. Run: ``.venv/bin/python benchmarks/mmb.py
[--method cdbbm|fem|both] [--out DIR] [--set KEY=VALUE ...]``.
"""

import argparse
import time

import cdbbm_fx  # noqa: F401  (imports the dolfinx wheel before petsc4py)
from cdbbm_fx.model import CDBBMModel
from cdbbm_fx.scene import create_scene
from verification.branches import mmb_branch_errors

CASE = ["cohesive.mixed_mode=coupled", "cohesive.sigma_c=220", "cohesive.tau_c=220",
        "mesh.dx=0.125"]
#: The FE mesh rows: half the default dy with the halved dx (the refinement of
#: docs/reference_fem.md, Sec. 4.4).
FEM_CASE = ["mesh.dy=0.05"]


def _run(method: str, overrides: list[str], out: str | None) -> None:
    from mpi4py import MPI

    from reference_fem.model import FEMModel

    scene = create_scene("mmb", CASE + (FEM_CASE if method == "fem" else []) + overrides)
    folder = None if out is None else f"{out}/{method}"
    cpu0, t0 = time.process_time(), time.perf_counter()
    if method == "fem":
        result = FEMModel(scene, MPI.COMM_WORLD).run(folder, progress=True)
    else:
        result = CDBBMModel(scene).run(folder, progress=True)
    wall, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    s = result.summary
    print(f"MMB {method}: {s['sub_blocks']} cells, {s['steps']} steps, status "
          f"{s['status']}, wall {wall:.1f} s, CPU {cpu:.1f} s")
    if method == "fem":
        print(f"  Newton iterations {s['newton_iterations']}, arc-length steps "
              f"{s['arc_length_steps']} (opening control {s['opening_steps']}), cuts "
              f"{s['cuts']}, control {s['control']['used']}")
    else:
        print(f"  snap-backs traced {s.get('snap_back_traces', 0)}, secant fallbacks "
              f"{s['secant_fallbacks']}, nonlinear iterations {s['nonlinear_iterations']}, "
              f"largest penetration {s['contact']['max_penetration']:.2e} mm")
    for corrected in (False, True):
        e = mmb_branch_errors(scene, result.history, corrected=corrected)
        name = "corrected beam theory" if corrected else "beam theory (Eqs. 46-48)"
        if "load_at_delta" not in e:
            print(f"  vs {name}: no propagation branch to compare ({e})")
            continue
        lo, hi = e["load_at_delta"]
        print(f"  vs {name}: peak {100 * e['peak'][2]:+.1f} %, branch "
              f"{100 * lo:+.1f} ... {100 * hi:+.1f} % ({e['rows']} rows after the peak)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--method", choices=("cdbbm", "fem", "both"), default="cdbbm")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--out", default=None,
                        help="output folder (history as it goes, one subfolder per method)")
    args = parser.parse_args()
    for method in (("cdbbm", "fem") if args.method == "both" else (args.method,)):
        _run(method, args.overrides, args.out)


if __name__ == "__main__":
    main()
