"""Time-domain benchmarks. Ratios go to ``benchmark.extra_info`` and are printed; no timed
asserts (pytest-benchmark). Ratios come from interleaved rounds (``_timing.interleaved``).

- the generated RK4 kernel against an RK4 hand-written in numba for the same model (the Bouc-Wen
  half car and the 2-DOF quarter car), same road samples, same stored states — target ≤ 1.1×;
- the whole ``rl.simulate`` call against the kernel alone — target ≤ 1.25×;
- the whole call against ``solve_ivp`` RK45 (rtol 1e-6) on the elements' Python laws — target
  ≥ 1000×;
- a cold compile of a new structure / a load from the cache in a new process — targets ≤ 2 s /
  ≤ 50 ms;
- compiled dopri5 against RK45 at equal tolerance — target ≥ 200×.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np
import pytest
from numba import njit

import ridelab as rl
from _timing import interleaved
from ridelab.integrators.excitation import profile_road, sample_road
from ridelab.kernels.records import Saved

SPEED, DURATION, DT = 20.0, 20.0, 1e-3
N_STEPS = int(round(DURATION / DT))
HALF = rl.preset("seed000-calibrated-half-car", alpha=0.7)
QUARTER = rl.preset("elantra-quarter-car")
PROFILE = rl.road.synthesize(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=1)


def _road(system):
    t_nodes = 0.5 * DT * np.arange(2 * N_STEPS + 1)
    start = float(PROFILE.x[0] + system.offsets.max())
    return sample_road(PROFILE, system, t_nodes, speed=SPEED, start=start)


def _generated(system, R, RD, output):
    """The generated module's RK4 with preallocated buffers: states and one output stored."""
    k = system.kernel
    saved = Saved(
        X=np.empty((N_STEPS + 1, system.n_x)),
        Y=np.empty((1, N_STEPS + 1)),
        F=np.empty((0, system.n_elements)),  # no rows: not stored
        RO=np.empty((0, system.n_road)),
        xlast=np.empty(system.n_x),
    )
    x0 = system.initial_state()
    args = (x0, DT, N_STEPS, 1, R, RD, k.pv, k.no_load, 1e3, k.output_rows([output]), saved)

    def run():
        k.module.rk4(*args)
        return saved.X

    return run


# ------------------------------------------------------------------ hand-written RK4 kernels
@njit(cache=True, error_model="numpy")
def _half_car_rhs(x, r, p, out):
    """The Bouc–Wen half car written out by hand: DOFs z, θ, zf, zr; hysteretic states uf, ur;
    lift-off tyres. p = (a, b, m, J, mf, mr, gravity forces ×4, front/rear Bouc–Wen rows ×2,
    tyre stiffnesses)."""
    a, b, m, J, mf, mr, w0, w1, w2, w3 = p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9]
    z, th, zf, zr = x[0], x[1], x[2], x[3]
    vz, vth, vf, vr = x[4], x[5], x[6], x[7]
    uf, ur = x[8], x[9]
    df = z - a * th - zf
    dr = z + b * th - zr
    vdf = vz - a * vth - vf
    vdr = vz + b * vth - vr
    # Bouc–Wen rows: k, c, alpha, A, beta, gamma, d_s, f_s
    k, c, al, A, be, ga, ds, fsf = p[10], p[11], p[12], p[13], p[14], p[15], p[16], p[17]
    ff = fsf + al * k * (df - ds) + (1 - al) * k * uf + c * vdf
    out[8] = A * vdf - be * abs(vdf) * uf - ga * vdf * abs(uf)
    k, c, al, A, be, ga, ds, fsr = p[18], p[19], p[20], p[21], p[22], p[23], p[24], p[25]
    fr = fsr + al * k * (dr - ds) + (1 - al) * k * ur + c * vdr
    out[9] = A * vdr - be * abs(vdr) * ur - ga * vdr * abs(ur)
    dtf = zf - r[0]
    ftf = p[26] * dtf
    ftf = min(ftf, 0.0) if dtf < 0 else 0.0
    dtr = zr - r[1]
    ftr = p[27] * dtr
    ftr = min(ftr, 0.0) if dtr < 0 else 0.0
    out[0], out[1], out[2], out[3] = vz, vth, vf, vr
    out[4] = (w0 - ff - fr) / m
    out[5] = (w1 + a * ff - b * fr) / J
    out[6] = (w2 + ff - ftf) / mf
    out[7] = (w3 + fr - ftr) / mr


