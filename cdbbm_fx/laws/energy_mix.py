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

**State.** :attr:`CohesiveState.damage` is :math:`d`, :attr:`CohesiveState.dissipated`
:math:`D`; :math:`D_{II}` of an intact spring is kept in
:attr:`CohesiveState.failure_energy` (unused until failure, where it becomes :math:`D` as
for the traction rule), so checkpoints, the FE's failure latch and MPI carry it unchanged.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from cdbbm_fx.laws.bilinear import BoolArray, CohesiveState, FloatArray, MixedModeLaw

__all__ = ["EnergyStep", "integrate_energy_mix"]

_NEWTON_ITERATIONS = 60


class _Dual:
    """Values ``val`` (n,) with their gradients ``der`` (2, n) w.r.t. the new openings.

    Forward-mode differentiation for :func:`integrate_energy_mix`: the two directions are
    ∂/∂δ_n and ∂/∂δ_s of the end of the step's opening path [per mm].
    """

    __slots__ = ("der", "val")

    def __init__(self, val: FloatArray, der: FloatArray | None = None) -> None:
        self.val = np.asarray(val, dtype=np.float64)
        self.der = np.zeros((2, *self.val.shape)) if der is None else der

    def __add__(self, other: _Dual | float | FloatArray) -> _Dual:
        if isinstance(other, _Dual):
            return _Dual(self.val + other.val, self.der + other.der)
        return _Dual(self.val + other, self.der)

    __radd__ = __add__

    def __neg__(self) -> _Dual:
        return _Dual(-self.val, -self.der)

    def __sub__(self, other: _Dual | float | FloatArray) -> _Dual:
        return self + (-other)

    def __rsub__(self, other: float | FloatArray) -> _Dual:
        return (-self) + other

    def __mul__(self, other: _Dual | float | FloatArray) -> _Dual:
        if isinstance(other, _Dual):
            return _Dual(self.val * other.val, self.der * other.val + other.der * self.val)
        return _Dual(self.val * other, self.der * other)

    __rmul__ = __mul__

    def __truediv__(self, other: _Dual | float | FloatArray) -> _Dual:
        if isinstance(other, _Dual):
            val = self.val / other.val
            return _Dual(val, (self.der - other.der * val) / other.val)
        return _Dual(self.val / other, self.der / other)

    def __rtruediv__(self, other: float | FloatArray) -> _Dual:
        val = other / self.val
        return _Dual(val, -self.der * val / self.val)

    def sqrt(self) -> _Dual:
        """√x, derivative 0 where x = 0 (the guarded points of the callers)."""
        val = np.sqrt(self.val)
        return _Dual(val, self.der * np.where(val > 0.0, 0.5 / np.where(val > 0.0, val, 1.0),
                                              0.0))


def _where(cond: BoolArray, a: _Dual, b: _Dual) -> _Dual:
    """``np.where`` of values and gradients."""
    return _Dual(np.where(cond, a.val, b.val), np.where(cond, a.der, b.der))


def _lower(a: _Dual, b: _Dual) -> _Dual:
    return _where(a.val <= b.val, a, b)


def _upper(a: _Dual, b: _Dual) -> _Dual:
    return _where(a.val >= b.val, a, b)


def _toughness_slope(law: MixedModeLaw, b: FloatArray) -> FloatArray:
    """``G_c'(B) = (G_IIc − G_Ic) η B^(η−1)`` [N/mm]; 0 at B = 0 (singular for η < 1)."""
    gic, giic, eta = law.normal.fracture_energy, law.shear.fracture_energy, law.bk_eta
    pos = b > 0.0
    return np.where(pos, (giic - gic) * eta * np.where(pos, b, 1.0) ** (eta - 1.0), 0.0)


