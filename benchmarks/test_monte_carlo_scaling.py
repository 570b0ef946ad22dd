"""Monte Carlo cost against the ensemble size (issue 23). The fitted exponent is printed and
goes to ``benchmark.extra_info``; no timed asserts.

``rl.monte_carlo`` of the seed-000 half car (``alpha = 0.7``, the car of
``test_monte_carlo.py``) on an ISO 8608 class C road at 20 m/s, 4 s records at 1 ms, one
output, with n = 25, 50, 100, 200 and 400 realizations on one numba thread (the scaling of
the work, not of the thread pool), the sizes called in turn in every round. The exponent is
the least-squares slope of log t against log n, fitted on each round's times (the range over
rounds is printed) and on the fastest time of each n — target: linear (exponent ≈ 1, no
super-linear term from the road synthesis, the statistics or the PSDs).
"""

from __future__ import annotations

import numba
import numpy as np

import ridelab as rl

SPEED, DURATION, DT, DISCARD, SEED = 20.0, 4.0, 1e-3, 0.5, 7
NS = (25, 50, 100, 200, 400)
ROUNDS = 3
CAR = rl.preset("seed000-calibrated-half-car", alpha=0.7)
ROAD = rl.road.iso8608("C")
OUTPUT = "body_acc_front"


def _call(n):
    def go():
        return rl.monte_carlo(CAR, ROAD, speed=SPEED, n=n, duration=DURATION, dt=DT,
                              discard=DISCARD, seed=SEED, outputs=[OUTPUT])  # fmt: skip

    return go


def _slope(ns, ts) -> float:
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


def test_monte_carlo_time_vs_ensemble_size(benchmark):
    import time

    n0 = numba.get_num_threads()
    times = {n: [] for n in NS}
    try:
        numba.set_num_threads(1)
        _call(NS[0])()  # compile / load the kernel
        for _ in range(ROUNDS):
            for n in NS:
                t0 = time.perf_counter()
                _call(n)()
                times[n].append(time.perf_counter() - t0)
        benchmark.pedantic(_call(NS[0]), rounds=1, iterations=1)
    finally:
        numba.set_num_threads(n0)
    per_round = [_slope(NS, [times[n][r] for n in NS]) for r in range(ROUNDS)]
    fastest = [min(times[n]) for n in NS]
    k_min = _slope(NS, fastest)
    info = {
        "n": list(NS),
        "t_fastest_s": fastest,
        "exponent_fastest": k_min,
        "exponent_per_round": per_round,
        "time_per_realization_ms": [1e3 * t / n for t, n in zip(fastest, NS, strict=True)],
    }
    benchmark.extra_info.update(info)
    print(
        f"\nmonte_carlo time vs n ({NS[0]} -> {NS[-1]}, {DURATION:g} s records, one thread): "
        f"measured exponent {min(per_round):.2f}–{max(per_round):.2f} over rounds "
        f"({k_min:.2f} on the fastest times; {1e3 * fastest[0] / NS[0]:.2f} -> "
        f"{1e3 * fastest[-1] / NS[-1]:.2f} ms a realization) (target: linear, ≈ 1)"
    )
    assert np.isfinite(per_round).all()
