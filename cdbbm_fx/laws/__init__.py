# SPDX-License-Identifier: MIT
"""Cohesive laws, pure NumPy, shared by the CDBBM and the FE reference.

* :mod:`~cdbbm_fx.laws.bilinear` — the paper's bilinear traction–separation law per mode
  (Eqs. 31–34) and its mixed-mode failure criterion (Eqs. 35–36), the spring state,
  the consistent tangent, the dissipated energy, and the helpers of the local arc-length
  controls (``failure_progress``, ``opening_direction``);
* :mod:`~cdbbm_fx.laws.coupled` — the optional coupled mixed-mode law
  (``cohesive.mixed_mode = coupled``): one damage variable whose tractions reach zero at
  the criterion's mixed-mode final opening;
* :mod:`~cdbbm_fx.laws.energy_mix` — its energy mode mix (``cohesive.mode_mix = energy``):
  a spring fails when it has dissipated the BK toughness of its own dissipation ratio.
"""

from .bilinear import (
    BilinearLaw,
    CohesiveResponse,
    CohesiveState,
    EnergyMeasure,
    MixedModeCriterion,
    MixedModeLaw,
    ModeMix,
    book_failures,
    dissipated_energy_density,
    evaluate_cohesive,
    failure_progress,
    opening_direction,
)

__all__ = [
    "BilinearLaw",
    "CohesiveResponse",
    "CohesiveState",
    "EnergyMeasure",
    "MixedModeCriterion",
    "MixedModeLaw",
    "ModeMix",
    "book_failures",
    "dissipated_energy_density",
    "evaluate_cohesive",
    "failure_progress",
    "opening_direction",
]
