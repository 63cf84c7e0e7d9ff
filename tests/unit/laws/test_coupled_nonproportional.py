# SPDX-License-Identifier: MIT
"""The coupled BK law on a non-proportional opening path (what the MMB's process zone does).

A spring ahead of an MMB crack is sheared first and opened last (issue #15, measured in
``verification/mmb_bk.py``: the law's mixity β goes from ≈ 0.97 ahead of the tip to
0.25–0.37 at failure, β = 0.5 globally). The path here is that shape in two legs: shear to
x_s = δ_s/δ_s0 = 1.5 at zero opening, then opening at that shear until the spring fails.
The law's strengths and stiffnesses are the laminate MMB's (σc = 57, τc = 85.06 MPa,
K = E2/dy, G12/dy at dy = 0.25 mm). The work of the tractions is summed by trapezoids on a
walk of 400 points per leg (the same to 4 digits with 50 points: the tractions are
piecewise smooth, so the sum is converged far below the gaps measured).

Measured: work to failure 0.5153 N/mm at the work ratio β_w = W_II/W = 0.657, where BK
asks G_c(β_w) = 0.5806 (−11.3 %: r_f follows the current mixity, so a spring opened last
fails on the mode-I-led toughness). Kept as a strict xfail: a law that fixes it makes the
xfail fail. The law books as dissipated what its tractions worked (0.51526 N/mm, within
1e-5 of the work; before session 9 it booked 0.4865, −5.6 %: the damage a change of mixity
adds at a fixed equivalent opening was left out), also in steps of a quarter leg.

This is the default, traction mode mix; the energy mode mix (``cohesive.mode_mix =
energy``) meets G_c of the work ratio on this path and others:
``tests/unit/laws/test_energy_mix.py``.
"""

import numpy as np
import pytest

from cdbbm_fx.laws.bilinear import (
    CohesiveState,
    MixedModeCriterion,
    MixedModeLaw,
    ModeMix,
    dissipated_energy_density,
    evaluate_cohesive,
)

G_IC, G_IIC, ETA = 0.26, 1.002, 2.0
DY = 0.25  # mm


def _law():
    return MixedModeLaw.from_parameters(
        sigma_c=57.0, tau_c=85.06, G_Ic=G_IC, G_IIc=G_IIC, normal_stiffness=9.0e3 / DY,
        shear_stiffness=5.2e3 / DY, criterion=MixedModeCriterion.BK, bk_eta=ETA,
        coupled=True, mode_mix=ModeMix.TRACTION)


def _shear_then_open(law, points=400):
    """Walk the two legs; return (W_I, W_II, state) at failure [N/mm]."""
    n0, s0 = law.normal.onset_opening, law.shear.onset_opening
    leg1 = np.linspace(0.0, 1.5 * s0, points + 1)[1:]
    leg2 = np.linspace(0.0, 12.0 * n0, points + 1)[1:]
    dn = np.concatenate([np.zeros(points), leg2])
    ds = np.concatenate([leg1, np.full(points, 1.5 * s0)])
    state = CohesiveState.intact(1)
    w_n = w_s = 0.0
    prev = (0.0, 0.0, 0.0, 0.0)
    for n, s in zip(dn, ds, strict=True):
        resp, state = evaluate_cohesive(law, [n], [s], state)
        tn, ts = resp.normal_traction[0], resp.shear_traction[0]
        w_n += 0.5 * (tn + prev[0]) * (n - prev[2])
        w_s += 0.5 * (ts + prev[1]) * (s - prev[3])
        prev = (tn, ts, n, s)
        if state.failed[0]:
            return w_n, w_s, state
    raise AssertionError("the spring did not fail on the path")


@pytest.fixture(scope="module")
def walk():
    return _shear_then_open(_law())


def test_the_path_is_mixed_and_breaks_the_spring(walk):
    w_n, w_s, state = walk
    assert state.failed[0]
    beta_w = w_s / (w_n + w_s)
    assert 0.3 < beta_w < 0.9  # both modes work: a genuinely mixed path
    assert w_n + w_s > G_IC  # more than pure mode I, less than pure mode II
    assert w_n + w_s < G_IIC


@pytest.mark.xfail(strict=True, reason="measured: work 0.5153 N/mm, −11.3 % of G_c(β_w = "
                   "0.657) = 0.5806 (r_f follows the current mixity, issue #15)")
def test_work_to_failure_is_the_bk_toughness_of_its_work_ratio(walk):
    w_n, w_s, _ = walk
    beta_w = w_s / (w_n + w_s)
    assert w_n + w_s == pytest.approx(G_IC + (G_IIC - G_IC) * beta_w**ETA, rel=0.02)


def test_booked_dissipation_is_the_work_to_failure(walk):
    w_n, w_s, state = walk
    booked = dissipated_energy_density(_law(), state)[0]
    assert booked == pytest.approx(w_n + w_s, rel=1e-3)


def test_booked_dissipation_does_not_depend_on_the_step(walk):
    """Four evaluations per leg book the fine walk's work: the law integrates inside a step."""
    w_n, w_s, _ = walk
    _, _, coarse = _shear_then_open(_law(), points=4)
    assert dissipated_energy_density(_law(), coarse)[0] == pytest.approx(w_n + w_s, rel=1e-3)
