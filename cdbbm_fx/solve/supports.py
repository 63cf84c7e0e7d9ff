# SPDX-License-Identifier: MIT
"""Is every body of a static scene held? Rigid-body modes before the first solve.

A static solve (no inertia) of a body that nothing holds, e.g. a block with no fixed
support and no contact touching it, has a singular stiffness: K r = 0 for its rigid-body
motions r. LU on it does not fail but returns the load divided by round-off (a floating
4 × 2 mm block under its weight "completed" with displacements of −1.9e5 mm). So before
the solve every body (a block of ``geometry.blocks``, or the whole mesh) and every group
of bodies joined by the contacts closed at the start is offered its three rigid motions,
the translations x, y and the rotation about its centroid, scaled to 1 mm at the
farthest sub-block vertex, the other bodies at rest; the energy ``rᵀ (K + K_c) r``
[N·mm] of a held motion is of the order of its supports' stiffness (fixed points
1000 E·B, contact springs E·B), that of a free one is round-off (ε times the bonding
springs). A motion whose energy is below :data:`FREE_MODE_TOLERANCE` × the largest
translational diagonal entry of K among its sub-blocks is free. A frictionless contact
holds no tangential motion: a block resting on another without friction is free in x.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ["FREE_MODE_TOLERANCE", "FreeBody", "describe_free_bodies", "find_free_bodies"]

#: A rigid motion of a group is free below this fraction of the group's largest
#: translational stiffness entry (free motions: ~1e-15 of it; the softest supports of the
#: cases, a contact penalty of 0.01 E·B against bonding springs of 1000 E·B: ~1e-6).
FREE_MODE_TOLERANCE = 1e-10

_MODES = ("translation x", "translation y", "rotation")


class FreeBody(NamedTuple):
    """A group of bodies with a free rigid motion.

    Attributes:
        bodies: Indices of the bodies in the group.
        modes: The free motions (``translation x``, ``translation y``, ``rotation``).
    """

    bodies: tuple[int, ...]
    modes: tuple[str, ...]


def _rigid_modes(centroids: npt.NDArray[np.float64], vertices: npt.NDArray[np.float64],
                 comm: Any) -> npt.NDArray[np.float64]:
    """``(3, n, 6)`` sub-block unknowns of the rigid motions of the cells (Eq. 1).

    ``vertices`` ``(n, k, 2)`` [mm]: the rotation moves the farthest one by 1 mm.
    """
    from mpi4py import MPI

    n = centroids.shape[0]
    count = comm.allreduce(n)
    centre = comm.allreduce(centroids.sum(axis=0)) / max(count, 1)
    rel = centroids - centre
    far = np.sqrt(((vertices - centre) ** 2).sum(axis=-1)).max(initial=0.0)
    radius = comm.allreduce(float(far), op=MPI.MAX)
    r = np.zeros((3, n, 6))
    r[0, :, 0] = 1.0
    r[1, :, 1] = 1.0
    theta = 1.0 / radius if radius > 0 else 0.0
    r[2, :, 0] = -theta * rel[:, 1]  # u0 = −θ (y0 − yc)
    r[2, :, 1] = theta * rel[:, 0]  # v0 = θ (x0 − xc)
    r[2, :, 2] = theta  # r0
    return r


def find_free_bodies(system: Any, K: Any, body: npt.NDArray[np.int64],
                     contact: Any = None) -> list[FreeBody]:
    """The groups of bodies with a free rigid motion (module docstring; collective).

    Args:
        system: The sub-block system (its context and vectors).
        K: The assembled stiffness matrix (without contact springs).
        body: Body index of every local cell (owned first) [-].
        contact: The contact term after :meth:`~cdbbm_fx.terms.contact.ContactTerm.begin_step`
            at the start (its closed contacts hold and join bodies), or None.
    """
    ctx = system.ctx
    comm = ctx.comm
    owned = ctx.topology.num_owned
    n_bodies = int(comm.allreduce(int(body.max(initial=-1)), op=_max())) + 1
    springs = contact.closed_springs() if contact is not None else None
    # groups: bodies joined by closed contacts (union–find over the contacts' bodies)
    parent = list(range(n_bodies))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    if springs is not None:
        links = comm.allgather(body[springs.cells].tolist())
        for pairs in links:
            for a, b in pairs:
                parent[root(a)] = root(b)
    groups: dict[int, list[int]] = {}
    for i in range(n_bodies):
        groups.setdefault(root(i), []).append(i)
    # each body against the others (a block sliding on its support), then each group
    # joined by contacts as a whole (two touching blocks that nothing else holds)
    tested = [[i] for i in range(n_bodies)] + [g for g in groups.values() if len(g) > 1]
    r, w = system.create_vector(), system.create_vector()
    diagonal = K.getDiagonal()
    free: list[FreeBody] = []
    try:
        for members in tested:
            cells = np.flatnonzero(np.isin(body, members))
            mine = cells[cells < owned]
            modes = _rigid_modes(ctx.topology.centroids[mine], ctx.topology.polygons[mine],
                                 comm)
            dofs = ctx.cell_blocks[mine][:, None] * 6 + np.arange(6)
            local = diagonal.getArray()[dofs[:, :2]].max(initial=0.0) if mine.size else 0.0
            scale = comm.allreduce(float(local), op=_max())
            found = []
            for k, mode in enumerate(modes):
                with r.localForm() as loc:
                    loc.set(0.0)
                    loc.array[dofs.ravel()] = mode.ravel()
                K.mult(r, w)
                energy = float(r.dot(w))
                if springs is not None:
                    energy += comm.allreduce(_contact_energy(ctx, springs, r))
                if energy <= FREE_MODE_TOLERANCE * scale:
                    found.append(_MODES[k])
            if found:
                free.append(FreeBody(tuple(members), tuple(found)))
    finally:
        for v in (r, w, diagonal):
            v.destroy()
    return free


def _contact_energy(ctx: Any, springs: Any, r: Any) -> float:
    """``Σ (U r)ᵀ C_s (U r)`` of this rank's closed contacts: the penalties k_n, k_s."""
    from petsc4py import PETSc

    r.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
    with r.localForm() as loc:
        cu = ctx.cell_unknowns(np.asarray(loc.array))
    if springs.cells.shape[0] == 0:
        return 0.0
    a = np.concatenate([cu[springs.cells[:, 0]], cu[springs.cells[:, 1]]], axis=1)  # (m, 12)
    opening = np.einsum("mij,mj->mi", springs.directions, a)  # (m, 2): along n, t
    k = np.stack([springs.stiffness[:, 0, 0], springs.stiffness[:, 1, 1]], axis=1)
    return float(np.sum(k * opening**2))


