"""Time-domain benchmarks (issue 4). Ratios go to ``benchmark.extra_info``; no timed asserts.

- RK4 (compiled, element-table kernel) 20 s at 1 kHz on the Bouc–Wen half car against
  ``solve_ivp`` RK45 (rtol 1e-6) on the same model (python element force laws, the path a user
  would otherwise write) — target ≥ 1000×;
- compiled dopri5 against RK45 at equal tolerance — target ≥ 200×;
- Monte Carlo of 1000 realizations (compiled ``prange`` RK4) against numpy-vectorized stepping
  of the same ensemble (RK4 over arrays of realizations) — target ≥ 3×;
- the generic element-table kernel against a kernel hand-specialized to the Bouc–Wen half car
  — target ≤ 1.5×.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from numba import njit
from ridelab.simulate import _adaptive as KA
from ridelab.simulate import _kernels as K
from ridelab.simulate._system import build_arrays, output_map, sample_road

import ridelab as rl

SPEED, DURATION, DT = 20.0, 20.0, 1e-3
N_STEPS = int(round(DURATION / DT))
CAR = rl.preset("seed000-calibrated-half-car", alpha=0.7)
PROFILE = rl.road.synthesize(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=1)


def _once(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


@pytest.fixture(scope="module")
def prepared():
    arrays = build_arrays(CAR, speed=SPEED)
    t_nodes = 0.5 * DT * np.arange(2 * N_STEPS + 1)
    R, RD = sample_road(PROFILE, arrays, t_nodes, speed=SPEED, start=float(arrays.offsets.max()))
    return arrays, R, RD


def _rk4_kernel(arrays, R, RD):
    X = np.empty((N_STEPS + 1, arrays.x0.size))
    st, _ = K.rk4(arrays.x0, DT, N_STEPS, R, RD, *arrays.kernel_args(), 1e3, X)
    assert st == 0
    return X


def test_rk4_vs_solve_ivp_rk45(benchmark, prepared):
    arrays, R, RD = prepared
    _rk4_kernel(arrays, R, RD)  # compile
    X = benchmark(_rk4_kernel, arrays, R, RD)
    t_kernel = benchmark.stats.stats.median
    calls = [
        _once(lambda: rl.simulate(CAR, PROFILE, speed=SPEED, duration=DURATION, dt=DT))
        for _ in range(4)
    ][1:]  # the first call compiles the output kernel
    t_call, sim = min(calls, key=lambda c: c[0])
    t_ivp, ref = _once(
        lambda: rl.simulate(
            CAR,
            PROFILE,
            speed=SPEED,
            duration=DURATION,
            dt=DT,
            method="scipy-RK45",
            rtol=1e-6,
            atol=1e-9,
        )
    )
    a = sim.outputs["body_acc_front"][5000:]
    b = ref.outputs["body_acc_front"][5000:]
    rel = abs(np.sqrt(np.mean(a**2)) / np.sqrt(np.mean(b**2)) - 1)
    benchmark.extra_info.update(
        {
            "t_rk4_kernel_s": t_kernel,
            "t_rk4_simulate_call_s": t_call,
            "t_solve_ivp_rk45_s": t_ivp,
            "speedup_kernel_vs_rk45": t_ivp / t_kernel,
            "speedup_call_vs_rk45": t_ivp / t_call,
            "rms_body_acc_front_rel_diff": rel,
            "rk45_rhs_evaluations": ref.stats["rhs_evaluations"],
        }
    )
    print(
        f"\nRK4 kernel {1e3 * t_kernel:.1f} ms (rl.simulate call {1e3 * t_call:.0f} ms), "
        f"solve_ivp RK45 {t_ivp:.1f} s: {t_ivp / t_kernel:.0f}x kernel, "
        f"{t_ivp / t_call:.0f}x end to end (target >= 1000x)"
    )
    assert np.all(np.isfinite(X))


def _dopri(arrays, R, RD, rtol, atol):
    X = np.empty((N_STEPS + 1, arrays.x0.size))
    st = np.zeros(3, dtype=np.int64)
    s, _ = KA.dopri5(
        arrays.x0,
        0.5 * DT,
        2 * N_STEPS + 1,
        2,
        R,
        RD,
        *arrays.kernel_args(),
        1e3,
        rtol,
        atol,
        10**8,
        X,
        st,
    )
    assert s == 0
    return X, st


def test_dopri5_vs_solve_ivp_rk45_equal_tolerance(benchmark, prepared):
    arrays, R, RD = prepared
    rtol, atol = 1e-6, 1e-9
    _dopri(arrays, R, RD, rtol, atol)
    _, st = benchmark(_dopri, arrays, R, RD, rtol, atol)
    t_dop = benchmark.stats.stats.median
    t_ivp, ref = _once(
        lambda: rl.simulate(
            CAR,
            PROFILE,
            speed=SPEED,
            duration=DURATION,
            dt=DT,
            method="scipy-RK45",
            rtol=rtol,
            atol=atol,
        )
    )
    benchmark.extra_info.update(
        {
            "t_dopri5_kernel_s": t_dop,
            "t_solve_ivp_rk45_s": t_ivp,
            "speedup_vs_rk45": t_ivp / t_dop,
            "dopri5_rhs_evaluations": int(st[2]),
            "rk45_rhs_evaluations": ref.stats["rhs_evaluations"],
        }
    )
    print(
        f"\ndopri5 {1e3 * t_dop:.1f} ms, RK45 {t_ivp:.1f} s at rtol {rtol}: "
        f"{t_ivp / t_dop:.0f}x (target >= 200x)"
    )


# ------------------------------------------------------------------------- Monte Carlo ensemble
MC_N, MC_DURATION = 1000, 5.0
MC_STEPS = int(round(MC_DURATION / DT))
MC_OUTPUTS = ["body_acc_front", "body_acc_rear", "sws_front", "dtl_front"]


def _mc_roads(arrays, n):
    road = rl.road.iso8608("C")
    kids = np.random.SeedSequence(1).spawn(n)
    t_nodes = 0.5 * DT * np.arange(2 * MC_STEPS + 1)
    start = float(arrays.offsets.max())
    R = np.empty((n, t_nodes.size, 2))
    RD = np.empty_like(R)
    from scipy.fft import next_fast_len

    length = next_fast_len(int((start + SPEED * MC_DURATION + 2.0) / 0.01), real=True) * 0.01
    for i in range(n):
        prof = rl.road.synthesize(road, length, 0.01, seed=kids[i])
        R[i], RD[i] = sample_road(prof, arrays, t_nodes, speed=SPEED, start=start)
    return R, RD


def _mc_compiled(arrays, R, RD, S, y0):
    n = R.shape[0]
    Y = np.empty((n, MC_STEPS + 1, S.shape[0]))
    status = np.zeros(n, dtype=np.int64)
    failed = np.zeros(n, dtype=np.int64)
    K.mc_rk4(
        arrays.x0,
        DT,
        MC_STEPS,
        0,
        R,
        RD,
        *arrays.kernel_args(),
        arrays.fs,
        S,
        y0,
        1e3,
        Y,
        status,
        failed,
    )
    return np.sqrt(np.mean(Y[:, 1000:] ** 2, axis=1))


def _numpy_forces(arrays, X, r, rd):
    """Vectorized over realizations: element forces and state rates (codes 4 and 5 here)."""
    n = arrays.n_dof
    q, qd, z = X[:, :n], X[:, n : 2 * n], X[:, 2 * n :]
    d = q @ arrays.G.T + r @ arrays.H.T
    v = qd @ arrays.G.T + rd @ arrays.H.T
    f = np.empty_like(d)
    zd = np.empty_like(z)
    for e, code in enumerate(arrays.code):
        p = arrays.P[e]
        if code == 4:
            fe = p[0] * d[:, e] + p[1] * d[:, e] ** 3 + p[2] * v[:, e]
            if p[3]:
                fe = np.where(d[:, e] < 0, np.minimum(fe, 0.0), 0.0)
        elif code == 5:
            o = arrays.soff[e]
            u = z[:, o]
            zd[:, o] = p[3] * v[:, e] - p[4] * np.abs(v[:, e]) * u - p[5] * v[:, e] * np.abs(u)
            fe = p[8] + p[2] * p[0] * (d[:, e] - p[7]) + (1 - p[2]) * p[0] * u + p[1] * v[:, e]
        else:  # pragma: no cover - not in this model
            raise NotImplementedError(code)
        f[:, e] = fe
    acc = (arrays.W - f @ arrays.G) / arrays.mass
    return np.concatenate([qd, acc, zd], axis=1), f, acc


def _mc_numpy(arrays, R, RD, S, y0):
    """What a user would otherwise write: RK4 stepping arrays of all realizations at once."""
    nr = R.shape[0]
    n = arrays.n_dof
    X = np.tile(arrays.x0, (nr, 1))
    ms = np.zeros((nr, S.shape[0]))
    for k in range(MC_STEPS + 1):
        i = 2 * k
        k1, f, acc = _numpy_forces(arrays, X, R[:, i], RD[:, i])
        if k >= 1000:
            sig = np.concatenate(
                [X[:, :n] - arrays.qs, X[:, n : 2 * n], acc, f - arrays.fs, R[:, i], RD[:, i]],
                axis=1,
            )
            y = sig @ S.T + y0
            ms += y * y
        if k == MC_STEPS:
            break
        k2 = _numpy_forces(arrays, X + 0.5 * DT * k1, R[:, i + 1], RD[:, i + 1])[0]
        k3 = _numpy_forces(arrays, X + 0.5 * DT * k2, R[:, i + 1], RD[:, i + 1])[0]
        k4 = _numpy_forces(arrays, X + DT * k3, R[:, i + 2], RD[:, i + 2])[0]
        X = X + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.sqrt(ms / (MC_STEPS + 1 - 1000))


def test_monte_carlo_vs_numpy_vectorized(benchmark):
    arrays = build_arrays(CAR, speed=SPEED)
    S, y0, _ = output_map(CAR, arrays, MC_OUTPUTS)
    t_roads, (R, RD) = _once(lambda: _mc_roads(arrays, MC_N))
    _mc_compiled(arrays, R[:2], RD[:2], S, y0)  # compile
    rms_c = benchmark.pedantic(_mc_compiled, args=(arrays, R, RD, S, y0), rounds=3, iterations=1)
    t_c = benchmark.stats.stats.median
    t_np, rms_np = _once(lambda: _mc_numpy(arrays, R, RD, S, y0))
    t_api, _ = _once(
        lambda: rl.monte_carlo(
            CAR,
            rl.road.iso8608("C"),
            speed=SPEED,
            n=MC_N,
            duration=MC_DURATION,
            dt=DT,
            seed=1,
            outputs=MC_OUTPUTS,
        )
    )
    np.testing.assert_allclose(rms_c, rms_np, rtol=1e-8)
    import numba

    benchmark.extra_info.update(
        {
            "n_realizations": MC_N,
            "duration_s": MC_DURATION,
            "threads": numba.get_num_threads(),
            "t_compiled_prange_s": t_c,
            "t_numpy_vectorized_s": t_np,
            "t_road_generation_s": t_roads,
            "t_monte_carlo_call_s": t_api,
            "speedup_vs_numpy": t_np / t_c,
            "speedup_vs_numpy_with_roads": (t_np + t_roads) / (t_c + t_roads),
        }
    )
    print(
        f"\nMC {MC_N} x {MC_DURATION:g} s: compiled {t_c:.2f} s, numpy-vectorized {t_np:.1f} s "
        f"({t_np / t_c:.1f}x; with road generation {t_roads:.1f} s each: "
        f"{(t_np + t_roads) / (t_c + t_roads):.1f}x); rl.monte_carlo {t_api:.1f} s "
        f"({(t_np + t_roads) / t_api:.1f}x end to end; target >= 3x)"
    )


# ------------------------------------------------------------ hand-specialized Bouc–Wen half car
@njit(cache=True, error_model="numpy")
def _special_rhs(x, r, P, qs, mass, W, out):
    """The Bouc–Wen half car written out by hand: DOFs z, θ, zf, zr; states uf, ur."""
    z, th, zf, zr = x[0], x[1], x[2], x[3]
    vz, vth, vf, vr = x[4], x[5], x[6], x[7]
    uf, ur = x[8], x[9]
    a, b = P[4, 0], P[4, 1]
    # front / rear suspension deflections (body point minus wheel)
    df = z - a * th - zf
    dr = z + b * th - zr
    vdf = vz - a * vth - vf
    vdr = vz + b * vth - vr
    p = P[0]
    ff = p[8] + p[2] * p[0] * (df - p[7]) + (1 - p[2]) * p[0] * uf + p[1] * vdf
    out[8] = p[3] * vdf - p[4] * abs(vdf) * uf - p[5] * vdf * abs(uf)
    p = P[1]
    fr = p[8] + p[2] * p[0] * (dr - p[7]) + (1 - p[2]) * p[0] * ur + p[1] * vdr
    out[9] = p[3] * vdr - p[4] * abs(vdr) * ur - p[5] * vdr * abs(ur)
    p = P[2]
    dtf = zf - r[0]
    ftf = p[0] * dtf + p[2] * vf
    ftf = (ftf if ftf < 0 else 0.0) if dtf < 0 else 0.0
    p = P[3]
    dtr = zr - r[1]
    ftr = p[0] * dtr + p[2] * vr
    ftr = (ftr if ftr < 0 else 0.0) if dtr < 0 else 0.0
    out[0], out[1], out[2], out[3] = vz, vth, vf, vr
    out[4] = (W[0] - ff - fr) / mass[0]
    out[5] = (W[1] + a * ff - b * fr) / mass[1]
    out[6] = (W[2] + ff - ftf) / mass[2]
    out[7] = (W[3] + fr - ftr) / mass[3]


@njit(cache=True, error_model="numpy")
def _special_rk4(x0, dt, n_steps, R, P, qs, mass, W, X):
    x = x0.copy()
    nx = x.size
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xt = np.empty(nx)
    X[0] = x
    for k in range(n_steps):
        i = 2 * k
        _special_rhs(x, R[i], P, qs, mass, W, k1)
        for j in range(nx):
            xt[j] = x[j] + 0.5 * dt * k1[j]
        _special_rhs(xt, R[i + 1], P, qs, mass, W, k2)
        for j in range(nx):
            xt[j] = x[j] + 0.5 * dt * k2[j]
        _special_rhs(xt, R[i + 1], P, qs, mass, W, k3)
        for j in range(nx):
            xt[j] = x[j] + dt * k3[j]
        _special_rhs(xt, R[i + 2], P, qs, mass, W, k4)
        for j in range(nx):
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        X[k + 1] = x
    return X


def test_generic_kernel_vs_hand_specialized(benchmark, prepared):
    arrays, R, RD = prepared
    P = np.zeros((5, arrays.P.shape[1]))
    P[:4] = arrays.P
    P[4, 0], P[4, 1] = CAR.get("body.a"), CAR.get("body.b")
    X = np.empty((N_STEPS + 1, arrays.x0.size))
    args = (arrays.x0, DT, N_STEPS, R, P, arrays.qs, arrays.mass, arrays.W, X)
    _special_rk4(*args)
    Xs = benchmark(_special_rk4, *args).copy()
    t_special = benchmark.stats.stats.median
    Xg = _rk4_kernel(arrays, R, RD)
    times = []
    for _ in range(7):
        t, _ = _once(lambda: _rk4_kernel(arrays, R, RD))
        times.append(t)
    t_generic = float(np.median(times))
    np.testing.assert_allclose(Xg, Xs, rtol=1e-9, atol=1e-12)
    benchmark.extra_info.update(
        {
            "t_specialized_s": t_special,
            "t_generic_s": t_generic,
            "generic_over_specialized": t_generic / t_special,
        }
    )
    print(
        f"\ngeneric element-table RK4 {1e3 * t_generic:.2f} ms, hand-specialized "
        f"{1e3 * t_special:.2f} ms: {t_generic / t_special:.2f}x (target <= 1.5x)"
    )
