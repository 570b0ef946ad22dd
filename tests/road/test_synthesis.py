"""Synthesis of profiles: PSD and variance against the target, IFFT = harmonic, seeding,
two-track coherence, sampling at the wheels, bad input."""

import math
import time

import numpy as np
import pytest
from scipy.signal import coherence as scipy_coherence
from scipy.signal import welch

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError, RoadError

L_LONG = 32768.0  # m
DX = 0.1  # m (Nyquist 5 cycles/m > 2.83)
SEGMENT = 4096.0  # m: Welch resolution 2.4e-4 cycles/m, 45 bins in the lowest octave
SEEDS = (0, 1, 2, 3)


def octave_edges(road):
    edges = road.n_min * 2.0 ** np.arange(0, 20)
    edges = edges[edges < road.n_max]
    return np.append(edges, road.n_max)  # last band 1.408-2.83: an octave plus 0.5 %


def welch_band_powers(profile, edges):
    # one period (z[:-1]); Hann window, 50 % overlap, density scaling; band power = Σ G Δn
    n, g = welch(profile.z[:-1], fs=1.0 / DX, nperseg=int(SEGMENT / DX))
    dn = n[1] - n[0]
    return np.array(
        [np.sum(g[(n >= a) & (n < b)]) * dn for a, b in zip(edges[:-1], edges[1:], strict=True)]
    )


@pytest.mark.parametrize(
    "road", [rl.road.iso8608("C"), rl.road.two_slope("B"), rl.road.iso8608("A", w=2.5)], ids=repr
)
def test_welch_psd_within_10_percent_in_every_octave_band(road):
    """Averaging: Welch band powers (∫ G dn per octave band of [n_min, n_max]) of 4 profiles of
    32768 m (seeds 0-3) are averaged, then compared to ∫ Gd dn of the target over the band."""
    edges = octave_edges(road)
    est = np.mean(
        [welch_band_powers(rl.road.synthesize(road, L_LONG, DX, seed=s), edges) for s in SEEDS],
        axis=0,
    )
    target = road.integral(edges[:-1], edges[1:])
    err = est / target - 1.0
    assert np.max(np.abs(err)) < 0.10, err
    # and in practice far better than required (recorded: worst ~1.5 % in the lowest octave)
    assert np.max(np.abs(err)) < 0.04, err


@pytest.mark.parametrize("road", [rl.road.iso8608("C"), rl.road.two_slope("B")], ids=repr)
@pytest.mark.parametrize("method", ["ifft", "harmonic"])
def test_variance_equals_integral(road, method):
    """Sample variance of one period of each single profile (no averaging) vs ∫ Gd dn: the
    amplitudes are deterministic, so it is exact up to rounding, far inside the 3 % asked."""
    length = 2000.0 if method == "ifft" else 200.0
    for seed in SEEDS[:2]:
        prof = rl.road.synthesize(road, length, 0.05, seed=seed, method=method)
        assert np.var(prof.z[:-1]) == pytest.approx(road.variance(), rel=1e-9)


def test_ifft_equals_harmonic_on_fft_grid():
    road = rl.road.iso8608("D")
    for length, dx in ((1000.0, 0.05), (500.3, 0.1), (97.0, 0.17)):
        a = rl.road.synthesize(road, length, dx, seed=7)
        b = rl.road.synthesize(road, length, dx, seed=7, method="harmonic")
        np.testing.assert_array_equal(a.x, b.x)
        assert np.max(np.abs(a.z - b.z)) < 1e-12
    # and an explicit superposition with the published grid and phases (seed 003 eq 30)
    length, dx = 200.0, 0.1
    k, n, amp = rl.road.harmonic_grid(road, length)
    theta = np.random.default_rng(11).uniform(-np.pi, np.pi, amp.size)
    x = dx * np.arange(round(length / dx))
    direct = np.array([np.sum(amp * np.sin(2 * np.pi * n * xi + theta)) for xi in x])
    prof = rl.road.synthesize(road, length, dx, seed=11)
    assert np.max(np.abs(prof.z[:-1] - direct)) < 1e-12
    np.testing.assert_allclose(n, k / length)


