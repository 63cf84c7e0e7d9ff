# SPDX-License-Identifier: MIT
r"""The coupled law's energy mode mix: a spring dissipates the BK toughness of its own work.

``cohesive.mode_mix = "energy"`` (``MixedModeLaw.mode_mix = ModeMix.ENERGY``; Abaqus'
``MODE MIX RATIO = ENERGY`` for BK). The traction mode mix of
:mod:`cdbbm_fx.laws.coupled` takes the final opening from the *current* mixity; a spring
sheared first and opened last (ahead of an MMB crack) then fails on a mode-I-led
toughness and dissipates less than :math:`G_c` of its work ratio (issue #15). Here the
damage evolves so that a spring fails when its dissipated energy is the BK toughness of its
own dissipation ratio, whatever the path:

.. math:: D = G_c(B_w),\qquad B_w = D_{II}/D,\qquad
          G_c(B) = G_{Ic} + (G_{IIc} - G_{Ic})\,B^\eta,

with :math:`D = \int Y\,dd`, :math:`D_{II} = \int Y_{II}\,dd` (:math:`Y = r^2 g`,
:math:`Y_{II} = x_s^2 G_{II0}`, notation of :mod:`cdbbm_fx.laws.coupled`). At failure the
spring stores nothing, so :math:`D_{II}` is its mode-II traction work :math:`W_{II}` and
:math:`D` its work :math:`W`: :math:`B_w` is the work ratio :math:`W_{II}/(W_I + W_{II})`.

**The rule.** State: damage :math:`d`, :math:`D`, :math:`D_{II}`. At the current mixity
:math:`\mu = m_n^2` (mode-II share of further dissipation
:math:`\beta = m_s^2 G_{II0}/g`) the remaining dissipation the criterion allows,
:math:`\Delta D`, solves

.. math:: D + \Delta D = G_c\!\left(\frac{D_{II} + \beta\,\Delta D}{D + \Delta D}\right)

(:func:`_remaining_dissipation`: if the rest of the path kept this mixity, the spring would
fail exactly on the criterion). The spring sits on the bilinear triangle of this mixity
(onset at :math:`r = 1`, :math:`d = c^*(1 - 1/r)`, :math:`c^* = r_f^*/(r_f^* - 1)`) that
passes through its damage :math:`d` at the threshold :math:`\kappa` and leaves
:math:`\Delta D = g\,c^*(r_f^* - \kappa)` to dissipate: with :math:`q = \Delta D/g`,

.. math:: r_f^* = \tfrac12\big(q + \sqrt{q^2 + 4qd/(1-d)}\big),\qquad
          \kappa = \frac{q}{(1 - d)\,r_f^*}

(:func:`_triangle`). The damage grows, along that triangle, where :math:`r > \kappa`;
it never decreases; the spring fails at :math:`r = r_f^*`.

* *Proportional paths*: :math:`D_{II} = \beta D` and :math:`\Delta D = G_c(\beta) - D`,
  so :math:`r_f^* = G_c(\beta)/g = r_f` and :math:`\kappa = r_{max}`: the traction rule
  exactly (onset :math:`r = 1` at any mixity, :math:`d = r_f(r - 1)/((r_f - 1) r)`).
* *Failure*: the last increment dissipates the :math:`\Delta D` the criterion left, so
  the booked :math:`D, D_{II}` meet :math:`D = G_c(D_{II}/D)` (to the sub-interval's
  change of mixity, below).
* *Snap*: where the criterion leaves less than the damaged spring would store at onset
  (:math:`q \le 1 - d`: a spring far along in a tough mode that turns to the weak one),
  there is no softening triangle; the spring fails once the energy it stores reaches
  :math:`\Delta D`, and that stored energy is booked.
* *Threshold*: κ is not a stored history; it follows from (d, D, D_II) and the mixity, so
  a change of mixity alone can move it below the current r and grow the damage (as the
  traction rule's r_f does).

**Integration.** Along the straight opening path from the state to the new openings, in
sub-intervals of at most 1/32 change of μ (``cdbbm_fx.laws.coupled._energy_rule``; one on
a proportional step, at most 32): per sub-interval the mixity of its midpoint fixes
:math:`g, \beta, \Delta D` and the triangle; a rise of :math:`r` past
:math:`\kappa` books :math:`g c^* \Delta r` (exact at fixed mixity), a drop of
:math:`\kappa` below the current :math:`r` (the mixity moved) books :math:`Y\,\Delta d` at
the sub-interval's start. :math:`D_{II}` grows by :math:`\beta` times each increment.

**Tangent.** The derivative of the final damage with respect to the new openings, carried
through every sub-interval by forward-mode differentiation (:class:`_Dual`, the implicit
:math:`\Delta D` by the implicit-function theorem): the step's exact algorithmic tangent.

**Cost.** An evaluation integrates few springs (2–4 per call on the quick MMB-BK: the
others are intact below onset or failed) through up to 32 sequential sub-intervals, each
with a Newton solve for :math:`\Delta D`; vectorised over so few springs, every NumPy call
was overhead (the law took about 90 % of the quick CDBBM run). So the springs run one by one on
Python floats: the path's values first (:class:`_Path`), the threshold checked on values,
the derivatives only where a spring moves (:meth:`_Path.duals`, :meth:`_Remaining.dual`),
and the :math:`\Delta D` Newton of all springs in lockstep
(:func:`_remaining_dissipation`: one iteration count for all, the vectorised form's, so a
spring's :math:`\Delta D` depends, within the Newton's tolerance, on the springs evaluated
with it). The arithmetic is the vectorised form's, operation by operation (:func:`_power`
mirrors NumPy's ``array ** scalar``): the results are the same to the bit. The cost grows
with the springs integrated, about 20 µs per spring and sub-interval: a call with
hundreds of them is slower than the vectorised form was.

**State.** :attr:`CohesiveState.damage` is :math:`d`, :attr:`CohesiveState.dissipated`
:math:`D`; :math:`D_{II}` of an intact spring is kept in
:attr:`CohesiveState.failure_energy` (unused until failure, where it becomes :math:`D` as
for the traction rule), so checkpoints, the FE's failure latch and MPI carry it unchanged.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from cdbbm_fx.laws.bilinear import BoolArray, CohesiveState, FloatArray, MixedModeLaw

__all__ = ["EnergyStep", "integrate_energy_mix"]

_NEWTON_ITERATIONS = 60


class _Dual:
    """A value ``v`` with its derivatives ``dn`` = ∂/∂δ_n, ``ds`` = ∂/∂δ_s [per mm].

    Forward-mode differentiation for :func:`integrate_energy_mix`, with respect to the end
    of the step's opening path (the new openings); floats, one spring.
    """

    __slots__ = ("dn", "ds", "v")

    def __init__(self, v: float, dn: float = 0.0, ds: float = 0.0) -> None:
        self.v, self.dn, self.ds = v, dn, ds

    def __add__(self, other: _Dual | float) -> _Dual:
        if isinstance(other, _Dual):
            return _Dual(self.v + other.v, self.dn + other.dn, self.ds + other.ds)
        return _Dual(self.v + other, self.dn, self.ds)

    __radd__ = __add__

    def __neg__(self) -> _Dual:
        return _Dual(-self.v, -self.dn, -self.ds)

    def __sub__(self, other: _Dual | float) -> _Dual:
        if isinstance(other, _Dual):
            return _Dual(self.v - other.v, self.dn - other.dn, self.ds - other.ds)
        return _Dual(self.v - other, self.dn, self.ds)

    def __rsub__(self, other: float) -> _Dual:
        return _Dual(other - self.v, -self.dn, -self.ds)

    def __mul__(self, other: _Dual | float) -> _Dual:
        if isinstance(other, _Dual):
            v, w = self.v, other.v
            return _Dual(v * w, self.dn * w + other.dn * v, self.ds * w + other.ds * v)
        return _Dual(self.v * other, self.dn * other, self.ds * other)

    __rmul__ = __mul__

    def __truediv__(self, other: _Dual | float) -> _Dual:
        if isinstance(other, _Dual):
            w = other.v
            v = self.v / w
            return _Dual(v, (self.dn - other.dn * v) / w, (self.ds - other.ds * v) / w)
        return _Dual(self.v / other, self.dn / other, self.ds / other)

    def __rtruediv__(self, other: float) -> _Dual:
        w = self.v
        v = other / w
        return _Dual(v, -self.dn * v / w, -self.ds * v / w)

    def sqrt(self) -> _Dual:
        """√x, derivative 0 where x = 0 (the guarded points of the callers)."""
        v = math.sqrt(self.v)
        k = 0.5 / v if v > 0.0 else 0.0
        return _Dual(v, self.dn * k, self.ds * k)


_ZERO, _ONE = _Dual(0.0), _Dual(1.0)


def _value(x: Any) -> float:
    """The value of a float or a :class:`_Dual`."""
    return x.v if isinstance(x, _Dual) else x


def _sqrt(x: Any) -> Any:
    """√ of a float or a :class:`_Dual`."""
    return math.sqrt(x) if isinstance(x, float) else x.sqrt()


def _stored(r: Any, g: Any, d: Any) -> Any:
    """Energy the damaged spring stores at r, :math:`r^2 g (1 - d)` [N/mm] (floats or duals)."""
    return r * r * g * (1.0 - d)


def _lower(a: _Dual, b: _Dual) -> _Dual:
    return a if a.v <= b.v else b


def _upper(a: _Dual, b: _Dual) -> _Dual:
    return a if a.v >= b.v else b


def _power(b: float, e: float) -> float:
    """``b ** e`` as NumPy's ``array ** scalar`` computes it (exact square, √, reciprocal).

    NumPy evaluates e = 2, 0.5, −1 as ``b*b``, ``sqrt(b)``, ``1/b``, which may differ from
    C's ``pow`` in the last bit; the law's BK toughness (:meth:`MixedModeLaw.bk_toughness`)
    is NumPy's, so the loop here takes the same operations.
    """
    if e == 2.0:
        return b * b
    if e == 0.5:
        return math.sqrt(b)
    if e == -1.0:
        return 1.0 / b
    return b**e


class _Constants:
    """The law's numbers the integration uses, as floats (N/mm, mm)."""

    __slots__ = ("dg", "eta", "g0n", "g0s", "gic", "gmax", "on0", "os0", "slope", "tol")

    def __init__(self, law: MixedModeLaw) -> None:
        lan, las = law.normal, law.shear
        self.on0, self.os0 = float(lan.onset_opening), float(las.onset_opening)
        self.g0n = 0.5 * float(lan.strength) * self.on0  # G_I0, G_II0 (coupled module)
        self.g0s = 0.5 * float(las.strength) * self.os0
        self.gic, giic = float(lan.fracture_energy), float(las.fracture_energy)
        self.eta = float(law.bk_eta)
        self.dg = giic - self.gic
        self.slope = self.dg * self.eta  # G_c'(B) = slope · B^(η−1)
        self.gmax = max(self.gic, giic)
        self.tol = 1e-13 * self.gmax  # |f| of the ΔD Newton [N/mm]

    def toughness(self, b: float) -> float:
        """BK ``G_c(B) = G_Ic + (G_IIc − G_Ic) B^η`` [N/mm]."""
        return self.gic + self.dg * _power(b, self.eta)


