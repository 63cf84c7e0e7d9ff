# SPDX-License-Identifier: MIT
"""Contact states and the open–close decision of DDA (paper Sec. 6, module 3).

A contact is *open* (no spring), *sliding* (normal penalty spring k_n; Coulomb friction
μN acts against the slip as a force) or *locked* (normal and shear penalty springs).
With the normal gap g [mm] (negative: penetration), the compressive normal force is
N = −k_n g, and a locked contact carries the shear force F_s = −k_s (ξ − ξ_anchor), ξ the
tangential position of the vertex along the edge.

After each solve with frozen states the states are checked (the open–close iteration):

* closed (sliding or locked) with g > 0: the spring would pull → open;
* open with g < 0: penetration → closed (locked if friction or cohesion can hold it,
  otherwise sliding);
* locked with |F_s| > μN + c·ℓ: → sliding, in the direction of the trial shear;
* sliding (μ > 0) whose slip this step runs against its assumed direction: → locked.

The iteration has converged when no state (and no assumed slip direction) changes. The
friction force of a sliding contact, μN = −μ k_n g, is linear in the unknowns and enters
the matrix (non-symmetric), so it does not lag the normal force.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ["LOCKED", "OPEN", "SLIDING", "ContactLaw", "StateChange", "next_states"]

OPEN, SLIDING, LOCKED = 0, 1, 2


class ContactLaw(NamedTuple):
    """Penalty and friction parameters of the contact springs.

    Attributes:
        k_normal: Normal penalty stiffness per contact [N/mm].
        k_shear: Shear penalty stiffness per contact (locked state) [N/mm].
        friction: Coulomb coefficient μ = tan(φ) [-].
        cohesion: Cohesion c [N/mm of contact length] (the shear a locked contact holds
            at N = 0, times its tributary length).
    """

    k_normal: float
    k_shear: float
    friction: float
    cohesion: float = 0.0

    @property
    def can_stick(self) -> bool:
        """Whether a locked state can hold any shear (friction or cohesion)."""
        return self.friction > 0.0 or self.cohesion > 0.0


class StateChange(NamedTuple):
    """Result of one open–close check.

    Attributes:
        states: New state of every contact.
        slip_sign: Assumed slip direction (±1, or 0 when unknown) of sliding contacts.
        changed: Number of contacts whose state changed.
    """

    states: npt.NDArray[np.int8]
    slip_sign: npt.NDArray[np.float64]
    changed: int


def next_states(
    law: ContactLaw,
    states: npt.NDArray[np.int8],
    slip_sign: npt.NDArray[np.float64],
    gap: npt.NDArray[np.float64],
    trial_shear: npt.NDArray[np.float64],
    slip: npt.NDArray[np.float64],
    tributary: npt.NDArray[np.float64],
) -> StateChange:
    """The open–close decision for every contact.

    Args:
        law: Contact parameters.
        states: Current states (OPEN, SLIDING, LOCKED).
        slip_sign: Assumed slip direction of sliding contacts.
        gap: Normal gap after the solve [mm].
        trial_shear: Shear force a locked spring carries at the solution [N] (locked
            contacts; ignored elsewhere).
        slip: Tangential slip of the vertex along the edge since the step start [mm].
        tributary: Contact length each contact stands for [mm] (scales the cohesion).

    Returns:
        The new states, slip directions and the number of changes.
    """
    new = states.copy()
    sign = slip_sign.copy()
    closed = states != OPEN
    new[closed & (gap > 0.0)] = OPEN
    closing = (states == OPEN) & (gap < 0.0)
    new[closing] = LOCKED if law.can_stick else SLIDING
    if not law.can_stick:
        sign[closing] = 0.0
    normal_force = np.maximum(-law.k_normal * gap, 0.0)
    limit = law.friction * normal_force + law.cohesion * tributary
    locked = (states == LOCKED) & (gap <= 0.0)
    slipping = locked & (np.abs(trial_shear) > limit * (1.0 + 1e-12))
    new[slipping] = SLIDING
    sign[slipping] = -np.sign(trial_shear[slipping])  # slip runs against the shear it needs
    if law.can_stick:
        sliding = (states == SLIDING) & (gap <= 0.0)
        reversed_ = sliding & (sign != 0.0) & (slip * sign < 0.0)
        new[reversed_] = LOCKED
        unknown = sliding & (sign == 0.0) & (slip != 0.0)
        sign[unknown] = np.sign(slip[unknown])
    changed = int(np.count_nonzero(new != states))
    return StateChange(new, sign, changed)
