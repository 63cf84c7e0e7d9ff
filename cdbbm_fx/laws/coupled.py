# SPDX-License-Identifier: MIT
r"""Coupled mixed-mode bilinear law: one damage variable whose tractions reach zero.

An alternative to the paper's law (``cohesive.mixed_mode = "coupled"``; the paper's,
``"criterion"``, is the default). The paper joins two independent bilinear laws (Eqs.
31–34) and removes a spring when the criterion of Eq. 35 is met, which it usually is while
the spring still carries a large part of its strengths: on the MMB the springs fail with
40–66 % of σc and 71–90 % of τc, the load they drop fails the next ones and the crack
advances in bursts. Here the same onset, fracture energies and criterion define a law in
the style of Camanho & Dávila (2002) whose tractions fall to zero at failure:

* Normalised openings :math:`x_n = \langle\delta_n\rangle/\delta_{n0}`,
  :math:`x_s = |\delta_s|/\delta_{s0}` (onsets :math:`\delta_{0} = \sigma_c/K_0` per
  mode), the equivalent opening :math:`r = \sqrt{x_n^2 + x_s^2}` and the mixity
  :math:`m_n^2 = x_n^2/r^2`, :math:`m_s^2 = x_s^2/r^2`. Onset at :math:`r = 1` is the
  quadratic stress criterion :math:`(t_n/\sigma_c)^2 + (t_s/\tau_c)^2 = 1`.
* Along a proportional path the tractions are :math:`t = (1 - d) K_0 \delta` with the
  triangular envelope :math:`(1-d)\,r = (r_f - r)/(r_f - 1)` for
  :math:`1 \le r \le r_f`, so the work per mode to failure is
  :math:`G_I = m_n^2 r_f G_{I0}`, :math:`G_{II} = m_s^2 r_f G_{II0}` with
  :math:`G_{0} = \tfrac12 \sigma_c \delta_0` per mode. Eq. 35 with power p then gives the
  final opening: :math:`r_f = [(m_n^2 G_{I0}/G_{Ic})^p + (m_s^2 G_{II0}/G_{IIc})^p]^{-1/p}`
  (pure modes: the bilinear laws' :math:`\delta_f/\delta_0`).
* With the Benzeggagh–Kenane criterion (``cohesive.criterion = bk``) the total work
  :math:`G_T = r_f\,g` with :math:`g = m_n^2 G_{I0} + m_s^2 G_{II0}` must equal
  :math:`G_c(\beta) = G_{Ic} + (G_{IIc} - G_{Ic})\beta^\eta` at the mode ratio
  :math:`\beta = G_{II}/G_T = m_s^2 G_{II0}/g`, which does not depend on :math:`r_f`:
  :math:`r_f = G_c(\beta)/g` (Camanho & Dávila 2002, NASA/TM-2002-211737, Eq. 23, there
  for equal stiffnesses in both modes). It needs :math:`r_f > 1` at every mixity
  (:math:`G_c(\beta)` above the elastic energy at onset), checked by :func:`check_coupled`.
* Damage :math:`d = \max(d_{old}, r_f (r - 1)/((r_f - 1) r))`, irreversible; the spring
  fails at :math:`d = 1`, where it carries nothing. Compression never damages
  (:math:`t_n = K_{comp}\delta_n`).
* Dissipation per area :math:`\int Y\,dd` with :math:`Y = \tfrac12 (K_{n0}
  \langle\delta_n\rangle^2 + K_{s0}\delta_s^2)`, integrated along the straight opening
  path from the last evaluated state (32 sub-intervals, exact at fixed mixity: see
  ``_path_dissipation``), accumulated in
  :attr:`CohesiveState.dissipated`: it is :math:`G_c` per area for a pure-mode failure and
  the criterion's :math:`G_I + G_{II}` for a proportional mixed-mode one.
* Tangent: the full consistent tangent (with the mixity's share of ∂d), not symmetric; the
  spring sets carry its off-diagonal terms (``SpringSet.k_normal_shear``).
* Mode mix (BK only, ``cohesive.mode_mix``): the above is the *traction* mode mix, r_f from
  the current mixity. A spring sheared first and opened last then fails on a mode-I-led
  toughness (−11 % of G_c of its work ratio on the path of
  ``tests/unit/laws/test_coupled_nonproportional.py``, −7 % per crack area on the MMB at
  β = 0.5). The *energy* mode mix (:mod:`cdbbm_fx.laws.energy_mix`) evolves the damage so
  that the spring fails having dissipated G_c of its own dissipation ratio; on
  proportional paths it is this law.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from cdbbm_fx.laws.energy_mix import integrate_energy_mix

if TYPE_CHECKING:
    from cdbbm_fx.laws.bilinear import (
        BoolArray,
        CohesiveResponse,
        CohesiveState,
        FloatArray,
        MixedModeLaw,
    )

__all__ = ["check_coupled", "coupled_damage", "evaluate_coupled", "final_ratio"]

_PATH_INTERVALS = 32
#: Energy mode mix: the largest change of the mixity μ = m_n² per sub-interval, and the
#: most sub-intervals per evaluation (:func:`_energy_rule`).
_MIXITY_STEP = 1.0 / 32.0
_ENERGY_INTERVALS = 32


def _onset_ratios(law: MixedModeLaw) -> tuple[float, float]:
    """``(G_I0/G_Ic, G_II0/G_IIc)``: elastic energy at onset over fracture energy, per mode."""
    lan, las = law.normal, law.shear
    return (0.5 * lan.strength * lan.onset_opening / lan.fracture_energy,
            0.5 * las.strength * las.onset_opening / las.fracture_energy)


def final_ratio(law: MixedModeLaw, mu: FloatArray) -> FloatArray:
    """``r_f``, the final over the onset equivalent opening, at mixity ``μ = m_n²``.

    Power law: > 1 always (each mode's onset energy is below its fracture energy); BK: see
    the module docstring and :func:`check_coupled`.
    """
    big_a, big_b = _onset_ratios(law)
    if law.criterion.is_power_law:
        p = law.criterion.power
        return np.asarray(((mu * big_a) ** p + ((1.0 - mu) * big_b) ** p) ** (-1.0 / p))
    g0n, g0s = _onset_energies(law)
    g = mu * g0n + (1.0 - mu) * g0s
    return np.asarray(law.bk_toughness((1.0 - mu) * g0s / g) / g)


def check_coupled(law: MixedModeLaw) -> None:
    r"""Raise ValueError unless the coupled law softens at every mixity (``r_f > 1``).

    With BK, :math:`G_c(\beta)` may fall below the elastic energy at onset for a large η
    and strengths close to their bounds; the law would then snap back at the material
    point. Checked on 2001 mixities (the BK form is smooth in μ).
    """
    mu = np.linspace(0.0, 1.0, 2001)
    rf = final_ratio(law, mu)
    worst = int(np.argmin(rf))
    if not rf[worst] > 1.0:
        raise ValueError(
            f"coupled law with the BK criterion (bk_eta = {law.bk_eta:g}): at the mixity "
            f"m_n² = {mu[worst]:.3g} the BK fracture energy is below the elastic energy at "
            "onset (final opening ≤ onset opening); lower cohesive.bk_eta or the strengths, "
            "or raise the interface stiffness")


def _onset_energies(law: MixedModeLaw) -> tuple[float, float]:
    """``(G_I0, G_II0)`` [N/mm]: elastic energy per area at the onset of each mode."""
    lan, las = law.normal, law.shear
    return 0.5 * lan.strength * lan.onset_opening, 0.5 * las.strength * las.onset_opening


def _equivalent_opening(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(x_n, x_s, r², μ = m_n², r_f)`` at openings ``dn, ds`` [mm] (module docstring)."""
    xn = np.maximum(dn, 0.0) / law.normal.onset_opening
    xs = np.abs(ds) / law.shear.onset_opening
    r2 = xn * xn + xs * xs
    mu = np.where(r2 > 0.0, xn * xn / np.where(r2 > 0.0, r2, 1.0), 1.0)  # closed: mode I
    return xn, xs, r2, mu, final_ratio(law, mu)


def coupled_damage(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Damage of a virgin spring at openings ``dn, ds`` [mm]: ``(d, r, r_f)`` (d in [0, 1])."""
    _, _, r2, _, rf = _equivalent_opening(law, dn, ds)
    d, r = _virgin_damage(r2, rf)
    return d, r, rf


def _virgin_damage(r2: FloatArray, rf: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``(d, r)`` of a virgin spring from ``r²`` and ``r_f`` (:func:`coupled_damage`)."""
    r = np.sqrt(r2)
    d = np.where(r > 1.0, rf * (r - 1.0) / ((rf - 1.0) * np.where(r > 0.0, r, 1.0)), 0.0)
    return np.clip(d, 0.0, 1.0), r


def _damage_gradient(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray
) -> tuple[FloatArray, FloatArray]:
    r"""``(∂d/∂δ_n, ∂d/∂δ_s)`` [1/mm] of :func:`coupled_damage` where it softens.

    :math:`d = c(1 - 1/r)`, :math:`c = r_f/(r_f - 1)`, with :math:`r_f` a function of the
    mixity :math:`\mu = m_n^2 = x_n^2/r^2`:
    :math:`\partial d = (c/r^2)\,\partial r - (1 - 1/r)/(r_f - 1)^2\,\partial r_f`,
    :math:`\partial r_f/\partial\mu = -r_f^{1+p}(a^{p-1} A - b^{p-1} B)` where
    :math:`a = \mu A`, :math:`b = (1 - \mu) B` (power law; BK:
    :math:`r_f = G_c(\beta)/g`, :math:`\partial r_f/\partial\mu =
    (G_c'(\beta)\,\beta'\,g - G_c\,g')/g^2` with :math:`g' = G_{I0} - G_{II0}`,
    :math:`\beta' = -G_{I0}G_{II0}/g^2`, :math:`G_c' = (G_{IIc} - G_{Ic})\eta\beta^{\eta-1}`),
    and
    :math:`\partial\mu/\partial x_n = 2 x_n x_s^2/r^4`,
    :math:`\partial\mu/\partial x_s = -2 x_n^2 x_s/r^4`.
    """
    lan, las = law.normal, law.shear
    xn, xs, r2, mu, rf = _equivalent_opening(law, dn, ds)
    ok = r2 > 1.0  # softening only: elsewhere the gradient is zero
    r2s = np.where(ok, r2, 1.0)
    r = np.sqrt(r2s)
    c = rf / (rf - 1.0)
    dd_dr = c / r2s
    dd_drf = -(1.0 - 1.0 / r) / (rf - 1.0) ** 2
    drf_dmu = _final_ratio_slope(law, mu, rf)
    r4 = r2s * r2s
    dmu_dxn = 2.0 * xn * xs * xs / r4
    dmu_dxs = -2.0 * xn * xn * xs / r4
    dd_dxn = dd_dr * xn / r + dd_drf * drf_dmu * dmu_dxn
    dd_dxs = dd_dr * xs / r + dd_drf * drf_dmu * dmu_dxs
    dd_dn = np.where(ok & (dn > 0.0), dd_dxn / lan.onset_opening, 0.0)
    dd_ds = np.where(ok, dd_dxs * np.sign(ds) / las.onset_opening, 0.0)
    return dd_dn, dd_ds


def _final_ratio_slope(law: MixedModeLaw, mu: FloatArray, rf: FloatArray) -> FloatArray:
    """``∂r_f/∂μ`` of :func:`final_ratio` (see :func:`_damage_gradient`)."""
    if law.criterion.is_power_law:
        big_a, big_b = _onset_ratios(law)
        a, b = mu * big_a, (1.0 - mu) * big_b
        p = law.criterion.power
        pa = a ** (p - 1) if p > 1 else np.ones_like(a)
        pb = b ** (p - 1) if p > 1 else np.ones_like(b)
        return np.asarray(-(rf ** (1 + p)) * (pa * big_a - pb * big_b))
    g0n, g0s = _onset_energies(law)
    g = mu * g0n + (1.0 - mu) * g0s
    beta = (1.0 - mu) * g0s / g
    gic, giic = law.normal.fracture_energy, law.shear.fracture_energy
    eta = law.bk_eta
    # β^(η−1) is singular at β = 0 for η < 1; there the mixity does not move (μ = 1)
    slope = np.where(beta > 0.0, (giic - gic) * eta
                     * np.where(beta > 0.0, beta, 1.0) ** (eta - 1.0), 0.0)
    dbeta = -g0n * g0s / (g * g)
    return np.asarray((slope * dbeta * g - law.bk_toughness(beta) * (g0n - g0s)) / (g * g))


def _path_dissipation(
    law: MixedModeLaw, state: CohesiveState, dn: FloatArray, ds: FloatArray, rows: BoolArray
) -> FloatArray:
    r"""∫ Y dd along the straight opening path from ``state`` to ``dn, ds`` (rows only).

    With :math:`Y = r^2 g(m)`, :math:`g = m_n^2 G_{I0} + m_s^2 G_{II0}`, and
    :math:`d = c\,(1 - 1/r)`, :math:`c = r_f/(r_f - 1)`, at fixed mixity
    :math:`Y\,dd = g\,c\,dr`: the dissipation grows linearly in r while the damage grows
    (a pure mode gives :math:`G_0 r_f = G_c`). Per sub-interval of the path the mixity of
    its midpoint is used and r runs between its end values, from where the damage passes
    its previous value up to :math:`r_f`.

    Where the mixity changes along the path, :math:`r_f` (and c) change with it and the
    damage grows at a fixed r too: :math:`Y\,dd = g\,c\,dr + Y\,(\partial d/\partial\mu)\,
    d\mu`. That share is booked per sub-interval as :math:`Y` at its midpoint times the
    damage the r-part leaves unexplained (the interval's rise of the running damage maximum
    minus :math:`c\,(1/r_{lo} - 1/r_{hi})`), zero where the interval's end mixities are
    equal. The increments then add up to the damage the path reaches, and a spring that
    fails has booked the work of its tractions, :math:`\int t\cdot d\delta` (on the
    shear-then-open path of ``tests/unit/laws/test_coupled_nonproportional.py`` the
    r-part alone books 5.6 % less).

    All sub-intervals are evaluated at once (rows × intervals arrays); the previous damage
    of interval k is the running maximum over the path's points before it, and the sum
    runs in path order (``cumsum``), as a loop over the intervals would add it.
    """
    assert state.damage is not None
    g0n, g0s = _onset_energies(law)
    dn0, ds0 = state.normal_opening[rows][:, None], state.shear_opening[rows][:, None]
    ddn, dds = dn[rows][:, None] - dn0, ds[rows][:, None] - ds0
    s = np.linspace(0.0, 1.0, _PATH_INTERVALS + 1)
    mid = 0.5 * (s[:-1] + s[1:])
    # the path's points (rows, k + 1) and the intervals' midpoints (rows, k)
    _, _, r2_pts, mu_pts, rf_pts = _equivalent_opening(law, dn0 + s * ddn, ds0 + s * dds)
    d_pts, r_pts = _virgin_damage(r2_pts, rf_pts)
    xn, xs, r2_m, _, rf = _equivalent_opening(law, dn0 + mid * ddn, ds0 + mid * dds)
    r_m = np.sqrt(r2_m)
    r2 = np.where(r_m > 0.0, r_m * r_m, 1.0)
    g = (xn * xn * g0n + xs * xs * g0s) / r2
    c = rf / (rf - 1.0)
    # the running damage maximum: before interval k (old damage, points 1 … k − 1), after it
    d_run = np.maximum.accumulate(
        np.concatenate([state.damage[rows][:, None], d_pts[:, 1:]], axis=1), axis=1)
    d_prev = d_run[:, :-1]
    r_a, r_b = r_pts[:, :-1], r_pts[:, 1:]
    lo = np.maximum(r_a, 1.0 / (1.0 - d_prev / c))  # where d(r) passes d_prev
    hi = np.minimum(r_b, rf)
    grows = (r_b > r_a) & (hi > lo)
    part = np.where(r_b > r_a, g * c * np.maximum(hi - lo, 0.0), 0.0)
    # the mixity's share: the damage rise the r-part does not explain, at the midpoint's Y
    d_by_r = np.where(grows, c * (1.0 / np.where(grows, lo, 1.0)
                                  - 1.0 / np.where(grows, hi, 1.0)), 0.0)
    rest = np.where(mu_pts[:, :-1] == mu_pts[:, 1:], 0.0,
                    (d_run[:, 1:] - d_prev) - d_by_r)
    part = part + g * r2 * rest
    return np.cumsum(part, axis=1)[:, -1]


_RuleResult = tuple["FloatArray", "FloatArray", "FloatArray", "BoolArray", "FloatArray",
                    "FloatArray"]


def _traction_rule(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray, state: CohesiveState
) -> _RuleResult:
    """``(d, D, failure energy, loading, ∂d/∂δ_n, ∂d/∂δ_s)`` of the traction mode mix.

    The damage from the current mixity (module docstring); ``loading`` where it grows.
    """
    assert state.damage is not None and state.dissipated is not None
    assert state.failure_energy is not None
    failed_old = state.failed
    d_new, r, _ = coupled_damage(law, dn, ds)
    d = np.where(failed_old, 1.0, np.maximum(state.damage, d_new))
    newly_failed = ~failed_old & (d >= 1.0)
    changed = ~failed_old & (d > state.damage)
    dissipated = state.dissipated.copy()
    if np.any(changed):
        dissipated[changed] += _path_dissipation(law, state, dn, ds, changed)
    failure_energy = np.where(newly_failed, dissipated, state.failure_energy)
    loading = (d_new > state.damage) & (r > 1.0)
    dd_dn, dd_ds = _damage_gradient(law, dn, ds)
    return d, dissipated, failure_energy, loading, dd_dn, dd_ds


def _energy_rule(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray, state: CohesiveState,
    reduce_max: Callable[[float], float] | None = None,
) -> _RuleResult:
    """:func:`_traction_rule` for the energy mode mix (:mod:`cdbbm_fx.laws.energy_mix`).

    Integrated on the intact springs that are damaged or reach onset on this step (a
    virgin spring's threshold is r = 1 at every mixity; r is convex along the straight
    path, so its largest value is at an end), in sub-intervals over which the mixity
    μ = m_n² of every such spring moves by at most :data:`_MIXITY_STEP` (μ is monotone
    along a straight path), up to :data:`_ENERGY_INTERVALS`; one where it does not move
    (a proportional step is exact in one). Measured on the non-proportional paths of
    ``tests/unit/laws/test_energy_mix.py`` in steps of a quarter leg: the energy to failure
    within 1e-3 of that with steps of 1/256 (2e-3 with 1/16).
    """
    assert state.damage is not None and state.dissipated is not None
    assert state.failure_energy is not None
    assert state.normal_opening is not None and state.shear_opening is not None
    _, _, r2_old, mu_old, _ = _equivalent_opening(law, state.normal_opening,
                                                   state.shear_opening)
    _, _, r2_new, mu_new, _ = _equivalent_opening(law, dn, ds)
    rows = ~state.failed & ((state.damage > 0.0) | (np.maximum(r2_old, r2_new) > 1.0))
    d = np.where(state.failed, 1.0, state.damage)
    dissipated = state.dissipated.copy()
    failure_energy = state.failure_energy.copy()
    loading = np.zeros(d.shape, dtype=np.bool_)
    dd_dn, dd_ds = np.zeros(d.shape), np.zeros(d.shape)
    # one count for all springs evaluated together (a spring's own count would make the
    # law jump where it changes: the quick FE MMB-BK at β = 0.8 stalled); under MPI the
    # largest over every rank's springs (``reduce_max``), as one rank has them all
    wanted = float(np.ceil(np.max(np.abs(mu_new - mu_old)[rows], initial=0.0) / _MIXITY_STEP))
    if reduce_max is not None:
        wanted = reduce_max(wanted)
    if np.any(rows):
        out = integrate_energy_mix(law, state, dn, ds, rows,
                                   int(np.clip(wanted, 1, _ENERGY_INTERVALS)))
        loading[rows] = out.damage > state.damage[rows]
        d[rows], dissipated[rows] = out.damage, out.dissipated
        failure_energy[rows] = np.where(out.failed, out.dissipated, out.dissipated_shear)
        dd_dn[rows], dd_ds[rows] = out.dd_dn, out.dd_ds
    return d, dissipated, failure_energy, loading, dd_dn, dd_ds


def evaluate_coupled(
    law: MixedModeLaw, dn: FloatArray, ds: FloatArray, state: CohesiveState,
    reduce_max: Callable[[float], float] | None = None,
) -> tuple[CohesiveResponse, CohesiveState]:
    """:func:`cdbbm_fx.laws.bilinear.evaluate_cohesive` for a law with ``coupled = True``."""
    from cdbbm_fx.laws.bilinear import CohesiveResponse, CohesiveState, ModeMix

    lan, las = law.normal, law.shear
    failed_old = state.failed
    if law.mode_mix is ModeMix.ENERGY:
        d, dissipated, failure_energy, loading, dd_dn, dd_ds = _energy_rule(law, dn, ds, state,
                                                                            reduce_max)
    else:
        d, dissipated, failure_energy, loading, dd_dn, dd_ds = _traction_rule(law, dn, ds, state)
    failed = failed_old | (d >= 1.0)
    newly_failed = failed & ~failed_old
    kn = np.where(failed_old, state.kappa_normal,
                  np.maximum(state.kappa_normal, np.maximum(dn, 0.0)))
    ks = np.where(failed_old, state.kappa_shear, np.maximum(state.kappa_shear, np.abs(ds)))

    kc = law.effective_compression_stiffness
    compressed = dn < 0.0
    k_comp_failed = kc if law.compression_after_failure else 0.0
    intact_n = (1.0 - d) * lan.stiffness
    normal_secant = np.where(failed, np.where(compressed, k_comp_failed, 0.0),
                             np.where(compressed, kc, intact_n))
    shear_secant = np.where(failed, 0.0, (1.0 - d) * las.stiffness)

    # Consistent tangent while the damage grows: t = (1 - d) K δ gives
    # ∂t_n/∂δ_n = (1 - d) K_n - K_n δ_n ∂d/∂δ_n, ∂t_n/∂δ_s = -K_n δ_n ∂d/∂δ_s (and for shear).
    loading = loading & ~failed
    normal_tangent = np.where(loading & ~compressed,
                              intact_n - lan.stiffness * dn * dd_dn, normal_secant)
    shear_tangent = np.where(loading, shear_secant - las.stiffness * ds * dd_ds, shear_secant)
    normal_shear = np.where(loading & ~compressed, -lan.stiffness * dn * dd_ds, 0.0)
    shear_normal = np.where(loading, -las.stiffness * ds * dd_dn, 0.0)

    g1, g2 = law.mode_energies(kn, ks)
    response = CohesiveResponse(
        normal_traction=normal_secant * dn,
        shear_traction=shear_secant * ds,
        normal_secant=normal_secant,
        shear_secant=shear_secant,
        normal_tangent=normal_tangent,
        shear_tangent=shear_tangent,
        damage=d,
        G_I=g1,
        G_II=g2,
        criterion_value=d,
        newly_failed=newly_failed,
        normal_damage=d,
        shear_damage=d,
        normal_shear_tangent=normal_shear,
        shear_normal_tangent=shear_normal,
    )
    trial = CohesiveState.trusted(
        kappa_normal=kn, kappa_shear=ks, failed=failed, failure_energy=failure_energy,
        normal_opening=dn.copy(), shear_opening=ds.copy(), damage=d.copy(),
        dissipated=dissipated,
    )
    return response, trial