def test_midpoint_harmonic_grid_of_seed003():
    road = rl.road.iso8608("B")
    prof = rl.road.synthesize(road, 300.0, 0.05, seed=2, method="harmonic", n_harmonics=400)
    # not periodic, but ∫ over K bins is exact: variance close to the target for a long record
    assert np.var(prof.z) == pytest.approx(road.variance(), rel=0.25)
    with pytest.raises(RoadError, match="n_harmonics"):
        rl.road.synthesize(road, 300.0, 0.05, seed=2, n_harmonics=400)


def test_seeds_identical_and_independent():
    road = rl.road.iso8608("C")
    a = rl.road.synthesize(road, 4096.0, 0.1, seed=42)
    np.testing.assert_array_equal(a.z, rl.road.synthesize(road, 4096.0, 0.1, seed=42).z)
    ss = np.random.SeedSequence(42)
    np.testing.assert_array_equal(a.z, rl.road.synthesize(road, 4096.0, 0.1, seed=ss).z)
    gen = np.random.default_rng(42)
    np.testing.assert_array_equal(a.z, rl.road.synthesize(road, 4096.0, 0.1, seed=gen).z)
    # Independent seeds: correlation r = Σ A²cos(θ−φ)/2 / Σ A²/2 has standard deviation
    # sqrt(Σ A⁴ / (2 (Σ A²)²)) (independent uniform phases); require |r| < 4 σ.
    _, _, amp = rl.road.harmonic_grid(road, 4096.0)
    sigma = math.sqrt(np.sum(amp**4) / (2 * np.sum(amp**2) ** 2))
    rs = []
    for s in range(1, 9):
        b = rl.road.synthesize(road, 4096.0, 0.1, seed=42 + s)
        r = np.corrcoef(a.z[:-1], b.z[:-1])[0, 1]
        rs.append(r)
        assert abs(r) < 4 * sigma, (r, sigma)
    assert np.std(rs) < 2.5 * sigma


@pytest.mark.parametrize(
    "gamma2", [None, 0.6, lambda n: 1.0 / (1.0 + (n / 0.2) ** 2)], ids=["indep", "0.6", "lorentz"]
)
def test_two_tracks_coherence(gamma2):
    """scipy.signal.coherence with 1024 m segments (31 Welch segments, 50 % overlap) on one pair
    of 16384 m tracks, averaged in octave bands. Expected value of the estimator:
    γ² + (1 − γ²)²/n_d (bias, n_d = number of segments); tolerance 4 standard errors of the band
    mean, σ_bin ≈ √2 γ (1 − γ²)/√n_d + 1/n_d (Carter), plus 0.01."""
    road = rl.road.iso8608("C")
    pair = rl.road.synthesize_tracks(road, 16384.0, DX, coherence=gamma2, seed=5)
    left = rl.road.synthesize(road, 16384.0, DX, seed=5)
    np.testing.assert_array_equal(pair.left.z, left.z)
    nperseg = int(1024.0 / DX)
    n, c = scipy_coherence(pair.left.z[:-1], pair.right.z[:-1], fs=1 / DX, nperseg=nperseg)
    n_d = (pair.left.z.size - 1 - nperseg) // (nperseg // 2) + 1
    g = (
        np.zeros_like(n)
        if gamma2 is None
        else (gamma2(n) if callable(gamma2) else np.full_like(n, gamma2))
    )
    edges = octave_edges(road)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        m = (n >= a) & (n < b)
        expected = np.mean(g[m] + (1 - g[m]) ** 2 / n_d)
        sig = np.mean(np.sqrt(2 * g[m]) * (1 - g[m]) / math.sqrt(n_d) + 1 / n_d)
        assert abs(np.mean(c[m]) - expected) < 4 * sig / math.sqrt(m.sum()) + 0.01, (a, b)
    # right track: variance Σ A²/2 (1 + 2ρ√(1−ρ²) cos(θ−φ)) equals ∫ Gd dn in expectation;
    # its standard deviation is √(Σ (A²/2)² 2ρ²(1−ρ²)); require 4 σ
    _, nk, amp = rl.road.harmonic_grid(road, 16384.0)
    rho2 = (
        np.zeros_like(nk)
        if gamma2 is None
        else (gamma2(nk) if callable(gamma2) else np.full_like(nk, gamma2))
    )
    sig_var = math.sqrt(np.sum((amp**2 / 2) ** 2 * 2 * rho2 * (1 - rho2)))
    assert abs(np.var(pair.right.z[:-1]) - road.variance()) <= 4 * sig_var + 1e-12 * road.variance()