def _criterion(c: _Constants, dv: float, d2: float, bv: float,
               x: float) -> tuple[float, float, float, float]:
    r"""``(f, f', B, G_c'(B))`` at ΔD = x of :math:`f(x) = D + x - G_c(B(x))`.

    :math:`B(x) = (D_{II} + βx)/(D + x)` (β where D + x = 0),
    :math:`f' = 1 - G_c'(B)(β - B)/(D + x)`; ``G_c'`` is 0 at B = 0 (singular for η < 1).
    """
    w = dv + x
    ws = w if w > 0.0 else 1.0
    b = (d2 + bv * x) / ws if w > 0.0 else bv
    gs = c.slope * _power(b, c.eta - 1.0) if b > 0.0 else 0.0
    return w - c.toughness(b), 1.0 - gs * (bv - b) / ws, b, gs


def _remaining_dissipation(c: _Constants, d_tot: list[_Dual], d_two: list[_Dual],
                           bv: list[float], guess: list[float] | None) -> list[_Remaining]:
    r"""ΔD ≥ 0 [N/mm] with :math:`D + ΔD = G_c((D_{II} + βΔD)/(D + ΔD))` per spring.

    Newton's method on :math:`f(x) = D + x - G_c(B(x))` (:func:`_criterion`), kept in its
    bracket :math:`[0, \max(G_{Ic}, G_{IIc}) - D]` by bisection; :math:`f` grows with x
    where the mixity turns towards the weaker mode, as on the MMB; β is ``bv``; from
    ``guess`` [N/mm]
    (else the proportional path's :math:`G_c(β) - D`). ΔD = 0 where the criterion is
    already met (:math:`f(0) \ge 0`). All springs iterate together until every one has
    :math:`|f| \le 10^{-13} G_{max}` (the count of the vectorised form). The gradient by the
    implicit-function theorem: :math:`∂f/∂D = 1 + G_c' B/W`, :math:`∂f/∂D_{II} = -G_c'/W`,
    :math:`∂f/∂β = -G_c' x/W`, :math:`W = D + x`.
    """
    n = len(d_tot)
    dv, d2 = [a.v for a in d_tot], [a.v for a in d_two]
    met = [dv[i] > 0.0 and _criterion(c, dv[i], d2[i], bv[i], 0.0)[0] >= 0.0
           for i in range(n)]
    lo = [0.0] * n
    hi = [c.gmax - v if c.gmax - v > 0.0 else 0.0 for v in dv]
    x = [c.toughness(bv[i]) - dv[i] for i in range(n)] if guess is None else list(guess)
    x = [min(max(x[i], lo[i]), hi[i]) for i in range(n)]
    todo = [i for i in range(n) if not met[i]]  # a met spring's iterates are dropped
    at_x: dict[int, tuple[float, float, float, float]] = {}
    for _ in range(_NEWTON_ITERATIONS):
        at_x = {i: _criterion(c, dv[i], d2[i], bv[i], x[i]) for i in todo}
        if all(abs(at_x[i][0]) <= c.tol for i in todo):
            break
        for i in todo:
            f, slope = at_x[i][:2]
            if f < 0.0:
                lo[i] = x[i]
            if f > 0.0:
                hi[i] = x[i]
            newton = x[i] - f / (slope if slope > 0.0 else 1.0)
            inside = slope > 0.0 and lo[i] < newton < hi[i]
            x[i] = newton if inside else 0.5 * (lo[i] + hi[i])
        at_x = {}  # x moved
    rest = [_Remaining(0.0) for _ in range(n)]  # met: ΔD = 0, derivative 0
    for i in todo:
        _, fx, b, gs = at_x[i] if i in at_x else _criterion(c, dv[i], d2[i], bv[i], x[i])
        rest[i] = _Remaining(x[i], (d_tot[i], d_two[i], fx, b, gs, dv[i] + x[i]))
    return rest


