# SPDX-License-Identifier: MIT
"""Tests of verification.analytic: closed-form curves of the paper's Section 7 benchmarks.

Every energy release rate on a propagation branch is recomputed independently from the
compliance by central finite differences, with a tolerance built from the finite-difference
error model (truncation ``da²·|C'''|/6`` plus round-off ``~eps·|C|/da``; the compliances are
piecewise cubic, so the truncation term is exact inside one piece). Compliances themselves
are checked against Castigliano integrals of the beam moments, built here from the loads
alone.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

_ROOT = Path(__file__).resolve().parents[3]
if str(_ROOT) not in sys.path:
    sys.path.insert(0, str(_ROOT))

from verification import analytic as an  # noqa: E402

EPS = np.finfo(float).eps

# Paper Section 7 parameters (Table 1, Figs. 10, 16, 20).
DCB = {"length": 30.0, "a0": 9.0, "h": 1.0, "B": 10.0, "E": 126000.0, "nu": 0.2,
       "G_Ic": 0.26}
ENF = {"length": 30.3, "a0": 9.0, "h": 1.0, "B": 3.0, "E": 70000.0, "G_IIc": 1.002}
MMB = {"length": 30.0, "a0": 9.0, "h": 1.0, "B": 5.0, "E": 70000.0, "G_Ic": 0.26,
       "G_IIc": 1.002}


def inertia(B: float, h: float) -> float:
    return B * h**3 / 12.0


def fd_derivative_error(compliance, a, da, dist):
    """Bound on |central difference − C'(a)| for a piecewise-cubic compliance.

    Inside one cubic piece the truncation error is exactly da²·C'''/6; C''' is measured
    with a third central difference of step H = dist/3 (exact for a cubic: a ± 2H stays in
    the piece). Round-off: each C evaluation carries ≲ 16 eps |C| (a few flops), so the
    difference quotient carries ≲ 16 eps |C|/da.
    """
    H = dist / 3.0

    def c(x):
        return np.asarray(compliance(x), dtype=float)

    c3 = (c(a + 2 * H) - 2 * c(a + H) + 2 * c(a - H) - c(a - 2 * H)) / (2 * H**3)
    return da**2 / 6.0 * np.abs(c3) + 16 * EPS * np.abs(c(a)) / da


def fd_step(dist, scale):
    """Step ≈ eps^(1/3)·scale, kept inside the current cubic piece (≤ dist/100)."""
    return np.minimum(6e-6 * scale, 0.01 * dist)


def fd_G_and_error(compliance, P, a, dist, *, B, scale):
    da = fd_step(dist, scale)
    G = an.propagation_energy_release_rate(compliance, P, a, B=B, da=da)
    err = P**2 / (2 * B) * fd_derivative_error(compliance, a, da, dist)
    return G, err


# ======================================================================================
# Section 7.1: Timoshenko cantilever
# ======================================================================================
CANT = {"L": 30.0, "h": 1.0, "E": 300000.0, "nu": 0.3, "B": 2.0}


@pytest.mark.parametrize("P", [1.0, -2.5])
def test_cantilever_resultants(P):
    L, h, B = CANT["L"], CANT["h"], CANT["B"]
    # 4-point Gauss–Legendre is exact for the (≤ quadratic) integrands: tolerance is eps.
    t, w = np.polynomial.legendre.leggauss(4)
    y = t * h / 2
    wy = w * h / 2
    for x in (0.0, 7.0, L):
        sxx, syy, sxy = an.timoshenko_cantilever_stress(x, y, P=P, L=L, h=h, B=B)
        shear = B * np.sum(wy * sxy)
        moment = -B * np.sum(wy * sxx * y)  # internal moment, +P(L − x) for +y tip load
        assert shear == pytest.approx(P, rel=1e-13)
        assert moment == pytest.approx(P * (L - x), rel=1e-13)
        assert np.all(syy == 0.0)
    # Traction-free faces y = ±h/2.
    _, syy, sxy = an.timoshenko_cantilever_stress(np.linspace(0, L, 7)[:, None],
                                                  np.array([-h / 2, h / 2]), P=P, L=L, h=h)
    assert np.max(np.abs(sxy)) <= 1e-13 * abs(P) * L
    # Sign convention: +P gives +u_y at the tip; clamp point fixed.
    ux0, uy0 = an.timoshenko_cantilever_displacement(0.0, 0.0, P=P, **CANT)
    assert ux0 == 0.0 and uy0 == 0.0
    tip = an.timoshenko_tip_deflection(P=P, **CANT)
    assert np.sign(tip) == np.sign(P)


def test_cantilever_displacement_gives_stress_through_hooke():
    """Finite-difference strains + plane-stress Hooke reproduce the stress field.

    The displacement is a cubic polynomial, so the central difference of step s has the
    exact error (s²/6)·∂³u: zero for ε_xx, ε_yy and, for γ_xy,
    (s²/6)(∂³u_x/∂y³ + ∂³u_y/∂x³) = −s²·k(3 + ν), k = P/(6EI). That predicted error is
    subtracted; what is left must be round-off, ≲ 16 eps·max|u|/s times the modulus.
    """
    P, L, h, E, nu, B = 1.0, CANT["L"], CANT["h"], CANT["E"], CANT["nu"], CANT["B"]
    X, Y = np.meshgrid(np.linspace(0.5, L - 0.5, 13), np.linspace(-h / 2, h / 2, 9))
    s = 1e-2

    def u(x, y):
        return an.timoshenko_cantilever_displacement(x, y, P=P, L=L, h=h, E=E, nu=nu, B=B)

    exx = (u(X + s, Y)[0] - u(X - s, Y)[0]) / (2 * s)
    eyy = (u(X, Y + s)[1] - u(X, Y - s)[1]) / (2 * s)
    gxy = ((u(X, Y + s)[0] - u(X, Y - s)[0]) + (u(X + s, Y)[1] - u(X - s, Y)[1])) / (2 * s)
    k = P / (6 * E * inertia(B, h))
    gxy += s**2 * k * (3 + nu)  # remove the exact truncation error
    shear_mod = E / (2 * (1 + nu))
    sxx = E / (1 - nu**2) * (exx + nu * eyy)
    syy = E / (1 - nu**2) * (eyy + nu * exx)
    sxy = shear_mod * gxy
    ref = an.timoshenko_cantilever_stress(X, Y, P=P, L=L, h=h, B=B)
    umax = np.max(np.abs(np.stack(u(X, Y))))
    tol = 16 * EPS * umax / s * E / (1 - nu**2)
    assert np.max(np.abs(sxx - ref[0])) <= tol
    assert np.max(np.abs(syy - ref[1])) <= tol
    assert np.max(np.abs(sxy - ref[2])) <= tol
    # The truncation correction matters: without it the shear check fails.
    assert shear_mod * s**2 * k * (3 + nu) > 10 * tol


def test_cantilever_euler_bernoulli_limit():
    P, L, E, nu, B = 1.0, 30.0, 300000.0, 0.3, 1.0
    previous = math.inf
    for h in (3.0, 1.0, 0.3, 0.03):
        I = inertia(B, h)
        x = np.linspace(0.0, L, 31)
        v = an.timoshenko_midplane_deflection(x, P=P, L=L, h=h, E=E, nu=nu, B=B)
        v_eb = P * x**2 * (3 * L - x) / (6 * E * I)
        tip = an.timoshenko_tip_deflection(P=P, L=L, h=h, E=E, nu=nu, B=B)
        shear_part = (4 + 5 * nu) * h**2 / (8 * L**2)  # relative shear correction at the tip
        assert tip / (P * L**3 / (3 * E * I)) - 1 == pytest.approx(shear_part, rel=1e-9)
        rel = np.max(np.abs(v - v_eb)) / v_eb[-1]
        assert rel <= shear_part * (1 + 1e-9)
        assert rel < previous
        previous = rel
    assert previous < 1e-5


# ======================================================================================
# Section 7.2: DCB
# ======================================================================================
@pytest.mark.parametrize("root_rotation", [False, True])
def test_dcb_propagation_G_from_compliance(root_rotation):
    p = DCB
    chi = an.williams_chi(p["E"], p["nu"]) if root_rotation else 0.0
    d, P, a = an.dcb_curve(**p, max_delta=2.0, n=80, root_rotation=root_rotation,
                           return_crack_length=True)
    prop = (a > p["a0"]) & (a < p["length"])
    assert prop.sum() > 40

    def comp(x):
        return an.dcb_compliance(x, h=p["h"], B=p["B"], E=p["E"], chi=chi)

    # C = Δ/P at fixed a is the compliance.
    np.testing.assert_allclose(d[prop] / P[prop], comp(a[prop]), rtol=1e-13)
    dist = np.minimum(a[prop] + chi * p["h"], p["length"] - a[prop])
    G, err = fd_G_and_error(comp, P[prop], a[prop], dist, B=p["B"], scale=p["length"])
    assert np.all(np.abs(G - p["G_Ic"]) <= 4 * err + 8 * EPS * p["G_Ic"])
    # Non-trivial: a 1e-6 change of G_Ic would be seen.
    assert np.max(4 * err) < 1e-6 * p["G_Ic"]


@pytest.mark.parametrize("root_rotation", [False, True])
def test_dcb_branches_join_at_a0(root_rotation):
    p = DCB
    chi = an.williams_chi(p["E"], p["nu"]) if root_rotation else 0.0
    geo = {"h": p["h"], "B": p["B"], "E": p["E"]}
    P_A = an.dcb_initiation_load(a0=p["a0"], G_Ic=p["G_Ic"], chi=chi, **geo)
    d_A = an.dcb_precrack_delta(P_A, a0=p["a0"], nu=p["nu"], root_rotation=root_rotation,
                                **geo)
    assert an.dcb_propagation_load(d_A, G_Ic=p["G_Ic"], **geo) == pytest.approx(P_A,
                                                                                rel=1e-13)
    a_eff = an.dcb_crack_length(P_A, G_Ic=p["G_Ic"], **geo)
    assert a_eff == pytest.approx(p["a0"] + chi * p["h"], rel=1e-13)
    assert an.dcb_energy_release_rate(P_A, p["a0"], chi=chi, **geo) == pytest.approx(
        p["G_Ic"], rel=1e-13)
    # The curve is continuous: between samples the load changes no faster than the
    # steepest branch slope, 1/C(a0) (propagation: |dP/dΔ| = P/(2Δ) = 1/(2C) ≤ 1/C(a0)).
    d, P = an.dcb_curve(**p, max_delta=4.0, n=120, root_rotation=root_rotation)
    slope = 1.0 / an.dcb_compliance(p["a0"], chi=chi, **geo)
    assert np.all(np.abs(np.diff(P)) <= slope * np.diff(d) * (1 + 1e-9))
    assert np.all(np.diff(d) > 0)
    assert np.max(P) == pytest.approx(P_A, rel=1e-13)


def test_dcb_end_branch_at_full_separation():
    p = DCB
    geo = {"h": p["h"], "B": p["B"], "E": p["E"]}
    d, P, a = an.dcb_curve(**p, max_delta=5.0, n=120, return_crack_length=True)
    end = a == p["length"]
    c_end = an.dcb_compliance(p["length"], **geo)
    # Straight line through the origin with the compliance of two 2L cantilevers.
    np.testing.assert_allclose(d[end] / P[end], c_end, rtol=1e-13)
    first = np.argmax(end)
    P_end = math.sqrt(p["B"] * p["E"] * inertia(p["B"], p["h"]) * p["G_Ic"]) / p["length"]
    assert P[first] == pytest.approx(P_end, rel=1e-12)  # = propagation branch at a = 2L
    assert d[-1] == pytest.approx(5.0, rel=1e-14)
    # Timoshenko end branch: shear deformation adds compliance, C_end > C(2L).
    d_t, P_t, _a_t = an.dcb_curve(**p, max_delta=5.0, n=120, end_branch="timoshenko",
                                 return_crack_length=True)
    c_t = d_t[-1] / P_t[-1]
    expected = 2 * an.timoshenko_tip_deflection(P=1.0, L=p["length"], h=p["h"], E=p["E"],
                                                nu=p["nu"], B=p["B"])
    assert c_t == pytest.approx(expected, rel=1e-13)
    assert c_t > c_end


def test_dcb_table2_exact_column_is_098_times_beam_theory():
    """Paper Table 2 'Exact' = 0.98000 × P(Δ) of the corrected Eq. 39, in every row.

    Printed values have 6 decimals (relative rounding ≤ 5e-7/24 ≈ 2e-8), so 1e-6 is a safe
    bound on the ratio; the factor is what B = 9.8 mm instead of 10 mm would give.
    """
    p = DCB
    table = {0.50: 41.708328, 0.75: 34.054707, 1.00: 29.492242, 1.25: 26.378663,
             1.50: 24.080314}
    delta = np.array(list(table))
    P = an.dcb_propagation_load(delta, h=p["h"], B=p["B"], E=p["E"], G_Ic=p["G_Ic"])
    ratio = np.array(list(table.values())) / P
    print("DCB Table 2: beam-theory P =", np.round(P, 6), "ratio Exact/P =", ratio)
    np.testing.assert_allclose(ratio, 0.98, rtol=1e-6)
    P_98 = an.dcb_propagation_load(delta, h=p["h"], B=0.98 * p["B"], E=p["E"],
                                   G_Ic=p["G_Ic"])
    np.testing.assert_allclose(P_98, list(table.values()), rtol=1e-6)


def test_williams_chi_value():
    # ν = 0.2: E/G = 2.4, Γ = 2.832, χ = sqrt(2.4/11·(3 − 2·(2.832/3.832)²)).
    expected = math.sqrt(2.4 / 11 * (3 - 2 * (2.832 / 3.832) ** 2))
    assert an.williams_chi(126000.0, 0.2) == pytest.approx(expected, rel=1e-14)
    assert an.williams_chi(E=1.0, nu=0.2) == pytest.approx(expected, rel=1e-14)


# ======================================================================================
# Section 7.3: ENF
# ======================================================================================
def enf_castigliano_compliance(a, L, h, B, E):
    """2U/P² from the moment M(x) of the simply supported beam (independent of C(a))."""
    I = inertia(B, h)

    def m(x):  # moment per unit central load
        return 0.5 * x if x <= L else 0.5 * (2 * L - x)

    def cracked(x):
        return m(x) ** 2 / (2 * E * 2 * I)

    def intact(x):
        return m(x) ** 2 / (2 * E * 8 * I)

    u = 0.0
    if a > 0:
        u += integrate.quad(cracked, 0, a, points=[L] if a > L else None, epsabs=0,
                            epsrel=1e-13)[0]
    if a < 2 * L:
        u += integrate.quad(intact, a, 2 * L, points=[L] if a < L else None, epsabs=0,
                            epsrel=1e-13)[0]
    return 2 * u


def test_enf_compliance_matches_castigliano():
    L, h, B, E = ENF["length"] / 2, ENF["h"], ENF["B"], ENF["E"]
    for a in (0.0, 3.0, 9.0, L, 20.0, 29.0, 2 * L):
        ref = enf_castigliano_compliance(a, L, h, B, E)
        assert an.enf_compliance(a, L=L, h=h, B=B, E=E) == pytest.approx(ref, rel=1e-11)
    # Fully cracked (Eq. 45): two free arms, C = L³/(12EI).
    assert an.enf_compliance(2 * L, L=L, h=h, B=B, E=E) == pytest.approx(
        L**3 / (12 * E * inertia(B, h)), rel=1e-14)


def test_enf_G_from_compliance_on_both_branches():
    p = ENF
    L = p["length"] / 2
    geo = {"L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    d, P, a = an.enf_curve(**p, max_delta=3.0, n=200)
    prop = a > p["a0"]
    ap, Pp, dp = a[prop], P[prop], d[prop]
    dist = np.minimum.reduce([ap, np.abs(ap - L), 2 * L - ap])
    keep = dist > 1e-3 * L
    ap, Pp, dp, dist = ap[keep], Pp[keep], dp[keep], dist[keep]
    assert np.sum(ap < L) > 20 and np.sum(ap > L) > 20  # both branches covered

    def comp(x):
        return an.enf_compliance(x, **geo)

    np.testing.assert_allclose(dp / Pp, comp(ap), rtol=1e-13)
    G, err = fd_G_and_error(comp, Pp, ap, dist, B=p["B"], scale=L)
    assert np.all(np.abs(G - p["G_IIc"]) <= 4 * err + 8 * EPS * p["G_IIc"])
    assert np.max(4 * err) < 1e-5 * p["G_IIc"]
    # The closed-form G agrees too.
    np.testing.assert_allclose(an.enf_energy_release_rate(Pp, ap, **geo), p["G_IIc"],
                               rtol=1e-13)


def test_enf_branches_join_at_L_and_end_at_2L():
    p = ENF
    L = p["length"] / 2
    kw = {"L": L, "h": p["h"], "B": p["B"], "E": p["E"], "G_IIc": p["G_IIc"]}
    e = 1e-9
    (d_lo, d_hi), (P_lo, P_hi) = an.enf_propagation([L * (1 - e), L * (1 + e)], **kw)
    # Δ and P are C¹ across L (dC/da continuous), so the gap is O(e): 10·e covers it.
    assert d_hi == pytest.approx(d_lo, rel=10 * e)
    assert P_hi == pytest.approx(P_lo, rel=10 * e)
    d_L, P_L = an.enf_propagation(L, **kw)
    C_L = 5 * L**3 / (96 * p["E"] * inertia(p["B"], p["h"]))  # (2+3)L³ = (8−3)L³
    assert d_L / P_L == pytest.approx(C_L, rel=1e-14)
    # a → 2L: P → ∞ and Δ/P → L³/(12EI) (Eq. 45).
    b = np.array([1.0, 0.3, 0.1])
    d_end, P_end = an.enf_propagation(2 * L - b, **kw)
    c_sep = L**3 / (12 * p["E"] * inertia(p["B"], p["h"]))
    gap = 1 - (d_end / P_end) / c_sep
    # gap = 3b³/(8L³) exactly; computing 1 − ratio costs ≲ 16 eps absolute.
    np.testing.assert_allclose(gap, 3 * b**3 / (8 * L**3), rtol=0, atol=16 * EPS)
    assert np.all(np.diff(gap) < 0)
    assert np.all(np.diff(P_end) > 0)


def test_enf_peak_and_snap_back():
    p = ENF
    L = p["length"] / 2
    geo = {"L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    P_peak = an.enf_initiation_load(a0=p["a0"], G_IIc=p["G_IIc"], **geo)
    print(f"ENF linear-elastic peak load: {P_peak:.3f} N (a0/L = {p['a0'] / L:.3f})")
    assert P_peak == pytest.approx(117.7, rel=5e-3)
    d, P, a = an.enf_curve(**p, max_delta=3.0, n=200)
    assert np.max(P[a < L]) == pytest.approx(P_peak, rel=1e-14)
    # a0/L = 0.594 < 3^(-1/3): the path first goes back in Δ (snap-back)...
    i0 = int(np.nonzero(a == p["a0"])[0][-1])  # end of the linear branch: the peak
    assert P[i0] == pytest.approx(P_peak, rel=1e-14)
    assert d[i0 + 1] < d[i0]
    # ... down to the minimum at a = L/3^(1/3), then rises.
    i_min = np.argmin(np.where(a > p["a0"], d, np.inf))
    assert a[i_min] == pytest.approx(an.ENF_STABILITY_RATIO * L, rel=1e-12)
    assert d[-1] == pytest.approx(3.0, rel=1e-10)
    # Above the stability ratio the path is monotone in Δ.
    d2, _, _ = an.enf_curve(**{**p, "a0": 0.8 * L}, max_delta=3.0, n=100)
    assert np.all(np.diff(d2) > 0)


def test_enf_displacement_control_curve():
    p = ENF
    L = p["length"] / 2
    kw = {"L": L, "h": p["h"], "B": p["B"], "E": p["E"], "G_IIc": p["G_IIc"]}
    d, P, a = an.enf_displacement_control_curve(**p, max_delta=3.0, n=200)
    assert np.all(np.diff(d) >= 0)
    drops = np.nonzero(np.diff(d) == 0)[0]
    assert drops.size == 1
    j = int(drops[0])
    P_peak = an.enf_initiation_load(a0=p["a0"], **kw)
    assert P[j] == pytest.approx(P_peak, rel=1e-14) and a[j] == p["a0"]
    assert P[j + 1] < P[j] and a[j + 1] > an.ENF_STABILITY_RATIO * L
    # After the drop every point is on the propagation path.
    d_eq, P_eq = an.enf_propagation(a[j + 1:], **kw)
    np.testing.assert_allclose(d[j + 1:], d_eq, rtol=1e-12)
    np.testing.assert_allclose(P[j + 1:], P_eq, rtol=1e-12)
    # The generic helper applied to a dense equilibrium path finds the same jump
    # (linear interpolation between samples ~ (Δa)²·P''/8: 1e-4 relative is ample).
    gd, gP, ga = an.displacement_controlled_path(*an.enf_curve(**p, max_delta=3.0, n=2000))
    k = int(np.nonzero(np.diff(gd) == 0)[0][0])
    assert gP[k + 1] == pytest.approx(P[j + 1], rel=1e-4)
    assert ga[k + 1] == pytest.approx(a[j + 1], rel=1e-4)
    # Stable case: displacement control sees the equilibrium path itself.
    stable = {**p, "a0": 0.8 * L}
    for x, y in zip(an.enf_displacement_control_curve(**stable, max_delta=3.0, n=100),
                    an.enf_curve(**stable, max_delta=3.0, n=100), strict=True):
        np.testing.assert_array_equal(x, y)


# ======================================================================================
# Section 7.4: MMB
# ======================================================================================
def mmb_beam_moments(x, P, c, L):
    """Arm moments from the lever/beam loads alone (no mode decomposition)."""
    F_end = P * c / L  # lever leg on the upper arm at x = 0 (up)
    F_mid = P * (c + L) / L  # saddle on the upper arm at x = L (down)
    R_left = P * (L - c) / (2 * L)  # support on the lower arm at x = 0 (up)
    m_u = F_end * x - F_mid * max(x - L, 0.0)
    m_l = R_left * x
    return m_u, m_l


def mmb_castigliano(a, c, L, h, B, E):
    """Lever compliance 2U/P² and mouth opening per unit P, from the arm moments."""
    I = inertia(B, h)

    def cracked(x):
        m_u, m_l = mmb_beam_moments(x, 1.0, c, L)
        return (m_u**2 + m_l**2) / (2 * E * I)

    def intact(x):
        m_u, m_l = mmb_beam_moments(x, 1.0, c, L)
        return (m_u + m_l) ** 2 / (2 * E * 8 * I)

    def opening(x):  # moment-area: arms clamped at the tip
        m_u, m_l = mmb_beam_moments(x, 1.0, c, L)
        return (m_u - m_l) * x / (E * I)

    pts = [L] if a > L else None
    u = integrate.quad(cracked, 0, a, points=pts, epsabs=0, epsrel=1e-13)[0]
    u += integrate.quad(intact, a, 2 * L, points=[L] if a < L else None, epsabs=0,
                        epsrel=1e-13)[0]
    mouth = integrate.quad(opening, 0, a, points=pts, epsabs=0, epsrel=1e-13)[0]
    return 2 * u, mouth


def test_mmb_lever_loads_and_mode_ratio():
    c, L = 13.1, 15.0
    P_I, P_II = an.mmb_lever_loads(1.0, c=c, L=L)
    F_end, R_left = c / L, (L - c) / (2 * L)
    assert P_I == pytest.approx((F_end - R_left) / 2, rel=1e-14)  # antisymmetric part
    assert P_II / 2 == pytest.approx(F_end + R_left, rel=1e-14)  # ENF reaction P_II/2
    geo = {"c": c, "L": L, "h": 1.0, "B": 5.0, "E": 70000.0}
    a = np.linspace(1.0, L, 7)
    G_I, G_II = an.mmb_energy_release_rates(2.0, a, **geo)
    np.testing.assert_allclose(G_I / G_II, 64 * P_I**2 / (3 * P_II**2), rtol=1e-13)
    # Paper Eq. 47 (linear criterion, a ≤ L).
    P = an.mmb_critical_load(a, G_Ic=0.26, G_IIc=1.002, criterion="linear", **geo)
    EI = 70000.0 * inertia(5.0, 1.0)
    rhs = 8 * 5.0 * EI / (8 * (P_I * P) ** 2 / 0.26 + 3 * (P_II * P) ** 2 / (8 * 1.002))
    np.testing.assert_allclose(a**2, rhs, rtol=1e-13)


@pytest.mark.parametrize("c", [13.1, 20.0])
def test_mmb_compliances_match_castigliano(c):
    L, h, B, E = 15.0, 1.0, 5.0, 70000.0
    geo = {"c": c, "L": L, "h": h, "B": B, "E": E}
    a_c = an.mmb_closure_length(c=c, L=L)
    for a in (5.0, 9.0, L, 20.0, 25.0, 29.0):
        if a > a_c:
            continue
        lever_ref, mouth_ref = mmb_castigliano(a, c, L, h, B, E)
        lever = an.mmb_mode_I_compliance(a, **geo) + an.mmb_mode_II_compliance(a, **geo)
        assert lever == pytest.approx(lever_ref, rel=1e-11)
        assert an.mmb_lever_displacement(1.0, a, **geo) == pytest.approx(lever_ref, rel=1e-11)
        assert an.mmb_mouth_opening(1.0, a, **geo) == pytest.approx(mouth_ref, rel=1e-11)


@pytest.mark.parametrize("criterion", ["linear", "quadratic"])
@pytest.mark.parametrize("c", [13.1, 20.0])
def test_mmb_criterion_from_compliance_on_all_branches(c, criterion):
    p = MMB
    L = p["length"] / 2
    geo = {"c": c, "L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    a_c = an.mmb_closure_length(c=c, L=L)
    # A large max_delta runs the path to a ≈ 2L (c > L: it ends at a = 2L).
    _d, P, a = an.mmb_curve(**p, lever_c=c, max_delta=1e3, criterion=criterion, n=300)
    assert a[-1] > 0.99 * p["length"]
    prop = a > p["a0"]
    ap, Pp = a[prop], P[prop]
    kinks = [np.zeros_like(ap), np.full_like(ap, L), np.full_like(ap, 2 * L)]
    if math.isfinite(a_c):
        kinks.append(np.full_like(ap, a_c))
    dist = np.min(np.abs(np.stack([ap - k for k in kinks])), axis=0)
    keep = dist > 1e-3 * L
    ap, Pp, dist = ap[keep], Pp[keep], dist[keep]
    assert np.sum(ap < L) > 20 and np.sum(ap > L) > 20
    if math.isfinite(a_c):  # paper lever: the tip closes in mode I at a_c ≈ 26.4 mm
        assert np.sum(ap > a_c) > 5

    def c_I(x):
        return an.mmb_mode_I_compliance(x, **geo)

    def c_II(x):
        return an.mmb_mode_II_compliance(x, **geo)

    G_I, e_I = fd_G_and_error(c_I, Pp, ap, dist, B=p["B"], scale=L)
    G_II, e_II = fd_G_and_error(c_II, Pp, ap, dist, B=p["B"], scale=L)
    value = an.mixed_mode_criterion(G_I, G_II, G_Ic=p["G_Ic"], G_IIc=p["G_IIc"],
                                    criterion=criterion)
    k = 1 if criterion == "linear" else 2
    # First-order propagation of the G errors into the criterion value.
    x_I, x_II = np.abs(G_I) / p["G_Ic"], G_II / p["G_IIc"]
    err = k * (x_I ** (k - 1) * e_I / p["G_Ic"] + x_II ** (k - 1) * e_II / p["G_IIc"])
    assert np.all(np.abs(value - 1) <= 4 * err + 16 * EPS)
    # Sensitivity: the bound is ~1e-10 on most of the path; it grows like P²·eps·C/da
    # near a = 2L, where P → ∞ (c ≤ L) and the step must shrink with 2L − a.
    assert np.median(4 * err) < 1e-8 and np.max(4 * err) < 1e-3
    # Closed-form rates agree with the finite-difference ones.
    cf_I, cf_II = an.mmb_energy_release_rates(Pp, ap, **geo)
    assert np.all(np.abs(cf_I - G_I) <= 4 * e_I + 16 * EPS * p["G_Ic"])
    assert np.all(np.abs(cf_II - G_II) <= 4 * e_II + 16 * EPS * p["G_IIc"])
    # Mode mix actually changes along the path (mode I dominated beyond L for c = 20).
    assert np.ptp(cf_I / (cf_I + cf_II)) > 0.05


@pytest.mark.parametrize("c", [13.1, 20.0])
def test_mmb_branch_joins(c):
    p = MMB
    L = p["length"] / 2
    geo = {"c": c, "L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    crit = {"G_Ic": p["G_Ic"], "G_IIc": p["G_IIc"], "criterion": "quadratic"}
    d, P, a = an.mmb_curve(**p, lever_c=c, max_delta=3.0, n=200)
    # Pre-crack branch and propagation meet at a0: the peak of the linear branch is the
    # critical load at a0 and the next point continues from it.
    P0 = float(an.mmb_critical_load(p["a0"], **geo, **crit))
    on_a0 = (a == p["a0"]) & (P > 0)
    assert np.max(P[on_a0]) == pytest.approx(P0, rel=1e-14)
    assert np.all(np.diff(d[on_a0]) > 0)
    k0 = float(an.mmb_mouth_opening(1.0, p["a0"], **geo))
    np.testing.assert_allclose(d[on_a0] / P[on_a0], k0, rtol=1e-13)
    assert np.all(np.abs(np.diff(P)) < 0.05 * P0)  # no jump anywhere along the path
    # At a = L: rates, load and opening continuous (their jumps are O(e)).
    e = 1e-9
    pair = [L * (1 - e), L * (1 + e)]
    for f in (lambda x: an.mmb_energy_release_rates(1.0, x, **geo)[0],
              lambda x: an.mmb_energy_release_rates(1.0, x, **geo)[1],
              lambda x: an.mmb_critical_load(x, **geo, **crit),
              lambda x: an.mmb_mouth_opening(1.0, x, **geo)):
        lo, hi = f(pair)
        assert hi == pytest.approx(lo, rel=10 * e)
    a_c = an.mmb_closure_length(c=c, L=L)
    if math.isfinite(a_c):
        assert a_c == pytest.approx(2 * L * (c + L) / (3 * L - c), rel=1e-14)
        G_I = an.mmb_energy_release_rates(1.0, [a_c * (1 - e), a_c, 27.0], **geo)[0]
        assert G_I[0] < 1e-15 and G_I[1] == 0 and G_I[2] == 0
        m = an.mmb_mouth_opening(1.0, [a_c, 27.0, 29.0], **geo)
        np.testing.assert_allclose(m, m[0], rtol=1e-14)  # frozen once the tip closes
    # The printed Eq. 48 agrees for a ≤ L, not beyond.
    d_p, P_p, a_p = an.mmb_curve(**p, lever_c=c, max_delta=3.0, n=200,
                                 delta_measure="mouth_paper")
    short = a_p <= L
    mouth = P_p[short] * an.mmb_mouth_opening(1.0, a_p[short], **geo)
    np.testing.assert_allclose(d_p[short], mouth, rtol=1e-13)
    beyond = a_p > 1.1 * L
    assert np.all(d_p[beyond] > P_p[beyond] * an.mmb_mouth_opening(1.0, a_p[beyond], **geo))


def test_mmb_lever_measure_and_criteria_differ():
    p = MMB
    kw = {**p, "lever_c": 13.1, "max_delta": 2.0, "n": 100}
    d_l, P_l, a_l = an.mmb_curve(**kw, delta_measure="lever")
    L = p["length"] / 2
    geo = {"c": 13.1, "L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    np.testing.assert_allclose(d_l, an.mmb_lever_displacement(P_l, a_l, **geo), rtol=1e-13)
    P_lin = an.mmb_critical_load(p["a0"], **geo, G_Ic=p["G_Ic"], G_IIc=p["G_IIc"],
                                 criterion="linear")
    P_quad = an.mmb_critical_load(p["a0"], **geo, G_Ic=p["G_Ic"], G_IIc=p["G_IIc"],
                                  criterion="quadratic")
    assert P_quad > P_lin  # (x² + y² = 1) lies outside (x + y = 1) for 0 < x, y < 1


# ======================================================================================
# Generic helpers
# ======================================================================================
def test_fd_energy_release_rate_helper_detects_wrong_compliance():
    # G for C = k a³ is 3k a² P²/(2B); a compliance off by 1e-6 in its exponent is caught.
    k, B, P, a = 1e-4, 2.0, 3.0, np.array([1.0, 5.0, 10.0])
    G = an.propagation_energy_release_rate(lambda x: k * x**3, P, a, B=B)
    np.testing.assert_allclose(G, 3 * k * a**2 * P**2 / (2 * B), rtol=1e-9)
    G_bad = an.propagation_energy_release_rate(lambda x: k * x ** (3 + 1e-6), P, a, B=B)
    assert not np.allclose(G_bad, 3 * k * a**2 * P**2 / (2 * B), rtol=1e-9, atol=0)


def test_displacement_controlled_path_on_monotone_path_is_identity():
    d = np.array([0.0, 1.0, 2.0, 3.0])
    out = an.displacement_controlled_path(d, 2 * d, np.ones(4))
    np.testing.assert_array_equal(out[0], d)
    np.testing.assert_array_equal(out[1], 2 * d)


# ======================================================================================
# Input validation
# ======================================================================================
DCB_KW = {**DCB, "max_delta": 1.0}
ENF_KW = {**ENF, "max_delta": 1.0}
MMB_KW = {**MMB, "lever_c": 13.1, "max_delta": 1.0}
CANT_KW = {"P": 1.0, **CANT}


def _call(name):
    if name == "dcb":
        return lambda **kw: an.dcb_curve(**{**DCB_KW, **kw})
    if name == "enf":
        return lambda **kw: an.enf_curve(**{**ENF_KW, **kw})
    if name == "enf_dc":
        return lambda **kw: an.enf_displacement_control_curve(**{**ENF_KW, **kw})
    if name == "mmb":
        return lambda **kw: an.mmb_curve(**{**MMB_KW, **kw})
    return lambda **kw: an.timoshenko_cantilever_displacement(1.0, 0.0, **{**CANT_KW, **kw})


@pytest.mark.parametrize("case", ["dcb", "enf", "enf_dc", "mmb", "cantilever"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan])
@pytest.mark.parametrize("param", ["E", "h", "B", "length"])
def test_nonpositive_parameters_raise(case, param, value):
    if case == "cantilever" and param == "length":
        param = "L"
    with pytest.raises(ValueError, match=rf"^{param} must"):
        _call(case)(**{param: value})


@pytest.mark.parametrize("case", ["dcb", "cantilever"])
@pytest.mark.parametrize("nu", [-0.1, 0.5, 0.7])
def test_poisson_ratio_range(case, nu):
    with pytest.raises(ValueError, match=r"^nu must satisfy 0 <= nu < 0.5"):
        _call(case)(nu=nu)
    with pytest.raises(ValueError, match=r"^nu must"):
        an.williams_chi(1000.0, nu)
    _call(case)(nu=0.0)  # the bounds: 0 is allowed


def test_other_invalid_inputs():
    with pytest.raises(ValueError, match=r"^a0 must"):
        an.dcb_curve(**{**DCB_KW, "a0": 30.0})
    with pytest.raises(ValueError, match=r"^a0 must"):
        an.enf_curve(**{**ENF_KW, "a0": -1.0})
    with pytest.raises(ValueError, match=r"^lever_c must exceed"):
        an.mmb_curve(**{**MMB_KW, "lever_c": 4.0})
    with pytest.raises(ValueError, match=r"^criterion must"):
        an.mmb_curve(**MMB_KW, criterion="cubic")
    with pytest.raises(ValueError, match=r"^delta_measure must"):
        an.mmb_curve(**MMB_KW, delta_measure="tip")
    with pytest.raises(ValueError, match=r"^G_IIc must"):
        an.enf_curve(**{**ENF_KW, "G_IIc": 0.0})
    with pytest.raises(ValueError, match=r"^max_delta must"):
        an.dcb_curve(**{**DCB_KW, "max_delta": -1.0})
    with pytest.raises(ValueError, match=r"^delta must be positive"):
        an.dcb_propagation_load(0.0, h=1.0, B=10.0, E=1e5, G_Ic=0.26)
    with pytest.raises(ValueError, match=r"^a must"):
        an.enf_compliance(40.0, L=15.0, h=1.0, B=3.0, E=7e4)


# ======================================================================================
# ENF and MMB with root rotation and shear (shown beside the beam-theory curves)
# ======================================================================================
def test_enf_corrected_compliance_is_shifted_beam_plus_shear():
    L, h, B, E, nu = ENF["length"] / 2, ENF["h"], ENF["B"], ENF["E"], 0.25
    shift = an.enf_crack_correction(h=h, E=E, nu=nu)
    assert shift == pytest.approx(0.42 * an.williams_chi(E, nu) * h, rel=1e-15)
    assert shift == pytest.approx(0.275, abs=5e-4)
    G = E / (2 * (1 + nu))
    a = np.array([3.0, 9.0, L, 20.0])
    ref = an.enf_compliance(a + shift, L=L, h=h, B=B, E=E) + L / (4 * 5 / 6 * G * h * B)
    np.testing.assert_allclose(an.enf_corrected_compliance(a, L=L, h=h, B=B, E=E, nu=nu),
                               ref, rtol=1e-14)


def test_enf_corrected_branch_satisfies_G_from_its_compliance():
    L, h, B, E, nu, Gc = ENF["length"] / 2, ENF["h"], ENF["B"], ENF["E"], 0.25, 1.002
    geo = {"L": L, "h": h, "B": B, "E": E, "nu": nu}
    shift = an.enf_crack_correction(h=h, E=E, nu=nu)
    a = np.concatenate([np.linspace(9.5, L - shift - 0.5, 20),
                        np.linspace(L - shift + 0.5, 2 * L - shift - 1.0, 20)])
    d, P = an.enf_corrected_propagation(a, G_IIc=Gc, **geo)
    np.testing.assert_allclose(d / P, an.enf_corrected_compliance(a, **geo), rtol=1e-13)

    def comp(x):
        return an.enf_corrected_compliance(x, **geo)

    dist = np.minimum(np.abs(a + shift - L), 2 * L - a - shift)
    G, err = fd_G_and_error(comp, P, a, dist, B=B, scale=L)
    assert np.all(np.abs(G - Gc) <= 4 * err + 8 * EPS * Gc)
    # the paper's values: 114.2 N instead of 117.7 N
    P0 = an.enf_corrected_initiation_load(a0=9.0, G_IIc=Gc, **geo)
    assert P0 == pytest.approx(117.706 * 9.0 / (9.0 + shift), rel=1e-4)
    assert P0 == pytest.approx(114.2, abs=0.05)


def test_mmb_corrected_curve_criterion_and_slope():
    p = {**MMB, "G_Ic": 1.002}
    L, c, nu = p["length"] / 2, 13.1, 0.25
    geo = {"c": c, "L": L, "h": p["h"], "B": p["B"], "E": p["E"]}
    s1 = an.williams_chi(p["E"], nu) * p["h"]
    s2 = an.enf_crack_correction(h=p["h"], E=p["E"], nu=nu)
    d, P, a = an.mmb_corrected_curve(**p, nu=nu, lever_c=c, max_delta=3.0, n=400)
    d0, P0, _ = an.mmb_curve(**p, lever_c=c, max_delta=3.0, n=400)
    # linear branch: mouth compliance of the mode-I problem at a0 + χh
    lin = a == p["a0"]
    np.testing.assert_allclose(d[lin][1:] / P[lin][1:],
                               an.mmb_mouth_opening(1.0, p["a0"] + s1, **geo), rtol=1e-13)
    # propagation: the quadratic criterion with G_I at a + χh and G_II at a + 0.42χh,
    # each recomputed from its compliance by finite differences
    prop = (a > p["a0"]) & (np.abs(a + s1 - L) > 0.05) & (np.abs(a + s2 - L) > 0.05)
    ap, Pp = a[prop], P[prop]

    def c_I(x):
        return an.mmb_mode_I_compliance(x, **geo)

    def c_II(x):
        return an.mmb_mode_II_compliance(x, **geo)

    da = 1e-5
    G_I = an.propagation_energy_release_rate(c_I, Pp, ap + s1, B=p["B"], da=da)
    G_II = an.propagation_energy_release_rate(c_II, Pp, ap + s2, B=p["B"], da=da)
    crit = an.mixed_mode_criterion(G_I, G_II, G_Ic=p["G_Ic"], G_IIc=p["G_IIc"])
    np.testing.assert_allclose(crit, 1.0, rtol=1e-6)
    # lower and more compliant than beam theory (83.8 N against 88.1 N)
    assert P.max() == pytest.approx(83.75, abs=0.05)
    assert P.max() < 0.96 * P0.max()
    assert d[np.argmax(P)] > d0[np.argmax(P0)]
    with pytest.raises(ValueError, match="delta_measure"):
        an.mmb_corrected_curve(**p, nu=nu, lever_c=c, max_delta=3.0, delta_measure="x")
