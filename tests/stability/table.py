# SPDX-License-Identifier: MIT
"""Print the stability table (case × method) from the records of ``make stability``.

Usage: ``python tests/stability/table.py RECORDS.jsonl [TABLE.md]``. Each record is one
run of :mod:`tests.stability.test_stability` (written there when ``$STABILITY_REPORT`` is
set). Columns: result (pass, FAIL, skip, or *diagnosed*: a known instability that stops
with a diagnosis), max penetration (contact cases only), the largest energy residual
``|W − U − D| / W`` (dynamic beams: the smallest damped fraction ``(W − U − K) / W``), the
residual over its trapezoidal bound, step cuts, steps and wall time.
"""

import json
import sys
from pathlib import Path


def _fmt(value, spec):
    return "—" if value is None else format(value, spec)


def table(records):
    head = ("case", "method", "result", "max penetration [mm]", "energy residual",
            "residual / bound", "step cuts", "steps", "wall time [s]", "detail")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in records:
        f = r.get("figures", {})
        detail = (r.get("detail") or "").replace("|", "/").replace("\n", " ")
        lines.append("| " + " | ".join([
            r["case"], r["method"], r.get("result", "error"),
            _fmt(f.get("max_penetration"), ".3g"),
            _fmt(f.get("energy_residual"), ".2e"),
            _fmt(f.get("energy_bound_ratio"), ".2f"),
            _fmt(f.get("step_cuts"), "d"), _fmt(f.get("steps"), "d"),
            _fmt(r.get("wall_time_s"), ".1f"), detail[:140],
        ]) + " |")
    counts = {}
    for r in records:
        counts[r.get("result", "error")] = counts.get(r.get("result", "error"), 0) + 1
    lines.append("")
    lines.append("totals: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return "\n".join(lines)


def main(argv):
    path = Path(argv[1])
    records = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    text = table(records)
    print(text)
    if len(argv) > 2:
        Path(argv[2]).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
