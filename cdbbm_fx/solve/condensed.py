# SPDX-License-Identifier: MIT
r"""Crack growth condensed onto the springs that change: an iteration costs O(springs²).

In a crack-growth step only the cohesive springs change; everything else is the linear
operator :math:`K` [N/mm] of the base matrix (elasticity, bonding springs, supports and
load points, the cohesive springs at their initial stiffness). :math:`K` is factorized
once per run, and every vector of the nonlinear core is kept *exactly* as a short list of
coefficients over a basis of force vectors :math:`B = [P \mid E]` [N] and their solutions
:math:`X = K^{-1} B` [mm]:

- :math:`P`: the fixed parts of the right-hand side (:meth:`TermBase.rhs_parts`: the load
  pattern's penalty force, tractions, body forces), :math:`f(t) = P\,\phi(t)`;
- :math:`E`: two columns per cohesive spring that has left its linear range (an
  *active* spring), :math:`e_n = -G^T n` and :math:`e_t = -G^T t` with
  :math:`G = [T_i(x), -T_j(x)]` (Eqs. 1–2, 28–30): the force of a unit normal and shear
  spring force, whose projections are the openings, :math:`\delta_n = e_n^T a`;
- with contact (serial runs): two columns per sub-block vertex that a closed contact
  uses, the unit point forces :math:`T_c(X)^T e_x, T_c(X)^T e_y` there. A contact's
  spring :math:`U^T C U` (its directions :math:`U = [G^T n, G^T t]^T` change from step to
  step, its frozen state within one: :meth:`ContactTerm.closed_springs`, paper Sec. 2.3)
  lies in the span of the point forces at its slave vertex and at the two ends of its
  master edge whatever its normal and its point on that edge (T is affine in X), so the
  columns are made once per vertex and :mod:`cdbbm_fx.solve.condensed_contact` adds the
  contacts to the Woodbury solve below.

A force vector (b, r, the load rate) is :math:`B c`, a displacement (x, dx) is
:math:`X c`; :math:`K x = B c` holds without round-off of a product. So, with the spring
forces :math:`q(a) = E\,F(\delta)` (:meth:`CohesiveTerm.linearize_at`: :math:`F = A\,t -
k_0 \delta`, zero for a linear spring),

.. math::

    r(x) = b - K x - q(x) = B\,(c_b - c_x) - E\,F(W c_x), \qquad
    W = \begin{bmatrix} e_n^T \\ e_t^T \end{bmatrix}_{\text{all springs}} X,

where the *probes* :math:`W` (the openings of every spring for every column) are computed
once per column. The operator of a solve is :math:`A = K + E\,C\,E^T` with
:math:`C = \partial F/\partial\delta` (2×2 per spring: the changes of the tangent from
the initial stiffness, and the coupled law's cross terms), and Sherman–Morrison–Woodbury
gives

.. math::

    A^{-1} B c = X \bigl(c - S\,(I + C W_{EE})^{-1} C\,W_E\,c\bigr),

:math:`S` putting the result on the E columns and :math:`W_E, W_{EE}` the probe rows of
the active springs (on all columns, on the E columns). A Newton iteration thus costs a
few products of size (number of springs) × (columns) and a dense solve of twice the
active springs; no vector of the mesh's size is touched. In exact arithmetic the iterates
are those of the full-space Newton (:mod:`cdbbm_fx.solve.newton`): the residual norm is
the norm of the force vector :math:`B c` (sparse, computed exactly), and the full vector
is formed only where a caller asks for it (``localForm``: the accepted step's unknowns).

Accuracy: a batch of columns is solved with the LU and refined with float64 residuals
until their componentwise backward error is at the round-off floor (measured: 1e-13 after
the LU, 4e-16 after one sweep on the DCB), so :math:`K X = B` as closely as a float64
product can tell and the residual formula above is the true residual of the formed vector
to the floor the full-space Newton sees. A spring becomes active (two columns) the first
time its stiffness or force leaves the linear law, together with the inactive springs
within :data:`PREACTIVATION_SPACINGS` of it; it stays active. The batches are kept in
order, so a resumed run rebuilds the same columns bit for bit
(:meth:`CondensedSpace.replay`).

Under MPI the columns are distributed like the unknowns (ghosts included, so a rank
computes the openings of its own springs); probes, coefficients and the dense solves are
replicated on every rank, and a batch of columns is one distributed direct solve
(``MatMatSolve``; MUMPS by default).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from enum import Enum, IntEnum
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from cdbbm_fx.solve.lowrank import spring_blocks
from cdbbm_fx.solve.system import SubBlockSystem, TermTimer, check_nonsingular, create_lu_ksp
from cdbbm_fx.subblocks.kinematics import NUM_UNKNOWNS

__all__ = [
    "Batch",
    "CondensedProblem",
    "CondensedSpace",
    "CondensedVector",
    "Kind",
    "LowRankTerms",
    "condensation_applies",
]

#: Refinement sweeps of a batch of columns at most; they stop once a sweep no longer
#: halves the residual (float64 residuals reach the round-off floor ε·‖K‖·‖x‖ in one).
REFINEMENT_SWEEPS = 3
#: A batch that a spring leaving the linear law asks for also takes the inactive springs
#: within this many spring spacings of it (the crack's next springs): fewer, larger
#: batches as the crack advances (a batch is one direct solve; MUMPS' cost per call is
#: several columns').
PREACTIVATION_SPACINGS = 4.0
#: Up to this many springs their spacing is found by brute force, beyond by a k-d tree.
BRUTE_FORCE_SPRINGS = 4000


class Batch(IntEnum):
    """What a batch of columns stands for (the order of batches is a run's history)."""

    SPRINGS = 0  # two columns per cohesive spring (global spring indices)
    POINTS = 1  # two point-force columns per sub-block point (the caller's keys; serial)


class LowRankTerms(NamedTuple):
    r"""Springs other than the cohesive ones in a Woodbury solve, :math:`V D V^T`.

    Each of the p directions is a combination of q columns' force vectors,
    :math:`v = \sum_d u_d\, b_{col_d}` (a contact: the point forces at its three
    vertices, :mod:`cdbbm_fx.solve.condensed_contact`), taken in pairs (n, t).

    Attributes:
        probes: ``(p, k)`` :math:`v^T X` [mm/N]: each direction's opening per column.
        columns: ``(p, q)`` the columns ``col_d``.
        weights: ``(p, q)`` the weights ``u_d``.
        blocks: ``(p/2, 2, 2)`` the 2×2 blocks of D [N/mm] (row: force, column: opening).
    """

    probes: npt.NDArray[np.float64]
    columns: npt.NDArray[np.int64]
    weights: npt.NDArray[np.float64]
    blocks: npt.NDArray[np.float64]


class Kind(Enum):
    """What a condensed vector's coefficients multiply."""

    FORCE = "force"  # B c [N]
    DISP = "displacement"  # X c = K⁻¹ B c [mm]


def condensation_applies(system: SubBlockSystem, contact: Any) -> bool:
    """Whether a quasi-static crack run can be condensed (this module).

    It needs every right-hand side as fixed parts (:meth:`TermBase.rhs_parts`); with
    contact, one rank (the sub-blocks' columns of the contacts are serial: under MPI a
    run with contact takes the full-space GMRES path).
    """
    if contact is not None and system.ctx.comm.size > 1:
        return False
    return all(term.rhs_parts() is not None for term in system.terms)


class _LocalForm:
    """What ``with vector.localForm() as loc`` yields: the formed local array."""

    def __init__(self, array: npt.NDArray[np.float64]) -> None:
        self.array = array


class CondensedVector:
    """A vector of the nonlinear core as coefficients over the space's columns.

    It has the methods of a PETSc ``Vec`` that the core uses (``copy``, ``axpy``,
    ``aypx``, ``scale``, ``set``, ``norm``, ``duplicate``, ``localForm``, ``ghostUpdate``,
    ``destroy``). A new vector is zero and takes the kind of the first vector added to it.

    Args:
        space: The condensed space.
        kind: FORCE or DISP, or None (zero, kind not set).
    """

    __slots__ = ("_c", "kind", "space")

    def __init__(self, space: CondensedSpace, kind: Kind | None = None) -> None:
        self.space = space
        self.kind = kind
        self._c = np.zeros(space.size)

    @property
    def coefficients(self) -> npt.NDArray[np.float64]:
        """The coefficients, padded with zeros to the space's current columns."""
        n = self.space.size
        if self._c.size < n:
            self._c = np.concatenate([self._c, np.zeros(n - self._c.size)])
        return self._c

    @coefficients.setter
    def coefficients(self, value: npt.NDArray[np.float64]) -> None:
        self._c = np.asarray(value, dtype=np.float64)

    def _adopt(self, other: CondensedVector) -> None:
        if self.kind is None:
            self.kind = other.kind
        elif other.kind is not None and other.kind is not self.kind:
            raise TypeError(f"cannot combine a {self.kind.value} with a {other.kind.value}")

    def copy(self, out: CondensedVector | None = None) -> CondensedVector:
        """Copy into ``out`` (a new vector when None); return it."""
        out = CondensedVector(self.space) if out is None else out
        out.kind = self.kind
        out._c = self.coefficients.copy()
        return out

    def duplicate(self) -> CondensedVector:
        """A zero vector of the same kind."""
        return CondensedVector(self.space, self.kind)

    def axpy(self, alpha: float, other: CondensedVector) -> None:
        """``self += alpha · other``."""
        self._adopt(other)
        c = self.coefficients
        c += alpha * other.coefficients

    def aypx(self, alpha: float, other: CondensedVector) -> None:
        """``self = alpha · self + other``."""
        self._adopt(other)
        self._c = alpha * self.coefficients + other.coefficients

    def scale(self, alpha: float) -> None:
        """``self *= alpha``."""
        self._c = alpha * self.coefficients

    def set(self, value: float) -> None:
        """Only 0 (the kind is kept)."""
        if value != 0.0:
            raise ValueError("a condensed vector can only be set to zero")
        self._c = np.zeros(self.space.size)

    def norm(self) -> float:
        """The 2-norm of the represented vector (force: exact; displacement: by Gram)."""
        if self.kind is None:
            return 0.0
        if self.kind is Kind.FORCE:
            return self.space.force_norm(self.coefficients)
        return self.space.displacement_norm(self.coefficients)

    @contextmanager
    def localForm(self) -> Iterator[_LocalForm]:
        """The represented vector on this rank's owned and ghost DOFs (formed; read-only)."""
        if self.kind is Kind.FORCE:
            raise TypeError("a force vector has no local form here")
        yield _LocalForm(self.space.form(self.coefficients))

    def ghostUpdate(self, *args: Any, **kwargs: Any) -> None:
        """Nothing to do: coefficients are replicated on every rank."""

    def destroy(self) -> None:
        """Nothing to free."""


def _typical_spacing(points: npt.NDArray[np.float64]) -> float:
    """The median distance of a spring to its nearest neighbour [mm] (0 for < 2 springs)."""
    m = points.shape[0]
    if m < 2:
        return 0.0
    if m > BRUTE_FORCE_SPRINGS:
        from scipy.spatial import cKDTree

        distance, _ = cKDTree(points).query(points, k=2)
        return float(np.median(distance[:, 1]))
    # brute force in row blocks: cheaper than importing scipy.spatial (0.2-0.5 s) here
    nearest = np.empty(m)
    for start in range(0, m, 256):
        block = points[start:start + 256]
        d2 = np.sum((block[:, None, :] - points[None, :, :]) ** 2, axis=2)
        d2[np.arange(block.shape[0]), np.arange(start, start + block.shape[0])] = np.inf
        nearest[start:start + block.shape[0]] = np.sqrt(d2.min(axis=1))
    return float(np.median(nearest))


class CondensedSpace:
    """The factorized linear part and the columns of the condensed representation.

    Args:
        system: Terms and assembly (the right-hand side's parts, the context).
        base: :math:`K` (PETSc Mat, assembled; the cohesive springs at their initial
            stiffness). The space factorizes it; the caller keeps it.
        cohesive: The cohesive term.
        prefix: PETSc options prefix of the LU.
        lu_package: Direct solver package.
        timer: Where ``factorize``, ``solve`` and ``condense`` times go.

    Attributes:
        factorizations: LU factorizations (one).
        solves: Refined column solves (one per column, batched).
        krylov_iterations: Always 0 (the summary's counter).
        condensed_solves: Woodbury solves in the springs' space.
        solve_seconds: Time of the column solves [s].
        batches: Global spring indices made active, one array per batch, in order.
    """

    def __init__(self, system: SubBlockSystem, base: Any, cohesive: Any, *, prefix: str,
                 lu_package: str, timer: TermTimer) -> None:
        from mpi4py import MPI

        from cdbbm_fx.solve.lowrank import compute_spring_directions

        ctx = system.ctx
        self.system, self.ctx, self.comm, self.timer = system, ctx, ctx.comm, timer
        self.cohesive = cohesive
        d = compute_spring_directions(cohesive.initial, ctx.topology.centroids,
                                      ctx.cell_blocks)
        self._dofs, self._normal, self._shear = d.dofs, d.normal, d.shear
        counts = np.array(self.comm.allgather(int(d.dofs.shape[0])), dtype=np.int64)
        self._counts = counts
        self._offset = int(counts[: self.comm.rank].sum())
        self.num_springs = m = int(counts.sum())
        self._local = slice(self._offset, self._offset + int(counts[self.comm.rank]))
        points = self.comm.allgather(np.asarray(cohesive.initial.points))
        self.points = np.concatenate(points) if m else np.zeros((0, 2))  # global [mm]
        self.spacing = _typical_spacing(self.points)
        im = ctx.V.dofmap.index_map
        bs = ctx.V.dofmap.index_map_bs
        self.num_owned = im.size_local * bs
        self.num_local = (im.size_local + im.num_ghosts) * bs
        self._MPI = MPI
        # storage grows by doubling: columns of X (local, with ghosts), probes W (2m rows:
        # normal openings of every spring, then shear), the Gram XᵀX, the force columns
        self.size = 0
        self._X = np.zeros((self.num_local, 0), order="F")  # columns contiguous
        self._W = np.zeros((2 * m, 0), order="F")
        self._H = np.zeros((0, 0))
        self._forces: list[Any] = []  # scipy CSC blocks (owned rows)
        self._force_matrix: Any = None
        self.spring_column = np.full(m, -1, dtype=np.int64)  # normal column; shear = +1
        # the x column of a point force (contact; the y column follows), by point key
        self.point_column: dict[int, int] = {}
        #: Maps point keys to (cells, points) for :meth:`replay` (set by the point
        #: columns' user, :class:`~cdbbm_fx.solve.condensed_contact.CondensedContact`).
        self.point_resolver: Any = None
        self.batches: list[npt.NDArray[np.int64]] = []
        self.batch_kinds: list[Batch] = []
        # rows of X kept row-major (:meth:`track_cells`): none yet
        self._row_of = np.full(self.num_local, -1, dtype=np.int64)
        self._tracked = np.zeros(0, dtype=np.int64)
        self._Xt = np.zeros((0, 0))
        self.factorizations = 0
        self.solves = 0
        self.krylov_iterations = 0
        self.condensed_solves = 0
        self.solve_seconds = 0.0  # of the column solves (also in the timer's ``solve``)
        self._work = system.create_vector()
        t0 = time.perf_counter()
        self._ksp = create_lu_ksp(self.comm, prefix=prefix, lu_package=lu_package,
                                  detect_singular=True)
        self._ksp.setOperators(base)
        self._ksp.setUp()
        check_nonsingular(self._ksp)
        self._factor = self._ksp.getPC().getFactorMatrix()
        self.factorizations = 1
        self.timer.add("factorize", time.perf_counter() - t0)
        self._base = base
        # the right-hand side's fixed parts: one column each
        parts = [part for term in system.terms for part in (term.rhs_parts() or [])]
        self._rhs_factors = [factor for factor, _ in parts]
        if parts:
            local = np.column_stack([unit for _, unit in parts])
            self._rhs_columns = self._add_columns(self._reverse(local))
        else:
            self._rhs_columns = np.zeros(0, dtype=np.int64)

    # -- vectors --------------------------------------------------------------------------
    def create_vector(self) -> CondensedVector:
        """A zero vector (its kind set by what is put in it)."""
        return CondensedVector(self)

    def assemble_rhs(self, b: CondensedVector, t: float) -> CondensedVector:
        """The external right-hand side f(t) = P φ(t) [N] into ``b``."""
        c = np.zeros(self.size)
        for factor, col in zip(self._rhs_factors, self._rhs_columns, strict=True):
            c[col] += factor(t)
        b.kind, b.coefficients = Kind.FORCE, c
        return b

    def form(self, c: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The displacement X c on this rank's owned and ghost DOFs [mm]."""
        return self._X[:, : c.size] @ c

    def force_norm(self, c: npt.NDArray[np.float64]) -> float:
        """‖B c‖₂ [N] of the force vector (formed sparsely: exact, no cancellation)."""
        B = self._force_csr()
        local = B @ c
        return float(np.sqrt(self.comm.allreduce(float(local @ local))))

    def form_force(self, c: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The force B c [N] on this rank's owned DOFs (formed: for checks)."""
        import scipy.sparse as sp

        B = (sp.hstack(self._forces, format="csr") if self._forces
             else sp.csr_matrix((self.num_owned, 0)))
        return np.asarray(B[:, : c.size] @ c)

    def displacement_norm(self, c: npt.NDArray[np.float64]) -> float:
        """‖X c‖₂ [mm] from the Gram matrix XᵀX."""
        k = c.size
        return float(np.sqrt(max(float(c @ (self._H[:k, :k] @ c)), 0.0)))

    def openings(self, c: npt.NDArray[np.float64]
                 ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Openings δ_n, δ_s [mm] of this rank's springs for the displacement X c."""
        k, m = c.size, self.num_springs
        w = self._W[:, :k] @ c
        return w[:m][self._local], w[m:][self._local]

    def gather(self, local: npt.NDArray[Any]) -> npt.NDArray[Any]:
        """A per-spring array of this rank's springs, over all ranks (global order)."""
        if self.comm.size == 1:
            return np.asarray(local)
        out = np.empty(self.num_springs, dtype=np.asarray(local).dtype)
        self.comm.Allgatherv(np.ascontiguousarray(local), [out, self._counts])
        return out

    def gather_many(self, *local: npt.NDArray[Any]) -> list[npt.NDArray[np.float64]]:
        """:meth:`gather` of several per-spring arrays in one collective (as floats)."""
        if self.comm.size == 1:
            return [np.asarray(a, dtype=np.float64) for a in local]
        k = len(local)
        send = np.ascontiguousarray(np.stack([np.asarray(a, dtype=np.float64)
                                              for a in local]))
        recv = np.empty(k * self.num_springs)
        self.comm.Allgatherv(send.ravel(), [recv, k * self._counts])
        blocks = np.split(recv, np.cumsum(k * self._counts)[:-1])
        out = np.concatenate([b.reshape(k, -1) for b in blocks], axis=1)
        return list(out)

    # -- columns ---------------------------------------------------------------------------
    def activate(self, springs: npt.NDArray[np.int64]) -> None:
        """Give the springs (global indices, not active yet) their two columns (collective)."""
        springs = np.asarray(springs, dtype=np.int64)
        if springs.size == 0:
            return
        j = springs.size
        local = np.zeros((self.num_local, 2 * j))
        mine = np.flatnonzero((springs >= self._local.start) & (springs < self._local.stop))
        if mine.size:
            rows = springs[mine] - self._offset
            dofs = self._dofs[rows]  # (r, 12)
            cols = np.repeat(2 * mine, dofs.shape[1])
            np.add.at(local, (dofs.ravel(), cols), -self._normal[rows].ravel())
            np.add.at(local, (dofs.ravel(), cols + 1), -self._shear[rows].ravel())
        columns = self._add_columns(self._reverse(local))
        self.spring_column[springs] = columns[0::2]
        self.batches.append(springs.copy())
        self.batch_kinds.append(Batch.SPRINGS)

    def activate_points(self, keys: npt.NDArray[Any], cells: npt.NDArray[Any],
                        points: npt.NDArray[np.float64]) -> None:
        r"""Give material points of sub-blocks their two point-force columns (serial).

        A unit force along x or y at the point X of sub-block c is the force vector
        :math:`T_c(X)^T e_x`, :math:`T_c(X)^T e_y` (Eq. 2) on its six unknowns.

        Args:
            keys: ``(n,)`` the points' keys (the caller's numbering, int64; repeats and
                keys with columns allowed). :attr:`point_resolver` must map keys back to
                cells and points for :meth:`replay`.
            cells: ``(n,)`` local cell of each point.
            points: ``(n, 2)`` the points [mm].
        """
        from cdbbm_fx.subblocks.kinematics import displacement_modes

        keys = np.asarray(keys, dtype=np.int64)
        keys, first = np.unique(keys, return_index=True)
        new = np.array([int(k) not in self.point_column for k in keys], dtype=bool)
        if not np.any(new):
            return
        if self.comm.size > 1:
            raise RuntimeError("contact columns are serial (condensation_applies says so)")
        keys, first = keys[new], first[new]
        cells = np.asarray(cells, dtype=np.int64)[first]
        T = displacement_modes(np.asarray(points, dtype=np.float64)[first],
                               self.ctx.topology.centroids[cells])  # (n, 2, 6)
        n = keys.size
        local = np.zeros((self.num_local, 2 * n))
        dofs = self.cell_dofs(cells)  # (n, 6)
        for k in range(2):
            local[dofs, (2 * np.arange(n) + k)[:, None]] = T[:, k, :]
        columns = self._add_columns(self._reverse(local))
        for key, column in zip(keys, columns[0::2], strict=True):
            self.point_column[int(key)] = int(column)
        self.batches.append(keys)
        self.batch_kinds.append(Batch.POINTS)

    def point_columns(self, keys: npt.NDArray[Any]) -> npt.NDArray[np.int64]:
        """Columns ``(n, 2)`` of the x and y point forces of ``keys`` (activated)."""
        try:
            first = np.array([self.point_column[int(k)] for k in np.ravel(keys)],
                             dtype=np.int64).reshape(np.shape(keys))
        except KeyError:
            raise RuntimeError("a point without columns: activate_points() first") from None
        return first[..., None] + np.arange(2)

    def cell_dofs(self, cells: npt.NDArray[Any]) -> npt.NDArray[np.int64]:
        """Local DOFs ``(n, 6)`` of the six unknowns of local ``cells``."""
        blocks = self.ctx.cell_blocks[np.asarray(cells, dtype=np.int64)].astype(np.int64)
        return blocks[:, None] * NUM_UNKNOWNS + np.arange(NUM_UNKNOWNS)

    def form_cells(self, c: npt.NDArray[np.float64], cells: npt.NDArray[Any]
                   ) -> npt.NDArray[np.float64]:
        """A local DOF array holding X c on the unknowns of ``cells``, zero elsewhere [mm].

        What the contact term reads (its cells' unknowns) at the cost of 6·len(cells) rows
        of X, not the mesh's.
        """
        out = np.zeros(self.num_local)
        dofs = self.cell_dofs(cells).ravel()
        out[dofs] = self.columns_at(dofs)[:, : c.size] @ c
        return out

    def track_cells(self, cells: npt.NDArray[Any]) -> None:
        """Keep the rows of X at the unknowns of ``cells`` row by row (fast reads).

        X is stored by columns (a column is one solve); the contact term reads a few
        hundred of its rows per iteration, gathered from a row-major copy instead.
        """
        dofs = np.unique(self.cell_dofs(np.unique(np.asarray(cells, np.int64))).ravel())
        self._row_of = np.full(self.num_local, -1, dtype=np.int64)
        self._row_of[dofs] = np.arange(dofs.size)
        self._tracked = dofs
        self._Xt = np.ascontiguousarray(self._X[dofs, :])

    def columns_at(self, dofs: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """Rows of X at local ``dofs`` (any shape) over the current columns [mm/N]."""
        rows = self._row_of[dofs]
        if np.all(rows >= 0):
            return self._Xt[rows, : self.size]
        return self._X[dofs, : self.size]

    def replay(self, batches: list[npt.NDArray[np.int64]],
               kinds: list[Batch] | None = None) -> None:
        """Activate the batches of a checkpoint, in order (the same columns, bit for bit).

        ``kinds``: each batch's :class:`Batch` (None: all cohesive springs).
        """
        for batch, kind in zip(batches, kinds or [Batch.SPRINGS] * len(batches),
                               strict=True):
            if kind is Batch.POINTS:
                if self.point_resolver is None:
                    raise RuntimeError("point columns to replay but no point resolver")
                self.activate_points(batch, *self.point_resolver(batch))
            else:
                self.activate(batch)

    def add_state(self, unknowns: npt.NDArray[np.float64]) -> CondensedVector:
        """A displacement given on the local DOFs [mm] as a column of its own (no solve).

        Its force column is ``K x`` (one product). For a resumed run whose checkpoint
        holds no coefficients.
        """
        x = self._work
        with x.localForm() as loc:
            loc.array[:] = unknowns
        force = self._base.createVecLeft()
        self._base.mult(x, force)
        columns = self._add_columns(np.array(force.array, copy=True)[:, None],
                                    solutions=np.asarray(unknowns, dtype=np.float64)[:, None])
        force.destroy()
        v = CondensedVector(self, Kind.DISP)
        v.coefficients[columns[0]] = 1.0
        return v

    def _reverse(self, local: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Columns of local contributions (owned + ghost DOFs) summed into their owners."""
        from petsc4py import PETSc

        if self.comm.size == 1:
            return local[: self.num_owned]
        out = np.empty((self.num_owned, local.shape[1]))
        v = self._work
        for k in range(local.shape[1]):
            with v.localForm() as loc:
                loc.array[:] = local[:, k]
            v.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
            out[:, k] = v.array
        return out

    def _ghosted(self, owned: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Columns on owned DOFs with their ghost values (forward scatter)."""
        from petsc4py import PETSc

        if self.comm.size == 1:
            return owned
        out = np.empty((self.num_local, owned.shape[1]))
        v = self._work
        for k in range(owned.shape[1]):
            v.array[:] = owned[:, k]
            v.ghostUpdate(addv=PETSc.InsertMode.INSERT, mode=PETSc.ScatterMode.FORWARD)
            with v.localForm() as loc:
                out[:, k] = loc.array
        return out

    def _solve(self, forces: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """``K⁻¹`` of owned force columns, refined; the solutions with ghosts (collective)."""
        from petsc4py import PETSc

        t0 = time.perf_counter()
        n, j = forces.shape
        N = self._base.getSize()[0]
        B = PETSc.Mat().createDense(((n, N), (PETSc.DECIDE, j)), comm=self.comm)
        B.setUp()
        S, R, D = B.duplicate(), B.duplicate(), B.duplicate()
        B.getDenseArray()[:] = forces
        B.assemble()
        self._factor.matSolve(B, S)
        previous, P = np.inf, None
        for _ in range(REFINEMENT_SWEEPS):
            P = self._base.matMult(S, result=P)  # K x, then the residual b − K x
            res = R.getDenseArray()
            np.subtract(forces, P.getDenseArray(readonly=True), out=res)
            R.assemble()
            size = float(np.sqrt(self.comm.allreduce(float(np.sum(res * res)))))
            if not size < 0.5 * previous:
                break
            previous = size
            self._factor.matSolve(R, D)
            correction = np.asarray(D.getDenseArray(readonly=True), dtype=np.float64)
            S.getDenseArray()[:] += correction
            S.assemble()
        x = self._ghosted(np.array(S.getDenseArray(readonly=True), copy=True, order="F"))
        for mat in (B, S, R, D, P):
            if mat is not None:
                mat.destroy()
        self.solves += j
        seconds = time.perf_counter() - t0
        self.solve_seconds += seconds
        self.timer.add("solve", seconds)
        return x

    def _add_columns(self, forces: npt.NDArray[np.float64],
                     solutions: npt.NDArray[np.float64] | None = None
                     ) -> npt.NDArray[np.int64]:
        """Append force columns (owned) and their solutions; return the column indices."""
        import scipy.sparse as sp

        x = self._solve(forces) if solutions is None else solutions
        k, j = self.size, forces.shape[1]
        self._reserve(k + j)
        self._X[:, k:k + j] = x
        self._Xt[:, k:k + j] = x[self._tracked]
        # the probes: openings of every spring, δ = −(u · x) on its twelve DOFs
        xd = x[self._dofs]  # (springs, 12, j)
        normal = -np.einsum("sk,skc->sc", self._normal, xd)
        shear = -np.einsum("sk,skc->sc", self._shear, xd)
        m = self.num_springs
        for rows, part in ((slice(0, m), normal), (slice(m, 2 * m), shear)):
            self._W[rows, k:k + j] = self._gather_rows(part)
        owned = self._X[: self.num_owned, : k + j]
        gram = self.comm.allreduce(owned.T @ x[: self.num_owned])  # (k + j, j)
        self._H[: k + j, k:k + j] = gram
        self._H[k:k + j, : k + j] = gram.T
        self._forces.append(sp.csc_matrix(forces))
        self._force_matrix = None
        self.size = k + j
        return np.arange(k, k + j, dtype=np.int64)

    def _gather_rows(self, part: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Per-spring rows ``(springs, j)`` of this rank, over all ranks."""
        if self.comm.size == 1:
            return part
        rows = self.comm.allgather(part)
        return np.concatenate(rows, axis=0)

    def _reserve(self, size: int) -> None:
        capacity = self._X.shape[1]
        if size <= capacity:
            return
        new = max(size, 2 * capacity, 16)
        X, W, H, Xt = self._X, self._W, self._H, self._Xt
        self._X = np.zeros((self.num_local, new), order="F")
        self._X[:, :capacity] = X
        self._Xt = np.zeros((self._tracked.size, new))
        self._Xt[:, :capacity] = Xt
        self._W = np.zeros((W.shape[0], new), order="F")
        self._W[:, :capacity] = W
        self._H = np.zeros((new, new))
        self._H[:capacity, :capacity] = H

    def _force_csr(self) -> Any:
        import scipy.sparse as sp

        if self._force_matrix is None:
            B = sp.hstack(self._forces, format="csr") if self._forces else (
                sp.csr_matrix((self.num_owned, 0)))
            self._force_matrix = B[np.flatnonzero(B.getnnz(axis=1))]  # rows with entries
        return self._force_matrix

    # -- the Woodbury solve ----------------------------------------------------------------
    def solve(self, c: npt.NDArray[np.float64], springs: Any,
              extra: LowRankTerms | None = None) -> npt.NDArray[np.float64]:
        """Coefficients of ``A⁻¹ B c``, A the base plus the springs' change (module doc).

        Args:
            c: Coefficients of a force vector.
            springs: The cohesive term's current ``SpringSet`` (all active springs' changes
                from the initial stiffness enter; inactive ones must have none).
            extra: Further springs :math:`V D V^T` (the closed contacts), or None.
        """
        t0 = time.perf_counter()
        out = c.copy()
        cohesive = self._cohesive_terms(c, springs)
        if extra is not None and extra.probes.shape[0] == 0:
            extra = None
        if extra is not None:
            out -= self._correction(c, cohesive, extra)
        elif cohesive is not None:
            _, cols, w, F, C = cohesive
            M = np.eye(cols.size) + C @ F
            out[cols] -= np.linalg.solve(M, C @ w)
        self.condensed_solves += 1
        self.timer.add("condense", time.perf_counter() - t0)
        return out

    def _cohesive_terms(self, c: npt.NDArray[np.float64], springs: Any) -> tuple[
            npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.float64],
            npt.NDArray[np.float64], npt.NDArray[np.float64]] | None:
        """The active springs' probe rows and columns, W_E c, W_EE and the changes C.

        None without active springs.
        """
        active = np.flatnonzero(self.spring_column >= 0)
        if not active.size:
            return None
        initial = self.cohesive.initial
        changes = [springs.k_normal - initial.k_normal, springs.k_shear - initial.k_shear]
        cross = springs.k_normal_shear is not None and springs.k_shear_normal is not None
        if cross:
            changes += [springs.k_normal_shear, springs.k_shear_normal]
        gathered = [g[active] for g in self.gather_many(*changes)]
        dkn, dks = gathered[0], gathered[1]
        kns, ksn = ((gathered[2], gathered[3]) if cross
                    else (np.zeros(active.size), np.zeros(active.size)))
        r, m = active.size, self.num_springs
        rows = np.empty(2 * r, dtype=np.int64)
        rows[0::2], rows[1::2] = active, m + active
        cols = np.empty(2 * r, dtype=np.int64)
        cols[0::2] = self.spring_column[active]
        cols[1::2] = cols[0::2] + 1
        w = self._W[rows, : c.size] @ c
        F = self._W[np.ix_(rows, cols)]
        return rows, cols, w, F, spring_blocks(dkn, dks, kns, ksn)

    def _correction(self, c: npt.NDArray[np.float64], cohesive: Any,
                    extra: LowRankTerms) -> npt.NDArray[np.float64]:
        """``S (I + C F)⁻¹ C w`` over the active springs' and the extra directions."""
        k = c.size
        if extra.probes.shape[1] != k:
            raise ValueError("the extra springs' probes were made for another column count")
        P, U = extra.probes, extra.weights
        p = P.shape[0]
        D = np.zeros((p, p))
        i = np.arange(p // 2)
        for a in range(2):
            for b in range(2):
                D[2 * i + a, 2 * i + b] = extra.blocks[:, a, b]
        if cohesive is None:
            cols = np.zeros(0, dtype=np.int64)
        else:
            rows, cols, w_e, F_ee, C_e = cohesive
        e = cols.size
        F, C, w = np.empty((e + p, e + p)), np.zeros((e + p, e + p)), np.empty(e + p)
        F[e:, e:] = np.einsum("pqd,qd->pq", P[:, extra.columns], U)
        C[e:, e:] = D
        w[e:] = P @ c
        if cohesive is not None:
            F[:e, :e], C[:e, :e], w[:e] = F_ee, C_e, w_e
            F[:e, e:] = np.einsum("pqd,qd->pq", self._W[rows, :k][:, extra.columns], U)
            F[e:, :e] = P[:, cols]
        delta = np.linalg.solve(np.eye(e + p) + C @ F, C @ w)
        out = np.zeros(k)
        out[cols] = delta[: cols.size]
        np.add.at(out, extra.columns, delta[cols.size:, None] * U)
        return out

    def destroy(self) -> None:
        """Free the LU and the work vector (not the base matrix)."""
        self._ksp.destroy()
        self._work.destroy()


class CondensedProblem:
    """The spring system of a crack stepper in condensed form (module docstring).

    The interface of :class:`~cdbbm_fx.solve.problem.SpringProblem` that the nonlinear
    core uses, on condensed vectors: :meth:`residual`, :meth:`solve`,
    :meth:`vector`, :meth:`openings`, the springs' iteration state.

    Args:
        space: The condensed space (its cohesive term is the problem's).
        timer: Where ``update:cohesive`` (law and residual) and ``update:contact`` times
            go.
        contact: The contact springs on the space's cell columns
            (:class:`~cdbbm_fx.solve.condensed_contact.CondensedContact`), or None.

    Attributes:
        r: The residual of the last :meth:`residual` [N].
        dx: A work vector for corrections [mm].
        contact: The contact term, or None.
    """

    def __init__(self, space: CondensedSpace, *, timer: TermTimer, contact: Any = None
                 ) -> None:
        self.space = space
        self.system = space
        self.cohesive = space.cohesive
        self.timer = timer
        self._contact = contact
        self.contact = None if contact is None else contact.contact
        self.r = space.create_vector()
        self.dx = space.create_vector()
        self._spare: dict[str, CondensedVector] = {}
        self._seen: tuple[Any, ...] | None = None  # the springs of the last activation

    @property
    def comm(self) -> Any:
        """The communicator of the unknowns."""
        return self.space.comm

    def vector(self, name: str) -> CondensedVector:
        """A work vector, made on first use of ``name``."""
        if name not in self._spare:
            self._spare[name] = self.space.create_vector()
        return self._spare[name]

    def openings(self, x: CondensedVector
                 ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Openings δ_n, δ_s [mm] of this rank's cohesive springs at ``x``."""
        return self.space.openings(x.coefficients)

    def _activate(self, mask: npt.NDArray[Any] | None = None) -> float:
        """Give every spring that left the linear law its columns (collective).

        The batch also takes the inactive springs within :data:`PREACTIVATION_SPACINGS`
        spring spacings of those. ``mask``: the springs out of the linear law over all
        ranks if the caller has gathered it, else gathered here (unless the springs did
        not change since the last call). Returns the time [s] spent making columns (timed
        as ``solve`` and ``condense``).
        """
        t0 = time.perf_counter()
        space, coh = self.space, self.cohesive
        seen = (coh.springs, coh.trial, coh.state, coh.damage)
        if mask is None:
            # unchanged springs (the same objects: the term replaces, never mutates them,
            # and every rank makes the same calls): nothing new, no collective
            if self._seen is not None and all(
                    a is b for a, b in zip(seen, self._seen, strict=True)):
                return 0.0
            mask = space.gather(coh.nonlinear_springs())
        self._seen = seen
        inactive = space.spring_column < 0
        new = np.asarray(mask, dtype=np.bool_) & inactive
        if not np.any(new):
            return 0.0
        radius = PREACTIVATION_SPACINGS * space.spacing
        if radius > 0.0:
            p = space.points
            near = np.linalg.norm(p[:, None, :] - p[None, new, :], axis=2).min(axis=1)
            new |= inactive & (near <= radius * (1.0 + 1e-9))
        solving = space.solve_seconds
        space.activate(np.flatnonzero(new))
        elapsed = time.perf_counter() - t0
        self.timer.add("condense", elapsed - (space.solve_seconds - solving))
        return elapsed

    def residual(self, x: CondensedVector, b: CondensedVector, *, matrix: Any = None) -> float:
        """Linearise the springs at ``x``; :attr:`r` ``= b − K x − q(x)``; return ‖r‖ [N]."""
        if matrix is not None:
            raise NotImplementedError("a condensed residual uses the base operator")
        t0 = time.perf_counter()
        space = self.space
        fn, fs = self.cohesive.linearize_at(*space.openings(x.coefficients))
        # one collective: the forces and which springs left the linear law
        gn, gs, mask = space.gather_many(fn, fs, self.cohesive.nonlinear_springs())
        t0 -= self._activate(mask != 0.0)  # new columns: timed as solve and condense
        q = None
        if self._contact is not None:
            q, elapsed = self._timed_contact(self._contact.force, x.coefficients)
            t0 += elapsed  # not the cohesive law's time
        active = np.flatnonzero(space.spring_column >= 0)
        c = b.coefficients - x.coefficients
        if active.size:
            col = space.spring_column[active]
            c[col] -= gn[active]
            c[col + 1] -= gs[active]
        if q is not None:
            c -= q
        self.r.kind, self.r.coefficients = Kind.FORCE, c
        norm = space.force_norm(c)
        self.timer.add("update:cohesive", time.perf_counter() - t0)
        return norm

    def _timed_contact(self, compute: Any, *args: Any) -> tuple[Any, float]:
        """``compute(*args)`` and its time [s], added to ``update:contact``.

        The solves of new cell columns in it are timed as ``solve`` (not counted twice).
        """
        t0, solving = time.perf_counter(), self.space.solve_seconds
        result = compute(*args)
        elapsed = time.perf_counter() - t0
        self.timer.add("update:contact", elapsed - (self.space.solve_seconds - solving))
        return result, elapsed

    def solve(self, rhs: CondensedVector, out: CondensedVector, *,
              initial_guess: bool = False) -> None:
        """``out = A⁻¹ rhs`` with the current springs and contacts (``initial_guess`` unused)."""
        self._activate()
        extra = None
        if self._contact is not None:
            extra, _ = self._timed_contact(self._contact.terms)
        out.kind = Kind.DISP
        out.coefficients = self.space.solve(rhs.coefficients, self.cohesive.springs, extra)

    def contact_load(self, out: CondensedVector) -> CondensedVector:
        """The constant part of the contact forces, ``−q_c(0)`` [N], into ``out``."""
        assert self._contact is not None
        out.kind, out.coefficients = Kind.FORCE, self._timed_contact(self._contact.load)[0]
        return out

    def contact_unknowns(self, x: CondensedVector) -> npt.NDArray[np.float64]:
        """The local unknowns [mm] at ``x`` on the cells the contact term reads (else 0)."""
        assert self._contact is not None
        return self._timed_contact(self._contact.unknowns, x.coefficients)[0]

    def register_iterate(self) -> None:
        """Count the springs' branch switches at the last linearisation (chord slopes)."""
        self.cohesive.register_iterate()

    def secant_update(self, x: CondensedVector, *, monotone: bool) -> float:
        """Secant stiffnesses at ``x``; the largest change (fraction of the initial one)."""
        t0 = time.perf_counter()
        change = self.cohesive.update_at(*self.space.openings(x.coefficients),
                                         monotone=monotone)
        t0 -= self._activate()
        self.timer.add("update:cohesive", time.perf_counter() - t0)
        return float(change)

    def commit(self, x: CondensedVector) -> None:
        """Accept the step at ``x``: the springs' trial histories and the contact states."""
        self.cohesive.commit()
        if self.contact is not None:
            self.contact.commit(self.contact_unknowns(x))

    def reset_trial(self) -> None:
        """Discard a failed attempt: the committed springs and contact states again."""
        self.cohesive.reset_trial()
        if self.contact is not None:
            self.contact.reset_trial()

    def destroy(self) -> None:
        """Nothing to free (the space is the stepper's)."""
