"""PEM solvers and the equivalent linearization against Monte Carlo.

Ratios are printed and stored in ``benchmark.extra_info``; no timed asserts.

1. PEM on 2000 frequencies of the equivalent-linear Bouc–Wen half car (10 states): the modal
   path (one eigendecomposition, O(n²) per frequency) against batched ``numpy.linalg.solve`` and a
   Python loop of ``numpy.linalg.solve`` per frequency (what a user would otherwise write).
2. The full equivalent linearization (α = 0.7, 600 frequencies — within 0.1 % of a
   20 000-point grid for these outputs, checked — tol 1e-4) against
   ``rl.monte_carlo`` of equal accuracy: enough 100-s RK4 runs (dt = 1 ms, compiled, parallel)
   that the 99 % confidence interval of every output RMS is within about ±0.5 % (the level to
   which EL and a large Monte Carlo agree, tests/validation/test_random_monte_carlo.py); the
   number is estimated from a pilot ensemble, then that ensemble is timed.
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
#: EL grid: 600 points reproduce the 20 000-point RMS of these outputs within 0.1 %
F_EL = np.linspace(0.0, 60.0, 600)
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
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)

    def el_run(f=F_EL, tol=1e-4):
        return rl.equivalent_linearization(car, ROAD, speed=SPEED, f=f, outputs=OUTPUTS, tol=tol)

    fine = el_run(np.linspace(0.0, 60.0, 20000), 1e-7)
    el_err = max(abs(el_run().rms[o] / fine.rms[o] - 1) for o in OUTPUTS)
    assert el_err < 1e-3
    t_el = _median_time(el_run, 5)

    def mc_run(n, seed):
        return rl.monte_carlo(
            car,
            ROAD,
            speed=SPEED,
            n=n,
            duration=105.0,
            dt=1e-3,
            seed=seed,
            outputs=OUTPUTS,
            discard=5.0,
            dx=0.02,
            confidence=0.99,
        )

    mc_run(2, 0)  # compile
    n_pilot = 8
    pilot = mc_run(n_pilot, 1)
    half = max((hi - lo) / 2 / pilot.rms[o] for o, (lo, hi) in pilot.rms_ci.items())
    target = 0.005
    n_needed = max(n_pilot, math.ceil(n_pilot * (half / target) ** 2))
    t0 = time.perf_counter()
    mc = mc_run(n_needed, 2)
    t_mc = time.perf_counter() - t0
    achieved = max((hi - lo) / 2 / mc.rms[o] for o, (lo, hi) in mc.rms_ci.items())
    benchmark.extra_info.update(
        el_s=t_el,
        el_n_frequencies=F_EL.size,
        el_grid_error_vs_20000_points=el_err,
        mc_runs=n_needed,
        mc_s=t_mc,
        mc_ci99_half_width=achieved,
        mc_over_el=t_mc / t_el,
        el_vs_mc_rel_diff={o: el_run().rms[o] / mc.rms[o] - 1 for o in OUTPUTS},
    )
    print(
        f"\nEL {1e3 * t_el:.1f} ms (grid error {100 * el_err:.3f} %); rl.monte_carlo: "
        f"{n_needed} runs of 100 s, 99 % CI "
        f"±{100 * achieved:.2f} %, {t_mc:.1f} s -> EL is {t_mc / t_el:.0f}x faster"
    )
    benchmark(el_run)
