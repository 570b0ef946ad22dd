"""The hand-written RK4 baselines of ``benchmarks/test_kernel_honest.py`` do the same work as
``rl.simulate``: on the same road, with the same steps, they give the same states.

The baselines (``benchmarks/_hand_models.py``) write each model's equations of motion by hand
from the preset's physical parameters and sample the road from the profile's samples; they
share no code with :mod:`ridelab.kernels`. Agreement to rounding (≤ 1e-9 of each state's range;
measured ≤ 1e-12) shows both the benchmark's fairness and, independently, the generated
kernel's equations.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import ridelab as rl

_BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
SPEED, DT, N_STEPS = 20.0, 1e-3, 2000


def _hand():
    spec = importlib.util.spec_from_file_location("_hand_models", _BENCH / "_hand_models.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("_hand_models", mod)
    spec.loader.exec_module(mod)
    return mod


HAND = _hand()
SINGLE = rl.road.synthesize(rl.road.iso8608("D"), length=120.0, dx=0.05, seed=3)
PAIR = rl.road.synthesize_tracks(rl.road.iso8608("D"), length=120.0, dx=0.05, seed=4)
CASES = HAND.cases(SINGLE, PAIR)
EXCITATION = {"quarter car": SINGLE, "half car": SINGLE, "full car 8-DOF": PAIR}


@pytest.mark.parametrize("name", list(CASES))
def test_hand_rk4_equals_simulate(name):
    case = CASES[name]
    system = rl.assemble(case.model, speed=SPEED)
    np.testing.assert_array_equal(system.offsets, case.wheel_x)  # the same wheel positions
    start = 5.0 + float(case.wheel_x.max())
    R, RD = HAND.road_samples(case.tracks, case.wheel_x, SPEED, start, DT, N_STEPS)
    x0 = system.initial_state()
    X = case.rk4(x0, DT, N_STEPS, R, RD, case.p, np.empty((N_STEPS + 1, x0.size)))
    sim = rl.simulate(case.model, EXCITATION[name], speed=SPEED, duration=N_STEPS * DT, dt=DT,
                      start=start)  # fmt: skip
    S = np.asarray(sim.states)
    assert S.shape == X.shape
    scale = np.ptp(S, axis=0) + np.abs(S).max(axis=0)
    rel = np.max(np.abs(S - X) / scale)
    assert rel <= 1e-9, f"{name}: largest difference {rel:.2e} of a state's scale"
    assert np.ptp(S[:, 0]) > 1e-3  # the road moved the body (not a trivial comparison)
    # the hand road equals the library's pre-sampled road (the generated kernel's input)
    from ridelab.integrators.excitation import sample_road

    Rl, RDl = sample_road(EXCITATION[name], system, 0.5 * DT * np.arange(2 * N_STEPS + 1),
                          speed=SPEED, start=start)  # fmt: skip
    np.testing.assert_allclose(R, Rl, rtol=0, atol=1e-15)
    np.testing.assert_allclose(RD, RDl, rtol=0, atol=1e-12)
