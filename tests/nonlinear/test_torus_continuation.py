"""Continuation of quasi-periodic tori (rl.nonlinear.continue_torus) on seed 002's quarter car
(A = 0.01 m): the torus solved at 3.5 Hz (tests/nonlinear/test_quasi_periodic.py) continued up
in frequency to where it shrinks onto the periodic orbit, the Neimark–Sacker point of the
harmonic-balance branch at 3.8485 Hz. Oracles: independent quasi_periodic solves (each from
its own time-domain first guess), the spectrum of a long rl.simulate record, and the Floquet
multiplier of rl.continuation at its Neimark–Sacker point."""

from __future__ import annotations

import dataclasses
import json
import pickle

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import ParameterError, ParameterTypeError, UnknownParameterError

F1, A = 3.5, 0.01


@pytest.fixture(scope="module")
def qp44(qc):
    return rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4))


@pytest.fixture(scope="module")
def up(qp44):
    return rl.nonlinear.continue_torus(qp44, 3.9)


@pytest.fixture(scope="module")
def periodic(qc):
    br = rl.continuation(qc, "excitation.frequency_hz", 3.7, 4.0, amplitude=A, harmonics=8)
    return br, next(b for b in br.bifurcations if b.kind == "neimark-sacker"
                    and abs(b.value - 3.848) < 0.01)  # fmt: skip


def test_branch_f2_equals_independent_solves(qc, up):
    # two interior points, each solved again from its own RK4 first guess: f2 measured
    # 1.3e-13 and 3.7e-12 Hz apart, the body_acc RMS 2.5e-12 and 9.6e-12 relative (both are
    # Newton-converged solutions of one system)
    assert up.converged.all() and np.all(up.residual < 1e-9)
    for p in (up.values[5], up.values[20]):
        i = int(np.argmin(np.abs(up.values - p)))
        qp = rl.nonlinear.quasi_periodic(qc, float(p), A, harmonics=(4, 4))
        assert abs(qp.second_frequency_hz - up.second_frequency_hz[i]) < 2e-11
        assert qp.equivalent_rms["body_acc"] == pytest.approx(up.equivalent_rms["body_acc"][i],
                                                             rel=5e-11)  # fmt: skip


def test_branch_f2_is_the_off_harmonic_peak_of_a_long_simulation(qc, up):
    # at an interior point (3.71 Hz): 160 s of RK4 (2 ms) from rest, the first 40 s dropped,
    # Hann window, the largest peak off the multiples of f1 (3 bins guard), zero-padded 16x
    i = int(np.argmin(np.abs(up.values - 3.71)))
    f1 = float(up.values[i])
    sim = rl.simulate(qc, rl.road.harmonic(A, frequency=f1), speed=0.0, duration=160.0,
                      dt=2e-3)  # fmt: skip
    x = sim.states[sim.t >= 40.0, 0]
    x = (x - x.mean()) * np.hanning(x.size)
    fr = np.fft.rfftfreq(x.size, 2e-3)
    df = fr[1]
    S = np.abs(np.fft.rfft(x))
    off = (np.abs(fr - np.round(fr / f1) * f1) > 3 * df) & (fr > 0.5)
    j = np.flatnonzero(off)[np.argmax(S[off])]
    assert abs(up.second_frequency_hz[i] - fr[j]) < df
    Z = np.abs(np.fft.rfft(x, n=16 * x.size))
    fz = np.fft.rfftfreq(16 * x.size, 2e-3)
    band = np.abs(fz - fr[j]) < df
    assert abs(up.second_frequency_hz[i] - fz[band][np.argmax(Z[band])]) < df / 8


def test_torus_ends_at_the_neimark_sacker_point_of_the_periodic_branch(up, periodic):
    br, ns = periodic
    assert up.termination == "neimark-sacker" and "Neimark–Sacker" in up.message
    end = up.folds[-1]
    assert end.kind == "neimark-sacker" and end.converged
    # the located end against the Floquet-located NS point of the H = 8 branch: measured
    # 9e-9 Hz
    assert abs(end.value - ns.value) < 5e-8
    # f2 → θ·f/(2π) modulo f at the point (the generator with k = (0, 1) is f + θf/2π here)
    theta = abs(np.angle(ns.critical))
    f_ns = ns.value * theta / (2 * np.pi)
    f2_mod = end.second_frequency_hz % end.value
    assert abs(f2_mod - f_ns) < 2e-8  # measured 3.6e-9 Hz
    # the last branch point, a distance Δp before the point: f2 off by |df2/dp|·Δp at most
    # (the slope from the last two points, 3× for the curvature)
    dp = abs(up.values[-1] - end.value)
    slope = abs(np.diff(up.second_frequency_hz[-2:]) / np.diff(up.values[-2:]))[0]
    assert abs(up.second_frequency_hz[-1] - end.second_frequency_hz) <= 3 * slope * dp + 1e-9
    # the self-excited part shrinks to zero there (like sqrt(p_NS − p))
    assert up.self_excited_fraction[-1] < 0.1 < up.self_excited_fraction[0]


