"""A linear quarter car under harmonic road input, against oracles that are not the periodic
code: the FRF of ``rl.frequency_response`` and the eigenvalues of the linear system."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl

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
    return rl.sweep_response(linear_qc, "excitation.frequency_hz", F, amplitude=A,
                             outputs=OUTPUTS, direction="both", transient_periods=200,
                             record_periods=40, lyapunov=False)  # fmt: skip


def test_period_one_at_every_frequency_in_both_directions(sweep):
    for b in sweep.branches:
        assert b.regime == ("period-1",) * F.size
    assert sweep.hysteresis == ()
    assert sweep.jumps == ()


def test_harmonic_amplitudes_equal_frf_times_amplitude(linear_qc, sweep):
    # achieved: 2e-5 (dtl at 2 Hz, RK4 with 200 steps per period); asked: 1e-4
    frf = rl.frequency_response(linear_qc, F, OUTPUTS)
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
    for f in (2.0, 9.0, 25.0):
        # a record of 60 s: the finite-time estimate's bias ~ log(cond)/time (achieved < 0.5 %)
        pr = rl.periodic_response(linear_qc, f, A, record_periods=int(60 * f),
                                  outputs=["body_disp"], transient_periods=100)  # fmt: skip
        assert pr.regime == "period-1"
        assert pr.lle == pytest.approx(lam, rel=0.02), f
        assert pr.lle_ci[0] < pr.lle < pr.lle_ci[1]