@njit(cache=True, error_model="numpy")
def _quarter_car_rhs(x, r, p, out):
    """The 2-DOF quarter car by hand: linear spring and damper, bilateral tyre with damping."""
    zb, zw, vb, vw = x[0], x[1], x[2], x[3]
    fs = p[0] * (zb - zw) + p[1] * (vb - vw)
    ft = p[2] * (zw - r[0]) + p[3] * (vw - r[1])
    out[0], out[1] = vb, vw
    out[2] = (p[4] - fs) / p[6]
    out[3] = (p[5] + fs - ft) / p[7]


def _hand_rk4_factory(rhs):
    @njit(cache=True, error_model="numpy")
    def rk4(x0, dt, n_steps, R, RD, p, X):
        x = x0.copy()
        nx = x.size
        k1 = np.empty(nx)
        k2 = np.empty(nx)
        k3 = np.empty(nx)
        k4 = np.empty(nx)
        xt = np.empty(nx)
        r = np.empty(2 * R.shape[1])
        X[0] = x
        for k in range(n_steps):
            i = 2 * k
            for j in range(R.shape[1]):  # road and its rate of the three nodes
                r[j], r[R.shape[1] + j] = R[i, j], RD[i, j]
            rhs(x, r, p, k1)
            for j in range(R.shape[1]):
                r[j], r[R.shape[1] + j] = R[i + 1, j], RD[i + 1, j]
            for j in range(nx):
                xt[j] = x[j] + 0.5 * dt * k1[j]
            rhs(xt, r, p, k2)
            for j in range(nx):
                xt[j] = x[j] + 0.5 * dt * k2[j]
            rhs(xt, r, p, k3)
            for j in range(R.shape[1]):
                r[j], r[R.shape[1] + j] = R[i + 2, j], RD[i + 2, j]
            for j in range(nx):
                xt[j] = x[j] + dt * k3[j]
            rhs(xt, r, p, k4)
            for j in range(nx):
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
            X[k + 1] = x
        return X

    return rk4


_hand_half_rk4 = _hand_rk4_factory(_half_car_rhs)
_hand_quarter_rk4 = _hand_rk4_factory(_quarter_car_rhs)


def _half_car_parameters(system):
    car = system.model
    rows = {e: system.params[i] for i, e in enumerate(system.element_names)}
    bw = [np.r_[r[:6], r[7:9]] for r in (rows["front_suspension"], rows["rear_suspension"])]
    return np.r_[
        car.get("body.a"), car.get("body.b"), system.mass, system.gravity_force, bw[0], bw[1],
        rows["front_tyre"][0], rows["rear_tyre"][0],
    ]  # fmt: skip


def _quarter_car_parameters(system):
    rows = {e: system.params[i] for i, e in enumerate(system.element_names)}
    return np.r_[rows["suspension"][1], rows["suspension_damper"][0], rows["tyre"][0],
                 rows["tyre"][2], system.gravity_force, system.mass]  # fmt: skip


