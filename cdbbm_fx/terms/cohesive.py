# SPDX-License-Identifier: MIT
"""Cohesive springs of the potential-fracture region (paper Secs. 4–5, Eqs. 16–36).

A cohesive spring joins sub-blocks i = ``cells[:, 0]`` and j = ``cells[:, 1]`` at a point
of their shared edge, with the edge's unit normal n (from i to j) and tangent t. In the
small-displacement form used here (the geometry is not updated) the openings of Eqs. 17–27,
linearised as the paper does, are the normal and tangential components of the relative
displacement of the two sub-blocks at the spring point,

    δ_n = n · (u_j − u_i),   δ_s = t · (u_j − u_i),    u = T(x) a (Eq. 1),

so the spring matrices of Eqs. 28–30 are ``k_n e eᵀ + k_s g gᵀ`` with ``e = nᵀ(T_j, −T_i)``
and ``g = tᵀ(T_j, −T_i)`` — the point-spring algebra of :mod:`cdbbm_fx.subblocks.springs`.

Eqs. 31–33 as extracted mix stresses and spring stiffnesses. Here the law
(:mod:`cdbbm_fx.laws.bilinear`) works per unit area and every spring force carries its tributary
area explicitly: ``A = ℓ · B`` (tributary length ℓ times the thickness B), so
``k = A · k_sec`` [N/mm] and ``F = A · t`` [N]. The initial stiffness per area follows
Eq. 32 (``k_r0 = E B r`` per spring, i.e. ``K_n0 = E/dy``, ``K_s0 = G/dy`` per area; for an
orthotropic ply the modulus normal to the crack, E2, and G12) unless
``cohesive.normal_stiffness`` / ``shear_stiffness`` are set. The mixed-mode criterion is
Eq. 35's power law or Benzeggagh–Kenane's (``cohesive.criterion = bk``).

A failed spring is removed (zero stiffness in both directions) and its interface becomes a
crack face; compression across it is then contact's job (``effects.contact``).
"""

from __future__ import annotations

from typing import Any, ClassVar, override

import numpy as np
import numpy.typing as npt

from cdbbm_fx.laws.bilinear import (
    CohesiveState,
    MixedModeCriterion,
    MixedModeLaw,
    ModeMix,
    book_failures,
    dissipated_energy_density,
    evaluate_cohesive,
    failure_progress,
    rank_maximum,
)
from cdbbm_fx.laws.elastic import create_elastic_law
from cdbbm_fx.scene import Scene
from cdbbm_fx.subblocks.context import SubBlockContext
from cdbbm_fx.subblocks.springs import (
    SpringSet,
    add_cell_vectors,
    compute_spring_displacements,
    create_spring_matrix_entries,
    split_normal_shear,
)
from cdbbm_fx.terms.base import Operator
from cdbbm_fx.terms.spring_term import SpringTermBase, add_coo_to_petsc

__all__ = ["CohesiveTerm", "create_cohesive_law", "create_cohesive_springs"]


def create_cohesive_law(scene: Scene) -> MixedModeLaw:
    """The mixed-mode law of the scene (``cohesive.*``), per unit area.

    The stiffness is ``cohesive.normal_stiffness`` / ``shear_stiffness`` where set, else
    Eq. 32's rule shared with the FE reference
    (:meth:`~cdbbm_fx.laws.elastic.ElasticLaw.interface_stiffness` on the setup's
    ``interface_spacing``). Pure Python: :func:`cdbbm_fx.validation.check_cdbbm_scene`
    builds it before any mesh.

    Raises:
        ValueError: The parameters give no valid law (the message names them).
    """
    c, setup = scene.cohesive, scene.setup
    kn, ks = create_elastic_law(scene.material).interface_stiffness(
        setup.interface_spacing, setup.interface_normal_axis)
    return MixedModeLaw.from_parameters(
        sigma_c=c.sigma_c,
        tau_c=c.tau_c,
        G_Ic=c.G_Ic,
        G_IIc=c.G_IIc,
        normal_stiffness=c.normal_stiffness or kn,
        shear_stiffness=c.shear_stiffness or ks,
        criterion=MixedModeCriterion.from_name(c.criterion),
        compression_after_failure=False,
        coupled=c.mixed_mode == "coupled",
        bk_eta=c.bk_eta,
        mode_mix=ModeMix.from_name(c.mode_mix),
    )


