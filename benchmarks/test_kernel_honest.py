"""The generated RK4 kernel and the whole ``rl.simulate`` call against RK4 written by hand
outside the generator (``_hand_models``: equations of motion from the presets' parameters, a
plain numba RK4, no ridelab.kernels code), and against ``scipy.integrate.solve_ivp``.

Every case first checks that the hand RK4 and the generated kernel give the same states on the
same road samples (``tests/timedomain/test_hand_rk4.py`` checks ``rl.simulate`` too), so the
ratios compare equal work. Timings come from interleaved rounds; each ratio is given as the
ratio of the fastest rounds and as the median of the per-round ratios (both sides timed in
the same round).

- generated kernel (states stored, no outputs — the hand RK4's work) / hand RK4 — target ≤ 1.1×;
- generated kernel storing every output as ``rl.simulate`` does / hand RK4 (reported);
- whole ``rl.simulate`` call (all outputs, road read from the profile) / hand RK4 on
  pre-sampled road — target ≤ 1.25×; and / hand RK4 plus its road sampling (reported). Each
  round drops the call's result, so the call writes into the recycled buffers of the previous
  one (:class:`ridelab.kernels.Recycler`); the same call with every result still held (fresh
  buffers: their first writes fault the pages in) is reported beside it, against the hand RK4
  writing into a preallocated and into a fresh array;
- ``solve_ivp`` RK45 on the same hand right-hand side, at the loosest of rtol 1e-3 … 1e-7 that is
  at least as accurate as RK4 at dt = 1 ms (both against RK4 at dt/8), / hand RK4.
"""

from __future__ import annotations

import collections
import time

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import _hand_models as hm
import ridelab as rl
from ridelab.kernels.records import Saved

SPEED, DT, N_STEPS = 20.0, 1e-3, 10_000
N_IVP = 1000  # the solve_ivp comparison on the first second
SINGLE = rl.road.synthesize(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=1)
PAIR = rl.road.synthesize_tracks(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=2,
                                 coherence=0.3)  # fmt: skip
CASES = hm.cases(SINGLE, PAIR)
EXCITATION = {"quarter car": SINGLE, "half car": SINGLE, "full car 8-DOF": PAIR}


def paired(fns: dict, rounds: int, warmup: int = 3) -> dict[str, np.ndarray]:
    """Seconds of each function per round, the functions called in turn in every round.

    The time is the calling thread's CPU time (user and system, page faults included:
    ``time.thread_time``), not the wall clock: every function timed here runs on the calling
    thread, and on a shared, loaded machine a round preempted by a neighbour would otherwise
    count the neighbour's work."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for r in range(warmup + rounds):
        for name, fn in fns.items():
            t0 = time.thread_time()
            fn()
            if r >= warmup:
                times[name].append(time.thread_time() - t0)
    return {name: np.asarray(t) for name, t in times.items()}


def _no_outputs(rows):
    """An OutputRows with no rows (the kernel then stores the states only, as the hand RK4)."""
    return rows._replace(Sp=rows.Sp[:1].copy(), Si=rows.Si[:0].copy(), Sv=rows.Sv[:0].copy(),
                         y0=rows.y0[:0].copy(), full=False)  # fmt: skip


def _setup(name, n_steps=N_STEPS):
    case = CASES[name]
    system = rl.assemble(case.model, speed=SPEED)
    start = 5.0 + float(case.wheel_x.max())
    R, RD = hm.road_samples(case.tracks, case.wheel_x, SPEED, start, DT, n_steps)
    return case, system, start, R, RD, system.initial_state()


def _generated(system, R, RD, x0, rows, n_steps=N_STEPS):
    k = system.kernel
    saved = Saved(X=np.empty((n_steps + 1, system.n_x)), Y=np.empty((rows.y0.size, n_steps + 1)),
                  F=np.empty((0, system.n_elements)), RO=np.empty((0, system.n_road)),
                  xlast=np.empty(system.n_x))  # fmt: skip
    args = (x0, DT, n_steps, 1, R, RD, k.pv, k.no_load, k.limits(1e3), rows, saved)

    def run():
        k.module.rk4(*args)
        return saved.X

    return run


def _ratio(t, num, den="hand"):
    """(ratio of the fastest rounds, median of the per-round ratios): the first resists a
    neighbour's load on a shared machine, the second a drift of the machine."""
    return float(t[num].min() / t[den].min()), float(np.median(t[num] / t[den]))