CASES = {
    "half car": (HALF, _hand_half_rk4, _half_car_parameters, "body_acc_front"),
    "quarter car": (QUARTER, _hand_quarter_rk4, _quarter_car_parameters, "body_acc"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_generated_kernel_vs_hand_written_numba_rk4(benchmark, case):
    model, hand, params, output = CASES[case]
    system = rl.assemble(model, speed=SPEED)
    R, RD = _road(system)
    gen = _generated(system, R, RD, output)
    X = np.empty((N_STEPS + 1, system.n_x))
    p = params(system)
    x0 = system.initial_state()

    def run_hand():
        return hand(x0, DT, N_STEPS, R, RD, p, X)

    np.testing.assert_allclose(gen(), run_hand(), rtol=1e-12, atol=1e-12)  # the same numbers
    benchmark.pedantic(gen, rounds=15, iterations=1, warmup_rounds=2)
    t = interleaved({"generated": gen, "hand": run_hand}, rounds=25)
    t_gen, t_hand = t["generated"], t["hand"]
    benchmark.extra_info.update(
        {
            "t_generated_min_s": t_gen[0],
            "t_generated_median_s": t_gen[1],
            "t_hand_min_s": t_hand[0],
            "t_hand_median_s": t_hand[1],
            "generated_over_hand_min": t_gen[0] / t_hand[0],
            "generated_over_hand_median": t_gen[1] / t_hand[1],
        }
    )
    print(
        f"\n{case}: generated RK4 {1e3 * t_gen[0]:.2f} ms (median {1e3 * t_gen[1]:.2f}), "
        f"hand-written numba {1e3 * t_hand[0]:.2f} ms (median {1e3 * t_hand[1]:.2f}): "
        f"{t_gen[0] / t_hand[0]:.2f}x min, {t_gen[1] / t_hand[1]:.2f}x median (target <= 1.1x)"
    )


@pytest.mark.parametrize("case", list(CASES))
def test_simulate_call_vs_kernel_and_vs_solve_ivp(benchmark, case):
    model = CASES[case][0]
    system = rl.assemble(model, speed=SPEED)
    R, RD = _road(system)
    x0 = system.initial_state()

    def kernel_alone():  # the compiled primitive on precomputed road samples, all outputs
        return system.kernel.rk4(x0, DT, N_STEPS, R, RD)

    start = float(PROFILE.x[0] + system.offsets.max())
    road = profile_road(PROFILE, system, DURATION, 0.5 * DT, speed=SPEED, start=start)

    def kernel_on_profile():  # the primitive the call runs: the road read inside the kernel
        return system.kernel.rk4_profile(x0, DT, N_STEPS, road)

    def call():
        return rl.simulate(model, PROFILE, speed=SPEED, duration=DURATION, dt=DT)

    benchmark.pedantic(call, rounds=9, iterations=1, warmup_rounds=2)
    t = interleaved({"call": call, "kernel": kernel_alone, "profile": kernel_on_profile},
                    rounds=25)  # fmt: skip
    t_call, t_kernel, t_profile = t["call"], t["kernel"], t["profile"]
    t0 = time.perf_counter()
    ref = rl.simulate(model, PROFILE, speed=SPEED, duration=DURATION, dt=DT,
                      integrator=rl.ScipyIVP("RK45", rtol=1e-6, atol=1e-9))  # fmt: skip
    t_ivp = time.perf_counter() - t0
    sim = call()
    o = sim.outputs[0]
    rel = abs(np.std(sim[o][5000:]) / np.std(ref[o][5000:]) - 1)
    benchmark.extra_info.update(
        {
            "t_call_min_s": t_call[0],
            "t_call_median_s": t_call[1],
            "t_kernel_min_s": t_kernel[0],
            "t_kernel_median_s": t_kernel[1],
            "call_over_kernel_min": t_call[0] / t_kernel[0],
            "call_over_kernel_median": t_call[1] / t_kernel[1],
            "t_kernel_on_profile_min_s": t_profile[0],
            "call_over_kernel_on_profile_min": t_call[0] / t_profile[0],
            "t_solve_ivp_rk45_s": t_ivp,
            "speedup_call_vs_rk45": t_ivp / t_call[0],
            "rms_rel_diff_vs_rk45": rel,
        }
    )
    print(
        f"\n{case}: rl.simulate {1e3 * t_call[0]:.2f} ms (median {1e3 * t_call[1]:.2f}), kernel "
        f"alone {1e3 * t_kernel[0]:.2f} ms: {t_call[0] / t_kernel[0]:.2f}x (target <= 1.25x; "
        f"{t_call[0] / t_profile[0]:.2f}x the kernel reading the profile as the call does); "
        f"solve_ivp RK45 {t_ivp:.2f} s: {t_ivp / t_call[0]:.0f}x (target >= 1000x); "
        f"rms difference {rel:.1e}"
    )


def test_dopri5_vs_solve_ivp_rk45_equal_tolerance(benchmark):
    kw = dict(speed=SPEED, duration=DURATION, dt=DT)

    def dopri():
        return rl.simulate(HALF, PROFILE, integrator=rl.Dopri5(rtol=1e-6, atol=1e-9), **kw)

    benchmark.pedantic(dopri, rounds=3, iterations=1, warmup_rounds=1)
    t_dop = benchmark.stats.stats.min
    t0 = time.perf_counter()
    ref = rl.simulate(HALF, PROFILE, integrator=rl.ScipyIVP("RK45", rtol=1e-6, atol=1e-9), **kw)
    t_ivp = time.perf_counter() - t0
    benchmark.extra_info.update(
        {"t_dopri5_s": t_dop, "t_solve_ivp_rk45_s": t_ivp, "speedup_vs_rk45": t_ivp / t_dop,
         "rk45_rhs_evaluations": ref.stats["rhs_evaluations"]}  # fmt: skip
    )
    print(f"\ndopri5 {1e3 * t_dop:.1f} ms, RK45 {t_ivp:.1f} s: {t_ivp / t_dop:.0f}x (>= 200x)")


COMPILE = """
import time
t0 = time.perf_counter()
import numpy as np, ridelab as rl
from ridelab.model import LinearSpringDamper, PointMass, RoadInput, Tyre, VehicleModel, at, road
from ridelab.model.builders import quarter_car_outputs
t_import = time.perf_counter() - t0
m = VehicleModel(
    name="bench",
    bodies=(PointMass(name="body", mass=300.0), PointMass(name="wheel", mass=35.0)),
    elements=(
        LinearSpringDamper(name="suspension", top=at("body"), bottom=at("wheel"), k=2e4, c=1e3),
        Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=2e5, c=50.0, lift_off=True),
    ),
    road_inputs=(RoadInput("road"),),
    outputs=quarter_car_outputs(),
)
bump = rl.road.bump(0.02, start=0.1, duration=0.1)
import numba
numba.njit(lambda x: x + 1)(1)  # numba's own start-up (its typing registries), once a process
import ridelab.timedomain  # ridelab's lazily imported modules (compiled from source where
                           # PYTHONDONTWRITEBYTECODE is set), once a process: not the kernel
system = rl.assemble(m, speed=10.0)
system.highest_rate()
t1 = time.perf_counter()
rl.simulate(m, bump, speed=10.0, duration=0.1, dt=1e-3)
print(t_import, time.perf_counter() - t1)
"""


def test_cold_compile_and_cache_load(benchmark):
    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "RIDELAB_CACHE_DIR": tmp}

        def run():
            out = subprocess.run([sys.executable, "-c", textwrap.dedent(COMPILE)], env=env,
                                 capture_output=True, text=True, check=True)  # fmt: skip
            return [float(v) for v in out.stdout.split()]

        t_cold = run()[1]
        warm = [run()[1] for _ in range(3)]
        benchmark.pedantic(lambda: None, rounds=1, iterations=1)
    benchmark.extra_info.update({"t_cold_compile_s": t_cold, "t_cache_load_s": min(warm)})
    print(
        f"\nnew structure: first simulate call {t_cold:.2f} s cold (target <= 2 s), "
        f"{1e3 * min(warm):.0f} ms from the cache in a new process (target <= 50 ms)"
    )
