# SPDX-License-Identifier: MIT
r"""The FE reference's Newton iterations condensed onto the pairs that change (serial).

The bulk is linear and only node pairs change, so, like the CDBBM's condensed solve
(:mod:`cdbbm_fx.solve.condensed`), a Newton iteration is done on a few coefficients
instead of the mesh's unknowns. A *reference* operator

.. math::

    A_0 = K_b + \sum_p \tilde e_p^T K^0_p \tilde e_p, \qquad
    \tilde e_p = [\tilde e_{p,n}, \tilde e_{p,s}]

(:math:`K_b` the bulk with its Dirichlet rows, :math:`K^0_p` a 2×2 block per pair [N/mm],
:math:`\tilde e_{p,n}, \tilde e_{p,s}` the pair's unit relative-displacement force
vectors, normal and tangent, zero on fixed DOFs: the openings are
:math:`\delta_p = \tilde e_p^T u`) is factorized once per reference, and every iterate is
kept as coefficients ``c`` over force columns :math:`B = [\rho \mid \hat f \mid E]` [N] and
their solutions :math:`X = A_0^{-1} B` [mm]:

- :math:`\rho = A_0 u_0` (the step start where the reference was made, its X column
  :math:`u_0` itself: no solve);
- :math:`\hat f`, the load pattern;
- :math:`E`: two columns :math:`\tilde e_{p,n}, \tilde e_{p,s}` per *active* pair, one
  whose force has left :math:`K^0_p\delta_p` or whose operator block differs from
  :math:`K^0_p` (it stays active until the next reference).

With :math:`u = Xc`, :math:`A_0 u = Bc`, so the residual of :mod:`reference_fem.newton`
is, exactly,

.. math::

    r = K_b u + f_s(u) - \lambda\hat f
      = B c - \lambda\hat f + \sum_{p\ \mathrm{active}} \tilde e_p\,(f_p(\delta_p)
        - K^0_p\delta_p),

the inactive pairs' terms being zero (:math:`f_p = K^0_p\delta_p`), and the openings of
every pair are :math:`\delta = W c` with the probes :math:`W = \tilde e^T X`, computed once
per column. The operator of an iteration is :math:`A = A_0 + \tilde E\,C\,\tilde E^T`,
:math:`C` the active pairs' blocks minus the reference's (full 2×2 with the coupled
law's cross terms), and Sherman–Morrison–Woodbury solves it in coefficient space:

.. math::

    A^{-1} B c = X\bigl(c - S\,(I + C W_{EE})^{-1} C\,W_E c\bigr)

(:math:`S` puts the result on the E columns). An iteration thus costs products of size
(pairs) × (columns) and a dense solve of twice the active pairs; ``u = Xc`` is formed
once per Newton solve, at its end. The norm of r is that of the sparse force vector
:math:`Bc` (exact, formed: the mesh's size, a few flops per unknown).

**References.** The first is made at the probe's start (u = 0): each pair at the block
of its law there (tangent equal to secant: the intact springs at their initial
stiffness, open contacts at zero). A step start where more than :data:`MAX_DROPPED`
active pairs have become linear again (failed and open far behind the tip, contacts that
closed for good) makes a new one there: each linear pair at its tangent (failed open: 0,
closed contact: the penalty), each other pair at its secant; its X columns are made
again (one factorization and one batch of column solves). The reference's blocks,
:math:`u_0` and the batches of activated pairs, in order, are what a checkpoint keeps:
a resume refactorizes the same operator and solves the same batches (bit for bit).

A pair that becomes active takes with it the inactive pairs within
:data:`PREACTIVATION_SPACINGS` pair spacings (the crack's next pairs): fewer, larger
batches of column solves.

**On the full-space path.** In exact arithmetic the iterates are those of the Newton on
u. Two things keep them so in floating point: the openings of an iterate are computed the
same way to the last bit every time (:meth:`CondensedPairs.openings`; a spring that is
loading at its history's kink, δ = κ, must still be loading at the next step's start, and
a new reference's state column takes the openings its history was made with), and an
iterate whose openings are no deformation of the specimen (:data:`WILD_OPENING`) is not
given columns. Measured (docs/reference_fem.md, Sec. 2): the same steps as the Woodbury
path on u, loads within 2e-8 of the peak.

Serial only (the columns are dense on one process): under MPI the FE keeps
:class:`~reference_fem.algebra.PairSystem`'s direct path.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import numpy.typing as npt

from cdbbm_fx.laws.bilinear import CohesiveState
from cdbbm_fx.solve.lowrank import SpringDirections, solve_columns, spring_blocks

from .interface import SpringResponse

__all__ = ["MAX_DROPPED", "PREACTIVATION_SPACINGS", "WILD_OPENING", "CondensedPairs",
           "CondensedStep"]

FloatArray = npt.NDArray[np.float64]

#: A step start makes a new reference when more active pairs than this are linear again.
MAX_DROPPED = 96
#: Inactive pairs within this many pair spacings of a pair that becomes active join it.
PREACTIVATION_SPACINGS = 4.0
#: Openings beyond this many crack-line lengths (at least 1 mm) are no deformation of
#: the specimen (a singular dissipation predictor gives 1e8 mm): such an iterate gets no
#: columns and an infinite residual, so the solve stops and the step is cut (on u the
#: solve stagnates from it and is cut too).
WILD_OPENING = 1e3
#: Relative mismatch of a pair's force from its reference block's beyond which it is
#: active (round-off of ``A (k δ)`` against ``(A k) δ`` is below).
FORCE_TOLERANCE = 1e-12


class _Reference:
    """The factorized reference operator and its columns (one per :meth:`rebuild`)."""

    def __init__(self, blocks: tuple[FloatArray, ...], state_u: FloatArray | None,
                 state_openings: FloatArray) -> None:
        self.blocks = blocks  # (k_n, k_s, k_ns, k_sn) per pair [N/mm]
        self.state_u = state_u  # u_0 of the state column [mm], or None (u_0 = 0)
        self.state_openings = state_openings  # its probes (δ_n of every pair, then δ_s)
        self.batches: list[npt.NDArray[np.int64]] = []


class CondensedPairs:
    """The condensed space of a :class:`~reference_fem.algebra.PairSystem` (module doc).

    Args:
        system: The pair system (bulk matrix, springs, load pattern, operator to fill).
        directions: The pairs' ``ẽ_n, ẽ_s`` on their four DOFs (fixed DOFs zero).
        ksp: A serial direct-solver KSP to factorize the references with.

    Attributes:
        factorizations: References factorized.
        column_solves: Columns solved (the batches' sizes, two per pair).
        solves: Woodbury solves in coefficient space.
    """

    def __init__(self, system: Any, directions: SpringDirections, ksp: Any) -> None:
        self.system = system
        self.springs = system.springs
        self.ksp = ksp
        self._dofs, self._normal, self._shear = (directions.dofs, directions.normal,
                                                 directions.shear)
        self.num_pairs = m = self.springs.size
        self.num_local = system.n_local
        x = np.sort(self.springs.pairs.x)
        gaps = np.diff(x)
        gaps = gaps[gaps > 0.0]
        self.spacing = float(np.median(gaps)) if gaps.size else 0.0
        self._wild_opening = WILD_OPENING * max(float(x[-1] - x[0]) if x.size else 0.0, 1.0)
        self.wild = False  # the last evaluate's iterate is wild (WILD_OPENING)
        self._fhat = np.array(system.fhat.x.array, copy=True)
        self.factorizations = 0
        self.column_solves = 0
        self.solves = 0
        self.ref: _Reference | None = None
        self.pair_column = np.full(m, -1, dtype=np.int64)
        self.size = 0
        self._X = np.zeros((self.num_local, 0), order="F")
        self._W = np.zeros((2 * m, 0), order="F")
        self._g = np.zeros(0)  # f̂ᵀX per column
        self._forces: list[Any] = []
        self._force_matrix: Any = None
        self.fhat_column = -1
        # (formed u, its coefficients) of the last solves' start and end (a step's start)
        self._known: list[tuple[FloatArray, FloatArray]] = []

    # -- references ---------------------------------------------------------------------
    def rebuild(self, u: FloatArray | None, state: CohesiveState,
                openings: tuple[FloatArray, FloatArray] | None = None) -> FloatArray:
        """Make a reference at the displacement ``u`` (None: zero) of history ``state``.

        Args:
            u: The displacement [mm] (local array), or None for zero.
            state: The converged history at ``u``.
            openings: The openings ``state`` was made with, if not ``u``'s own: they
                become the state column's probes, so that a spring that was loading at
                the kink (δ = κ) still is, to the last bit.

        Returns:
            The coefficients of ``u`` over the new columns.
        """
        if openings is None:
            openings = ((np.zeros(self.num_pairs), np.zeros(self.num_pairs)) if u is None
                        else self.springs.openings(u))
        dn, ds = openings
        resp = self.springs.evaluate_openings(dn, ds, state)
        linear = _linear(resp)
        kn = np.where(linear, resp.normal_tangent, resp.normal_secant)
        ks = np.where(linear, resp.shear_tangent, resp.shear_secant)
        zero = np.zeros_like(kn)
        blocks = (kn, ks, zero, zero.copy())
        state_u = None if u is None or not np.any(u) else np.array(u, copy=True)
        self._factor(_Reference(blocks, state_u, np.concatenate([dn, ds])))
        self.activate(np.flatnonzero(~linear), preactivate=False)
        return self._coefficients_of_state()

    def _factor(self, ref: _Reference) -> None:
        """Factorize ``ref``'s operator and make its fixed columns (ρ, f̂)."""
        import scipy.sparse as sp

        t = time.perf_counter()
        system = self.system
        kn, ks, kns, ksn = ref.blocks
        cross = (kns, ksn) if self.springs.law.coupled else None
        # the LU of A in place: A is filled again only by the next reference (the column
        # solves use the factor matrix itself)
        system._fill_operator(self.springs.stiffness_values(
            None, kn, ks, cross=cross)[system._keep])  # type: ignore[arg-type]
        self.ksp.setOperators(system.A)
        self.ksp.setUp()
        self.factorizations += 1
        system.timings["factorize"] += time.perf_counter() - t
        self.ref = ref
        self.pair_column[:] = -1
        self.size = 0
        self._forces, self._force_matrix = [], None
        self._known = []
        if ref.state_u is not None:
            rho = system.A.createVecLeft()
            u0 = system.A.createVecRight()
            u0.array[:] = ref.state_u[: u0.getLocalSize()]
            system.A.mult(u0, rho)
            force = np.array(rho.array, copy=True)
            force[system.constrained[: force.size]] = 0.0
            rho.destroy()
            u0.destroy()
            self._append(sp.csc_matrix(force[:, None]), ref.state_u[:, None])
            self._W[:, 0] = ref.state_openings  # ẽᵀu_0 as the history saw it (rebuild)
        self.fhat_column = self.size
        fhat = self._fhat[: system.n_owned, None]
        self._append(sp.csc_matrix(fhat), self._solve(fhat))

    def _coefficients_of_state(self) -> FloatArray:
        c = np.zeros(self.size)
        assert self.ref is not None
        if self.ref.state_u is not None:
            c[0] = 1.0
        return c

    def start(self, u: FloatArray, state: CohesiveState) -> FloatArray:
        """The coefficients of a step start ``u`` (a new reference where one pays).

        ``u`` must be the start or the end of one of the last solves (or zero), else it
        becomes the state column of a new reference.
        """
        if self.ref is None:
            c = self.rebuild(u if np.any(u) else None, state)
        elif not np.any(u):
            c = np.zeros(self.size)
        else:
            known = [self.pad(k) for v, k in self._known if np.array_equal(v, u)]
            if not known:
                c = self.rebuild(u, state)
            elif self._dropped(c := known[0], state) > MAX_DROPPED:
                c = self.rebuild(u, state, self.openings(c))
        self._known = [(np.array(u, copy=True), c.copy())]
        return c

    def _dropped(self, c: FloatArray, state: CohesiveState) -> int:
        """Active pairs that are linear at ``c`` (a new reference would drop them)."""
        resp = self.springs.evaluate_openings(*self.openings(c), state)
        return int(np.count_nonzero((self.pair_column >= 0) & _linear(resp)))

    def finish(self, c: FloatArray, u: Any) -> None:
        """Form ``u = X c`` into the Function ``u`` (a solve's end; remembered)."""
        c = self.pad(c)
        u.x.array[:] = self._X[:, : self.size] @ c
        self._known = [*self._known[:1], (np.array(u.x.array, copy=True), c.copy())]

    # -- columns ------------------------------------------------------------------------
    def pad(self, c: FloatArray) -> FloatArray:
        """``c`` with zeros for the columns added since it was made."""
        return c if c.size == self.size else np.concatenate([c, np.zeros(self.size - c.size)])

    def activate(self, pairs: npt.NDArray[np.int64], *, preactivate: bool = True) -> None:
        """Give ``pairs`` (and, with ``preactivate``, their inactive neighbours) columns."""
        import scipy.sparse as sp

        new = np.zeros(self.num_pairs, dtype=np.bool_)
        new[pairs] = True
        new &= self.pair_column < 0
        if not np.any(new):
            return
        radius = PREACTIVATION_SPACINGS * self.spacing
        if preactivate and radius > 0.0:
            x = self.springs.pairs.x
            near = np.abs(x[:, None] - x[None, new]).min(axis=1)
            new |= (self.pair_column < 0) & (near <= radius * (1.0 + 1e-9))
        batch = np.flatnonzero(new).astype(np.int64)
        assert self.ref is not None
        self.ref.batches.append(batch)
        j = batch.size
        n_owned = self.system.n_owned
        E = np.zeros((n_owned, 2 * j))
        dofs = self._dofs[batch]
        cols = np.repeat(2 * np.arange(j), dofs.shape[1])
        np.add.at(E, (dofs.ravel(), cols), self._normal[batch].ravel())
        np.add.at(E, (dofs.ravel(), cols + 1), self._shear[batch].ravel())
        self.pair_column[batch] = self.size + 2 * np.arange(j)
        self._append(sp.csc_matrix(E), self._solve(E))

    def _solve(self, forces: FloatArray) -> FloatArray:
        t = time.perf_counter()
        x = solve_columns(self.ksp, forces)
        self.column_solves += forces.shape[1]
        self.system.timings["solve"] += time.perf_counter() - t
        return x

    def _append(self, force: Any, x: FloatArray) -> None:
        """Append force columns (sparse, owned rows) and their solutions X (local)."""
        k, j = self.size, x.shape[1]
        if k + j > self._X.shape[1]:
            new = max(k + j, 2 * self._X.shape[1], 16)
            X, W, g = self._X, self._W, self._g
            self._X = np.zeros((self.num_local, new), order="F")
            self._W = np.zeros((W.shape[0], new), order="F")
            self._g = np.zeros(new)
            self._X[:, :k], self._W[:, :k], self._g[:k] = X[:, :k], W[:, :k], g[:k]
        self._X[:, k:k + j] = x
        xd = x[self._dofs]  # (pairs, 4, j)
        m = self.num_pairs
        self._W[:m, k:k + j] = np.einsum("pd,pdc->pc", self._normal, xd)
        self._W[m:, k:k + j] = np.einsum("pd,pdc->pc", self._shear, xd)
        self._g[k:k + j] = self._fhat @ x
        self._forces.append(force)
        self._force_matrix = None
        self.size = k + j

    # -- what an iteration needs -------------------------------------------------------
    def openings(self, c: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Openings ``(δ_n, δ_s)`` of every pair at ``X c`` (mm).

        The product runs over ``c``'s columns up to its last nonzero, so an iterate gives
        the same openings to the last bit however many columns were added since (the
        history a step starts from was made with them).
        """
        nz = np.flatnonzero(c)
        k = int(nz[-1]) + 1 if nz.size else 0
        w = self._W[:, :k] @ c[:k]
        return w[: self.num_pairs], w[self.num_pairs:]

    def functional(self, c_vector: Any) -> FloatArray:
        """``cᵀX`` over the current columns for a vector c (None: f̂)."""
        if c_vector is None:
            return self._g[: self.size]
        c = c_vector.x.array
        nz = np.flatnonzero(c)
        return c[nz] @ self._X[nz, : self.size]

    def force_norm(self, c: FloatArray) -> float:
        """``‖B c‖₂`` (N), formed sparsely."""
        import scipy.sparse as sp

        if self._force_matrix is None:
            self._force_matrix = sp.hstack(self._forces, format="csr")
        return float(np.linalg.norm(self._force_matrix @ c))

    def evaluate(self, c: FloatArray, state: CohesiveState) -> SpringResponse:
        """The springs at ``X c``; pairs that left their reference block become active."""
        t = time.perf_counter()
        dn, ds = self.openings(c)
        resp = self.springs.evaluate_openings(dn, ds, state)
        self.system.timings["springs"] += time.perf_counter() - t
        assert self.ref is not None
        self.wild = bool(max(np.max(np.abs(dn), initial=0.0),
                             np.max(np.abs(ds), initial=0.0)) > self._wild_opening)
        if self.wild:  # no deformation of the specimen: no columns for it (residual: inf)
            return resp
        kn, ks, _, _ = self.ref.blocks  # the reference has no cross terms (rebuild)
        n = self.num_pairs
        fn, fs = resp.force_value[:n], resp.force_value[2 * n: 3 * n]
        off = ((resp.normal_tangent != kn) | (resp.shear_tangent != ks)
               | (resp.normal_shear_tangent != 0.0) | (resp.shear_normal_tangent != 0.0)
               | _mismatch(fn, kn * dn) | _mismatch(fs, ks * ds))
        self.activate(np.flatnonzero(off & (self.pair_column < 0)))
        return resp

    def residual(self, c: FloatArray, lam: float, resp: SpringResponse
                 ) -> tuple[FloatArray, float]:
        """Coefficients of ``r = K_b u + f_s − λ f̂`` at ``u = X c`` and ‖r‖ (N)."""
        t = time.perf_counter()
        c = self.pad(c)
        assert self.ref is not None
        if self.wild:
            return c, float("inf")
        kn, ks, kns, ksn = self.ref.blocks
        r = c.copy()
        r[self.fhat_column] -= lam
        act = np.flatnonzero(self.pair_column >= 0)
        if act.size:
            dn, ds = self.openings(c)
            n = self.num_pairs
            col = self.pair_column[act]
            fn, fs = resp.force_value[:n][act], resp.force_value[2 * n: 3 * n][act]
            r[col] += fn - (kn[act] * dn[act] + kns[act] * ds[act])
            r[col + 1] += fs - (ksn[act] * dn[act] + ks[act] * ds[act])
        norm = self.force_norm(r)
        self.system.timings["residual"] += time.perf_counter() - t
        return r, norm

    def solve(self, blocks: tuple[FloatArray, ...], rhs: list[FloatArray]) -> list[FloatArray]:
        """``A⁻¹ B c`` for each ``c`` in ``rhs``, A with these pair ``blocks`` (module doc)."""
        t = time.perf_counter()
        assert self.ref is not None
        diff = [b - b0 for b, b0 in zip(blocks, self.ref.blocks, strict=True)]
        changed = np.flatnonzero(np.any(np.array(diff) != 0.0, axis=0))
        columns = self.column_solves
        t_columns = self.system.timings["solve"]
        self.activate(changed[self.pair_column[changed] < 0])
        if self.column_solves != columns:  # timed as solve by _solve already
            t += self.system.timings["solve"] - t_columns
        out = [self.pad(c).copy() for c in rhs]
        act = np.flatnonzero(self.pair_column >= 0)
        if act.size:
            n = self.num_pairs
            rows = np.empty(2 * act.size, dtype=np.int64)
            rows[0::2], rows[1::2] = act, n + act
            cols = np.empty(2 * act.size, dtype=np.int64)
            cols[0::2] = self.pair_column[act]
            cols[1::2] = cols[0::2] + 1
            C = spring_blocks(diff[0][act], diff[1][act], diff[2][act], diff[3][act])
            F = self._W[np.ix_(rows, cols)]
            w = self._W[rows, : self.size] @ np.column_stack(out)
            delta = np.linalg.solve(np.eye(cols.size) + C @ F, C @ w)
            for k, c in enumerate(out):
                c[cols] -= delta[:, k]
        self.solves += len(rhs)
        self.system.timings["solve"] += time.perf_counter() - t
        return out

    # -- checkpoints --------------------------------------------------------------------
    def state(self) -> dict[str, npt.NDArray[Any]]:
        """The reference's blocks, its u_0, the batches and the last solve's end."""
        if self.ref is None:
            return {}
        sizes = np.array([b.size for b in self.ref.batches], dtype=np.int64)
        out = {"condensed_blocks": np.array(self.ref.blocks),
               "condensed_openings": self.ref.state_openings.copy(),
               "condensed_batches": (np.concatenate(self.ref.batches) if sizes.size
                                     else np.zeros(0, dtype=np.int64)),
               "condensed_sizes": sizes,
               "condensed_point": self._known[-1][1].copy() if self._known
               else np.zeros(self.size)}
        if self.ref.state_u is not None:
            out["condensed_u0"] = self.ref.state_u.copy()
        return out

    def replay(self, state: Any) -> None:
        """Rebuild :meth:`state`: the same factorization and columns, bit for bit."""
        blocks = tuple(np.array(b, copy=True) for b in np.asarray(state["condensed_blocks"]))
        u0 = np.array(state["condensed_u0"]) if "condensed_u0" in state else None
        self._factor(_Reference(blocks, u0, np.array(state["condensed_openings"])))
        sizes = np.asarray(state["condensed_sizes"], dtype=np.int64)
        batches = np.asarray(state["condensed_batches"], dtype=np.int64)
        for batch in np.split(batches, np.cumsum(sizes)[:-1]) if sizes.size else []:
            self.activate(batch, preactivate=False)
        c = self.pad(np.asarray(state["condensed_point"], dtype=np.float64))
        self._known = [(self._X[:, : self.size] @ c, c)]


def _linear(resp: SpringResponse) -> npt.NDArray[np.bool_]:
    """Pairs whose law is linear at this response: tangent = secant, no cross terms."""
    return ((resp.normal_tangent == resp.normal_secant)
            & (resp.shear_tangent == resp.shear_secant)
            & (resp.normal_shear_tangent == 0.0) & (resp.shear_normal_tangent == 0.0))


def _mismatch(f: FloatArray, g: FloatArray) -> npt.NDArray[np.bool_]:
    return np.abs(f - g) > FORCE_TOLERANCE * (np.abs(f) + np.abs(g))


class CondensedStep:
    """One Newton solve of :func:`reference_fem.newton.solve_step` in coefficient space.

    Args:
        space: The condensed space.
        u: Displacement Function at the start (formed again at :meth:`finish`).
        state: Converged cohesive history.
        functional: The constraint's vector c (None: f̂).
    """

    def __init__(self, space: CondensedPairs, u: Any, state: CohesiveState,
                 functional: Any) -> None:
        self.space, self.u, self._functional = space, u, functional
        self.x = space.start(u.x.array, state)
        self.fhat_norm = space.system.fhat_norm
        self._r = np.zeros(0)
        self._blocks: tuple[FloatArray, ...] | None = None
        self._g: FloatArray | None = None

    def _row(self) -> FloatArray:
        if self._g is None or self._g.size != self.space.size:
            self._g = self.space.functional(self._functional)
        return self._g

    def iterate(self) -> FloatArray:
        """The current iterate's coefficients (a copy)."""
        self.x = self.space.pad(self.x)
        return self.x.copy()

    def set_iterate(self, x: FloatArray) -> None:
        """Move to the iterate ``x``."""
        self.x = x

    def measure(self) -> float:
        """``cᵀu`` at the iterate (mm or -)."""
        x = self.space.pad(self.x)
        return float(self._row() @ x)

    def evaluate(self, state: CohesiveState) -> SpringResponse:
        """The springs at the iterate."""
        return self.space.evaluate(self.x, state)

    def residual(self, lam: float, resp: SpringResponse) -> float:
        """The residual at the iterate (kept for :meth:`solve`); its norm (N)."""
        self._r, norm = self.space.residual(self.x, lam, resp)
        return norm

    def openings(self) -> tuple[FloatArray, FloatArray]:
        """Openings of every pair at the iterate (mm)."""
        return self.space.openings(self.space.pad(self.x))

    def assemble_operator(self, resp: SpringResponse, normal: FloatArray | None = None,
                          shear: FloatArray | None = None) -> None:
        """The operator's pair blocks: consistent tangent unless stiffnesses are given."""
        consistent = normal is None and shear is None
        kn = resp.normal_tangent if normal is None else normal
        ks = resp.shear_tangent if shear is None else shear
        zero = np.zeros_like(kn)
        self._blocks = (np.asarray(kn, dtype=np.float64), np.asarray(ks, dtype=np.float64),
                        resp.normal_shear_tangent if consistent else zero,
                        resp.shear_normal_tangent if consistent else zero)

    def solve(self) -> tuple[bool, FloatArray, FloatArray, float, float]:
        """``a = A⁻¹f̂``, ``b = A⁻¹r`` and ``cᵀa``, ``cᵀb``; whether both are finite."""
        assert self._blocks is not None, "assemble_operator() first"
        space = self.space
        try:
            fhat = np.zeros(space.size)
            fhat[space.fhat_column] = 1.0
            a, b = space.solve(self._blocks, [fhat, self._r])
        except (np.linalg.LinAlgError, RuntimeError):
            return False, self.x, self.x, 0.0, 0.0
        g = self._row()
        ok = bool(np.all(np.isfinite(a)) and np.all(np.isfinite(b)))
        self.x = space.pad(self.x)
        return ok, a, b, float(g @ a), float(g @ b)

    def finish(self) -> None:
        """Form the iterate into the Function ``u``."""
        self.space.finish(self.x, self.u)