class _Remaining:
    """ΔD [N/mm] of one spring (``v``) and, on demand, its derivative (:meth:`dual`).

    The derivative is only needed where the damage grows, so it is evaluated there; ``at``
    holds D, D_II (:class:`_Dual`) and f', B, G_c'(B), D + ΔD at the solution.
    """

    __slots__ = ("_at", "v")

    def __init__(self, v: float, at: tuple[Any, ...] | None = None) -> None:
        self.v, self._at = v, at

    def dual(self, beta: _Dual) -> _Dual:
        """ΔD with its derivative; ``beta``: the mixity's β with its derivative.

        By the implicit-function theorem (see :func:`_remaining_dissipation`):
        :math:`∂ΔD = -(f_D ∂D + f_{D_{II}} ∂D_{II} + f_β ∂β)/f'` at the solution.
        """
        if self._at is None:
            return _ZERO
        d_tot, d_two, fx, b, gs, w = self._at
        x = self.v
        w = w if w > 0.0 else 1.0
        k_tot, k_two, k_beta = 1.0 + gs * b / w, gs / w, gs * x / w
        fs = fx if fx != 0.0 else 1.0
        df_n = d_tot.dn * k_tot - d_two.dn * k_two - beta.dn * k_beta
        df_s = d_tot.ds * k_tot - d_two.ds * k_two - beta.ds * k_beta
        return _Dual(x, -df_n / fs, -df_s / fs)


