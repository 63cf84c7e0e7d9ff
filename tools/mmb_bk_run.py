# SPDX-License-Identifier: MIT
"""Run the laminate MMB-BK at one mode ratio and method; print and keep the comparison.

``python tools/mmb_bk_run.py METHOD BETA quick|full [JSON-OVERRIDES] [TAG] [OUTROOT]``:
the profile of :data:`verification.mmb_bk.QUICK` / ``FULL`` at the lever of β, the
corrected-BK-theory errors (:func:`verification.mmb_bk.compare_mmb_bk`), the run's energy
per crack area (:func:`verification.mmb_bk.dissipated_toughness`, W − U and booked) and
the CPU seconds, written to ``OUTROOT/PROFILE-METHOD-BETA[TAG]/cmp.json``.
"""

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from cdbbm_fx.scene import create_scene
from verification.mmb_bk import FULL, QUICK, compare_mmb_bk, dissipated_toughness, ratio_overrides


def main() -> None:
    method, beta, prof = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    res = dict((FULL if prof == "full" else QUICK)[method])
    res.update(json.loads(sys.argv[4]) if len(sys.argv) > 4 else {})
    tag = sys.argv[5] if len(sys.argv) > 5 else ""
    root = Path(sys.argv[6]) if len(sys.argv) > 6 else Path("mmbbk")
    over = ratio_overrides(beta)
    scene = create_scene("mmb", {**over, **res})
    c0 = time.process_time()  # with the model's setup
    model: Any
    if method == "cdbbm":
        from cdbbm_fx.model import CDBBMModel

        model = CDBBMModel(scene)
    else:
        from reference_fem.model import FEMModel

        model = FEMModel(scene)
    out = root / f"{prof}-{method}-{beta:g}{tag}"
    r = model.run(out)
    cpu = time.process_time() - c0
    keys = ("delta", "load", "crack_length", "external_work", "elastic_energy",
            "dissipated_energy")
    h = {k: np.array([row[k] for row in r.history]) for k in keys}
    cmp = compare_mmb_bk(h["delta"], h["load"], over)
    try:
        g = dissipated_toughness(h["crack_length"], h["external_work"] - h["elastic_energy"],
                                 over)
        gb = dissipated_toughness(h["crack_length"], h["dissipated_energy"], over)
    except ValueError:
        g = gb = (float("nan"), float("nan"))
    rec = dict(method=method, beta=beta, prof=prof, mode_mix=scene.cohesive.mode_mix,
               status=r.summary["status"], cpu=cpu, steps=len(r.history), **cmp,
               G_run_W_minus_U=g[0], G_bk=g[1], G_booked=gb[0])
    print(json.dumps(rec))
    (out / "cmp.json").write_text(json.dumps(rec, indent=1))


if __name__ == "__main__":
    main()
