"""Quasi-periodic responses by two-frequency harmonic balance (rl.nonlinear.quasi_periodic) on
seed 002's quarter car below its Neimark–Sacker point (f₁ = 3.5 Hz, A = 0.01 m:
``rl.periodic_response`` labels it quasi-periodic; the van der Pol damper's limit cycle near
the 4 Hz body mode is the second frequency). Oracles: the windowed FFT of long RK4 runs of
``rl.simulate`` (another code path than the kernel's periodic integrator the first guess uses)
and time simulations started on the torus."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import (
    ConvergenceError,
    ParameterError,
    ParameterTypeError,
    UnknownOutputError,
)

F1, A = 3.5, 0.01


@pytest.fixture(scope="module")
def qp44(qc):
    return rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4))


def _simulate(qc, duration, dt, x0=None):
    road = rl.road.harmonic(A, frequency=F1)
    return rl.simulate(qc, road, speed=0.0, duration=duration, dt=dt, initial_state=x0)


def test_second_frequency_is_the_off_harmonic_peak_of_a_long_simulation(qc, qp44):
    # 160 s of RK4 (2 ms) from rest, the first 40 s dropped: a 120 s Hann-windowed record,
    # bins of df = 0.00833 Hz; the largest peak away from the multiples of f₁ (3 bins guard)
    sim = _simulate(qc, 160.0, 2e-3)
    x = sim.states[sim.t >= 40.0, 0]
    x = (x - x.mean()) * np.hanning(x.size)
    fr = np.fft.rfftfreq(x.size, 2e-3)
    df = fr[1]
    S = np.abs(np.fft.rfft(x))
    off = (np.abs(fr - np.round(fr / F1) * F1) > 3 * df) & (fr > 0.5)
    i = np.flatnonzero(off)[np.argmax(S[off])]
    f2 = qp44.second_frequency_hz
    assert abs(f2 - fr[i]) < df  # measured 0.0016 Hz (the bin grid)
    # the same record zero-padded 16x: the peak within the bin, measured 2.0e-5 Hz from f₂
    Z = np.abs(np.fft.rfft(x, n=16 * x.size))
    fz = np.fft.rfftfreq(16 * x.size, 2e-3)
    band = np.abs(fz - fr[i]) < df
    assert abs(f2 - fz[band][np.argmax(Z[band])]) < 2e-4
    assert qp44.converged and qp44.residual < 1e-10
    assert qp44.frequencies_hz[0] == F1


def test_second_frequency_is_the_equations_not_the_first_guess(qc, qp44):
    # Newton from the torus with f₂ detuned by 0.02 Hz (2.4 FFT bins) and every non-mean
    # coefficient 15 % low returns to the same f₂
    f2 = qp44.second_frequency_hz
    C = np.array(qp44.coefficients)
    C[1:] *= 0.85
    off = dataclasses.replace(qp44, frequencies_hz=(F1, f2 + 0.02), coefficients=C)
    again = rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4), initial_guess=off)
    assert again.converged and again.iterations >= 3
    assert abs(again.second_frequency_hz - f2) < 1e-8  # measured 4e-15 Hz after 5 iterations


def test_defect_falls_as_the_harmonics_grow(qc):
    # ODE defect of the truncated torus (measured): (2,2) 0.354, (3,3) 0.0227, (4,4) 0.00527;
    # f₂ 3.9733608, 3.9733521, 3.9733516 Hz
    df = rl.nonlinear.quasi_periodic_convergence(qc, F1, A, harmonics=((2, 2), (3, 3), (4, 4)))
    d = df["defect"].to_numpy()
    assert np.all(np.diff(d) < 0) and d[-1] < d[0] / 20
    assert np.all(df["residual"] < 1e-10)
    ch = df["f2_hz"].diff().abs().to_numpy()[1:]
    assert ch[1] < ch[0] < 1e-4
    assert list(df["unknowns"]) == [4 * 25 + 1, 4 * 49 + 1, 4 * 81 + 1]


def test_time_series_matches_a_simulation_started_on_the_torus(qc, qp44):
    # RK4 (0.1 ms) over 5 forcing periods from the torus state at t = 0. The series' truncation
    # error is what the defect measures (0.0053 of the rates at H = (4, 4)): the wheel
    # velocity, the least smooth state, deviates by 1.4e-3 of its peak-to-peak, body.z by
    # 1.1e-5; a start half a θ₂ turn away deviates by O(1)
    dt = 1e-4
    T = round(5 / F1 / dt) * dt
    sim = _simulate(qc, T, dt, x0=qp44.x0)
    ref = qp44.evaluate(sim.t)
    span = np.ptp(ref, axis=0)
    err = np.max(np.abs(sim.states - ref), axis=0) / span
    assert err.max() < qp44.defect  # measured 1.4e-3 < 5.3e-3
    assert err[0] < 5e-5
    shifted = qp44.on_torus(0.0, np.pi)[0]
    other = _simulate(qc, T, dt, x0=shifted)
    assert np.max(np.abs(other.states[:, 0] - ref[:, 0])) / span[0] > 0.5


def test_result_protocol_and_parseval(qp44, tmp_path):
    H1, H2 = qp44.harmonics
    amp = qp44.amplitudes["body.z"]
    assert amp.shape == (2 * H1 + 1, 2 * H2 + 1)
    k = qp44.wave_numbers
    j = int(np.argmax(qp44.line_amplitudes("body.z")[1:])) + 1
    assert tuple(k[j]) == (0, 1)  # the self-excited line dominates the body
    assert qp44.line_frequencies_hz[j] == pytest.approx(qp44.second_frequency_hz)
    # Parseval: sqrt(Σ A²) = √2 × the standard deviation of a long time series
    # over 200 s (measured 3.8e-4 relative for body_acc: the finite window)
    name = "body_acc"
    y = qp44.evaluate(np.arange(0.0, 200.0, 0.005), name)[:, 0]
    assert np.sqrt(2) * y.std() == pytest.approx(qp44.equivalent_rms[name], rel=2e-3)
    np.testing.assert_allclose(qp44.evaluate(0.0)[0], qp44.x0)
    s = qp44.summary()
    json.dumps(s)
    assert s["regime"] == "quasi-periodic" and s["second_frequency_hz"] == qp44.frequencies_hz[1]
    ds = qp44.to_xarray()
    assert ds["state.body.z"].attrs["units"] == "m" and ds["line_frequency_hz"].shape == amp.shape
    assert len(qp44.to_dataframe()) == amp.size
    fig = qp44.plot(outputs=[name])
    assert "Hz" in fig.axes[1].get_xlabel() and "[" in fig.axes[0].get_ylabel()
    import matplotlib.pyplot as plt

    plt.close(fig)
    assert "<table>" in qp44._repr_html_()
    with pytest.raises(UnknownOutputError, match="nope"):
        qp44.plot(outputs=["nope"])
    from scipy.io import loadmat

    mat = loadmat(qp44.to_mat(tmp_path / "qp.mat"), simplify_cells=True)
    np.testing.assert_allclose(mat["state_body_z"], amp)


def test_diamond_truncation_agrees(qc, qp44):
    qd = rl.nonlinear.quasi_periodic(qc, F1, A, harmonics=(4, 4),
                                     options={"truncation": "diamond"})  # fmt: skip
    assert qd.coefficients.shape[0] < qp44.coefficients.shape[0]
    # 41 instead of 81 coefficients per state, defect 0.025 (box 0.0053); f₂ 1.0e-6 Hz apart
    assert abs(qd.second_frequency_hz - qp44.second_frequency_hz) < 1e-5


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"harmonics": (3, 0)}, r"harmonics = \(3, 0\): H2 = 0 must be an int >= 1"),
        ({"harmonics": (-1, 3)}, r"H1 = -1 must be an int >= 1"),
        ({"harmonics": 3}, r"harmonics = 3: must be a pair"),
        (
            {"harmonics": (3, 3), "options": {"n_time": (6, 16)}},
            r"n_time = \(6, 16\): N1 = 6 must be > 2·H1 = 6",
        ),  # fmt: skip
    ],
)
def test_bad_harmonics_are_named(qc, kw, match):
    with pytest.raises(ParameterError, match=match):
        rl.nonlinear.quasi_periodic(qc, F1, A, **kw)


def test_bad_frequency_guess_and_regime(qc):
    with pytest.raises(ParameterError, match=r"frequency_hz = -3.5"):
        rl.nonlinear.quasi_periodic(qc, -3.5, A)
    with pytest.raises(ParameterTypeError, match="initial_guess"):
        rl.nonlinear.quasi_periodic(qc, F1, A, initial_guess=[1.0, 2.0])
    with pytest.raises(ParameterError, match="truncation"):
        rl.nonlinear.quasi_periodic(qc, F1, A, options={"truncation": "circle"})
    # 4 Hz, 0.2 m is a stable period-1 orbit (tests/nonlinear/test_basins_maps.py): no torus
    with pytest.raises(ConvergenceError, match="periodic"):
        rl.nonlinear.quasi_periodic(qc, 4.0, 0.2, harmonics=(2, 2))


def test_periodic_response_names_the_second_frequency(qc, qp44):
    # 100 recorded periods at 3.5 Hz: bins of 0.035 Hz, the parabola-refined peak measured
    # 1.3e-4 Hz from the torus's f₂
    res = rl.periodic_response(qc, F1, A)
    assert res.regime == "quasi-periodic" and res.options["record_periods"] == 100
    assert abs(res.second_frequency_hz - qp44.second_frequency_hz) < 1e-3
    assert rl.periodic_response(qc, 4.0, 0.2).second_frequency_hz is None  # period-1


def test_docstring_example_runs():
    import doctest
    import importlib

    mod = importlib.import_module("ridelab.nonlinear.quasi_periodic")
    assert doctest.testmod(mod, optionflags=doctest.ELLIPSIS).failed == 0


def _rayleigh(eps):
    """Rayleigh's oscillator x'' − ε(ẋ − ẋ³/3) + x = F cos ωt assembled from elements: a unit
    mass on a unit spring and a PolynomialDamper c1 = −ε, c3 = ε/3 (negative linear damping)."""
    from ridelab.model.bodies import PointMass
    from ridelab.model.elements import PolynomialDamper, PolynomialSpring
    from ridelab.model.ports import at, road
    from ridelab.model.vehicle import Output, RoadInput, VehicleModel

    top, ground = at("mass"), road("ground")
    return VehicleModel(
        name=f"rayleigh-{eps:g}",
        bodies=(PointMass(name="mass", mass=1.0),),
        elements=(PolynomialSpring(name="spring", top=top, bottom=ground, k1=1.0),
                  PolynomialDamper(name="damper", top=top, bottom=ground, c1=-eps,
                                   c3=eps / 3)),
        road_inputs=(RoadInput("ground"),),
        outputs=(Output("disp", "displacement", top, unit="m", description="displacement"),),
        gravity=0.0,
    )  # fmt: skip


def test_forced_rayleigh_oscillator_matches_two_frequency_averaging():
    # ω = 2.5 rad/s, F = 1 (no resonance k₁ω + k₂ = 0 of order <= 4). First-order averaging
    # with independent phases: the forced line B = F/(ω² − 1), the free line at 1 rad/s
    # with a² = 4 − 2(Bω)² (the power balance ⟨(−ẋ + ẋ³/3) ẋ_free⟩ = 0). HB minus averaging,
    # measured, is O(ε²): ω₂ − 1 = −2.36e-4 / −9.42e-4, a/a_avg − 1 = 2.9e-4 / 1.15e-3 at
    # ε = 0.05 / 0.1 (ratios 3.99 and 4.00)
    from ridelab.model.ports import at

    w, F = 2.5, 1.0
    B = F / (w * w - 1)
    a_avg = np.sqrt(4 - 2 * (B * w) ** 2)
    errs = []
    for eps in (0.05, 0.1):
        qp = rl.nonlinear.quasi_periodic(
            _rayleigh(eps), w / (2 * np.pi), excitation=rl.HarmonicForce(at("mass"), F, np.pi / 2),
            harmonics=(3, 3),
        )  # fmt: skip
        amp = qp.amplitudes["mass.z"]
        H1, H2 = qp.harmonics
        errs.append((2 * np.pi * qp.second_frequency_hz - 1, amp[H1, H2 + 1] / a_avg - 1,
                     amp[H1 + 1, H2] / B - 1))  # fmt: skip
    e = np.array(errs)
    assert abs(e[0, 0]) < 1e-3 and abs(e[0, 1]) < 1.5e-3 and abs(e[0, 2]) < 1e-3
    np.testing.assert_allclose(e[1, :2] / e[0, :2], 4.0, rtol=0.1)  # the O(ε²) of averaging
