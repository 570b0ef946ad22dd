"""Monte Carlo benchmarks (issue 9). Ratios go to ``benchmark.extra_info`` and are printed; no
timed asserts.

- ``rl.monte_carlo``, 200 realizations of 20 s, one output, against an ensemble written by hand
  in numba: the same batched road synthesis, a ``prange`` loop over the realizations running
  the hand-written RK4 of the Bouc–Wen half car with the road interpolated in the loop, the
  mean square accumulated in the loop — target ≤ 1.5×. The hand version followed by
  ``scipy.signal.welch`` (the PSDs ``monte_carlo`` also returns) is reported beside it;
- all outputs against one output — target ≤ 1.3× — with every output's Welch PSD (the
  default) and with the PSD of one output only (``psd_outputs``: the statistics of all);
- two threads against one on an idle machine — target ≥ 1.8× (``numba.set_num_threads``; the
  ratio only means something when both cores are free: the CPU time per wall second is
  recorded beside it).
"""

from __future__ import annotations

import math
import time

import numba
import numpy as np
import pytest
from numba import njit, prange
from scipy import fft, signal

import ridelab as rl
from ridelab.road.synthesis import synthesize_many

# the hand-written half-car right-hand side (pytest puts benchmarks/ on sys.path)
from test_simulate import _half_car_parameters, _half_car_rhs  # noqa: E402

SPEED, DURATION, DT, DISCARD, N, SEED = 20.0, 20.0, 1e-3, 2.0, 200, 7
CAR = rl.preset("seed000-calibrated-half-car", alpha=0.7)
ROAD = rl.road.iso8608("C")
OUTPUT = "body_acc_front"


@njit(parallel=True, cache=True, error_model="numpy")
def _hand_ensemble(Z, dx, start, offsets, speed, x0, dt, n_steps, keep_from, p, a, Y, ms):
    """The half car over each profile ``Z[i]`` (one track, both wheels): RK4, road value and
    segment slope interpolated at the RK4 nodes, ``body_acc_front = z̈ − a·θ̈`` stored from
    ``keep_from`` on and its mean square accumulated."""
    n_real = Z.shape[0]
    nx = x0.size
    for i in prange(n_real):
        z = Z[i]
        x = x0.copy()
        k1 = np.empty(nx)
        k2 = np.empty(nx)
        k3 = np.empty(nx)
        k4 = np.empty(nx)
        xt = np.empty(nx)
        r = np.empty(4)
        acc = 0.0
        for k in range(n_steps + 1):
            for stage in range(3):  # nodes t_k, t_k + dt/2, t_k + dt
                t = (k + 0.5 * stage) * dt
                for w in range(2):
                    s = (start + speed * t - offsets[w]) / dx
                    j = int(s)
                    fr = s - j
                    slope = z[j + 1] - z[j]
                    r[w] = z[j] + fr * slope
                    r[2 + w] = speed * slope / dx
                if stage == 0:
                    _half_car_rhs(x, r, p, k1)
                    if k >= keep_from:
                        y = k1[4] - a * k1[5]
                        Y[i, k - keep_from] = y
                        acc += y * y
                    if k == n_steps:
                        break
                    for m in range(nx):
                        xt[m] = x[m] + 0.5 * dt * k1[m]
                elif stage == 1:
                    _half_car_rhs(xt, r, p, k2)
                    for m in range(nx):
                        xt[m] = x[m] + 0.5 * dt * k2[m]
                    _half_car_rhs(xt, r, p, k3)
                    for m in range(nx):
                        xt[m] = x[m] + dt * k3[m]
                else:
                    _half_car_rhs(xt, r, p, k4)
                    for m in range(nx):
                        x[m] += dt / 6.0 * (k1[m] + 2.0 * k2[m] + 2.0 * k3[m] + k4[m])
        ms[i] = acc / (n_steps + 1 - keep_from)


def _hand(with_psd: bool):
    """The whole hand-written ensemble: seeds, profiles, the prange loop, RMS (and Welch)."""
    system = rl.assemble(CAR, speed=SPEED)
    n_steps = int(round(DURATION / DT))
    keep_from = int(math.ceil(DISCARD / DT - 1e-9))
    dx = min(0.5 * SPEED * DT, 1.0 / (2.0 * ROAD.n_max))
    start = float(np.max(system.offsets))
    length = max(start + SPEED * DURATION + 2 * dx, 1.0 / ROAD.n_min)
    length = fft.next_fast_len(int(math.ceil(length / dx)), real=True) * dx
    p = _half_car_parameters(system)
    a = float(CAR.get("body.a"))
    x0 = system.initial_state()
    offsets = np.ascontiguousarray(system.offsets, float)
    threads = numba.get_num_threads()
    chunk = 4 * threads

    def run():
        children = np.random.SeedSequence(SEED).spawn(N)
        ms = np.empty(N)
        psd = None
        for c0 in range(0, N, chunk):
            idx = range(c0, min(N, c0 + chunk))
            Z = synthesize_many(ROAD, length, dx, [children[i] for i in idx], workers=threads)
            Y = np.empty((len(idx), n_steps + 1 - keep_from))
            part = np.empty(len(idx))
            _hand_ensemble(Z[:, 0], dx, start, offsets, SPEED, x0, DT, n_steps, keep_from, p,
                           a, Y, part)  # fmt: skip
            ms[c0 : c0 + len(idx)] = part
            if with_psd:
                _, pw = signal.welch(Y, 1.0 / DT, nperseg=int(round(10.0 / DT)), axis=-1)
                psd = pw.sum(axis=0) if psd is None else psd + pw.sum(axis=0)
        return float(np.sqrt(ms.mean()))

    return run


