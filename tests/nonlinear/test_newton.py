"""Newton on the HB equations of seed 002's quarter car: quadratic convergence with the exact
AFT Jacobian (the iteration history recorded by ``newton(..., history=)``) and the scaled
residual of a first guess without oscillation."""

from __future__ import annotations

import numpy as np

import ridelab as rl
from ridelab.nonlinear.aft import Forcing, fourier_basis
from ridelab.nonlinear.forcing import HarmonicRoad
from ridelab.nonlinear.harmonic_balance import HBProblem
from ridelab.nonlinear.problem import newton


def _problem(qc, f, H):
    forcing = Forcing(rl.assemble(qc, require_stable=False), HarmonicRoad(0.01), f)
    return HBProblem(lambda p: forcing, fourier_basis(H, 4 * H * 2), f)


def test_newton_converges_quadratically_at_the_end(qc):
    """From rest (the static equilibrium) at 4 Hz: a damped global phase, then full steps
    with r_{k+1} <= C r_k^2 (measured C <= 2) down to the round-off floor. The exact AFT
    Jacobian's tail is checked, not the number of iterations (11 from rest, measured)."""
    for H in (8, 16):
        pb = _problem(qc, 4.0, H)
        hist: list[float] = []
        u, r, it, ok, _ = newton(pb, pb.guess(4.0), 4.0, tol=1e-13, history=hist)
        assert ok and len(hist) == it + 1 and hist[0] == 1.0, hist
        tail = [(a, b) for a, b in zip(hist, hist[1:], strict=False) if a < 1e-2 and b > 1e-13]
        assert len(tail) >= 2
        assert all(b <= 20.0 * a * a for a, b in tail), hist
        # the same orbit as the library's single solve (its own first guesses)
        ref = rl.harmonic_balance(qc, 4.0, 0.01, harmonics=H)
        np.testing.assert_allclose(u.reshape(-1, 4), ref.coefficients, rtol=0, atol=1e-9)


def test_newton_from_a_neighbouring_orbit_takes_at_most_six_iterations(qc):
    """At 4 Hz from the orbit at 3.98 and 3.9 Hz (H = 8, 16): the full step raises the
    residual first (5e-3 → 2e-2) and the natural monotonicity test lets it through; with
    a residual-only damping this took 25 iterations (measured before the change)."""
    for H in (8, 16):
        pb = _problem(qc, 4.0, H)
        ref = rl.harmonic_balance(qc, 4.0, 0.01, harmonics=H)
        for f_near in (3.98, 3.9):
            near = rl.harmonic_balance(qc, f_near, 0.01, harmonics=H)
            hist: list[float] = []
            u, r, it, ok, _ = newton(pb, pb.from_orbit(near), 4.0, history=hist)
            assert ok and it <= 6, (H, f_near, hist)
            # the last two steps above the round-off floor: r_{k+1} <= C r_k^2 (measured 2)
            tail = [(a, b) for a, b in zip(hist, hist[1:], strict=False) if b > 1e-13][-2:]
            assert len(tail) == 2 and all(b <= 20.0 * a * a for a, b in tail), hist
            np.testing.assert_allclose(u.reshape(-1, 4), ref.coefficients, rtol=0, atol=1e-9)


def test_scaled_residual_of_a_guess_without_oscillation_is_one(qc):
    pb = _problem(qc, 4.0, 8)
    u = pb.guess(4.0)  # the static equilibrium: D C = 0, so R = −P f
    R, ok = pb.residual(u, 4.0)
    assert ok and np.linalg.norm(R) > 0
    assert abs(pb.relative(R, u, 4.0) - 1.0) < 1e-12
