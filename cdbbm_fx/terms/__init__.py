# SPDX-License-Identifier: MIT
"""Physics terms of the sub-block system, one module each (DESIGN.md §2)."""

from .base import Operator, TermBase, UFLTermBase
from .body_force import BodyForceTerm
from .bonding import BondingTerm, create_bonding_springs
from .elasticity import ElasticityTerm
from .fixed_points import FixedPointTerm
from .inertia import InertiaTerm
from .loads import PointLoadTerm, TractionTerm

__all__ = [
    "BodyForceTerm",
    "BondingTerm",
    "ElasticityTerm",
    "FixedPointTerm",
    "InertiaTerm",
    "Operator",
    "PointLoadTerm",
    "TermBase",
    "TractionTerm",
    "UFLTermBase",
    "create_bonding_springs",
]
