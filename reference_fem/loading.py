# SPDX-License-Identifier: MIT
r"""Supports, the load pattern and the measured load-point quantities of each case.

Every case is loaded by one generalized force :math:`\lambda` times a fixed nodal pattern
:math:`\hat f`; the work-conjugate generalized displacement is
:math:`V = \hat f^T u`. Load control then prescribes :math:`V` (or a dissipation
increment, :mod:`reference_fem.control`) and :math:`\lambda` is its Lagrange multiplier,
so every constraint is imposed exactly, without penalty.

* **DCB** (paper Sec. 7.2): :math:`\hat f` = +1 (up) at (0, h) and -1 at (0, -h), so
  :math:`\lambda = P` and :math:`V = \Delta`, the opening between the load points. The far
  end x = 2L is clamped (the arms are cantilevers clamped there once separated, Eq. 40).
  The scene is antisymmetric about y = 0, so this is the same as prescribing opposite
  displacements :math:`\pm\Delta/2` at the load points.
* **ENF** (Sec. 7.3): supports at the bottom corners, (0, -h) roller (:math:`u_y = 0`)
  and (2L, -h) pin; :math:`\hat f` = -1 at mid-span top (L, h); :math:`V = \Delta` is the
  mid-span (load-point) deflection.
* **MMB** (Sec. 7.4): the same supports; a rigid, massless lever hinged to the upper arm at
  (0, h) and resting on (L, h), loaded by :math:`P` at distance c beyond the saddle. Its
  statics fix the loads exactly, :math:`Pc/L` up at (0, h) and :math:`P(c+L)/L` down at
  (L, h) (so :math:`P_I = (3c-L)/(4L)\,P`, :math:`P_{II} = (c+L)/L\,P`, Eq. 49), and its
  kinematics make the lever load-point displacement
  :math:`V = \hat f^T u = (c/L)\,v_{end} + ((c+L)/L)\,v_{mid}`, a fixed linear combination
  of the end opening and the mid-span deflection (multiplier :math:`\lambda = P`).
  ``delta`` is the crack-mouth opening at the loaded end, :math:`u_y(0,h) - u_y(0,-h)`.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx._compat import import_dolfinx

from .config import FEMConfig
from .mesh import FAR_END, SplitMesh

__all__ = ["Loading", "create_loading", "locate_point_dof"]


class Loading(NamedTuple):
    """Supports, load pattern and measured quantities.

    Attributes:
        bcs: Homogeneous Dirichlet conditions (supports, clamp).
        constrained: Mask over local unrolled DOFs fixed by ``bcs``.
        fhat: Load pattern per unit generalized force (dolfinx Function; N per N).
        delta: Measurement pattern of ``delta`` (dolfinx Function): ``delta = m^T u``.
        lever: Whether ``V = fhat^T u`` is the MMB lever displacement (own column).
        description: Supports and loads, for the summary.
    """

    bcs: list[Any]
    constrained: npt.NDArray[np.bool_]
    fhat: Any
    delta: Any
    lever: bool
    description: dict[str, Any]


def locate_point_dof(V: Any, point: tuple[float, float], component: int, tol: float) -> Any:
    """Local unrolled DOF index of displacement ``component`` at a mesh vertex.

    Collective (checks that exactly one vertex of the whole mesh is at ``point``).

    Args:
        V: The vector displacement space.
        point: ``(x, y)`` of the vertex (mm).
        component: 0 for x, 1 for y.
        tol: Geometric tolerance (mm).

    Returns:
        ``(index, owned)``: int32 array of 0 or 1 local unrolled index and whether this
        rank owns it.

    Raises:
        RuntimeError: If no vertex or more than one vertex lies at ``point``.
    """
    import_dolfinx()
    from dolfinx import fem
    from dolfinx import mesh as dmesh

    msh = V.mesh
    msh.topology.create_connectivity(0, msh.topology.dim)

    def at(p: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
        return np.asarray((np.abs(p[0] - point[0]) < tol) & (np.abs(p[1] - point[1]) < tol))

    verts = dmesh.locate_entities(msh, 0, at)
    dofs = fem.locate_dofs_topological(V.sub(component), 0, verts).astype(np.int32)
    owned = dofs < V.dofmap.index_map.size_local * V.dofmap.index_map_bs
    count = msh.comm.allreduce(int(np.count_nonzero(owned)))
    if count != 1:
        raise RuntimeError(f"expected one mesh vertex at {point}, found {count}")
    return dofs, owned


def _pattern(V: Any, entries: list[tuple[tuple[float, float], int, float]], tol: float) -> Any:
    from dolfinx import fem

    f = fem.Function(V)
    for point, comp, value in entries:
        dofs, owned = locate_point_dof(V, point, comp, tol)
        f.x.array[dofs[owned]] += value
    f.x.scatter_forward()
    return f


def create_loading(config: FEMConfig, V: Any, split: SplitMesh) -> Loading:
    """Supports, load pattern and delta measurement of ``config.case`` (collective).

    Args:
        config: The resolved FE settings.
        V: The vector displacement space.
        split: The split mesh (facet tags, tolerance).

    Returns:
        The loading.
    """
    import_dolfinx()
    from dolfinx import fem

    tol = split.tolerance
    two_l, half, h = config.length, config.half_span, config.half_height
    msh = V.mesh
    fdim = msh.topology.dim - 1
    bcs = []
    if config.case == "dcb":
        far = split.facet_tags.indices[split.facet_tags.values == FAR_END]
        dofs = fem.locate_dofs_topological(V, fdim, far)
        bcs.append(fem.dirichletbc(np.zeros(2, dtype=np.float64), dofs, V))
        entries = [((0.0, h), 1, 1.0), ((0.0, -h), 1, -1.0)]
        supports = {"clamped": f"x = {two_l:g} (far end, both arms)"}
        loads = {"(0, h)": "+P (y)", "(0, -h)": "-P (y)"}
    else:
        for point, comp in (((0.0, -h), 1), ((two_l, -h), 0), ((two_l, -h), 1)):
            dofs, _ = locate_point_dof(V, point, comp, tol)
            bcs.append(fem.dirichletbc(np.float64(0.0), dofs, V.sub(comp)))
        supports = {"roller": f"(0, {-h:g}): u_y = 0", "pin": f"({two_l:g}, {-h:g}): u = 0"}
        if config.case == "enf":
            entries = [((half, h), 1, -1.0)]
            loads = {f"({half:g}, {h:g})": "-P (y)"}
        else:
            c = config.lever_c
            entries = [((0.0, h), 1, c / half), ((half, h), 1, -(c + half) / half)]
            loads = {"(0, h)": f"+P c/L = {c / half:.6g} P (y)",
                     f"({half:g}, {h:g})": f"-P (c+L)/L = {-(c + half) / half:.6g} P (y)",
                     "P_I": f"{(3 * c - half) / (4 * half):.6g} P",
                     "P_II": f"{(c + half) / half:.6g} P"}
    fhat = _pattern(V, entries, tol)
    if config.case == "mmb":
        delta = _pattern(V, [((0.0, h), 1, 1.0), ((0.0, -h), 1, -1.0)], tol)
    else:
        delta = fhat
    n_local = (V.dofmap.index_map.size_local + V.dofmap.index_map.num_ghosts) * 2
    constrained = np.zeros(n_local, dtype=np.bool_)
    for bc in bcs:
        idx, _ = bc.dof_indices()
        constrained[idx] = True
    return Loading(
        bcs=bcs,
        constrained=constrained,
        fhat=fhat,
        delta=delta,
        lever=config.case == "mmb",
        description={"supports": supports, "loads": loads},
    )
