"""rl.optimize against a closed-form optimum and brute-force grids of the same problems.

Known optimum: the linear quarter car (no tyre damping) under white road velocity has
``σ²(z̈s) = g0/(4 ms²)·((ms + mu) ks²/cs + kt cs)`` and ``σ²(sws) = g0 (ms + mu)/(4 cs)``
(:func:`tests.optimization.test_sensitivity.quarter_car_white_velocity`), so the comfort-optimal
damping is ``cs* = ks·sqrt((ms + mu)/kt)`` and, with ``σ(sws) <= s_max`` active, the smallest
admissible damping ``cs_min = g0 (ms + mu)/(4 s_max²)``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError, UnknownOutputError, UnknownParameterError
from ridelab.spectral import filtered_iso8608

SPEED = 20.0
GD = 2.56e-4
G0 = 4 * np.pi**2 * GD * 0.1**2 * SPEED  # one-sided PSD of the road velocity, m²/s² per Hz
WHITE = filtered_iso8608(GD, n_cut=1e-7)  # road velocity white to 1e-10
ROUGH = filtered_iso8608(GD, n_cut=0.01)
DAMPER = "suspension_damper.c1"
BOUNDS = {DAMPER: (200.0, 5000.0)}


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})


def _masses(car):
    return (car.get("body.mass") + car.get("wheel.mass"), car.get("suspension.k1"),
            car.get("tyre.k"))  # fmt: skip


def test_unconstrained_comfort_optimum_closed_form(car, agreement):
    m, ks, kt = _masses(car)
    c_star = ks * np.sqrt(m / kt)
    opt = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc", parameters=[DAMPER],
                      bounds=BOUNDS)  # fmt: skip
    assert opt.status == "converged", opt.message
    err = abs(opt.parameters[DAMPER] / c_star - 1)
    # achieved 2e-7: the minimum is flat (the objective's error is quadratic in the damping's)
    assert err <= 2e-6
    assert abs(opt.objective_gradient[DAMPER]) * c_star / opt.objective <= 1e-5
    agreement("optimize: comfort-optimal damping, white road velocity", err, 2e-6,
              "closed form cs* = ks sqrt((ms+mu)/kt)")  # fmt: skip


def test_working_space_constraint_closed_form_and_grid(car, agreement):
    m, ks, kt = _masses(car)
    c_star = ks * np.sqrt(m / kt)
    s_max = 0.8 * np.sqrt(G0 * m / (4 * c_star))  # active: tighter than at cs*
    c_min = G0 * m / (4 * s_max**2)
    opt = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc",
                      constraints={"sws": ("<=", s_max)}, parameters=[DAMPER],
                      bounds=BOUNDS)  # fmt: skip
    assert opt.status == "converged", opt.message
    c_opt = opt.parameters[DAMPER]
    assert c_opt == pytest.approx(c_min, rel=1e-8)  # achieved 1.4e-11 (active constraint)
    assert opt.constraints["sws"] == pytest.approx(s_max, rel=1e-8)
    assert opt.violations["sws"] <= 1e-6 * s_max
    # brute force: rl.random_response on a grid of the same problem
    grid = np.linspace(300.0, 3000.0, 271)  # 10 N·s/m spacing
    acc, sws = [], []
    for c in grid:
        r = rl.random_response(car.replace({DAMPER: c}), WHITE, speed=SPEED, f=[0.0, 1.0],
                               outputs=["body_acc", "sws"], method="lyapunov")  # fmt: skip
        acc.append(r.rms["body_acc"])
        sws.append(r.rms["sws"])
    feasible = np.asarray(sws) <= s_max
    best = grid[feasible][np.argmin(np.asarray(acc)[feasible])]
    assert abs(best - c_opt) <= grid[1] - grid[0]
    assert opt.objective <= np.min(np.asarray(acc)[feasible]) * (1 + 1e-12)
    # the reported metrics are those of rl.random_response at the optimum
    r = rl.random_response(opt.model, WHITE, speed=SPEED, f=[0.0, 1.0],
                           outputs=["body_acc", "sws"], method="lyapunov")  # fmt: skip
    assert opt.objective == pytest.approx(r.rms["body_acc"], rel=1e-10)  # achieved 2e-12
    agreement("optimize: damping with sws <= s_max vs closed form", abs(c_opt / c_min - 1),
              1e-8, "closed form cs = g0 (ms+mu)/(4 s_max^2)")  # fmt: skip


def test_weighted_two_parameters_against_grid(car):
    """Wk-weighted comfort over damping and spring rate with an SWS constraint (PEM on a
    band-limited ISO road) against a brute-force grid of the same problem."""
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    f = np.linspace(0.0, 40.0, 600)
    kb = (8000.0, 30000.0)
    bounds = {DAMPER: (400.0, 3000.0), "suspension.k1": kb}
    s_max = 0.011
    opt = rl.optimize(car, road, speed=SPEED, objective="weighted:body_acc",
                      constraints={"sws": ("<=", s_max)}, parameters=list(bounds),
                      bounds=bounds, analysis="pem", f=f)  # fmt: skip
    assert opt.status == "converged", opt.message
    cs = np.linspace(400.0, 3000.0, 27)  # 100 N·s/m
    ks = np.linspace(*kb, 23)  # 1000 N/m
    best, best_val = None, np.inf
    for c in cs:
        for k in ks:
            r = rl.random_response(car.replace({DAMPER: c, "suspension.k1": k}), road,
                                   speed=SPEED, f=f, outputs=["body_acc", "sws"])  # fmt: skip
            if r.rms["sws"] <= s_max and r.weighted_rms["body_acc"] < best_val:
                best, best_val = (c, k), r.weighted_rms["body_acc"]
    assert best is not None
    assert abs(opt.parameters[DAMPER] - best[0]) <= cs[1] - cs[0]
    assert abs(opt.parameters["suspension.k1"] - best[1]) <= ks[1] - ks[0]
    assert opt.objective <= best_val * (1 + 1e-9)
    r = rl.random_response(opt.model, road, speed=SPEED, f=f, outputs=["body_acc", "sws"])
    assert opt.objective == pytest.approx(r.weighted_rms["body_acc"], rel=1e-12)


def test_infeasible_constraint_is_reported(car):
    opt = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc",
                      constraints={"sws": ("<=", 1e-3)}, parameters=[DAMPER],
                      bounds=BOUNDS)  # fmt: skip
    assert opt.status == "infeasible"
    assert not opt.success
    assert "sws" in opt.message and "violated" in opt.message
    # the least violation is at the stiffest damper: σ(sws) = sqrt(g0 (ms+mu)/(4 c))
    m, _, _ = _masses(car)
    least = np.sqrt(G0 * m / (4 * BOUNDS[DAMPER][1]))
    assert opt.violations["sws"] == pytest.approx(least - 1e-3, rel=1e-6)


def test_history_and_protocol(car):
    import matplotlib.pyplot as plt

    opt = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc",
                      constraints={"sws": ("<=", 0.015)}, parameters=[DAMPER, "suspension.k1"],
                      bounds={DAMPER: (300.0, 4000.0), "suspension.k1": (8000.0, 30000.0)},
                      start={DAMPER: 2000.0})  # fmt: skip
    assert opt.n_evaluations == len(opt.history) >= 2
    assert opt.history[0][DAMPER] == 2000.0
    assert opt.start[DAMPER] == 2000.0
    last = opt.history[-1]
    assert last["body_acc"] == opt.objective
    assert set(opt.constraint_gradients["sws"]) == {DAMPER, "suspension.k1"}
    df = opt.to_dataframe()
    assert "body_acc [m/s^2]" in df.columns and "suspension_damper.c1 [N*s/m]" in df.columns
    assert len(df) == opt.n_evaluations
    json.dumps(opt.summary())
    fig = opt.plot()
    assert len([a for a in fig.axes if a.get_visible()]) == 2
    plt.close(fig)


def test_max_iterations(car):
    opt = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc", parameters=[DAMPER],
                      bounds=BOUNDS, start={DAMPER: 4000.0}, maxiter=1)  # fmt: skip
    assert opt.status == "max-iterations", opt.message


def test_bad_input(car):
    kw = dict(speed=SPEED, objective="body_acc", parameters=[DAMPER], bounds=BOUNDS)
    with pytest.raises(ParameterError, match="excludes the start"):
        rl.optimize(car, WHITE, **{**kw, "bounds": {DAMPER: (2000.0, 3000.0)}})
    with pytest.raises(ParameterError, match="lo < hi"):
        rl.optimize(car, WHITE, **{**kw, "bounds": {DAMPER: (3000.0, 2000.0)}})
    with pytest.raises(ParameterError, match="bounds"):
        rl.optimize(car, WHITE, **{**kw, "bounds": {"suspension.k1": (1.0, 2.0)}})
    with pytest.raises(UnknownOutputError, match="body_jerk"):
        rl.optimize(car, WHITE, **{**kw, "objective": "body_jerk"})
    with pytest.raises(UnknownParameterError, match="suspension.k7"):
        rl.optimize(car, WHITE, **{**kw, "parameters": ["suspension.k7"]})
    with pytest.raises(ParameterError, match="m/s² acceleration"):
        rl.optimize(car, WHITE, **{**kw, "objective": "weighted:sws"}, f=[0.0, 10.0])
    with pytest.raises(ParameterError, match="frequency grid"):
        rl.optimize(car, WHITE, **{**kw, "objective": "weighted:body_acc"})
    with pytest.raises(ParameterError, match="constraints"):
        rl.optimize(car, WHITE, **kw, constraints={"sws": ("<", 0.01)})
    with pytest.raises(ParameterError, match="takes no constraints"):
        rl.optimize(car, WHITE, **kw, constraints={"sws": ("<=", 0.01)}, method="L-BFGS-B")
    with pytest.raises(ParameterError, match="method"):
        rl.optimize(car, WHITE, **kw, method="Nelder-Mead")


def test_dynamic_tyre_load_ratio_metric(car):
    """``ratio:dtl`` = RMS(dtl)/static load: value and gradient (the static load moves with the
    masses) against rl.random_response's dtl_ratio and its central differences."""
    pars = [DAMPER, "body.mass", "tyre.k"]
    bounds = {DAMPER: (300.0, 4000.0), "body.mass": (150.0, 300.0), "tyre.k": (8e4, 2e5)}
    start = {p: car.get(p) for p in pars}
    opt = rl.optimize(car, ROUGH, speed=SPEED, objective="body_acc",
                      constraints={"ratio:dtl": ("<=", 0.3)}, parameters=pars, bounds=bounds,
                      maxiter=1)  # fmt: skip
    first = opt.history[0]
    assert first["body.mass"] == start["body.mass"]

    def ratio(model):
        r = rl.random_response(model, ROUGH, speed=SPEED, f=[0.0, 1.0], outputs=["dtl"],
                               method="lyapunov")  # fmt: skip
        return r.dtl_ratio["dtl"]

    at = car.replace(dict(opt.parameters))
    assert opt.constraints["ratio:dtl"] == pytest.approx(ratio(at), rel=1e-12)
    assert opt.units["ratio:dtl"] == "-"
    for p in pars:
        v = at.get(p)
        h = 1e-4 * v
        fd = (ratio(at.replace({p: v + h})) - ratio(at.replace({p: v - h}))) / (2 * h)
        got = opt.constraint_gradients["ratio:dtl"][p]
        # achieved 8e-9 (body.mass moves the static load: without that term the error is 120 %)
        assert got == pytest.approx(fd, rel=5e-8), p
    with pytest.raises(ParameterError, match="dynamic-tyre-load"):
        rl.optimize(car, ROUGH, speed=SPEED, objective="ratio:sws", parameters=[DAMPER],
                    bounds=BOUNDS)  # fmt: skip


def test_other_scipy_methods(car):
    """trust-constr (interior point: it stops inside the feasible side, 2e-4 from the active
    bound here) and L-BFGS-B (bounds only) on the closed-form problems."""
    m, ks, kt = _masses(car)
    c_star = ks * np.sqrt(m / kt)
    s_max = 0.8 * np.sqrt(G0 * m / (4 * c_star))
    c_min = G0 * m / (4 * s_max**2)
    kw = dict(speed=SPEED, objective="body_acc", parameters=[DAMPER], bounds=BOUNDS)
    opt = rl.optimize(car, WHITE, **kw, constraints={"sws": ("<=", s_max)},
                      method="trust-constr")  # fmt: skip
    assert opt.status == "converged", opt.message
    assert opt.parameters[DAMPER] == pytest.approx(c_min, rel=1e-3)
    assert opt.parameters[DAMPER] >= c_min * (1 - 1e-9)  # feasible
    opt = rl.optimize(car, WHITE, **kw, method="L-BFGS-B")
    assert opt.status == "converged", opt.message
    assert opt.parameters[DAMPER] == pytest.approx(c_star, rel=3e-7)  # achieved 4e-8
