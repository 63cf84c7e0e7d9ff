# SPDX-License-Identifier: MIT
"""The two methods' MMB-BK runs of :mod:`tools.mmb_bk_run` against each other.

``python tools/mmb_bk_methods.py ROOT PROFILE BETA [TAG]``: the peak of the CDBBM over the
FE's and their curve distance (:func:`verification.metrics.curve_distance`, the CDBBM's
curve against the FE's) from ``ROOT/PROFILE-{cdbbm,fem}-BETA[TAG]/history.csv``.
"""

import csv
import json
import sys
from pathlib import Path

import numpy as np

from verification.metrics import Curve, curve_distance


def _curve(folder: Path) -> Curve:
    with open(folder / "history.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    delta = np.array([float(r["delta"]) for r in rows])
    load = np.array([float(r["load"]) for r in rows])
    keep = np.concatenate([[True], np.diff(np.maximum.accumulate(delta)) > 0.0])
    return Curve(np.concatenate([[0.0], delta[keep]]), np.concatenate([[0.0], load[keep]]))


def main() -> None:
    root, prof, beta = Path(sys.argv[1]), sys.argv[2], float(sys.argv[3])
    tag = sys.argv[4] if len(sys.argv) > 4 else ""
    c, f = (_curve(root / f"{prof}-{m}-{beta:g}{tag}") for m in ("cdbbm", "fem"))
    print(json.dumps({"beta": beta, "peaks_apart": float(c.load.max() / f.load.max() - 1.0),
                      "curve_distance": curve_distance(c, f)}))


if __name__ == "__main__":
    main()
