"""sweep_response: state carried, both directions, divergence as a regime, parameter kinds."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import ridelab as rl
from ridelab.options import PeriodicOptions

FAST = dict(options=PeriodicOptions(transient_periods=100, record_periods=20),
            outputs=["body_disp"])


@pytest.fixture(scope="module")
def escaping(qc):
    """A = 0.35 m: the motion escapes over the softening spring's barrier at some values."""
    return rl.sweep_response(qc, "excitation.frequency_hz", [2.5, 2.75, 3.0, 3.25, 3.5, 4.0],
                             amplitude=0.35, direction="both", **FAST)  # fmt: skip


def test_divergence_is_a_regime_and_the_next_value_restarts(escaping):
    for b in escaping.branches:
        div = b.diverged
        assert div.any() and not div.all()
        # NaN exactly where diverged
        assert np.all(np.isnan(b.poincare[div])) and np.all(np.isfinite(b.poincare[~div]))
        assert np.all(np.isnan(b.equivalent_rms["body.z"][div]))
        assert np.all(np.isfinite(b.equivalent_rms["body.z"][~div]))
        # every value after a diverged one (in sweep order) restarted, and only those
        order = np.arange(div.size) if b.direction == "forward" else np.arange(div.size)[::-1]
        prev_div = np.r_[False, div[order][:-1]]
        np.testing.assert_array_equal(b.restarted[order], prev_div)
        assert len(b.failures) == div.sum()
        assert all("restarts from the static equilibrium" in f for f in b.failures)
    ds = escaping.to_xarray()
    bad = ds["regime"].values == "diverged"
    assert np.array_equal(np.isnan(ds["equivalent_rms.body.z"].values), bad)
    s = escaping.summary()
    json.dumps(s)
    assert s["forward"]["restarted_values"]


def test_forward_and_backward_on_two_threads_equal_one_after_the_other(qc):
    kw = dict(amplitude=0.2, direction="both", **FAST)
    f = np.linspace(3.0, 5.0, 5)
    two = rl.sweep_response(qc, "excitation.frequency_hz", f, workers=2, **kw)
    one = rl.sweep_response(qc, "excitation.frequency_hz", f, workers=1, **kw)
    for a, b in zip(two.branches, one.branches, strict=True):
        np.testing.assert_array_equal(a.poincare, b.poincare)
        assert a.regime == b.regime


def test_state_is_carried_from_value_to_value(qc):
    """Three sweeps values at 2.5 Hz (a torus: the state never settles) = one run of 3 × 8
    periods: each value starts where the previous one ended."""
    sw = rl.sweep_response(qc, "excitation.frequency_hz", [2.5, 2.5, 2.5], amplitude=0.2,
                           options=PeriodicOptions(transient_periods=5, record_periods=3,
                                                   lyapunov=False),
                           outputs=["body_disp"])  # fmt: skip
    b = sw.forward
    pr = rl.periodic_response(qc, 2.5, 0.2, options=PeriodicOptions(transient_periods=21,
                                                                    record_periods=3,
                                                                    lyapunov=False),
                              outputs=["body_disp"])  # fmt: skip
    np.testing.assert_allclose(b.poincare[2], pr.poincare, rtol=1e-10, atol=1e-12)
    assert np.abs(b.poincare[2] - b.poincare[1]).max() > 1e-3  # not converged: a real test
    np.testing.assert_allclose(b.final_state[2], list(pr.final_state.values()), rtol=1e-10)


def test_backward_runs_in_reverse_and_reports_in_the_given_order(qc):
    f = np.array([3.0, 3.5, 4.0])
    sw = rl.sweep_response(qc, "excitation.frequency_hz", f, amplitude=0.2, direction="backward",
                           options=PeriodicOptions(transient_periods=40, record_periods=4,
                                                   lyapunov=False),
                           outputs=["body_disp"])  # fmt: skip
    assert sw.forward is None and sw.backward is not None
    np.testing.assert_array_equal(sw.backward.values, f)
    pr = rl.periodic_response(qc, 4.0, 0.2, options=PeriodicOptions(transient_periods=40,
                                                                    record_periods=4,
                                                                    lyapunov=False),
                              outputs=["body_disp"])  # fmt: skip
    np.testing.assert_allclose(sw.backward.poincare[2], pr.poincare)  # 4 Hz ran first
    assert list(sw.to_xarray()["direction"].values) == ["backward"]


