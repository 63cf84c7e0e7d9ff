# SPDX-License-Identifier: MIT
"""The coupled BK law's energy mode mix (``cohesive.mode_mix = energy``, issue #15).

The law of the laminate MMB (σc = 57, τc = 85.06 MPa, K = E2/dy, G12/dy at dy = 0.25 mm,
G_Ic = 0.26, G_IIc = 1.002 N/mm, η = 2) and one with unequal final-opening ratios in the
two modes (τc = 60 MPa), so that a change of mixity changes the triangle's r_f.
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
from cdbbm_fx.laws.energy_mix import _Constants, _Path, _power, integrate_energy_mix
from cdbbm_fx.scene import SceneError, create_scene

G_IC, G_IIC, ETA = 0.26, 1.002, 2.0
DY = 0.25  # mm
EPS = np.finfo(np.float64).eps


def _law(mode_mix=ModeMix.ENERGY, tau_c=85.06):
    return MixedModeLaw.from_parameters(
        sigma_c=57.0, tau_c=tau_c, G_Ic=G_IC, G_IIc=G_IIC, normal_stiffness=9.0e3 / DY,
        shear_stiffness=5.2e3 / DY, criterion=MixedModeCriterion.BK, bk_eta=ETA,
        coupled=True, mode_mix=mode_mix)


def _bk(beta):
    return G_IC + (G_IIC - G_IC) * beta**ETA


def _walk(law, dn, ds):
    """Evaluate ``law`` along the points ``dn, ds`` [mm] (one spring) until it fails.

    Returns the work of the tractions per mode (trapezoids) [N/mm], the states and the
    responses of the points walked.
    """
    state = CohesiveState.intact(1)
    w = np.zeros(2)
    prev = np.zeros(4)
    states, responses = [], []
    for n, s in zip(dn, ds, strict=True):
        resp, state = evaluate_cohesive(law, [n], [s], state)
        t = np.array([resp.normal_traction[0], resp.shear_traction[0]])
        w += 0.5 * (t + prev[:2]) * (np.array([n, s]) - prev[2:])
        prev = np.array([*t, n, s])
        states.append(state)
        responses.append(resp)
        if state.failed[0]:
            break
    return w, states, responses


def _legs(law, first, second, points=400):
    """Two straight legs in normalised openings (x_n, x_s): to ``first``, then ``second``."""
    n0, s0 = law.normal.onset_opening, law.shear.onset_opening
    s = np.linspace(0.0, 1.0, points + 1)[1:]
    xn = np.concatenate([s * first[0], first[0] + s * (second[0] - first[0])])
    xs = np.concatenate([s * first[1], first[1] + s * (second[1] - first[1])])
    return xn * n0, xs * s0


# the shear-then-open path of test_coupled_nonproportional.py, its reverse, and one that
# turns from mixed mode to shear; all go far enough to break the spring
PATHS = {
    "shear then open": ((0.0, 1.5), (12.0, 1.5)),
    "open then shear": ((1.5, 0.0), (1.5, 12.0)),
    "mixed then shear": ((1.2, 1.2), (1.2, 14.0)),
    "shear then open, far": ((0.0, 3.0), (12.0, 3.0)),
}


@pytest.mark.parametrize("tau_c", [85.06, 60.0])
@pytest.mark.parametrize("angle", [0.0, 0.3, 0.785, 1.2, np.pi / 2])
def test_proportional_paths_are_the_traction_rule(angle, tau_c):
    """Same damage, tractions, dissipation and failure on a radial path with an unloading
    and a compression (to round-off: the triangle's r_f is the traction rule's)."""
    laws = [_law(m, tau_c) for m in (ModeMix.TRACTION, ModeMix.ENERGY)]
    n0, s0 = laws[0].normal.onset_opening, laws[0].shear.onset_opening
    r = np.concatenate([np.linspace(0.0, 2.0, 9), np.linspace(2.0, 0.5, 4),
                        [-0.5, 0.5], np.linspace(2.0, 14.0, 25)])[1:]
    out = []
    for law in laws:
        state, rows = CohesiveState.intact(1), []
        for x in r:
            resp, state = evaluate_cohesive(law, [x * n0 * np.cos(angle)],
                                            [x * s0 * np.sin(angle)], state)
            rows.append([resp.damage[0], resp.normal_traction[0], resp.shear_traction[0],
                         state.dissipated[0], float(state.failed[0])])
        out.append(np.array(rows))
    assert out[1][-1, 4] == out[0][-1, 4] == 1.0  # both break on the path
    scale = np.max(np.abs(out[0]), axis=0)
    np.testing.assert_allclose(out[1], out[0], rtol=0, atol=1e-12 * float(np.max(scale)))


@pytest.mark.parametrize("tau_c", [85.06, 60.0])
@pytest.mark.parametrize("name", sorted(PATHS))
def test_energy_to_failure_is_the_bk_toughness_of_its_work_ratio(name, tau_c):
    """W = G_c(W_II/W) with the work of the tractions; the traction rule misses it."""
    law = _law(tau_c=tau_c)
    w, states, _ = _walk(law, *_legs(law, *PATHS[name]))
    assert states[-1].failed[0]
    beta_w = w[1] / w.sum()
    assert 0.05 < beta_w < 0.95  # a genuinely mixed path
    assert w.sum() == pytest.approx(_bk(beta_w), rel=1e-3)
    # the booked ledger is the work, and it meets the criterion to round-off
    booked = dissipated_energy_density(law, states[-1])[0]
    assert booked == pytest.approx(w.sum(), rel=1e-3)


def test_the_traction_rule_misses_it_on_the_same_path():
    """The reference the option fixes (−11 % on shear-then-open, test_coupled_nonproportional)."""
    law = _law(ModeMix.TRACTION)
    w, _, _ = _walk(law, *_legs(law, *PATHS["shear then open"]))
    assert w.sum() / _bk(w[1] / w.sum()) - 1.0 < -0.1


@pytest.mark.parametrize("name", sorted(PATHS))
def test_booked_energy_does_not_depend_on_the_step(name):
    """Four evaluations per leg book the fine walk's energy: the law integrates each step."""
    law = _law()
    _, fine, _ = _walk(law, *_legs(law, *PATHS[name]))
    _, coarse, _ = _walk(law, *_legs(law, *PATHS[name], points=4))
    assert coarse[-1].failed[0]
    assert (dissipated_energy_density(law, coarse[-1])[0]
            == pytest.approx(dissipated_energy_density(law, fine[-1])[0], rel=2e-3))


