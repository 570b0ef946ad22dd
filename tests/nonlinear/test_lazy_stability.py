"""Stability where it can change (``ContinuationOptions(stability="changes")``, the default):
Hill's dense eigenproblem only at the points next to a change of a test function, against the
same branch with ``stability="every-point"`` (the former behaviour) as the reference.

Asserted: the same points, the same bifurcations (kind and location) and the same stable
label on every point; fewer Hill evaluations than points; the reference Floquet multipliers
where the full analysis ran and the indicator's (a monodromy with 8x fewer RK4 steps) within
their error elsewhere; Hill's multipliers where they are
computed equal to the every-point run's and to the Floquet multipliers of the RK4 monodromy
(an independent time-domain computation); both ends of every step with a bifurcation carry
Hill's multipliers. No wall time is asserted (the ratio is in benchmarks/)."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.forcing import HarmonicForce

TWO_PI = 2 * np.pi
P = "excitation.frequency_hz"


def _pair(run):
    return run("changes"), run("every-point")


def _same_branch(lazy, full, *, disagreement, coarse_error=2e-4):  # measured 2.4e-5
    assert len(lazy) == len(full) and lazy.termination == full.termination
    np.testing.assert_array_equal(lazy.values, full.values)
    np.testing.assert_array_equal(lazy.stable, full.stable)
    # the full points carry the reference multipliers; the others the indicator's (8x fewer
    # RK4 steps), all of them well away from the unit circle
    full_pts = ~np.isnan(lazy.hill_multipliers[:, 0])
    n_coarse = lazy.stats["coarse_floquet_points"]
    assert full.stats["coarse_floquet_points"] == 0 and 0 < n_coarse < len(lazy)
    np.testing.assert_array_equal(lazy.floquet_multipliers[full_pts],
                                  full.floquet_multipliers[full_pts])  # fmt: skip
    # (a coalescing real pair is sensitive: its members move by the square root of the
    # error; their symmetric functions, which the test functions are, do not)
    np.testing.assert_allclose(lazy.floquet_multipliers, full.floquet_multipliers, rtol=0,
                               atol=10 * coarse_error)  # fmt: skip
    for f in (np.prod, np.sum):
        np.testing.assert_allclose(f(lazy.floquet_multipliers, axis=1),
                                   f(full.floquet_multipliers, axis=1), rtol=0,
                                   atol=coarse_error)  # fmt: skip
    mu = lazy.floquet_multipliers[~full_pts]
    assert np.min(np.abs(np.abs(mu) - 1.0)) >= 2e-3  # the indicator's points: none near 1
    assert [b.kind for b in lazy.bifurcations] == [b.kind for b in full.bifurcations]
    for a, b in zip(lazy.bifurcations, full.bifurcations, strict=True):
        assert a.value == pytest.approx(b.value, abs=1e-12)
        assert a.index == b.index
    have = ~np.isnan(lazy.hill_multipliers[:, 0])
    assert np.all(~np.isnan(full.hill_multipliers[:, 0]))
    n_hill = int(have.sum())
    assert lazy.stats["hill_points"] == n_hill and full.stats["hill_points"] == len(full)
    assert 1 <= n_hill < len(lazy)
    # where computed, Hill's multipliers are the every-point run's, and close to Floquet's
    np.testing.assert_allclose(lazy.hill_multipliers[have], full.hill_multipliers[have],
                               rtol=0, atol=1e-12)  # fmt: skip
    assert np.nanmax(lazy.stability_disagreement) < disagreement
    # both ends of the step of every bifurcation carry them, and so does the first point
    assert have[0]
    for b in lazy.bifurcations:
        assert have[b.index] and have[b.index + 1], (b.kind, b.index)
    # every stability change of the branch lies on a step whose ends carry them
    for i in np.flatnonzero(lazy.stable[1:] != lazy.stable[:-1]):
        assert have[i] and have[i + 1]
    return n_hill


def test_neimark_sacker_points_of_seed002_are_found_with_hill_at_few_points(qc):
    """Seed 002's car at 1 cm, 3.6–4.4 Hz (H = 16): four Neimark–Sacker points."""

    def run(mode):
        return rl.continuation(qc, P, 3.6, 4.4, amplitude=0.01, harmonics=16,
                               options={"stability": mode})  # fmt: skip

    lazy, full = _pair(run)
    assert [b.kind for b in lazy.bifurcations].count("neimark-sacker") >= 4
    # measured: 1.0e-9 (H = 16 against the RK4 monodromy)
    n_hill = _same_branch(lazy, full, disagreement=1e-7)
    assert n_hill <= len(lazy) // 3
    assert lazy.stats["hill_evaluations"] < full.stats["hill_evaluations"]
    # every full point of the lazy run was first an indicator's point: the difference of the
    # Floquet evaluations is the number of full points found by the indicator
    extra = lazy.stats["floquet_evaluations"] - full.stats["floquet_evaluations"]
    assert extra == len(lazy) - lazy.stats["coarse_floquet_points"] - 1  # the first is full


def test_folds_of_a_duffing_branch():
    duff = forced_oscillator("duffing", k1=1.0, k3=0.1, c=0.05)
    force = HarmonicForce(at("mass"), 0.18, np.pi / 2)

    def run(mode):
        return rl.continuation(duff, P, 0.8 / TWO_PI, 1.6 / TWO_PI, excitation=force,
                               harmonics=7, options={"stability": mode})  # fmt: skip

    lazy, full = _pair(run)
    assert [b.kind for b in lazy.bifurcations] == ["fold", "fold"]
    _same_branch(lazy, full, disagreement=3e-5)  # measured 5.0e-6 (H = 7)
    for b in lazy.bifurcations:  # the located folds carry Hill's multipliers as before
        assert b.hill_multipliers.size == 2


def test_period_doubling_of_duffing_holmes():
    """Duffing–Holmes x'' + 0.25x' − x + x³ = F cos t in the right well, F from 0.1 to
    0.3 N: a period doubling."""
    hw = forced_oscillator("holmes-wells", mass=1.0, k1=-1.0, k3=1.0, c=0.25)

    def run(mode):
        return rl.continuation(hw, "excitation.amplitude", 0.1, 0.3, frequency_hz=1 / TWO_PI,
                               excitation=HarmonicForce(at("mass"), 0.1, np.pi / 2),
                               harmonics=12, initial_state={"mass.z": 1.0},
                               options={"stability": mode})  # fmt: skip

    lazy, full = _pair(run)
    assert "period-doubling" in [b.kind for b in lazy.bifurcations]
    _same_branch(lazy, full, disagreement=1e-5)


def test_stability_option_names_the_value_and_rule():
    with pytest.raises(ParameterError, match="stability"):
        rl.continuation(forced_oscillator("duffing", k1=1.0, k3=0.1, c=0.05), P, 0.1, 0.2,
                        excitation=HarmonicForce(at("mass"), 0.18, np.pi / 2),
                        options={"stability": "sometimes"})  # fmt: skip
