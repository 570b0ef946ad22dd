"""Every element type passes one shared contract (STYLE 10)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ridelab.model import ELEMENT_TYPES, GaussianStats, at, road
from ridelab.model.elements import (
    Actuator,
    BoucWenSpring,
    ClippedOptimalDamper,
    CubicSpringDamper,
    LaggedActuator,
    LinearSpringDamper,
    PIDActuator,
    PolynomialDamper,
    PolynomialSpring,
    SemiActiveDamper,
    SemiActiveMRDamper,
    SpencerMRDamper,
    Tyre,
)

TOP, BOT = at("body"), road("road")

#: a representative instance of every element type, without preload (zero force at rest)
SAMPLES = {
    LinearSpringDamper: LinearSpringDamper(name="e", top=TOP, bottom=BOT, k=2e4, c=1500.0),
    PolynomialSpring: PolynomialSpring(name="e", top=TOP, bottom=BOT, k1=2e4, k2=-7e4, k3=3e6),
    PolynomialDamper: PolynomialDamper(
        name="e", top=TOP, bottom=BOT, c1=1400.0, c2=-500.0, c3=20.0, c1_bump=1800.0
    ),
    CubicSpringDamper: CubicSpringDamper(name="e", top=TOP, bottom=BOT, k3=5e6, c=30.0),
    Tyre: Tyre(name="e", top=TOP, bottom=BOT, k=2e5, k_cubic=1e5, c=100.0, lift_off=False),
    BoucWenSpring: BoucWenSpring(
        name="e", top=TOP, bottom=BOT, k=2e4, c=1500.0, alpha=0.5, beta=50.0, gamma=50.0
    ),
    SpencerMRDamper: SpencerMRDamper(name="e", top=TOP, bottom=BOT, voltage=1.0),
    SemiActiveDamper: SemiActiveDamper(
        name="e", top=TOP, bottom=BOT, c_min=300.0, c_max=4000.0, c_sky=2500.0
    ),
    PIDActuator: PIDActuator(name="e", top=TOP, bottom=BOT, kp=2e3, ki=50.0, kd=300.0),
    SemiActiveMRDamper: SemiActiveMRDamper(name="e", top=TOP, bottom=BOT),
    Actuator: Actuator(name="e", top=TOP, bottom=BOT, max_force=1e3),
    LaggedActuator: LaggedActuator(
        name="e", top=TOP, bottom=BOT, bandwidth_hz=10.0, max_force=1e3, max_rate=1e5
    ),
    ClippedOptimalDamper: ClippedOptimalDamper(
        name="e", top=TOP, bottom=BOT, c_min=300.0, c_max=4000.0
    ),
}


def test_every_element_type_has_a_sample_and_a_unique_type_code():
    assert set(SAMPLES) == set(ELEMENT_TYPES)
    codes = [t.type_code for t in ELEMENT_TYPES]
    assert len(set(codes)) == len(codes)


@pytest.fixture(params=list(SAMPLES.values()), ids=lambda e: type(e).__name__)
def element(request):
    return request.param


def test_zero_force_and_rate_at_rest(element):
    z0 = element.rest_states(0.0)
    assert float(element.force(0.0, 0.0, z0)) == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(element.state_rate(0.0, 0.0, z0), 0.0)
    assert element.static_force(0.0) == pytest.approx(0.0, abs=1e-12)


def test_vectorized_shapes_and_dtypes(element):
    d = np.linspace(-0.02, 0.02, 5)
    v = np.linspace(0.3, -0.3, 5)
    z = np.zeros((5, element.n_states)) + np.array([element.rest_states(x) for x in d])
    f = element.force(d, v, z)
    assert f.shape == (5,) and f.dtype == np.float64
    assert element.state_rate(d, v, z).shape == (5, element.n_states)
    row = element.parameter_row()
    assert row.ndim == 1 and not np.any(np.isnan(row))  # inf encodes "no limit"


def test_tangent_equals_finite_differences(element):
    d, v = 0.013, -0.21
    z = element.rest_states(d) + 0.002 * np.arange(1, element.n_states + 1)
    lin = element.tangent(d, v, z)
    h = 1e-6
    fd_k = (element.force(d + h, v, z) - element.force(d - h, v, z)) / (2 * h)
    fd_c = (element.force(d, v + h, z) - element.force(d, v - h, z)) / (2 * h)
    assert lin.k == pytest.approx(float(fd_k), rel=1e-5, abs=1e-6)
    assert lin.c == pytest.approx(float(fd_c), rel=1e-5, abs=1e-6)
    assert lin.f0 == pytest.approx(float(element.force(d, v, z)), rel=1e-12, abs=1e-9)
    for j in range(element.n_states):
        dz = np.zeros(element.n_states)
        dz[j] = h
        fd = (element.force(d, v, z + dz) - element.force(d, v, z - dz)) / (2 * h)
        assert lin.kz[j] == pytest.approx(float(fd), rel=1e-5, abs=1e-6)
        rv = (element.state_rate(d, v + h, z) - element.state_rate(d, v - h, z)) / (2 * h)
        assert np.allclose(lin.rate_v, rv, rtol=1e-4, atol=1e-6)


def test_equivalent_linear_at_tiny_amplitude_equals_tangent(element):
    d0, v0 = 0.01, 0.05
    z0 = element.rest_states(d0)
    n = 2 + element.n_states
    mean = np.concatenate([[d0, v0], z0])
    cov = np.diag(np.concatenate([[1e-6, 1e-6], np.full(element.n_states, 1e-6)])) ** 2
    el = element.equivalent_linear(GaussianStats(mean=mean, cov=cov[:n, :n]))
    tan = element.tangent(d0, v0, z0)
    assert el.k == pytest.approx(tan.k, rel=1e-3, abs=1e-6)
    assert el.c == pytest.approx(tan.c, rel=1e-3, abs=1e-6)
    assert el.f0 == pytest.approx(tan.f0, rel=1e-6, abs=1e-6)


@pytest.mark.parametrize(
    "element", [e for e in SAMPLES.values() if e.passive], ids=lambda e: type(e).__name__
)
def test_passive_elements_dissipate(element):
    for amp, omega in [(0.005, 2 * np.pi * 1.0), (0.03, 2 * np.pi * 8.0)]:
        # energy dissipated per cycle is π·a²·Im N >= 0
        assert element.describing_function(amp, omega).imag >= -1e-9


def test_describing_function_of_linear_part_is_k_plus_i_omega_c():
    e = SAMPLES[LinearSpringDamper]
    w = 2 * np.pi * 3.0
    for mean in (0.0, 0.02):
        N = e.describing_function(0.01, w, mean)
        assert N == pytest.approx(complex(2e4, w * 1500.0), rel=1e-13)


def test_describing_function_of_cubic_spring_is_the_one_harmonic_duffing_coefficient():
    # first harmonic of (k1·x + k3·x³) at x = a·cos is (k1 + (3/4)·k3·a²)·a  (closed form)
    a = 0.02
    e = CubicSpringDamper(name="e", top=TOP, bottom=BOT, k3=5e6, c=0.0)
    assert e.describing_function(a, 10.0).real == pytest.approx(0.75 * 5e6 * a**2, rel=1e-12)
    p = PolynomialSpring(name="e", top=TOP, bottom=BOT, k1=2e4, k3=-3e6)
    N = p.describing_function(a, 10.0)
    assert N.real == pytest.approx(2e4 + 0.75 * -3e6 * a**2, rel=1e-12)
    assert abs(N.imag) <= 1e-9 * abs(N.real)


def test_describing_function_with_internal_states_equals_the_linear_transfer_function():
    """Spencer's model with β = γ = 0 is linear: ż = A(ẋ − ẏ), so Z = A(X − Y),
    Y/X = (αA + k0 + iωc0)/(αA + k0 + iω(c0 + c1)) and N = k1 + iω·c1·Y/X. The AFT with the
    states on their periodic orbit (shooting) reproduces it, for either MR type."""
    for cls in (SpencerMRDamper, SemiActiveMRDamper):
        e = cls(name="e", top=TOP, bottom=BOT, beta=0.0, gamma=0.0, scale=2.0)
        al, c0, c1 = 2.0 * e.alpha_a, 2.0 * e.c0a, 2.0 * e.c1a
        k0, k1 = 2.0 * e.k0, 2.0 * e.k1
        for amp, w in [(0.01, 2 * np.pi * 0.5), (0.003, 2 * np.pi * 6.0)]:
            ratio = (al * e.A + k0 + 1j * w * c0) / (al * e.A + k0 + 1j * w * (c0 + c1))
            closed = k1 + 1j * w * c1 * ratio
            assert e.describing_function(amp, w, 0.004) == pytest.approx(closed, rel=1e-7)


def test_periodic_states_are_periodic():
    e = SAMPLES[SpencerMRDamper]
    amp, w = 0.01, 2 * np.pi * 1.5
    z = e.periodic_states(amp, w)
    assert z.shape == (256, 2)
    # one more period from the first phase returns to it (the slow internal displacement too)
    from scipy.integrate import solve_ivp

    def rhs(t, s):
        return e.state_rate(amp * np.cos(w * t), -amp * w * np.sin(w * t), s)

    end = solve_ivp(rhs, (0, 2 * np.pi / w), z[0], method="LSODA", rtol=1e-10, atol=1e-14)
    assert np.allclose(end.y[:, -1], z[0], rtol=0, atol=1e-8 * amp)


@pytest.mark.parametrize("amplitude, omega", [(0.0, 1.0), (-0.01, 1.0), (0.01, 0.0)])
def test_describing_function_rejects_bad_amplitude_and_frequency(amplitude, omega):
    from ridelab.errors import ParameterError

    with pytest.raises(ParameterError, match="amplitude|omega"):
        SAMPLES[BoucWenSpring].describing_function(amplitude, omega)


def test_reference_laws_are_the_compiled_laws_on_arrays(element):
    """``force``/``state_rate`` evaluate the element's compiled law itself (one definition):
    the vectorized call equals the law called point by point on Python floats."""
    rng = np.random.default_rng(5)
    d, v = rng.uniform(-0.05, 0.05, 7), rng.uniform(-1.0, 1.0, 7)
    z = element.rest_states(d) + rng.uniform(-0.01, 0.01, (7, element.n_states))
    ys, vs = rng.uniform(-0.02, 0.02, 7), rng.uniform(-0.5, 0.5, 7)
    kw = {"y": ys, "ydot": vs} if element.control else {}
    f = element.force(d, v, z, speed=7.0, static=-0.01, **kw)
    rate = element.state_rate(d, v, z, **kw)
    row = element.parameter_row(speed=7.0, static=-0.01).tolist()
    for i in range(7):
        sens = (ys[i], vs[i]) if element.control else (0.0, 0.0)
        out = element.law(*row, d[i], v[i], *sens, *z[i])
        assert f[i] == out[0]
        if element.n_states:
            assert np.array_equal(rate[i], np.array(out[1:], float))


def test_shared_laws_are_written_once():
    from ridelab.model.elements import ELEMENT_KINDS
    from ridelab.model.elements.boucwen import bouc_wen_rate
    from ridelab.model.elements.mr import spencer_core

    kinds = {k.cls: k for k in ELEMENT_KINDS}
    for cls in (SpencerMRDamper, SemiActiveMRDamper):
        assert "def spencer_core(" in kinds[cls].source
        assert "spencer_core" in kinds[cls].law.__code__.co_names
    assert "bouc_wen_rate" in kinds[BoucWenSpring].law.__code__.co_names
    assert "def bouc_wen_rate(" in kinds[BoucWenSpring].source
    assert callable(spencer_core) and callable(bouc_wen_rate)
    # the branch helpers are part of the source a compiled-code cache hashes
    assert "def _select(" in kinds[Tyre].source


@settings(max_examples=25, deadline=None)
@given(
    k1=st.floats(0, 1e5),
    k2=st.floats(-1e6, 1e6),
    k3=st.floats(-1e7, 1e7),
    d=st.floats(-0.05, 0.05),
)
def test_polynomial_spring_tangent_property(k1, k2, k3, d):
    e = PolynomialSpring(name="e", top=TOP, bottom=BOT, k1=k1, k2=k2, k3=k3)
    assert e.tangent(d).k == pytest.approx(k1 + 2 * k2 * d + 3 * k3 * d * d, rel=1e-12, abs=1e-9)


def test_bouc_wen_gauss_hermite_matches_wen_closed_form():
    e = BoucWenSpring(name="e", top=TOP, bottom=BOT, k=1.0, alpha=0.5, beta=60.0, gamma=20.0)
    sv, su, rho = 0.15, 0.006, 0.4
    cvu = np.array([[sv**2, rho * sv * su], [rho * sv * su, su**2]])
    cov = np.zeros((3, 3))
    cov[1:, 1:] = cvu
    cov[0, 0] = 1e-4
    closed = e.equivalent_linear(GaussianStats(mean=np.zeros(3), cov=cov))
    ce, ke = e.wen_coefficients(sv, su, rho * sv * su)
    assert closed.rate_v[0] == pytest.approx(-ce) and closed.rate_z[0, 0] == pytest.approx(-ke)
    # the generic quadrature path (forced by a negligible non-zero mean) agrees with Wen
    quad = e.equivalent_linear(GaussianStats(mean=np.array([0, 1e-9 * sv, 0.0]), cov=cov))
    assert quad.rate_v[0] == pytest.approx(-ce, rel=1e-6)
    assert quad.rate_z[0, 0] == pytest.approx(-ke, rel=1e-6)


def test_bouc_wen_dimensionless_form_equals_scaled_displacement_form():
    D = 0.1
    a = BoucWenSpring(name="e", top=TOP, bottom=BOT, k=1.0, alpha=-0.3, beta=0.5, gamma=0.5, D=D)
    b = BoucWenSpring(name="e", top=TOP, bottom=BOT, k=1.0, alpha=-0.3, beta=0.5 / D, gamma=0.5 / D)
    v, u = np.array([0.3, -0.2]), np.array([[0.01], [-0.02]])
    assert np.allclose(a.state_rate(0, v, u), b.state_rate(0, v, u))
    # seed 003 eq 14 written in z = u/D
    z = u[:, 0] / D
    zdot = (v / D) * (1.0 - np.abs(z) * (0.5 * np.sign(v * z) + 0.5))
    assert np.allclose(a.state_rate(0, v, u)[:, 0], D * zdot)


def test_bouc_wen_loop_is_bounded_and_dissipative():
    e = SAMPLES[BoucWenSpring]
    N = e.describing_function(0.05, 2 * np.pi)
    # loop area: hysteretic part dissipates on top of the viscous damper
    assert N.imag > 2 * np.pi * e.c
    assert 0 < N.real < e.k


def test_tyre_lift_off_only_pushes():
    t = Tyre(name="t", top=TOP, bottom=BOT, k=2e5, c=100.0, lift_off=True)
    assert t.force(0.01, -1.0) == 0.0  # wheel above the road: no force
    assert t.force(-0.01, 30.0) == 0.0  # compressed but separating fast: cannot pull
    assert t.force(-0.01, 0.0) == pytest.approx(-2000.0)
    assert t.tangent(0.01).k == 0.0


def test_tyre_speed_polynomials():
    t = Tyre(name="t", top=TOP, bottom=BOT, k=199987.71, k_v1=-5501.6, k_v2=520.3612, k_v3=-19.12)
    v = 20.0
    assert t.stiffness_at(v) == pytest.approx(
        199987.71 - 5501.6 * v + 520.3612 * v**2 - 19.12 * v**3
    )
    assert t.parameter_row(speed=v)[0] == pytest.approx(t.stiffness_at(v))


@pytest.mark.parametrize("mu, sd", [(-0.01, 0.004), (-0.003, 0.01), (0.0, 0.01), (0.004, 0.01)])
def test_lift_off_tyre_equivalent_linear_closed_form_against_sampling(mu, sd):
    """The closed form of the linear undamped lift-off tyre (E[f], k_eq = E[∂f/∂δ]) against a
    seeded sample mean of 4e6 draws (its standard error is about 0.1 % here)."""
    from ridelab.model.elements.base import GaussianStats
    from ridelab.model.elements.tyre import Tyre
    from ridelab.model.ports import at

    tyre = Tyre(name="t", top=at("wheel"), bottom=at("road"), k=190000.0)
    st = GaussianStats(mean=np.array([mu, 0.0]), cov=np.diag([sd**2, 0.04]))
    lin = tyre.equivalent_linear(st)
    d = np.random.default_rng(3).normal(mu, sd, 4_000_000)
    f = tyre.force(d, np.zeros_like(d))
    assert lin.f0 == pytest.approx(f.mean(), rel=5e-3)
    assert lin.k == pytest.approx(np.mean((d - mu) * f) / sd**2, rel=5e-3)
    assert lin.c == 0.0
