"""The documented classification rules on synthetic sections and trajectories."""

from __future__ import annotations

import numpy as np
import pytest

from ridelab.nonlinear.classify import (
    classify,
    line_fraction,
    regime_code,
    regime_name,
    section_distances,
)
from ridelab.nonlinear.lyapunov import lle_estimate

T = 0.5
t = np.arange(4000) * (T / 40)  # 100 periods, 40 samples each


def traj(*columns):
    return np.column_stack(columns)


def test_period_k_from_the_section_relative_to_the_orbit_size():
    for k in (1, 2, 3, 7):
        X = traj(np.sin(2 * np.pi * t / (k * T)), np.cos(2 * np.pi * t / (k * T)))
        P = X[::40]
        c = classify(P, X, T, -1.0, (-1.1, -0.9))
        assert (c.regime, c.period) == (f"period-{k}", k)
        assert c.line_fraction == 1.0
    # a spread of 1e-3 of the orbit size is not periodic with section_tol = 1e-4 …
    P = X[::40] + 1e-3 * np.random.default_rng(0).standard_normal(X[::40].shape)
    c = classify(P, X, T, -1.0, (-1.1, -0.9))
    assert c.regime == "period-7" and c.notes  # … but a negative LLE: settling, with a note
    c = classify(P, X, T, -1.0, (-1.1, -0.9), section_tol=1e-2)
    assert c.regime == "period-7" and not c.notes


def test_quasi_periodic_chaotic_and_the_band_edge():
    w2 = np.sqrt(2.0)  # incommensurate
    X = traj(np.sin(2 * np.pi * t / T) + 0.5 * np.sin(2 * np.pi * w2 * t / T),
             np.cos(2 * np.pi * t / T) + 0.5 * np.cos(2 * np.pi * w2 * t / T))
    P = X[::40]
    assert classify(P, X, T, 0.0, (-0.01, 0.01)).regime == "quasi-periodic"
    assert classify(P, X, T, 1.0, (0.9, 1.1)).regime == "chaotic"
    # an interval straddling the band edge: undecided (the spectrum's opinion in the note),
    # or with straddle="spectrum" the (discrete) spectrum decides
    c = classify(P, X, T, 0.04, (-0.01, 0.09))
    assert c.regime == "undecided" and c.band == "straddles"
    assert "straddles" in c.notes[0] and "suggests quasi-periodic" in c.notes[0]
    c = classify(P, X, T, 0.04, (-0.01, 0.09), straddle="spectrum")
    assert c.regime == "quasi-periodic" and "straddles" in c.notes[0]
    noise = np.random.default_rng(1).standard_normal((4000, 2))  # broadband
    assert line_fraction(noise) < 0.9 < line_fraction(X)
    c = classify(noise[::40], noise, T, 0.04, (-0.01, 0.09), straddle="spectrum")
    assert c.regime == "chaotic"
    assert "suggests chaotic" in classify(noise[::40], noise, T, 0.04, (-0.01, 0.09)).notes[0]
    # without a Lyapunov exponent: the spectrum alone
    assert classify(P, X, T, None, None).regime == "quasi-periodic"
    assert classify(noise[::40], noise, T, None, None).regime == "chaotic"


def test_section_distances_shape_and_values():
    P = np.tile([[0.0], [1.0]], (10, 1))
    D = section_distances(P, np.ones(1), 4)
    assert D.shape == (4,) and D[1] == 0 and D[3] == 0 and D[0] == 1.0


def test_regime_codes_round_trip():
    for r in ("period-1", "period-12", "quasi-periodic", "chaotic", "diverged", "undecided"):
        assert regime_name(regime_code(r)) == r


def test_lle_estimate_mean_and_interval():
    g = np.full(200, -0.5)
    lam, (lo, hi) = lle_estimate(g, 0.25)
    assert lam == pytest.approx(-2.0) and lo == pytest.approx(-2.0) and hi == pytest.approx(-2.0)
    rng = np.random.default_rng(2)
    g = 0.25 + 0.2 * rng.standard_normal(4000)
    lam, (lo, hi) = lle_estimate(g, 1.0)
    assert lo < 0.25 < hi and hi - lo < 0.05
