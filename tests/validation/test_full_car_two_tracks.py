"""Full car on two independent tracks: time-domain Monte Carlo against PEM (99 % intervals)."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement


@pytest.mark.slow
def test_full_car_monte_carlo_contains_pem_for_every_output_kind():
    car = rl.preset("granada-full-car")
    road = rl.road.iso8608("C")
    pem = rl.random_response(car, road, speed=20.0, f=np.geomspace(0.05, 80.0, 1500))
    # 24 realizations × 60 s: the 99 % Student interval half-widths are about 1 %
    mc = rl.monte_carlo(car, road, speed=20.0, n=24, duration=60.0, dt=1e-3, seed=3)
    names = ["body_acc_cg", "roll_acc", "pitch_acc", "sws_fl", "sws_rr", "dtl_fl", "dtl_rr"]
    for name in names:
        lo, hi = mc.rms_ci[name]
        assert lo <= pem.rms[name] <= hi, (name, pem.rms[name], lo, hi)
    record_agreement(
        "full car, two tracks: Monte Carlo vs PEM RMS",
        max(abs(2 * pem.rms[o] - sum(mc.rms_ci[o])) / np.ptp(mc.rms_ci[o]) for o in names),
        1.0,
        "PEM",
        metric="|PEM − CI centre| / CI half-width (99 %)",
    )
    # roll is excited only by the difference of the tracks: independent tracks give it
    assert pem.rms["roll_acc"] > pem.rms["pitch_acc"]
