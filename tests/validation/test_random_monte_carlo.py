"""PEM and equivalent linearization against time-domain Monte Carlo (``rl.simulate``).

Monte Carlo: ``rl.monte_carlo`` with ``N_RUNS`` seeded IFFT road realizations (dx = 0.02 m —
coarser profiles bias the dynamic tyre load by ~0.4 % through the linear interpolation between
samples), each simulated for 105 s at 20 m/s with the compiled RK4 (dt = 1 ms); the first 5 s
are dropped. RMS = sqrt(mean of the runs' mean squares) with its 99 % Student
interval. The road is band-limited to 0.01–2 cycles/m (0.2–40 Hz at 20 m/s) for both methods.

These runs take about 20 s: ``@pytest.mark.slow`` (``make test-all``).
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement

pytestmark = pytest.mark.slow

N_RUNS = 20
DURATION, TRANSIENT, DT, DX, SPEED = 105.0, 5.0, 1e-3, 0.02, 20.0
ROAD = rl.road.iso8608(gd_n0=5.07e-4, n_min=0.01, n_max=2.0)
F = np.linspace(0.0, 60.0, 6000)


def monte_carlo_rms(model, outputs, road=ROAD, n=N_RUNS):
    """(RMS, 99 % CI (lo, hi)) of each output from ``rl.monte_carlo`` over ``n`` runs."""
    mc = rl.monte_carlo(
        model,
        road,
        speed=SPEED,
        n=n,
        duration=DURATION,
        dt=DT,
        seed=2026,
        outputs=outputs,
        discard=TRANSIENT,
        dx=DX,
        confidence=0.99,
    )
    return mc.rms, mc.rms_ci


HALF_CAR_OUTPUTS = [
    "body_acc_front",
    "body_acc_rear",
    "body_acc_cg",
    "pitch_acc",
    "sws_front",
    "sws_rear",
    "dtl_front",
    "dtl_rear",
]


def test_linear_half_car_mc_contains_pem():
    car = rl.preset("seed000-calibrated-half-car").replace(
        {"front_tyre.lift_off": False, "rear_tyre.lift_off": False}
    )
    pem = rl.random_response(car, ROAD, speed=SPEED, f=F, outputs=HALF_CAR_OUTPUTS)
    mc, ci = monte_carlo_rms(car, HALF_CAR_OUTPUTS)
    for o in HALF_CAR_OUTPUTS:
        lo, hi = ci[o]
        assert lo <= pem.rms[o] <= hi, (o, pem.rms[o], mc[o], ci[o])
    record_agreement(
        "linear half car: Monte Carlo vs PEM RMS",
        max(abs(2 * pem.rms[o] - sum(ci[o])) / (ci[o][1] - ci[o][0]) for o in HALF_CAR_OUTPUTS),
        1.0,
        "PEM",
        metric="|PEM − CI centre| / CI half-width (99 %)",
    )


@pytest.mark.parametrize("alpha", [0.9, 0.7, 0.5])
def test_equivalent_linearization_vs_nonlinear_mc(alpha):
    car = rl.preset("seed000-calibrated-half-car", alpha=alpha)
    el = rl.equivalent_linearization(car, ROAD, speed=SPEED, f=F, outputs=HALF_CAR_OUTPUTS)
    mc, ci = monte_carlo_rms(car, HALF_CAR_OUTPUTS)
    for o in HALF_CAR_OUTPUTS:
        rel = el.rms[o] / mc[o] - 1
        assert abs(rel) < 0.03, (o, el.rms[o], mc[o], ci[o])
        assert (ci[o][1] - ci[o][0]) / mc[o] < 0.02  # the MC resolves 3 % easily
    record_agreement(
        f"EL vs Monte Carlo RMS, Bouc–Wen half car, α = {alpha}",
        max(abs(el.rms[o] / mc[o] - 1) for o in HALF_CAR_OUTPUTS),
        0.03,
        "nonlinear Monte Carlo (20 × 100 s)",
    )


def test_equivalent_linearization_polynomial_spring_vs_mc():
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.iso8608("D", n_min=0.01, n_max=2.0)
    outs = ["body_acc", "sws", "dtl"]
    el = rl.equivalent_linearization(car, road, speed=SPEED, f=F, outputs=outs)
    mc, ci = monte_carlo_rms(car, outs, road=road)
    for o in outs:
        assert abs(el.rms[o] / mc[o] - 1) < 0.03, (o, el.rms[o], mc[o], ci[o])
    record_agreement(
        "EL vs Monte Carlo RMS, polynomial-spring quarter car",
        max(abs(el.rms[o] / mc[o] - 1) for o in outs),
        0.03,
        "nonlinear Monte Carlo (20 × 100 s)",
    )
