"""Every preset (so every element type in a real model) runs in the compiled kernels and
agrees with the independent solve_ivp path on a bump."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl

BUMP = rl.road.bump(0.05, start=0.05, duration=0.1)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # RK45 trial steps
@pytest.mark.parametrize("name", rl.presets())
def test_preset_compiled_vs_solve_ivp(name):
    car = rl.preset(name)
    kw = dict(speed=10.0, duration=0.6, dt=5e-4)
    # the Spencer MR damper's internal dynamics are stiff: adaptive methods only
    fast = rl.Dopri5() if name == "mr-half-vehicle" else rl.RK4()
    ref = rl.ScipyIVP("Radau" if name == "mr-half-vehicle" else "RK45", rtol=1e-9, atol=1e-11)
    a = rl.simulate(car, BUMP, integrator=fast, **kw)
    b = rl.simulate(car, BUMP, integrator=ref, **kw)
    for o in a.outputs:
        x, y = a.outputs[o], b.outputs[o]
        scale = max(np.max(np.abs(y)), 1e-9)
        assert np.max(np.abs(x - y)) <= 1e-3 * scale, (o, np.max(np.abs(x - y)), scale)


def test_polynomial_mass_scales_the_body_acceleration():
    """Seed 004 (nl-sprung-mass): m(r) ≈ 220.2 kg near equilibrium instead of 214.65 kg, so
    the peak body acceleration drops by about 214.65/220.2 (the reported ×0.975)."""
    b = rl.road.bump(0.005, start=0.05, duration=0.2)
    kw = dict(speed=10.0, duration=1.0, dt=1e-3)
    lin = rl.simulate(rl.preset("elantra-quarter-car"), b, **kw)
    nl = rl.simulate(rl.preset("elantra-quarter-car-nl-sprung-mass"), b, **kw)
    ratio = np.max(np.abs(nl.outputs["body_acc"])) / np.max(np.abs(lin.outputs["body_acc"]))
    assert ratio == pytest.approx(214.65 / 220.2, abs=0.01)


def test_monte_carlo_can_skip_diverged_realizations():
    from ridelab.model import PolynomialDamper

    # softening spring: on a class F road some realizations jump over the potential barrier
    car = rl.preset("elantra-quarter-car").replace(
        {"suspension_damper.c1": 300.0, "suspension.k3": -3e4}
    )
    assert isinstance(car.element("suspension_damper"), PolynomialDamper)
    road = rl.road.iso8608("F")
    kw = dict(speed=20.0, n=12, duration=3.0, dt=1e-3, seed=1, outputs=["body_acc"])
    with pytest.raises(rl.errors.DivergenceError, match="realization"):
        rl.monte_carlo(car, road, **kw)
    mc = rl.monte_carlo(car, road, raise_on_failure=False, **{**kw, "n": 12})
    assert 0 < mc.failed < 12 and mc.n == 12 - mc.failed
    assert mc.rms_samples["body_acc"].shape == (mc.n,)


def test_full_car_tracks_left_and_right():
    """Wheels read their own track; identical tracks (γ² = 1) excite no roll of the
    symmetric full car, independent tracks do."""
    car = rl.preset("granada-full-car")
    road = rl.road.iso8608("C")
    kw = dict(speed=20.0, duration=2.0, dt=1e-3)
    same = rl.road.synthesize_tracks(road, 100.0, 0.05, seed=3, coherence=1.0)
    ind = rl.road.synthesize_tracks(road, 100.0, 0.05, seed=3)
    a = rl.simulate(car, same, **kw)
    b = rl.simulate(car, ind, **kw)
    np.testing.assert_allclose(a.road[:, 0], a.road[:, 1], atol=1e-15)
    assert np.max(np.abs(a.outputs["roll_acc"])) < 1e-9 * np.max(np.abs(b.outputs["roll_acc"]))
    np.testing.assert_allclose(a.outputs["body_acc_fl"], a.outputs["body_acc_fr"], atol=1e-9)
    mc = rl.monte_carlo(car, road, n=3, seed=1, outputs=["roll_acc"], coherence=1.0, **kw)
    assert mc.rms["roll_acc"] < 1e-9


@pytest.mark.parametrize(("printed", "u4", "u3"), [(False, 0.038, 0.0217), (True, 0.019, 0.011)])
def test_seed003_bump_peaks_match_the_reference(printed, u4, u3):
    """Reference §4.2 stiffness check (seed 003 eq 24 bump, 0.11 m over 0.5–0.75 s at
    1.1256 m/s, τ = 2.5 s): max chassis bounce U4 and pitch |U3| of the half vehicle."""
    car = rl.preset("hnes-half-vehicle", printed_stiffness=printed)
    b = rl.road.bump(0.11, start=0.5, duration=0.25)
    sim = rl.simulate(car, b, speed=1.1256, duration=6.0, dt=1e-3)
    assert np.max(sim.outputs["body_disp_cg"]) == pytest.approx(u4, rel=0.03)
    assert np.max(np.abs(sim.outputs["pitch"])) == pytest.approx(u3, rel=0.04)
