# SPDX-License-Identifier: MIT
r"""Node pairs on the split crack line and their cohesive and contact springs.

The crack line is normal to the coordinate ``axis`` (:attr:`SplitMesh.crack_line
<reference_fem.mesh.SplitMesh>`): its normal is :math:`n = e_{axis}`, its tangent
:math:`t = e_{1-axis}`. For the beams' y = 0, :math:`n = e_y`, :math:`t = e_x`; for the
TPB's x = S/2, :math:`n = e_x`, :math:`t = e_y`.

**Pairs** (:func:`locate_node_pairs`). Every displacement node of the minus ("lower")
side on the crack line has a coincident node of the plus ("upper") side. Pairs are
matched by their coordinate along the line on each rank (no mesh numbering is assumed);
the rank that owns the lower node assembles the pair. The global pair count is checked
against the number of lower crack-line nodes.

**Tributary areas** are the consistent nodal weights :math:`A_i = B\int_\Gamma N_i\,ds`,
assembled by dolfinx over the lower crack-line facets: for Q1/P1, ``h/2`` from each
adjacent edge of length h; for Q2/P2, ``h/6`` (vertices) and ``4h/6`` (mid-side nodes),
the Simpson weights, from each edge. They are assembled separately over the bonded
ligament (along the line beyond a0: cohesive area) and the pre-crack (before a0: contact
area), so the tip pair at a0 carries half of its weight in each.

**Springs** (:class:`InterfaceSprings`). A pair's normal and shear openings are the jumps
:math:`\delta_n = (u^+ - u^-)\cdot n`, :math:`\delta_s = (u^+ - u^-)\cdot t` (plus minus
minus side; the beams' :math:`u_y^+ - u_y^-` and :math:`u_x^+ - u_x^-`). The cohesive
energy is :math:`A\,\phi(\delta_n, \delta_s)` with the shared bilinear law and mixed-mode
criterion (:func:`cdbbm_fx.laws.bilinear.evaluate_cohesive`, paper Eqs. 31–36); failed springs
keep only the compressive normal penalty (the law's ``compression_after_failure``).
Pre-cracked area carries only the compressive penalty :math:`t_n = K_c\min(\delta_n, 0)`,
frictionless. All arrays are vectorised over pairs; there is no Python loop per pair.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx._compat import import_dolfinx
from cdbbm_fx.laws.bilinear import (
    CohesiveResponse,
    CohesiveState,
    MixedModeLaw,
    dissipated_energy_density,
    evaluate_cohesive,
    failure_progress,
    opening_direction,
    rank_maximum,
)

from .mesh import LOWER_BONDED, LOWER_CRACKED, UPPER_BONDED, UPPER_CRACKED, SplitMesh

__all__ = [
    "InterfaceSprings",
    "NodePairs",
    "OpeningControl",
    "SpringResponse",
    "compute_tributary_areas",
    "locate_node_pairs",
    "match_by_coordinate",
    "opening_functional",
]

IntArray = npt.NDArray[np.int32]
FloatArray = npt.NDArray[np.float64]


class NodePairs(NamedTuple):
    """Node pairs assembled on this rank, arrays of shape ``(n,)``.

    Attributes:
        lower: Local blocked DOF index of the minus-side node (int32).
        upper: Local blocked DOF index of the plus-side node (int32).
        x: Coordinate of the pair along the crack line (mm): x for the beams' y = 0, y
            for the TPB's x = S/2.
        area_cohesive: Tributary area on the bonded ligament (mm²).
        area_contact: Tributary area on the pre-crack (mm²).
        num_global: Number of pairs over all ranks.
        normal_axis: The coordinate normal to the crack line (0: x, 1: y): the normal
            opening is the jump of this displacement component, the shear opening that
            of the other.
    """

    lower: IntArray
    upper: IntArray
    x: FloatArray
    area_cohesive: FloatArray
    area_contact: FloatArray
    num_global: int
    normal_axis: int = 1


def match_by_coordinate(
    x_lower: FloatArray, x_upper: FloatArray, tol: float
) -> npt.NDArray[np.int64]:
    """For each lower position, the index of the upper position that coincides with it.

    Args:
        x_lower: Positions of the lower nodes, shape ``(m,)`` (mm).
        x_upper: Positions of the upper nodes, shape ``(k,)`` (mm).
        tol: Largest distance of coincident nodes (mm).

    Returns:
        Indices into ``x_upper``, shape ``(m,)``; -1 where no upper node lies within
        ``tol``.
    """
    order = np.argsort(x_upper, kind="stable")
    xs = x_upper[order]
    if xs.size == 0:
        return np.full(x_lower.shape, -1, dtype=np.int64)
    pos = np.clip(np.searchsorted(xs, x_lower), 0, xs.size - 1)
    left = np.clip(pos - 1, 0, xs.size - 1)
    best = np.where(np.abs(xs[left] - x_lower) < np.abs(xs[pos] - x_lower), left, pos)
    out = order[best].astype(np.int64)
    out[np.abs(xs[best] - x_lower) > tol] = -1
    return out


def compute_tributary_areas(V: Any, split: SplitMesh, thickness: float) -> dict[int, FloatArray]:
    """Consistent tributary areas ``B∫N_i ds`` per blocked DOF, for each interface tag.

    Args:
        V: The vector displacement space.
        split: The split mesh with its facet tags.
        thickness: Out-of-plane thickness B (mm).

    Returns:
        ``{tag: area}`` for the four interface tags; each array has one value per local
        (owned and ghost) DOF block (mm²), zero off that part of the interface.
    """
    import_dolfinx()
    import ufl
    from dolfinx import fem, la

    v = ufl.TestFunction(V)
    ds = ufl.Measure("ds", domain=split.msh, subdomain_data=split.facet_tags)
    c = split.crack_line[0]  # any one component gives the scalar weights; the normal one
    out = {}
    for tag in (LOWER_BONDED, LOWER_CRACKED, UPPER_BONDED, UPPER_CRACKED):
        form = fem.form(fem.Constant(split.msh, np.float64(thickness)) * v[c] * ds(tag))
        vec = fem.assemble_vector(form)
        vec.scatter_reverse(la.InsertMode.add)
        vec.scatter_forward()
        out[tag] = vec.array.reshape(-1, 2)[:, c].copy()
    return out


def locate_node_pairs(V: Any, split: SplitMesh, thickness: float) -> NodePairs:
    """Find the coincident node pairs of the crack line and their tributary areas.

    Collective. Pairs are matched by their coordinate along the line on each rank among
    the local crack-line DOFs of each side; a pair is kept by the rank that owns its
    lower (minus-side) node.

    Args:
        V: The vector displacement space (blocked, block size 2).
        split: The split mesh.
        thickness: Out-of-plane thickness B (mm).

    Returns:
        The pairs assembled on this rank.

    Raises:
        RuntimeError: If an owned lower node has no coincident upper node on this rank,
            or the global pair count differs from the number of lower crack-line nodes.
    """
    import_dolfinx()
    from dolfinx import fem

    msh, tags = split.msh, split.facet_tags
    axis, position = split.crack_line
    along = 1 - axis
    fdim = msh.topology.dim - 1
    lower_facets = tags.indices[np.isin(tags.values, (LOWER_BONDED, LOWER_CRACKED))]
    upper_facets = tags.indices[np.isin(tags.values, (UPPER_BONDED, UPPER_CRACKED))]
    lower = fem.locate_dofs_topological(V, fdim, lower_facets)
    upper = fem.locate_dofs_topological(V, fdim, upper_facets)
    coords = V.tabulate_dof_coordinates()
    match = match_by_coordinate(coords[lower, along], coords[upper, along], split.tolerance)
    n_owned = V.dofmap.index_map.size_local
    owned = lower < n_owned
    if np.any(owned & (match < 0)):
        bad = coords[lower[owned & (match < 0)][0], :2]
        raise RuntimeError(
            f"rank {msh.comm.rank}: the crack-line node at {bad} of the minus side has no "
            "coincident plus-side node on this rank (the split mesh or its partition is "
            "wrong)"
        )
    keep = owned & (match >= 0)
    lo = lower[keep].astype(np.int32)
    up = upper[match[keep]].astype(np.int32)
    if np.any(np.abs(coords[lo, axis] - position) > split.tolerance) or np.any(
        np.abs(coords[up, :2] - coords[lo, :2]) > split.tolerance
    ):
        raise RuntimeError(f"node pairs must coincide on the crack line "
                           f"{'xy'[axis]} = {position:g}")
    areas = compute_tributary_areas(V, split, thickness)
    num_global = msh.comm.allreduce(int(lo.size))
    expected = msh.comm.allreduce(int(np.count_nonzero(owned)))
    if num_global != expected:
        raise RuntimeError(
            f"found {num_global} node pairs for {expected} lower crack-line nodes"
        )
    return NodePairs(
        lower=lo,
        upper=up,
        x=coords[lo, along].copy(),
        area_cohesive=areas[LOWER_BONDED][lo],
        area_contact=areas[LOWER_CRACKED][lo],
        num_global=int(num_global),
        normal_axis=int(axis),
    )


class SpringResponse(NamedTuple):
    """Forces, stiffnesses and trial history of all springs for one displacement.

    Per-pair stiffnesses already include the tributary area (N/mm) and, for pairs with
    pre-cracked area, the closed contact penalty.

    Attributes:
        force_value: Internal force entries (N) at :attr:`InterfaceSprings.force_index`,
            shape ``(4 n,)``.
        normal_tangent: Consistent normal stiffness per pair (N/mm), shape ``(n,)``.
        shear_tangent: Consistent shear stiffness per pair (N/mm), shape ``(n,)``.
        normal_secant: Secant normal stiffness per pair (N/mm), shape ``(n,)``.
        shear_secant: Secant shear stiffness per pair (N/mm), shape ``(n,)``.
        normal_shear_tangent: ∂f_n/∂δ_s per pair (N/mm), shape ``(n,)``; nonzero only
            for the coupled law while a spring softens.
        shear_normal_tangent: ∂f_s/∂δ_n per pair (N/mm), shape ``(n,)``.
        trial: Trial history of the cohesive springs.
        cohesive: Response of the cohesive springs (per area).
        loading: Cohesive springs loading on a softening branch (tangent ≠ secant).
        regime: Per pair, bit 0: normal spring softening, bit 1: shear spring softening,
            bit 2: closed (compressed); a change between iterates is a flip.
        stored_energy: Elastic energy stored in the springs on this rank (N·mm).
    """

    force_value: FloatArray
    normal_tangent: FloatArray
    shear_tangent: FloatArray
    normal_secant: FloatArray
    shear_secant: FloatArray
    normal_shear_tangent: FloatArray
    shear_normal_tangent: FloatArray
    trial: CohesiveState
    cohesive: CohesiveResponse
    loading: npt.NDArray[np.bool_]
    regime: npt.NDArray[np.int8]
    stored_energy: float


class InterfaceSprings:
    """Cohesive and contact springs of the node pairs assembled on this rank.

    Args:
        pairs: The node pairs.
        law: The interface law per unit area (shared with the CDBBM).
        contact_stiffness: Compressive penalty per area on pre-cracked area (N/mm³).
        comm: The mesh's communicator: the energy mode mix then takes its sub-interval
            count over every rank's pairs (``reduce_max`` of ``evaluate_cohesive``; every
            rank evaluates its pairs at once).
    """

    def __init__(self, pairs: NodePairs, law: MixedModeLaw, contact_stiffness: float,
                 comm: Any = None) -> None:
        self.pairs = pairs
        self.law = law
        #: the energy mode mix's collective maximum over the ranks (evaluate_cohesive)
        self.reduce_max = rank_maximum(law, comm)
        self.contact_stiffness = float(contact_stiffness)
        self.cohesive = np.flatnonzero(pairs.area_cohesive > 0.0).astype(np.int32)
        self.contact = np.flatnonzero(pairs.area_contact > 0.0).astype(np.int32)
        lo, up = pairs.lower.astype(np.int32), pairs.upper.astype(np.int32)
        n_c = pairs.normal_axis  # unrolled DOF 2·node + component
        s_c = 1 - n_c
        ls, ln, us, un = 2 * lo + s_c, 2 * lo + n_c, 2 * up + s_c, 2 * up + n_c
        self._dofs = (ls, ln, us, un)
        # Force entries: [upper normal, lower normal, upper shear, lower shear] per pair.
        self.force_index = np.concatenate([un, ln, us, ls]).astype(np.int32)
        # Stiffness entries: 2×2 blocks [[k, -k], [-k, k]] on (lower, upper), normal then
        # shear; the coupled law's cross terms (normal force per shear opening and back)
        # add the same blocks between the normal and shear DOFs. The pair's node blocks
        # (block size 2) are in the sparsity pattern either way
        # (algebra.create_pair_matrix).
        rows = [ln, ln, un, un, ls, ls, us, us]
        cols = [ln, un, ln, un, ls, us, ls, us]
        if law.coupled:
            rows += [ln, ln, un, un, ls, ls, us, us]
            cols += [ls, us, ls, us, ln, un, ln, un]
        self.rows = np.concatenate(rows).astype(np.int32)
        self.cols = np.concatenate(cols).astype(np.int32)

    @property
    def size(self) -> int:
        """Number of pairs on this rank."""
        return int(self.pairs.lower.size)

    def initial_state(self) -> CohesiveState:
        """Virgin history of the cohesive springs on this rank."""
        return CohesiveState.intact(int(self.cohesive.size))

    def openings(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Normal and shear openings of all pairs (mm).

        Args:
            u: Local (owned and ghost) unrolled displacement array (mm).

        Returns:
            ``(delta_n, delta_s)``, shape ``(n,)``: upper minus lower, the normal and the
            tangential component.
        """
        ls, ln, us, un = self._dofs
        return u[un] - u[ln], u[us] - u[ls]

    def evaluate(self, u: FloatArray, state: CohesiveState) -> SpringResponse:
        """Forces and stiffnesses for displacement ``u`` from the converged history ``state``.

        Args:
            u: Local unrolled displacement array (mm).
            state: Last converged history of the cohesive springs (not modified).

        Returns:
            The response.
        """
        return self.evaluate_openings(*self.openings(u), state)

    def evaluate_openings(self, dn: FloatArray, ds: FloatArray,
                          state: CohesiveState) -> SpringResponse:
        """:meth:`evaluate` at given openings ``(delta_n, delta_s)`` of every pair (mm).

        The condensed solve (:mod:`reference_fem.condensed`) knows the openings, not u.
        """
        n = self.size
        area = self.pairs.area_cohesive
        c = self.cohesive
        resp, trial = evaluate_cohesive(self.law, dn[c], ds[c], state,
                                        reduce_max=self.reduce_max)
        loading = (resp.normal_tangent != resp.normal_secant) | (
            resp.shear_tangent != resp.shear_secant)
        fn, fs = np.zeros(n), np.zeros(n)
        kn_t, ks_t, kn_s, ks_s = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
        kns_t, ksn_t = np.zeros(n), np.zeros(n)
        fn[c] = area[c] * resp.normal_traction
        fs[c] = area[c] * resp.shear_traction
        kn_t[c] = area[c] * resp.normal_tangent
        ks_t[c] = area[c] * resp.shear_tangent
        kn_s[c] = area[c] * resp.normal_secant
        ks_s[c] = area[c] * resp.shear_secant
        if resp.normal_shear_tangent is not None:
            kns_t[c] = area[c] * resp.normal_shear_tangent
        if resp.shear_normal_tangent is not None:
            ksn_t[c] = area[c] * resp.shear_normal_tangent
        energy = 0.5 * float(np.sum(area[c] * (resp.normal_traction * dn[c]
                                              + resp.shear_traction * ds[c])))
        # Pre-cracked area: frictionless compressive penalty only.
        k = self.contact
        closed = dn[k] < 0.0
        ac = np.where(closed, self.pairs.area_contact[k] * self.contact_stiffness, 0.0)
        fn[k] += ac * dn[k]
        kn_t[k] += ac
        kn_s[k] += ac
        energy += 0.5 * float(np.sum(ac * dn[k] ** 2))
        regime = np.where(dn < 0.0, 4, 0).astype(np.int8)
        regime[c] += (resp.normal_tangent != resp.normal_secant).astype(np.int8)
        regime[c] += 2 * (resp.shear_tangent != resp.shear_secant).astype(np.int8)
        return SpringResponse(
            force_value=np.concatenate([fn, -fn, fs, -fs]),
            normal_tangent=kn_t,
            shear_tangent=ks_t,
            normal_secant=kn_s,
            shear_secant=ks_s,
            normal_shear_tangent=kns_t,
            shear_normal_tangent=ksn_t,
            trial=trial,
            cohesive=resp,
            loading=loading,
            regime=regime,
            stored_energy=energy,
        )

    def stiffness_values(
        self,
        resp: SpringResponse,
        normal: FloatArray | None = None,
        shear: FloatArray | None = None,
        *,
        cross: tuple[FloatArray, FloatArray] | None = None,
    ) -> FloatArray:
        """Stiffness entries at (:attr:`rows`, :attr:`cols`) (N/mm), shape ``(8 n,)``.

        Args:
            resp: The response at the current displacement (None if all are given).
            normal: Normal stiffness per pair (N/mm) to use instead of the consistent
                tangent ``resp.normal_tangent``, or None.
            shear: Same for the shear stiffness.
            cross: The coupled law's ``(k_ns, k_sn)`` per pair (N/mm) to use with
                ``normal`` and ``shear`` (a resumed run's factorized operator), or None.

        Returns:
            The values; with the coupled law, ``(16 n,)`` with the cross terms, which are
            ``cross`` if given, else the consistent ones when neither stiffness is replaced
            and zero otherwise (a secant or chord operator is diagonal per pair).
        """
        kn = resp.normal_tangent if normal is None else normal
        ks = resp.shear_tangent if shear is None else shear
        parts = [kn, -kn, -kn, kn, ks, -ks, -ks, ks]
        if self.law.coupled:
            if cross is not None:
                kns, ksn = cross
            elif normal is None and shear is None:  # the consistent tangent
                kns, ksn = resp.normal_shear_tangent, resp.shear_normal_tangent
            else:
                kns, ksn = np.zeros_like(kn), np.zeros_like(ks)
            parts += [kns, -kns, -kns, kns, ksn, -ksn, -ksn, ksn]
        return np.concatenate(parts)

    def pair_dofs_arrays(self) -> tuple[npt.NDArray[np.int32], ...]:
        """Local unrolled DOFs of every pair, as arrays.

        ``(lower shear, lower normal, upper shear, upper normal)``, like :meth:`pair_dofs`.
        """
        return self._dofs

    def pair_dofs(self, pair: int) -> tuple[int, int, int, int]:
        """Local unrolled DOFs ``(lower shear, lower normal, upper shear, upper normal)``.

        The beams' ``(lower x, lower y, upper x, upper y)`` of pair ``pair``.
        """
        return tuple(int(d[pair]) for d in self._dofs)  # type: ignore[return-value]

    def pair_mask(self, cohesive_mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
        """Lift a mask over cohesive springs to a mask over all pairs."""
        out = np.zeros(self.size, dtype=np.bool_)
        out[self.cohesive] = cohesive_mask
        return out

    def dissipated_energy(self, state: CohesiveState) -> float:
        """Energy dissipated by the cohesive springs on this rank (N·mm)."""
        area = self.pairs.area_cohesive[self.cohesive]
        return float(np.sum(area * dissipated_energy_density(self.law, state)))

    def crack_tip(self, state: CohesiveState, a0: float) -> float:
        """Furthest failed pair on this rank along the crack line, at least ``a0`` (mm).

        A coordinate along the line (:attr:`NodePairs.x`): the crack length for a path that
        starts at 0 (the beams from x = 0, the TPB from y = 0).
        """
        x = self.pairs.x[self.cohesive][state.failed]
        return float(max(a0, float(x.max()) if x.size else a0))

    def failed_count(self, state: CohesiveState) -> int:
        """Number of failed cohesive springs on this rank."""
        return int(np.count_nonzero(state.failed))


class OpeningControl(NamedTuple):
    r"""The opening that an opening-controlled step prescribes (:func:`opening_functional`).

    Attributes:
        functional: The vector :math:`c` with :math:`c^T u` the control spring's
            normalised opening along its direction at the step start (dolfinx Function).
        value: :math:`c^T u` at the step start (-): the equivalent opening
            :math:`r = \sqrt{x_n^2 + x_s^2}`, :math:`x = \delta/\delta_0` per mode.
        final: Estimated :math:`r` at failure along that direction (-), from the pure-mode
            ratios :math:`\rho = \delta_f/\delta_0`:
            :math:`r_f = ((m_n/\rho_n)^2 + (m_s/\rho_s)^2)^{-1/2}`.
        x: Position of the control spring along the crack line (mm).
    """

    functional: Any
    value: float
    final: float
    x: float


def opening_functional(
    springs: InterfaceSprings, u: Any, state: CohesiveState, out: Any
) -> OpeningControl | None:
    r"""The opening of the intact spring nearest to failure, as a linear functional of u.

    Local arc-length control (Alfano & Crisfield 2003): where a short process zone
    makes the load–displacement path snap back at every spring failure, the opening of
    the spring about to fail still grows monotonically and can be prescribed instead of
    a load-point quantity. The spring is the intact cohesive spring with the largest
    criterion value (the coupled law's damage) at ``u``, over all ranks; with the
    normalised openings :math:`x_n = \langle\delta_n\rangle/\delta_{n0}`,
    :math:`x_s = |\delta_s|/\delta_{s0}`, their direction :math:`m = (x_n, x_s)/r` and
    :math:`\sigma = \mathrm{sign}\,\delta_s`, the functional is
    :math:`c^T u = m_n\delta_n/\delta_{n0} + \sigma m_s\delta_s/\delta_{s0}`, which is
    :math:`r` at the start and grows with it along that direction.

    Collective.

    Args:
        springs: The springs on this rank.
        u: Displacement Function at the step start (ghosts up to date).
        state: Converged cohesive history made at ``u`` (its openings are those of u).
        out: Function to hold :math:`c` (overwritten).

    Returns:
        The control, or None when no intact spring has started to soften anywhere.
    """
    from dolfinx import la

    comm = out.function_space.mesh.comm
    law = springs.law
    progress = failure_progress(law, state)  # at the openings of u, where state was made
    k = int(np.argmax(progress)) if progress.size else -1
    local = (-1.0, 0.0, comm.rank)
    if k >= 0 and float(progress[k]) > 0.0:
        local = (float(progress[k]), float(springs.pairs.x[springs.cohesive[k]]), comm.rank)
    best = comm.allreduce(local, op=_max_op())
    if best[0] <= 0.0:
        return None
    out.x.array[:] = 0.0
    info = np.zeros(3)
    if comm.rank == best[2]:
        pair = int(springs.cohesive[k])
        dn, ds = springs.openings(u.x.array)
        wn, ws = opening_direction(law, dn[pair], ds[pair])
        ls, ln, us, un = springs.pair_dofs(pair)
        out.x.array[un] += wn
        out.x.array[ln] -= wn
        out.x.array[us] += ws
        out.x.array[ls] -= ws
        # the direction in onset units, m = (w_n δn0, |w_s| δs0), against the pure-mode
        # ratios ρ = δf/δ0
        mn = wn * law.normal.onset_opening
        ms = abs(ws) * law.shear.onset_opening
        rho_n = law.normal.final_opening / law.normal.onset_opening
        rho_s = law.shear.final_opening / law.shear.onset_opening
        r = float(np.hypot(max(float(dn[pair]), 0.0) / law.normal.onset_opening,
                           float(ds[pair]) / law.shear.onset_opening))  # = cᵀu here
        info[:] = (r, float(np.hypot(mn / rho_n, ms / rho_s)) ** -1, best[1])
    out.x.scatter_reverse(la.InsertMode.add)
    out.x.scatter_forward()
    r, r_final, x = comm.allreduce(info)
    return OpeningControl(out, float(r), float(r_final), float(x))


def _max_op() -> Any:
    from mpi4py import MPI

    return MPI.MAX
