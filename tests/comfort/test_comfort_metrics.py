"""Comfort metrics against closed forms and independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal, stats

from ridelab.comfort import (
    comfort_categories,
    comfort_category,
    crest_factor,
    drive_safety_index,
    dynamic_load_ratio,
    liftoff_probability,
    mtvv,
    peak_to_peak,
    ride_comfort_index,
    rms,
    vdv,
    weighted_rms,
    weighted_rms_from_psd,
    weighting,
)


# ------------------------------------------------------------------------------ PSD integration
def test_unweighted_flat_psd_band_edges_interpolated():
    f = np.linspace(0.0, 100.0, 1001)  # 0.1 Hz grid: 0.5 and 80 lie on it
    assert weighted_rms_from_psd(f, np.ones_like(f), None) == pytest.approx(math.sqrt(79.5))
    f = np.linspace(0.0, 100.0, 777)  # edges fall between grid points
    assert weighted_rms_from_psd(f, np.full_like(f, 2.0), None) == pytest.approx(math.sqrt(159.0))
    assert weighted_rms_from_psd(f, np.ones_like(f), None, band=None) == pytest.approx(10.0)


def test_asymptotic_flat_psd_closed_form():
    # ∫ wk² df over 0.5–80 Hz, piecewise: 0.25·1.5 + (4³−2³)/48 + 8.5 + 12.5²·(1/12.5 − 1/80)
    exact = 0.25 * 1.5 + (64 - 8) / 48 + 8.5 + 156.25 * (1 / 12.5 - 1 / 80)
    f = np.linspace(0.0, 100.0, 200001)
    got = weighted_rms_from_psd(f, np.ones_like(f), "asymptotic")
    assert got == pytest.approx(math.sqrt(exact), rel=1e-4)
    exact_wd = 1.5 + 4 * (1 / 2 - 1 / 80)
    got = weighted_rms_from_psd(f, np.ones_like(f), "asymptotic_wd")
    assert got == pytest.approx(math.sqrt(exact_wd), rel=1e-4)


def test_psd_columns_and_weighting_object():
    f = np.linspace(0.1, 100.0, 5000)
    g = np.exp(-f / 10.0)
    cols = np.stack([g, 4 * g, 9 * g], axis=1)
    one = weighted_rms_from_psd(f, g, weighting("Wk"))
    np.testing.assert_allclose(weighted_rms_from_psd(f, cols), [one, 2 * one, 3 * one])
    assert weighted_rms_from_psd(f, cols[:, :, None]).shape == (3, 1)


def test_psd_weighted_equals_independent_quadrature():
    """|W|² from the written-out definition and scipy.integrate.quad on a smooth PSD."""
    from scipy.integrate import quad

    wk = weighting("Wk")

    def g(x):
        return 1.0 / (1.0 + ((x - 5.0) / 2.0) ** 2)

    exact, _ = quad(lambda x: float(wk.magnitude(x)) ** 2 * g(x), 0.5, 80.0, limit=200)
    f = np.linspace(0.0, 120.0, 120001)
    assert weighted_rms_from_psd(f, g(f)) == pytest.approx(math.sqrt(exact), rel=1e-6)


# ---------------------------------------------------------------------- PSD vs time history
def test_aw_psd_equals_time_history_shaped_noise():
    """Gaussian noise shaped by a known digital filter: its PSD is 2σ²/fs·|H|² exactly."""
    fs, duration, n_real = 1000.0, 300.0, 6
    # body-like spectrum: resonances at 1.3 Hz (ζ=0.25) and 11 Hz (ζ=0.3)
    b1, a1 = signal.bilinear(*_resonator(1.3, 0.25), fs=fs)
    b2, a2 = signal.bilinear(*_resonator(11.0, 0.3), fs=fs)
    rng = np.random.default_rng(20250501)
    sigma = 1.0
    x = rng.standard_normal((int(duration * fs), n_real)) * sigma
    y = signal.lfilter(b2, a2, signal.lfilter(b1, a1, x, axis=0), axis=0)
    f = np.linspace(0.0, fs / 2, 250001)
    _, h1 = signal.freqz(b1, a1, worN=f, fs=fs)
    _, h2 = signal.freqz(b2, a2, worN=f, fs=fs)
    psd = 2 * sigma**2 / fs * np.abs(h1 * h2) ** 2
    aw_psd = weighted_rms_from_psd(f, psd, "Wk", band=None)
    aw_w = weighting("Wk").apply(y, fs)[int(20 * fs) :]  # drop filter transients (20 s)
    aw_time = math.sqrt(np.mean(aw_w**2))
    assert abs(aw_time / aw_psd - 1) <= 0.02
    # the deterministic part of the difference: digital instead of analog weighting
    _, hw = signal.sosfreqz(weighting("Wk").digital(fs), worN=f, fs=fs)
    aw_digital = math.sqrt(np.trapezoid(np.abs(hw) ** 2 * psd, f))
    assert abs(aw_digital / aw_psd - 1) <= 1e-4
    # limiting the band can only lower a_w
    assert weighted_rms_from_psd(f, psd) < aw_psd


def _resonator(fn: float, zeta: float):
    """Base-excited SOSDOF transmissibility (2ζωs + ω²)/(s² + 2ζωs + ω²)."""
    w = 2 * np.pi * fn
    return [2 * zeta * w, w * w], [1.0, 2 * zeta * w, w * w]


def test_aw_sum_of_sines_time_and_psd():
    fs, duration = 2000.0, 60.0
    t = np.arange(int(duration * fs)) / fs
    amps = {1.0: 0.8, 4.0: 0.5, 8.0: 0.3, 20.0: 0.2}
    x = sum(a * np.sin(2 * np.pi * fi * t + fi) for fi, a in amps.items())
    wk = weighting("Wk")
    exact = math.sqrt(sum((a * float(wk.magnitude(fi))) ** 2 / 2 for fi, a in amps.items()))
    y = wk.apply(x, fs)[int(20 * fs) :]
    assert math.sqrt(np.mean(y**2)) == pytest.approx(exact, rel=2e-3)
    # the same line spectrum as narrow rectangles in a PSD (width df, height A²/2/df)
    f = np.linspace(0.0, 100.0, 100001)
    df = f[1] - f[0]
    psd = np.zeros_like(f)
    for fi, a in amps.items():
        psd[np.argmin(np.abs(f - fi))] = a**2 / 2 / df
    assert weighted_rms_from_psd(f, psd) == pytest.approx(exact, rel=1e-3)


@pytest.mark.parametrize("f0", [1.0, 5.0, 16.0])
def test_aw_pure_sine(f0):
    fs, amp = 2000.0, 1.7
    t = np.arange(int(60 * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    y = weighting("Wk").apply(x, fs)[int(20 * fs) :]  # 40 s, whole periods
    expect = amp / math.sqrt(2) * float(weighting("Wk").magnitude(f0))
    assert rms(y) == pytest.approx(expect, rel=3e-3)
    # the one-call form includes the start-up transient; over 60 s it stays close
    assert weighted_rms(x, fs) == pytest.approx(expect, rel=0.05)


# ------------------------------------------------------------------------------- VDV, MTVV, CF
def test_vdv_sine_closed_form():
    """∫₀ᵀ sin⁴ = 3T/8 for whole periods, so VDV = (3T/8)^{1/4}·A·|W|."""
    fs, amp, f0 = 2000.0, 1.3, 5.0
    t = np.arange(int(40 * fs)) / fs
    x = amp * np.sin(2 * np.pi * f0 * t)
    assert vdv(x, fs, None) == pytest.approx((3 * 40 / 8) ** 0.25 * amp, rel=1e-9)
    y = weighting("Wk").apply(np.concatenate([np.zeros(0), x]), fs)[int(20 * fs) :]
    expect = (3 * 20 / 8) ** 0.25 * amp * float(weighting("Wk").magnitude(f0))
    assert vdv(y, fs, None) == pytest.approx(expect, rel=2e-3)


def test_mtvv_at_least_aw_and_detects_shock():
    fs = 500.0
    rng = np.random.default_rng(3)
    x = rng.standard_normal(int(60 * fs))
    assert mtvv(x, fs) >= weighted_rms(x, fs)
    t = np.arange(int(30 * fs)) / fs
    s = np.sin(2 * np.pi * 5 * t)
    y = weighting("Wk").apply(s, fs)[int(10 * fs) :]
    assert mtvv(y, fs, None) == pytest.approx(rms(y), rel=1e-3)
    assert mtvv(y, fs, None) >= rms(y)
    # window = whole record -> MTVV = RMS
    assert mtvv(y, fs, None, window=y.size / fs) == pytest.approx(rms(y), rel=1e-12)
    shock = y.copy()
    shock[5000:5100] += 10.0
    assert mtvv(shock, fs, None) > 2 * rms(shock)


def test_crest_factor():
    fs = 1000.0
    t = np.arange(int(10 * fs)) / fs
    assert crest_factor(np.sin(2 * np.pi * 2 * t), fs, None) == pytest.approx(math.sqrt(2), 1e-6)
    sq = np.sign(np.sin(2 * np.pi * 2 * t + 0.1))
    assert crest_factor(sq, fs, None) == pytest.approx(1.0)


# ---------------------------------------------------------------------------- comfort category
@pytest.mark.parametrize(
    ("a", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.3149, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.4999, "a little uncomfortable"),
        (0.5, "fairly uncomfortable"),
        (0.63, "fairly uncomfortable"),
        (0.7999, "fairly uncomfortable"),
        (0.8, "uncomfortable"),
        (1.0, "uncomfortable"),
        (1.2499, "uncomfortable"),
        (1.25, "very uncomfortable"),
        (1.6, "very uncomfortable"),
        (1.9999, "very uncomfortable"),
        (2.0, "extremely uncomfortable"),
        (2.5, "extremely uncomfortable"),
        (30.0, "extremely uncomfortable"),
    ],
)
def test_comfort_category_boundaries(a, label):
    assert comfort_category(a) == label
    assert comfort_category(a) in comfort_categories(a)


def test_comfort_categories_overlaps():
    assert comfort_categories(0.4) == ("a little uncomfortable",)
    assert comfort_categories(0.55) == ("a little uncomfortable", "fairly uncomfortable")
    assert comfort_categories(0.9) == ("fairly uncomfortable", "uncomfortable")
    assert comfort_categories(1.4) == ("uncomfortable", "very uncomfortable")
    assert comfort_categories(2.2) == ("very uncomfortable", "extremely uncomfortable")


# ------------------------------------------------------------------------------ tyre & indices
def test_liftoff_probability_against_scipy():
    sig = np.array([100.0, 500.0, 1500.0, 4000.0])
    fst = 3000.0
    np.testing.assert_allclose(liftoff_probability(sig, fst), stats.norm.cdf(-fst / sig))
    np.testing.assert_allclose(liftoff_probability(sig, fst), stats.norm.sf(fst / sig), rtol=1e-12)
    assert liftoff_probability(0.0, fst) == 0.0
    assert isinstance(liftoff_probability(1000.0, fst), float)


def test_time_domain_basics_and_indices():
    fs, amp = 1000.0, 0.7
    t = np.arange(int(4 * fs)) / fs
    a = amp * np.sin(2 * np.pi * 3 * t)
    assert rms(a) == pytest.approx(amp / math.sqrt(2), rel=1e-9)
    assert peak_to_peak(a) == pytest.approx(2 * amp, rel=1e-6)
    assert ride_comfort_index(a) == pytest.approx(amp / math.sqrt(2) / 9.80665, rel=1e-9)
    assert ride_comfort_index(a, g=9.81) == pytest.approx(amp / math.sqrt(2) / 9.81, rel=1e-9)
    dtl = np.stack([300 * np.sin(2 * np.pi * 3 * t), 100 * np.cos(2 * np.pi * 7 * t)], axis=1)
    fst = np.array([3000.0, 2500.0])
    want = np.sqrt(np.mean((dtl / fst) ** 2, axis=0))
    np.testing.assert_allclose(drive_safety_index(dtl, fst), want, rtol=1e-12)
    np.testing.assert_allclose(dynamic_load_ratio(dtl, fst), want, rtol=1e-12)
    assert dynamic_load_ratio(dtl[:, 0], 3000.0) == pytest.approx(300 / math.sqrt(2) / 3000, 1e-9)