def _remaining_dissipation(law: MixedModeLaw, d_tot: _Dual, d_two: _Dual, beta: _Dual,
                           guess: FloatArray | None = None) -> _Dual:
    r"""ΔD ≥ 0 [N/mm] with :math:`D + ΔD = G_c((D_{II} + βΔD)/(D + ΔD))` (module docstring).

    Newton's method on :math:`f(x) = D + x - G_c(B(x))`, kept in its bracket
    :math:`[0, \max(G_{Ic}, G_{IIc}) - D]` by bisection; :math:`f` grows with x where the
    mixity turns towards the weaker mode (:math:`f' = 1 - G_c'(B)(β - B)/(D + x)`), as on the
    MMB; from ``guess`` [N/mm] (else the proportional path's :math:`G_c(β) - D`). ΔD = 0
    where the criterion is already met (:math:`f(0) \ge 0`). The gradient by the
    implicit-function theorem: :math:`∂f/∂D = 1 + G_c' B/W`, :math:`∂f/∂D_{II} = -G_c'/W`,
    :math:`∂f/∂β = -G_c' x/W`, :math:`W = D + x`.
    """
    dv, d2, bv = d_tot.val, d_two.val, beta.val
    gmax = max(law.normal.fracture_energy, law.shear.fracture_energy)

    def f_and_slope(x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        w = dv + x
        ok = w > 0.0
        b = np.where(ok, (d2 + bv * x) / np.where(ok, w, 1.0), bv)
        gs = _toughness_slope(law, b)
        return (w - law.bk_toughness(b), 1.0 - gs * (bv - b) / np.where(ok, w, 1.0), b, gs)

    lo = np.zeros_like(dv)
    hi = np.maximum(gmax - dv, 0.0)
    f0 = f_and_slope(lo)[0]
    met = (dv > 0.0) & (f0 >= 0.0)
    x = np.clip(law.bk_toughness(bv) - dv if guess is None else guess, lo, hi)
    tol = 1e-13 * gmax
    for _ in range(_NEWTON_ITERATIONS):
        f, slope, _, _ = f_and_slope(x)
        if np.all((np.abs(f) <= tol) | met):
            break
        lo = np.where(f < 0.0, x, lo)
        hi = np.where(f > 0.0, x, hi)
        newton = x - f / np.where(slope > 0.0, slope, 1.0)
        inside = (slope > 0.0) & (newton > lo) & (newton < hi)
        x = np.where(inside, newton, 0.5 * (lo + hi))
    x = np.where(met, 0.0, x)
    _, fx, b, gs = f_and_slope(x)
    w = np.where(dv + x > 0.0, dv + x, 1.0)
    df = (d_tot.der * (1.0 + gs * b / w) - d_two.der * (gs / w) - beta.der * (gs * x / w))
    der = np.where(met, 0.0, -df / np.where(fx != 0.0, fx, 1.0))
    return _Dual(x, der)


def _triangle(q: _Dual, d: _Dual) -> tuple[_Dual, _Dual, _Dual]:
    r"""``(r_f*, κ, c*)`` of the triangle through damage ``d`` leaving ``q = ΔD/g`` (docstring).

    Needs :math:`q > 1 - d` (then :math:`r_f^* > 1`, :math:`r_f^* > \kappa`).
    """
    rf = 0.5 * (q + (q * q + 4.0 * q * d / (1.0 - d)).sqrt())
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

    def __init__(self, d: _Dual, dis: _Dual, dis2: _Dual, failed: BoolArray) -> None:
        self.damage = np.where(failed, 1.0, d.val)
        self.dissipated, self.dissipated_shear, self.failed = dis.val, dis2.val, failed
        self.dd_dn = np.where(failed, 0.0, d.der[0])
        self.dd_ds = np.where(failed, 0.0, d.der[1])


class _Path:
    """The straight opening path of a step, normalised (x_n², x_s², r) at fractions s."""

    def __init__(self, law: MixedModeLaw, state: CohesiveState, dn: FloatArray,
                 ds: FloatArray, rows: BoolArray) -> None:
        assert state.normal_opening is not None and state.shear_opening is not None
        self.on0, self.os0 = law.normal.onset_opening, law.shear.onset_opening
        self.n0, self.s0 = state.normal_opening[rows], state.shear_opening[rows]
        self.step_n, self.step_s = dn[rows] - self.n0, ds[rows] - self.s0
        self.zero = np.zeros(self.n0.size)

    def at(self, s: float) -> tuple[_Dual, _Dual, _Dual]:
        """(x_n², x_s², r) at path fraction s; the end point moves with the new openings."""
        on, os_ = self.n0 + s * self.step_n, self.s0 + s * self.step_s
        xn = _Dual(np.maximum(on, 0.0) / self.on0,
                   np.stack([np.where(on > 0.0, s / self.on0, 0.0), self.zero]))
        xs = _Dual(np.abs(os_) / self.os0, np.stack([self.zero, np.sign(os_) * s / self.os0]))
        xn2, xs2 = xn * xn, xs * xs
        return xn2, xs2, (xn2 + xs2).sqrt()


class _History:
    """d, D, D_II (:class:`_Dual`) and the failed flags of the rows along the path."""

    def __init__(self, state: CohesiveState, rows: BoolArray) -> None:
        assert state.damage is not None and state.dissipated is not None
        assert state.failure_energy is not None
        self.d = _Dual(state.damage[rows].copy())
        self.dis = _Dual(state.dissipated[rows].copy())
        self.dis2 = _Dual(state.failure_energy[rows].copy())
        self.failed = np.zeros(self.d.val.shape, dtype=np.bool_)
        self.guess: FloatArray | None = None  # ΔD left by the last sub-interval [N/mm]


def integrate_energy_mix(
    law: MixedModeLaw, state: CohesiveState, dn: FloatArray, ds: FloatArray, rows: BoolArray,
    intervals: int,
) -> EnergyStep:
    """The energy rule along the straight path from ``state`` to ``dn, ds`` [mm] (rows only).

    ``rows`` are intact springs; see the module docstring. ``intervals`` sub-intervals.
    """
    path, hist = _Path(law, state, dn, ds, rows), _History(state, rows)
    r_b = path.at(0.0)[2]
    with np.errstate(divide="ignore", invalid="ignore"):  # in rows the `where`s drop
        for k in range(intervals):
            r_a, r_b = r_b, path.at((k + 1) / intervals)[2]
            _advance(law, hist, r_a, r_b, path.at((k + 0.5) / intervals))
    return EnergyStep(hist.d, hist.dis, hist.dis2, hist.failed)


def _advance(law: MixedModeLaw, hist: _History, r_a: _Dual, r_b: _Dual,
             mid: tuple[_Dual, _Dual, _Dual]) -> None:
    """One sub-interval from r_a to r_b at the mixity of its midpoint (module docstring)."""
    g0n = 0.5 * law.normal.strength * law.normal.onset_opening
    g0s = 0.5 * law.shear.strength * law.shear.onset_opening
    d, m = hist.d, r_a.val.size
    zero, one = _Dual(np.zeros(m)), _Dual(np.ones(m))
    xn2, xs2, _ = mid
    closed = (xn2.val + xs2.val) <= 0.0  # at the origin: mode I (coupled._equivalent_opening)
    y_n = _where(closed, _Dual(np.full(m, g0n)), xn2 * g0n)
    y_s = _where(closed, zero, xs2 * g0s)
    r2 = _where(closed, one, xn2 + xs2)
    g, beta = (y_n + y_s) / r2, y_s / (y_n + y_s)
    rest = _remaining_dissipation(law, hist.dis, hist.dis2, beta, hist.guess)
    q = rest / g
    active = ~hist.failed
    soft = q.val > (1.0 - d.val)  # a softening triangle exists (else: snap)
    rf, kappa, c = _triangle(_where(soft, q, 2.0 * one), _where(active, d, zero))
    r_top = _upper(r_a, r_b)
    # softening: a jump where κ fell below r_a (the mixity moved), then the ramp along r
    grows = active & soft & (r_top.val > kappa.val)
    breaks = grows & (r_top.val >= rf.val)
    r_lo = _upper(r_a, kappa)
    d_new = c * (1.0 - 1.0 / _lower(r_top, rf))
    jump = _upper(_where(r_a.val > kappa.val, c * (1.0 - 1.0 / _lower(r_a, rf)) - d, zero),
                  zero)
    r_end = _lower(r_b, rf)
    ramp = _where(r_end.val > r_lo.val, g * c * (r_end - r_lo), zero)
    booked = r_a * r_a * g * jump + ramp
    # snap: fails once it stores ΔD, booking what it stores
    stored = r_top * r_top * g * (1.0 - d)
    snaps = active & ~soft & (stored.val >= rest.val)
    booked = _where(snaps, stored, booked)
    moved = grows | snaps
    # irreversible (also against round-off: κ is recomputed from d)
    hist.d = _where(moved, _where(snaps | breaks, one, _upper(d_new, d)), d)
    hist.dis = _where(moved, hist.dis + booked, hist.dis)
    hist.dis2 = _where(moved, hist.dis2 + beta * booked, hist.dis2)
    hist.failed = hist.failed | breaks | snaps
    hist.guess = np.where(moved, rest.val - booked.val, rest.val)
