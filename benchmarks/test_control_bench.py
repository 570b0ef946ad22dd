"""Control designs: a 200-point LQR trade-off and one LQR design, against the bare scipy
solves a user would otherwise call.

Ratios are printed and stored in ``benchmark.extra_info``; no timed asserts (the machine is
shared; the ratios come from interleaved rounds, :mod:`_timing`).

1. ``rl.control.tradeoff`` of 200 LQR designs on the seed-000 half car (two ideal actuators
   across the front and rear suspensions, 8 states; PEM on 2000 frequencies, every gain a
   Riccati solve) against 200 bare ``scipy.linalg.solve_continuous_lyapunov`` solves of the
   closed loops' covariance — the Lyapunov route of ``rl.random_response(method="lyapunov")``:
   the closed loop with the ISO shaping filter and the Padé cascade of the wheelbase delay
   (the closed-loop matrices formed outside the timing). Target ≤ 1.2×. Also recorded: the
   ratio against the vehicle-only 8-state solves (white road velocity ``E ṙ``) and against
   a user's loop of a ``solve_continuous_are`` and a Lyapunov solve per design (the bare
   baseline computes no gain; the trade-off computes all 200, batched).
2. ``rl.control.lqr`` on the 8-DOF full car with seat (four ideal actuators across the four
   suspensions, 16 states) against the bare ``scipy.linalg.solve_continuous_are`` on the same
   matrices. Target ≤ 1.5×; where lqr is slower the time of its parts is recorded
   (assembly, design matrices, Riccati, gain and poles). Both calls run scipy's Riccati
   solver on the threaded BLAS, whose triangular solves dominate on a loaded machine (the
   one-BLAS-thread time is recorded too).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.linalg import solve_continuous_are, solve_continuous_lyapunov

import ridelab as rl
from _timing import interleaved
from ridelab.control import Active
from ridelab.spectral.lyapunov import augmented_system
from ridelab.threads import one_blas_thread

SPEED = 20.0
ROAD = rl.road.iso8608("C")
F = np.linspace(0.05, 80.0, 2000)
N_DESIGNS = 200


def _half_car():
    car = rl.preset("seed000-calibrated-half-car")
    car = car.with_actuator("front_actuator", across="front_suspension")
    return car.with_actuator("rear_actuator", across="rear_suspension")


def _weights(n):
    q = np.geomspace(1e2, 1e6, n)
    return [{"body_acc_cg": 1.0, "pitch_acc": 1.0, "sws_front": float(v), "sws_rear": float(v),
             "dtl_front": 1e-6, "dtl_rear": 1e-6} for v in q]  # fmt: skip


def test_lqr_tradeoff_vs_bare_lyapunov(benchmark):
    car = _half_car()
    weights = _weights(N_DESIGNS)
    design = Active(weights=weights, force_weights=1e-7)

    def run():
        return rl.control.tradeoff(car, speed=SPEED, road=ROAD, f=F, designs=design)

    res = run()
    # the baseline's closed loops: the gains of rl.control.lqr, the road filter and delay of
    # the Lyapunov method (augmented_system of the open loop: the road part is the same)
    lin = rl.assemble(car, speed=SPEED).linear()
    aug = augmented_system(lin, ROAD, speed=SPEED, offsets=np.asarray(lin.assembled.offsets),
                           tracks=np.asarray(lin.assembled.tracks))  # fmt: skip
    nx = aug.n_vehicle
    Bw = lin.input_matrix()
    loops, vehicle = [], []
    for w in weights:
        c = rl.control.lqr(car, speed=SPEED, weights=w, force_weights=1e-7)
        Aa = aug.A.copy()
        Aa[:nx, :nx] -= Bw @ c.K
        # the road heights the gain reads (K_q P r) through the filter/delay outputs
        Aa[:nx, nx:] -= Bw @ c.road_gain @ aug.Us[: lin.n_inputs]
        Bq = aug.Bw @ aug.W @ aug.Bw.T
        loops.append((Aa, -Bq))
        vehicle.append((c.A - c.Bw @ c.K, -c.E @ c.E.T))
    # the Lyapunov covariance agrees with the trade-off's PEM (the approximated road)
    Ca = aug.output_matrices(*lin.output_matrices(["sws_front"]), ["sws_front"])
    c0 = rl.control.lqr(car, speed=SPEED, weights=weights[0], force_weights=1e-7)
    X = solve_continuous_lyapunov(*loops[0])
    Cs = Ca.copy()
    Dw = lin.actuator_output_matrix(["sws_front"])
    Cs[:, nx:] -= (Dw @ c0.road_gain) @ aug.Us[: lin.n_inputs]
    Cs[:, :nx] -= Dw @ c0.K
    sws = float(np.sqrt((Cs @ X @ Cs.T)[0, 0]))
    assert abs(sws / res.output_rms[0, res.outputs.index("sws_front")] - 1) < 0.05

    def bare():
        for A, Q in loops:
            solve_continuous_lyapunov(A, Q)

    def bare_vehicle():
        for A, Q in vehicle:
            solve_continuous_lyapunov(A, Q)

    from ridelab.control.tradeoff import _lqr_weights, _plant

    plant = _plant(lin, list(res.outputs))
    care_args = []
    for w in weights:
        rows, wv, rw = _lqr_weights(plant, w, 1e-7)
        Cy, Dw = plant.Cw[rows], plant.Dww[rows]
        care_args.append(
            (
                plant.A,
                plant.Bw,
                Cy.T @ (wv[:, None] * Cy),
                np.diag(rw) + Dw.T @ (wv[:, None] * Dw),
                Cy.T @ (wv[:, None] * Dw),
            )
        )

    def riccati():
        with one_blas_thread():
            for A, B, Q, R, N in care_args:
                solve_continuous_are(A, B, Q, R, s=N)

    t = interleaved({"tradeoff": run, "bare": bare, "bare_vehicle": bare_vehicle,
                     "riccati": riccati}, rounds=3, warmup=1)  # fmt: skip
    ratio = t["tradeoff"][0] / t["bare"][0]
    benchmark.extra_info.update(
        n_designs=N_DESIGNS, n_frequencies=F.size, augmented_states=int(aug.A.shape[0]),
        tradeoff_s=t["tradeoff"][0], bare_lyapunov_s=t["bare"][0],
        bare_vehicle_lyapunov_s=t["bare_vehicle"][0], scipy_riccati_s=t["riccati"][0],
        tradeoff_over_bare_lyapunov=ratio,
        tradeoff_over_bare_lyapunov_median=t["tradeoff"][1] / t["bare"][1],
        tradeoff_over_bare_vehicle_lyapunov=t["tradeoff"][0] / t["bare_vehicle"][0],
        # what a user's loop would cost: a gain and a covariance per design
        tradeoff_over_bare_riccati_plus_lyapunov=t["tradeoff"][0]
        / (t["riccati"][0] + t["bare"][0]),
    )  # fmt: skip
    print(f"\n{N_DESIGNS}-design LQR trade-off (half car, {F.size} frequencies): "
          f"{t['tradeoff'][0]:.3f} s; bare Lyapunov of the augmented closed loops "
          f"({aug.A.shape[0]} states) {t['bare'][0]:.3f} s -> {ratio:.2f}x (target <= 1.2x); "
          f"vehicle-only 8-state solves {t['bare_vehicle'][0]:.3f} s -> "
          f"{t['tradeoff'][0] / t['bare_vehicle'][0]:.1f}x; {N_DESIGNS} scipy Riccati solves "
          f"{t['riccati'][0]:.3f} s (trade-off over scipy Riccati + Lyapunov: "
          f"{t['tradeoff'][0] / (t['riccati'][0] + t['bare'][0]):.2f}x)")  # fmt: skip
    benchmark.pedantic(run, rounds=1, iterations=1)


def _full_car():
    car = rl.preset("granada-full-car-seat")
    for corner in ("fl", "fr", "rl", "rr"):
        car = car.with_actuator(f"actuator_{corner}", across=f"suspension_{corner}")
    return car


FULL_WEIGHTS = {"body_acc_cg": 1.0, "pitch_acc": 1.0, "roll_acc": 1.0, "body_acc_seat": 1.0,
                **{f"sws_{c}": 1e4 for c in ("fl", "fr", "rl", "rr")},
                **{f"dtl_{c}": 1e-6 for c in ("fl", "fr", "rl", "rr")}}  # fmt: skip


def test_lqr_full_car_vs_bare_riccati(benchmark):
    car = _full_car()

    def call():
        return rl.control.lqr(car, speed=SPEED, weights=FULL_WEIGHTS, force_weights=1e-7)

    c = call()
    assert c.K.shape == (4, 16)

    def bare():
        return solve_continuous_are(c.A, c.Bw, c.Q, c.R, s=c.N)

    def bare_one_thread():
        with one_blas_thread():
            return solve_continuous_are(c.A, c.Bw, c.Q, c.R, s=c.N)

    np.testing.assert_allclose(bare(), c.riccati, rtol=1e-10, atol=1e-10 * np.abs(c.riccati).max())

    def assembly():
        return rl.assemble(car, speed=SPEED).linear()

    t = interleaved({"lqr": call, "bare": bare, "bare_1": bare_one_thread, "assembly": assembly},
                    rounds=40)  # fmt: skip
    ratio = t["lqr"][0] / t["bare"][0]
    # where lqr's time goes: its parts, timed one by one
    lin = assembly()
    parts = {}
    t0 = time.perf_counter()
    names = list(FULL_WEIGHTS)
    lin.output_matrices(names)
    lin.actuator_output_matrix(names)
    parts["output_matrices_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    rl.control.design_matrices(lin)
    parts["design_matrices_s"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    np.linalg.eigvals(c.A - c.Bw @ c.K)
    parts["poles_s"] = time.perf_counter() - t0
    benchmark.extra_info.update(
        n_states=int(c.A.shape[0]), n_actuators=4, lqr_s=t["lqr"][0], bare_riccati_s=t["bare"][0],
        bare_riccati_one_blas_thread_s=t["bare_1"][0], assembly_s=t["assembly"][0],
        lqr_over_bare_riccati=ratio, lqr_over_bare_riccati_median=t["lqr"][1] / t["bare"][1],
        **parts,
    )  # fmt: skip
    print(f"\nlqr, full car (16 states, 4 actuators): {1e3 * t['lqr'][0]:.2f} ms; bare "
          f"solve_continuous_are {1e3 * t['bare'][0]:.2f} ms -> {ratio:.2f}x (target <= 1.5x; "
          f"medians {t['lqr'][1] / t['bare'][1]:.2f}x); "
          f"of lqr: assembly + linear {1e3 * t['assembly'][0]:.2f} ms, output matrices "
          f"{1e3 * parts['output_matrices_s']:.2f} ms, design matrices "
          f"{1e3 * parts['design_matrices_s']:.2f} ms, poles {1e3 * parts['poles_s']:.2f} ms; "
          f"the Riccati solve on one BLAS thread {1e3 * t['bare_1'][0]:.2f} ms")  # fmt: skip
    benchmark.pedantic(call, rounds=5, iterations=1)