def _call(outputs, psd_outputs=None):
    return lambda: rl.monte_carlo(CAR, ROAD, speed=SPEED, n=N, duration=DURATION, dt=DT,
                                  seed=SEED, outputs=outputs, discard=DISCARD,
                                  psd_outputs=psd_outputs)  # fmt: skip


def _timed(fn, rounds):
    fn()
    wall, cpu = [], []
    for _ in range(rounds):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    i = int(np.argmin(wall))
    return float(wall[i]), float(np.median(wall)), float(cpu[i] / wall[i])


def test_monte_carlo_vs_hand_numba_ensemble(benchmark):
    hand, hand_psd, call = _hand(False), _hand(True), _call([OUTPUT])
    mc = call()
    assert mc.rms[OUTPUT] == pytest.approx(hand(), rel=1e-9)  # the same roads, the same numbers
    benchmark.pedantic(call, rounds=3, iterations=1, warmup_rounds=1)
    t_call = (benchmark.stats.stats.min, benchmark.stats.stats.median)
    t_hand = _timed(hand, 3)
    t_hand_psd = _timed(hand_psd, 3)
    t_all = _timed(_call(None), 3)
    t_all_one_psd = _timed(_call(None, [OUTPUT]), 3)
    info = {
        "t_call_min_s": t_call[0],
        "t_call_median_s": t_call[1],
        "t_hand_min_s": t_hand[0],
        "t_hand_with_welch_min_s": t_hand_psd[0],
        "t_all_outputs_min_s": t_all[0],
        "call_over_hand_min": t_call[0] / t_hand[0],
        "call_over_hand_median": t_call[1] / t_hand[1],
        "call_over_hand_with_welch_min": t_call[0] / t_hand_psd[0],
        "all_outputs_over_one_min": t_all[0] / t_call[0],
        "t_all_outputs_one_psd_min_s": t_all_one_psd[0],
        "all_outputs_one_psd_over_one_min": t_all_one_psd[0] / t_call[0],
        "threads": numba.get_num_threads(),
    }
    benchmark.extra_info.update(info)
    print(
        f"\nmonte_carlo {N} x {DURATION:g} s, one output: {t_call[0]:.3f} s (median "
        f"{t_call[1]:.3f}); hand prange ensemble {t_hand[0]:.3f} s: "
        f"{info['call_over_hand_min']:.2f}x (target <= 1.5x); hand + scipy welch "
        f"{t_hand_psd[0]:.3f} s: {info['call_over_hand_with_welch_min']:.2f}x; all "
        f"{len(rl.assemble(CAR, speed=SPEED).outputs())} outputs "
        f"{t_all[0]:.3f} s: {info['all_outputs_over_one_min']:.2f}x one (target <= 1.3x); all "
        f"outputs with one PSD {t_all_one_psd[0]:.3f} s: "
        f"{info['all_outputs_one_psd_over_one_min']:.2f}x"
    )


def test_monte_carlo_two_threads_vs_one(benchmark):
    call = _call([OUTPUT])
    n0 = numba.get_num_threads()
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("one CPU: nothing to scale")
    try:
        numba.set_num_threads(1)
        t1 = _timed(call, 3)
        numba.set_num_threads(2)
        benchmark.pedantic(call, rounds=3, iterations=1, warmup_rounds=1)
        t2 = _timed(call, 3)
    finally:
        numba.set_num_threads(n0)
    info = {"t_one_thread_min_s": t1[0], "t_two_threads_min_s": t2[0],
            "speedup_two_over_one": t1[0] / t2[0], "cpu_per_wall_two_threads": t2[2]}  # fmt: skip
    benchmark.extra_info.update(info)
    print(
        f"\nmonte_carlo on 1 thread {t1[0]:.3f} s, on 2 threads {t2[0]:.3f} s: "
        f"{info['speedup_two_over_one']:.2f}x (target >= 1.8x on an idle machine; CPU/wall "
        f"{t2[2]:.2f} during the 2-thread run)"
    )
