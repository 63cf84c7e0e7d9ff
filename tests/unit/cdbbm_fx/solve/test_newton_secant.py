# SPDX-License-Identifier: MIT
"""Newton, the secant iteration and bordered Newton of cdbbm_fx.solve on a two-spring chain.

DOF u1 is held by an elastic arm (stiffness k_arm) and joined to u2 by a softening
spring F(δ) = k0 δ exp(−δ/δc), δ = u2 − u1; u2 is pulled by a penalty spring k_p to the
prescribed displacement Δ (b = (0, k_p Δ)). The base matrix holds the softening spring at
its initial stiffness k0, so q(u) = (F(δ) − k0 δ)·(−1, 1). Past the peak (δ > δc) the
softening slope is negative: with a soft arm the path snaps back.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from cdbbm_fx.solve import (
    LinearConstraint,
    LoadPath,
    NewtonOptions,
    bordered_newton,
    newton,
    polish,
    secant,
    tighten,
)


def _petsc():
    from petsc4py import PETSc

    return PETSc


class Chain:
    """The spring system of the module docstring (serial petsc4py vectors, dense solves)."""

    def __init__(self, *, k_arm=10.0, k0=100.0, dc=0.1, k_p=1e4):
        self.k_arm, self.k0, self.dc, self.k_p = k_arm, k0, dc, k_p
        self.K = np.array([[k_arm + k0, -k0], [-k0, k0 + k_p]])
        self.k = k0  # the softening spring's stiffness in the operator (tangent or secant)
        self.r, self.dx = self.new(), self.new()
        self._spare = {}
        self.cohesive = self  # snapshot/restore for the polish
        self.solves = 0
        self.bias = 0.0  # a force [N] added to every right-hand side (Newton then stalls)
        self.scale = 1.0  # the solves' result times this (≠ 1: an inexact solver)

    def new(self, values=(0.0, 0.0)):
        return _petsc().Vec().createWithArray(np.array(values, dtype=float))

    def vector(self, name):
        if name not in self._spare:
            self._spare[name] = self.new()
        return self._spare[name]

    def load(self, delta):
        return self.new((0.0, self.k_p * delta))

    def force(self, d):
        return self.k0 * d * math.exp(-d / self.dc)

    def residual(self, x, b):
        u = x.array
        d = u[1] - u[0]
        q = (self.force(d) - self.k0 * d) * np.array([-1.0, 1.0])
        self.r.array[:] = b.array - self.K @ u - q
        self.k = self.k0 * math.exp(-d / self.dc) * (1.0 - d / self.dc)  # consistent tangent
        return float(np.linalg.norm(self.r.array))

    def operator(self):
        return self.K + (self.k - self.k0) * np.array([[1.0, -1.0], [-1.0, 1.0]])

    def solve(self, rhs, out, *, initial_guess=False):
        self.solves += 1
        out.array[:] = self.scale * np.linalg.solve(self.operator(), rhs.array + self.bias)

    def register_iterate(self):
        pass

    def secant_update(self, x, *, monotone):
        d = x.array[1] - x.array[0]
        k = self.k0 * math.exp(-d / self.dc) if d > 0 else self.k0
        change, self.k = abs(k - self.k) / self.k0, k
        return change

    def snapshot(self):
        return self.k

    def restore(self, k):
        self.k = k

    def equilibrium(self, delta):
        """δ solving the chain for the prescribed Δ (one branch: the stable one, δ < 2δc)."""
        # u1 = F/k_arm, u2 = Δ − F/k_p, δ = u2 − u1
        f = lambda d: delta - self.force(d) * (1 / self.k_arm + 1 / self.k_p) - d  # noqa: E731
        return brentq(f, 0.0, 2 * self.dc)


@pytest.fixture
def chain():
    return Chain(k_arm=1e3)


def test_newton_converges_to_the_equilibrium(chain):
    b, x = chain.load(0.05), chain.new()
    result = newton(chain, b, x, NewtonOptions(max_iterations=20))
    assert result.converged and not result.stall_accepted
    assert result.iterations <= 8
    assert chain.residual(x, b) <= 1e-12 * b.norm()
    assert x.array[1] - x.array[0] == pytest.approx(chain.equilibrium(0.05), rel=1e-10)


def test_newton_without_an_equilibrium_gives_up_after_the_stall_limit():
    """Force control above the spring's strength k0 δc/e: there is no equilibrium at all."""
    chain = Chain(k_arm=1e3, k_p=0.0)
    strength = chain.k0 * chain.dc / math.e
    b, x = chain.new((0.0, 1.5 * strength)), chain.new()
    result = newton(chain, b, x, NewtonOptions(max_iterations=40, stall_limit=3))
    assert not result.converged and result.iterations < 40
    assert chain.solves == result.iterations


@pytest.mark.parametrize("error, accepted", [(1e-11, True), (1e-4, False)])
def test_a_stall_below_the_stall_tolerance_is_accepted_at_the_best_iterate(error, accepted):
    """Biased solves leave |r| at a plateau ∝ the bias: accepted below 1e-8 |b| only."""
    chain = Chain(k_arm=1e3)
    b, x = chain.load(0.05), chain.new()
    chain.bias = error * b.norm()
    options = NewtonOptions(max_iterations=40, stall_tolerance=1e-8)
    result = newton(chain, b, x, options)
    assert result.converged is accepted and result.stall_accepted is accepted
    if accepted:
        assert chain.residual(x, b) <= 1e-8 * b.norm()
    plain = newton(chain, b, chain.new(), NewtonOptions(max_iterations=40))
    assert not plain.converged  # without the stall tolerance it is a failure


