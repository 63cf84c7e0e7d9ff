# SPDX-License-Identifier: MIT
"""Checks of every accepted step: a run that goes wrong stops with a diagnosis (issue #7).

:class:`StepGuard` runs after each accepted step of a stepped run and raises
:class:`StabilityError` naming the step, the check and what it found, instead of letting a
wrong curve through:

- *finite*: every history value is finite;
- *damage never decreases* and the histories κ_n, κ_s never decrease (per spring);
- *no spring heals*: a failed spring stays failed;
- *energy balance* (quasi-static fracture runs): ``|W − U − D| ≤ 2 B_n + 1e-6 W`` with
  ``B_n = Σ_k ½ |ΔP_k| |Δδ_k|``, the trapezoidal rule's error bound for the external work
  ``W = ∫ P dδ`` over steps where P is monotone. The factor 2 leaves room for steps in which
  P is not monotone (a spring failing inside a step); the stability suite asserts the
  bound itself (factor 1). Measured on the coarse DCB: residual ≈ 0.66 B_n.

The checks are vectorised over the springs and cost nothing next to a solve.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = ["ENERGY_MARGIN", "StabilityError", "StepGuard"]

#: Factor on the trapezoidal error bound of the energy check (see the module docstring).
ENERGY_MARGIN = 2.0


class StabilityError(RuntimeError):
    """An accepted step failed a check; the message names the step and the check."""


class StepGuard:
    """Per-step checks of a run.

    Args:
        cohesive: The cohesive term (its committed ``state`` and ``damage``), or None.
        comm: MPI communicator (the checks are collective).
        energy: Check the energy balance from the history columns ``external_work``,
            ``elastic_energy``, ``dissipated_energy``, ``load`` and ``delta``.
    """

    def __init__(self, cohesive: Any, comm: Any, *, energy: bool) -> None:
        self.cohesive = cohesive
        self.comm = comm
        self.energy = energy
        self.bound = 0.0
        self.previous: tuple[float, float] = (0.0, 0.0)
        self.max_ratio = 0.0  # largest |W − U − D| / B_n seen
        self._last: dict[str, np.ndarray] | None = None

    def check(self, step: int, time: float, row: Mapping[str, float]) -> None:
        """Check accepted step ``step`` (collective); raise :class:`StabilityError`."""
        where = f"step {step} (t = {time:.6g} ms)"
        bad = [k for k, v in row.items() if not math.isfinite(float(v))]
        if bad:
            raise StabilityError(f"{where}: check 'finite' failed: {', '.join(bad)} not finite")
        if self.cohesive is not None:
            self._check_springs(where)
        if self.energy:
            self._check_energy(where, row)

    def _check_springs(self, where: str) -> None:
        st = self.cohesive.state
        now = {"damage": np.asarray(self.cohesive.damage, dtype=float),
               "kappa_normal": st.kappa_normal, "kappa_shear": st.kappa_shear,
               "failed": st.failed}
        last = self._last
        self._last = {k: np.array(v, copy=True) for k, v in now.items()}
        if last is None:
            return
        counts = np.array([
            np.count_nonzero(now["damage"] < last["damage"]),
            np.count_nonzero((now["kappa_normal"] < last["kappa_normal"])
                             | (now["kappa_shear"] < last["kappa_shear"])),
            np.count_nonzero(last["failed"] & ~now["failed"]),
        ])
        from ._mpi import allreduce_array

        total = allreduce_array(self.comm, counts)
        if total[2]:
            raise StabilityError(f"{where}: check 'no spring heals' failed: {int(total[2])} "
                                 "failed spring(s) became intact")
        if total[0]:
            raise StabilityError(f"{where}: check 'damage never decreases' failed: damage "
                                 f"fell at {int(total[0])} spring(s)")
        if total[1]:
            raise StabilityError(f"{where}: check 'damage never decreases' failed: the "
                                 f"opening history fell at {int(total[1])} spring(s)")

    def _check_energy(self, where: str, row: Mapping[str, float]) -> None:
        load, delta = float(row["load"]), float(row["delta"])
        p0, d0 = self.previous
        self.bound += 0.5 * abs(load - p0) * abs(delta - d0)
        self.previous = (load, delta)
        work = float(row["external_work"])
        residual = abs(work - float(row["elastic_energy"]) - float(row["dissipated_energy"]))
        if self.bound > 0.0:
            self.max_ratio = max(self.max_ratio, residual / self.bound)
        allowed = ENERGY_MARGIN * self.bound + 1e-6 * abs(work)
        if residual > allowed:
            raise StabilityError(
                f"{where}: check 'energy balance' failed: |W − U − D| = {residual:.6g} N·mm "
                f"exceeds {ENERGY_MARGIN:g} × the trapezoidal bound {self.bound:.6g} N·mm "
                f"(W = {work:.6g} N·mm)"
            )

    def state_dict(self) -> dict[str, np.ndarray]:
        """Checkpoint: the accumulated bound, the previous (P, δ) and the last spring state."""
        out = {"bound": np.array([self.bound, *self.previous, self.max_ratio])}
        for k, v in (self._last or {}).items():
            out[f"last_{k}"] = v
        return out

    def load_state_dict(self, state: Mapping[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict`."""
        self.bound, p, d, self.max_ratio = (float(v) for v in state["bound"])
        self.previous = (p, d)
        last = {k[5:]: np.array(v) for k, v in state.items() if k.startswith("last_")}
        self._last = last or None