def test_result_protocol(up, tmp_path):
    ds = up.to_xarray()
    assert ds["second_frequency_hz"].attrs["units"] == "Hz"
    assert ds.sizes["point"] == len(up)
    np.testing.assert_array_equal(ds["parameter_value"].values, up.values)
    path = tmp_path / "torus.nc"
    ds.to_netcdf(path, engine="scipy")  # NetCDF-safe attributes (no "mode", no None/bool)
    s = up.summary()
    json.dumps(s)
    assert s["termination"] == "neimark-sacker" and s["points"] == len(up)
    again = pickle.loads(pickle.dumps(up))
    np.testing.assert_array_equal(again.second_frequency_hz, up.second_frequency_hz)
    with pytest.raises(ParameterTypeError, match="no context"):
        again.orbit(0)
    with pytest.raises(ParameterError, match="i = 999"):
        up.orbit(999)
    # a point rebuilt as a QuasiPeriodicOrbit: its f2 and equivalent RMS are the branch's
    orb = up.orbit(3)
    assert orb.second_frequency_hz == up.second_frequency_hz[3]
    assert orb.equivalent_rms["body_acc"] == pytest.approx(up.equivalent_rms["body_acc"][3],
                                                          rel=1e-12)  # fmt: skip
    fig = up.plot()
    assert "Hz" in fig.axes[0].get_ylabel()
    import matplotlib.pyplot as plt

    plt.close(fig)
    assert np.isnan(up.largest_exponent).all() and up.stable == (None,) * len(up)


def test_bad_input_is_named(qc, qp44, periodic):
    _, ns = periodic
    with pytest.raises(ParameterError, match=r"not at a 'fold' point"):
        rl.nonlinear.continue_torus(dataclasses.replace(ns, kind="fold"), 3.7)
    with pytest.raises(ParameterError, match=r"H2 = 0 must be an int >= 1"):
        rl.nonlinear.continue_torus(ns, 3.7, harmonics=(4, 0))
    with pytest.raises(ParameterError, match=r"stop = 3.5: must differ from start = 3.5"):
        rl.nonlinear.continue_torus(qp44, 3.5)
    with pytest.raises(ParameterError, match=r"stop = .*must differ from the Neimark"):
        rl.nonlinear.continue_torus(ns, ns.value)
    with pytest.raises(ParameterTypeError, match=r"start = .*expected a QuasiPeriodicOrbit"):
        rl.nonlinear.continue_torus([1.0], 3.7)
    with pytest.raises(ParameterError, match=r"collapse = 2.0"):
        rl.nonlinear.continue_torus(qp44, 3.7, collapse=2.0)
    with pytest.raises(ParameterError, match=r"frequencies must be > 0 Hz"):
        rl.nonlinear.continue_torus(qp44, -1.0)


def test_continuation_in_the_road_amplitude(qc):
    # 0.01 → 0.013 m at 3.5 Hz, H = (3, 3): the end point against an independent solve there
    # (f2 measured 5.7e-13 Hz apart); the forcing frequency stays 3.5 Hz
    qp = rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(3, 3))
    tb = rl.nonlinear.continue_torus(qp, 0.013, parameter="excitation.amplitude")
    assert tb.termination == "reached stop" and tb.parameter_unit == "m"
    assert np.all(tb.frequency_hz == F1)
    end = rl.nonlinear.quasi_periodic(qc, F1, float(tb.values[-1]), harmonics=(3, 3))
    assert abs(end.second_frequency_hz - tb.second_frequency_hz[-1]) < 5e-12
    with pytest.raises(UnknownParameterError, match="excitation.nope"):
        rl.nonlinear.continue_torus(qp, 0.013, parameter="excitation.nope")