def test_secant_converges_linearly_to_the_same_state(chain):
    b, x = chain.load(0.05), chain.new()
    ok, its, polished = secant(chain, b, x, max_iterations=200, tolerance=1e-10,
                               monotone=False)
    assert ok and not polished and its > 5
    assert x.array[1] - x.array[0] == pytest.approx(chain.equilibrium(0.05), rel=1e-8)


def test_secant_with_polish_on_contraction_ends_in_a_newton_state(chain):
    b, x = chain.load(0.05), chain.new()

    def try_polish():
        return polish(chain, b, x, NewtonOptions(max_iterations=20))

    ok, _, polished = secant(chain, b, x, max_iterations=200, tolerance=1e-14,
                             monotone=False, polish_below=1e-2, try_polish=try_polish)
    assert ok and polished
    assert chain.residual(x, b) <= 1e-12 * b.norm()


def test_a_failed_polish_restores_the_state(chain):
    b = chain.load(0.05)
    x = chain.new((0.01, 0.03))
    chain.k = 42.0
    result = polish(chain, b, x, NewtonOptions(max_iterations=1))
    assert not result.converged
    assert list(x.array) == [0.01, 0.03] and chain.k == 42.0


def test_bordered_newton_meets_the_opening_constraint_on_the_falling_branch():
    """Soft arm: prescribe the opening δ = 3δc past the peak; the load parameter t falls."""
    soft = Chain(k_arm=1.0, k_p=1e4)
    path = LoadPath(0.0, soft.new(), soft.load(1.0))  # b(t) = t (0, k_p)
    opening = lambda v: float(v.array[1] - v.array[0])  # noqa: E731
    target = 3 * soft.dc
    x = soft.new()
    result = bordered_newton(soft, path, LinearConstraint(1.0, 0.0, target, opening), 0.0, x,
                             max_iterations=30, residual_tolerance=1e-12)
    assert result.converged
    assert opening(x) == pytest.approx(target, rel=1e-12)
    F = soft.force(target)
    assert result.t == pytest.approx(target + F / soft.k_arm + F / soft.k_p, rel=1e-10)
    # the path's slope dt/dδ at the solution: 1 + F'(δ)(1/k_arm + 1/k_p), negative here
    slope = 1 + soft.k0 * math.exp(-3) * (1 - 3) * (1 / soft.k_arm + 1 / soft.k_p)
    assert result.slopes[1] == pytest.approx(slope, rel=1e-8) and slope < 0


@pytest.mark.parametrize("alpha, beta", [(0.0, 1.0), (1.0, 0.5)])
def test_bordered_newton_takes_a_general_linear_constraint(chain, alpha, beta):
    """α cᵀa + β t = γ with c the load-point displacement u2: load control (α = 0) or a
    mixed constraint; the solution is the equilibrium at the t it finds."""
    path = LoadPath(0.0, chain.new(), chain.load(1.0))
    u2 = lambda v: float(v.array[1])  # noqa: E731
    gamma = 0.05 if alpha == 0.0 else 0.06
    x = chain.new()
    result = bordered_newton(chain, path, LinearConstraint(alpha, beta, gamma, u2), 0.0, x,
                             max_iterations=30, residual_tolerance=1e-12)
    assert result.converged
    assert alpha * u2(x) + beta * result.t == pytest.approx(gamma, rel=1e-12)
    assert chain.residual(x, chain.load(result.t)) <= 1e-11 * chain.load(result.t).norm()
    assert x.array[1] - x.array[0] == pytest.approx(chain.equilibrium(result.t), rel=1e-9)


def test_tightening_takes_a_converged_iterate_to_its_tolerance():
    """An inexact solver (3e-4 relative error) converges linearly: at ≈ 1e-14 |b|,
    above 1e-15 |b|; the tightening's steps take it below (the chain's round-off floor is
    ≈ 1e-16 |b|)."""
    chain = Chain(k_arm=1e3)
    chain.scale = 1.0 + 3e-4
    b = chain.load(0.05)
    plain_x, tight_x = chain.new(), chain.new()
    plain = newton(chain, b, plain_x, NewtonOptions(max_iterations=20))
    plain_r = chain.residual(plain_x, b) / b.norm()
    options = NewtonOptions(max_iterations=20, tighten_tolerance=1e-15)
    tight = newton(chain, b, tight_x, options)
    tight_r = chain.residual(tight_x, b) / b.norm()
    assert plain.converged and tight.converged
    assert 1e-15 < plain_r <= 1e-12
    assert tight_r <= 1e-15
    assert plain.tightened == 0 and tight.iterations == plain.iterations
    assert 1 <= tight.tightened <= 2


def test_a_tightening_step_that_does_not_lower_the_residual_is_undone(chain):
    b, x = chain.load(0.05), chain.new()
    assert newton(chain, b, x, NewtonOptions(max_iterations=20)).converged
    r_norm = chain.residual(x, b)
    assert r_norm > 0.0
    before = (list(x.array), chain.k, list(chain.r.array))
    chain.scale = -1.0  # a solver that points uphill
    options = NewtonOptions(max_iterations=20, tighten_tolerance=1e-300)
    assert tighten(chain, b, x, r_norm, b.norm(), options) == 1  # one solve, undone
    assert (list(x.array), chain.k, list(chain.r.array)) == before
