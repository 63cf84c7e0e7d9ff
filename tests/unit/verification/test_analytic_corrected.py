# SPDX-License-Identifier: MIT
"""Corrected MMB beam theory: plain beam theory at χ = 0, energy identity, validation."""

from __future__ import annotations

import numpy as np
import pytest

from verification.analytic import (
    mmb_curve,
    mmb_energy_release_rates,
    mmb_mouth_opening,
    williams_chi,
)
from verification.analytic_corrected import mmb_corrected_curve

MMB = {"length": 30.0, "a0": 9.0, "h": 1.0, "B": 5.0, "E": 7.0e4, "G_Ic": 1.002,
       "G_IIc": 1.002, "lever_c": 13.1}


@pytest.mark.parametrize("criterion", ["quadratic", "linear"])
def test_chi_zero_is_plain_beam_theory(criterion):
    d, p, a = mmb_corrected_curve(**MMB, nu=0.25, chi=0.0, criterion=criterion)
    # exact check at the plain theory's own formulas: G_I, G_II at the critical load
    g_I, g_II = mmb_energy_release_rates(p[1:], a[1:], c=13.1, L=15.0, h=1.0, B=5.0, E=7.0e4)
    e = 2 if criterion == "quadratic" else 1
    assert (g_I / 1.002) ** e + (g_II / 1.002) ** e == pytest.approx(np.ones(a.size - 1))
    opening = mmb_mouth_opening(p[1:], a[1:], c=13.1, L=15.0, h=1.0, B=5.0, E=7.0e4)
    assert d[1:] == pytest.approx(opening, rel=1e-12)
    # and the plain curve's initiation point (the end of its linear branch) is the same
    ref_d, ref_p, ref_a = mmb_curve(**MMB, max_delta=10.0, criterion=criterion)
    first = int(np.argmax(ref_a > 9.0)) - 1
    assert (d[1], p[1]) == pytest.approx((ref_d[first], ref_p[first]), rel=1e-9)


def test_energy_identity_with_the_correction():
    chi = williams_chi(7.0e4, 0.25)
    d, p, a = mmb_corrected_curve(**MMB, nu=0.25)
    ei = 7.0e4 * 5.0 / 12.0
    p_I = (3 * 13.1 - 15.0) / 60.0

    def c_I(x):
        return 2 * p_I**2 * (x + chi) ** 3 / (3 * ei)

    x, eps = a[50], 1e-5
    g_fd = p[50] ** 2 / (2 * 5.0) * (c_I(x + eps) - c_I(x - eps)) / (2 * eps)
    assert g_fd == pytest.approx((p_I * p[50] * (x + chi)) ** 2 / (5.0 * ei), rel=1e-8)
    assert d[50] == pytest.approx(p[50] * c_I(x) / p_I, rel=1e-12)
    # the root rotation softens the pre-peak line by (a0 + χh)³/a0³
    d0, p0 = mmb_corrected_curve(**MMB, nu=0.25, chi=0.0)[:2]
    assert (d[1] / p[1]) / (d0[1] / p0[1]) == pytest.approx((9 + chi) ** 3 / 9**3)


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="a0"):
        mmb_corrected_curve(**{**MMB, "a0": 20.0}, nu=0.25)
    with pytest.raises(ValueError, match="criterion"):
        mmb_corrected_curve(**MMB, nu=0.25, criterion="cubic")
    with pytest.raises(ValueError, match="G_Ic"):
        mmb_corrected_curve(**{**MMB, "G_Ic": 0.0}, nu=0.25)
