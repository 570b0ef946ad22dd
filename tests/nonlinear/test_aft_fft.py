"""The AFT operators against independent forms (issue 23): the dense synthesis ``G @ C`` and
projection ``P @ f`` against numpy's real FFT (``irfft``/``rfft``), and the Galerkin Jacobian
of the product-rule gathers (:meth:`FourierBasis.galerkin`, :meth:`FourierBasis.rate_jacobian`)
against the direct triple product ``Σ_j P_{·j} J_j Γ_{j·}`` (an ``einsum`` of the basis
matrices), on random tangents and on the seed-002 car's orbit at H = 16, 32, 64.

Measured (relative to the largest entry): FFT against dense up to 2.1e-14 and the gathered
Galerkin matrix against the triple product up to 1.7e-14 (random data, H = 64); on the seed-002
orbit the residual agrees to 2.5e-15 of ``‖ω D C‖`` and the Jacobian to 6.2e-15 (H = 64).
Tolerance 1e-13.
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.nonlinear.aft import AFTSystem, Forcing, default_n_time, fourier_basis
from ridelab.nonlinear.forcing import HarmonicRoad

TOL = 1e-13


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def _synthesis_fft(C, N):
    """``x(θ_j)`` of coefficient rows ``C`` (c₀, a₁, b₁, …) by ``numpy.fft.irfft``."""
    H = (C.shape[0] - 1) // 2
    Z = np.zeros((N // 2 + 1, C.shape[1]), complex)
    Z[0] = C[0] * N
    Z[1 : H + 1] = (C[1::2] - 1j * C[2::2]) * (N / 2)
    return np.fft.irfft(Z, n=N, axis=0)


def _projection_fft(X, H):
    """Coefficient rows of samples ``X`` (N, k) by ``numpy.fft.rfft``."""
    N = X.shape[0]
    Z = np.fft.rfft(X, axis=0)[: H + 1]
    out = np.empty((2 * H + 1, X.shape[1]))
    out[0] = Z[0].real / N
    out[1::2] = Z[1:].real * (2.0 / N)
    out[2::2] = -Z[1:].imag * (2.0 / N)
    return out


def _direct_jacobian(b, J, omega):
    m, n = b.m, J.shape[1]
    gal = np.einsum("pt,tij,tq->piqj", b.P, J, b.G).reshape(m * n, m * n)
    return omega * np.kron(b.D, np.eye(n)) - gal


@pytest.mark.parametrize("H, N, n", [(1, 3, 1), (3, 7, 2), (5, 11, 3), (4, 32, 4), (16, 128, 4),
                                     (64, 512, 4), (8, 40, 6)])  # fmt: skip
def test_synthesis_projection_and_galerkin_on_random_data(H, N, n):
    rng = np.random.default_rng(10 * H + n)
    b = fourier_basis(H, N)
    C = rng.standard_normal((b.m, n))
    X = rng.standard_normal((N, n))
    assert _rel(b.G @ C, _synthesis_fft(C, N)) < TOL
    if H < N / 2:  # rfft holds harmonics up to N/2
        assert _rel(b.P @ X, _projection_fft(X, H)) < TOL
    J = rng.standard_normal((N, n, n))
    omega = 2 * np.pi * 3.7
    assert _rel(b.galerkin(J), _direct_jacobian(b, J, 0.0) * -1.0) < TOL
    assert _rel(b.rate_jacobian(J, omega), _direct_jacobian(b, J, omega)) < TOL


def test_galerkin_acts_as_the_projected_product():
    """``galerkin(J) @ C.ravel()`` is ``P (J(t_j) x(t_j))``: the product formed in time."""
    rng = np.random.default_rng(3)
    b = fourier_basis(6, 32)
    J = rng.standard_normal((32, 3, 3))
    C = rng.standard_normal((b.m, 3))
    direct = b.P @ np.einsum("tij,tj->ti", J, b.G @ C)
    assert _rel((b.galerkin(J) @ C.ravel()).reshape(b.m, 3), direct) < TOL


@pytest.fixture(scope="module")
def seed002():
    model = rl.preset("bifurcation-quarter-car")
    orbit = rl.harmonic_balance(model, 4.0, 0.01, harmonics=16)
    return rl.assemble(model, require_stable=False), orbit


@pytest.mark.parametrize("H", [16, 32, 64])
def test_seed002_residual_and_jacobian_against_fft_and_triple_product(seed002, H):
    system, orbit = seed002
    N = default_n_time(H)
    b = fourier_basis(H, N)
    a = AFTSystem(Forcing(system, HarmonicRoad(0.01), 4.0), b)
    C = np.zeros((b.m, system.n_x))
    C[: orbit.coefficients.shape[0]] = orbit.coefficients[: b.m]
    R, Ju, ok = a.linearize(C)
    assert ok
    X = _synthesis_fft(C, N)
    ok2, XD, _ = a.kernel.evaluate(X, a.R, a.RD, a.LOAD)
    assert ok2
    R_fft = a.omega * (b.D @ C) - _projection_fft(XD, H)
    # the residual is small at the orbit: compare on the scale of its two balancing terms
    scale = np.max(np.abs(a.omega * (b.D @ C)))
    assert np.max(np.abs(R - R_fft)) / scale < TOL
    Jt = a.kernel.jacobian(b.G @ C, a.R, a.RD, a.LOAD, eps=1e-7)
    assert _rel(Ju, _direct_jacobian(b, Jt, a.omega)) < TOL
