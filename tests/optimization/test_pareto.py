"""rl.pareto against the closed-form front of the linear quarter car and brute-force grids.

Under white road velocity (no tyre damping) ``σ²(z̈s) = g0/(4 ms²)·((ms + mu) ks²/cs + kt cs)``
and ``σ²(sws) = g0 (ms + mu)/(4 cs)`` (:mod:`tests.optimization.test_optimize`), so on the
ε-constraint ``σ(sws) <= ε`` below its value at the comfort optimum the damping is
``cs = g0 (ms + mu)/(4 ε²)`` and (``σ(z̈s)`` rising in ``ks``) the spring at its lower bound.
"""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.control import Active, Passive
from ridelab.errors import ParameterError, ParameterTypeError, UnknownOutputError
from ridelab.spectral import filtered_iso8608

SPEED = 20.0
GD = 2.56e-4
G0 = 4 * np.pi**2 * GD * 0.1**2 * SPEED
WHITE = filtered_iso8608(GD, n_cut=1e-7)
DAMPER = "suspension_damper.c1"
SPRING = "suspension.k1"
BOUNDS2 = {DAMPER: (300.0, 5000.0), SPRING: (8000.0, 30000.0)}


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})


@pytest.fixture(scope="module")
def front2(car):
    return rl.pareto(car, WHITE, speed=SPEED, objectives=("body_acc", "sws"),
                     parameters=[DAMPER, SPRING], bounds=BOUNDS2, n=9)  # fmt: skip


def _rms(model, road, names, **kw):
    r = rl.random_response(model, road, speed=SPEED, outputs=["body_acc", "sws"], **kw)
    return [r.weighted_rms["body_acc"] if n.startswith("weighted:") else r.rms[n] for n in names]


def test_front_closed_form_two_parameters(car, front2, agreement):
    m = car.get("body.mass") + car.get("wheel.mass")
    assert front2.success and len(front2) == 9
    c = np.array([p[DAMPER] for p in front2.points])
    k = np.array([p[SPRING] for p in front2.points])
    sws = np.asarray(front2.values["sws"])
    # the scan's points sit on their ε bounds (the constraint is active), the damping is the
    # closed form of that bound, the spring at its lower bound
    c_cf = G0 * m / (4 * sws**2)
    err = np.max(np.abs(c[1:] / c_cf[1:] - 1))
    print("closed-form damping error", err)
    assert err <= 1e-7  # achieved ~2e-10 (the constraint is met to the optimizer's tolerance)
    assert np.allclose(k, BOUNDS2[SPRING][0], rtol=1e-8)  # achieved 1.8e-9 (END_SLACK)
    assert np.allclose(sws[1:-1], front2.epsilon[1:-1], rtol=1e-7)
    # both metrics monotone along the front
    assert np.all(np.diff(sws) < 0) and np.all(np.diff(front2.values["body_acc"]) > 0)
    agreement("pareto: quarter-car front damping vs closed form", err, 1e-7,
              "closed form cs = g0 (ms+mu)/(4 eps^2)")  # fmt: skip


def test_end_points_are_single_objective_optima(car, front2):
    a = rl.optimize(car, WHITE, speed=SPEED, objective="body_acc", parameters=[DAMPER, SPRING],
                    bounds=BOUNDS2)  # fmt: skip
    b = rl.optimize(car, WHITE, speed=SPEED, objective="sws", parameters=[DAMPER, SPRING],
                    bounds=BOUNDS2)  # fmt: skip
    assert a.success and b.success
    # achieved 1.0e-9 for both (END_SLACK = 1e-9 on the lexicographic end points)
    assert front2.values["body_acc"][0] == pytest.approx(a.objective, rel=1e-8)
    # the comfort minimum is flat: END_SLACK (1e-9) on it moves the damping by
    # ~sqrt(2·END_SLACK/curvature) — measured 2e-5 relative
    assert front2.points[0][DAMPER] == pytest.approx(a.parameters[DAMPER], rel=2e-4)
    assert front2.points[0][SPRING] == pytest.approx(a.parameters[SPRING], rel=1e-7)
    assert front2.values["sws"][-1] == pytest.approx(b.objective, rel=1e-8)
    assert front2.points[-1][DAMPER] == pytest.approx(b.parameters[DAMPER], rel=1e-6)
    # argmin sws does not fix the spring (σ(sws) does not depend on it): the end point is the
    # best comfort there, the spring at its lower bound
    assert front2.points[-1][SPRING] == pytest.approx(BOUNDS2[SPRING][0], rel=1e-7)
    assert front2.values["body_acc"][-1] <= _rms(b.model, WHITE, ["body_acc"], f=[0.0, 1.0],
                                                 method="lyapunov")[0]  # fmt: skip


