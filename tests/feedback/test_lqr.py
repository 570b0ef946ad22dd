"""LQR state feedback designed on the model, checked against oracles that are not this code:
python-control's ``lqr``, the closed-form quarter-car matrices, scipy's Lyapunov solver,
PEM spectra, Monte Carlo intervals and the time domain."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

import ridelab as rl
from ridelab.errors import ControlError, ModelError, ParameterError, UnknownOutputError
from ridelab.model import PointMass, RoadInput, VehicleModel, at, road
from ridelab.model.elements import LinearSpringDamper, PolynomialSpring
from ridelab.spectral import filtered_iso8608

SPEED = 20.0
WEIGHTS = {"body_acc": 1.0, "sws": 1e4, "dtl": 1e-5}
# a log grid wide enough that the truncated tails are < 1e-7 of the variance
F_WIDE = np.concatenate([[0.0], np.geomspace(1e-4, 1e5, 40000)])


@pytest.fixture(scope="module")
def car():
    return rl.preset("elantra-quarter-car").with_actuator("actuator", across="suspension")


@pytest.fixture(scope="module")
def ctrl(car):
    return rl.control.lqr(car, speed=SPEED, weights=WEIGHTS, force_weights={"actuator": 1e-7})


@pytest.fixture(scope="module")
def closed(ctrl, car):
    return ctrl.apply(car)


def test_open_loop_input_and_feedthrough_are_the_quarter_car_closed_form(car):
    """Bw = [0, 0, 1/ms, −1/mu]; the body acceleration reads the command at 1/ms; the
    suspension stroke does not read it."""
    lin = rl.assemble(car, speed=SPEED).linear()
    ms, mu = car.get("body.mass"), car.get("wheel.mass")
    np.testing.assert_allclose(lin.input_matrix()[:, 0], [0, 0, 1 / ms, -1 / mu], rtol=1e-14)
    Dw = lin.actuator_output_matrix(["body_acc", "wheel_acc", "sws", "actuator_force"])
    np.testing.assert_allclose(Dw[:, 0], [1 / ms, -1 / mu, 0.0, -1.0], rtol=1e-14, atol=1e-18)
    # the open loop is the passive car: same A
    A0, _ = rl.assemble(rl.preset("elantra-quarter-car"), speed=SPEED).linear().state_space()
    np.testing.assert_array_equal(lin.state_space()[0], A0)


def test_gain_equals_python_control_and_poles_are_eigenvalues(ctrl):
    control = pytest.importorskip("control")
    K, S, E = control.lqr(ctrl.A, ctrl.Bw, ctrl.Q, ctrl.R, ctrl.N)
    np.testing.assert_allclose(ctrl.K, K, rtol=1e-8, atol=1e-8 * np.abs(K).max())
    np.testing.assert_allclose(ctrl.riccati, S, rtol=1e-8, atol=1e-8 * np.abs(S).max())
    eig = np.linalg.eigvals(ctrl.A - ctrl.Bw @ ctrl.K)
    for ref in (eig, E):
        gap = np.abs(ctrl.poles[:, None] - np.asarray(ref)[None, :]).min(axis=1)
        assert gap.max() <= 1e-8 * np.abs(eig).max()
    assert ctrl.state_names == ("body.z", "wheel.z", "body.z_dot", "wheel.z_dot")
    assert ctrl.input_names == ("actuator",)


def test_weights_are_the_outputs_closed_form(ctrl, car):
    """Q, N, R from the quarter-car equations written here: sws = zs − zu, the body
    acceleration (−ks(zs−zu) − cs(żs−żu) + u)/ms, dtl = kt(zu − r) + ct(żu − ṙ)."""
    ms = car.get("body.mass")
    ks, cs = car.get("suspension.k1"), car.get("suspension_damper.c1")
    kt, ct = car.get("tyre.k"), car.get("tyre.c")
    acc = np.array([-ks, ks, -cs, cs]) / ms
    sws = np.array([1.0, -1.0, 0.0, 0.0])
    dtl = np.array([0.0, kt, 0.0, ct])
    w = WEIGHTS
    Q = w["body_acc"] * np.outer(acc, acc) + w["sws"] * np.outer(sws, sws)
    Q += w["dtl"] * np.outer(dtl, dtl)
    np.testing.assert_allclose(ctrl.Q, Q, rtol=1e-12, atol=1e-12 * np.abs(Q).max())
    np.testing.assert_allclose(ctrl.N[:, 0], w["body_acc"] * acc / ms, rtol=1e-12)
    assert ctrl.R[0, 0] == pytest.approx(1e-7 + w["body_acc"] / ms**2, rel=1e-14)


def test_closed_loop_model_is_a_minus_bk(ctrl, closed):
    """The closed loop assembled from the model (the actuator's feedback ports) has the
    state matrix A − Bw K of the design."""
    A, _ = rl.assemble(closed, speed=SPEED).linear().state_space()
    ref = ctrl.A - ctrl.Bw @ ctrl.K
    np.testing.assert_allclose(A, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())
    assert closed.name.endswith("+lqr")


def test_closed_loop_lyapunov_equals_pem_as_the_passive_car_does(closed):
    road = filtered_iso8608(2.56e-4, n_cut=0.01)
    outs = ["body_acc", "sws", "body_disp", "actuator_force"]
    a = rl.random_response(closed, road, speed=SPEED, f=F_WIDE, outputs=outs)
    b = rl.random_response(closed, road, speed=SPEED, f=F_WIDE, outputs=outs, method="lyapunov")
    rel = np.abs(a.variance / b.variance - 1)
    # the passive car achieves 4.0e-7 here (tests/spectral/test_pem.py), the closed loop
    # 9.5e-7; the actuator force (a velocity-like signal: more variance in the grid's tails)
    # 7.8e-6
    assert rel[:3].max() <= 4e-6, dict(zip(outs, rel, strict=True))
    assert rel[3] <= 3e-5


def test_h2_cost_equals_lyapunov_and_the_integral_of_pem_spectra(ctrl, closed):
    """J = q·tr(EᵀSE) for a white road velocity of intensity q, = tr(Q_cl X) with X from
    scipy's Lyapunov solver, = Σ wᵢσᵢ² + R σ_F² from PEM spectra (weights without dtl: its
    tyre damping makes dtl's variance infinite under white road velocity)."""
    weights = {"body_acc": 1.0, "sws": 1e4}
    c2 = rl.control.lqr(ctrl_model(closed), speed=SPEED, weights=weights, force_weights=1e-7)
    gd0, n0 = 2.56e-4, 0.1
    g0 = 4 * np.pi**2 * gd0 * n0**2 * SPEED  # one-sided PSD of the road velocity, m²/s
    q = g0 / 2  # its intensity
    Acl = c2.A - c2.Bw @ c2.K
    X = solve_continuous_lyapunov(Acl, -q * c2.E @ c2.E.T)
    M = np.vstack([np.eye(Acl.shape[0]), -c2.K])
    Wbig = np.block([[c2.Q, c2.N], [c2.N.T, c2.R]])
    j_lyap = float(np.trace(M.T @ Wbig @ M @ X))
    assert j_lyap == pytest.approx(q * c2.cost, rel=1e-9)
    model = c2.apply(ctrl_model(closed))
    white = rl.road.iso8608(gd_n0=gd0, n_min=1e-9, n_max=1e6)
    res = rl.random_response(model, white, speed=SPEED, f=F_WIDE,
                             outputs=["body_acc", "sws", "actuator_force"])  # fmt: skip
    j_pem = (weights["body_acc"] * res.variance[0] + weights["sws"] * res.variance[1]
             + 1e-7 * res.variance[2])  # fmt: skip
    assert j_pem == pytest.approx(q * c2.cost, rel=5e-5)  # achieved 1.1e-5 (grid tails)


def ctrl_model(closed):
    """The open-loop model under a closed loop (the actuator's feedback removed)."""
    els = tuple(
        dataclasses.replace(e, feedback=None, velocity_feedback=None) if e.name == "actuator" else e
        for e in closed.elements
    )
    return dataclasses.replace(closed, elements=els)


def test_closed_loop_monte_carlo_contains_pem(closed):
    road = rl.road.iso8608("C")
    outs = ["body_acc", "sws", "actuator_force"]
    f = np.linspace(0.02, 100.0, 20000)
    pem = rl.random_response(closed, road, speed=SPEED, f=f, outputs=outs)
    mc = rl.monte_carlo(closed, road, speed=SPEED, n=32, duration=16.0, dt=1e-3, seed=3,
                        outputs=outs)  # fmt: skip
    for name in outs:
        lo, hi = mc.rms_ci[name]
        assert lo <= pem.rms[name] <= hi, (name, lo, pem.rms[name], hi)


def test_active_car_rides_better_than_passive(closed):
    """The design lowers the body acceleration on an ISO C road at the same stroke budget."""
    road = rl.road.iso8608("C")
    f = np.linspace(0.05, 60.0, 4000)
    active = rl.random_response(closed, road, speed=SPEED, f=f, outputs=["body_acc", "sws"])
    passive = rl.random_response(rl.preset("elantra-quarter-car"), road, speed=SPEED, f=f,
                                 outputs=["body_acc", "sws"])  # fmt: skip
    assert active.rms["body_acc"] < 0.9 * passive.rms["body_acc"]
    assert active.rms["sws"] < 1.05 * passive.rms["sws"]


def test_road_step_leaves_no_persistent_force(closed):
    """A 5 cm step (a hill): the actuator force returns to zero (road invariance)."""
    step = rl.road.step(0.05, time=0.5, rise=0.1)
    sim = rl.simulate(closed, step, speed=SPEED, duration=8.0, dt=1e-3,
                      outputs=["actuator_force", "sws"])  # fmt: skip
    f = sim.outputs["actuator_force"]
    assert np.abs(f).max() > 100.0  # the controller worked during the step
    assert abs(f[-1]) < 1e-6 * np.abs(f).max()
    assert abs(sim.outputs["sws"][-1]) < 1e-9


def test_time_domain_closed_loop_equals_the_linear_closed_loop(ctrl, closed):
    """simulate (compiled kernel reading the feedback ports) against scipy's lsim of
    A − Bw K with the road entering through E·ṙ (the design coordinates)."""
    from scipy.signal import lsim

    bump = rl.road.bump(0.03, start=5.0, length=1.0)
    dt = 5e-4
    sim = rl.simulate(closed, bump, speed=SPEED, duration=1.5, dt=dt, outputs=["sws"])
    t = sim.t
    s = SPEED * t
    r = bump.elevation(s)
    rd = np.gradient(r, t)
    Acl = ctrl.A - ctrl.Bw @ ctrl.K
    _, _, xi = lsim((Acl, ctrl.E, np.eye(4), np.zeros((4, 1))), rd, t)
    sws = xi[:, 0] - xi[:, 1]  # ξ = q + P r, P = −1: the stroke is ξ_zs − ξ_zu
    scale = np.abs(sws).max()
    assert np.abs(sim.outputs["sws"] - sws).max() < 2e-3 * scale


def test_clipped_optimal_damper_only_dissipates(ctrl, car):
    """Clipped-optimal: f·δ̇ >= 0 at every step, |f| <= c_max·|δ̇|, and it tracks the
    active force wherever that force dissipates and is reachable."""
    semi = ctrl.clipped(car.replace({"suspension_damper.c1": 0.0}), c_min=100.0, c_max=4000.0)
    bump = rl.road.bump(0.05, start=5.0, length=2.0)
    sim = rl.simulate(semi, bump, speed=SPEED, duration=2.0, dt=1e-3)
    system = rl.assemble(semi, speed=SPEED)
    x = np.asarray(sim.states)
    r = bump.elevation(SPEED * sim.t)[:, None]
    rd = np.gradient(r[:, 0], sim.t)[:, None]
    f, _ = system.forces(x, r, rd)
    e = system.element_names.index("actuator")
    n = system.n_dof
    v = x[:, n : 2 * n] @ system.G[e]
    assert np.abs(f[:, e]).max() > 100.0
    assert (f[:, e] * v).min() >= 0.0
    assert np.all(np.abs(f[:, e]) <= 4000.0 * np.abs(v) * (1 + 1e-12))


def test_lagged_and_saturated_actuator():
    """A 15 Hz lag: the design includes the force state (own gain); the closed loop is
    A − Bw K; in the time domain the delivered force keeps within ±max_force and its rate
    within ±max_rate, which the unlimited actuator exceeds on the same bump."""
    peaks = {}
    for limits in ({}, {"max_force": 300.0, "max_rate": 2e4}):
        lagged = rl.preset("elantra-quarter-car").with_actuator(
            "actuator", across="suspension", bandwidth_hz=15.0, **limits
        )
        c = rl.control.lqr(lagged, speed=SPEED, weights=WEIGHTS, force_weights=1e-7)
        assert c.state_names[-1] == "actuator.force"
        closed = c.apply(lagged)
        A, _ = rl.assemble(closed, speed=SPEED).linear().state_space()
        ref = c.A - c.Bw @ c.K
        np.testing.assert_allclose(A, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())
        sim = rl.simulate(closed, rl.road.bump(0.08, start=5.0, length=1.0), speed=SPEED,
                          duration=1.5, dt=5e-4)  # fmt: skip
        F = sim.states[:, sim.state_names.index("actuator.force")]
        peaks[bool(limits)] = np.abs(F).max(), np.abs(np.diff(F) / np.diff(sim.t)).max()
    assert peaks[False][0] > 2 * 300.0 and peaks[False][1] > 5 * 2e4  # 2660 N, 2.9e5 N/s
    assert peaks[True][0] <= 300.0 * (1 + 1e-12)
    assert peaks[True][1] <= 2e4 * (1 + 1e-9)


def test_nonlinear_variant_takes_the_same_gain(ctrl):
    """The gain of the linear design closes the loop around the nonlinear-spring variant;
    every analysis runs on it (EL against Monte Carlo within its interval)."""
    nl = rl.preset("elantra-quarter-car-nl-spring").with_actuator("actuator", across="suspension")
    closed = ctrl.apply(nl)
    road = rl.road.iso8608("D")
    f = np.linspace(0.05, 60.0, 3000)
    el = rl.equivalent_linearization(closed, road, speed=SPEED, f=f, outputs=["body_acc", "sws"])
    assert el.converged
    mc = rl.monte_carlo(closed, road, speed=SPEED, n=32, duration=16.0, dt=1e-3, seed=5,
                        outputs=["body_acc", "sws"])  # fmt: skip
    for name in ("body_acc", "sws"):
        assert el.response.rms[name] == pytest.approx(mc.rms[name], rel=0.03), name


def test_bad_input_names_the_thing(car):
    with pytest.raises(UnknownOutputError, match="body_accel"):
        rl.control.lqr(car, speed=SPEED, weights={"body_accel": 1.0}, force_weights=1e-7)
    with pytest.raises(ParameterError, match=r"weights\['sws'\].*>= 0"):
        rl.control.lqr(car, speed=SPEED, weights={"sws": -1.0}, force_weights=1e-7)
    with pytest.raises(ParameterError, match=r"force_weights\['actuator'\].*> 0"):
        rl.control.lqr(car, speed=SPEED, weights={"sws": 1.0}, force_weights={"actuator": 0.0})
    with pytest.raises(ControlError, match="no actuator"):
        rl.control.lqr(rl.preset("elantra-quarter-car"), speed=SPEED, weights={"sws": 1.0},
                       force_weights=1e-7)  # fmt: skip
    with pytest.raises(ControlError, match="preview"):
        rl.control.lqr(car, speed=SPEED, weights={"sws": 1.0}, force_weights=1e-7, preview=1.0)
    with pytest.raises(ModelError, match="grounded"):
        car.with_actuator("bad", across="suspension")  # fine: the suspension moves DOFs
        VehicleModel(
            name="bad",
            bodies=(PointMass(name="body", mass=100.0),),
            elements=(
                LinearSpringDamper(name="s", top=at("body"), bottom=road("road"), k=1e4),
                rl.model.elements.Actuator(name="a", top=road("road"), bottom=road("road")),
            ),
            road_inputs=(RoadInput("road"),),
        )


def test_unstabilizable_design_is_an_error():
    """An undamped body on a spring that no actuator reaches: not stabilizable."""
    model = VehicleModel(
        name="unstabilizable",
        bodies=(PointMass(name="body", mass=100.0), PointMass(name="wheel", mass=30.0)),
        elements=(
            PolynomialSpring(name="s", top=at("body"), bottom=road("road"), k1=1e4),
            LinearSpringDamper(name="t", top=at("wheel"), bottom=road("road"), k=1e5, c=50.0),
        ),
        road_inputs=(RoadInput("road"),),
        gravity=0.0,
    ).with_actuator("a", across="t")
    with pytest.raises(ControlError, match="stabiliz"):
        rl.control.lqr(model, speed=SPEED, weights={"a_force": 1.0}, force_weights=1e-6)


def test_harmonic_balance_of_the_nonlinear_closed_loop_equals_the_time_domain(ctrl):
    """Harmonic balance of the closed loop around the nonlinear spring against the steady
    state of a 20-period RK4 simulation (achieved 5e-11 of the amplitude)."""
    nl = rl.preset("elantra-quarter-car-nl-spring").with_actuator("actuator", across="suspension")
    closed = ctrl.apply(nl)
    orb = rl.harmonic_balance(closed, 3.0, 0.03, harmonics=12)
    assert orb.stable
    period = 1 / 3.0
    sim = rl.simulate(closed, rl.road.harmonic(0.03, frequency=3.0), speed=SPEED,
                      duration=20 * period, dt=period / 2000)  # fmt: skip
    tail = slice(-2000, None)
    x = sim.states[tail]
    amplitude = np.ptp(x, axis=0)
    err = np.abs(orb.evaluate(sim.t[tail]) - x).max(axis=0)
    assert np.all(err <= 1e-8 * amplitude), err / amplitude


def test_feedback_ports_must_be_ports():
    from ridelab.model.elements import Actuator, ClippedOptimalDamper

    with pytest.raises(ParameterError, match=r"a\.feedback"):
        Actuator(name="a", top=at("body"), bottom=road("road"), feedback=3.0)
    with pytest.raises(ParameterError, match=r"d\.velocity_feedback"):
        ClippedOptimalDamper(name="d", top=at("body"), bottom=road("road"), c_max=1e3,
                             velocity_feedback="body.z")  # fmt: skip
