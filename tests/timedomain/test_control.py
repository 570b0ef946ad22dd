"""Semi-active and active force laws in the compiled kernels."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError
from ridelab.model import (
    LinearSpringDamper,
    PIDActuator,
    PointMass,
    RoadInput,
    SemiActiveDamper,
    SemiActiveMRDamper,
    Tyre,
    VehicleModel,
    at,
    road,
)
from ridelab.model.builders import quarter_car_outputs
from ridelab.model.elements import SpencerMRDamper
from ridelab.model.ports import Port

SKY = Port(())  # a port with no terms: the inertial frame


def _car(*damping, name="qc"):
    return VehicleModel(
        name=name,
        bodies=(PointMass(name="body", mass=250.0), PointMass(name="wheel", mass=35.0)),
        elements=(
            LinearSpringDamper(name="suspension", top=at("body"), bottom=at("wheel"), k=16000.0),
            *damping,
            Tyre(name="tyre", top=at("wheel"), bottom=road("road"), k=160000.0, c=50.0),
        ),
        road_inputs=(RoadInput("road"),),
        outputs=quarter_car_outputs(),
    )


def _passive(c):
    """:func:`_car` with a passive viscous damper ``c`` (N·s/m), on the Elantra preset's
    structure (its polynomial spring and damper with only the linear terms) so that it shares
    that compiled kernel instead of compiling one of its own."""
    car = rl.preset("elantra-quarter-car").replace(
        {"body.mass": 250.0, "wheel.mass": 35.0, "suspension.k1": 16000.0,
         "suspension_damper.c1": c, "tyre.k": 160000.0, "tyre.c": 50.0, "tyre.lift_off": True}
    )  # fmt: skip
    return dataclasses.replace(car, name="qc", gravity=_car().gravity)


@pytest.fixture(scope="module")
def profile():
    return rl.road.synthesize(rl.road.iso8608("C"), length=200.0, dx=0.05, seed=3)


KW = dict(speed=20.0, duration=8.0, dt=1e-3)


def _rms(sim, name, skip=2000):
    return float(np.sqrt(np.mean(sim.outputs[name][skip:] ** 2)))


def test_semi_active_with_equal_bounds_is_the_passive_damper(profile):
    b, w = at("body"), at("wheel")
    passive = _passive(1500.0)
    semi = _car(
        SemiActiveDamper(name="damper", top=b, bottom=w, c_min=1500.0, c_max=1500.0, c_sky=4000.0)
    )
    a = rl.simulate(passive, profile, **KW)
    s = rl.simulate(semi, profile, **KW)
    np.testing.assert_allclose(s.states, a.states, atol=1e-12)


def test_skyhook_lowers_body_acceleration_groundhook_lowers_tyre_load(profile):
    b, w = at("body"), at("wheel")
    passive = rl.simulate(_passive(1500.0), profile, **KW)
    sky = rl.simulate(
        _car(
            SemiActiveDamper(
                name="damper", top=b, bottom=w, c_min=200.0, c_max=4000.0, c_sky=4000.0
            )
        ),
        profile,
        **KW,
    )
    ground = rl.simulate(
        _car(
            SemiActiveDamper(
                name="damper", top=b, bottom=w, c_min=200.0, c_max=4000.0, c_ground=4000.0
            )
        ),
        profile,
        **KW,
    )
    assert _rms(sky, "body_acc") < 0.9 * _rms(passive, "body_acc")
    assert _rms(ground, "dtl") < _rms(sky, "dtl")
    # dissipative: the damper force always opposes the deflection rate
    i = sky.element_names.index("damper")
    col = sky.state_names.index("body.z_dot")
    rate = sky.states[:, col] - sky.states[:, col + 1]
    assert np.all(sky.forces[:, i] * rate >= -1e-9)


def test_on_off_skyhook_uses_only_the_two_damping_levels(profile):
    b, w = at("body"), at("wheel")
    sim = rl.simulate(
        _car(
            SemiActiveDamper(
                name="damper", top=b, bottom=w, c_min=300.0, c_max=3000.0, c_sky=2000.0, on_off=True
            )
        ),
        profile,
        **KW,
    )
    i = sim.element_names.index("damper")
    col = sim.state_names.index("body.z_dot")
    rate = sim.states[:, col] - sim.states[:, col + 1]
    ok = np.abs(rate) > 1e-6
    c = sim.forces[ok, i] / rate[ok]
    assert np.all(np.isclose(c, 300.0) | np.isclose(c, 3000.0))
    assert np.isclose(c, 300.0).any() and np.isclose(c, 3000.0).any()


def test_pid_derivative_action_is_an_active_skyhook(profile):
    """kd-only PID measuring the body, acting between body and the inertial frame, equals a
    viscous damper to the sky."""
    b, w = at("body"), at("wheel")
    base = LinearSpringDamper(name="damper", top=b, bottom=w, c=500.0)
    pid = _car(base, PIDActuator(name="actuator", top=b, bottom=SKY, kd=2500.0))
    ref = _car(base, LinearSpringDamper(name="actuator", top=b, bottom=SKY, c=2500.0))
    a = rl.simulate(pid, profile, **KW)
    r = rl.simulate(ref, profile, **KW)
    np.testing.assert_allclose(a.states[:, :4], r.states[:, :4], atol=1e-12)


def test_pid_integral_state_and_saturation(profile):
    b, w = at("body"), at("wheel")
    car = _car(
        LinearSpringDamper(name="damper", top=b, bottom=w, c=1000.0),
        PIDActuator(name="actuator", top=b, bottom=w, kp=2e4, ki=5e4, kd=3000.0, f_max=400.0),
    )
    sim = rl.simulate(car, profile, **KW)
    i = sim.element_names.index("actuator")
    assert np.max(np.abs(sim.forces[:, i])) == pytest.approx(400.0)
    col = sim.state_names.index("actuator.integral")
    y = sim.outputs["body_disp"]
    integ = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1])) * 1e-3])
    np.testing.assert_allclose(sim.states[:, col], integ, atol=1e-6)
    # the same closed loop by the independent solve_ivp path (python force laws) and dopri5
    kw = dict(speed=20.0, duration=1.0, dt=1e-3)
    ref = rl.simulate(car, profile, integrator=rl.ScipyIVP("RK45", rtol=1e-10, atol=1e-12), **kw)
    dop = rl.simulate(car, profile, integrator=rl.Dopri5(rtol=1e-10, atol=1e-12), **kw)
    np.testing.assert_allclose(dop.states, ref.states, atol=1e-7)
    # RK4 is only first-order accurate across the saturation kinks, still close
    np.testing.assert_allclose(sim.states[:1001, :4], ref.states[:, :4], atol=2e-4)


def test_control_parameters_are_validated():
    with pytest.raises(ParameterError, match="c_min"):
        SemiActiveDamper(name="d", top=at("body"), bottom=at("wheel"), c_min=5.0, c_max=1.0)
    with pytest.raises(ParameterError, match="f_max"):
        PIDActuator(name="a", top=at("body"), bottom=at("wheel"), f_max=-1.0)


def test_semi_active_mr_damper(profile):
    """Clipped-optimal skyhook MR damper: without skyhook gain the voltage stays 0 V and it is
    the Spencer damper at 0 V; with it the voltage switches within [0, v_max] and body
    acceleration drops; the compiled closed loop equals RK4 on the python force laws. (The
    Spencer model is stiff — dt = 50 µs — and the on–off law chatters, which stalls adaptive
    integrators.)"""
    from ridelab.integrators.excitation import sample_road

    b, w = at("body"), at("wheel")
    kw = dict(speed=20.0, duration=1.5, dt=5e-5)
    off = rl.simulate(
        _car(SemiActiveMRDamper(name="damper", top=b, bottom=w, c_sky=0.0, scale=0.1)),
        profile,
        **kw,
    )
    ref = rl.simulate(
        _car(SpencerMRDamper(name="damper", top=b, bottom=w, scale=0.1)), profile, **kw
    )
    np.testing.assert_allclose(off.states[:, :4], ref.states[:, :4], atol=1e-10)
    ui = off.state_names.index("damper.u")
    assert np.all(off.states[:, ui] == 0.0)
    car = _car(
        SemiActiveMRDamper(name="damper", top=b, bottom=w, c_sky=3000.0, v_max=2.0, scale=0.1)
    )
    on = rl.simulate(car, profile, **kw)
    u = on.states[:, ui]
    assert u.min() >= -1e-9 and u.max() <= 2.0 + 1e-9 and u.max() > 1.0
    assert _rms(on, "body_acc", 10000) < _rms(off, "body_acc", 10000)
    # RK4 on the python reference right-hand side, 0.1 s
    dt, n = 5e-5, 2000
    system = rl.assemble(car, speed=20.0)
    t_nodes = 0.5 * dt * np.arange(2 * n + 1)
    R, RD = sample_road(profile, system, t_nodes, speed=20.0, start=float(profile.x[0]))
    x = system.initial_state()
    for k in range(n):
        i = 2 * k
        k1 = system.rhs(0.0, x, R[i], RD[i])
        k2 = system.rhs(0.0, x + 0.5 * dt * k1, R[i + 1], RD[i + 1])
        k3 = system.rhs(0.0, x + 0.5 * dt * k2, R[i + 1], RD[i + 1])
        k4 = system.rhs(0.0, x + dt * k3, R[i + 2], RD[i + 2])
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(on.states[n], x, rtol=1e-8, atol=1e-10)


def test_pid_closed_loop_in_the_linear_analyses_equals_the_time_domain():
    """The PID's tangent carries its sensor gains: the FRF of the linear closed loop at 1.5 Hz
    equals the steady-state amplitude and phase of a simulation on a small sine road (the
    force limit not reached), and differs from the open loop."""
    b, w = at("body"), at("wheel")
    damper = LinearSpringDamper(name="damper", top=b, bottom=w, c=800.0)
    pid = PIDActuator(name="actuator", top=b, bottom=w, kp=8e3, ki=2e4, kd=1500.0, f_max=1e5)
    closed, open_ = _car(damper, pid), _car(damper)
    f0, amp = 1.5, 0.005
    H = rl.frequency_response(closed, [f0], outputs=["body_disp"], speed=20.0)
    H0 = rl.frequency_response(open_, [f0], outputs=["body_disp"], speed=20.0)
    h = complex(np.ravel(H.H)[0])
    assert abs(h) < 0.8 * abs(complex(np.ravel(H0.H)[0]))
    T = 1 / f0
    sim = rl.simulate(closed, rl.road.harmonic(amp, frequency=f0), speed=20.0,
                      duration=30 * T, dt=T / 1000, outputs=["body_disp"])  # fmt: skip
    t, y = sim.t[-4000:], sim.outputs["body_disp"][-4000:]  # the last four periods
    fit = np.linalg.lstsq(np.column_stack([np.cos(2 * np.pi * f0 * t),
                                           np.sin(2 * np.pi * f0 * t)]), y, rcond=None)[0]
    measured = (fit[1] + 1j * fit[0]) / amp  # road amp·sin(ωt): y = Im(H·amp·e^{iωt})
    assert abs(measured / h - 1) < 5e-9, abs(measured / h - 1)  # achieved 8.5e-10
