"""Exact elimination of conserved internal-state combinations in linear systems."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.model import Linearization, at, linearize, reduce_conserved_states, road
from ridelab.model.elements import BoucWenSpring, SpencerMRDamper


def test_bouc_wen_at_rest_folds_into_the_stiffness():
    e = BoucWenSpring(
        name="e", top=at("b"), bottom=road("r"), k=2e4, alpha=0.3, A=0.8, beta=50.0, gamma=50.0
    )
    red, T, t = reduce_conserved_states(e.tangent(0.0))
    assert red.n_states == 0 and T.shape == (1, 0)
    assert t[0] == pytest.approx(0.8)
    assert red.k == pytest.approx(2e4 * (0.3 + 0.7 * 0.8))


def test_mr_damper_keeps_one_state_and_the_frf_is_unchanged():
    e = SpencerMRDamper(name="e", top=at("b"), bottom=road("r"), voltage=0.5)
    lin = e.tangent(0.0)
    red, T, t = reduce_conserved_states(lin)
    assert red.n_states == 1
    # independent: the element's complex stiffness from the full 2-state tangent,
    # F/δ = k + iωc + kzᵀ (iωI − Rz)⁻¹ (Rd + iω Rv), against the reduced one
    for f in (0.3, 2.0, 15.0):
        w = 2j * np.pi * f

        def dyn(L, w=w):
            z = np.linalg.solve(w * np.eye(L.n_states) - L.rate_z, L.rate_d + w * L.rate_v)
            return L.k + w * L.c + L.kz @ z

        assert dyn(red) == pytest.approx(dyn(lin), rel=1e-6)


def test_mr_half_vehicle_linear_system_is_stable():
    car = rl.preset("mr-half-vehicle")
    sys = linearize(car)
    # the kept states are states of the assembled system (its names), one per damper
    assert sys.state_names == ("front_mr_damper.z", "rear_mr_damper.z")
    assert set(sys.state_names) <= set(sys.assembled.state_names)
    assert sys.x_names[-4:] == ("front_wheel.z_dot", "rear_wheel.z_dot", *sys.state_names)
    A, _ = sys.state_space()
    assert np.linalg.eigvals(A).real.max() < 0


def test_kept_states_are_element_states_less_their_conserved_part():
    e = SpencerMRDamper(name="e", top=at("b"), bottom=road("r"), voltage=0.5)
    lin = e.tangent(0.0)
    red, T, t = reduce_conserved_states(lin)
    kept = np.flatnonzero(np.all(np.isclose(T, np.eye(1)[0]), axis=1))
    assert kept.size == red.n_states == 1
    # the conserved combination w (wᵀ rate_d = wᵀ rate_z = 0) carries no state: z = T a + t δ
    rng = np.random.default_rng(3)
    a, d = rng.normal(size=1), rng.normal()
    z = T @ a + t * d
    assert z[kept] - t[kept] * d == pytest.approx(a)
    # the same dynamics as the full tangent: ż from the full law equals T ȧ + t δ̇
    v = rng.normal()
    zdot_full = lin.rate_d * d + lin.rate_v * v + lin.rate_z @ z
    adot = red.rate_d * d + red.rate_v * v + red.rate_z @ a
    tol = 1e-9 * np.abs(zdot_full).max()
    assert zdot_full == pytest.approx(T @ adot + t * v, rel=1e-9, abs=tol)


def test_an_element_that_conserves_nothing_keeps_its_own_states():
    lin = Linearization(
        k=1e3, c=10.0, f0=0.0, kz=np.array([2.0, -1.0]), rate_d=np.array([4.0, 0.0]),
        rate_v=np.array([0.5, 1.0]), rate_z=np.array([[-3.0, 1.0], [0.0, -2.0]]),
    )  # fmt: skip
    red, T, t = reduce_conserved_states(lin)
    assert red is lin
    assert np.array_equal(T, np.eye(2)) and not np.any(t)
