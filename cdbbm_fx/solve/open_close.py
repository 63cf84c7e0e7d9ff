# SPDX-License-Identifier: MIT
r"""The open–close iteration around a solve (paper Sec. 6, modules 2–3).

Contacts are springs in one of three states (open, sliding, locked). With the states
frozen, a solve gives the unknowns; :meth:`ContactTerm.check` then applies the
open–close decision at them (a closed contact in tension opens, an open one that
penetrates closes, a locked one whose shear exceeds the Coulomb limit slides ...) and
returns the number of changes. The iteration:

1. solve with the current states (``solve``; a failed solve fails the iteration);
2. changes: solve again (at most ``max_rounds`` rounds, then the step is cut);
3. no changes: accept if the largest penetration is within the tolerance; otherwise
   raise the penalty (:func:`~cdbbm_fx.terms.contact.penalty_factor`, ×2 to ×10: DDA's
   remedy for deep penetration) and start the rounds again, at most
   :data:`~cdbbm_fx.terms.contact.MAX_PENALTY_INCREASES` times; after that the step is
   accepted with the penetration over its tolerance (reported).

A contact that keeps changing state is frozen by the contact term (its chattering guard);
where the stepper turned freezing off (``contact.freeze_chattering``), such a contact
fails the iteration at once (``contact.chattering``), and the step is cut.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.terms.contact import MAX_PENALTY_INCREASES, penalty_factor

__all__ = ["OpenCloseResult", "iterate_open_close"]


class OpenCloseResult(NamedTuple):
    """Outcome of :func:`iterate_open_close`.

    Attributes:
        converged: The solves converged and the states settled.
        rounds: Open–close rounds since the last penalty raise (0 without contact).
        over_tolerance: Accepted with the penetration over its tolerance.
    """

    converged: bool
    rounds: int
    over_tolerance: bool = False


def _decide(contact: Any, values: npt.NDArray[np.float64]) -> tuple[int, float]:
    """The open–close changes at ``values``; the penetration when nothing changed [mm]."""
    changes = contact.check(values)
    return changes, contact.penetration(values) if changes == 0 else 0.0


def iterate_open_close(
    contact: Any,
    solve: Callable[[], bool],
    x: Any,
    *,
    max_rounds: int,
    unknowns: Callable[[Any], npt.NDArray[np.float64]] | None = None,
) -> OpenCloseResult:
    """Solve until the contact states settle (module docstring).

    Args:
        contact: The contact term, or None (one solve).
        solve: Solves with the current states into ``x``; returns whether it converged.
        x: The unknowns the solves leave (a ghosted PETSc vector; its local form, owned
            and ghost DOFs, is what the decisions read) [mm].
        max_rounds: Rounds with changes allowed before the iteration fails.
        unknowns: Gives the local unknowns the decisions read from ``x`` [mm], or None
            (its local form); a condensed run forms only the contact's cells.
    """
    if contact is None:
        return OpenCloseResult(solve(), 0)
    rounds = raises = 0
    while True:
        if not solve():
            return OpenCloseResult(False, rounds)
        rounds += 1
        if unknowns is None:
            with x.localForm() as loc:
                changes, penetration = _decide(contact, np.asarray(loc.array))
        else:
            changes, penetration = _decide(contact, unknowns(x))
        if changes == 0:
            if penetration <= contact.penetration_tolerance:
                return OpenCloseResult(True, rounds)
            if raises >= MAX_PENALTY_INCREASES:
                return OpenCloseResult(True, rounds, over_tolerance=True)
            raises += 1  # too soft: raise the penalty and solve again
            contact.stiffen(penalty_factor(penetration, contact.penetration_tolerance))
            rounds = 0
            continue
        if rounds >= max_rounds or int(getattr(contact, "chattering", 0)) > 0:
            return OpenCloseResult(False, rounds)