def test_non_dominated_by_grid_two_parameters(car, front2):
    cs = np.linspace(*BOUNDS2[DAMPER], 48)  # 100 N·s/m
    ks = np.linspace(*BOUNDS2[SPRING], 12)  # 2000 N/m
    designs = np.array([(c, k) for c in cs for k in ks])
    grid = np.array([_rms(car.replace({DAMPER: c, SPRING: k}), WHITE, ["body_acc", "sws"],
                          f=[0.0, 1.0], method="lyapunov") for c, k in designs])  # fmt: skip
    for i in range(len(front2)):
        acc, sws = front2.values["body_acc"][i], front2.values["sws"][i]
        # no grid design is better in both metrics
        better = (grid[:, 0] < acc * (1 - 1e-9)) & (grid[:, 1] < sws * (1 - 1e-9))
        assert not np.any(better), i
        # the grid's best comfort within this working space is no better than the front's, and
        # that grid design is within one grid spacing of the front's design
        ok = grid[:, 1] <= sws * (1 + 1e-9)
        if np.any(ok):
            j = np.flatnonzero(ok)[np.argmin(grid[ok, 0])]
            assert acc <= grid[j, 0] * (1 + 1e-9)
            assert abs(designs[j, 0] - front2.points[i][DAMPER]) <= cs[1] - cs[0]
            assert abs(designs[j, 1] - front2.points[i][SPRING]) <= ks[1] - ks[0]


def test_default_objectives_weighted_pem_one_damper(car):
    road = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
    f = np.linspace(0.0, 40.0, 400)
    bounds = {DAMPER: (300.0, 4000.0)}
    fr = rl.pareto(
        car, road, speed=SPEED, parameters=[DAMPER], bounds=bounds, n=6, f=f, analysis="pem"
    )
    assert fr.outputs == ("weighted:body_acc", "sws") and fr.success
    assert fr.units["weighted:body_acc"] == "m/s^2" and fr.units["sws"] == "m"
    cs = np.linspace(*bounds[DAMPER], 75)  # 50 N·s/m
    grid = np.array([_rms(car.replace({DAMPER: c}), road, ["weighted:body_acc", "sws"], f=f)
                     for c in cs])  # fmt: skip
    aw, sws = np.asarray(fr.values["weighted:body_acc"]), np.asarray(fr.values["sws"])
    for i in range(len(fr)):
        better = (grid[:, 0] < aw[i] * (1 - 1e-9)) & (grid[:, 1] < sws[i] * (1 - 1e-9))
        assert not np.any(better), i
    # each point's metrics are those of rl.random_response (PEM) of its design
    for i in (0, 3, 5):
        got = _rms(car.replace(dict(fr.points[i])), road, ["weighted:body_acc", "sws"], f=f)
        assert got == pytest.approx([aw[i], sws[i]], rel=1e-10)


