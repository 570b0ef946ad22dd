"""Input spectral matrix, shaping filter (Lyapunov variance), Padé delays."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import pade as scipy_pade
from scipy.linalg import solve_continuous_lyapunov

import ridelab as rl
from ridelab.errors import ParameterError, RoadError


def test_input_spectral_matrix_entries():
    road = rl.road.iso8608("C")
    v = 20.0
    f = np.linspace(0.3, 50.0, 200)
    offsets = [0.0, 2.8, 0.0, 2.8]  # full car: FL, RL, FR, RR
    tracks = [0, 0, 1, 1]
    S = rl.road.input_spectral_matrix(road, f, v, offsets, tracks=tracks, coherence=0.49)
    assert S.shape == (200, 4, 4) and S.dtype == complex
    g = 256e-6 * 0.01 * v / f**2  # reference §0.1, w = 2
    tau = 2.8 / v
    np.testing.assert_allclose(S[:, 0, 0].real, g, rtol=1e-12)
    np.testing.assert_allclose(S[:, 0, 1], g * np.exp(2j * np.pi * f * tau), rtol=1e-12)
    np.testing.assert_allclose(S[:, 1, 0], g * np.exp(-2j * np.pi * f * tau), rtol=1e-12)
    np.testing.assert_allclose(S[:, 0, 2], 0.7 * g, rtol=1e-12)  # sqrt(γ²) = 0.7
    np.testing.assert_allclose(S[:, 0, 3], 0.7 * g * np.exp(2j * np.pi * f * tau), rtol=1e-12)
    np.testing.assert_allclose(S, np.conj(np.swapaxes(S, 1, 2)), rtol=0, atol=0)  # Hermitian
    assert np.all(np.linalg.eigvalsh(S) > -1e-18)  # positive semidefinite
    # independent tracks by default
    S0 = rl.road.input_spectral_matrix(road, f, v, offsets, tracks=tracks)
    np.testing.assert_array_equal(S0[:, 0, 2], 0.0)
    # frequency-dependent coherence of n = f / v
    S1 = rl.road.input_spectral_matrix(
        road, f, v, [0.0, 0.0], tracks=[0, 1], coherence=lambda n: np.exp(-n)
    )
    np.testing.assert_allclose(S1[:, 0, 1].real, g * np.exp(-f / v / 2), rtol=1e-12)
    np.testing.assert_allclose(rl.road.wheel_delays([0.0, 2.8], v), [0.0, tau])


def test_input_spectral_matrix_matches_time_domain():
    # cross-spectrum of the synthesized profile read at two wheels has the phase −2πfτ
    from scipy.signal import csd

    road = rl.road.iso8608("C")
    v, dt = 20.0, 0.005
    prof = rl.road.synthesize(road, 8192.0, 0.05, seed=4)
    t = np.arange(0.2, 400.0, dt)
    u = prof.at_wheels(t, v, [0.0, 2.8])
    f, p01 = csd(u[:, 0], u[:, 1], fs=1 / dt, nperseg=4096)
    sel = (f > 1.0) & (f < 20.0)
    S = rl.road.input_spectral_matrix(road, f[sel], v, [0.0, 2.8])
    # scipy's csd(x, y) estimates E[conj(X) Y]; ridelab's S_jk is E[U_j conj(U_k)]
    phase_err = np.angle(np.conj(p01[sel]) / S[:, 0, 1])
    assert np.median(np.abs(phase_err)) < 0.05


def test_bad_inputs_spectral_matrix():
    road = rl.road.iso8608("C")
    with pytest.raises(ParameterError, match="speed = -1.0"):
        rl.road.input_spectral_matrix(road, [1.0], -1.0, [0.0])
    with pytest.raises(RoadError, match=r"wheel_offsets\[1\] = -2.0"):
        rl.road.input_spectral_matrix(road, [1.0], 10.0, [0.0, -2.0])
    with pytest.raises(RoadError, match="tracks"):
        rl.road.input_spectral_matrix(road, [1.0], 10.0, [0.0, 1.0], tracks=[0, 2])


@pytest.mark.parametrize("speed", [10.0, 25.0])
def test_shaping_filter_psd_and_lyapunov_variance(speed):
    road = rl.road.iso8608("C")
    flt = rl.road.shaping_filter(road, speed)
    A, B, C, D, W = flt
    fc = 0.011 * speed
    f = np.geomspace(0.01, 200.0, 300)
    # the documented PSD, computed independently from (A, B, C, D, W): 2W|H|²
    H = np.array([(C @ np.linalg.solve(2j * np.pi * fi * np.eye(1) - A, B) + D)[0, 0] for fi in f])
    documented = 256e-6 * 0.01 * speed / (f**2 + fc**2)
    np.testing.assert_allclose(2 * W * np.abs(H) ** 2, documented, rtol=1e-12)
    np.testing.assert_allclose(flt.psd(f), documented, rtol=1e-12)
    # equals the ISO target within 1 % above 10 f_c, inside the band
    band = (f >= 10 * fc) & (f <= 2.83 * speed)
    np.testing.assert_allclose(flt.psd(f[band]), road.temporal_psd(f[band], speed), rtol=0.0101)
    # Lyapunov variance = ∫ G df (0 to ∞), and = the closed form Gd n0² π / (2 n_cut)
    P = solve_continuous_lyapunov(A, -B @ (W * B.T))
    var = float((C @ P @ C.T)[0, 0])
    integral, _ = quad(lambda x: float(flt.psd(x)[0]), 0, np.inf, limit=200)
    assert var == pytest.approx(integral, rel=1e-8)
    assert flt.variance() == pytest.approx(var, rel=1e-12)
    assert var == pytest.approx(256e-6 * 0.01 * math.pi / (2 * 0.011), rel=1e-12)


def test_shaping_filter_variance_matching_cut_and_errors():
    road = rl.road.iso8608("B")
    flt = rl.road.shaping_filter(road, 15.0, n_cut=math.pi / 2 * road.n_min)
    iso_var = road.gd_n0 * 0.01 * (1 / road.n_min)
    assert flt.variance() == pytest.approx(iso_var, rel=1e-12)
    assert road.variance() == pytest.approx(iso_var, rel=0.004)  # the 1/n_max tail
    with pytest.raises(RoadError, match="road.w = 2.5: must be 2"):
        rl.road.shaping_filter(rl.road.iso8608("B", w=2.5), 15.0)
    with pytest.raises(RoadError, match="must be an ISO8608Road"):
        rl.road.shaping_filter(rl.road.two_slope("B"), 15.0)
    with pytest.raises(ParameterError, match="speed = -15.0"):
        rl.road.shaping_filter(road, -15.0)


@pytest.mark.filterwarnings("ignore:An ill-conditioned matrix:scipy.linalg.LinAlgWarning")
@pytest.mark.parametrize("order", [1, 2, 4, 6, 8])
def test_pade_delay(order):
    tau = 0.14  # 2.8 m wheelbase at 20 m/s
    ss = rl.road.pade_delay(tau, order)
    A, B, C, D = ss
    assert A.shape == (order, order)
    assert np.all(np.linalg.eigvals(A).real < 0)  # stable
    # coefficients: the same rational function as scipy.interpolate.pade of exp(-x)
    taylor = [(-1.0) ** k / math.factorial(k) for k in range(2 * order + 1)]
    p, q = scipy_pade(taylor, order)
    w = np.linspace(0.0, 40.0, 400)
    H = ss.frequency_response(w / (2 * np.pi))
    ref = p(1j * w * tau) / q(1j * w * tau)
    np.testing.assert_allclose(H, ref, rtol=1e-8, atol=1e-10)
    # all-pass; phase error against the exact −ωτ; limits from the Padé error bound,
    # |phase err| ≈ 2 (m!)² / ((2m)! (2m+1)!) (ωτ)^(2m+1) for small ωτ
    np.testing.assert_allclose(np.abs(H), 1.0, atol=1e-12)
    x = w * tau
    err = np.abs(np.unwrap(np.angle(H)) + x)
    bound = (
        2 * math.factorial(order) ** 2 / (math.factorial(2 * order) * math.factorial(2 * order + 1))
    )
    small = x <= 0.5 * order
    assert np.all(err[small] <= 1.05 * bound * x[small] ** (2 * order + 1) + 1e-12)
    assert np.max(err[x <= order]) < {1: 0.3, 2: 0.04, 4: 7e-3, 6: 1e-3, 8: 2e-4}[order]


def test_pade_delay_edge_cases():
    A, B, C, D = rl.road.pade_delay(0.0, 3)
    assert A.shape == (0, 0) and D[0, 0] == 1.0
    with pytest.raises(RoadError, match="order = 0"):
        rl.road.pade_delay(0.1, 0)
    with pytest.raises(ParameterError, match="tau = -0.1"):
        rl.road.pade_delay(-0.1, 2)
