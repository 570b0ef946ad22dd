"""Backbones of nonlinear normal modes (rl.nonlinear.backbone) against closed forms and
independent computations.

Oracles: the undamped Duffing oscillator ``m x'' + k x + k3 x³ = 0`` started at rest from
``x(0) = a`` is ``x(t) = a·cn(Ω t | μ)`` with ``Ω² = (k + k3 a²)/m`` and
``μ = k3 a² / (2 (k + k3 a²))`` (substitute into the ODE with ``cn'' = −cn (1 − 2μ + 2μ cn²)``);
its period is ``T = 4 K(μ)/Ω`` (scipy.special.ellipk), equivalently the energy integral
``T(a) = 4 ∫₀^{π/2} dθ / sqrt(k/m + (k3/m) a² (1 + sin²θ)/2)`` (``x = a sin θ`` in
``T = 4 ∫₀^a dx / ẋ(x)``, scipy.integrate.quad), and its Fourier series is that of cn
(Abramowitz & Stegun 16.23.2, the nome ``q = exp(−π K(1−μ)/K(μ))``). The energy is
``½ k a² + ¼ k3 a⁴`` at the turning point. A quarter car with linear springs has the flat
backbone at the eigenfrequencies of ``K φ = ω² M φ`` (scipy.linalg.eigh of the matrices
written from the preset's parameters); a nonlinear quarter car's orbit is checked by
integrating the conservative system over one period with scipy's DOP853.
"""

from __future__ import annotations

import doctest
import json

import matplotlib
import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import quad, solve_ivp
from scipy.special import ellipk

import ridelab as rl
import ridelab.nonlinear.modes as modes_module
from ridelab.errors import ModelError, ParameterError, ParameterTypeError
from ridelab.model import at
from ridelab.model.builders import forced_oscillator
from ridelab.nonlinear.forcing import HarmonicForce
from ridelab.nonlinear.modes import conservative_model
from ridelab.results.backbone import Backbone

matplotlib.use("Agg")

MASS, K1, K3 = 2.0, 3.0, 4.0  # kg, N/m, N/m³: (k3/k) a² = 3 at a = 1.5 m
A_MAX = 1.5


def duffing_period(a, m, k, k3):
    """Exact period (s) of ``m x'' + k x + k3 x³ = 0`` from rest at ``x = a``."""
    a = np.asarray(a, float)
    big = (k + k3 * a**2) / m
    mu = k3 * a**2 / (2 * (k + k3 * a**2))
    return 4 * ellipk(mu) / np.sqrt(big)


def duffing_period_quad(a, m, k, k3):
    """The same period by quadrature of the energy integral."""
    f = lambda th: 1.0 / np.sqrt(k / m + (k3 / m) * a**2 * (1 + np.sin(th) ** 2) / 2)  # noqa: E731
    return 4 * quad(f, 0.0, np.pi / 2, epsabs=1e-15, epsrel=1e-13)[0]


def cn_harmonics(a, m, k, k3, n_odd):
    """Amplitudes of the harmonics 1, 3, 5, … of ``a·cn(Ω t | μ)`` (A&S 16.23.2)."""
    mu = k3 * a**2 / (2 * (k + k3 * a**2))
    K, Kp = ellipk(mu), ellipk(1 - mu)
    q = np.exp(-np.pi * Kp / K)
    n = np.arange(n_odd)
    return a * 2 * np.pi / (np.sqrt(mu) * K) * q ** (n + 0.5) / (1 + q ** (2 * n + 1))


@pytest.fixture(scope="module")
def duffing():
    return forced_oscillator("duffing", mass=MASS, k1=K1, k3=K3, c=0.3)


@pytest.fixture(scope="module")
def bb(duffing):
    return rl.nonlinear.backbone(duffing, start=1e-5, stop=A_MAX, harmonics=16)


