"""Seed 001 (bounce–pitch half car): equivalent linearization against Monte Carlo on the
damper variant — means (from the mean element forces) and RMS — and the PID-active car against
the passive one.

What this shows, measured: with 16 realizations of 60 s the Monte Carlo means are known to
about ±0.5 %; the equivalent-linear means are 2–3 % larger in magnitude, so they lie just
outside those 99 % intervals but within 5 % of the means; the pitch acceleration is 7 % low
(the Gaussian closure drops the fluctuation c2(ẋ² − σ²) of the quadratic force, which excites
the pitch).
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.studies.seed001 import SETTINGS, ensemble, frequency_grid


@pytest.fixture(scope="module")
def damper():
    s = SETTINGS["full"]
    car = rl.preset("bounce-pitch-half-car", variant="nl-damper")
    road = rl.road.two_slope(s["road_class"])
    mc = ensemble(car, road, s)
    el = rl.equivalent_linearization(car, road, speed=s["speed"], f=frequency_grid(s),
                                     outputs=["body_disp_cg", "pitch", "sws_front",
                                              "body_acc_cg", "pitch_acc"])  # fmt: skip
    return mc, el


@pytest.mark.parametrize("name", ["body_disp_cg", "pitch", "sws_front"])
def test_el_means_equal_the_monte_carlo_means(damper, name, agreement):
    mc, el = damper
    st = mc.stats(name)
    lo, hi = st["mean_ci"]
    assert lo < hi and not lo <= 0.0 <= hi  # the asymmetric damper's mean force shifts the body
    rel = el.mean[name] / st["mean"] - 1
    assert abs(rel) < 0.05, (name, el.mean[name], st["mean_ci"])
    agreement(
        f"seed 001 nl-damper: EL mean {name} against the Monte Carlo mean",
        abs(rel),
        0.05,
        "Monte Carlo (16 x 60 s)",
    )


@pytest.mark.parametrize(("name", "tol"), [("body_acc_cg", 0.05), ("pitch_acc", 0.1)])
def test_el_accelerations_agree_when_the_grid_covers_the_road_band(damper, name, tol):
    mc, el = damper
    st = mc.stats(name)
    assert el.rms[name] == pytest.approx(st["rms"], rel=tol)


def test_active_reduces_bounce_and_pitch():
    s = {**SETTINGS["quick"], "n": 2}
    road = rl.road.two_slope(s["road_class"])
    outs = ("body_disp_cg", "pitch")
    p = ensemble(rl.preset("bounce-pitch-half-car"), road, s, outputs=outs)
    a = ensemble(rl.preset("bounce-pitch-half-car", active=True), road, s, outputs=outs)
    for o in outs:
        assert a.ms[o].mean() < 0.5 * p.ms[o].mean(), o
    assert np.all(np.isfinite(a.ms["pitch"]))