def _triangle(q: Any, d: Any) -> tuple[Any, Any, Any]:
    r"""``(r_f*, κ, c*)`` of the triangle through damage ``d`` leaving ``q = ΔD/g`` (docstring).

    Of floats, or of :class:`_Dual` (the same values with their derivatives). Needs
    :math:`q > 1 - d` (then :math:`r_f^* > 1`, :math:`r_f^* > \kappa`).
    """
    rf = 0.5 * (q + _sqrt(q * q + 4.0 * q * d / (1.0 - d)))
    return rf, q / ((1.0 - d) * rf), rf / (rf - 1.0)


class EnergyStep:
    """Result of :func:`integrate_energy_mix` for its rows, all arrays of shape ``(rows,)``.

    Attributes:
        damage: Damage d at the new openings, 1 where the spring failed.
        dissipated: D [N/mm], dissipated so far.
        dissipated_shear: D_II [N/mm], its mode-II share.
        failed: Whether the spring failed on this step.
        dd_dn, dd_ds: ∂d/∂δ_n, ∂d/∂δ_s [1/mm] at the new openings (0 where failed).
    """

    __slots__ = ("damage", "dd_dn", "dd_ds", "dissipated", "dissipated_shear", "failed")

    def __init__(self, springs: list[_Spring]) -> None:
        self.failed = np.array([h.failed for h in springs], dtype=np.bool_)
        self.damage = np.array([1.0 if h.failed else h.d.v for h in springs], dtype=np.float64)
        self.dissipated = np.array([h.dis.v for h in springs], dtype=np.float64)
        self.dissipated_shear = np.array([h.dis2.v for h in springs], dtype=np.float64)
        self.dd_dn = np.array([0.0 if h.failed else h.d.dn for h in springs], dtype=np.float64)
        self.dd_ds = np.array([0.0 if h.failed else h.d.ds for h in springs], dtype=np.float64)