def test_the_period_oracle_two_ways_and_in_the_time_domain():
    for a in (0.1, 0.7, 1.5):
        T = duffing_period(a, MASS, K1, K3)
        assert abs(duffing_period_quad(a, MASS, K1, K3) / T - 1) < 1e-13
        sol = solve_ivp(lambda t, y: [y[1], -(K1 * y[0] + K3 * y[0] ** 3) / MASS], (0, T),
                        [a, 0.0], method="DOP853", rtol=1e-13, atol=1e-14)  # fmt: skip
        assert np.allclose(sol.y[:, -1], [a, 0.0], atol=1e-9)


def test_duffing_backbone_is_the_exact_elliptic_period(bb):
    assert bb.termination == "reached stop" and bb.converged.all()
    assert bb.amplitude[-1] == pytest.approx(A_MAX, rel=1e-12)
    assert K3 / K1 * bb.amplitude.max() ** 2 >= 1.0
    assert len(bb) >= 10 and np.all(np.diff(bb.amplitude) > 0)
    err = np.abs(bb.period / duffing_period(bb.amplitude, MASS, K1, K3) - 1)
    # measured 4e-13, and 5e-11 at the first point: there the linear mode already meets the
    # residual tolerance 1e-10 (the shift (3/8)(k3/k)a² = 5e-11 is below it)
    assert err.max() < 2e-10  # the brief asks for 1e-8
    assert err[1:].max() < 2e-12
    assert np.all(np.diff(bb.frequency_hz) > 0)  # hardening
    assert np.abs(bb.unfolding).max() < 1e-12  # the unfolding damping vanishes


def test_duffing_backbone_starts_at_the_linear_frequency(bb):
    f_lin = np.sqrt(K1 / MASS) / (2 * np.pi)
    assert bb.linear_frequency_hz == pytest.approx(f_lin, rel=1e-13)
    assert abs(bb.frequency_hz[0] / f_lin - 1) < 1e-9  # (3/8)(k3/k) a² = 5e-11 at 1e-5 m


