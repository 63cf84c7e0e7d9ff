# SPDX-License-Identifier: MIT
"""DDA contact on boundaries and crack faces (paper Secs. 2.3 and 6, modules 2–4).

Each step begins with :meth:`ContactTerm.begin_step`: the vertex–edge contacts of the
committed configuration are detected (:mod:`cdbbm_fx.contact.detection`) and inherit the
state of the contact at the same vertex location in the last step; contacts on crack faces
that opened in the last step start *sliding* (module 4). Within the step the states are
frozen while the system is solved, then :meth:`check` applies the open–close decision
(:mod:`cdbbm_fx.contact.law`); the stepper repeats until nothing changes.

A contact joins the vertex X_p of sub-block i to the point X_c of the edge of sub-block j
on which it projects. With the edge's unit normal n and tangent t (frozen for the step,
as in DDA) and d = u_i(X_p) − u_j(X_c),

    gap   g = (X_p − X_c)·n + n·d,          shear position ξ = (X_p − X_c)·t + t·d,

so a closed contact is the two-point spring ``½ k_n g² (+ ½ k_s (ξ − ξ_anchor)²
when locked)`` of :mod:`cdbbm_fx.subblocks.springs`, with the constant part as a spring target.
Friction μN of a sliding contact acts as a force against the slip.

With the constant stiffness the term assembles only explicit zeros on the sub-block pairs
that may come into contact (:meth:`add_matrix`), so PETSc keeps room for them; the steppers
add the springs of the current states with :meth:`add_contact_matrix` and
:meth:`internal_force`.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, NamedTuple, override

import numpy as np
import numpy.typing as npt

from cdbbm_fx._mpi import allreduce_array
from cdbbm_fx.contact.detection import ContactPairs, detect_contacts, vertex_locations
from cdbbm_fx.contact.law import LOCKED, OPEN, SLIDING, ContactLaw, next_states
from cdbbm_fx.contact.parallel import (
    PairLayout,
    gather_facet_keys,
    keep_rank_winners,
    location_keys,
    share_location_states,
)
from cdbbm_fx.contact.surface import ContactSurface
from cdbbm_fx.subblocks.context import SubBlockContext
from cdbbm_fx.subblocks.kinematics import displacement_modes, evaluate_displacement
from cdbbm_fx.subblocks.springs import SpringSet, add_cell_vectors, create_spring_matrix_entries
from cdbbm_fx.terms.base import Operator, TermBase
from cdbbm_fx.terms.spring_term import add_coo_to_petsc

__all__ = [
    "MAX_PENALTY_INCREASES",
    "ClosedContacts",
    "ContactTerm",
    "create_contact_law",
    "create_contact_term",
    "penalty_factor",
]

MAX_PENALTY_INCREASES = 4  # per step attempt; each at most ×10


class ClosedContacts(NamedTuple):
    """The closed contacts of :meth:`ContactTerm.closed_springs`, shape ``(m, ...)``.

    Attributes:
        cells: ``(m, 2)`` slave and master cells (int32).
        directions: ``(m, 2, 12)`` U: the rows G^T n, G^T t on the slave's then the
            master's six unknowns.
        stiffness: ``(m, 2, 2)`` C [N/mm].
        offsets: ``(m, 2)`` d_0 [mm]: the openings at a = 0.
        rows: ``(m,)`` the contacts' rows in :attr:`ContactTerm.pairs`.
    """

    cells: npt.NDArray[np.int32]
    directions: npt.NDArray[np.float64]
    stiffness: npt.NDArray[np.float64]
    offsets: npt.NDArray[np.float64]
    rows: npt.NDArray[np.int64]


def penalty_factor(penetration: float, tolerance: float) -> float:
    """Penalty increase that brings ``penetration`` to about half the ``tolerance`` (≤ ×10)."""
    return float(min(10.0, max(2.0, 2.0 * penetration / tolerance)))


def create_contact_law(ctx: SubBlockContext) -> ContactLaw:
    """Penalty and friction of the scene's ``contact`` section."""
    c, E, B = ctx.scene.contact, ctx.elastic.reference_modulus, ctx.thickness
    k_n = c.stiffness * E * B
    return ContactLaw(
        k_normal=k_n,
        k_shear=c.shear_ratio * k_n,
        friction=math.tan(math.radians(c.friction_angle)),
        cohesion=c.cohesion * B,
    )


