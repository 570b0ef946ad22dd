"""``monte_carlo`` with any integrator strategy and any profile source: the compiled ensemble
and the realization-by-realization path give the same statistics on the same roads; the
profiles a source gives are the ones integrated; progress follows the one protocol."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.progress import ProgressEvent
from ridelab.timedomain.sources import faded

V = 20.0
CAR = rl.preset("elantra-quarter-car")
ROAD = rl.road.iso8608("C")
OUTS = ["body_acc", "sws", "dtl"]
KW = dict(speed=V, duration=3.0, dt=2e-3, seed=4, outputs=OUTS, discard=1.0, segment=1.0)


def _profile(seed):
    return rl.road.synthesize(ROAD, length=100.0, dx=0.02, seed=seed)


def _close(a, b, rel):
    for o in OUTS:
        np.testing.assert_allclose(a.rms_samples[o], b.rms_samples[o], rtol=rel, err_msg=o)
        np.testing.assert_allclose(a.mean_samples[o], b.mean_samples[o], rtol=rel,
                                   atol=rel * a.rms[o], err_msg=o)  # fmt: skip
        np.testing.assert_allclose(a.psd[o], b.psd[o], rtol=rel, atol=rel * a.psd[o].max())
    assert a.weighted_rms["body_acc"] == pytest.approx(b.weighted_rms["body_acc"], rel=rel)


@pytest.fixture(scope="module")
def compiled():
    return rl.monte_carlo(CAR, ROAD, n=3, profiles=_profile, fade=V, **KW)


def test_given_profiles_are_the_ones_simulate_integrates(compiled):
    """Realization i of a profile source is simulate on that (faded) profile."""
    seeds = np.random.SeedSequence(KW["seed"]).spawn(3)
    for i in (0, 2):
        sim = rl.simulate(CAR, faded(_profile(seeds[i]), V), speed=V, duration=3.0, dt=2e-3,
                          outputs=OUTS)  # fmt: skip
        keep = sim.t >= 1.0
        for o in OUTS:
            assert compiled.rms_samples[o][i] == pytest.approx(
                np.sqrt(np.mean(sim[o][keep] ** 2)), rel=1e-10)
            assert compiled.mean_samples[o][i] == pytest.approx(
                np.mean(sim[o][keep]), rel=1e-8, abs=1e-10 * compiled.rms[o])


def test_stepwise_rk4_equals_the_compiled_ensemble(compiled):
    """RK4 with a step finer than dt runs realization by realization; RK4(dt/2) against the
    compiled RK4(dt) agrees to the fourth-order error, and a sequence of the same profiles
    gives the same numbers as the callable."""
    seeds = np.random.SeedSequence(KW["seed"]).spawn(3)
    seq = rl.monte_carlo(CAR, ROAD, profiles=[_profile(s) for s in seeds], fade=V,
                         **KW)  # fmt: skip
    for o in OUTS:
        np.testing.assert_array_equal(seq.rms_samples[o], compiled.rms_samples[o])
    fine = rl.monte_carlo(CAR, ROAD, n=3, profiles=_profile, fade=V, integrator=rl.RK4(1e-3),
                          **KW)  # fmt: skip
    _close(fine, compiled, 2e-3)


def test_dopri5_and_newmark_agree_with_rk4(compiled):
    dop = rl.monte_carlo(CAR, ROAD, n=3, profiles=_profile, fade=V,
                         integrator=rl.Dopri5(rtol=1e-9, atol=1e-12), **KW)  # fmt: skip
    _close(dop, compiled, 2e-3)
    new = rl.monte_carlo(CAR, ROAD, n=3, profiles=_profile, fade=V,
                         integrator=rl.Newmark(dt=5e-4), **KW)  # fmt: skip
    _close(new, compiled, 2e-2)


def test_synthesized_roads_stepwise_equal_compiled():
    """The default synthesized source through Dopri5 runs on the very realizations the compiled
    ensemble reads."""
    kw = {**KW, "n": 2}
    a = rl.monte_carlo(CAR, ROAD, **kw)
    b = rl.monte_carlo(CAR, ROAD, integrator=rl.Dopri5(rtol=1e-10, atol=1e-12), **kw)
    _close(a, b, 2e-3)
    assert b.band_hz == a.band_hz


def test_progress_events_and_the_bad_inputs():
    events: list[ProgressEvent] = []
    rl.monte_carlo(CAR, ROAD, n=5, chunk=2, progress=events.append, **KW)
    assert [e.done for e in events] == [2, 4, 5]
    assert {e.task for e in events} == {"monte_carlo"} and events[-1].unit == "realizations"
    with pytest.raises(ParameterTypeError, match="profiles"):
        rl.monte_carlo(CAR, ROAD, n=2, profiles=_profile(1), **KW)
    with pytest.raises(ParameterTypeError, match=r"profiles\(seed\)"):
        rl.monte_carlo(CAR, ROAD, n=2, profiles=lambda s: 1.0, **KW)
    with pytest.raises(ParameterError, match="more realizations than the 1 profiles"):
        rl.monte_carlo(CAR, ROAD, n=2, profiles=[_profile(1)], **KW)
    with pytest.raises(ParameterError, match="dx, coherence"):
        rl.monte_carlo(CAR, ROAD, n=2, profiles=_profile, dx=0.1, **KW)
    with pytest.raises(ParameterTypeError, match="integrator"):
        rl.monte_carlo(CAR, ROAD, n=2, integrator="dopri5", **KW)
    with pytest.raises(ParameterTypeError, match="progress"):
        rl.monte_carlo(CAR, ROAD, n=2, progress=3, **KW)


def test_diverging_realizations_stepwise_are_counted_or_raised():
    from ridelab.errors import DivergenceError

    kw = {**KW, "n": 3, "divergence_limit": 1e-3}
    with pytest.raises(DivergenceError, match="realization 0: dopri5"):
        rl.monte_carlo(CAR, ROAD, integrator=rl.Dopri5(), **kw)
    with pytest.raises(DivergenceError, match="only 0 of 3 realizations"):
        rl.monte_carlo(CAR, ROAD, integrator=rl.Dopri5(), raise_on_failure=False, **kw)