def test_duffing_orbits_are_cn_with_constant_energy(bb):
    a = bb.amplitude
    E = 0.5 * K1 * a**2 + 0.25 * K3 * a**4
    assert np.max(np.abs(bb.energy / E - 1)) < 3e-10  # measured 4e-11 (the first point)
    assert bb.energy_variation.max() < 5e-10  # measured 7e-11
    assert np.allclose(bb.peak["mass.z"], a, rtol=1e-12)  # the turning point is the peak
    assert np.allclose(bb.peak["disp"], a, rtol=1e-12)
    h = bb.harmonics["mass.z"]
    for i in (len(bb) // 2, len(bb) - 1):
        exact = cn_harmonics(a[i], MASS, K1, K3, 8)
        assert np.allclose(h[i, 1::2], exact, rtol=0, atol=3e-12 * a[i])  # measured 5e-13
        assert np.all(np.abs(h[i, 0::2]) < 1e-13 * a[i])  # no even harmonics, no mean
    # velocity and the orbit in time: x(0) = a, ẋ(0) = 0, x(T/2) = −a
    x = bb.evaluate(-1, [0.0, bb.period[-1] / 2], ["mass.z", "mass.z_dot"])
    assert np.allclose(x, [[a[-1], 0.0], [-a[-1], 0.0]], atol=1e-10)


def test_softening_duffing_backbone_bends_left():
    soft = forced_oscillator("soft", mass=1.0, k1=1.0, k3=-0.5, c=0.1)
    bb = rl.nonlinear.backbone(soft, start=1e-4, stop=1.0, harmonics=24)
    err = np.abs(bb.period / duffing_period(bb.amplitude, 1.0, 1.0, -0.5) - 1)
    assert err.max() < 1e-11  # measured 2e-12; (|k3|/k) a² = 0.5, the separatrix at a² = 2
    assert np.all(np.diff(bb.frequency_hz) < 0)


def test_linear_quarter_car_backbones_are_flat_at_the_modes():
    car = rl.preset("elantra-quarter-car")
    ms, mu, ks, kt = 214.65, 21.46, 12394.0, 123940.0
    w = np.sqrt(sla.eigh(np.array([[ks, -ks], [-ks, ks + kt]]), np.diag([ms, mu]),
                         eigvals_only=True)) / (2 * np.pi)  # fmt: skip
    for mode, lead in ((0, "body.z"), (1, "wheel.z")):
        bb = rl.nonlinear.backbone(car, mode, start=1e-4, stop=0.05)
        assert bb.leading_dof == lead and bb.termination == "reached stop"
        assert bb.linear_frequency_hz == pytest.approx(w[mode], rel=1e-12)
        assert np.max(np.abs(bb.frequency_hz / w[mode] - 1)) < 1e-9  # measured 1.2e-10
        assert bb.energy_variation.max() < 1e-9
        assert np.max(np.abs(bb.peak[lead] / bb.amplitude - 1)) < 1e-9


def test_nonlinear_quarter_car_orbit_closes_in_the_time_domain():
    qc = rl.preset("bifurcation-quarter-car")
    bb = rl.nonlinear.backbone(qc, 0, start=1e-3, stop=0.1, outputs=["sws", "dtl"])
    assert bb.termination == "reached stop"
    assert bb.frequency_hz[-1] < bb.frequency_hz[0]  # the softening suspension spring
    system = rl.assemble(conservative_model(qc), require_stable=False)
    x0 = bb.evaluate(-1, 0.0)[0]
    r = np.zeros(system.n_road)
    sol = solve_ivp(lambda t, x: system.rhs(t, x, r, r), (0.0, bb.period[-1]), x0,
                    method="DOP853", rtol=1e-12, atol=1e-13)  # fmt: skip
    amp = np.sqrt(np.sum(bb.coefficients[-1, 1:] ** 2, axis=0))
    assert np.max(np.abs(sol.y[:, -1] - x0) / amp) < 2e-11  # measured 2e-12
    assert bb.energy_variation.max() < 1e-9  # measured 1.6e-10
    # the energy from the preset's laws in closed form (absolute DOFs, gravity −m g):
    # V = ks1 d²/2 + ks3 d⁴/4 (d = body − wheel) + kH1 w²/2 + kH3 w⁴/4 + g (m2 z + m1 w)
    from scipy.optimize import fsolve

    g, m2, m1 = 9.81, 250.0, 40.0

    def grad(q):
        d, w = q[0] - q[1], q[1]
        fs, ft = 2e5 * d - 3e5 * d**3, 8e5 * w + 1.6e5 * w**3
        return [fs + g * m2, -fs + ft + g * m1]

    def potential(q):
        d, w = q[0] - q[1], q[1]
        return (1e5 * d**2 - 0.75e5 * d**4 + 4e5 * w**2 + 0.4e5 * w**4
                + g * (m2 * q[0] + m1 * q[1]))  # fmt: skip

    q_s = fsolve(grad, [0.0, 0.0], xtol=1e-14)
    assert np.allclose(q_s, system.x_static[:2], rtol=1e-10)
    for i in (len(bb) // 2, len(bb) - 1):
        x = bb.evaluate(i, 0.0)[0]
        E = 0.5 * (m2 * x[2] ** 2 + m1 * x[3] ** 2) + potential(x[:2]) - potential(q_s)
        assert bb.energy[i] == pytest.approx(E, rel=2e-10)  # measured 3e-11


def test_conservative_model_zeroes_the_damping_only():
    car = rl.preset("elantra-quarter-car-nl-damper")
    cons = conservative_model(car)
    assert cons.name == "elantra-quarter-car-nl-damper-undamped"
    for path in ("suspension_damper.c1", "suspension_damper.c2", "tyre.c"):
        assert cons.get(path) == 0.0 and car.get(path) != 0.0
    assert cons.get("suspension.k1") == car.get("suspension.k1")
    assert cons.get("tyre.k") == car.get("tyre.k")


def test_backbone_errors():
    duff = forced_oscillator("d", k1=1.0, k3=1.0, c=0.1)
    with pytest.raises(ParameterTypeError, match="stop = None"):
        rl.nonlinear.backbone(duff)
    with pytest.raises(ParameterError, match="stop = 0.1: must differ"):
        rl.nonlinear.backbone(duff, start=0.1, stop=0.1)
    with pytest.raises(ParameterError, match="start = -0.1"):
        rl.nonlinear.backbone(duff, start=-0.1, stop=0.1)
    with pytest.raises(ParameterError, match="mode = 1: must be in 0"):
        rl.nonlinear.backbone(duff, 1, stop=0.1)
    with pytest.raises(ParameterError, match="dof = 'wheel.z'"):
        rl.nonlinear.backbone(duff, stop=0.1, dof="wheel.z")
    with pytest.raises(ModelError, match="not stable in this mode"):
        rl.nonlinear.backbone(forced_oscillator("u", k1=-1.0, k3=0.0), stop=0.1)
    bw = [p for p in rl.presets() if any(type(e).__name__ == "BoucWenSpring"
                                          for e in rl.preset(p).elements)]  # fmt: skip
    assert bw
    with pytest.raises(ModelError, match=r"element '\w+' \(BoucWenSpring\): has no undamped"):
        rl.nonlinear.backbone(rl.preset(bw[0]), stop=0.01)
    with pytest.raises(ModelError, match="state-dependent mass"):
        conservative_model(rl.preset("elantra-quarter-car-nl-sprung-mass"))


def test_backbone_reports_progress_in_amplitude(duffing):
    events = []
    bb = rl.nonlinear.backbone(duffing, start=0.01, stop=0.5, harmonics=8,
                               progress=events.append)  # fmt: skip
    assert len(events) == len(bb) - 1 and {e.task for e in events} == {"backbone"}
    assert events[-1].total == pytest.approx(0.49) and events[-1].unit == "m"
    assert events[-1].done == pytest.approx(0.49)
    assert np.all(np.diff([e.done for e in events]) > 0)


def test_backbone_protocol_and_plot(bb, tmp_path):
    assert isinstance(bb, Backbone)
    ds = bb.to_xarray()
    assert ds["frequency_hz"].attrs["units"] == "Hz" and ds["energy"].attrs["units"] == "J"
    assert ds["amplitude"].attrs["units"] == "m"
    assert ds["state.mass.z.peak"].attrs["units"] == "m"
    assert np.allclose(ds["state.mass.z.harmonics"].values, bb.harmonics["mass.z"])
    df = bb.to_dataframe()
    assert "frequency_hz [Hz]" in df.columns and len(df) == len(bb) * (bb.n_harmonics + 1)
    s = json.loads(json.dumps(bb.summary()))
    assert s["analysis"] == "backbone" and s["leading_dof"] == "mass.z"
    assert s["linear_frequency_hz"] == pytest.approx(bb.linear_frequency_hz)
    fig = bb.plot()
    ax = fig.axes[0]
    assert ax.get_xlabel() == "orbit frequency [Hz]"
    assert ax.get_ylabel() == "amplitude of mass.z [m]"
    x, y = ax.get_lines()[0].get_data()
    assert np.allclose(x, bb.frequency_hz) and np.allclose(y, bb.amplitude)
    fig2 = bb.plot(["mass.z_dot"])
    assert "[m/s]" in fig2.axes[0].get_ylabel()
    fig.savefig(tmp_path / "backbone.png")
    with pytest.raises(rl.errors.UnknownOutputError, match="'nope'"):
        bb.plot("nope")


def test_branch_overlay_draws_the_backbone_through_the_resonance_peak():
    duff = forced_oscillator("duffing", k1=1.0, k3=0.1, c=0.02)
    f0 = 1.0 / (2 * np.pi)
    force = HarmonicForce(at("mass"), 0.05, np.pi / 2)
    br = rl.continuation(duff, "excitation.frequency_hz", 0.9 * f0, 1.4 * f0,
                         excitation=force, harmonics=7)  # fmt: skip
    bb = rl.nonlinear.backbone(duff, start=1e-3, stop=3.0, harmonics=12)
    # lightly damped: the resonance peak lies on the backbone (its frequency there)
    i = int(np.argmax(br.harmonics["disp"][:, 1]))
    a_peak = br.harmonics["disp"][i, 1]
    f_bb = np.interp(a_peak, bb.harmonics["disp"][:, 1], bb.frequency_hz)
    assert abs(br.values[i] / f_bb - 1) < 1e-3  # measured 1.9e-4 (damping ratio 0.01)
    fig = br.plot("disp", overlay=bb, quantity="harmonic:1")
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "backbone, mode 0 (undamped)" in labels
    line = next(ln for ln in ax.get_lines() if ln.get_label().startswith("backbone"))
    assert np.allclose(line.get_xdata(), bb.frequency_hz)
    assert np.allclose(line.get_ydata(), bb.harmonics["disp"][:, 1])
    amp_branch = rl.continuation(duff, "excitation.amplitude", 0.01, 0.05,
                                 excitation=force, frequency_hz=1.1 * f0,
                                 harmonics=5)  # fmt: skip
    with pytest.raises(ParameterError, match="frequency-response branch"):
        amp_branch.plot("disp", overlay=bb)


def test_docstring_example():
    result = doctest.testmod(modes_module, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


def test_damped_backbone_gives_the_modal_damping_ratio():
    """Extended periodic motion concept: exact for a linear oscillator; for a cubic damper
    ``c3 ẋ³`` the first-harmonic energy balance ``ξ = (3/4) c3 ω² a² / m`` (an
    approximation, O(c3²) off)."""
    lin = forced_oscillator("lin", mass=2.0, k1=3.0, k3=0.0, c=0.3)
    bb = rl.nonlinear.backbone(lin, start=1e-3, stop=1.0, damped=True)
    assert bb.damped and bb.termination == "reached stop"
    zeta = 0.3 / (2 * np.sqrt(2.0 * 3.0))
    assert np.max(np.abs(bb.damping_ratio / zeta - 1)) < 5e-10  # measured 7e-11
    assert np.max(np.abs(bb.frequency_hz / bb.linear_frequency_hz - 1)) < 5e-10
    from ridelab.model import road
    from ridelab.model.bodies import PointMass
    from ridelab.model.elements import LinearSpringDamper, PolynomialDamper
    from ridelab.model.vehicle import RoadInput, VehicleModel

    top, ground = at("mass"), road("ground")
    c3 = 0.02
    cubic = VehicleModel(
        name="cubic-damper", bodies=(PointMass(name="mass", mass=1.0),),
        elements=(LinearSpringDamper(name="spring", top=top, bottom=ground, k=1.0),
                  PolynomialDamper(name="damper", top=top, bottom=ground, c3=c3)),
        road_inputs=(RoadInput("ground"),), gravity=0.0,
    )  # fmt: skip
    bb = rl.nonlinear.backbone(cubic, start=1e-2, stop=2.0, damped=True)
    assert bb.outputs == () and bb.termination == "reached stop"
    w = 2 * np.pi * bb.frequency_hz
    balance = 0.75 * c3 * w**2 * bb.amplitude**2
    assert np.max(np.abs(-bb.unfolding / balance - 1)) < 1e-3  # measured 1.9e-4
    # the conservative backbone of the same model: no damping left
    assert np.abs(rl.nonlinear.backbone(cubic, stop=2.0).damping_ratio).max() < 1e-12
