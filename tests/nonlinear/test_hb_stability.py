"""Floquet and Hill stability: test functions against determinants, Hill's selection against
the monodromy matrix, the saltation-free treatment of a non-smooth law."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import ridelab as rl
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear import stability as S
from ridelab.nonlinear.forcing import HarmonicForce


def test_test_functions_are_determinants_of_the_monodromy_matrix():
    rng = np.random.default_rng(3)
    for _ in range(5):
        Phi = rng.normal(size=(5, 5))
        mu = np.linalg.eigvals(Phi)
        t = S.indicators(mu)
        for key, M in (("plus", np.eye(5) - Phi), ("minus", np.eye(5) + Phi)):
            d = np.linalg.det(M)
            assert np.sign(t[key]) == np.sign(d)
            assert abs(t[key]) == pytest.approx(abs(d) ** (1 / 5), rel=1e-9)
        # the bialternate product: Π_{i<j}(μ_i μ_j − 1), from the pairs' products directly
        pairs = [mu[i] * mu[j] - 1 for i in range(5) for j in range(i + 1, 5)]
        assert np.sign(t["ns"]) == np.sign(np.prod(pairs).real)


def test_crossing_kinds():
    inside = np.array([0.5, 0.2 + 0.3j, 0.2 - 0.3j])
    assert S.crossings(inside, np.array([1.2, 0.2 + 0.3j, 0.2 - 0.3j])) == ["plus"]
    assert S.crossings(inside, np.array([-1.3, 0.2 + 0.3j, 0.2 - 0.3j])) == ["minus"]
    assert S.crossings(inside, np.array([0.5, 0.6 + 0.9j, 0.6 - 0.9j])) == ["ns"]
    # a complex pair colliding on the real axis outside the circle is no bifurcation
    assert S.crossings(np.array([0.5, 1.2 + 0.1j, 1.2 - 0.1j]), np.array([0.5, 1.3, 1.1])) == []
    # a neutral saddle (μ₁μ₂ = 1 with real multipliers) is no Neimark–Sacker point
    assert S.crossings(np.array([0.1, 3.0, 0.2]), np.array([0.1, 3.0, 0.5])) == []


def test_hill_selection_recovers_the_floquet_multipliers_of_a_period_doubling():
    # Duffing–Holmes at the period doubling: a real multiplier −1, Hill's copies ±iω/2
    model = forced_oscillator("holmes", k1=-1.0, k3=1.0, c=0.3)
    fz = 1.2 / (2 * np.pi)
    exc = HarmonicForce(at("mass"), 0.2656, np.pi / 2)
    orb = rl.harmonic_balance(model, fz, excitation=exc, harmonics=24,
                              initial_state={"mass.z": 1.0},
                              options={"floquet_steps": 2000})  # fmt: skip
    assert orb.floquet_multipliers.real.min() < -0.99
    assert orb.stability_disagreement < 2e-8  # achieved 3e-9
    np.testing.assert_allclose(np.prod(orb.hill_multipliers).real, np.exp(-0.3 / fz),
                               rtol=2e-9)  # fmt: skip  # Liouville; achieved 3e-10


def test_hill_eigenvalues_contain_every_shift_and_the_selection_is_central():
    # a linear oscillator: the Hill matrix holds λ + ihω for every h, the selection takes h=0
    lin = forced_oscillator("lin", k1=4.0, c=0.4)
    f = 0.3
    orb = rl.harmonic_balance(lin, f, excitation=HarmonicForce(at("mass"), 1.0), harmonics=6)
    lam = np.linalg.eigvals(np.array([[0.0, 1.0], [-4.0, -0.4]]))
    np.testing.assert_allclose(np.sort_complex(orb.hill_multipliers),
                               np.sort_complex(np.exp(lam / f)), atol=1e-10)  # fmt: skip
    from ridelab.nonlinear.aft import AFTSystem, Forcing, fourier_basis

    system = rl.assemble(lin)
    aft = AFTSystem(Forcing(system, HarmonicForce(at("mass"), 1.0), f), fourier_basis(6, 32))
    _, J, _ = aft.linearize(orb.coefficients)
    eig = sla.eigvals(-J)
    w = 2 * np.pi * f
    for h in range(-6, 7):
        for lm in lam:
            assert np.min(np.abs(eig - (lm + 1j * h * w))) < 1e-8


def test_lift_off_monodromy_needs_no_saltation():
    # the tyre force is continuous in the state, so the variational equation with the
    # one-sided tangents is the monodromy: it equals finite differences of the period map
    car = rl.preset("bifurcation-quarter-car").replace(
        {"suspension.k3": 0.0, "suspension_damper.c1": 1500.0, "suspension_damper.c3": 0.0,
         "tyre.k_cubic": 0.0, "tyre.lift_off": True}  # fmt: skip
    )
    sh = rl.nonlinear.shooting(car, 10.0, 0.02, steps=2000)
    from ridelab.nonlinear.aft import Forcing
    from ridelab.nonlinear.forcing import HarmonicRoad

    system = rl.assemble(car)
    forcing = Forcing(system, HarmonicRoad(0.02), 10.0)
    st, xT, Phi = S.monodromy(forcing, sh.x0, 1, 2000)
    assert st == 0
    fd = np.empty_like(Phi)
    for j in range(system.n_x):
        h = 1e-6 * max(1.0, abs(sh.x0[j]))
        e = np.zeros(system.n_x)
        e[j] = h
        fd[:, j] = (S.monodromy(forcing, sh.x0 + e, 1, 2000)[1]
                    - S.monodromy(forcing, sh.x0 - e, 1, 2000)[1]) / (2 * h)  # fmt: skip
    # achieved 8e-8 of the largest entry (finite differences with h = 1e-6)
    np.testing.assert_allclose(Phi, fd, rtol=0, atol=5e-7 * np.abs(Phi).max())