def create_cohesive_springs(
    ctx: SubBlockContext, facet_mask: npt.NDArray[np.bool_], law: MixedModeLaw
) -> tuple[SpringSet, npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Cohesive springs on the interior facets of ``facet_mask`` that this rank assembles.

    Returns:
        The springs (at initial stiffness), their tributary areas [mm²] and how far along
        the crack path (x for the beams, y for the TPB) the edge each spring sits on
        reaches [mm] (for the crack length).
    """
    interior = ctx.topology.interior
    idx = np.flatnonzero(facet_mask & interior.assemble)
    B = ctx.thickness
    cells, normals, ends = interior.cells[idx], interior.normals[idx], interior.points[idx]
    # the crack grows along the setup's crack path (x for the beams, y for the TPB)
    along = ctx.setup.crack.along if ctx.setup.crack is not None else 0
    reach = ends[:, :, along].max(axis=1)
    if ctx.scene.cohesive.layout == "vertex":
        cells = np.repeat(cells, 2, axis=0)
        normals = np.repeat(normals, 2, axis=0)
        points = ends.reshape(-1, 2)
        areas = np.repeat(0.5 * interior.lengths[idx] * B, 2)
        reach = points[:, along].copy()
    else:
        points = interior.midpoints[idx]
        areas = interior.lengths[idx] * B
    springs = SpringSet(
        cells.astype(np.int32), points, normals,
        areas * law.normal.stiffness, areas * law.shear.stiffness,
    )
    return springs, areas, reach


class CohesiveTerm(SpringTermBase):
    """Cohesive springs with a bilinear law, irreversible damage and failure.

    The committed history (:attr:`state`) changes only in :meth:`commit`; within a step,
    :meth:`update` evaluates the law for trial openings and sets the secant stiffness.
    """

    name: ClassVar[str] = "cohesive"
    operator: ClassVar[Operator] = Operator.STIFFNESS

    def __init__(
        self,
        ctx: SubBlockContext,
        springs: SpringSet,
        areas: npt.NDArray[np.float64],
        reach: npt.NDArray[np.float64],
        law: MixedModeLaw,
    ) -> None:
        super().__init__(ctx, springs)
        self.law = law
        self.areas = areas
        self.reach = reach
        self.initial = springs
        self._committed_springs = springs
        self.state = CohesiveState.intact(springs.size)
        self.trial = self.state.copy()
        self.damage = np.zeros(springs.size)
        self.flip_limit = 2  # branch switches before a spring keeps its secant
        self._reset_flips()
        self._count = ctx.comm.allreduce(springs.size)
        #: the energy mode mix's collective maximum over the ranks (evaluate_cohesive)
        self._reduce_max = rank_maximum(law, ctx.comm)
        if self._count == 0:
            raise ValueError(
                "effects.cohesive is on but the potential-fracture region is empty: no "
                "interface carries a cohesive spring (check regions.fracture / "
                "regions.fracture_facets)"
            )

    # -- kinematics ---------------------------------------------------------------------
    def openings(
        self, unknowns: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Normal and shear openings δ_n, δ_s [mm] (Eqs. 22 and 26, linearised)."""
        d = compute_spring_displacements(
            self.initial, self.ctx.topology.centroids, self.ctx.cell_unknowns(unknowns),
            operators=self.operators,
        )  # d = u_i − u_j, openings are measured from i to j
        normal, shear = split_normal_shear(self.initial.normals, d)
        return -normal, -shear

    # -- law ------------------------------------------------------------------------------
    def update(self, unknowns: npt.NDArray[np.float64], *, monotone: bool = True) -> float:
        """Evaluate the law for the openings of ``unknowns`` and set the secant stiffness.

        Args:
            unknowns: Local DOF array.
            monotone: Within a step, never let a history fall below the previous trial
                (the monotone secant iteration: damage only grows, so it terminates).

        Returns:
            The largest change of a spring's secant stiffness, as a fraction of its initial
            stiffness (0 when nothing changed). Newly failed springs count as 1.
        """
        return self.update_at(*self.openings(unknowns), monotone=monotone)

    def update_at(self, normal: npt.NDArray[np.float64], shear: npt.NDArray[np.float64], *,
                  monotone: bool = True) -> float:
        """:meth:`update` at given openings δ_n, δ_s [mm] of this rank's springs (collective)."""
        base = self.trial if monotone else self.state
        # failure energies are booked once, for the accepted trial (commit)
        response, trial = evaluate_cohesive(self.law, normal, shear, base, book_failures=False,
                                            reduce_max=self._reduce_max)
        trial.failed |= self.state.failed
        kn = np.where(trial.failed, 0.0, self.areas * response.normal_secant)
        ks = np.where(trial.failed, 0.0, self.areas * response.shear_secant)
        # compression of an intact spring stays at the initial stiffness (no softening)
        change = np.zeros(self.springs.size)
        if self.springs.size:
            change = np.maximum(
                np.abs(kn - self.springs.k_normal) / self.initial.k_normal,
                np.abs(ks - self.springs.k_shear) / self.initial.k_shear,
            )
        self.springs = self.springs._replace(k_normal=kn, k_shear=ks, k_normal_shear=None,
                                             k_shear_normal=None)
        self._entries = None
        self.trial = trial
        self.damage = np.where(trial.failed, 1.0, response.damage)
        local = float(change.max()) if change.size else 0.0
        from mpi4py import MPI

        return float(self.ctx.comm.allreduce(local, op=MPI.MAX))

    def linearize(self, unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Newton linearisation at ``unknowns`` from the committed history.

        Sets the spring stiffnesses to the consistent tangent (softening slope for loading
        springs, secant otherwise, zero once failed) and returns the local force vector
        ``q = f_int(a) − K_0 a`` [N] of the springs: their internal force minus the linear
        force at the initial stiffness already inside the base matrix.
        """
        fn, fs = self.linearize_at(*self.openings(unknowns))
        n = self.initial.normals
        t = np.column_stack([-n[:, 1], n[:, 0]])
        force = fn[:, None] * n + fs[:, None] * t
        return self._scatter_pair_forces(force)

    def linearize_at(self, normal: npt.NDArray[np.float64], shear: npt.NDArray[np.float64]
                     ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """:meth:`linearize` at given openings δ_n, δ_s [mm]; the spring forces [N].

        Returns:
            ``F_n = A t_n − k_0n δ_n`` and ``F_s = A t_s − k_0s δ_s`` [N] per spring: the
            force along n and t beyond the linear one of the base matrix (``q`` is
            ``−G_iᵀ F`` on sub-block i and ``+G_jᵀ F`` on j).
        """
        response, trial = evaluate_cohesive(self.law, normal, shear, self.state,
                                            book_failures=False, reduce_max=self._reduce_max)
        trial.failed |= self.state.failed
        failed = trial.failed
        tn = np.where(failed, 0.0, response.normal_traction)
        ts = np.where(failed, 0.0, response.shear_traction)
        self._pending = (response, failed)
        self._pending_points = (normal, shear, tn, ts)
        self._set_newton_stiffness()
        self.trial = trial
        self.damage = np.where(failed, 1.0, response.damage)
        # q_i = −T_iᵀ (F_n n + F_s t), q_j = +T_jᵀ (F_n n + F_s t), F = A t − k_0 δ
        fn = self.areas * tn - self.initial.k_normal * normal
        fs = self.areas * ts - self.initial.k_shear * shear
        return fn, fs

    def _set_newton_stiffness(self) -> None:
        response, failed = self._pending
        flipper = self._flips >= self.flip_limit
        kn_t, ks_t = response.normal_tangent, response.shear_tangent
        if np.any(flipper) and self._chord is not None:
            # at a kink the chord through the last two iterates (a 1-D secant/regula-falsi
            # step per spring) converges where neither one-sided tangent does
            cn, cs = self._chord
            kn_t = np.where(flipper, cn, kn_t)
            ks_t = np.where(flipper, cs, ks_t)
        kn = np.where(failed, 0.0, self.areas * kn_t)
        ks = np.where(failed, 0.0, self.areas * ks_t)
        cross: dict[str, Any] = {"k_normal_shear": None, "k_shear_normal": None}
        if self.law.coupled:  # its off-diagonal tangent (zero for the paper's law)
            ns, sn = response.normal_shear_tangent, response.shear_normal_tangent
            assert ns is not None and sn is not None
            keep = ~failed & ~flipper
            cross = {"k_normal_shear": np.where(keep, self.areas * ns, 0.0),
                     "k_shear_normal": np.where(keep, self.areas * sn, 0.0)}
        self.springs = self.springs._replace(k_normal=kn, k_shear=ks, **cross)
        self._entries = None

    def register_iterate(self) -> None:
        """Count branch switches of the current Newton iterate (the last :meth:`linearize`).

        A spring that switches between its softening branch and an elastic one (below
        onset, or unloading) twice within one attempt sits at a kink of the law, where
        Newton 2-cycles; it then gets the chord slope through its last two iterates. The
        residual always uses the exact law, so the converged state is not changed.
        """
        response, _ = self._pending
        softening = (response.normal_tangent != response.normal_secant) | (
            response.shear_tangent != response.shear_secant
        )
        if self._last_softening is not None:
            self._flips += softening != self._last_softening
        self._last_softening = softening
        point = self._pending_points
        if self._last_point is not None:
            chords = []
            for d_new, d_old, t_new, t_old, tangent in zip(
                point[:2], self._last_point[:2], point[2:], self._last_point[2:],
                (response.normal_tangent, response.shear_tangent), strict=True,
            ):
                step = d_new - d_old
                ok = np.abs(step) > 1e-12 * np.maximum(np.abs(d_new), 1e-30)
                chords.append(np.where(ok, (t_new - t_old) / np.where(ok, step, 1.0), tangent))
            self._chord = (chords[0], chords[1])
        self._last_point = point
        self._set_newton_stiffness()

    def _scatter_pair_forces(self, force: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        blocks = self.ctx.cell_blocks
        ci, cj = self.initial.cells[:, 0], self.initial.cells[:, 1]
        Ti, Tj = self.operators
        fi = -np.einsum("nki,nk->ni", Ti, force)
        fj = np.einsum("nki,nk->ni", Tj, force)
        q = np.zeros(self.ctx.num_local_dofs)
        add_cell_vectors(q, blocks, ci, fi)
        add_cell_vectors(q, blocks, cj, fj)
        return q

    @override
    def energy(self, unknowns: npt.NDArray[np.float64], time: float) -> float:
        """Elastic energy ``Σ A ½ (t_n δ_n + t_s δ_s)`` [N·mm] of the intact springs.

        Unloading goes to the origin, so the stored energy of a spring is half its
        traction times its opening (committed history).
        """
        normal, shear = self.openings(unknowns)
        response, _ = evaluate_cohesive(self.law, normal, shear, self.state)
        alive = ~self.state.failed
        density = 0.5 * (response.normal_traction * normal + response.shear_traction * shear)
        return float(np.sum(self.areas[alive] * density[alive]))

    def commit(self) -> None:
        """Accept the trial history (and the stiffness) of the converged step.

        The springs that failed in the step are booked here the work up to their failure
        point on the opening path from the committed state (:func:`book_failures`).
        """
        self.commit_substep()

    def commit_substep(self) -> None:
        """Accept the trial as a point on the path within a step (:mod:`cdbbm_fx.solve.trace`).

        The same as :meth:`commit` for the histories; kept apart so that a step's own
        commit (what observers of accepted steps wrap) happens once per step.
        """
        self.state = book_failures(self.law, self.state, self.trial)
        self._committed_springs = self.springs
        self._reset_flips()

    def reset_trial(self) -> None:
        """Discard the trial history (a failed attempt) and restore the committed stiffness."""
        self.trial = self.state.copy()
        self.springs = self._committed_springs
        self._entries = None
        self._reset_flips()

    def snapshot(self) -> tuple[Any, ...]:
        """The trial history and stiffness, to come back to with :meth:`restore`."""
        return (self.trial.copy(), self.springs, self.damage.copy())

    def restore(self, snapshot: tuple[Any, ...]) -> None:
        """Go back to a :meth:`snapshot` of this step (the committed history is untouched)."""
        trial, springs, damage = snapshot
        self.trial, self.springs, self.damage = trial.copy(), springs, damage.copy()
        self._entries = None
        self._reset_flips()

    def save_committed(self) -> tuple[CohesiveState, SpringSet]:
        """The committed history and stiffness, for :meth:`restore_committed`.

        A snap-back trace (:mod:`cdbbm_fx.solve.trace`) commits its sub-steps; if it fails,
        the step goes back to where it started.
        """
        return self.state.copy(), self._committed_springs

    def restore_committed(self, saved: tuple[CohesiveState, SpringSet]) -> None:
        """Go back to a :meth:`save_committed` state (and discard the trial)."""
        state, springs = saved
        self.state, self._committed_springs = state.copy(), springs
        self.reset_trial()

    def committed_progress(self) -> npt.NDArray[np.float64]:
        """How near each intact spring is to failure at its committed state, −1 if failed.

        The criterion value (Eq. 35 for the paper's law, the damage for the coupled law):
        1 at failure, growing monotonically with the opening history.
        """
        return failure_progress(self.law, self.state)

    def nonlinear_springs(self) -> npt.NDArray[np.bool_]:
        """This rank's springs whose stiffness or force is not the initial linear law's.

        A spring outside this mask has its initial stiffness and the force ``k_0 δ`` of the
        base matrix (:mod:`cdbbm_fx.solve.condensed` gives it no columns).
        """
        s, i = self.springs, self.initial
        mask = ((s.k_normal != i.k_normal) | (s.k_shear != i.k_shear) | self.trial.failed
                | self.state.failed | (self.damage > 0.0))
        for cross in (s.k_normal_shear, s.k_shear_normal):
            if cross is not None:
                mask |= cross != 0.0
        return np.asarray(mask, dtype=np.bool_)

    def newly_failed_count(self) -> int:
        """Springs failed in the trial but not in the committed state (all ranks)."""
        local = int(np.count_nonzero(self.trial.failed & ~self.state.failed))
        return int(self.ctx.comm.allreduce(local))

    def begin_attempt(self) -> None:
        """Start a Newton attempt from the committed state (branch-switch counts)."""
        self._reset_flips()

    def _reset_flips(self) -> None:
        self._flips = np.zeros(self.springs.size, dtype=np.int64)
        self._last_softening: npt.NDArray[np.bool_] | None = None
        self._last_point: tuple[npt.NDArray[np.float64], ...] | None = None
        self._chord: tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | None = None

    # -- checkpoints (cdbbm_fx.run.checkpoint) -------------------------------------------
    def state_dict(self) -> dict[str, npt.NDArray[Any]]:
        """Committed histories, failed flags, damage and stiffness of this rank's springs."""
        st = self.state
        return {
            "kappa_normal": st.kappa_normal.copy(),
            "kappa_shear": st.kappa_shear.copy(),
            "failed": st.failed.copy(),
            "failure_energy": np.asarray(st.failure_energy).copy(),
            "normal_opening": np.asarray(st.normal_opening).copy(),
            "shear_opening": np.asarray(st.shear_opening).copy(),
            "coupled_damage": np.asarray(st.damage).copy(),
            "coupled_dissipated": np.asarray(st.dissipated).copy(),
            "damage": self.damage.copy(),
            "k_normal": np.asarray(self._committed_springs.k_normal).copy(),
            "k_shear": np.asarray(self._committed_springs.k_shear).copy(),
        }

    def load_state_dict(self, state: Any) -> None:
        """Restore :meth:`state_dict`.

        The stepper's :meth:`reset_trial` then applies the committed stiffness: its base
        matrix is assembled with the initial one first, as in a fresh run.
        """
        n = self.springs.size
        if state["failed"].shape != (n,):
            raise ValueError(f"cohesive checkpoint holds {state['failed'].shape[0]} springs, "
                             f"this rank has {n}")
        self.state = CohesiveState(
            state["kappa_normal"], state["kappa_shear"], state["failed"],
            state["failure_energy"], state["normal_opening"], state["shear_opening"],
            state["coupled_damage"], state["coupled_dissipated"],
        )
        self.trial = self.state.copy()
        self.damage = np.array(state["damage"], dtype=np.float64)
        self._committed_springs = self.initial._replace(
            k_normal=np.array(state["k_normal"]), k_shear=np.array(state["k_shear"])
        )
        self.springs = self.initial  # until reset_trial: the base matrix holds K_0
        self._entries = None
        self._reset_flips()

    # -- matrices -------------------------------------------------------------------------
    def add_matrix_change(self, A: Any, reference: SpringSet) -> None:
        """Add (current − reference) spring matrices to ``A`` (same sparsity pattern)."""
        def cross(name: str) -> npt.NDArray[np.float64] | None:
            now, ref = getattr(self.springs, name), getattr(reference, name)
            if now is None and ref is None:
                return None
            return (0.0 if now is None else now) - (0.0 if ref is None else ref)

        delta = self.springs._replace(
            k_normal=self.springs.k_normal - reference.k_normal,
            k_shear=self.springs.k_shear - reference.k_shear,
            k_normal_shear=cross("k_normal_shear"), k_shear_normal=cross("k_shear_normal"),
        )
        entries = create_spring_matrix_entries(
            delta, self.ctx.topology.centroids, self.ctx.cell_blocks
        )
        add_coo_to_petsc(A, *entries, self.ctx.num_local_dofs)

    @override
    def coupled_cells(self) -> npt.NDArray[np.int32]:
        return self.initial.cells

    # -- measures -------------------------------------------------------------------------
    def dissipated_energy(self) -> float:
        """Energy dissipated so far by all springs [N·mm] (committed history; collective)."""
        local = float(np.sum(self.areas * dissipated_energy_density(self.law, self.state)))
        return float(self.ctx.comm.allreduce(local))

    def process_zone_energy(self) -> float:
        """Energy dissipated by the damaged springs that have not failed [N·mm] (collective).

        The process zone ahead of the crack tip: it counts in :meth:`dissipated_energy`
        but not in the crack length of :meth:`crack_tip_x`.
        """
        density = dissipated_energy_density(self.law, self.state)
        local = float(np.sum(self.areas[~self.state.failed] * density[~self.state.failed]))
        return float(self.ctx.comm.allreduce(local))

    def counts(self) -> tuple[int, int]:
        """(damaged but intact, failed) spring counts over all ranks (committed)."""
        failed = self.state.failed
        damaged = (self.damage > 0.0) & ~failed
        local = np.array([np.count_nonzero(damaged), np.count_nonzero(failed)])
        from cdbbm_fx._mpi import allreduce_array

        total = allreduce_array(self.ctx.comm, local)
        return int(total[0]), int(total[1])

    def crack_tip_x(self, a0: float) -> float:
        """Furthest point along the crack path a failed spring's edge reaches [mm], or a0.

        Collective.
        """
        failed = self.state.failed
        local = float(self.reach[failed].max()) if np.any(failed) else a0
        from mpi4py import MPI

        return max(a0, float(self.ctx.comm.allreduce(local, op=MPI.MAX)))

    @override
    def describe(self) -> dict[str, Any]:
        c = self.ctx.scene.cohesive
        return {
            "springs": self._count,
            "layout": c.layout,
            "criterion": c.criterion,
            "bk_eta": c.bk_eta if c.criterion == "bk" else None,
            "K_n0": self.law.normal.stiffness,
            "K_s0": self.law.shear.stiffness,
            "normal_final_opening": self.law.normal.final_opening,
            "shear_final_opening": self.law.shear.final_opening,
        }
