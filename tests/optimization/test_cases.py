"""Weighted sets of roads and speeds (``cases=`` / road and speed lists with ``weights=``) and
the route chosen per road (``analysis=None``).

Closed form: under white road velocity (no tyre damping, :mod:`tests.optimization.test_optimize`)
``σ(z̈s) = sqrt(g0/(4 ms²)·((ms + mu) ks²/cs + kt cs))`` and ``σ(sws) = sqrt(g0 (ms + mu)/(4 cs))``
with ``g0 = 4π² Gd(n0) n0² v``: over speeds ``v_k`` with weights ``w_k`` the weighted comfort
is ``(Σ w_k sqrt(g0_k))·h(cs)``, so its optimum is still ``cs* = ks·sqrt((ms + mu)/kt)``; with
``σ(sws) <= s_max`` in every case the fastest case binds: ``cs = max_k g0_k (ms + mu)/(4 s_max²)``.
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.spectral import filtered_iso8608

GD = 2.56e-4
WHITE = filtered_iso8608(GD, n_cut=1e-7)
ROUGH = filtered_iso8608(4 * GD, n_cut=0.02)
DAMPER = "suspension_damper.c1"
SPRING = "suspension.k1"


def g0(v):
    return 4 * np.pi**2 * GD * 0.1**2 * v


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})


def _rms(model, road, speed, outputs=("body_acc", "sws")):
    r = rl.random_response(model, road, speed=speed, f=[0.0, 1.0], outputs=list(outputs),
                           method="lyapunov")  # fmt: skip
    return r.rms


def test_weighted_speeds_closed_form(car, agreement):
    m, ks, kt = car.get("body.mass") + car.get("wheel.mass"), car.get(SPRING), car.get("tyre.k")
    c_star = ks * np.sqrt(m / kt)
    speeds, w = [15.0, 25.0, 35.0], [0.5, 0.3, 0.2]
    bounds = {DAMPER: (200.0, 6000.0)}
    opt = rl.optimize(car, WHITE, speed=speeds, weights=w, objective="body_acc",
                      parameters=[DAMPER], bounds=bounds)  # fmt: skip
    assert opt.status == "converged" and opt.route == "lyapunov" and len(opt.cases) == 3
    assert opt.parameters[DAMPER] == pytest.approx(c_star, rel=2e-6)  # achieved ~1e-7
    s_max = 0.8 * np.sqrt(g0(35.0) * m / (4 * c_star))
    opt = rl.optimize(car, WHITE, speed=speeds, weights=w, objective="body_acc",
                      constraints={"sws": ("<=", s_max)}, parameters=[DAMPER],
                      bounds=bounds)  # fmt: skip
    assert opt.status == "converged", opt.message
    c_min = g0(35.0) * m / (4 * s_max**2)
    err = abs(opt.parameters[DAMPER] / c_min - 1)
    assert err <= 1e-8  # achieved ~1e-11 (the active constraint of the fastest case)
    # one constraint row per case, each that case's RMS; the objective the weighted sum
    assert set(opt.constraints) == {"sws@0", "sws@1", "sws@2"}
    each = [_rms(opt.model, WHITE, v) for v in speeds]
    for k, r in enumerate(each):
        assert opt.constraints[f"sws@{k}"] == pytest.approx(r["sws"], rel=1e-9)
        assert opt.case_values[k]["body_acc"] == pytest.approx(r["body_acc"], rel=1e-9)
    assert opt.constraints["sws@2"] == pytest.approx(s_max, rel=1e-8)
    assert opt.objective == pytest.approx(sum(wk * r["body_acc"] for wk, r in
                                              zip(w, each, strict=True)), rel=1e-9)  # fmt: skip
    agreement("optimize: weighted speeds, sws per case vs closed form", err, 1e-8,
              "closed form cs = max_k g0_k (ms+mu)/(4 s_max^2)")  # fmt: skip


def test_weighted_gradient_against_finite_differences(car):
    # roads with a real corner: on the near-white road (n_cut = 1e-7) the Lyapunov solve of
    # rl.random_response itself is only good to ~1e-6 under a finite difference
    cases = [(filtered_iso8608(GD, n_cut=0.01), 20.0, 0.4), (ROUGH, 30.0, 0.6)]
    pars = [DAMPER, SPRING, "body.mass"]
    bounds = {DAMPER: (300.0, 5000.0), SPRING: (8e3, 3e4), "body.mass": (150.0, 400.0)}
    opt = rl.optimize(car, cases=cases, objective="body_acc",
                      constraints={"sws": ("<=", 0.05)}, parameters=pars, bounds=bounds,
                      maxiter=1)  # fmt: skip
    at = car.replace(dict(opt.parameters))

    def objective(model):
        return sum(w * _rms(model, r, v)["body_acc"] for r, v, w in cases)

    assert opt.objective == pytest.approx(objective(at), rel=1e-9)
    for p in pars:
        v = at.get(p)
        h = 1e-4 * v
        fd = (objective(at.replace({p: v + h})) - objective(at.replace({p: v - h}))) / (2 * h)
        # achieved 1e-8 (the central difference's own error)
        assert opt.objective_gradient[p] == pytest.approx(fd, rel=1e-7), p
        for k, (r, speed, _) in enumerate(cases):
            fk = (_rms(at.replace({p: v + h}), r, speed)["sws"]
                  - _rms(at.replace({p: v - h}), r, speed)["sws"]) / (2 * h)  # fmt: skip
            assert opt.constraint_gradients[f"sws@{k}"][p] == pytest.approx(fk, rel=1e-7), p


def test_two_roads_against_grid(car):
    """Two roads at two speeds, per-case working-space limits, against a brute-force grid of
    the same weighted problem."""
    cases = [(WHITE, 25.0, 1.0), (ROUGH, 15.0, 2.0)]
    s_max = 0.02
    bounds = {DAMPER: (300.0, 4000.0), SPRING: (8e3, 3e4)}
    opt = rl.optimize(car, cases=cases, objective="body_acc",
                      constraints={"sws": ("<=", s_max)}, parameters=list(bounds),
                      bounds=bounds)  # fmt: skip
    assert opt.status == "converged", opt.message
    cs, ks = np.linspace(300.0, 4000.0, 28), np.linspace(8e3, 3e4, 10)  # 137 N·s/m, 2444 N/m
    best, best_val = None, np.inf
    for c in cs:
        for k in ks:
            model = car.replace({DAMPER: c, SPRING: k})
            each = [_rms(model, r, v) for r, v, _ in cases]
            if all(e["sws"] <= s_max for e in each):
                val = sum(w * e["body_acc"] for (_, _, w), e in zip(cases, each, strict=True))
                if val < best_val:
                    best, best_val = (c, k), val
    assert best is not None
    assert opt.objective <= best_val * (1 + 1e-9)
    assert abs(opt.parameters[DAMPER] - best[0]) <= cs[1] - cs[0]
    assert abs(opt.parameters[SPRING] - best[1]) <= ks[1] - ks[0]


def test_weighted_pareto_end_point(car):
    cases = [(WHITE, 20.0, 0.5), (WHITE, 30.0, 0.5)]
    fr = rl.pareto(car, cases=cases, objectives=("body_acc", "sws"), parameters=[DAMPER],
                   bounds={DAMPER: (300.0, 5000.0)}, n=4)  # fmt: skip
    assert fr.success and len(fr) == 4
    for i in (0, 3):
        model = car.replace(dict(fr.points[i]))
        exp = [sum(0.5 * _rms(model, WHITE, v)[m] for v in (20.0, 30.0))
               for m in ("body_acc", "sws")]  # fmt: skip
        assert [fr.values["body_acc"][i], fr.values["sws"][i]] == pytest.approx(exp, rel=1e-9)
    # the stiffest end: the damper at its upper bound (σ(sws) falls with the damping)
    assert fr.points[-1][DAMPER] == pytest.approx(5000.0, rel=1e-6)


def test_route_per_road_and_bad_cases(car):
    iso = rl.road.iso8608("C")
    kw = dict(objective="body_acc", parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)},
              maxiter=1)  # fmt: skip
    opt = rl.optimize(car, cases=[(WHITE, 20.0, 1.0), (iso, 20.0, 1.0)], **kw)
    assert [c.analysis for c in opt.cases] == ["lyapunov", "pem"]
    assert opt.route == "lyapunov+pem" and opt.summary()["route"] == "lyapunov+pem"
    f = opt.cases[1].f  # the default grid: the road's band at 20 m/s
    assert f[0] == pytest.approx(iso.n_min * 20.0) and f[-1] == pytest.approx(iso.n_max * 20.0)
    with pytest.raises(ParameterError, match="weights"):
        rl.optimize(car, WHITE, speed=[10.0, 20.0], weights=[1.0], **kw)
    with pytest.raises(ParameterError, match="weights"):
        rl.optimize(car, WHITE, speed=[10.0, 20.0], weights=[1.0, -1.0], **kw)
    with pytest.raises(ParameterError, match="one speed per road"):
        rl.optimize(car, [WHITE, ROUGH], speed=[10.0, 20.0, 30.0], **kw)
    with pytest.raises(ParameterError, match="cases"):
        rl.optimize(car, WHITE, cases=[(WHITE, 20.0, 1.0)], **kw)
    with pytest.raises(ParameterError, match="speed"):
        rl.optimize(car, WHITE, **kw)


def test_nsga2_without_pymoo_names_the_extra(car, monkeypatch):
    import importlib

    real = importlib.import_module

    def no_pymoo(name, *args):
        if name.split(".")[0] == "pymoo":
            raise ImportError(f"No module named {name!r}")
        return real(name, *args)

    monkeypatch.setattr(importlib, "import_module", no_pymoo)
    with pytest.raises(ImportError, match=r"ridelab\[moo\]"):
        rl.pareto(car, WHITE, speed=20.0, objectives=("body_acc", "sws"),
                  parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)}, method="nsga2")
