"""periodic_response: the result, its conventions and its protocol."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import DivergenceError, IntegrationError
from ridelab.options import PeriodicOptions


@pytest.fixture(scope="module")
def sdof_response(linear_sdof, push):
    return rl.periodic_response(linear_sdof, 0.25, excitation=push(0.5),
                                options=PeriodicOptions(transient_periods=60,
                                                        record_periods=12))  # fmt: skip


def test_harmonics_of_a_linear_sdof_are_the_closed_form(sdof_response):
    w = 2 * np.pi * 0.25
    H = 1.0 / (1.0 - w**2 + 1j * 0.2 * w)  # x = Re(H F e^{iωt}) for F cos ωt
    pr = sdof_response
    assert pr.regime == "period-1" and pr.period == 1
    assert pr.harmonics["disp"][1] == pytest.approx(0.5 * abs(H), rel=1e-6)
    assert pr.harmonics["disp"][0] == pytest.approx(0.0, abs=1e-9)  # index 0: the mean
    assert np.all(pr.harmonics["disp"][2:] < 1e-9)
    # cosine phase relative to the window start (a whole number of periods after t = 0)
    assert pr.harmonic_phases["disp"][1] == pytest.approx(np.angle(H), abs=1e-5)
    assert pr.equivalent_rms["disp"] == pytest.approx(0.5 * abs(H), rel=1e-6)
    assert pr.max["disp"] == pytest.approx(0.5 * abs(H), rel=1e-3)
    np.testing.assert_allclose(pr.harmonic_frequencies_hz[:3], [0.0, 0.25, 0.5])
    # LLE of a linear SDOF: −ζωn = −c/2m
    assert pr.lle == pytest.approx(-0.1, rel=0.02)


def test_states_and_outputs_are_both_analysed(sdof_response):
    pr = sdof_response
    assert pr.quantities == ("disp", "vel", "acc", "spring_force", "mass.z", "mass.z_dot")
    assert pr.equivalent_rms["mass.z"] == pytest.approx(pr.equivalent_rms["disp"], rel=1e-9)
    assert pr.units["mass.z_dot"] == "m/s"
    np.testing.assert_array_equal(pr["mass.z"], pr.states[:, 0])
    np.testing.assert_array_equal(pr.outputs["disp"], pr["disp"])


def test_shapes_and_time_axis(sdof_response):
    pr = sdof_response
    assert pr.poincare.shape == (12, 2)
    assert pr.states.shape == (12 * 200, 2) and pr.output_values.shape == (4, 12 * 200)
    assert pr.t[0] == pytest.approx(60 * 4.0) and pr.t[1] - pr.t[0] == pytest.approx(4.0 / 200)
    # the Poincaré points are the states at t = kT
    np.testing.assert_allclose(pr.poincare, pr.states[::200])
    assert not pr.poincare.flags.writeable


def test_initial_state_as_mapping_or_array_and_continuation(qc):
    kw = dict(options={"transient_periods": 20, "record_periods": 4, "lyapunov": False},
              outputs=["body_disp"])
    x0 = {"body.z": -0.4737, "body.z_dot": -2.2901, "wheel.z": -0.0728, "wheel.z_dot": 5.1517}
    a = rl.periodic_response(qc, 4.0, 0.2, initial_state=x0, **kw)
    order = rl.assemble(qc).state_names
    b = rl.periodic_response(qc, 4.0, 0.2, initial_state=[x0[n] for n in order], **kw)
    np.testing.assert_array_equal(a.poincare, b.poincare)
    # the final state continues the run: 20 more periods from it = the 24th period onwards
    c = rl.periodic_response(qc, 4.0, 0.2, initial_state=a.final_state,
                             options=PeriodicOptions(transient_periods=0, record_periods=2,
                                                     lyapunov=False),
                             outputs=["body_disp"])  # fmt: skip
    d = rl.periodic_response(qc, 4.0, 0.2, initial_state=x0,
                             options=PeriodicOptions(transient_periods=24, record_periods=2,
                                                     lyapunov=False),
                             outputs=["body_disp"])  # fmt: skip
    np.testing.assert_allclose(c.poincare, d.poincare, rtol=1e-12, atol=1e-12)


def test_divergence_raises_with_time_and_state(qc):
    with pytest.raises(DivergenceError, match="period") as info:
        rl.periodic_response(qc, 4.0, 0.6, outputs=["body_disp"])
    err = info.value
    assert isinstance(err, IntegrationError)
    assert err.t > 0 and set(err.state) == set(rl.assemble(qc).state_names)
    assert "body.z =" in str(err)


def test_samples_per_period_subsamples_the_record(linear_sdof, push):
    pr = rl.periodic_response(linear_sdof, 0.25, excitation=push(0.5),
                              options=PeriodicOptions(transient_periods=60, record_periods=12,
                                                      samples_per_period=20))  # fmt: skip
    assert pr.states.shape == (240, 2)
    w = 2 * np.pi * 0.25
    assert pr.harmonics["disp"][1] == pytest.approx(0.5 / abs(1 - w**2 + 0.2j * w), rel=1e-6)


def test_result_protocol(sdof_response):
    pr = sdof_response
    ds = pr.to_xarray()
    assert ds["poincare"].dims == ("record", "state")
    assert ds["disp"].attrs["units"] == "m" and ds.attrs["regime"] == "period-1"
    df = pr.to_dataframe()
    assert list(df.columns[:3]) == ["t [s]", "disp [m]", "vel [m/s]"] and len(df) == pr.t.size
    assert "mass.z [m]" in df.columns
    s = pr.summary()
    json.dumps(s)
    assert s["analysis"] == "periodic_response" and s["regime"] == "period-1"
    assert "period-1" in pr._repr_html_()
    fig = pr.plot()
    assert len(fig.axes) == 2
    fig2 = pr.plot(["mass.z", "acc"])
    assert len(fig2.axes) == 4
    f, amp = pr.spectrum("disp")
    assert f[np.argmax(amp)] == pytest.approx(0.25)
    matplotlib.pyplot.close("all")


def test_road_phase_shifts_the_section(qc):
    kw = dict(options=PeriodicOptions(transient_periods=60, record_periods=2, lyapunov=False),
              outputs=["body_disp"])
    a = rl.periodic_response(qc, 8.0, 0.2, **kw)
    b = rl.periodic_response(qc, 8.0, 0.2, phase=np.pi, **kw)
    assert not np.allclose(a.poincare[-1], b.poincare[-1])
    assert b.equivalent_rms["body.z"] == pytest.approx(a.equivalent_rms["body.z"], rel=1e-6)


def test_lyapunov_spectrum_reports_progress_per_period(linear_sdof, push, capsys):
    events = []
    ls = rl.nonlinear.lyapunov_spectrum(
        linear_sdof, 0.25, excitation=push(0.5), progress=events.append,
        options={"transient_periods": 5, "record_periods": 10, "steps_per_period": 50},
    )  # fmt: skip
    assert ls.periods == 10 and [e.done for e in events] == list(range(1, 11))
    assert {(e.task, e.total, e.unit) for e in events} == {("lyapunov_spectrum", 10, "periods")}
    # the sum of the exponents of x'' + 0.2x' + x is the trace −c/m
    assert ls.total == pytest.approx(-0.2, abs=1e-6)
    rl.nonlinear.lyapunov_spectrum(linear_sdof, 0.25, excitation=push(0.5), progress=True,
                                   options={"transient_periods": 0, "record_periods": 10,
                                            "steps_per_period": 50})  # fmt: skip
    assert "progress: lyapunov_spectrum: 10/10 periods (100 %)" in capsys.readouterr().err
