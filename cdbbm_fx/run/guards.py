# SPDX-License-Identifier: MIT
"""Checks of every accepted step: a run that goes wrong stops with a diagnosis (issue #7).

:class:`StepGuard` runs after each accepted step of a stepped run and raises
:class:`StabilityError` naming the step, the check and what it found, instead of letting a
wrong curve through:

- *finite*: every history value is finite;
- *damage never decreases* and the histories κ_n, κ_s never decrease (per spring);
- *no spring heals*: a failed spring stays failed;
- *energy balance* (quasi-static fracture runs): after step n,
  ``−2 B_n ≤ W − U − D ≤ 2 B_n + S_n`` with ``B_n = Σ_k ½ |ΔP_k| |Δδ_k|``, the trapezoidal
  rule's error bound for the work ``W = ∫ P dδ`` (exact where P is monotone over each
  step), and ``S_n = Σ_k s_k`` the secant releases of :func:`step_energy_bounds`: a
  quasi-static step cannot follow an unstable crack jump, whose released energy (kinetic
  in a dynamic run) leaves the balance, so only a loss may exceed the quadrature bound,
  and only by what the load drops can free. The factor 2 leaves room for steps over which
  P is not monotone; the stability suite asserts factor 1. Plus ``1e-6 W`` for round-off.
- *energy gain* (dynamic runs of bodies in contact, the blocks): the DDA step with frozen
  contact states is dissipative (Newmark β = ½, γ = 1: each step loses ½ ΔaᵀKΔa), so the
  total energy ``E = K + U + D + D_ratio − W`` of a step may only fall, up to round-off.
  What penalty contact creates (a frozen chattering contact whose friction drives the
  motion, contacts detected again on a moved geometry, a sudden press: docs/contact.md)
  is summed over the steps,
  ``G_n = Σ_k max(0, E_k − E_{k−1})``, and the run stops once
  ``G_n > ENERGY_GAIN_TOLERANCE · S_n``, S_n the run's energy scale: the largest |W|, U
  or K so far, and at least the work of the loads over the penetration tolerance (a
  block at rest stores ~1e-11 N·mm, where a contact found again on the settled geometry
  moves 1 % of it). Step by step, so that the dissipation of an impact cannot hide a
  later gain.

The checks are vectorised over the springs and cost nothing next to a solve.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from cdbbm_fx.run.status import RunFailure

__all__ = ["ENERGY_GAIN_TOLERANCE", "ENERGY_MARGIN", "StabilityError", "StepGuard",
           "step_energy_bounds"]

#: Factor on the trapezoidal error bound of the energy check (see the module docstring).
ENERGY_MARGIN = 2.0
#: Largest energy a dynamic contact run may create, summed step by step, as a fraction of
#: its energy scale (module docstring; docs/contact.md has the measurements behind it).
ENERGY_GAIN_TOLERANCE = 0.01


def step_energy_bounds(p0: float, d0: float, p1: float, d1: float) -> tuple[float, float]:
    """Bounds of the change of ``W − U − D`` over a step from ``(d0, p0)`` to ``(d1, p1)``.

    Returns:
        ``(trapezoid, release)`` [N·mm]: ``½ |p1 − p0| |d1 − d0|``, the trapezoidal rule's
        error bound for ``∫ P dδ`` on a step where P is monotone; and the secant release
        ``½ max(0, p0 d1/d0 − p1) d1``, the elastic energy freed when the load falls below
        the current secant line (springs unload to the origin): what an unstable crack
        jump, which a quasi-static step cannot follow, loses at most.
    """
    trapezoid = 0.5 * abs(p1 - p0) * abs(d1 - d0)
    release = 0.5 * max(0.0, p0 * d1 / d0 - p1) * abs(d1) if d0 != 0.0 else 0.0
    return trapezoid, release


class StabilityError(RunFailure):
    """An accepted step failed a check; the message names the step and the check."""


class StepGuard:
    """Per-step checks of a run.

    Args:
        cohesive: The cohesive term (its committed ``state`` and ``damage``), or None.
        comm: MPI communicator (the checks are collective).
        energy: Check the energy balance from the history columns ``external_work``,
            ``elastic_energy``, ``dissipated_energy``, ``load`` and ``delta``.
        dynamic: A dynamic run: the balance also holds the columns ``kinetic_energy`` and
            ``damped_energy`` (what the dynamic ratio removed), and only energy *creation*
            is checked, since the implicit step itself dissipates (numerical damping).
        energy_gain: Check the *energy gain* (module docstring) with this tolerance
            (a fraction of the energy scale), from the ledger's ``energy_residual``; None:
            no such check.

    Attributes:
        energy_created: G_n, the energy created so far, step by step [N·mm].
        energy_scale: S_n, the largest |W|, U or K so far, at least
            :attr:`energy_floor` [N·mm].
        energy_floor: Smallest energy scale [N·mm] (set by the stepping: the loads
            times the penetration tolerance).
    """

    def __init__(self, cohesive: Any, comm: Any, *, energy: bool, dynamic: bool = False,
                 energy_gain: float | None = None) -> None:
        self.cohesive = cohesive
        self.comm = comm
        self.energy = energy
        self.dynamic = dynamic
        self.energy_gain = energy_gain
        self.energy_created = 0.0
        self.energy_scale = 0.0
        self.energy_floor = 0.0
        self._total: float | None = None  # E = −residual of the last step
        self.trapezoid = 0.0  # Σ b_k
        self.release = 0.0  # Σ s_k
        self.previous: tuple[float, float] = (0.0, 0.0)
        self.residual = 0.0
        self.max_ratio = 0.0  # largest |W − U − D| / bound seen
        self.unstable_release = 0.0  # Σ of residual growth beyond the trapezoidal bound
        self._step = 0
        self._last: dict[str, np.ndarray] | None = None

    def check(self, step: int, time: float, row: Mapping[str, float]) -> None:
        """Check accepted step ``step`` (collective); raise :class:`StabilityError`."""
        where = f"step {step} (t = {time:.6g} ms)"
        self._step = step
        bad = [k for k, v in row.items() if not math.isfinite(float(v))]
        if bad:
            raise StabilityError(f"{where}: check 'finite' failed: {', '.join(bad)} not finite",
                                 step=step, check="finite")
        if self.cohesive is not None:
            self._check_springs(where)
        if self.energy:
            self._check_energy(where, row)
        if self.energy_gain is not None:
            self._check_energy_gain(where, row)

    def _check_energy_gain(self, where: str, row: Mapping[str, float]) -> None:
        total = -float(row["energy_residual"])  # K + U + D + D_ratio − W
        if self._total is not None:
            self.energy_created += max(0.0, total - self._total)
        self._total = total
        self.energy_scale = max(self.energy_scale, self.energy_floor,
                                abs(float(row["external_work"])),
                                float(row["elastic_energy"]), float(row["kinetic_energy"]))
        allowed = self.energy_gain * self.energy_scale  # type: ignore[operator]
        if self.energy_created > allowed:
            raise StabilityError(
                f"{where}: check 'energy gain' failed: the DDA steps created "
                f"{self.energy_created:.4g} N·mm (K + U + D − W grew step by step), more "
                f"than {self.energy_gain:g} × the run's energy scale "
                f"{self.energy_scale:.4g} N·mm: penalty contact with the open–close "
                "iteration created it; try a smaller solver.dt or another contact.stiffness "
                "(docs/contact.md, energy of dynamic block runs)",
                step=self._step, check="energy gain")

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
        from cdbbm_fx._mpi import allreduce_array

        total = allreduce_array(self.comm, counts)
        if total[2]:
            raise StabilityError(f"{where}: check 'no spring heals' failed: {int(total[2])} "
                                 "failed spring(s) became intact", step=self._step,
                                 check="no spring heals")
        if total[0]:
            raise StabilityError(f"{where}: check 'damage never decreases' failed: damage "
                                 f"fell at {int(total[0])} spring(s)", step=self._step,
                                 check="damage never decreases")
        if total[1]:
            raise StabilityError(f"{where}: check 'damage never decreases' failed: the "
                                 f"opening history fell at {int(total[1])} spring(s)",
                                 step=self._step, check="damage never decreases")

    def _check_energy(self, where: str, row: Mapping[str, float]) -> None:
        load, delta = float(row["load"]), float(row["delta"])
        work = float(row["external_work"])
        residual = work - float(row["elastic_energy"]) - float(row["dissipated_energy"])
        if self.dynamic:
            residual -= float(row["kinetic_energy"]) + float(row["damped_energy"])
        trapezoid, release = step_energy_bounds(*self.previous, load, delta)
        self.unstable_release += max(0.0, residual - self.residual - trapezoid)
        self.previous, self.residual = (load, delta), residual
        self.trapezoid += trapezoid
        self.release += release
        low = ENERGY_MARGIN * self.trapezoid
        high = low + self.release
        if high > 0.0:
            self.max_ratio = max(self.max_ratio, abs(residual) / high)
        slack = 1e-6 * abs(work)  # round-off of a difference of energies
        if residual < -(low + slack):
            raise StabilityError(
                f"{where}: check 'energy balance' failed: W − U − D = {residual:.6g} N·mm "
                f"(energy created) is below −{ENERGY_MARGIN:g} × the trapezoidal bound "
                f"{self.trapezoid:.6g} N·mm (W = {work:.6g} N·mm)", step=self._step,
                check="energy balance"
            )
        if residual > high + slack and not self.dynamic:
            raise StabilityError(
                f"{where}: check 'energy balance' failed: W − U − D = {residual:.6g} N·mm "
                f"(energy lost) exceeds {ENERGY_MARGIN:g} × the trapezoidal bound "
                f"{self.trapezoid:.6g} plus the secant release {self.release:.6g} N·mm "
                f"(W = {work:.6g} N·mm)", step=self._step, check="energy balance"
            )

    def state_dict(self) -> dict[str, np.ndarray]:
        """Checkpoint: the accumulated bound, the previous (P, δ) and the last spring state."""
        out = {"bound": np.array([self.trapezoid, self.release, *self.previous,
                                  self.max_ratio, self.residual, self.unstable_release])}
        for k, v in (self._last or {}).items():
            out[f"last_{k}"] = v
        if self.energy_gain is not None:
            out["gain"] = np.array([self.energy_created, self.energy_scale,
                                    np.nan if self._total is None else self._total])
        return out

    def load_state_dict(self, state: Mapping[str, np.ndarray]) -> None:
        """Restore :meth:`state_dict`."""
        (self.trapezoid, self.release, p, d, self.max_ratio, self.residual,
         self.unstable_release) = (float(v) for v in state["bound"])
        self.previous = (p, d)
        last = {k[5:]: np.array(v) for k, v in state.items() if k.startswith("last_")}
        self._last = last or None
        if "gain" in state:
            created, scale, total = (float(v) for v in state["gain"])
            self.energy_created, self.energy_scale = created, scale
            self._total = None if math.isnan(total) else total