def describe_free_bodies(free: list[FreeBody], blocks: npt.NDArray[np.float64] | None,
                         *, boundary_contact: bool) -> str:
    """The one-line error for :func:`find_free_bodies`' result (``free`` not empty)."""
    group = free[0]
    if blocks is not None:
        names = ", ".join(f"geometry.blocks[{i}] = {[float(v) for v in blocks[i]]}"
                          for i in group.bodies)
        what = f"block{'s' if len(group.bodies) > 1 else ''} {names} [mm]"
    else:
        what = "the body"
    if len(group.modes) == len(_MODES):
        hold = ("no fixed support and no contact touching it at the start"
                + ("" if boundary_contact else " (contact.boundary = false: the outer "
                   "boundaries do not touch)"))
    else:
        hold = ("its supports and contacts do not hold that motion; a frictionless contact "
                "holds no sliding: contact.friction_angle > 0")
    fix = ("rest it on a supported block with no gap (contact.boundary = true), or run it "
           "dynamically (effects.inertia = true)" if blocks is not None else
           "check the supports (regions.fixed on a user mesh), or run it dynamically "
           "(effects.inertia = true)")
    more = f"; {len(free) - 1} more group(s) alike" if len(free) > 1 else ""
    return (f"{what} is not held in a static run: free {' and '.join(group.modes)} "
            f"({hold}), so its stiffness is singular; {fix}{more}")


def _max() -> Any:
    from mpi4py import MPI

    return MPI.MAX
