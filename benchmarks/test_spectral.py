"""PEM solvers and the equivalent linearization against Monte Carlo.

Ratios are printed and stored in ``benchmark.extra_info``; no timed asserts.

1. PEM on 2000 frequencies of the equivalent-linear Bouc–Wen half car (10 states): the modal
   path (one eigendecomposition, O(n²) per frequency) against batched ``numpy.linalg.solve`` and a
   Python loop of ``numpy.linalg.solve`` per frequency (what a user would otherwise write).
2. The full equivalent linearization (α = 0.7, 2000 frequencies, tol 1e-4) against a
   time-domain Monte Carlo of equal accuracy: the number of 100-s RK4 runs (dt = 1 ms) whose 99 %
   confidence interval of every output RMS is within ±0.5 % (the level to which EL and a large
   Monte Carlo agree, tests/validation/test_random_monte_carlo.py), estimated from a pilot
   ensemble; MC time = that number × the measured time of one run.
"""

from __future__ import annotations

import math
import time

import numpy as np

import ridelab as rl
from ridelab.spectral.pem import solve_resolvent
from ridelab.spectral.response import pem_solve

ROAD = rl.road.iso8608(gd_n0=5.07e-4, n_min=0.01, n_max=2.0)
F = np.linspace(0.0, 60.0, 2000)
SPEED = 20.0
OUTPUTS = [
    "body_acc_front",
    "body_acc_rear",
    "body_acc_cg",
    "sws_front",
    "sws_rear",
    "dtl_front",
    "dtl_rear",
]


def _median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _el_system():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    el = rl.equivalent_linearization(car, ROAD, speed=SPEED, f=F)
    return el.system


def test_pem_modal_vs_batched_vs_loop(benchmark):
    sys = _el_system()
    Cy, Dy = sys.output_matrices(OUTPUTS)
    assert len(sys.state_names) == 2  # the two Bouc-Wen states: 10 states in all

    def run(solver):
        return pem_solve(sys, ROAD, F, SPEED, Cy, Dy, solver=solver)

    ref = run("solve").Y
    for s in ("modal", "loop"):
        np.testing.assert_allclose(run(s).Y, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())
    t_modal = _median_time(lambda: run("modal"), 15)
    t_solve = _median_time(lambda: run("solve"), 15)
    t_loop = _median_time(lambda: run("loop"), 5)
    # the resolvent alone (without building the road's input spectral matrix)
    A, B = sys.state_space()
    E = np.ones((F.size, A.shape[0], 1), complex)
    r_modal = _median_time(lambda: solve_resolvent(A, E, F, solver="modal"), 15)
    r_solve = _median_time(lambda: solve_resolvent(A, E, F, solver="solve"), 15)
    r_loop = _median_time(lambda: solve_resolvent(A, E, F, solver="loop"), 5)
    benchmark.extra_info.update(
        n_frequencies=F.size,
        n_states=A.shape[0],
        pem_modal_s=t_modal,
        pem_batched_s=t_solve,
        pem_loop_s=t_loop,
        pem_batched_over_modal=t_solve / t_modal,
        pem_loop_over_modal=t_loop / t_modal,
        resolvent_batched_over_modal=r_solve / r_modal,
        resolvent_loop_over_modal=r_loop / r_modal,
    )
    print(
        f"\nPEM, {F.size} frequencies, {A.shape[0]} states: modal {1e3 * t_modal:.2f} ms, "
        f"batched solve {1e3 * t_solve:.2f} ms ({t_solve / t_modal:.1f}x), Python loop "
        f"{1e3 * t_loop:.2f} ms ({t_loop / t_modal:.1f}x); resolvent only: batched "
        f"{r_solve / r_modal:.1f}x, loop {r_loop / r_modal:.1f}x slower than modal"
    )
    benchmark(run, "modal")


def test_equivalent_linearization_vs_monte_carlo(benchmark):
    from scipy.stats import t as student

    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)

    def el_run():
        return rl.equivalent_linearization(car, ROAD, speed=SPEED, f=F, outputs=OUTPUTS)

    el_run()
    t_el = _median_time(el_run, 5)

    duration, dt, dx = 105.0, 1e-3, 0.02

    def mc_run(seed):
        prof = rl.road.synthesize(ROAD, length=SPEED * duration + 50.0, dx=dx, seed=seed)
        sim = rl.simulate(car, prof, speed=SPEED, duration=duration, dt=dt, outputs=OUTPUTS)
        keep = sim.t >= 5.0
        return [np.std(sim.outputs[o][keep]) for o in OUTPUTS]

    mc_run(0)  # compile
    n_pilot = 8
    t0 = time.perf_counter()
    pilot = np.array([mc_run(100 + i) for i in range(n_pilot)])
    t_run = (time.perf_counter() - t0) / n_pilot
    cv = pilot.std(axis=0, ddof=1) / pilot.mean(axis=0)
    target = 0.005
    z = student.ppf(0.995, 30)
    n_needed = int(max(math.ceil((z * c / target) ** 2) for c in cv))
    t_mc = n_needed * t_run
    benchmark.extra_info.update(
        el_s=t_el,
        mc_run_s=t_run,
        mc_runs_for_0p5pct_ci99=n_needed,
        mc_s=t_mc,
        mc_over_el=t_mc / t_el,
        per_run_cv=dict(zip(OUTPUTS, cv.tolist(), strict=True)),
    )
    print(
        f"\nEL {1e3 * t_el:.1f} ms; Monte Carlo: {n_needed} runs of 100 s for a ±0.5 % 99 % CI "
        f"x {t_run:.2f} s = {t_mc:.1f} s -> EL is {t_mc / t_el:.0f}x faster"
    )
    benchmark(el_run)