def _random_walk(law, seed, n, steps, lows, high=1.0):
    """Random increments of (δ_n, δ_s) in [low, high) onset openings: yields the openings
    [mm] and the evaluation ``(response, new state, old state)`` of each step."""
    n0, s0 = law.normal.onset_opening, law.shear.onset_opening
    rng = np.random.default_rng(seed)
    state = CohesiveState.intact(n)
    dn, ds = np.zeros(n), np.zeros(n)
    for _ in range(steps):
        dn = dn + rng.uniform(lows[0], high, n) * n0
        ds = ds + rng.uniform(lows[1], high, n) * s0
        resp, new = evaluate_cohesive(law, dn, ds, state)
        yield dn, ds, (resp, new, state)
        state = new


def test_no_healing_on_a_random_walk():
    """Damage and dissipation never decrease; failed springs stay failed and unloaded."""
    law = _law()
    for dn, _, (resp, new, state) in _random_walk(law, 15, 200, 12, (-1.5, -2.0), 2.0):
        assert np.all(new.damage >= state.damage)
        assert np.all(new.dissipated >= state.dissipated - 1e-15)
        assert np.all(new.failed >= state.failed)
        assert np.all(resp.shear_traction[new.failed] == 0.0)
        assert np.all(resp.normal_traction[new.failed & (dn > 0.0)] == 0.0)
    # the walk broke some, not all, and left others softening
    assert 0 < np.count_nonzero(new.failed) < new.size
    assert np.count_nonzero((new.damage > 0.0) & ~new.failed) > 10
    # a failed spring dissipated at most the toughest mode's energy
    assert np.all(dissipated_energy_density(law, new) <= G_IIC * (1.0 + 1e-9))


