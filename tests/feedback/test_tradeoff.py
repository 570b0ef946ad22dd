"""Ride trade-offs (rl.control.tradeoff) checked against routes that are not its batched
solve: the direct random response of each design's own model (assembled from the model, the
LQR gain from rl.control.lqr, closed by StateFeedback.apply), a brute-force dominance check,
a serial run, and Monte Carlo intervals."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ridelab as rl
from ridelab.control import Active, Passive, SemiActive
from ridelab.errors import ControlError, ParameterError, ParameterTypeError, UnknownOutputError
from ridelab.sweep import executor_for

SPEED = 20.0
F = np.linspace(0.05, 80.0, 2000)
DAMPING = [300.0, 800.0, 1500.0, 3000.0, 6000.0]
WEIGHTS = [{"body_acc": 1.0, "sws": q} for q in (1e2, 1e3, 1e4, 1e5)]
OUTS = ["body_acc", "sws", "dtl"]


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")


@pytest.fixture(scope="module")
def road():
    return rl.road.iso8608("C")


@pytest.fixture(scope="module")
def designs():
    return [Passive(damping={"suspension_damper.c1": DAMPING}),
            Active(weights=WEIGHTS, force_weights=1e-7)]  # fmt: skip


@pytest.fixture(scope="module")
def res(car, road, designs):
    return rl.control.tradeoff(car, speed=SPEED, road=road, f=F, designs=designs)


def _direct(model, road, outputs, f=F):
    return rl.random_response(model, road, speed=SPEED, f=f, outputs=outputs)


def test_every_point_equals_the_direct_random_response(res, car, road):
    """Passive points: rl.random_response of model.replace(damping); active points: of
    rl.control.lqr(...).apply(model). Achieved 2.9e-13 (relative)."""
    assert len(res) == len(DAMPING) + len(WEIGHTS)
    assert res.kinds == ("passive",) * len(DAMPING) + ("active",) * len(WEIGHTS)
    models = [car.replace({"suspension_damper.c1": c}) for c in DAMPING]
    models += [rl.control.lqr(car, speed=SPEED, weights=w, force_weights=1e-7).apply(car)
               for w in WEIGHTS]  # fmt: skip
    worst = 0.0
    for i, model in enumerate(models):
        r = _direct(model, road, OUTS)
        ref = [r.weighted_rms["body_acc"], r.rms["sws"], r.rms["dtl"]]
        got = [res.comfort[i], res.working_space[i], res.dtl[i]]
        worst = max(worst, float(np.max(np.abs(np.array(got) / ref - 1))))
        np.testing.assert_allclose(res.output_rms[i, 1:], [r.rms["sws"], r.rms["dtl"]],
                                   rtol=1e-12)  # fmt: skip
    assert worst <= 1e-12, worst
    assert res.methods == ("pem",) * len(res)


def test_riccati_fallback_gives_the_same_points(res, car, road, monkeypatch):
    """With the residual check made impossible every gain comes from scipy's
    solve_continuous_are (lqr's solver): the same points (achieved 3e-13 relative; the
    batched Hamiltonian route's Riccati residual is 8e-15, scipy's 4e-14)."""
    import importlib

    module = importlib.import_module("ridelab.control.tradeoff")
    calls = []
    scipy_route = module._riccati_scipy
    monkeypatch.setattr(module, "RICCATI_RTOL", -1.0)
    monkeypatch.setattr(module, "_riccati_scipy",
                        lambda *a: calls.append(a[-1]) or scipy_route(*a))  # fmt: skip
    again = rl.control.tradeoff(
        car, speed=SPEED, road=road, f=F, designs=Active(weights=WEIGHTS, force_weights=1e-7)
    )
    assert len(calls) == len(WEIGHTS)
    active = np.array(res.kinds) == "active"
    np.testing.assert_allclose(again.output_rms, res.output_rms[active], rtol=1e-12)


def test_half_car_with_two_actuators_equals_the_direct_route(road):
    """Half car: front and rear dampers swept together (Bouc-Wen suspensions, the sweep
    checked affine), two actuators, the criteria the largest of front and rear."""
    car = rl.preset("seed000-calibrated-half-car")
    car = car.with_actuator("front_actuator", across="front_suspension")
    car = car.with_actuator("rear_actuator", across="rear_suspension")
    damp = {"front_suspension.c": [800.0, 2500.0], "rear_suspension.c": [700.0, 2200.0]}
    weights = [{"body_acc_cg": 1.0, "pitch_acc": 1.0, "sws_front": q, "sws_rear": q}
               for q in (1e3, 1e5)]  # fmt: skip
    res = rl.control.tradeoff(
        car, speed=SPEED, road=road, f=F, designs=[Passive(damping=damp), Active(weights=weights)]
    )
    assert res.criteria_outputs == {"comfort": ("body_acc_cg",),
                                    "working_space": ("sws_front", "sws_rear"),
                                    "dtl": ("dtl_front", "dtl_rear")}  # fmt: skip
    assert "affine" in res.notes[0]
    outs = ["body_acc_cg", "sws_front", "sws_rear", "dtl_front", "dtl_rear"]
    models = [car.replace({k: v[i] for k, v in damp.items()}) for i in range(2)]
    models += [rl.control.lqr(car, speed=SPEED, weights=w, force_weights=1e-7).apply(car)
               for w in weights]  # fmt: skip
    for i, model in enumerate(models):
        r = _direct(model, road, outs)
        ref = [r.weighted_rms["body_acc_cg"], max(r.rms["sws_front"], r.rms["sws_rear"]),
               max(r.rms["dtl_front"], r.rms["dtl_rear"])]  # fmt: skip
        got = [res.comfort[i], res.working_space[i], res.dtl[i]]
        np.testing.assert_allclose(got, ref, rtol=1e-12)


def test_non_affine_sweep_is_assembled_per_point(car, road):
    """The linear system is not affine in the body mass (``M⁻¹``): the affinity check fails
    and each point is assembled, still equal to the direct route."""
    masses = [300.0, 400.0]
    res = rl.control.tradeoff(
        car, speed=SPEED, road=road, f=F, designs=Passive(damping={"body.mass": masses})
    )
    assert "assembled per point" in res.notes[0]
    for i, m in enumerate(masses):
        r = _direct(car.replace({"body.mass": m}), road, OUTS)
        assert res.working_space[i] == pytest.approx(r.rms["sws"], rel=1e-12)
        assert res.comfort[i] == pytest.approx(r.weighted_rms["body_acc"], rel=1e-12)


def test_full_car_two_tracks_equals_the_direct_route(road):
    """The 8-DOF full car (left and right tracks, four actuators): default criteria, one
    passive and one active point against the direct route."""
    car = rl.preset("granada-full-car-seat")
    for c in ("fl", "fr", "rl", "rr"):
        car = car.with_actuator(f"actuator_{c}", across=f"suspension_{c}")
    w = {"body_acc_cg": 1.0, "pitch_acc": 1.0, "roll_acc": 1.0,
         **{f"sws_{c}": 1e4 for c in ("fl", "fr", "rl", "rr")}}  # fmt: skip
    res = rl.control.tradeoff(car, speed=SPEED, road=road, f=F, designs=[
        Passive(damping={"suspension_fl.c": [2000.0]}), Active(weights=[w])])  # fmt: skip
    sws = res.criteria_outputs["working_space"]
    assert sws == ("sws_fl", "sws_fr", "sws_rl", "sws_rr")
    models = [
        car.replace({"suspension_fl.c": 2000.0}),
        rl.control.lqr(car, speed=SPEED, weights=w, force_weights=1e-7).apply(car),
    ]
    for i, model in enumerate(models):
        r = _direct(model, road, ["body_acc_cg", *sws, *res.criteria_outputs["dtl"]])
        ref = [r.weighted_rms["body_acc_cg"], max(r.rms[o] for o in sws),
               max(r.rms[o] for o in res.criteria_outputs["dtl"])]  # fmt: skip
        np.testing.assert_allclose([res.comfort[i], res.working_space[i], res.dtl[i]], ref,
                                   rtol=1e-12)  # fmt: skip


def _dominated(a, b) -> bool:
    """b dominates a: no worse in every objective and better in one."""
    return all(y <= x for x, y in zip(a, b, strict=True)) and any(
        y < x for x, y in zip(a, b, strict=True)
    )


@pytest.mark.parametrize(
    "criteria",
    [("comfort", "working_space", "dtl"), ("comfort", "working_space"), ("comfort", "dtl")],
)
def test_pareto_flags_equal_a_brute_force_dominance_check(res, criteria):
    pts = [[float(res.criterion(c)[i]) for c in criteria] for i in range(len(res))]
    ref = [not any(_dominated(p, q) for j, q in enumerate(pts) if j != i)
           for i, p in enumerate(pts)]  # fmt: skip
    assert res.pareto(criteria).tolist() == ref
    assert 0 < sum(ref) < len(res) or len(criteria) == 3


def test_active_front_dominates_the_passive_sweep(res):
    """At equal working space (passive front interpolated linearly in the stroke), the
    LQR designs ride better: achieved a_w 0.59 vs 1.14 m/s² at 10.1 mm stroke."""
    passive = np.array(res.kinds) == "passive"
    x, y = res.working_space[passive], res.comfort[passive]
    order = np.argsort(x)
    ratios = []
    for i in np.flatnonzero(~passive):
        xs = res.working_space[i]
        if x.min() <= xs <= x.max():
            ratios.append(res.comfort[i] / np.interp(xs, x[order], y[order]))
    assert ratios, "no active point inside the passive stroke range"
    assert min(ratios) < 0.6, ratios  # achieved 0.52


def test_executor_run_equals_the_serial_run(car, road, designs, res):
    with executor_for(workers=2) as ex:
        par = rl.control.tradeoff(car, speed=SPEED, road=road, f=F, designs=designs,
                                  executor=ex)  # fmt: skip
    for name in ("comfort", "working_space", "dtl", "output_rms"):
        np.testing.assert_array_equal(getattr(par, name), getattr(res, name))
    assert par.labels == res.labels


def test_progress_counts_every_design(car, road, designs):
    events = []
    rl.control.tradeoff(car, speed=SPEED, road=road, f=F, designs=designs,
                        progress=events.append)  # fmt: skip
    assert events[-1].done == events[-1].total == len(DAMPING) + len(WEIGHTS)
    assert events[-1].unit == "designs"


def test_result_protocol(res):
    df = res.to_dataframe()
    assert {"comfort [m/s^2]", "working_space [m]", "dtl [N]", "kind", "pareto"} <= set(df)
    np.testing.assert_array_equal(df["dtl [N]"].to_numpy(), res.dtl)
    ds = res.to_xarray()
    assert ds["comfort"].attrs["units"] == "m/s^2"
    s = res.summary()
    json.dumps(s)
    assert s["n_designs"] == len(res) and s["n_pareto"] == int(res.pareto_optimal.sum())
    assert s["designs"][0]["parameters"] == {"suspension_damper.c1": 300.0}
    fig = res.plot()
    ax = fig.axes[0]
    assert "[m]" in ax.get_xlabel() and "[m/s^2]" in ax.get_ylabel()
    assert "[N]" in fig.axes[1].get_ylabel()  # the dtl colour bar
    front = res.front()
    np.testing.assert_array_equal(ax.lines[0].get_xdata(), res.working_space[front])


def test_bad_input_names_the_thing(car, road):
    with pytest.raises(UnknownOutputError, match="body_accel"):
        rl.control.tradeoff(car, speed=SPEED, road=road, designs=Passive(),
                            outputs=("body_accel", "sws", "dtl"))  # fmt: skip
    with pytest.raises(UnknownOutputError, match="m/s\\^2 acceleration"):
        rl.control.tradeoff(car, speed=SPEED, road=road, designs=Passive(),
                            outputs=("sws", "sws", "dtl"))  # fmt: skip
    with pytest.raises(ParameterTypeError, match="designs"):
        rl.control.tradeoff(car, speed=SPEED, road=road, designs=["passive"])
    with pytest.raises(ParameterError, match=r"damping\['suspension_damper.c1'\]"):
        Passive(damping={"suspension_damper.c1": [1000.0, float("nan")]})
    with pytest.raises(ParameterError, match="same number of values"):
        Passive(damping={"a.c": [1.0, 2.0], "b.c": [1.0]})
    with pytest.raises(ParameterError, match="c_min"):
        SemiActive(weights=WEIGHTS[:1], c_min=500.0, c_max=100.0)
    with pytest.raises(ParameterError, match=r"weights\['sws'\].*>= 0"):
        rl.control.tradeoff(car, speed=SPEED, road=road, designs=Active(weights=[{"sws": -1.0}]))
    with pytest.raises(ControlError, match="no actuator"):
        rl.control.tradeoff(rl.preset("elantra-quarter-car"), speed=SPEED, road=road,
                            designs=Active(weights=WEIGHTS[:1]))  # fmt: skip
    with pytest.raises(ParameterError, match="speed"):
        rl.control.tradeoff(car, speed=-1.0, road=road, designs=Passive())


@pytest.mark.slow
def test_semi_active_points_by_monte_carlo(car, road, res):
    """Clipped-optimal dampers (Monte Carlo, n = 16): with c_min = c_max = 1500 N·s/m the
    variable damper is the passive one, and its interval contains the exact passive value
    (achieved: stroke 8.838 mm in [8.730, 8.944] vs 8.846 exact; DTL 431.3 N in [429.2,
    433.4] vs 431.7; a_w 1.2506 vs 1.2530 m/s²). The clipped LQR designs lie between: a_w
    0.676 (sws weight 1e3, stroke 20.9 mm, beyond the passive sweep's 19.6 mm, passive end
    0.775, active 0.220) and 0.663 (weight 1e4, 17.1 mm: passive front 0.834, active
    0.588 m/s² at 10.1 mm); they use more stroke than the active designs of the same
    weights and carry about 800 N of DTL (passive 430–610 N)."""
    no_damper = {"suspension_damper.c1": 0.0}
    semi = rl.control.tradeoff(car, speed=SPEED, road=road, f=F, designs=[
        SemiActive(weights=[WEIGHTS[2]], c_min=1500.0, c_max=1500.0, passive=no_damper,
                   label="fixed"),
        SemiActive(weights=WEIGHTS[1:3], c_min=100.0, c_max=6000.0, passive=no_damper),
    ])  # fmt: skip
    assert semi.methods[0] == "monte-carlo n=16 seed=0"
    assert "does not apply" in semi.notes[0]
    lo, hi = semi.interval[0, 1]
    exact = res.working_space[DAMPING.index(1500.0)]
    assert lo <= exact <= hi, (lo, exact, hi)
    lo, hi = semi.interval[0, 2]
    assert lo <= res.dtl[DAMPING.index(1500.0)] <= hi
    assert semi.comfort[0] == pytest.approx(res.comfort[DAMPING.index(1500.0)], rel=0.05)
    passive = np.array(res.kinds) == "passive"
    x, y = res.working_space[passive], res.comfort[passive]
    order = np.argsort(x)
    for i in (1, 2):
        j = len(DAMPING) + i  # the active design of the same weights
        xs = semi.working_space[i]
        between = res.comfort[j] < semi.comfort[i]
        if x.min() <= xs <= x.max():
            between &= semi.comfort[i] < np.interp(xs, x[order], y[order])
        assert between, (semi.labels[i], xs, semi.comfort[i], res.comfort[j])
