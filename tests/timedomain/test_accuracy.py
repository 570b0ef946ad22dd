"""Accuracy against independent sources: convergence order, cross-method agreement, energy,
lift-off."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl


def _rms(x):
    return float(np.sqrt(np.mean(np.asarray(x) ** 2)))


def test_rk4_converges_at_order_four():
    """Smooth case: nonlinear-spring quarter car under a harmonic road; RK4 errors against a
    tight dopri5 reference fall by 2⁴ per halving of dt."""
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.harmonic(0.01, frequency=3.0)
    ref = rl.simulate(
        car, road, speed=20.0, duration=1.0, dt=2.5e-4,
        integrator=rl.Dopri5(rtol=1e-13, atol=1e-15),
    )
    errs = []
    dts = (4e-3, 2e-3, 1e-3)
    for dt in dts:
        sim = rl.simulate(car, road, speed=20.0, duration=1.0, dt=dt)
        step = int(round(dt / 2.5e-4))
        errs.append(np.max(np.abs(sim.states - ref.states[::step])))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((orders > 3.6) & (orders < 4.4)), (errs, orders)


def test_dopri5_converges_with_tolerance():
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.harmonic(0.01, frequency=3.0)
    kw = dict(speed=20.0, duration=1.0, dt=0.02)  # coarse road/output grid
    ref = rl.simulate(car, road, integrator=rl.Dopri5(rtol=1e-13, atol=1e-15), **kw)
    e1 = rl.simulate(car, road, integrator=rl.Dopri5(rtol=1e-5, atol=1e-8), **kw)
    e2 = rl.simulate(car, road, integrator=rl.Dopri5(rtol=1e-9, atol=1e-12), **kw)
    d1 = np.max(np.abs(e1.states - ref.states))
    d2 = np.max(np.abs(e2.states - ref.states))
    assert d2 < d1 / 20
    assert e2.stats["steps"] > e1.stats["steps"]


@pytest.fixture(scope="module")
def bouc_wen_runs():
    """Bouc–Wen half car (α = 0.7) on a class C road at 20 m/s, three integrators."""
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    prof = rl.road.synthesize(rl.road.iso8608("C"), length=200.0, dx=0.05, seed=7)
    kw = dict(speed=20.0, duration=3.0, dt=1e-3)
    return {
        "rk4": rl.simulate(car, prof, **kw),
        "dopri5": rl.simulate(car, prof, integrator=rl.Dopri5(), **kw),
        "scipy-RK45": rl.simulate(car, prof, integrator=rl.ScipyIVP("RK45", rtol=1e-8, atol=1e-10),
                                  **kw),
    }


@pytest.mark.parametrize(
    "output", ["body_acc_front", "body_acc_rear", "pitch_acc", "sws_front", "dtl_rear"]
)
def test_rk4_dopri5_solve_ivp_agree_on_rms(bouc_wen_runs, output):
    ref = _rms(bouc_wen_runs["dopri5"].outputs[output][500:])
    for m in ("rk4", "scipy-RK45"):
        val = _rms(bouc_wen_runs[m].outputs[output][500:])
        assert abs(val / ref - 1) < 1e-4, (m, output, val, ref)


def test_hysteresis_is_active_in_the_agreement_case(bouc_wen_runs):
    """The cross-check exercises the Bouc–Wen state (not a linear spring in disguise)."""
    sim = bouc_wen_runs["rk4"]
    col = sim.state_names.index("front_suspension.z")
    u = sim.states[:, col]
    assert np.ptp(u) > 1e-3  # the hysteretic variable moves by millimetres


@pytest.mark.slow
def test_agreement_full_20_s_run():
    car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    prof = rl.road.synthesize(rl.road.iso8608("C"), length=500.0, dx=0.05, seed=1)
    kw = dict(speed=20.0, duration=20.0, dt=1e-3)
    a = rl.simulate(car, prof, **kw)
    b = rl.simulate(car, prof, integrator=rl.Dopri5(), **kw)
    c = rl.simulate(car, prof, integrator=rl.ScipyIVP("RK45", rtol=1e-8, atol=1e-10), **kw)
    for o in ("body_acc_front", "body_acc_rear"):
        r = _rms(b.outputs[o][5000:])
        assert abs(_rms(a.outputs[o][5000:]) / r - 1) < 1e-4
        assert abs(_rms(c.outputs[o][5000:]) / r - 1) < 1e-4


def _energy(sim, car):
    ms, mu = 250.0, 35.0
    ks, kt = 16000.0, 160000.0
    zs, zu = sim.outputs["body_disp"], sim.outputs["wheel_disp"]
    i = sim.state_names.index("body.z_dot")
    vs, vu = sim.states[:, i], sim.states[:, i + 1]
    return 0.5 * ms * vs**2 + 0.5 * mu * vu**2 + 0.5 * ks * (zs - zu) ** 2 + 0.5 * kt * zu**2


def test_undamped_linear_model_conserves_energy_to_fourth_order(make_quarter_car):
    """No damping, no gravity: after a bump has passed, the energy stays constant up to the
    integrator's error. RK4's amplification factor on an undamped mode is
    ``|R(iωh)| = 1 − (ωh)⁶/144 + …``, so the energy drift over a fixed time is O(dt⁵) — at least
    fourth order, observed ≈ 2⁵ per halving."""
    car = make_quarter_car(cs=0.0, ct=0.0, gravity=0.0)
    bump = rl.road.bump(0.02, start=0.05, duration=0.1)
    drifts = []
    for dt in (2e-3, 1e-3):
        sim = rl.simulate(car, bump, speed=10.0, duration=5.0, dt=dt)
        e = _energy(sim, car)
        after = sim.t >= 0.2
        e0 = e[after][0]
        assert e0 > 1.0  # the bump did put energy in
        drifts.append(np.max(np.abs(e[after] - e0)) / e0)
    assert drifts[1] < 1e-5
    assert 2**4 < drifts[0] / drifts[1] < 2**5.5
    # dopri5 at tight tolerance conserves it to its tolerance
    sim = rl.simulate(
        car, bump, speed=10.0, duration=5.0, dt=1e-3,
        integrator=rl.Dopri5(rtol=1e-11, atol=1e-13),
    )
    e = _energy(sim, car)[sim.t >= 0.2]
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-8


def test_tyre_lifts_off_exactly_when_dynamic_load_exceeds_static_load(make_quarter_car):
    """Bump test: the unilateral tyre leaves the road at the first instant the bilateral
    model's dynamic load reaches −(static load); while airborne the contact force is zero
    and the dynamic load is exactly −static."""
    b = rl.road.bump(0.11, start=0.5, duration=0.1)
    kw = dict(speed=20.0, duration=1.5, dt=2e-4)
    uni = rl.simulate(make_quarter_car(lift_off=True, ct=100.0), b, **kw)
    bil = rl.simulate(make_quarter_car(lift_off=False, ct=100.0), b, **kw)
    static = uni.static_loads["tyre"]
    assert static == pytest.approx((250.0 + 35.0) * 9.81, rel=1e-9)
    contact = uni.outputs["tyre_force"]
    dtl = uni.outputs["dtl"]
    air = contact == 0.0
    assert air.sum() > 10
    np.testing.assert_allclose(dtl[air], -static, rtol=1e-12)
    assert np.all(dtl[~air] > -static)
    assert np.all(contact >= 0.0)
    # identical until the bilateral dynamic load first exceeds the static load
    first_bil = int(np.argmax(bil.outputs["dtl"] <= -static))
    first_uni = int(np.argmax(air))
    assert abs(first_uni - first_bil) <= 1
    np.testing.assert_allclose(uni.states[:first_bil], bil.states[:first_bil], atol=1e-12)


def test_rear_wheel_sees_the_front_track_delayed():
    car = rl.preset("seed000-calibrated-half-car")
    b = rl.road.bump(0.02, start=0.1, duration=0.05)
    sim = rl.simulate(car, b, speed=10.0, duration=1.0, dt=1e-3)
    tau = (car.get("body.a") + car.get("body.b")) / 10.0
    np.testing.assert_allclose(sim.road[:, 0], b.elevation(sim.t), atol=1e-15)
    np.testing.assert_allclose(sim.road[:, 1], b.elevation(sim.t - tau), atol=1e-15)
    k = int(round(tau / 1e-3))
    assert abs(np.argmax(sim.outputs["dtl_rear"]) - np.argmax(sim.outputs["dtl_front"]) - k) <= 3


def test_newmark_average_acceleration_is_second_order_and_conserves_energy(make_quarter_car):
    """Seed 003's scheme: second order against a tight dopri5 reference; on an undamped
    linear model the average-acceleration rule conserves energy exactly (to the Newton
    tolerance) at any step."""
    car = rl.preset("elantra-quarter-car-nl-spring")
    road = rl.road.harmonic(0.01, frequency=3.0)
    ref = rl.simulate(
        car, road, speed=20.0, duration=1.0, dt=2.5e-4,
        integrator=rl.Dopri5(rtol=1e-13, atol=1e-15),
    )
    errs = []
    for dt in (2e-3, 1e-3):
        sim = rl.simulate(car, road, speed=20.0, duration=1.0, dt=dt, integrator=rl.Newmark())
        errs.append(np.max(np.abs(sim.states - ref.states[:: int(round(dt / 2.5e-4))])))
    assert 3.6 < errs[0] / errs[1] < 4.4
    lin = make_quarter_car(cs=0.0, ct=0.0, gravity=0.0)
    bump = rl.road.bump(0.02, start=0.05, duration=0.1)
    sim = rl.simulate(lin, bump, speed=10.0, duration=5.0, dt=2e-3,
                      integrator=rl.Newmark(tol=1e-12))
    e = _energy(sim, lin)[sim.t >= 0.2]
    assert np.max(np.abs(e - e[0])) / e[0] < 1e-9


def test_step_on_a_node_gives_a_finite_damper_impulse(make_quarter_car):
    """A road step without rise exactly on a time node: the tyre damper sees the jump as an
    impulse over one node interval, not as jump/(2·1e-6 s)."""
    car = make_quarter_car(ct=300.0)
    step = rl.road.step(0.01, time=0.1)
    sim = rl.simulate(car, step, speed=10.0, duration=0.3, dt=1e-3)
    i = sim.state_names.index("wheel.z_dot")
    dv = np.max(np.abs(np.diff(sim.states[:, i])))
    # impulse c·H on the wheel mass: Δv ≈ 300·0.01/35 m/s, plus the spring part
    assert dv < 3 * 300.0 * 0.01 / 35.0 + 0.05
    # the jump is smeared over one node interval either way: the methods differ by O(dt)
    ref = rl.simulate(car, step, speed=10.0, duration=0.3, dt=1e-3, integrator=rl.Dopri5())
    assert np.max(np.abs(sim.states[:, i] - ref.states[:, i])) < 0.1


@pytest.mark.parametrize("f_hz", [1.3, 9.0])
def test_harmonic_steady_state_equals_the_frf(f_hz):
    """Linear half car under a harmonic road: after the transient, amplitude and phase of
    every output equal the model layer's FRF (with the rear wheel's delay e^{-iωτ})."""
    car = rl.preset("seed000-calibrated-half-car").replace(
        {"front_tyre.lift_off": False, "rear_tyre.lift_off": False}
    )
    v, amp = 20.0, 0.005
    road = rl.road.harmonic(amp, frequency=f_hz)
    T = 1.0 / f_hz
    n_per = int(np.ceil(T / 1e-3))  # dt <= 1 ms for the 11 Hz wheel modes
    dt = T / n_per
    n_trans = int(np.ceil(12.0 / T))  # 12 s of transient
    sim = rl.simulate(car, road, speed=v, duration=(n_trans + 4) * T, dt=dt)
    outs = [o for o in sim.outputs if not o.startswith("tyre_force")]
    frf = rl.frequency_response(car, [f_hz], outputs=outs, speed=v)
    tau = (car.get("body.a") + car.get("body.b")) / v
    w = 2 * np.pi * f_hz
    keep = slice(n_trans * n_per, (n_trans + 4) * n_per)
    t = sim.t[keep]
    for o in outs:
        h = frf[o][0]  # per road input (front, rear)
        c = amp * (h[0] + h[1] * np.exp(-1j * w * tau))
        expected = np.imag(c * np.exp(1j * w * t))  # the road is Im(amp e^{iωt})
        y = sim.outputs[o][keep]
        assert np.max(np.abs(y - expected)) <= 1e-4 * np.max(np.abs(expected)), o
