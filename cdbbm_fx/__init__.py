# SPDX-License-Identifier: MIT
"""cdbbm-fx: the Continuum–Discontinuum Bonded-Block Model (Sun et al. 2024) on dolfinx.

Each cell of a dolfinx mesh is a DDA sub-block with six unknowns (u0, v0, r0, εx, εy, γxy;
paper Eqs. 1–2). Sub-blocks are glued by bonding springs (continuum region) and cohesive
springs (potential-fracture region). Scenes (:mod:`cdbbm_fx.scene`) describe runs
independently of the method; :mod:`cdbbm_fx.model` builds the CDBBM system from one.
"""

try:  # the PyPI wheel must be imported before petsc4py/dolfinx (it orders MPI first)
    import dolfinx_solver as _dolfinx_solver  # noqa: F401
except ModuleNotFoundError:  # conda-forge, Docker and Debian installs have no such module
    pass

__version__ = "0.1.0"
__all__ = ["__version__"]
