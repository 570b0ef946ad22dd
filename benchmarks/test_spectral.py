"""PEM solvers and the equivalent linearization against Monte Carlo.

Ratios are printed and stored in ``benchmark.extra_info``; no timed asserts.

1. PEM on 2000 frequencies of the equivalent-linear Bouc–Wen half car (10 states): the modal
   path (one eigendecomposition, O(n²) per frequency) against batched ``numpy.linalg.solve`` and a
   Python loop of ``numpy.linalg.solve`` per frequency (what a user would otherwise write).
2. ``rl.random_response`` (PEM, modal) against a bare modal PEM of the same linear system
   written in the benchmark (eigendecomposition, resolvent, outputs, trapezoidal variances) —
   target ≤ 1.2×;
3. 20 equivalent-linearization iterations of the half car on 2000 frequencies — target
   ≤ 25 ms;
4. The full equivalent linearization (α = 0.7, 600 frequencies — within 0.1 % of a
   20 000-point grid for these outputs, checked — tol 1e-4) against
   ``rl.monte_carlo`` of equal accuracy: enough 100-s RK4 runs (dt = 1 ms, compiled, parallel)
   that the 99 % confidence interval of every output RMS is within about ±0.5 % (the level to
   which EL and a large Monte Carlo agree, tests/validation/test_random_monte_carlo.py); the
   number is estimated from a pilot ensemble, then that ensemble is timed.
5. ``rl.random_response`` of the two-track full car (coherence 0.5: two pseudo-excitations
   per frequency) against the same car with every wheel on one track — target ≤ 1.5×.

Items 2 and 5 print the min and the median of the ratios of paired rounds (the two functions
called in turn, :func:`paired_ratios`), timed on the calling thread's CPU clock so that a
loaded, shared machine does not land in one side of a ratio.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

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
    for s_ in ("modal", "loop"):
        np.testing.assert_allclose(run(s_).Y, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())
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


def _bare_modal_pem(A, B, Cy, Dy, tau, road=ROAD):
    """PEM as a user would write it for one track: eigenvectors, the modal resolvent, outputs,
    trapezoidal variances."""
    lam, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    w = 2 * np.pi * F
    g = road.temporal_psd(F, SPEED)
    P = np.sqrt(g)[:, None] * np.exp(-1j * w[:, None] * tau[None, :])
    U = np.concatenate([P, 1j * w[:, None] * P], axis=1)
    eta = (U @ (Vi @ B).T) / (1j * w[:, None] - lam[None, :])
    Y = eta @ (Cy @ V).T + U @ Dy.T
    return np.trapezoid(np.abs(Y) ** 2, F, axis=0)


def paired_ratios(fns: dict, rounds: int, warmup: int = 3):
    """Interleaved rounds of the two functions ``fns`` (called in turn in every round, after
    ``warmup`` untimed rounds): ``(t_a, t_b, ratios)`` with the seconds of each and the ratio
    ``t_a / t_b`` of every round (both halves of a ratio see the same state of the machine).

    The clock is the CPU time of the calling thread (``time.thread_time``): both functions
    run BLAS on one thread, in this thread, so all their work is counted, and the time the
    thread spends descheduled on a loaded machine is not (wall-clock rounds on a shared
    2-core machine were 3–5× slower than the fastest in half the rounds)."""
    (a, fa), (b, fb) = fns.items()
    ta, tb = [], []
    clock = time.thread_time
    for r in range(warmup + rounds):
        t0 = clock()
        fa()
        t1 = clock()
        fb()
        t2 = clock()
        if r >= warmup:
            ta.append(t1 - t0)
            tb.append(t2 - t1)
    ta_, tb_ = np.asarray(ta), np.asarray(tb)
    return ta_, tb_, ta_ / tb_


def _ratio_info(prefix, ta, tb, ratio):
    return {
        f"{prefix}_a_min_s": float(ta.min()), f"{prefix}_b_min_s": float(tb.min()),
        f"{prefix}_ratio_min": float(ratio.min()),
        f"{prefix}_ratio_median": float(np.median(ratio)),
    }  # fmt: skip


#: the same road with a band (0.2–59 Hz at 20 m/s) covering 98 % of the grid: random_response
#: then computes nearly every frequency (with ROAD, 0.2–40 Hz, it skips the third of the grid
#: where the road's PSD, hence every response, is exactly 0; the bare PEM computes it)
ROAD_WIDE = rl.road.iso8608(gd_n0=5.07e-4, n_min=0.01, n_max=2.95)


@pytest.mark.parametrize("band", ["road band inside the grid", "road band covering the grid"])
def test_random_response_vs_bare_modal_pem(benchmark, band):
    from ridelab.threads import one_blas_thread

    road = ROAD if band.endswith("inside the grid") else ROAD_WIDE
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    system = rl.assemble(car, speed=SPEED)
    lin = system.linear()
    A, B = lin.state_space()
    names = [o.name for o in car.outputs if o.kind != "contact_force"]
    Cy, Dy = lin.output_matrices(names)
    tau = system.offsets / SPEED

    def call():
        return rl.random_response(car, road, speed=SPEED, f=F)

    def bare():
        with one_blas_thread():
            return _bare_modal_pem(A, B, Cy, Dy, tau, road)

    np.testing.assert_allclose(call().variance, bare(), rtol=1e-10)
    benchmark.pedantic(call, rounds=30, iterations=1, warmup_rounds=3)
    ta, tb, ratio = paired_ratios({"call": call, "bare": bare}, rounds=80)
    benchmark.extra_info.update(_ratio_info("call_over_bare", ta, tb, ratio))
    print(
        f"\n{band}: rl.random_response {1e3 * ta.min():.2f} ms, bare modal PEM "
        f"{1e3 * tb.min():.2f} ms "
        f"(fastest rounds); paired ratios of 80 interleaved rounds: {ratio.min():.2f}x min – "
        f"{np.median(ratio):.2f}x median (target <= 1.2x)"
    )


def test_twenty_equivalent_linearization_iterations(benchmark):
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)

    def run():
        return rl.equivalent_linearization(
            car, ROAD, speed=SPEED, f=F, options={"tol": 1e-14, "max_iter": 20},
            raise_on_failure=False
        )

    assert run().iterations == 20
    benchmark.pedantic(run, rounds=7, iterations=1, warmup_rounds=1)
    t = benchmark.stats.stats
    benchmark.extra_info.update(t_20_iterations_min_s=t.min, t_20_iterations_median_s=t.median)
    print(
        f"\n20 equivalent-linearization iterations, {F.size} frequencies: {1e3 * t.min:.1f} ms "
        f"(median {1e3 * t.median:.1f} ms; target <= 25 ms)"
    )


def test_equivalent_linearization_vs_monte_carlo(benchmark):
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)

    def el_run(f=F_EL, tol=1e-4):
        return rl.equivalent_linearization(car, ROAD, speed=SPEED, f=f, outputs=OUTPUTS,
                                          options={"tol": tol})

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


def _one_track(model):
    """The same model with every wheel on the left track (one track: a rank-one input)."""
    import dataclasses

    inputs = tuple(dataclasses.replace(r, track=0) for r in model.road_inputs)
    return dataclasses.replace(model, road_inputs=inputs)


def test_two_track_full_car_vs_one_track(benchmark):
    """``random_response`` of the two-track full car (coherence 0.5: two pseudo-excitations
    per frequency, the input spectral matrix factored in closed form) against the same car
    with every wheel on one track — target ≤ 1.5×."""
    car = rl.preset("granada-full-car")
    one = _one_track(car)
    road = rl.road.iso8608("C")

    def two_tracks():
        return rl.random_response(car, road, speed=SPEED, f=F, coherence=0.5)

    def one_track():
        return rl.random_response(one, road, speed=SPEED, f=F)

    benchmark.pedantic(two_tracks, rounds=10, iterations=1, warmup_rounds=2)
    ta, tb, ratio = paired_ratios({"two": two_tracks, "one": one_track}, rounds=60)
    benchmark.extra_info.update(_ratio_info("two_over_one", ta, tb, ratio))
    print(
        f"\nrandom_response, {F.size} frequencies: two-track full car {1e3 * ta.min():.2f} ms, "
        f"one track {1e3 * tb.min():.2f} ms (fastest rounds); paired ratios of 60 interleaved "
        f"rounds: {ratio.min():.2f}x min – {np.median(ratio):.2f}x median (target <= 1.5x)"
    )