def test_two_tracks_harmonic_equals_ifft():
    road = rl.road.iso8608("C")
    a = rl.road.synthesize_tracks(road, 300.0, 0.1, coherence=0.3, seed=3)
    b = rl.road.synthesize_tracks(road, 300.0, 0.1, coherence=0.3, seed=3, method="harmonic")
    assert np.max(np.abs(a.right.z - b.right.z)) < 1e-12
    assert "0.3" in repr(a)


def test_profile_sampling_at_wheels():
    road = rl.road.iso8608("C")
    prof = rl.road.synthesize(road, 1000.0, 0.05, seed=1)
    assert prof.x[-1] == 1000.0 and prof.z[-1] == prof.z[0] and prof.dx == pytest.approx(0.05)
    # on grid points the interpolation is exact; between, it is linear
    np.testing.assert_array_equal(prof.sample(prof.x[10:20]), prof.z[10:20])
    mid = 0.5 * (prof.x[3] + prof.x[4])
    assert float(prof.sample(mid)) == pytest.approx(0.5 * (prof.z[3] + prof.z[4]))
    v, offsets = 20.0, [0.0, 2.8]
    t = np.arange(0.2, 40.0, 1e-3)
    u = prof.at_wheels(t, v, offsets)
    assert u.shape == (t.size, 2)
    np.testing.assert_allclose(u[:, 1], np.interp(v * t - 2.8, prof.x, prof.z), rtol=0, atol=1e-14)
    # rear wheel at t + τ sees what the front saw at t
    tau = rl.road.wheel_delays(offsets, v)[1]
    np.testing.assert_allclose(prof.at_wheels(t + tau, v, offsets)[:, 1], u[:, 0], atol=1e-12)
    # efficiency: 2 wheels × 1e6 times well under a second
    t_big = np.linspace(0.2, 49.0, 1_000_000)
    t0 = time.perf_counter()
    prof.at_wheels(t_big, v, offsets)
    assert time.perf_counter() - t0 < 2.0
    with pytest.raises(RoadError, match="outside the profile"):
        prof.at_wheels([0.0], v, offsets)  # rear wheel at -2.8 m
    held = prof.with_outside("hold").at_wheels([0.0], v, offsets)
    assert held[0, 1] == prof.z[0]
    assert prof.with_outside("zero").at_wheels([0.0], v, offsets)[0, 1] == 0.0


def test_bad_inputs():
    road = rl.road.iso8608("C")
    with pytest.raises(ParameterError, match=r"length = -5.0: must be finite and > 0 \(m\)"):
        rl.road.synthesize(road, -5.0, 0.05)
    with pytest.raises(ParameterError, match="dx = 0.0"):
        rl.road.synthesize(road, 100.0, 0.0)
    with pytest.raises(RoadError, match=r"dx = 0.2: must be <= half the shortest wavelength"):
        rl.road.synthesize(road, 100.0, 0.2)
    with pytest.raises(RoadError, match=r"length = 50.0: must be >= the longest wavelength"):
        rl.road.synthesize(road, 50.0, 0.05)
    with pytest.raises(RoadError, match="method = 'fft'"):
        rl.road.synthesize(road, 100.0, 0.05, method="fft")
    with pytest.raises(ParameterTypeError, match="seed = 'one' .*expected an int"):
        rl.road.synthesize(road, 100.0, 0.05, seed="one")
    with pytest.raises(ParameterError, match="seed = -1: must be an int >= 0"):
        rl.road.synthesize(road, 100.0, 0.05, seed=-1)
    with pytest.raises(ParameterTypeError, match="expected a spectral road"):
        rl.road.synthesize(rl.road.bump(0.1, start=0, duration=1), 100.0, 0.05)
    with pytest.raises(ParameterTypeError, match="length = '100'"):
        rl.road.synthesize(road, "100", 0.05)
    with pytest.raises(RoadError, match=r"coherence\(n = .*\) = 1.5"):
        rl.road.synthesize_tracks(road, 100.0, 0.05, coherence=1.5)
    with pytest.raises(ParameterError, match="speed = 0.0"):
        rl.road.synthesize(road, 100.0, 0.05).at_wheels([1.0], 0.0)
