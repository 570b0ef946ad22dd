"""The 8-DOF full car with a driver seat (``granada-full-car-seat``): its modes against an
independent assembly of M and K written here from the equations of motion, roll decoupled from
bounce and pitch on a left-right symmetric car, and Lyapunov against PEM on the seat car."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import eigh

import ridelab as rl
from _agreement import record_agreement
from ridelab.spectral import filtered_iso8608

# the preset's values, written out independently of the package (its docstring's numbers)
MS, IY, IX = 1460.0, 2460.0, 460.0  # body mass kg, pitch and roll inertia kg·m²
A, B, T = 1.011, 1.803, 1.51  # CG to front / rear axle, track, m
MW = {"front": 40.0, "rear": 35.5}  # unsprung mass per wheel, kg
KS = {"front": 19960.0, "rear": 17500.0}  # suspension stiffness, N/m
KT = 175500.0  # tyre stiffness, N/m
MD, KD = 65.0, 23071.0  # driver mass kg, seat stiffness N/m (seed 003 Table 2)
XD = -0.779  # seat attachment, m forward of the CG


def _textbook_mk(yd: float) -> tuple[np.ndarray, np.ndarray]:
    """M and K of the 8-DOF car, q = (z, θ, φ, z_d, z_fl, z_fr, z_rl, z_rr).

    Equations of motion (θ nose down, φ left side up, x forward, y left); the body point at
    (x, y) moves as z − x θ + y φ; corner i at (x_i, y_i) with spring k_i to wheel i:

        m  z''  = −Σ k_i Δ_i + k_d Δ_d
        Iy θ''  = +Σ k_i x_i Δ_i − k_d x_d Δ_d
        Ix φ''  = −Σ k_i y_i Δ_i + k_d y_d Δ_d
        m_d z_d'' = −k_d Δ_d
        m_i z_i'' = +k_i Δ_i − k_t z_i

    with Δ_i = z − x_i θ + y_i φ − z_i (suspension compression) and
    Δ_d = z_d − (z − x_d θ + y_d φ) (seat extension).
    """
    corners = [(A, T / 2, "front"), (A, -T / 2, "front"), (-B, T / 2, "rear"), (-B, -T / 2, "rear")]
    M = np.diag([MS, IY, IX, MD] + [MW[ax] for *_, ax in corners])
    K = np.zeros((8, 8))
    for i, (x, y, ax) in enumerate(corners):
        k, w = KS[ax], 4 + i
        # body rows
        K[0, 0] += k
        K[0, 1] += -k * x
        K[0, 2] += k * y
        K[0, w] += -k
        K[1, 1] += k * x * x
        K[1, 2] += -k * x * y
        K[1, w] += k * x
        K[2, 2] += k * y * y
        K[2, w] += -k * y
        # wheel row
        K[w, w] += k + KT
    # seat: Δ_d = z_d − z + x_d θ − y_d φ
    K[0, 0] += KD
    K[0, 1] += -KD * XD
    K[0, 2] += KD * yd
    K[0, 3] += -KD
    K[1, 1] += KD * XD * XD
    K[1, 2] += -KD * XD * yd
    K[1, 3] += KD * XD
    K[2, 2] += KD * yd * yd
    K[2, 3] += -KD * yd
    K[3, 3] += KD
    K = np.triu(K) + np.triu(K, 1).T  # the equations are symmetric: fill the lower half
    return M, K


@pytest.mark.parametrize("yd", [0.37, 0.0])
def test_eight_dof_modes_equal_the_textbook_assembly(yd):
    car = rl.preset("granada-full-car-seat", seat_y=yd)
    assert car.dof_names == (
        "body.z", "body.theta", "body.phi", "driver.z",
        "wheel_fl.z", "wheel_fr.z", "wheel_rl.z", "wheel_rr.z",
    )  # fmt: skip
    M, K = _textbook_mk(yd)
    ref = np.sqrt(eigh(K, M, eigvals_only=True)) / (2 * np.pi)
    got = rl.modes(car).frequencies_hz
    rel = float(np.max(np.abs(got / ref - 1)))
    record_agreement(
        f"8-DOF full car with seat (seat_y = {yd} m): natural frequencies",
        rel,
        1e-9,
        "independent M, K assembly (scipy eigh)",
    )
    assert rel <= 1e-9
    # the driver seat adds one mode near its fixed-base frequency sqrt(k/m)/2π = 3.0 Hz
    assert 2.5 < got[3] < 3.5 and np.sqrt(KD / MD) / (2 * np.pi) == pytest.approx(3.0, abs=0.02)


def _roll_mode(m) -> int:
    """Index of the body-roll mode: the mode below 5 Hz with the largest roll component."""
    i = m.dof_names.index("body.phi")
    low = np.flatnonzero(m.frequencies_hz < 5.0)
    return int(low[np.argmax(np.abs(m.shapes[i, low]))])


def test_roll_mode_is_decoupled_on_the_symmetric_car():
    m = rl.modes(rl.preset("granada-full-car-seat", seat_y=0.0))
    names = m.dof_names
    j = _roll_mode(m)
    assert m.shapes[names.index("body.phi"), j] == pytest.approx(1.0, abs=1e-12) or (
        m.shapes[names.index("body.phi"), j] == pytest.approx(-1.0, abs=1e-12)
    )
    sym = [names.index(n) for n in ("body.z", "body.theta", "driver.z")]
    leak = float(np.max(np.abs(m.shapes[sym, j])))
    # the antisymmetric wheel motion of the roll mode: left = −right on each axle
    fl, fr = names.index("wheel_fl.z"), names.index("wheel_fr.z")
    assert abs(m.shapes[fl, j] + m.shapes[fr, j]) <= 1e-12
    # every other body mode (bounce, pitch, seat) has no roll
    others = [k for k in np.flatnonzero(m.frequencies_hz < 5.0) if k != j]
    leak_back = float(np.max(np.abs(m.shapes[names.index("body.phi"), others])))
    record_agreement(
        "8-DOF symmetric full car: bounce/pitch/seat components of the roll mode",
        max(leak, leak_back),
        1e-12,
        "left-right symmetry (exact zero)",
        metric="largest component of unit-max mode shapes",
    )
    assert leak <= 1e-12 and leak_back <= 1e-12
    assert 1.0 < m.frequencies_hz[j] < 2.0


def test_the_offset_driver_couples_roll_to_bounce():
    """The check above can fail: with the driver 0.37 m off the centre line the roll mode
    carries bounce and the seat."""
    m = rl.modes(rl.preset("granada-full-car-seat"))
    names = m.dof_names
    j = _roll_mode(m)
    assert abs(m.shapes[names.index("driver.z"), j]) > 1e-3
    assert abs(m.shapes[names.index("body.z"), j]) > 1e-4


def test_roll_only_road_gives_no_bounce_or_pitch_in_the_frf():
    car = rl.preset("granada-full-car-seat", seat_y=0.0)
    f = np.geomspace(0.3, 30.0, 80)
    outs = ["body_acc_cg", "pitch_acc", "body_acc_seat", "sws_seat", "roll_acc"]
    H = rl.frequency_response(car, f, outs).H  # (f, output, input fl, fr, rl, rr)
    worst = 0.0
    for front, rear in ((0, 1), (2, 3)):  # a roll-only input on each axle: left = −right
        anti = H[:, :, front] - H[:, :, rear]
        for o in range(4):
            scale = np.max(np.abs(H[:, o, front]))
            worst = max(worst, float(np.max(np.abs(anti[:, o])) / scale))
        roll = np.max(np.abs(anti[:, 4]))
        assert roll > 0.5 * np.max(np.abs(H[:, 4, front]))
    record_agreement(
        "8-DOF symmetric full car: bounce/pitch/seat FRF of a roll-only road",
        worst,
        1e-12,
        "left-right symmetry (exact zero)",
        metric="max |H_left − H_right| / max |H_left|",
    )
    assert worst <= 1e-12


# log grid wide enough that the truncated PSD tails are < 1e-7 of every variance
F_WIDE = np.concatenate([[0.0], np.geomspace(1e-4, 1e5, 40000)])


def test_lyapunov_equals_pem_on_the_seat_car():
    """The same 1e-6 as the passive ``granada-full-car`` in
    tests/validation/test_method_cross_checks.py."""
    car = rl.preset("granada-full-car-seat")
    road = filtered_iso8608(5.07e-4, n_cut=0.01)
    outs = ["body_acc_seat", "sws_seat", "body_acc_seat_base", "roll_acc", "pitch_acc", "roll",
            "roll_rate", "body_acc_cg", "sws_fl", "sws_rr"]  # fmt: skip
    a = rl.random_response(car, road, speed=20.0, f=F_WIDE, outputs=outs)
    b = rl.random_response(car, road, speed=20.0, f=F_WIDE, outputs=outs, method="lyapunov")
    rel = float(np.abs(a.variance / b.variance - 1).max())
    record_agreement(
        "PEM vs Lyapunov variance, granada-full-car-seat", rel, 1e-6, "Lyapunov covariance"
    )
    assert rel <= 1e-6


def test_seat_needs_a_seat_location():
    from ridelab.model import LinearSpringDamper, PointMass, RigidPlate, Tyre, at
    from ridelab.model.builders import full_car

    body = RigidPlate(name="body", mass=1000.0, inertia=1500.0, roll_inertia=400.0, a=1.0,
                      b=1.5, track_front=1.5, track_rear=1.5)  # fmt: skip
    with pytest.raises(rl.errors.ParameterError, match=r"body\.seat_x = None"):
        full_car(
            "x",
            body=body,
            wheel_mass=lambda axle: 40.0,
            suspension=lambda axle, n, t, b: LinearSpringDamper(name=n, top=t, bottom=b, k=2e4),
            tyre=lambda axle, n, t, b: Tyre(name=n, top=t, bottom=b, k=2e5),
            extra_bodies=(PointMass(name="driver", mass=70.0),),
            extra_elements=(
                LinearSpringDamper(name="seat", top=at("driver"), bottom=at("body", "seat")),
            ),
            seat="driver",
        )
