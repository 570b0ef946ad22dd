"""Contract: the compiled element laws (the registry's ``law``, compiled by numba) equal the
python ``force``/``state_rate`` of every element type (reference and compiled backends
agree)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from ridelab.model import at
from ridelab.model.elements import (
    ELEMENT_KINDS,
    ELEMENT_TYPES,
    Actuator,
    BoucWenSpring,
    ClippedOptimalDamper,
    CubicSpringDamper,
    LaggedActuator,
    LinearSpringDamper,
    PolynomialDamper,
    PolynomialSpring,
    SpencerMRDamper,
    Tyre,
)
from ridelab.model.elements.control import (
    CONTROL_ELEMENT_TYPES,
    PIDActuator,
    SemiActiveDamper,
    SemiActiveMRDamper,
)

T, B = at("body"), at("wheel")

EXAMPLES = {
    LinearSpringDamper: LinearSpringDamper(name="e", top=T, bottom=B, k=2e4, c=1500.0),
    PolynomialSpring: PolynomialSpring(
        name="e", top=T, bottom=B, k0=-2316.4, k1=12394.0, k2=-73696.0, k3=3170400.0
    ),
    PolynomialDamper: PolynomialDamper(
        name="e", top=T, bottom=B, c1=1385.4, c2=-524.28, c3=40.0, c1_bump=900.0, c2_bump=300.0
    ),
    CubicSpringDamper: CubicSpringDamper(name="e", top=T, bottom=B, k3=1e6, c=30.0),
    Tyre: Tyre(
        name="e",
        top=T,
        bottom=B,
        k=2e5,
        k_cubic=1e6,
        c=200.0,
        k_v1=-5501.6,
        k_v2=520.36,
        c_v1=-30.11,
        lift_off=True,
    ),
    BoucWenSpring: BoucWenSpring(
        name="e",
        top=T,
        bottom=B,
        k=2e4,
        c=1000.0,
        alpha=0.6,
        A=1.0,
        beta=50.0,
        gamma=30.0,
        n=1.0,
    ),
    SpencerMRDamper: SpencerMRDamper(name="e", top=T, bottom=B, voltage=1.5, x0=0.01),
    SemiActiveDamper: SemiActiveDamper(
        name="e", top=T, bottom=B, c_min=300.0, c_max=4000.0, c_sky=2500.0, c_ground=500.0
    ),
    PIDActuator: PIDActuator(name="e", top=T, bottom=B, kp=1e4, ki=2e3, kd=800.0, f_max=1500.0),
    SemiActiveMRDamper: SemiActiveMRDamper(name="e", top=T, bottom=B, x0=0.01, c_sky=3000.0),
    Actuator: Actuator(name="e", top=T, bottom=B, max_force=800.0, feedback=T * 2e4,
                       velocity_feedback=T * 1500.0),  # fmt: skip
    LaggedActuator: LaggedActuator(name="e", top=T, bottom=B, bandwidth_hz=12.0,
                                   max_force=800.0, max_rate=5e4, own_gain=0.3,
                                   feedback=T * 2e4, velocity_feedback=B * -900.0),  # fmt: skip
    ClippedOptimalDamper: ClippedOptimalDamper(name="e", top=T, bottom=B, c_min=200.0,
                                               c_max=3000.0, feedback=T * 2e4,
                                               velocity_feedback=T * 1500.0),  # fmt: skip
}
VARIANTS = [
    BoucWenSpring(
        name="e", top=T, bottom=B, k=1.0, alpha=-0.3, A=1.0, beta=0.5, gamma=0.5, n=1.0, D=0.1
    ),
    BoucWenSpring(
        name="e", top=T, bottom=B, k=3e4, alpha=0.5, A=1.2, beta=2e3, gamma=-500.0, n=2.5
    ),
    Tyre(name="e", top=T, bottom=B, k=2e5, c=100.0, lift_off=False),
    SemiActiveDamper(
        name="e", top=T, bottom=B, c_min=300.0, c_max=4000.0, c_sky=2500.0, on_off=True
    ),
    SpencerMRDamper(name="e", top=T, bottom=B, n=1.0),
    PIDActuator(name="e", top=T, bottom=B, kp=-3e3, kd=100.0),
]


def test_every_element_type_has_an_example():
    assert set(EXAMPLES) == set(ELEMENT_TYPES) | set(CONTROL_ELEMENT_TYPES)


#: the static deflection every law is evaluated about (only Bouc–Wen reads it)
STATIC = -0.05
_LAWS = {k.cls: (k, njit(error_model="numpy")(k.law)) for k in ELEMENT_KINDS}


def _compiled(e, d, v, z, y, ydot, speed):
    kind, law = _LAWS[type(e)]
    row = e.parameter_row(speed=speed, static=STATIC).astype(float)
    assert row.size == kind.n_params and len(z) == kind.n_states == e.n_states
    sens = (y, ydot) if kind.control else (0.0, 0.0)
    f, *rates = law(*row, d, v, *sens, *z)
    return f, np.array(rates)


def _reference(e, d, v, z, y, ydot, speed):
    zz = np.asarray(z, float) if e.n_states else None
    kw = {"y": y, "ydot": ydot} if e.control else {}
    f = float(e.force(d, v, zz, speed=speed, static=STATIC, **kw))
    rate = e.state_rate(d, v, zz, **kw) if e.n_states else np.zeros(0)
    return f, np.asarray(rate, float).reshape(-1)


states = st.tuples(
    st.floats(-0.08, 0.08),
    st.floats(-2.0, 2.0),
    st.floats(-0.02, 0.02),
    st.floats(-0.05, 0.05),
    st.floats(-0.05, 0.05),
    st.floats(-1.5, 1.5),
    st.floats(0.0, 30.0),
    st.floats(0.0, 2.5),
)


@pytest.mark.parametrize(
    "element", [*EXAMPLES.values(), *VARIANTS], ids=lambda e: f"{type(e).__name__}"
)
@settings(max_examples=60, deadline=None)
@given(s=states)
def test_compiled_force_equals_python_force(element, s):
    d, v, z1, z2, y, ydot, speed, volts = s
    z = [z1, z2][: element.n_states]
    if isinstance(element, SpencerMRDamper):
        z = [z1, d + z2]
    if isinstance(element, SemiActiveMRDamper):
        z = [z1, d + z2, volts]
    f_c, r_c = _compiled(element, d, v, z, y, ydot, speed)
    f_p, r_p = _reference(element, d, v, z, y, ydot, speed)
    scale = 1.0 + abs(f_p)
    assert abs(f_c - f_p) <= 1e-12 * scale + 1e-9 * scale, (f_c, f_p)
    np.testing.assert_allclose(r_c, r_p, rtol=1e-12, atol=1e-12)


def test_tyre_branches_and_zero_velocity_edge():
    t = EXAMPLES[Tyre]
    for d, v in [(-0.01, 0.0), (0.01, -1.0), (-0.001, 5.0), (0.0, 0.0)]:
        assert _compiled(t, d, v, [], 0, 0, 10.0)[0] == pytest.approx(
            float(t.force(d, v, speed=10.0)), abs=1e-12
        )
    sa = EXAMPLES[SemiActiveDamper]
    assert _compiled(sa, 0.01, 0.0, [], 0.0, 0.3, 0.0)[0] == 0.0
    assert float(sa.force(0.01, 0.0, ydot=0.3)) == 0.0


@pytest.mark.parametrize(
    "element", [EXAMPLES[SemiActiveDamper], EXAMPLES[PIDActuator]], ids=lambda e: type(e).__name__
)
def test_control_elements_pass_the_two_port_contract(element):
    """The shared contract of the model layer (STYLE 10), in the two-port view (sensor
    signals zero): zero force at rest, vectorized shapes, tangent = finite differences,
    equivalent-linear at tiny amplitude = tangent, dissipation of the passive ones."""
    from ridelab.model import GaussianStats

    z0 = element.rest_states(0.0)
    assert float(element.force(0.0, 0.0, z0)) == 0.0
    assert element.static_force(0.0) == 0.0
    d = np.linspace(-0.02, 0.02, 5)
    v = np.linspace(0.3, -0.3, 5)
    z = np.zeros((5, element.n_states))
    assert element.force(d, v, z).shape == (5,)
    assert element.state_rate(d, v, z).shape == (5, element.n_states)
    dd, vv = 0.013, -0.21
    zz = element.rest_states(dd) + 0.002
    lin = element.tangent(dd, vv, zz)
    h = 1e-6
    assert lin.k == pytest.approx(
        float((element.force(dd + h, vv, zz) - element.force(dd - h, vv, zz)) / (2 * h)), abs=1e-6
    )
    assert lin.c == pytest.approx(
        float((element.force(dd, vv + h, zz) - element.force(dd, vv - h, zz)) / (2 * h)),
        rel=1e-6,
        abs=1e-6,
    )
    n = 2 + element.n_states
    mean = np.concatenate([[0.01, 0.05], element.rest_states(0.01)])
    el = element.equivalent_linear(GaussianStats(mean=mean, cov=np.eye(n) * 1e-12))
    tan = element.tangent(0.01, 0.05, element.rest_states(0.01))
    assert el.k == pytest.approx(tan.k, abs=1e-6)
    assert el.c == pytest.approx(tan.c, rel=1e-3, abs=1e-6)
    if element.passive:
        assert element.describing_function(0.01, 2 * np.pi * 2.0).imag >= 0
    row = element.parameter_row()
    assert row.ndim == 1 and row.size == _LAWS[type(element)][0].n_params
