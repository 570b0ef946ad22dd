"""Adjoint gradients against finite differences: the cost of a gradient in 10 parameters.

Ratios are printed and stored in ``benchmark.extra_info``; no timed asserts.

A user without :func:`ridelab.sensitivity` differentiates ``rl.random_response`` by central
differences: 2 metric evaluations per parameter, 20 for 10 parameters. The adjoint gradient
costs one metric evaluation plus one adjoint solve per output and a few matrix sums per
parameter — target ≤ 3× one metric evaluation for 10 parameters (against ≥ 20× for central
differences).

Every call is at a new design point (the damping moved by a relative 1e-9 per call), so the
model's assembly and static equilibrium are not cached, as in a finite-difference loop or an
optimizer's iterations. The half car of seed 000 (Padé cascade of the wheelbase delay: 53
augmented states on the Lyapunov route).

1. Lyapunov route: ``rl.sensitivity`` (one output, and three outputs) against one
   ``rl.random_response(..., method="lyapunov")`` and against the 20-evaluation central
   difference;
2. PEM route on 2000 frequencies: the gradient of the RMS and of the Wk-weighted RMS against
   one ``rl.random_response`` (PEM).
3. ``rl.optimize`` of the seed 000 half car's four suspension parameters (front and rear
   stiffness and damping; RMS body acceleration at the centre of gravity, both suspension
   working spaces at most 80 % of the stock car's) against a 5-level grid of them (625
   ``rl.random_response`` evaluations) — target ≥ 10× fewer metric evaluations; the optimum
   must be at least as good as the grid's best feasible point.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

import ridelab as rl
from _timing import interleaved

SPEED = 20.0
ROAD = rl.spectral.filtered_iso8608(5.07e-4, n_cut=0.01)
F = np.linspace(0.0, 60.0, 2000)
PARAMS = [
    "front_suspension.k",
    "front_suspension.c",
    "rear_suspension.k",
    "rear_suspension.c",
    "front_tyre.k",
    "rear_tyre.k",
    "body.mass",
    "body.inertia",
    "front_wheel.mass",
    "rear_wheel.mass",
]
CAR = rl.preset("seed000-calibrated-half-car")
_count = itertools.count(1)


def _fresh():
    """The car at a new design point (no cached assembly)."""
    c = CAR.get("front_suspension.c")
    return CAR.replace({"front_suspension.c": c * (1.0 + 1e-9 * next(_count))})


def _metric(outputs, method="lyapunov"):
    def run():
        return rl.random_response(_fresh(), ROAD, speed=SPEED, f=F if method == "pem" else
                                  [0.0, 1.0], outputs=outputs, method=method)  # fmt: skip

    return run


def _gradient(outputs, method="lyapunov"):
    def run():
        return rl.sensitivity(_fresh(), ROAD, speed=SPEED, outputs=outputs, parameters=PARAMS,
                              method=method, f=F if method == "pem" else None)  # fmt: skip

    return run


def _central_differences(outputs):
    def run():
        car = _fresh()
        out = {}
        for p in PARAMS:
            v = car.get(p)
            h = 1e-4 * abs(v)
            r = [
                rl.random_response(car.replace({p: v + s * h}), ROAD, speed=SPEED,
                                   f=[0.0, 1.0], outputs=outputs, method="lyapunov")
                for s in (1.0, -1.0)
            ]  # fmt: skip
            out[p] = {o: (r[0].rms[o] - r[1].rms[o]) / (2 * h) for o in outputs}
        return out

    return run


def test_lyapunov_gradient_vs_metric_and_central_differences(benchmark):
    one = ["body_acc_front"]
    three = ["body_acc_front", "sws_rear", "pitch_acc"]
    s = _gradient(one)()
    fd = _central_differences(one)()
    for p in PARAMS:  # the same gradient (to the central difference's own error)
        ref = fd[p]["body_acc_front"]
        scale = max(abs(ref), 1e-2 * s.rms["body_acc_front"] / CAR.get(p))
        assert abs(s.gradient["body_acc_front"][p] - ref) <= 1e-5 * scale, p
    t = interleaved(
        {
            "metric": _metric(one),
            "gradient_1": _gradient(one),
            "gradient_3": _gradient(three),
        },
        rounds=15,
    )
    t_fd = interleaved({"metric": _metric(one), "fd": _central_differences(one)}, rounds=3)
    metric = t["metric"][1]
    ratios = {
        "gradient_10_params_over_metric": t["gradient_1"][1] / metric,
        "gradient_10_params_3_outputs_over_metric": t["gradient_3"][1] / metric,
        "central_differences_over_metric": t_fd["fd"][1] / t_fd["metric"][1],
    }
    benchmark.extra_info.update(
        n_parameters=len(PARAMS),
        metric_s=metric,
        gradient_1_output_s=t["gradient_1"][1],
        gradient_3_outputs_s=t["gradient_3"][1],
        central_differences_s=t_fd["fd"][1],
        **ratios,
    )
    print(
        f"\nLyapunov, seed-000 half car, {len(PARAMS)} parameters: one metric evaluation "
        f"{1e3 * metric:.2f} ms; adjoint gradient {1e3 * t['gradient_1'][1]:.2f} ms "
        f"({ratios['gradient_10_params_over_metric']:.2f}x; 3 outputs "
        f"{ratios['gradient_10_params_3_outputs_over_metric']:.2f}x); central differences "
        f"{1e3 * t_fd['fd'][1]:.1f} ms ({ratios['central_differences_over_metric']:.1f}x)"
    )
    benchmark.pedantic(_gradient(one), rounds=10, iterations=1, warmup_rounds=1)


def test_pem_gradient_vs_metric(benchmark):
    outs = ["body_acc_front"]
    t = interleaved({"metric": _metric(outs, "pem"), "gradient": _gradient(outs, "pem")},
                    rounds=10)  # fmt: skip
    ratio = t["gradient"][1] / t["metric"][1]
    benchmark.extra_info.update(
        n_parameters=len(PARAMS),
        n_frequencies=F.size,
        metric_s=t["metric"][1],
        gradient_s=t["gradient"][1],
        gradient_rms_and_weighted_over_metric=ratio,
    )
    print(
        f"\nPEM, {F.size} frequencies, {len(PARAMS)} parameters: one metric evaluation "
        f"{1e3 * t['metric'][1]:.2f} ms; gradient of the RMS and of the Wk-weighted RMS "
        f"{1e3 * t['gradient'][1]:.2f} ms ({ratio:.2f}x)"
    )
    benchmark.pedantic(_gradient(outs, "pem"), rounds=5, iterations=1, warmup_rounds=1)


SUSPENSION = {
    "front_suspension.k": (8000.0, 40000.0),
    "front_suspension.c": (400.0, 5000.0),
    "rear_suspension.k": (8000.0, 40000.0),
    "rear_suspension.c": (400.0, 5000.0),
}


def test_optimize_four_suspension_parameters_vs_grid(benchmark):
    outs = ["body_acc_cg", "sws_front", "sws_rear"]
    stock = rl.random_response(CAR, ROAD, speed=SPEED, f=[0.0, 1.0], outputs=outs,
                               method="lyapunov")  # fmt: skip
    cons = {o: ("<=", 0.8 * stock.rms[o]) for o in ("sws_front", "sws_rear")}

    def run():
        return rl.optimize(CAR, ROAD, speed=SPEED, objective="body_acc_cg", constraints=cons,
                           parameters=list(SUSPENSION), bounds=SUSPENSION)  # fmt: skip

    t0 = time.perf_counter()
    opt = run()
    t_opt = time.perf_counter() - t0
    assert opt.status == "converged", opt.message
    levels = [np.linspace(lo, hi, 5) for lo, hi in SUSPENSION.values()]
    t0 = time.perf_counter()
    best = np.inf
    n_grid = 0
    for values in itertools.product(*levels):
        r = rl.random_response(CAR.replace(dict(zip(SUSPENSION, values, strict=True))), ROAD,
                               speed=SPEED, f=[0.0, 1.0], outputs=outs,
                               method="lyapunov")  # fmt: skip
        n_grid += 1
        if all(r.rms[o] <= lim for o, (_, lim) in cons.items()):
            best = min(best, r.rms["body_acc_cg"])
    t_grid = time.perf_counter() - t0
    assert opt.objective <= best * (1 + 1e-9)
    benchmark.extra_info.update(
        optimize_evaluations=opt.n_evaluations,
        grid_evaluations=n_grid,
        grid_over_optimize_evaluations=n_grid / opt.n_evaluations,
        optimize_s=t_opt,
        grid_s=t_grid,
        grid_over_optimize_time=t_grid / t_opt,
        optimum_body_acc_cg=opt.objective,
        grid_best_body_acc_cg=best,
    )
    print(
        f"\nrl.optimize, seed-000 half car, 4 suspension parameters: {opt.n_evaluations} metric "
        f"evaluations in {t_opt:.2f} s (body_acc_cg {opt.objective:.4g} m/s^2) against a "
        f"5-level grid: {n_grid} evaluations in {t_grid:.1f} s (best feasible {best:.4g} m/s^2): "
        f"{n_grid / opt.n_evaluations:.0f}x fewer evaluations, {t_grid / t_opt:.0f}x less time"
    )
    benchmark.pedantic(run, rounds=3, iterations=1, warmup_rounds=0)


def test_pareto_front_vs_brute_force_grid(benchmark):
    """4. ``rl.pareto`` (ε-constraint scan, 9 points) of the quarter car's damping and spring
    rate (RMS body acceleration against RMS working space) against the brute-force front of
    the same problem: the non-dominated subset of a 40 × 20 grid (800 ``rl.random_response``
    evaluations). Ratios of wall time and of metric evaluations; the grid front is no better
    than the scan's anywhere (its comfort at the scan's working spaces, interpolated)."""
    car = rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})
    road = rl.spectral.filtered_iso8608(2.56e-4, n_cut=0.01)
    damper, spring = "suspension_damper.c1", "suspension.k1"
    bounds = {damper: (300.0, 5000.0), spring: (8000.0, 30000.0)}

    def scan():
        return rl.pareto(car, road, speed=SPEED, objectives=("body_acc", "sws"),
                         parameters=[damper, spring], bounds=bounds, n=9)  # fmt: skip

    def grid():
        rows = []
        for c in np.linspace(*bounds[damper], 40):
            for k in np.linspace(*bounds[spring], 20):
                r = rl.random_response(car.replace({damper: c, spring: k}), road, speed=SPEED,
                                       f=[0.0, 1.0], outputs=["body_acc", "sws"],
                                       method="lyapunov")  # fmt: skip
                rows.append((r.rms["body_acc"], r.rms["sws"]))
        F = np.array(rows)
        nd = [i for i in range(len(F))
              if not np.any(np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1))]  # fmt: skip
        return F[nd]

    t0 = time.perf_counter()
    front = scan()
    t_scan = time.perf_counter() - t0
    t0 = time.perf_counter()
    gf = grid()
    t_grid = time.perf_counter() - t0
    acc, sws = np.asarray(front.values["body_acc"]), np.asarray(front.values["sws"])
    # the grid's front at the scan's working spaces (inside the grid's range)
    order = np.argsort(gf[:, 1])
    inside = (sws >= gf[order, 1][0]) & (sws <= gf[order, 1][-1])
    g_acc = np.interp(sws[inside], gf[order, 1], gf[order, 0])
    gap = float(np.max(g_acc / acc[inside] - 1.0))
    dominated = sum(bool(np.any((gf[:, 0] < a * (1 - 1e-9)) & (gf[:, 1] < s * (1 - 1e-9))))
                    for a, s in zip(acc, sws, strict=True))  # fmt: skip
    benchmark.extra_info.update(
        scan_s=t_scan, grid_s=t_grid, time_ratio=t_grid / t_scan,
        scan_evaluations=front.n_evaluations, grid_evaluations=800,
        evaluation_ratio=800 / front.n_evaluations, grid_comfort_excess=gap,
        scan_points_dominated_by_grid=dominated,
    )  # fmt: skip
    print(f"\npareto: scan {t_scan:.2f} s, {front.n_evaluations} evaluations; grid "
          f"{t_grid:.2f} s, 800 evaluations: time ratio {t_grid / t_scan:.1f}x, evaluation "
          f"ratio {800 / front.n_evaluations:.1f}x; grid front comfort excess {gap:.2e}, "
          f"scan points dominated by the grid {dominated}")  # fmt: skip
    assert front.success and dominated == 0 and gap >= -1e-9
    benchmark.pedantic(scan, rounds=2, iterations=1, warmup_rounds=0)
