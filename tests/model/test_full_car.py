"""The 7-DOF full car: plate kinematics, symmetry and the lever rule."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.model import linearize, static_equilibrium, wheel_offsets


def test_plate_corner_kinematics():
    body = rl.preset("granada-full-car").body("body")
    # z − x·θ + y·φ with x forward, y left
    assert body.location("front_left") == {"body.z": 1.0, "body.theta": -1.011, "body.phi": 0.755}
    assert body.location("rear_right") == {"body.z": 1.0, "body.theta": 1.803, "body.phi": -0.755}


def test_full_car_static_loads_and_delays():
    car = rl.preset("granada-full-car")
    eq = static_equilibrium(car)
    front = 1460 * 9.81 * 1.803 / 2.814 / 2 + 40 * 9.81
    assert eq.tyre_loads["tyre_fl"] == pytest.approx(front, rel=1e-10)
    assert eq.tyre_loads["tyre_fl"] == pytest.approx(eq.tyre_loads["tyre_fr"], rel=1e-12)
    np.testing.assert_allclose(wheel_offsets(car), [0, 0, 2.814, 2.814])
    assert [r.track for r in car.road_inputs] == [0, 1, 0, 1]


def test_roll_stiffness_matrix_entry_equals_hand_formula():
    car = rl.preset("granada-full-car")
    K = linearize(car).K
    i = car.dof_names.index("body.phi")
    t = 1.51 / 2
    assert K[i, i] == pytest.approx(2 * t * t * (19960.0 + 17500.0), rel=1e-12)


def test_symmetric_road_excites_no_roll_antisymmetric_no_bounce():
    car = rl.preset("granada-full-car")
    res = rl.frequency_response(car, np.geomspace(0.3, 30, 60), ["roll_acc", "body_acc_cg"])
    H = res.H  # (f, out, input) with inputs fl, fr, rl, rr
    roll_sym = H[:, 0, 0] + H[:, 0, 1]
    bounce_anti = H[:, 1, 0] - H[:, 1, 1]
    assert np.max(np.abs(roll_sym)) < 1e-9 * np.max(np.abs(H[:, 0, 0]))
    assert np.max(np.abs(bounce_anti)) < 1e-9 * np.max(np.abs(H[:, 1, 0]))
