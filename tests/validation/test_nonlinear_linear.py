"""A linear quarter car under harmonic road input, against oracles that are not the periodic
code: the FRF of ``rl.frequency_response`` and the eigenvalues of the linear system."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from _agreement import record_agreement
from ridelab.options import PeriodicOptions

#: seed 002's quarter car with every cubic term 0 and positive suspension damping
CHANGES = {"suspension.k3": 0.0, "suspension_damper.c1": 1500.0, "suspension_damper.c3": 0.0,
           "tyre.k_cubic": 0.0}  # fmt: skip
F = np.array([2.0, 3.0, 4.0, 6.0, 9.0, 13.0, 20.0, 25.0])
A = 0.01
OUTPUTS = ["body_disp", "wheel_disp", "body_acc", "sws", "dtl"]


@pytest.fixture(scope="module")
def linear_qc():
    return rl.preset("bifurcation-quarter-car").replace(CHANGES)


@pytest.fixture(scope="module")
def sweep(linear_qc):
    return rl.sweep_response(linear_qc, "excitation.frequency_hz", F, amplitude=A, outputs=OUTPUTS,
                             direction="both", options=PeriodicOptions(transient_periods=200,
                                                                       record_periods=40,
                                                                       lyapunov=False))  # fmt: skip


def test_period_one_at_every_frequency_in_both_directions(sweep):
    for b in sweep.branches:
        assert b.regime == ("period-1",) * F.size
    assert sweep.hysteresis == ()
    assert sweep.jumps == ()


def test_harmonic_amplitudes_equal_frf_times_amplitude(linear_qc, sweep):
    # achieved: 2e-5 (dtl at 2 Hz, RK4 with 200 steps per period); asked: 1e-4
    frf = rl.frequency_response(linear_qc, F, OUTPUTS)
    record_agreement(
        "linear quarter car: sweep harmonic amplitudes",
        max(
            np.abs(sweep.forward.harmonics[o][:, 1] / (np.abs(frf[o][:, 0]) * A) - 1).max()
            for o in OUTPUTS
        ),
        1e-4,
        "|FRF| × amplitude",
    )
    record_agreement(
        "linear quarter car: sweep equivalent rms",
        max(
            np.abs(sweep.forward.equivalent_rms[o] / (np.abs(frf[o][:, 0]) * A) - 1).max()
            for o in OUTPUTS
        ),
        1e-4,
        "|FRF| × amplitude",
    )
    for o in OUTPUTS:
        expected = np.abs(frf[o][:, 0]) * A
        got = sweep.forward.harmonics[o][:, 1]
        np.testing.assert_allclose(got, expected, rtol=1e-4, err_msg=o)
        # a linear response has no other harmonic
        assert np.all(sweep.forward.harmonics[o][:, 2:5] < 1e-6 * expected[:, None])
        # equivalent rms of a pure sine: its amplitude
        np.testing.assert_allclose(sweep.forward.equivalent_rms[o], expected, rtol=1e-4)


def test_lle_equals_the_largest_real_part_of_the_eigenvalues(linear_qc):
    A_, _ = rl.assemble(linear_qc).linear().state_space()
    lam = np.linalg.eigvals(A_).real.max()
    worst = 0.0
    for f in (2.0, 9.0, 25.0):
        # a record of 60 s: the finite-time estimate's bias ~ log(cond)/time (achieved < 0.5 %)
        pr = rl.periodic_response(linear_qc, f, A,
                                  options=PeriodicOptions(record_periods=int(60 * f),
                                                          transient_periods=100),
                                  outputs=["body_disp"])  # fmt: skip
        assert pr.regime == "period-1"
        worst = max(worst, abs(pr.lle / lam - 1))
        assert pr.lle == pytest.approx(lam, rel=0.02), f
        assert pr.lle_ci[0] < pr.lle < pr.lle_ci[1]
    record_agreement(
        "linear quarter car: largest Lyapunov exponent at 2, 9, 25 Hz",
        worst,
        0.02,
        "largest real part of the eigenvalues",
    )


def _walking_beam():
    """A rigid beam on two spring-dampers to two road inputs a wheelbase apart."""
    from ridelab.model import LinearSpringDamper, RigidBeam, RoadInput, VehicleModel, at, road
    from ridelab.model.vehicle import Output

    body = RigidBeam(name="body", mass=500.0, inertia=600.0, a=1.2, b=1.4)
    return VehicleModel(
        name="walking-beam",
        bodies=(body,),
        elements=(
            LinearSpringDamper(name="front", top=at("body", "front"), bottom=road("front"),
                               k=2.0e4, c=1.5e3),
            LinearSpringDamper(name="rear", top=at("body", "rear"), bottom=road("rear"),
                               k=2.4e4, c=1.5e3),
        ),  # fmt: skip
        road_inputs=(RoadInput("front", body="body", location="front"),
                     RoadInput("rear", body="body", location="rear")),  # fmt: skip
        outputs=(Output("z_front", "displacement", at("body", "front"), unit="m"),
                 Output("z_rear", "displacement", at("body", "rear"), unit="m"),
                 Output("bounce", "displacement", at("body"), unit="m")),  # fmt: skip
    )


def test_wheelbase_delay_enters_as_a_phase():
    """At 10 m/s the rear wheel sees the road 0.26 s later: each harmonic amplitude is
    |Σ_j H_j e^{−iωτ_j}|·A with the FRFs of ``rl.frequency_response`` (no delay in them)."""
    beam = _walking_beam()
    f = np.array([0.8, 1.92, 3.5])  # 1.92 Hz: ωτ ≈ π, the bounce nearly cancels
    outs = ["z_front", "z_rear", "bounce"]
    sw = rl.sweep_response(beam, "excitation.frequency_hz", f, amplitude=A, speed=10.0,
                           outputs=outs, options=PeriodicOptions(transient_periods=60,
                                                                 record_periods=10,
                                                                 lyapunov=False))  # fmt: skip
    tau = rl.assemble(beam, speed=10.0).delays
    assert tau[1] == pytest.approx(0.26)
    frf = rl.frequency_response(beam, f, outs, speed=10.0)
    worst = 0.0
    for o in outs:
        expected = np.abs((frf[o] * np.exp(-2j * np.pi * f[:, None] * tau)).sum(axis=1)) * A
        got = sw.forward.harmonics[o][:, 1]
        worst = max(worst, np.abs(got / expected - 1).max())
        np.testing.assert_allclose(got, expected, rtol=5e-7, err_msg=o)  # achieved 7e-8
    record_agreement(
        "walking beam at 10 m/s: harmonic amplitudes with the wheelbase delay",
        worst,
        5e-7,
        "|Σ_j FRF_j e^{−iωτ_j}| × amplitude",
    )
    # without the delay the bounce at 1.92 Hz would be far larger
    same = np.abs(frf["bounce"].sum(axis=1))[1] * A
    assert sw.forward.harmonics["bounce"][1, 1] < 0.3 * same


@pytest.mark.slow
def test_full_car_with_four_delayed_wheels():
    car = rl.preset("granada-full-car")
    f = np.array([1.5, 3.0, 8.0])
    outs = ["body_acc_cg", "pitch_acc", "sws_fl", "dtl_fl"]
    sw = rl.sweep_response(car, "excitation.frequency_hz", f, amplitude=0.005, speed=20.0,
                           outputs=outs, options=PeriodicOptions(transient_periods=100,
                                                                 record_periods=20,
                                                                 lyapunov=False))  # fmt: skip
    tau = rl.assemble(car, speed=20.0).delays
    frf = rl.frequency_response(car, f, outs, speed=20.0)
    worst = 0.0
    for o in outs:
        expected = np.abs((frf[o] * np.exp(-2j * np.pi * f[:, None] * tau)).sum(axis=1)) * 0.005
        worst = max(worst, np.abs(sw.forward.harmonics[o][:, 1] / expected - 1).max())
        # achieved 1.6e-6 (RK4, 200 steps per period)
        np.testing.assert_allclose(sw.forward.harmonics[o][:, 1], expected, rtol=1e-5)
    record_agreement(
        "full car at 20 m/s, four delayed wheels: harmonic amplitudes",
        worst,
        1e-5,
        "|Σ_j FRF_j e^{−iωτ_j}| × amplitude",
    )