class _Path:
    r"""The straight opening path of one spring from (n0, s0) to (n1, s1) [mm].

    For ``intervals`` sub-intervals: ``r[k]`` at path fraction k/intervals (k = 0 …
    intervals), ``g[k]`` [N/mm] (the energy at onset of the mixity,
    :math:`g = (x_n^2 G_{I0} + x_s^2 G_{II0})/r^2`) and ``beta[k]`` (the mode-II share
    :math:`β = x_s^2 G_{II0}/(r^2 g)`) at (k + ½)/intervals, as floats: they do not depend
    on the history. :meth:`duals` gives them with their derivatives (the end point moves
    with the new openings) where a sub-interval needs them.
    """

    __slots__ = ("_c", "_intervals", "_n0", "_s0", "_step_n", "_step_s", "beta", "g", "r")

    def __init__(self, c: _Constants, n0: float, s0: float, n1: float, s1: float,
                 intervals: int) -> None:
        self._c, self._intervals = c, intervals
        self._n0, self._s0, self._step_n, self._step_s = n0, s0, n1 - n0, s1 - s0
        self.r = [self._radius(k / intervals, False) for k in range(intervals + 1)]
        mid = [self._mixity((k + 0.5) / intervals, False) for k in range(intervals)]
        self.g, self.beta = [m[0] for m in mid], [m[1] for m in mid]

    def duals(self, k: int) -> tuple[_Dual, _Dual, _Dual, _Dual]:
        """``(r_a, r_b, g, β)`` of sub-interval k with their derivatives."""
        n = self._intervals
        return (self._radius(k / n, True), self._radius((k + 1) / n, True),
                *self._mixity((k + 0.5) / n, True))

    def _normalised(self, s: float, dual: bool) -> tuple[Any, Any]:
        """``(x_n², x_s²)`` at path fraction s (floats, or :class:`_Dual` if ``dual``)."""
        c = self._c
        on, os_ = self._n0 + s * self._step_n, self._s0 + s * self._step_s
        xn: Any = (on if on > 0.0 else 0.0) / c.on0
        xs: Any = abs(os_) / c.os0
        if dual:  # ∂x_n/∂δ_n = s/δ_n0 while open, ∂x_s/∂δ_s = sign(δ_s) s/δ_s0
            sign = 1.0 if os_ > 0.0 else (-1.0 if os_ < 0.0 else 0.0)
            xn = _Dual(xn, s / c.on0 if on > 0.0 else 0.0)
            xs = _Dual(xs, 0.0, sign * s / c.os0)
        return xn * xn, xs * xs

    def _radius(self, s: float, dual: bool) -> Any:
        """``r = √(x_n² + x_s²)`` at path fraction s."""
        xn2, xs2 = self._normalised(s, dual)
        return _sqrt(xn2 + xs2)

    def _mixity(self, s: float, dual: bool) -> tuple[Any, Any]:
        """``(g, β)`` at path fraction s; at the origin mode I (coupled._equivalent_opening)."""
        xn2, xs2 = self._normalised(s, dual)
        if _value(xn2 + xs2) <= 0.0:
            y_n, y_s, r2 = (_Dual(self._c.g0n), _ZERO, _ONE) if dual else (self._c.g0n, 0.0, 1.0)
        else:
            y_n, y_s, r2 = xn2 * self._c.g0n, xs2 * self._c.g0s, xn2 + xs2
        return (y_n + y_s) / r2, y_s / (y_n + y_s)


