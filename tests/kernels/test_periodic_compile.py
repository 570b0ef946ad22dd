"""The periodic primitives after the compile-time work of issue 23: the right-hand side
compiled once per module (``rhs_once``) and called from ``evaluate``, ``jacobian``,
``monodromy`` and ``periodic`` (the tangent step a function of its own), checked against a
hand-written RK4 of the seed-002 quarter-car equations (Table 1 values, written here, not
read from the model), their analytic Jacobian, and finite differences of that hand RK4."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.kernels import codegen
from ridelab.kernels.records import Forcing, PeriodicOut
from ridelab.nonlinear.forcing import HarmonicRoad, period_samples

#: seed 002, Table 1 (the preset): m2, m1, ks1, ks3, cs1, cs3, kH1, kH3, cH, g
P = (250.0, 40.0, 2e5, 3e5, 250.0, 25.0, 8e5, 1.6e5, 100.0, 9.81)
F_HZ, AMP, STEPS = 4.0, 0.01, 200


def _rhs(x, r, rd):
    """The seed-002 equations (8), states [body z, wheel z, body ż, wheel ż]."""
    m2, m1, ks1, ks3, cs1, cs3, kh1, kh3, ch, g = P
    d, v = x[0] - x[1], x[2] - x[3]
    fs = ks1 * d - ks3 * d**3 - cs1 * v + cs3 * v**3
    dt = x[1] - r
    ft = kh1 * dt + kh3 * dt**3 + ch * (x[3] - rd)
    return np.array([x[2], x[3], (-fs - m2 * g) / m2, (fs - ft - m1 * g) / m1])


def _jac(x, r):
    """∂ẋ/∂x of :func:`_rhs`, analytic."""
    m2, m1, ks1, ks3, cs1, cs3, kh1, kh3, ch, g = P
    d, v = x[0] - x[1], x[2] - x[3]
    dfd = ks1 - 3.0 * ks3 * d * d
    dfv = -cs1 + 3.0 * cs3 * v * v
    kt = kh1 + 3.0 * kh3 * (x[1] - r) ** 2
    J = np.zeros((4, 4))
    J[0, 2] = J[1, 3] = 1.0
    J[2] = np.array([-dfd, dfd, -dfv, dfv]) / m2
    J[3] = np.array([dfd, -dfd - kt, dfv, -dfv - ch]) / m1
    return J


def _hand_period(x0, R, RD, h):
    """RK4 over one period on the samples R, RD (rows at the half steps)."""
    x = np.array(x0, float)
    for j in range(STEPS):
        n = 2 * j
        k1 = _rhs(x, R[n, 0], RD[n, 0])
        k2 = _rhs(x + 0.5 * h * k1, R[n + 1, 0], RD[n + 1, 0])
        k3 = _rhs(x + 0.5 * h * k2, R[n + 1, 0], RD[n + 1, 0])
        k4 = _rhs(x + h * k3, R[n + 2, 0], RD[n + 2, 0])
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return x


@pytest.fixture(scope="module")
def case():
    s = rl.assemble(rl.preset("bifurcation-quarter-car"), require_stable=False)
    R, RD, L = period_samples(s, HarmonicRoad(AMP), F_HZ, STEPS)
    return s, R, RD, L


def test_periodic_equals_a_hand_rk4(case):
    s, R, RD, L = case
    x0 = s.x_static + np.array([0.01, -0.005, 0.05, 0.1])
    T = 1.0 / F_HZ
    st, _, P_out, X, _, _, xl = s.kernel.periodic(x0, 2, STEPS, T, R, RD, L, record_from=0)
    hand1 = _hand_period(x0, R, RD, T / STEPS)
    hand2 = _hand_period(hand1, R, RD, T / STEPS)
    scale = np.array([0.01, 0.01, 0.1, 0.1])
    assert st == 0
    assert np.max(np.abs(P_out[1] - hand1) / scale) < 1e-12  # achieved ~1e-15
    assert np.max(np.abs(xl - hand2) / scale) < 1e-12
    # the tangent step (a compiled function of its own) moves the state as the plain step
    st, _, _, _, _, growth, xl2 = s.kernel.periodic(x0, 2, STEPS, T, R, RD, L, record_from=0,
                                                    lyapunov=True)  # fmt: skip
    assert st == 0 and np.array_equal(xl2, xl) and np.isfinite(growth).all()


def test_jacobian_and_evaluate_against_the_equations(case):
    s, R, RD, _ = case
    rng = np.random.default_rng(3)
    X = s.x_static + rng.normal(0.0, [0.01, 0.005, 0.1, 0.2], size=(6, 4))
    r, rd = R[:6], RD[:6]
    ok, XD, _ = s.kernel.evaluate(X, r, rd)
    want = np.array([_rhs(x, a[0], b[0]) for x, a, b in zip(X, r, rd, strict=True)])
    assert ok and np.allclose(XD, want, rtol=1e-13, atol=1e-12)
    J = s.kernel.jacobian(X, r, rd)
    for Ji, x, a in zip(J, X, r, strict=True):
        Jw = _jac(x, a[0])
        assert np.max(np.abs(Ji - Jw)) < 1e-5 * np.max(np.abs(Jw))  # central FD: ~1e-7


def test_monodromy_against_finite_differences_of_the_hand_rk4(case):
    s, R, RD, L = case
    x0 = s.x_static + np.array([0.01, -0.005, 0.05, 0.1])
    T, h = 1.0 / F_HZ, 1.0 / F_HZ / STEPS
    st, xT, Phi = s.kernel.monodromy(x0, STEPS, T, R, RD, L)
    assert st == 0
    assert np.max(np.abs(xT - _hand_period(x0, R, RD, h)) / [0.01, 0.01, 0.1, 0.1]) < 1e-12
    Pw = np.empty((4, 4))
    for c in range(4):
        e = np.zeros(4)
        e[c] = 1e-6 * max(1.0, abs(x0[c]))
        Pw[:, c] = (_hand_period(x0 + e, R, RD, h) - _hand_period(x0 - e, R, RD, h)) / (2 * e[c])
    assert np.max(np.abs(Phi - Pw)) < 1e-5 * np.max(np.abs(Pw))  # achieved ~1e-8


def test_the_right_hand_side_is_compiled_once_for_all_periodic_primitives(case):
    """A module executed from its source (no disk cache): after the primitives of a first HB
    and shooting call, ``rhs_once`` holds one compiled specialization, shared."""
    s, R, RD, L = case
    src = codegen.generate_source(codegen.structure_of(s))
    ns: dict = {"__name__": "ridelab_kernel_test_periodic_compile"}
    exec(compile(src, "<kernel>", "exec"), ns)
    k = s.kernel
    pv, X = k.pv, np.tile(s.x_static, (4, 1))
    LOAD = np.zeros((4, s.n_dof))
    ns["evaluate"](X, R[:4].copy(), RD[:4].copy(), LOAD, pv, np.empty_like(X), np.empty((4, 3)))
    ns["jacobian"](X, R[:4].copy(), RD[:4].copy(), LOAD, pv, 1e-7, np.empty((4, 4, 4)))
    ns["monodromy"](s.x_static, STEPS, 1.0 / F_HZ / STEPS, Forcing(R, RD, L), pv,
                    k.limits(1e3), 1e-6, np.empty(4), np.empty((4, 4)))  # fmt: skip
    assert len(ns["rhs_once"].signatures) == 1
    assert not ns["tangent_step"].signatures  # only periodic_lyapunov compiles the tangent step
    x0 = s.x_static.copy()
    rows = k.output_rows(None)
    rec = PeriodicOut(np.empty((1, 4)), np.empty((STEPS, 4)), np.empty((rows.y0.size, STEPS)),
                      np.zeros(1), np.empty(4))  # fmt: skip
    args = (x0, 1, STEPS, 1.0 / F_HZ / STEPS, Forcing(R, RD, L), pv, k.limits(1e3), rows, 0, 1)
    assert ns["periodic"](*args, rec)[0] == 0
    assert not ns["tangent_step"].signatures  # pruned: the Lyapunov flag is a constant there
    assert ns["periodic_lyapunov"](*args, 1e-8, rec)[0] == 0
    assert len(ns["tangent_step"].signatures) == 1


def test_a_changed_primitive_source_changes_the_kernel_key(case, monkeypatch):
    s = case[0]
    st = codegen.structure_of(s)
    key = st.key()
    files = codegen._primitive_files()
    changed = (files[0], files[1] + "\n# changed\n")
    monkeypatch.setattr(codegen, "_primitive_files", lambda: changed)
    assert st.key() != key