def test_amplitude_and_model_parameter_sweeps(qc):
    amp = rl.sweep_response(qc, "excitation.amplitude", [0.0, 0.1, 0.2], frequency_hz=8.0,
                            options=PeriodicOptions(transient_periods=60, record_periods=8),
                            outputs=["body_disp"])  # fmt: skip
    assert amp.parameter_unit == "m" and amp.fixed == {"frequency_hz": 8.0}
    eq = amp.forward.equivalent_rms["body.z"]
    assert eq[0] < eq[1] < eq[2]
    tyre = rl.sweep_response(qc, "tyre.c", [0.0, 400.0], frequency_hz=8.0, amplitude=0.2,
                             options=PeriodicOptions(transient_periods=60, record_periods=8),
                             outputs=["body_disp"])  # fmt: skip
    assert tyre.parameter_unit == "N*s/m" or tyre.parameter_unit.startswith("N")
    assert tyre.fixed == {"frequency_hz": 8.0, "amplitude_m": 0.2}
    assert np.all(np.isfinite(tyre.forward.lle))


def test_force_excitation_sweep(linear_sdof, push):
    sw = rl.sweep_response(linear_sdof, "excitation.amplitude", [0.1, 0.2], frequency_hz=0.25,
                           excitation=push(0.0), options=PeriodicOptions(transient_periods=60,
                                                                         record_periods=4),
                           outputs=["disp"])  # fmt: skip
    assert sw.parameter_unit == "N"
    a = sw.forward.harmonics["disp"][:, 1]
    assert a[1] == pytest.approx(2 * a[0], rel=1e-9)  # linear


@pytest.mark.parametrize("workers", [1, 2])
def test_progress_events(qc, workers):
    events = []
    rl.sweep_response(qc, "excitation.frequency_hz", [3.0, 4.0], amplitude=0.2, direction="both",
                      options=PeriodicOptions(transient_periods=4, record_periods=2),
                      outputs=["body_disp"], workers=workers, progress=events.append)  # fmt: skip
    assert [(e.done, e.total) for e in events] == [(1, 4), (2, 4), (3, 4), (4, 4)]
    assert all(e.task == "sweep_response" and e.unit == "values" for e in events)
    labels = sorted(e.label for e in events)
    assert labels == [f"{d}: excitation.frequency_hz = {v}" for d in ("backward", "forward")
                      for v in (3, 4)]  # fmt: skip


def test_a_moved_keyword_names_its_new_home(qc):
    with pytest.raises(rl.errors.ParameterTypeError,
                       match=r"sweep_response\(transient_periods=4\): this keyword is now "
                             r"options=PeriodicOptions\(transient_periods=4\)"):  # fmt: skip
        rl.sweep_response(qc, "excitation.frequency_hz", [3.0], amplitude=0.2,
                          transient_periods=4)  # fmt: skip


def test_sweep_result_protocol_and_figures(escaping):
    df = escaping.to_dataframe()
    assert {"direction", "regime", "lle [1/s]", "equivalent_rms.body.z [m]"} <= set(df.columns)
    assert len(df) == 12
    fig = escaping.plot()
    assert len(fig.axes) == 2
    fig = escaping.plot(["body.z", "body_disp"], kind="amplitude")
    assert len(fig.axes) == 4
    with pytest.raises(rl.errors.UnknownOutputError, match="not a state"):
        escaping.plot(["body_disp"], kind="bifurcation")
    assert len(escaping.plot(["body_disp"]).axes) == 2  # an output: the amplitudes
    with pytest.raises(rl.errors.ParameterError, match="kind"):
        escaping.plot(kind="phase")
    assert "sweep" in escaping._repr_html_() or "SweepResult" in escaping._repr_html_()
    matplotlib.pyplot.close("all")


def test_find_jumps_rules():
    from ridelab.nonlinear.sweep import find_jumps

    v = np.arange(6.0)
    y = np.array([1.0, 1.1, 1.2, 3.0, 3.1, 3.2])  # one step of 1.8 between 2 and 3
    rms = {"q": y}
    mean = {"q": np.array([0.0, 0.0, 1e-6, 0.0, 0.0, 0.0])}  # insignificant mean
    jumps = find_jumps("forward", v, range(6), ["q"], {"equivalent_rms": rms, "mean": mean},
                       threshold=0.1)  # fmt: skip
    assert len(jumps) == 1
    j = jumps[0]
    assert (j.value_before, j.value_after, j.measure) == (2.0, 3.0, "equivalent_rms")
    assert j.relative_size == pytest.approx(1.8 / 2.2)
    # a steep but smooth flank is not a jump
    smooth = {"q": np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])}
    assert not find_jumps("forward", v, range(6), ["q"],
                          {"equivalent_rms": smooth, "mean": mean}, threshold=0.1)  # fmt: skip
