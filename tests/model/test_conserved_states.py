"""Exact elimination of conserved internal-state combinations in linear systems."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.model import at, linearize, reduce_conserved_states, road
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
    assert sys.state_names == ("front_mr_damper[0]", "rear_mr_damper[0]")
    A, _ = sys.state_space()
    assert np.linalg.eigvals(A).real.max() < 0