def _random_softening_state(law, seed):
    """A state after 5 random steps and openings of a 6th from it [mm] (200 springs)."""
    for dn, ds, (_, state, _) in _random_walk(law, seed, 200, 5, (-0.3, -0.5)):
        pass
    rng = np.random.default_rng(seed + 1)
    return (state, dn + rng.uniform(0.0, 0.5, dn.size) * law.normal.onset_opening,
            ds + rng.uniform(-0.2, 0.5, ds.size) * law.shear.onset_opening)


def test_tangent_matches_finite_differences_on_non_proportional_steps():
    """The forward-mode tangent is the derivative of the step's tractions (central
    differences, h = 1e-6 of the onset openings: error O(h²) plus round-off/h)."""
    law = _law()
    state, dn, ds = _random_softening_state(law, 7)
    resp, _ = evaluate_cohesive(law, dn, ds, state)
    soft = (resp.damage > 0.0) & (resp.damage < 1.0)
    assert np.count_nonzero(soft) > 100
    tangents = {(0, 0): resp.normal_tangent, (0, 1): resp.normal_shear_tangent,
                (1, 0): resp.shear_normal_tangent, (1, 1): resp.shear_tangent}
    for j, h in enumerate((1e-6 * law.normal.onset_opening, 1e-6 * law.shear.onset_opening)):
        e = np.eye(2)[j] * h
        plus, _ = evaluate_cohesive(law, dn + e[0], ds + e[1], state)
        minus, _ = evaluate_cohesive(law, dn - e[0], ds - e[1], state)
        for i, name in enumerate(("normal_traction", "shear_traction")):
            fd = (getattr(plus, name) - getattr(minus, name)) / (2.0 * h)
            err = np.abs(tangents[i, j] - fd)[soft] / law.normal.stiffness
            assert np.max(err) < 1e-7, (i, j, np.max(err))
    # the damage's own share of the tangent is not negligible (else the test is vacuous)
    secant = {0: resp.normal_secant, 1: resp.shear_secant}
    assert np.max(np.abs(resp.normal_tangent - secant[0])[soft]) > 0.1 * law.normal.stiffness


def test_springs_evaluated_together_are_each_integrated_alone():
    """The per-spring loop keeps the springs apart (an index slip would mix their
    histories): each spring evaluated alone, with the same sub-interval count, gets its
    result within the ΔD Newton's tolerance (|f| ≤ 1e-13 G_max, iterated in lockstep over
    the springs evaluated together; measured ≤ 7e-14 of each column's largest value)."""
    law = _law()
    state, dn, ds = _random_softening_state(law, 5)
    rows = ~state.failed & (state.damage > 0.0)
    assert np.count_nonzero(rows) > 100
    for intervals in (1, 7):
        together = integrate_energy_mix(law, state, dn, ds, rows, intervals)
        for j, i in enumerate(np.flatnonzero(rows)[::9]):
            alone = integrate_energy_mix(law, state, dn, ds, np.arange(rows.size) == i,
                                         intervals)
            assert alone.failed[0] == together.failed[j * 9]
            for name in ("damage", "dissipated", "dissipated_shear", "dd_dn", "dd_ds"):
                col = getattr(together, name)
                assert (abs(getattr(alone, name)[0] - col[j * 9])
                        <= 1e-12 * np.max(np.abs(col))), (name, i)


@pytest.mark.parametrize("e", [2.0, 0.5, -1.0, 1.0, 0.0, 1.45, 2.284])
def test_the_power_is_numpys(e):
    """The loop's B^η is NumPy's ``array ** scalar`` (:meth:`MixedModeLaw.bk_toughness`)
    to the bit, fast paths included (e = 2, 0.5, −1 differ from C's ``pow`` in ~0.1 % of
    the values)."""
    b = np.random.default_rng(0).uniform(0.0, 1.0, 20000)
    np.testing.assert_array_equal([_power(x, e) for x in b.tolist()], b**e)


