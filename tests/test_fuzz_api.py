"""Property-based fuzzing of the public API: whatever the arguments, a call ends in a
``ridelab.errors`` exception that names the argument, or in a finite result — never another
exception, a NaN or a hang (hypothesis; bounded in time, in the fast suite)."""

from __future__ import annotations

import math
import warnings
from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ridelab as rl
from ridelab.errors import RidelabError

QC = rl.preset("elantra-quarter-car")
ROAD = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
BUMP = rl.road.bump(0.02, start=0.1, duration=0.1)
OUTCOMES: Counter = Counter()

#: anything a user might pass for a number
numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(-1e3, 1e3),
    st.integers(-10**6, 10**6),
    st.booleans(),
    st.none(),
    st.text(max_size=4),
    st.lists(st.floats(-10, 10), max_size=3),
)
grids = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6),
    st.lists(st.floats(0.01, 100.0), min_size=2, max_size=40, unique=True).map(sorted),
    st.text(max_size=3),
    st.none(),
)
seeds = st.one_of(st.integers(-5, 2**40), st.floats(allow_nan=True), st.text(max_size=3),
                  st.none())  # fmt: skip
outputs = st.one_of(
    st.none(),
    st.lists(st.sampled_from(["body_acc", "sws", "dtl", "nope", ""]), max_size=3),
    st.text(max_size=5),
)


def _finite(value) -> bool:
    """Whether every number reachable in a result's summary is finite."""
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, list | tuple):
        return all(_finite(v) for v in value)
    if isinstance(value, float):
        return math.isfinite(value)
    return True


def _check(call, *names):
    """Run ``call``; a ridelab error must name one of ``names``; a result must be finite."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            res = call()
        except RidelabError as exc:
            OUTCOMES["clean error"] += 1
            msg = str(exc)
            assert any(n in msg for n in names) or "model" in msg, msg
            return
    OUTCOMES["finite result"] += 1
    summary = res.summary() if hasattr(res, "summary") else {}
    assert _finite(summary), summary


FUZZ = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])  # fmt: skip


@FUZZ
@given(speed=numbers, about=st.sampled_from(["equilibrium", "origin", "x", None]))
def test_modes(speed, about):
    _check(lambda: rl.modes(QC, speed=speed, about=about), "speed", "about")


@FUZZ
@given(f=grids, speed=numbers, outs=outputs)
def test_frequency_response(f, speed, outs):
    _check(lambda: rl.frequency_response(QC, f, outs, speed=speed), "f", "speed", "output")


@FUZZ
@given(f=grids, speed=numbers, outs=outputs, method=st.sampled_from(["pem", "lyapunov", "mc"]))
def test_random_response(f, speed, outs, method):
    _check(
        lambda: rl.random_response(QC, ROAD, speed=speed, f=f, outputs=outs, method=method),
        "f", "speed", "output", "method",
    )  # fmt: skip


@FUZZ
@given(speed=numbers, duration=numbers, dt=numbers, outs=outputs,
       integrator=st.sampled_from([rl.RK4(), rl.Dopri5(), rl.Newmark(), rl.ScipyIVP("RK45"),
                                   "euler"]))  # fmt: skip
def test_simulate(speed, duration, dt, outs, integrator):
    # bound the work: only short runs are integrated (the cost guard is monte_carlo's)
    if isinstance(duration, int | float) and not isinstance(duration, bool):
        if duration > 2.0:
            duration = 2.0
    if isinstance(dt, int | float) and not isinstance(dt, bool) and 0 < dt < 1e-4:
        dt = 1e-4
    _check(
        lambda: rl.simulate(QC, BUMP, speed=speed, duration=duration, dt=dt, outputs=outs,
                            integrator=integrator),
        "speed", "duration", "dt", "output", "integrator",
    )  # fmt: skip


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(speed=numbers, n=st.one_of(st.integers(-2, 4), numbers), seed=seeds)
def test_monte_carlo(speed, n, seed):
    if isinstance(speed, int | float) and not isinstance(speed, bool) and 0 < speed < 1.0:
        speed = 1.0  # slow speeds need long profiles: the cost guard has its own test
    _check(
        lambda: rl.monte_carlo(QC, ROAD, speed=speed, n=n, duration=2.0, dt=2e-3, seed=seed),
        "speed", "n", "seed",
    )  # fmt: skip


@FUZZ
@given(length=numbers, dx=numbers, seed=seeds)
def test_synthesize(length, dx, seed):
    if isinstance(length, int | float) and not isinstance(length, bool) and length > 2e3:
        length = 2e3
    if isinstance(dx, int | float) and not isinstance(dx, bool) and 0 < dx < 1e-3:
        dx = 1e-3
    _check(lambda: rl.road.synthesize(ROAD, length, dx, seed=seed), "length", "dx", "seed")


@FUZZ
@given(path=st.sampled_from(["suspension.k1", "tyre.k", "body.mass", "wheel.mass", "tyre.x",
                             "nope.k", "tyre.lift_off"]), value=numbers)  # fmt: skip
def test_replace_and_assemble(path, value):
    def call():
        model = QC.replace({path: value})
        return rl.modes(model)

    _check(call, path.split(".")[0], path)


@pytest.mark.parametrize("mass", [1.6939487409144601e158, 2.2250738585072014e-308])
def test_absurd_masses_are_a_clean_error(mass):
    """Found by the fuzz above: a mass that overflows the tangents or the first-order matrices
    is an EquilibriumError, not NaN reaching the eigensolver; a mass outside 1e-9–1e9 kg is
    refused where it is set, naming it."""
    with pytest.raises((rl.errors.EquilibriumError, rl.errors.ParameterError),
                       match="not finite|body.mass"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            rl.modes(QC.replace({"body.mass": mass}))


def test_the_fuzz_counts_are_reported():
    """Runs last in this module: the counts for the closing note."""
    total = sum(OUTCOMES.values())
    print(f"\nAPI fuzz: {total} cases, {OUTCOMES['clean error']} clean ridelab errors, "
          f"{OUTCOMES['finite result']} finite results")  # fmt: skip
    if total == 0:
        pytest.skip("run with the fuzz tests above")