def create_contact_term(ctx: SubBlockContext, surface: ContactSurface) -> ContactTerm:
    """The contact term of the scene's ``contact`` section on ``surface``.

    Lengths scale with the smallest sub-block height h_min [mm]: the search distance
    defaults to h_min/4 and the penetration tolerance is ``penetration_tolerance``·h_min.
    """
    c = ctx.scene.contact
    heights = np.ptp(ctx.topology.polygons[:, :, 1], axis=1)
    height = float(heights[heights > 0].min())
    return ContactTerm(
        ctx, surface, create_contact_law(ctx),
        search_distance=c.search_distance or 0.25 * height,
        penetration_tolerance=c.penetration_tolerance * height,
    )


def _tangents(normals: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    return np.column_stack([-normals[:, 1], normals[:, 0]])


class ContactTerm(TermBase):
    """Vertex–edge penalty contact with Coulomb friction and open–close states.

    Args:
        ctx: The context (serial runs only: see below).
        surface: The sides that may carry contact.
        law: Penalty stiffnesses and friction.
        search_distance: Largest gap still detected [mm].
        penetration_tolerance: Largest penetration accepted [mm] (reported; a step whose
            converged contacts penetrate more is cut by the steppers).

    Parallel runs: each rank detects the contacts whose vertex lies on a sub-block it owns,
    against the sides of its owned and ghost sub-blocks (the crack faces of every local
    facet, whichever rank assembles its cohesive springs). Crack faces are interior facets,
    so the sub-block across one is always a ghost (``GhostMode.shared_facet``); contact on
    the outer boundary is serial-only, since the boundary sides of ghosts are not known.
    The ranks keep the serial run's contacts (:mod:`cdbbm_fx.contact.parallel`): one per
    vertex location over all ranks, the committed location states and the opened
    interfaces shared. Counts, penetration and friction work are reduced over ranks.

    Raises:
        NotImplementedError: Under MPI when the surface includes the outer boundary.
    """

    name: ClassVar[str] = "contact"
    operator: ClassVar[Operator] = Operator.STIFFNESS

    def __init__(
        self,
        ctx: SubBlockContext,
        surface: ContactSurface,
        law: ContactLaw,
        *,
        search_distance: float,
        penetration_tolerance: float,
    ) -> None:
        super().__init__(ctx)
        if ctx.comm.size > 1 and ctx.comm.allreduce(int(np.count_nonzero(~surface.crack))):
            raise NotImplementedError(
                "contact on the outer boundary (contact.boundary = true) runs on one MPI rank "
                "only: the boundary sides of sub-blocks on other ranks are not known here. Run "
                "this scene without mpirun, or set contact.boundary = false (crack faces only)"
            )
        self.surface = surface
        self.law = law
        self.search_distance = search_distance
        self.penetration_tolerance = penetration_tolerance
        size = float(np.ptp(ctx.topology.centroids, axis=0).max()) or 1.0
        self.locations = vertex_locations(surface, 1e-9 * size)
        n_loc = int(self.locations.max()) + 1 if self.locations.size else 0
        # committed state per vertex location (carried between steps)
        self._loc_state = np.zeros(n_loc, np.int8)
        self._loc_shear = np.zeros(n_loc)
        self._loc_sign = np.zeros(n_loc)
        self.pairs: ContactPairs | None = None
        #: Counts every change of the contact springs (:meth:`mark_changed`, a new step):
        #: a cache of :meth:`closed_springs` is valid while it is unchanged.
        self.version = 0
        self._entries: Any = None
        self._layout = PairLayout(ctx.topology, ctx.comm) if ctx.comm.size > 1 else None
        if self._layout is not None:  # rank-independent keys of the vertex locations
            lo = allreduce_array(ctx.comm, ctx.topology.centroids.min(axis=0, initial=np.inf),
                                 "min")
            hi = allreduce_array(ctx.comm, ctx.topology.centroids.max(axis=0, initial=-np.inf),
                                 "max")
            self._key_tolerance = 1e-9 * (float(np.max(hi - lo)) or 1.0)
            table = np.zeros((n_loc, 2))
            table[self.locations.ravel()] = surface.ends.reshape(-1, 2)
            self._location_keys = location_keys(table, self._key_tolerance)
        self._pattern = self._potential_pairs()
        self.needs_new_pattern = False
        # statistics
        self._friction_work = 0.0  # this rank's share
        self.max_penetration = 0.0
        self.open_close_iterations = 0
        self.detections = 0
        self.pattern_rebuilds = 0
        self.penalty_increases = 0
        self.flip_limit = 4  # state changes of one contact within a step before it is frozen
        #: Cell unknowns at the last :meth:`begin_step` (how far vertices moved since).
        self._start_cu: npt.NDArray[np.float64] | None = None
        #: Whether a chattering contact is frozen (True) or reported in :attr:`chattering`
        #: for the stepper to cut the step (False: the dynamic blocks' steps above their
        #: last cut, since a frozen contact's friction can drive the motion).
        self.freeze_chattering = True
        #: Contacts at the flip limit in the last :meth:`check` (all ranks) that were not
        #: frozen (``freeze_chattering`` off).
        self.chattering = 0
        self.max_frozen_tension = 0.0
        self.frozen_contacts = 0

    # -- sparsity ------------------------------------------------------------------------
    def _pair_filter(
        self, slave: npt.NDArray[np.int32], master: npt.NDArray[np.int32]
    ) -> npt.NDArray[np.bool_]:
        """Pairs the parallel matrix layout holds (:class:`.parallel.PairLayout`)."""
        assert self._layout is not None
        return self._layout(slave, master)

    def _potential_pairs(self) -> set[tuple[int, int]]:
        """Cell pairs near each other on the contact surface (reserved in the sparsity)."""
        from scipy.spatial import cKDTree

        topo = self.ctx.topology
        cells = np.unique(self.surface.cells)
        if cells.size < 2:
            return set()
        ends = self.surface.ends
        longest = float(np.linalg.norm(ends[:, 1] - ends[:, 0], axis=1).max())
        radius = 2.0 * longest + 2.0 * self.search_distance
        pairs = cKDTree(topo.centroids[cells]).query_pairs(radius, output_type="ndarray")
        pairs = np.sort(cells[pairs], axis=1)
        if self._layout is not None:
            pairs = pairs[self._pair_filter(pairs[:, 0], pairs[:, 1])]
        return {(int(a), int(b)) for a, b in pairs}

    @override
    def coupled_cells(self) -> npt.NDArray[np.int32]:
        if not self._pattern:
            return np.zeros((0, 2), np.int32)
        return np.array(sorted(self._pattern), dtype=np.int32)

    def link_cohesive(self, cohesive: Any, rows: npt.NDArray[np.int64]) -> None:
        """Open the crack-face sides of interfaces whose cohesive springs all failed.

        Args:
            cohesive: The cohesive term (its committed ``state.failed`` is read).
            rows: Interior-facet row of every cohesive spring.
        """
        self._cohesive = cohesive
        self._cohesive_rows = np.asarray(rows, np.int64)

    def _open_failed_interfaces(self) -> None:
        coh = getattr(self, "_cohesive", None)
        if coh is None:
            return
        rows = self._cohesive_rows
        alive = np.bincount(rows[~coh.state.failed], minlength=rows.max() + 1 if rows.size
                            else 0)
        failed_rows = np.unique(rows[coh.state.failed])
        failed_rows = failed_rows[alive[failed_rows] == 0]
        if self._layout is not None:  # a facet's springs live on one rank, its sides on all
            failed_rows = gather_facet_keys(self.ctx.comm, self.ctx.topology, failed_rows)
        self.surface.activate(failed_rows)

    # -- the step ------------------------------------------------------------------------
    def _detect(self, cu: npt.NDArray[np.float64], distance: float) -> ContactPairs:
        """This rank's contacts at cell unknowns ``cu`` within ``distance`` [mm].

        Vertices of owned sub-blocks against the sides the matrix layout can pair them
        with; at a vertex, the slave cell first in the mesh input wins, then its master.
        """
        topo = self.ctx.topology
        owned = np.zeros(topo.num_local, bool)
        owned[: topo.num_owned] = True
        return detect_contacts(
            self.surface, self.locations, topo.centroids, cu, distance, slave_cells=owned,
            pair_filter=self._pair_filter if self._layout is not None else None,
            cell_order=topo.original_cells,
        )

    def begin_step(self, unknowns: npt.NDArray[np.float64]) -> None:
        """Detect the contacts of the committed configuration and set their states."""
        topo = self.ctx.topology
        cu = self.ctx.cell_unknowns(unknowns)
        pairs = self._detect(cu, self.search_distance)
        if self._layout is not None:  # one contact per location over all ranks
            keep = keep_rank_winners(
                self.ctx.comm, self._location_keys[pairs.location],
                topo.original_cells[np.column_stack([pairs.slave_cell, pairs.master_cell])])
            pairs = ContactPairs._make(a[keep] for a in pairs)
        self.detections += 1
        self.pairs = pairs
        self._start_cu = np.array(cu, copy=True)
        n = pairs.size
        state = self._loc_state[pairs.location].copy()
        shear = self._loc_shear[pairs.location].copy()
        sign = self._loc_sign[pairs.location].copy()
        fresh = self.surface.just_opened[pairs.slave_side] | self.surface.just_opened[
            pairs.master_side
        ]
        # module 4: failed springs start sliding, where their faces touch; a spring that
        # failed while open (mode I) leaves a gap, and a closed contact would pull it shut
        state[fresh & (state == OPEN) & (pairs.gap <= self.penetration_tolerance)] = SLIDING
        # touching or penetrating at the step start: closed, as DDA starts such contacts
        touching = (state == OPEN) & (pairs.gap <= 0.0)
        state[touching] = LOCKED if self.law.can_stick else SLIDING
        self.states, self.slip_sign = state.astype(np.int8), sign
        self._committed_states = self.states.copy()
        self._committed_sign = sign.copy()
        t = _tangents(pairs.normal)
        rel = pairs.slave_point - pairs.master_point
        self._g_ref = np.einsum("ij,ij->i", rel, pairs.normal)
        self._xi_ref = np.einsum("ij,ij->i", rel, t)
        self._Ti = displacement_modes(pairs.slave_point, topo.centroids[pairs.slave_cell])
        self._Tj = displacement_modes(pairs.master_point, topo.centroids[pairs.master_cell])
        self._tangent = t
        self.xi_start = self._xi(cu)
        # a locked contact keeps its shear force: ξ_anchor = ξ_n + F_s/k_s
        k_s = self.law.k_shear
        self._anchor = self.xi_start + (shear / k_s if k_s > 0 else 0.0)
        self._committed_anchor = self._anchor.copy()
        self.normal_force = np.maximum(-self.law.k_normal * self._gap(cu), 0.0) * (state != OPEN)
        self._committed_normal = self.normal_force.copy()
        new = {(int(a), int(b)) for a, b in np.sort(
            np.column_stack([pairs.slave_cell, pairs.master_cell]), axis=1)}
        missing = new - self._pattern
        self._pattern |= missing
        # the matrix rebuild is collective: every rank takes it when one needs it (a rank
        # deciding alone would leave the others waiting in the next collective)
        from mpi4py import MPI

        if self.ctx.comm.allreduce(bool(missing), op=MPI.LOR):
            self.needs_new_pattern = True
            self.pattern_rebuilds += 1
        self.mark_changed()
        self._flips = np.zeros(n, np.int64)
        self.frozen = np.zeros(n, bool)
        assert self.states.size == n

    def _relative(self, cu: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        p = self.pairs
        assert p is not None
        return (np.einsum("nij,nj->ni", self._Ti, cu[p.slave_cell])
                - np.einsum("nij,nj->ni", self._Tj, cu[p.master_cell]))

    def _gap(self, cu: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        assert self.pairs is not None
        return self._g_ref + np.einsum("ij,ij->i", self._relative(cu), self.pairs.normal)

    def _xi(self, cu: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return self._xi_ref + np.einsum("ij,ij->i", self._relative(cu), self._tangent)

    # -- matrices and forces for the frozen states ----------------------------------------
    def mark_changed(self) -> None:
        """The contact springs changed (states, slip directions, anchors, penalty).

        Drops the cached matrix entries and counts :attr:`version` up.
        """
        self._entries = None
        self.version += 1

    def _springs(self) -> SpringSet:
        p = self.pairs
        assert p is not None
        closed = self.states != OPEN
        locked = self.states == LOCKED
        kn = np.where(closed, self.law.k_normal, 0.0)
        ks = np.where(locked, self.law.k_shear, 0.0)
        return SpringSet(
            np.column_stack([p.slave_cell, p.master_cell]).astype(np.int32),
            p.slave_point, p.normal, kn, ks, p.master_point,
        )

    @override
    def add_matrix(self, A: Any) -> None:
        """Explicit zeros on every reserved pair (AIJ drops preallocation never written)."""
        pairs = self.coupled_cells()
        if pairs.size == 0:
            return
        blocks = self.ctx.cell_blocks[pairs]
        local = np.arange(6)
        dofs = np.concatenate([blocks[:, :1] * 6 + local, blocks[:, 1:] * 6 + local], axis=1)
        rows = np.repeat(dofs, 12, axis=1).ravel().astype(np.int32)
        cols = np.tile(dofs, (1, 12)).ravel().astype(np.int32)
        add_coo_to_petsc(A, rows, cols, np.zeros(rows.size), self.ctx.num_local_dofs)

    def add_contact_matrix(self, A: Any) -> None:
        """Add the springs of the closed contacts (current states) to ``A``.

        Sliding contacts with friction add the (non-symmetric) derivative of their friction
        force μ·k_n·g·s (s the slip sign's opposite) with respect to the gap, so friction
        is implicit in the normal force instead of lagging it by an iteration.
        """
        if self.pairs is None or self.pairs.size == 0:
            return
        if self._entries is None:
            rows, cols, values = create_spring_matrix_entries(
                self._springs(), self.ctx.topology.centroids, self.ctx.cell_blocks
            )
            friction = self._friction_entries()
            if friction is not None:
                rows, cols, values = (np.concatenate([u, v]) for u, v in
                                      zip((rows, cols, values), friction, strict=True))
            self._entries = (rows, cols, values)
        add_coo_to_petsc(A, *self._entries, self.ctx.num_local_dofs)

    def _friction_coefficient(self) -> npt.NDArray[np.float64]:
        """Coefficient c [N/mm] of the friction force c·g on the slave along t (sliding)."""
        sliding = self.states == SLIDING
        # F_t = −μ N s with N = −k_n g: F_t = μ k_n s g (s: the assumed slip direction)
        return np.where(sliding, self.law.friction * self.law.k_normal * self.slip_sign, 0.0)

    def _friction(self, cu: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Friction force on the slave vertex along t [N] at sub-block unknowns ``cu``."""
        return self._friction_coefficient() * self._gap(cu)  # linear in a, as the matrix

    def _friction_entries(self) -> tuple[Any, Any, Any] | None:
        """COO entries of ∂(−Gᵀt F_t)/∂a = −c (Gᵀt)(Gᵀn)ᵀ of the sliding contacts."""
        c = self._friction_coefficient()
        sel = np.flatnonzero(c != 0.0)
        if sel.size == 0:
            return None
        p = self.pairs
        assert p is not None
        G = np.concatenate([self._Ti[sel], -self._Tj[sel]], axis=2)  # (m, 2, 12)
        gt = np.einsum("mij,mi->mj", G, self._tangent[sel])
        gn = np.einsum("mij,mi->mj", G, p.normal[sel])
        Ke = -c[sel, None, None] * gt[:, :, None] * gn[:, None, :]
        cb = self.ctx.cell_blocks
        local = np.arange(6)
        dofs = np.concatenate([cb[p.slave_cell[sel]][:, None] * 6 + local,
                               cb[p.master_cell[sel]][:, None] * 6 + local], axis=1)
        rows = np.broadcast_to(dofs[:, :, None], Ke.shape).ravel().astype(np.int32)
        cols = np.broadcast_to(dofs[:, None, :], Ke.shape).ravel().astype(np.int32)
        return rows, cols, Ke.ravel()

    def surface_cells(self) -> npt.NDArray[np.int32]:
        """The cells whose unknowns the term reads: the cells of the active sides (sorted).

        Detection reads them, and every contact joins two of them.
        """
        return np.unique(self.surface.cells[self.surface.active]).astype(np.int32)

    def closed_springs(self) -> ClosedContacts:
        r"""The closed contacts as two-cell springs: the matrix of :meth:`add_contact_matrix`.

        With :math:`G = [T_i(X_p), -T_j(X_c)]` (2×12, Eq. 2 at the slave vertex and at its
        projection on the master edge) and the step's frozen n, t, a contact's rows are
        :math:`U = [G^T n, G^T t]^T` (2×12); its matrix is :math:`U^T C U` and its force
        (:meth:`internal_force`) :math:`U^T C (U a + d_0)`, with
        :math:`C = \begin{bmatrix} k_n & 0 \\ -c_f & k_s \end{bmatrix}` [N/mm] (row: force
        along n, t; column: opening along n, t): k_n when closed, k_s when locked, and
        the friction coefficient c_f = μ k_n s of a sliding contact (its force c_f g
        along t), and :math:`d_0 = (g_{ref}, \xi_{ref} - \xi_{anchor})` [mm].
        """
        if self.pairs is None or self.pairs.size == 0:
            return ClosedContacts(np.zeros((0, 2), np.int32), np.zeros((0, 2, 12)),
                                  np.zeros((0, 2, 2)), np.zeros((0, 2)),
                                  np.zeros(0, np.int64))
        sel = np.flatnonzero(self.states != OPEN)
        p = self.pairs
        G = np.concatenate([self._Ti[sel], -self._Tj[sel]], axis=2)  # (m, 2, 12)
        U = np.stack([np.einsum("mij,mi->mj", G, p.normal[sel]),
                      np.einsum("mij,mi->mj", G, self._tangent[sel])], axis=1)
        C = np.zeros((sel.size, 2, 2))
        C[:, 0, 0] = self.law.k_normal
        C[:, 1, 1] = np.where(self.states[sel] == LOCKED, self.law.k_shear, 0.0)
        C[:, 1, 0] = -self._friction_coefficient()[sel]
        cells = np.column_stack([p.slave_cell[sel], p.master_cell[sel]]).astype(np.int32)
        offsets = np.column_stack([self._g_ref[sel], self._xi_ref[sel] - self._anchor[sel]])
        return ClosedContacts(cells, U, C, offsets, sel.astype(np.int64))

    def internal_force(self, unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """``K_c a − f_c`` [N] on the local DOFs for the frozen states."""
        f = np.zeros(self.ctx.num_local_dofs)
        if self.pairs is None or self.pairs.size == 0:
            return f
        cu = self.ctx.cell_unknowns(unknowns)
        n, t = self.pairs.normal, self._tangent
        closed = self.states != OPEN
        locked = self.states == LOCKED
        fn = np.where(closed, self.law.k_normal * self._gap(cu), 0.0)  # on the slave, along n
        fs = np.where(locked, self.law.k_shear * (self._xi(cu) - self._anchor), 0.0)
        fs = fs - self._friction(cu)  # friction acts on the slave: −F_t in K a − f
        F = fn[:, None] * n + fs[:, None] * t
        cb = self.ctx.cell_blocks
        add_cell_vectors(f, cb, self.pairs.slave_cell, np.einsum("nij,ni->nj", self._Ti, F))
        add_cell_vectors(f, cb, self.pairs.master_cell, -np.einsum("nij,ni->nj", self._Tj, F))
        return f

    # -- open–close ----------------------------------------------------------------------
    def check(self, unknowns: npt.NDArray[np.float64]) -> int:
        """Apply the open–close decision at ``unknowns``; return the number of changes.

        A sliding contact whose assumed slip direction changed counts as a change too.

        Chattering guard: a contact whose state has changed :attr:`flip_limit` times in
        this step is frozen closed and sliding (no penetration; friction, when any, at the
        Coulomb limit), as DDA treats faces that keep opening and closing at a crack tip.
        The largest tension such a contact carries is reported (``max_frozen_tension``).
        With :attr:`freeze_chattering` off such contacts are counted in
        :attr:`chattering` instead (the stepper cuts the step).
        """
        self.open_close_iterations += 1
        if self.pairs is None or self.pairs.size == 0:
            return self._reduce_changes(0, 0)  # the same collective as the ranks with pairs
        cu = self.ctx.cell_unknowns(unknowns)
        gap, xi = self._gap(cu), self._xi(cu)
        trial_shear = -self.law.k_shear * (xi - self._anchor)
        result = next_states(
            self.law, self.states, self.slip_sign, gap, trial_shear, xi - self.xi_start,
            self.pairs.edge_length,
        )
        relock = (result.states == LOCKED) & (self.states == SLIDING)
        self._anchor[relock] = xi[relock]
        newly_locked = (result.states == LOCKED) & (self.states == OPEN)
        self._anchor[newly_locked] = self.xi_start[newly_locked]
        new_states = result.states.copy()
        flipped = new_states != self.states
        self._flips += flipped
        frozen = self._flips >= self.flip_limit
        chattering = 0
        if not self.freeze_chattering:
            chattering = int(np.count_nonzero(frozen))
            frozen[:] = False
        new_states[frozen] = SLIDING
        self.frozen |= frozen
        sign_changed = int(np.count_nonzero((result.slip_sign != self.slip_sign) & ~frozen))
        changed = int(np.count_nonzero(new_states != self.states))
        tension = np.where(frozen & (gap > 0), self.law.k_normal * gap, 0.0)
        self.max_frozen_tension = max(self.max_frozen_tension, float(tension.max(initial=0.0)))
        result = result._replace(states=new_states, changed=changed)
        resigned = not np.array_equal(result.slip_sign, self.slip_sign)
        self.states, self.slip_sign = result.states, result.slip_sign
        self.normal_force = np.maximum(-self.law.k_normal * gap, 0.0) * (self.states != OPEN)
        changes = result.changed + sign_changed
        if changes:
            self.mark_changed()
        elif resigned:  # a frozen contact's slip direction: its friction force changed
            self.version += 1
        return self._reduce_changes(changes, chattering)

    def _reduce_changes(self, changes: int, chattering: int) -> int:
        """Sum the changes and the unfrozen chattering contacts over the ranks (collective).

        Sets :attr:`chattering`; returns the changes.
        """
        total = allreduce_array(self.ctx.comm, np.array([changes, chattering]))
        self.chattering = int(total[1])
        return int(total[0])

    def stiffen(self, factor: float) -> None:
        """Raise the penalty stiffnesses by ``factor`` (DDA's remedy for deep penetration).

        Locked contacts keep their shear force: ξ_anchor moves toward ξ_start by 1/factor.
        """
        self._anchor = self.xi_start + (self._anchor - self.xi_start) / factor
        self._committed_anchor = self.xi_start + (self._committed_anchor - self.xi_start) / factor
        self.law = self.law._replace(k_normal=self.law.k_normal * factor,
                                     k_shear=self.law.k_shear * factor)
        self.penalty_increases += 1
        self.mark_changed()

    def penetration(self, unknowns: npt.NDArray[np.float64]) -> float:
        """Largest penetration −g [mm] of the closed contacts, 0 when none (collective)."""
        from mpi4py import MPI

        local = 0.0
        if self.pairs is not None and self.pairs.size:
            gap = self._gap(self.ctx.cell_unknowns(unknowns))
            closed = self.states != OPEN
            if np.any(closed):
                local = float(max(0.0, -gap[closed].min()))
        return float(self.ctx.comm.allreduce(local, op=MPI.MAX))

    def commit(self, unknowns: npt.NDArray[np.float64]) -> None:
        """Accept the step: store states and shear forces per location, add friction work.

        Then the faces of interfaces whose cohesive springs failed in this step join the
        contact surface; their contacts start sliding in the next step (module 4).
        """
        self.surface.just_opened[:] = False
        self._open_failed_interfaces()
        self.max_penetration = max(self.max_penetration, self.penetration(unknowns))
        size = 0 if self.pairs is None else self.pairs.size
        if (self.ctx.comm.allreduce(size) if self._layout is not None else size) == 0:
            return
        assert self.pairs is not None
        self.frozen_contacts += int(np.count_nonzero(self.frozen))
        cu = self.ctx.cell_unknowns(unknowns)
        xi = self._xi(cu)
        slip = xi - self.xi_start
        # −F_t·slip where friction opposes the slip: what it took from the motion. A frozen
        # contact's force may run along its slip and do work on the motion instead: that
        # is not dissipation and is not booked (the energy balance shows it as a gain)
        self._friction_work += float(np.sum(np.maximum(-self._friction(cu) * slip, 0.0)))
        shear = np.where(self.states == LOCKED, -self.law.k_shear * (xi - self._anchor), 0.0)
        loc = self.pairs.location
        self._loc_state[:] = OPEN  # locations without a contact this step are open
        self._loc_shear[:] = 0.0
        self._loc_sign[:] = 0.0
        self._loc_state[loc] = self.states
        self._loc_shear[loc] = shear
        self._loc_sign[loc] = self.slip_sign
        if self._layout is not None:  # a location's next winner may be on another rank
            self._share_committed(loc, shear)

    def _share_committed(self, loc: npt.NDArray[np.int64],
                         shear: npt.NDArray[np.float64]) -> None:
        """Write every rank's committed contact states into this rank's locations."""
        values = np.column_stack([self.states, shear, self.slip_sign])
        ids, got = share_location_states(self.ctx.comm, self._location_keys[loc], values,
                                         self._location_keys)
        self._loc_state[ids] = got[:, 0].astype(np.int8)
        self._loc_shear[ids] = got[:, 1]
        self._loc_sign[ids] = got[:, 2]

    def missed_penetration(self, unknowns: npt.NDArray[np.float64]) -> float:
        """Deepest penetration [mm] at ``unknowns`` of a vertex without a closed contact.

        Contacts are detected at the step start within the search distance; a vertex
        that moves farther in one step passes into a side nobody watches (no contact
        force, no penetration check). This detects again at ``unknowns`` (the end of the
        step), with the search window widened by twice the largest vertex displacement
        of the step, and returns the deepest penetration of a vertex location without
        a closed contact of this step, 0 when none (collective). Paper Sec. 6, module 3:
        a step that penetrates is repeated with a smaller time step.
        """
        from mpi4py import MPI

        topo = self.ctx.topology
        cu = self.ctx.cell_unknowns(unknowns)
        start = self._start_cu
        moved = 0.0
        if start is not None and self.surface.size:
            cells = self.surface.cells
            X = self.surface.ends.reshape(-1, 2)
            c2 = np.repeat(cells, 2)
            du = evaluate_displacement(X, topo.centroids[c2], cu[c2] - start[c2])
            moved = float(np.sqrt(np.max(np.einsum("ij,ij->i", du, du), initial=0.0)))
        end = self._detect(cu, self.search_distance + 2.0 * moved)
        local = 0.0
        if end.size:
            watched = (self.pairs.location[self.states != OPEN] if self.pairs is not None
                       else np.zeros(0, np.int64))
            missed = ~np.isin(end.location, watched)
            local = float(max(0.0, -end.gap[missed].min(initial=0.0)))
        return float(self.ctx.comm.allreduce(local, op=MPI.MAX))

    def reset_trial(self) -> None:
        """Return to the states at the start of the step (a failed attempt)."""
        self.states = self._committed_states.copy()
        self.slip_sign = self._committed_sign.copy()
        self._anchor = self._committed_anchor.copy()
        self.normal_force = self._committed_normal.copy()
        self._flips[:] = 0
        self.frozen[:] = False
        self.mark_changed()

    # -- checkpoints (cdbbm_fx.run.checkpoint) -------------------------------------------
    def state_dict(self) -> dict[str, npt.NDArray[Any]]:
        """The committed contact state: per vertex location, the surface, the penalty."""
        pattern = np.array(sorted(self._pattern), dtype=np.int64).reshape(-1, 2)
        return {
            "loc_state": self._loc_state.copy(), "loc_shear": self._loc_shear.copy(),
            "loc_sign": self._loc_sign.copy(),
            "active": self.surface.active.copy(), "just_opened": self.surface.just_opened.copy(),
            "law": np.array([self.law.k_normal, self.law.k_shear]),
            "stats": np.array([self._friction_work, self.max_penetration,
                               self.max_frozen_tension]),
            "counters": np.array([self.open_close_iterations, self.detections,
                                  self.pattern_rebuilds, self.penalty_increases,
                                  self.frozen_contacts], dtype=np.int64),
            "pattern": pattern,
        }

    def load_state_dict(self, state: Any) -> None:
        """Restore :meth:`state_dict` (before the run builds its matrices)."""
        if np.asarray(state["loc_state"]).shape != self._loc_state.shape:
            raise ValueError("checkpoint: the contact surface differs from this scene's")
        self._loc_state = np.array(state["loc_state"], dtype=np.int8)
        self._loc_shear = np.array(state["loc_shear"], dtype=np.float64)
        self._loc_sign = np.array(state["loc_sign"], dtype=np.float64)
        self.surface.active = np.array(state["active"], dtype=bool)
        self.surface.just_opened = np.array(state["just_opened"], dtype=bool)
        k_n, k_s = (float(v) for v in state["law"])
        self.law = self.law._replace(k_normal=k_n, k_shear=k_s)
        self._friction_work, self.max_penetration, self.max_frozen_tension = (
            float(v) for v in state["stats"])
        (self.open_close_iterations, self.detections, self.pattern_rebuilds,
         self.penalty_increases, self.frozen_contacts) = (int(v) for v in state["counters"])
        self._pattern = {(int(a), int(b)) for a, b in np.asarray(state["pattern"])}
        self.pairs = None
        self.mark_changed()

    # -- measures ------------------------------------------------------------------------
    @override
    def energy(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        """Strain energy of the closed contact springs [N·mm]."""
        if self.pairs is None or self.pairs.size == 0:
            return 0.0
        cu = self.ctx.cell_unknowns(unknowns)
        closed, locked = self.states != OPEN, self.states == LOCKED
        g, xi = self._gap(cu), self._xi(cu)
        e = 0.5 * self.law.k_normal * np.sum(g[closed] ** 2)
        e += 0.5 * self.law.k_shear * np.sum((xi - self._anchor)[locked] ** 2)
        return float(e)

    def chatter_report(self) -> dict[str, float]:
        """Chattering guard: frozen contacts (summed over steps), largest tension [N].

        Collective.
        """
        from mpi4py import MPI

        comm = self.ctx.comm
        return {"frozen_contacts": int(comm.allreduce(self.frozen_contacts)),
                "max_frozen_tension": float(comm.allreduce(self.max_frozen_tension,
                                                           op=MPI.MAX))}

    def friction_dissipation(self) -> float:
        """Work dissipated by friction so far [N·mm] (collective)."""
        return float(self.ctx.comm.allreduce(self._friction_work))

    def counts(self) -> dict[str, int]:
        """Number of contacts per state in this step, over all ranks (collective)."""
        s = self.states if self.pairs is not None else np.zeros(0, np.int8)
        local = np.array([np.count_nonzero(s == state) for state in (OPEN, SLIDING, LOCKED)])
        total = allreduce_array(self.ctx.comm, local)
        return {"open": int(total[0]), "sliding": int(total[1]), "locked": int(total[2])}

    def total_normal_force(self) -> float:
        """Sum of the closed contacts' normal forces [N] over all ranks (collective)."""
        _, forces = self.normal_forces()
        return float(self.ctx.comm.allreduce(float(forces.sum())))

    def normal_forces(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Positions [mm] (slave vertices) and normal forces [N] of this rank's contacts."""
        if self.pairs is None:
            return np.zeros((0, 2)), np.zeros(0)
        closed = self.states != OPEN
        return self.pairs.slave_point[closed], self.normal_force[closed]

    @override
    def describe(self) -> dict[str, Any]:
        return {
            "sides": int(self.surface.size),
            "k_normal": self.law.k_normal,
            "k_shear": self.law.k_shear,
            "penalty_increases": self.penalty_increases,
            "friction": self.law.friction,
            "search_distance": self.search_distance,
            "penetration_tolerance": self.penetration_tolerance,
        }
