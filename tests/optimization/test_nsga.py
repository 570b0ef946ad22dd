"""rl.pareto(method="nsga2") (pymoo's NSGA-II) against the closed-form ε-constraint front of
the linear quarter car and the exhaustive enumeration of a discrete design set.

Under white road velocity (no tyre damping) ``σ²(z̈s) = g0/(4 ms²)·((ms + mu) ks²/cs + kt cs)``
and ``σ²(sws) = g0 (ms + mu)/(4 cs)`` (:mod:`tests.optimization.test_pareto`): the front has the
spring at its lower bound and ``cs = g0 (ms + mu)/(4 σ(sws)²)`` from the comfort optimum
``cs* = ks·sqrt((ms + mu)/kt)`` up to the damping's upper bound.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.spectral import filtered_iso8608

pytest.importorskip("pymoo")

SPEED = 20.0
GD = 2.56e-4
G0 = 4 * np.pi**2 * GD * 0.1**2 * SPEED
WHITE = filtered_iso8608(GD, n_cut=1e-7)
DAMPER = "suspension_damper.c1"
SPRING = "suspension.k1"


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").replace({"tyre.c": 0.0})


def _closed_form(car, c, k):
    ms, mu, kt = car.get("body.mass"), car.get("wheel.mass"), car.get("tyre.k")
    acc = np.sqrt(G0 / (4 * ms**2) * ((ms + mu) * k**2 / c + kt * c))
    sws = np.sqrt(G0 * (ms + mu) / (4 * c))
    return acc, sws


@pytest.mark.slow  # ~1600 design evaluations: 25-50 s on a shared machine
def test_continuous_front_against_epsilon_constraint_front(car, agreement):
    bounds = {DAMPER: (300.0, 5000.0), SPRING: (8000.0, 30000.0)}
    fr = rl.pareto(car, WHITE, speed=SPEED, objectives=("body_acc", "sws"),
                   parameters=[DAMPER, SPRING], bounds=bounds, method="nsga2",
                   pop_size=40, n_gen=40, seed=3)  # fmt: skip
    assert fr.method == "nsga2" and fr.success and len(fr) >= 20
    acc, sws = np.asarray(fr.values["body_acc"]), np.asarray(fr.values["sws"])
    c = np.array([p[DAMPER] for p in fr.points])
    k = np.array([p[SPRING] for p in fr.points])
    # each point's metrics are the closed form of its design (the evaluation is exact) ...
    a_cf, s_cf = _closed_form(car, c, k)
    assert acc == pytest.approx(a_cf, rel=1e-8) and sws == pytest.approx(s_cf, rel=1e-8)
    # ... and lies near the ε-constraint front: at its working space the front's comfort is
    # the closed form with the spring at its lower bound and cs = g0 (ms+mu)/(4 sws²)
    m = car.get("body.mass") + car.get("wheel.mass")
    front_acc, _ = _closed_form(car, G0 * m / (4 * sws**2), bounds[SPRING][0])
    gap = acc / front_acc - 1
    assert np.all(gap >= -1e-9)  # nothing beats the exact front
    print("NSGA-II comfort gap to the front: max", gap.max(), "median", np.median(gap))
    # measured 0.7 % (seed 3; 1.3 % with 32 x 32, 2.3 % with 24 x 25): a sampler, not a solver
    assert gap.max() <= 0.025
    # and it spans the front: from the comfort optimum to the stiffest damper
    c_star = bounds[SPRING][0] * np.sqrt(m / car.get("tyre.k"))
    _, s_hi = _closed_form(car, c_star, bounds[SPRING][0])
    _, s_lo = _closed_form(car, bounds[DAMPER][1], bounds[SPRING][0])
    assert sws.min() <= s_lo * 1.03 and sws.max() >= s_hi * 0.97
    agreement("pareto nsga2: comfort gap to the closed-form front", float(gap.max()), 0.025,
              "closed-form eps-constraint front of the quarter car")  # fmt: skip


def test_discrete_front_equals_enumeration(car):
    dampers = [500.0, 800.0, 1200.0, 1700.0, 2500.0, 4000.0]
    springs = [10000.0, 15000.0, 20000.0, 25000.0]
    fr = rl.pareto(car, WHITE, speed=SPEED, objectives=("body_acc", "sws"),
                   choices={DAMPER: dampers, SPRING: springs}, method="nsga2",
                   pop_size=16, n_gen=15, seed=1)  # fmt: skip
    # exhaustive enumeration by rl.random_response (Lyapunov), its non-dominated subset
    rows = []
    for c, k in itertools.product(dampers, springs):
        r = rl.random_response(car.replace({DAMPER: c, SPRING: k}), WHITE, speed=SPEED,
                               f=[0.0, 1.0], outputs=["body_acc", "sws"], method="lyapunov")
        rows.append((c, k, r.rms["body_acc"], r.rms["sws"]))
    # σ(sws) does not depend on the spring: designs of one damper tie in it up to rounding,
    # so dominance is judged 1e-9 relative (TIE_RTOL), the stiffer springs dominated
    F = np.array([(r[2], r[3]) for r in rows])
    tol = 1e-9 * F
    nd = [rows[i] for i in range(len(rows))
          if not np.any(np.all(F <= F[i] + tol[i], axis=1)
                        & np.any(F < F[i] - tol[i], axis=1))]  # fmt: skip
    got = sorted((p[DAMPER], p[SPRING]) for p in fr.points)
    assert got == sorted((r[0], r[1]) for r in nd)
    assert len(got) == len(dampers)  # every damper, the softest spring
    for p, a, s in zip(fr.points, fr.values["body_acc"], fr.values["sws"], strict=True):
        exp = next(r for r in nd if (r[0], r[1]) == (p[DAMPER], p[SPRING]))
        assert (a, s) == pytest.approx(exp[2:], rel=1e-9)  # achieved 1.1e-10
    assert fr.n_evaluations <= len(rows)  # each distinct design once


def test_bad_choices(car):
    kw = dict(speed=SPEED, objectives=("body_acc", "sws"), method="nsga2", n_gen=1)
    with pytest.raises(ParameterError, match="distinct"):
        rl.pareto(car, WHITE, choices={DAMPER: [500.0, 500.0]}, **kw)
    with pytest.raises(ParameterError, match="method='nsga2' only"):
        rl.pareto(car, WHITE, speed=SPEED, objectives=("body_acc", "sws"),
                  parameters=[DAMPER], bounds={DAMPER: (300.0, 5000.0)},
                  choices={SPRING: [1e4, 2e4]})  # fmt: skip