def test_protocol_and_plot(car, front2):
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    df = front2.to_dataframe()
    assert list(df.columns)[:3] == ["point", f"{DAMPER} [N*s/m]", f"{SPRING} [N/m]"]
    assert df[f"{DAMPER} [N*s/m]"].to_numpy() == pytest.approx([p[DAMPER] for p in front2.points])
    assert "body_acc [m/s^2]" in df.columns and "sws [m]" in df.columns
    s = front2.summary()
    assert s["n_points"] == 9 and s["statuses"] == ["converged"] * 9
    assert s["values"]["sws"] == pytest.approx(list(front2.values["sws"]))
    assert front2.n_evaluations >= 9
    import json

    assert json.loads(json.dumps(s))["values"]["body_acc"] == pytest.approx(
        list(front2.values["body_acc"])
    )
    fig = front2.plot(sweep={DAMPER: np.linspace(300.0, 5000.0, 12)})
    a = fig.axes[0]
    assert a.get_xlabel() == "sws [m]" and a.get_ylabel() == "body_acc [m/s^2]"
    # the passive sweep (spring at the model's value) lies on or above the front
    x, y = (np.asarray(v) for v in a.lines[1].get_data())
    assert len(x) == 12
    acc, sws = np.asarray(front2.values["body_acc"]), np.asarray(front2.values["sws"])
    for xi, yi in zip(x, y, strict=True):
        assert not np.any((xi < sws * (1 - 1e-9)) & (yi < acc * (1 - 1e-9)))
    # the sweep's numbers are rl.random_response's
    exp = _rms(car.replace({DAMPER: 300.0}), WHITE, ["body_acc", "sws"], f=[0.0, 1.0],
               method="lyapunov")  # fmt: skip
    assert [y[0], x[0]] == pytest.approx(exp, rel=1e-10)
    plt.close(fig)


def test_overlay_tradeoff(car):
    import matplotlib.pyplot as plt

    road = rl.road.iso8608("C")
    f = np.linspace(0.05, 40.0, 600)
    act = car.with_actuator("actuator", across="suspension")
    tr = rl.control.tradeoff(
        act,
        speed=SPEED,
        road=road,
        f=f,
        designs=[
            Passive(damping={DAMPER: [400.0, 1000.0, 3000.0]}),
            Active(weights=[{"body_acc": 1.0, "sws": q} for q in (1e3, 1e5)], force_weights=1e-7),
        ],
    )
    fr = rl.pareto(car, road, speed=SPEED, parameters=[DAMPER], bounds={DAMPER: (300., 4000.)},
                   n=4, f=f, analysis="pem")  # fmt: skip
    fig = fr.plot(overlay=tr)
    labels = [ln.get_label() for ln in fig.axes[0].lines]
    assert "LQR (active bound)" in labels and "tradeoff: passive" in labels
    # the tradeoff's passive points are the same metrics as the front's (same road, grid):
    # the passive point at 1000 N·s/m lies on the curve rl.random_response gives
    i = list(tr.kinds).index("passive") + 1
    exp = _rms(car.replace({DAMPER: 1000.0}), road, ["weighted:body_acc", "sws"], f=f)
    assert [tr.comfort[i], tr.working_space[i]] == pytest.approx(exp, rel=1e-6)
    plt.close(fig)
    other = rl.pareto(car, WHITE, speed=SPEED, objectives=("body_acc", "sws"),
                      parameters=[DAMPER], bounds={DAMPER: (300.0, 4000.0)}, n=3)  # fmt: skip
    with pytest.raises(ParameterError, match="overlay"):
        other.plot(overlay=tr)


def test_bad_input(car):
    kw = dict(speed=SPEED, parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)})
    with pytest.raises(ParameterError, match="two different"):
        rl.pareto(car, WHITE, objectives=("sws", "sws"), **kw)
    with pytest.raises(ParameterTypeError):
        rl.pareto(car, WHITE, objectives="sws", **kw)
    with pytest.raises(UnknownOutputError, match="nope"):
        rl.pareto(car, WHITE, objectives=("body_acc", "nope"), **kw)
    with pytest.raises(ParameterError, match="n"):
        rl.pareto(car, WHITE, objectives=("body_acc", "sws"), n=1, **kw)
    with pytest.raises(ParameterError, match="method"):
        rl.pareto(car, WHITE, objectives=("body_acc", "sws"), method="L-BFGS-B", **kw)
    with pytest.raises(ParameterError, match="f"):  # a weighted metric needs a grid
        rl.pareto(car, WHITE, **kw)