def test_path_values_are_those_of_its_duals():
    """The threshold is checked on the path's float values and the step taken on its
    duals: the two agree to the bit (open, closed and compressed points, both signs)."""
    law = _law()
    c = _Constants(law)
    n0, s0 = law.normal.onset_opening, law.shear.onset_opening
    ends = [(-0.5, 0.0, 1.5, 2.0), (0.0, 0.0, 0.0, 0.0), (0.3, -1.0, -0.2, 1.0),
            (2.0, 0.5, 2.0, 0.5), (-1.0, -1.0, -2.0, 0.0)]
    for a, b, p, q in ends:
        path = _Path(c, a * n0, b * s0, p * n0, q * s0, 8)
        for k in range(8):
            r_a, r_b, g, beta = path.duals(k)
            assert (r_a.v, r_b.v, g.v, beta.v) == (path.r[k], path.r[k + 1], path.g[k],
                                                   path.beta[k])


def test_the_mode_two_ledger_survives_a_checkpoint():
    """D_II sits in the state's arrays: a state rebuilt from them continues identically."""
    law = _law()
    state, dn, ds = _random_softening_state(law, 3)
    fields = {k: np.array(v) for k, v in state.__dict__.items()}
    rebuilt = CohesiveState(**fields)
    a, sa = evaluate_cohesive(law, dn, ds, state)
    b, sb = evaluate_cohesive(law, dn, ds, rebuilt)
    np.testing.assert_array_equal(a.damage, b.damage)
    np.testing.assert_array_equal(sa.dissipated, sb.dissipated)
    # and it is used: zeroing it changes the damage of the softening springs
    fields["failure_energy"] = np.where(state.failed, state.failure_energy, 0.0)
    c, _ = evaluate_cohesive(law, dn, ds, CohesiveState(**fields))
    assert np.max(np.abs(c.damage - a.damage)) > 1e-3


def test_scene_parameter_selects_the_rule_and_bad_input_fails_before_any_mesh():
    from cdbbm_fx.terms.cohesive import create_cohesive_law

    coupled_bk = {"cohesive.criterion": "bk", "cohesive.mixed_mode": "coupled",
                  "cohesive.sigma_c": 57.0, "cohesive.tau_c": 85.06}
    law = create_cohesive_law(create_scene("mmb", {**coupled_bk,
                                                   "cohesive.mode_mix": "energy"}))
    assert law.mode_mix is ModeMix.ENERGY
    assert create_cohesive_law(create_scene("mmb", coupled_bk)).mode_mix is ModeMix.TRACTION
    with pytest.raises(SceneError, match=r"cohesive\.mode_mix = 'mixed'"):
        create_scene("mmb", {**coupled_bk, "cohesive.mode_mix": "mixed"})
    with pytest.raises(SceneError, match=r"cohesive\.mode_mix = energy.*criterion = bk"):
        create_scene("mmb", {"cohesive.mixed_mode": "coupled", "cohesive.mode_mix": "energy"})
    with pytest.raises(SceneError, match=r"cohesive\.mode_mix = energy.*mixed_mode = coupled"):
        create_scene("mmb", {"cohesive.criterion": "bk", "cohesive.mode_mix": "energy"})
    with pytest.raises(ValueError, match="mode_mix = energy needs the coupled law"):
        MixedModeLaw.from_parameters(sigma_c=57.0, tau_c=85.06, G_Ic=G_IC, G_IIc=G_IIC,
                                     normal_stiffness=3.6e4, shear_stiffness=2.08e4,
                                     mode_mix=ModeMix.ENERGY)
    with pytest.raises(TypeError, match="mode_mix must be a ModeMix"):
        _law(mode_mix="energy")
    with pytest.raises(ValueError, match="choose traction or energy"):
        ModeMix.from_name("Energy")


def test_the_fe_reference_builds_the_scene_mode_mix():
    from reference_fem.config import create_fem_config

    scene = create_scene("mmb", {"cohesive.criterion": "bk", "cohesive.mixed_mode": "coupled",
                                 "cohesive.sigma_c": 57.0, "cohesive.tau_c": 85.06,
                                 "cohesive.mode_mix": "energy"})
    assert create_fem_config(scene).law.mode_mix is ModeMix.ENERGY