class _Spring:
    """d, D, D_II (:class:`_Dual`) of one spring along the path, and its failed flag."""

    __slots__ = ("d", "dis", "dis2", "failed")

    def __init__(self, d: float, dis: float, dis2: float) -> None:
        self.d, self.dis, self.dis2 = _Dual(d), _Dual(dis), _Dual(dis2)
        self.failed = False


def integrate_energy_mix(
    law: MixedModeLaw, state: CohesiveState, dn: FloatArray, ds: FloatArray, rows: BoolArray,
    intervals: int,
) -> EnergyStep:
    """The energy rule along the straight path from ``state`` to ``dn, ds`` [mm] (rows only).

    ``rows`` are intact springs; see the module docstring. ``intervals`` sub-intervals.
    """
    assert state.damage is not None and state.dissipated is not None
    assert state.failure_energy is not None
    assert state.normal_opening is not None and state.shear_opening is not None
    c = _Constants(law)
    paths = [_Path(c, *p, intervals) for p in zip(
        state.normal_opening[rows].tolist(), state.shear_opening[rows].tolist(),
        dn[rows].tolist(), ds[rows].tolist(), strict=True)]
    springs = [_Spring(*h) for h in zip(state.damage[rows].tolist(),
                                        state.dissipated[rows].tolist(),
                                        state.failure_energy[rows].tolist(), strict=True)]
    guess: list[float] | None = None  # ΔD left by the last sub-interval [N/mm]
    for k in range(intervals):
        rest = _remaining_dissipation(c, [h.dis for h in springs], [h.dis2 for h in springs],
                                      [p.beta[k] for p in paths], guess)
        guess = [_advance(h, p, k, x) for h, p, x in zip(springs, paths, rest, strict=True)]
    return EnergyStep(springs)


def _advance(h: _Spring, path: _Path, k: int, rest: _Remaining) -> float:
    """Sub-interval k of spring ``h`` along ``path`` at the mixity of its midpoint.

    ``rest`` is ΔD [N/mm] (module docstring). The threshold is checked on values; the
    derivatives follow where the spring moves. Updates ``h``; returns the ΔD left for the
    next sub-interval's guess [N/mm].
    """
    if h.failed:
        return rest.v
    d, g = h.d, path.g[k]
    r_top = max(path.r[k], path.r[k + 1])
    if rest.v / g > 1.0 - d.v:  # a softening triangle exists (q = ΔD/g > 1 − d)
        if not r_top > _triangle(rest.v / g, d.v)[1]:
            return rest.v  # below the threshold κ: elastic
        r_a, r_b, g, beta = path.duals(k)
        r_top = _upper(r_a, r_b)
        rf, kappa, c = _triangle(rest.dual(beta) / g, d)
        # a jump where κ fell below r_a (the mixity moved), then the ramp along r
        breaks = r_top.v >= rf.v
        r_lo = _upper(r_a, kappa)
        d_new = c * (1.0 - 1.0 / _lower(r_top, rf))
        jump = _ZERO
        if r_a.v > kappa.v:
            jump = _upper(c * (1.0 - 1.0 / _lower(r_a, rf)) - d, _ZERO)
        r_end = _lower(r_b, rf)
        ramp = g * c * (r_end - r_lo) if r_end.v > r_lo.v else _ZERO
        booked = r_a * r_a * g * jump + ramp
        # irreversible (also against round-off: κ is recomputed from d)
        h.d = _ONE if breaks else _upper(d_new, d)
        h.failed = breaks
    else:  # snap: fails once it stores ΔD, booking what it stores
        if not _stored(r_top, g, d.v) >= rest.v:
            return rest.v
        r_a, r_b, g, beta = path.duals(k)
        booked = _stored(_upper(r_a, r_b), g, d)
        h.d, h.failed = _ONE, True
    h.dis = h.dis + booked
    h.dis2 = h.dis2 + beta * booked
    return rest.v - booked.v
