# SPDX-License-Identifier: MIT
"""verification.mmb_bk: the laminate MMB-BK case's levers, strengths and wiring (no runs).

The levers are checked against the mode ratio computed afresh from the arm moments
(:func:`verification.analytic.mmb_energy_release_rates` at the corrected crack lengths),
not from the lever formula; the levers are rounded to 1 µm, which moves β by < 1e-5.
"""

import math

import numpy as np
import pytest

from cdbbm_fx.laws.elastic import create_elastic_law
from cdbbm_fx.scene import create_scene
from verification import analytic as an
from verification import analytic_ply as ply
from verification.cases import CASES
from verification.fracture import evaluate_case, scene_defaults
from verification.metrics import Curve
from verification.mmb_bk import (
    MMB_BK,
    MMB_BK_SPECIMEN,
    MODE_RATIOS,
    compare_mmb_bk,
    mmb_bk_theory,
    ratio_overrides,
)
from verification.runner import case_defaults


def _scene(beta, **extra):
    return create_scene("mmb", {**ratio_overrides(beta), **extra})


@pytest.mark.parametrize("beta", MODE_RATIOS)
def test_each_ratio_lever_gives_its_mode_ratio_at_a0(beta):
    s = _scene(beta)
    g = s.geometry
    e11, e22, g13 = ply.ply_moduli(create_elastic_law(s.material))
    chi_h = ply.orthotropic_chi(e11, e22, g13) * g.half_height
    geo = dict(c=g.lever_c, L=0.5 * g.length, h=g.half_height, B=g.thickness, E=e11)
    g_I = an.mmb_energy_release_rates(1.0, g.a0 + chi_h, **geo)[0]
    g_II = an.mmb_energy_release_rates(1.0, g.a0 + 0.42 * chi_h, **geo)[1]
    assert float(g_II / (g_I + g_II)) == pytest.approx(beta, abs=1e-5)
    # without the corrections the same lever gives another ratio: the test can tell
    plain = an.mmb_energy_release_rates(1.0, g.a0, **geo)
    assert abs(float(plain[1] / (plain[0] + plain[1])) - beta) > 0.01


def test_shear_strength_meets_turons_condition_in_both_methods():
    """K_s = K_n (G_Ic/G_IIc)(τc/σc)² with the Eq. 32 stiffness of any row height."""
    s = _scene(0.5, **{"mesh.dy": 0.125})
    c = s.cohesive
    assert (c.sigma_c, c.G_Ic, c.G_IIc, c.criterion, c.mixed_mode, c.mode_mix) == (
        57.0, 0.26, 1.002, "bk", "coupled", "energy")
    for dy in (0.5, 0.125):
        kn, ks = create_elastic_law(s.material).interface_stiffness(dy)
        assert ks == pytest.approx(kn * c.G_Ic / c.G_IIc * (c.tau_c / c.sigma_c) ** 2,
                                   rel=2e-4)  # τc rounded to 0.01 MPa
    assert c.tau_c == pytest.approx(57.0 * math.sqrt(1.002 / 0.26 * 5.2 / 9.0), abs=0.005)


def test_theory_is_the_laminate_and_the_case_runs_on_mmb():
    p = {**case_defaults("mmb"), **ratio_overrides(0.5)}
    curves = mmb_bk_theory(p)
    (d, load), (_, load_plain) = curves.values()
    s = _scene(0.5)
    e11, e22, g13 = ply.ply_moduli(create_elastic_law(s.material))
    p0, _ = ply.mmb_ply_critical_load(
        np.array([30.0]), c=s.geometry.lever_c, L=50.0, h=1.5, B=20.0, E11=e11, E22=e22,
        G13=g13, G_Ic=0.26, G_IIc=1.002, criterion="bk", bk_eta=2.0)
    assert load.max() == pytest.approx(float(p0[0]), rel=1e-12)
    assert load_plain.max() > load.max()  # plain theory: stiffer arms, higher peak
    assert d.max() >= s.loading.max_delta
    assert CASES["mmb_bk"] is MMB_BK and MMB_BK.case == "mmb" and MMB_BK.key == "mmb_bk"
    # the case's default curves come from its own specimen, not the bare mmb defaults
    base = scene_defaults(MMB_BK)
    assert base["geometry.length"] == 100.0 and base["cohesive.tau_c"] == (
        MMB_BK_SPECIMEN["cohesive.tau_c"])
    result = evaluate_case(
        MMB_BK.__class__(**{**MMB_BK.__dict__, "variants": (), "cost": {}}), {}, True)
    assert max(next(iter(result["theory"].values()))["load"]) == pytest.approx(load.max())


def test_compare_reads_the_run_as_displacement_control():
    p = ratio_overrides(0.8)
    d, load = next(iter(mmb_bk_theory({**case_defaults("mmb"), **p}).values()))
    exact = compare_mmb_bk(d, load, p)
    assert abs(exact["peak_error"]) < 1e-12 and exact["branch_max_error"] < 1e-12
    # a run 2 % low everywhere with one traced snap-back loop (Δ going back)
    i = int(np.argmax(load)) + 50
    dd = np.concatenate([d[:i], d[i] - np.linspace(0.0, 0.05, 5), d[i:]])
    pp = 0.98 * np.concatenate([load[:i], np.linspace(load[i], 0.5 * load[i], 5), load[i:]])
    r = compare_mmb_bk(dd, pp, p)
    assert r["peak_error"] == pytest.approx(-0.02, abs=1e-12)
    assert r["branch_max_error"] == pytest.approx(0.02, abs=1e-9)
    assert r["branch_mean_error"] == pytest.approx(-0.02, abs=1e-9)
    assert r["branch_from"] == pytest.approx(float(d[np.argmax(load)]))
    assert Curve.of(dd, pp).delta.size < dd.size  # the loop was dropped