@pytest.mark.parametrize("name", list(CASES))
def test_kernel_and_call_vs_hand_rk4(benchmark, name):
    case, system, start, R, RD, x0 = _setup(name)
    X = np.empty((N_STEPS + 1, x0.size))
    all_rows = system.kernel.output_rows()
    gen = _generated(system, R, RD, x0, _no_outputs(all_rows))
    gen_out = _generated(system, R, RD, x0, all_rows)

    def hand():
        return case.rk4(x0, DT, N_STEPS, R, RD, case.p, X)

    def hand_road():
        R2, RD2 = hm.road_samples(case.tracks, case.wheel_x, SPEED, start, DT, N_STEPS)
        return case.rk4(x0, DT, N_STEPS, R2, RD2, case.p, X)

    def call():
        return rl.simulate(case.model, EXCITATION[name], speed=SPEED, duration=N_STEPS * DT,
                           dt=DT, start=start)  # fmt: skip

    held: collections.deque = collections.deque(maxlen=2)

    def call_held():  # every result still held at the next call: fresh output buffers
        held.append(call())

    def hand_fresh():  # the hand RK4 writing a fresh array, as a call returning it must
        return case.rk4(x0, DT, N_STEPS, R, RD, case.p, np.empty_like(X))

    scale = np.abs(hand()).max(axis=0) + 1e-300
    assert np.max(np.abs(gen() - X) / scale) <= 1e-9  # equal work: the same states
    assert np.max(np.abs(np.asarray(call().states) - X) / scale) <= 1e-9
    benchmark.pedantic(gen, rounds=5, iterations=1, warmup_rounds=1)
    t = paired({"hand": hand, "generated": gen, "generated_outputs": gen_out, "call": call,
                "hand_road": hand_road, "call_held": call_held, "hand_fresh": hand_fresh},
               rounds=40)  # fmt: skip
    rows = {
        "generated kernel / hand RK4 (target <= 1.1)": _ratio(t, "generated"),
        "kernel storing all outputs / hand RK4": _ratio(t, "generated_outputs"),
        "rl.simulate / hand RK4 (target <= 1.25)": _ratio(t, "call"),
        "rl.simulate / hand RK4 with its road sampling": _ratio(t, "call", "hand_road"),
        "rl.simulate, results held (fresh buffers) / hand RK4": _ratio(t, "call_held"),
        "rl.simulate, results held / hand RK4 into a fresh array": _ratio(t, "call_held",
                                                                          "hand_fresh"),
    }
    benchmark.extra_info.update({k: v for k, v in rows.items()})
    benchmark.extra_info.update({f"t_{k}_min_s": float(v.min()) for k, v in t.items()})
    print(f"\n{name} ({system.n_x} states, {N_STEPS} steps): hand RK4 "
          f"{1e3 * t['hand'].min():.2f} ms (median {1e3 * np.median(t['hand']):.2f})")  # fmt: skip
    for label, (lo, med) in rows.items():
        print(f"  {label}: {lo:.2f}x (fastest rounds), {med:.2f}x (median of paired rounds)")


def _ivp(case, start, x0, rtol, n_steps):
    """RK45 on the exact road: each wheel's profile linearly interpolated at its position, the
    rate the speed times the slope of the segment (the RK4 nodes see the same road)."""
    Z = np.stack([z for _, z in case.tracks])
    x_first, dx = case.tracks[0][0][0], case.tracks[0][0][1] - case.tracks[0][0][0]
    wheels = np.arange(Z.shape[0])
    p, rhs = case.p, case.rhs
    out = np.empty(x0.size)

    def f(t, x):
        u = (start + SPEED * t - case.wheel_x - x_first) / dx
        i = u.astype(int)
        dz = Z[wheels, i + 1] - Z[wheels, i]
        rhs(x, (Z[wheels, i] + (u - i) * dz)[None], (SPEED * dz / dx)[None], 0, p, out)
        return out.copy()

    t_eval = DT * np.arange(n_steps + 1)
    sol = solve_ivp(f, (0.0, t_eval[-1]), x0, method="RK45", rtol=rtol, atol=rtol * 1e-3,
                    t_eval=t_eval)  # fmt: skip
    assert sol.success
    return sol.y.T


@pytest.mark.parametrize("name", list(CASES))
def test_hand_rk4_vs_solve_ivp_matched_accuracy(benchmark, name):
    case, system, start, R, RD, x0 = _setup(name, N_IVP)
    X = case.rk4(x0, DT, N_IVP, R, RD, case.p, np.empty((N_IVP + 1, x0.size)))
    # reference: RK4 at dt/8 on the same road (sampled at its own nodes)
    Rf, RDf = hm.road_samples(case.tracks, case.wheel_x, SPEED, start, DT / 8, 8 * N_IVP)
    Xf = case.rk4(x0, DT / 8, 8 * N_IVP, Rf, RDf, case.p, np.empty((8 * N_IVP + 1, x0.size)))
    ref = Xf[::8]
    scale = np.ptp(ref, axis=0) + 1e-300
    err_rk4 = float(np.max(np.abs(X - ref) / scale))
    chosen = None
    for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        t0 = time.perf_counter()
        Y = _ivp(case, start, x0, rtol, N_IVP)
        t_ivp = time.perf_counter() - t0
        err = float(np.max(np.abs(Y - ref) / scale))
        if err <= err_rk4:
            chosen = (rtol, err, t_ivp)
            break
    assert chosen is not None, f"RK45 down to rtol 1e-7 less accurate than RK4 ({err_rk4:.1e})"
    benchmark.pedantic(lambda: case.rk4(x0, DT, N_IVP, R, RD, case.p, X), rounds=20,
                       iterations=1, warmup_rounds=2)  # fmt: skip
    t_h = benchmark.stats.stats.min
    rtol, err, t_ivp = chosen
    benchmark.extra_info.update({"rk4_error": err_rk4, "rk45_rtol": rtol, "rk45_error": err,
                                 "t_solve_ivp_s": t_ivp, "solve_ivp_over_hand": t_ivp / t_h})
    print(f"\n{name}: solve_ivp RK45 rtol {rtol:g} (error {err:.1e} <= RK4's {err_rk4:.1e}) "
          f"{1e3 * t_ivp:.0f} ms = {t_ivp / t_h:.0f}x the hand RK4 ({1e3 * t_h:.2f} ms)")
