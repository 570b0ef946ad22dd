"""Bad input gets a ridelab.errors exception naming the thing, its value and the rule."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.errors import (
    ParameterError,
    ParameterTypeError,
    UnknownOutputError,
    UnknownParameterError,
)
from ridelab.options import PeriodicOptions

F = np.linspace(3.0, 4.0, 3)


@pytest.mark.parametrize("f", [0.0, -1.0, float("nan"), float("inf")])
def test_frequency_must_be_positive(qc, f):
    with pytest.raises(ParameterError, match=r"frequency_hz = .*> 0 \(Hz\)"):
        rl.periodic_response(qc, f, 0.2)


def test_frequency_type(qc):
    with pytest.raises(ParameterTypeError, match="frequency_hz = '4'"):
        rl.periodic_response(qc, "4", 0.2)


def test_amplitude_must_be_nonnegative(qc):
    with pytest.raises(ParameterError, match=r"amplitude = -0.1: must be finite and >= 0 \(m\)"):
        rl.periodic_response(qc, 4.0, -0.1)
    with pytest.raises(ParameterTypeError, match="amplitude = None"):
        rl.periodic_response(qc, 4.0)


@pytest.mark.parametrize("steps", [15, 0, -200])
def test_steps_per_period_at_least_16(qc, steps):
    with pytest.raises(ParameterError, match=f"steps_per_period = {steps}: must be an int >= 16"):
        rl.periodic_response(qc, 4.0, 0.2, options={"steps_per_period": steps})
    with pytest.raises(ValueError, match=f"steps_per_period = {steps}: must be an int >= 16"):
        PeriodicOptions(steps_per_period=steps)  # a pydantic ValidationError, a ValueError


def test_steps_per_period_too_few_for_the_fastest_mode(qc):
    with pytest.raises(ParameterError, match=r"steps_per_period = 16: too few at f = 0.5 Hz.*>= "):
        rl.periodic_response(qc, 0.5, 0.2, options=PeriodicOptions(steps_per_period=16))


@pytest.mark.parametrize(
    ("kw", "error", "match"),
    [
        ({"options": {"record_periods": 1}}, ParameterError,
         "record_periods = 1: must be an int >= 2"),
        ({"options": {"transient_periods": -1}}, ParameterError, "transient_periods = -1"),
        ({"options": {"samples_per_period": 30}}, ParameterError,
         "samples_per_period = 30: must divide steps_per_period"),
        ({"options": {"section_tol": 0.0}}, ParameterError, "section_tol = 0.0"),
        ({"options": {"lle_batches": 1}}, ParameterError, "lle_batches = 1: must be an int >= 2"),
        ({"options": {"lyapunov": 1}}, ParameterTypeError, "lyapunov = 1"),
        ({"options": {"record_periods": 2.5}}, ParameterTypeError, "record_periods = 2.5"),
        ({"options": {"transient": 10}}, ParameterError,
         "options: PeriodicOptions has no field 'transient' \\(fields: transient_periods"),
        ({"options": 300}, ParameterTypeError,
         "options = 300 \\(int\\): expected a PeriodicOptions"),
        ({"outputs": ["nope"]}, UnknownOutputError, "nope"),
        ({"phase": "x"}, ParameterTypeError, "phase = 'x'"),
    ],
)  # fmt: skip
def test_option_checks(qc, kw, error, match):
    with pytest.raises(error, match=match):
        rl.periodic_response(qc, 4.0, 0.2, **kw)


@pytest.mark.parametrize(
    ("call", "old", "new"),
    [
        (lambda qc, **kw: rl.periodic_response(qc, 4.0, 0.2, **kw), "transient_periods=60",
         "PeriodicOptions\\(transient_periods=60\\)"),
        (lambda qc, **kw: rl.sweep_response(qc, "excitation.frequency_hz", F, amplitude=0.2, **kw),
         "lyapunov=False", "PeriodicOptions\\(lyapunov=False\\)"),
        (lambda qc, **kw: rl.nonlinear.regime_map(
            qc, {"excitation.frequency_hz": F, "excitation.amplitude": [0.1]}, **kw),
         "record_periods=10", "PeriodicOptions\\(record_periods=10\\)"),
        (lambda qc, **kw: rl.basins(qc, 4.0, 0.2, grid={"body.z": [0.0], "body.z_dot": [0.0]},
                                    **kw),
         "steps_per_period=400", "PeriodicOptions\\(steps_per_period=400\\)"),
        (lambda qc, **kw: rl.nonlinear.lyapunov_spectrum(qc, 4.0, 0.2, **kw), "periods=50",
         "PeriodicOptions\\(record_periods=50\\)"),
        (lambda qc, **kw: rl.nonlinear.lyapunov_spectrum(qc, 4.0, 0.2, **kw), "n_batches=5",
         "PeriodicOptions\\(lle_batches=5\\)"),
    ],
)  # fmt: skip
def test_a_moved_keyword_says_where_it_went(qc, call, old, new):
    name, value = old.split("=")
    with pytest.raises(ParameterTypeError, match=f"{old}\\): this keyword is now options={new}"):
        call(qc, **{name: eval(value)})  # noqa: S307 - the test's own literals


def test_two_moved_keywords_at_once(qc):
    with pytest.raises(ParameterTypeError, match=(
            r"\(transient_periods=60, record_periods=8\): these keywords are now "
            r"options=PeriodicOptions\(transient_periods=60, record_periods=8\) \(or "
            r"options=\{'transient_periods': 60, 'record_periods': 8\}\)")):  # fmt: skip
        rl.periodic_response(qc, 4.0, 0.2, transient_periods=60, record_periods=8)


def test_lyapunov_spectrum_needs_ten_periods(qc):
    with pytest.raises(ParameterError, match="options.record_periods = 5: must be an int >= 10"):
        rl.nonlinear.lyapunov_spectrum(qc, 4.0, 0.2, options={"record_periods": 5})


def test_unknown_state_name(qc):
    with pytest.raises(ParameterError, match=r"initial_state\['body.y'\].*no state 'body.y'"):
        rl.periodic_response(qc, 4.0, 0.2, initial_state={"body.y": 0.1})
    with pytest.raises(ParameterError, match="initial_state has shape"):
        rl.periodic_response(qc, 4.0, 0.2, initial_state=[0.0, 1.0])


def test_amplitude_and_excitation_together(qc):
    with pytest.raises(ParameterError, match="give one of them"):
        rl.periodic_response(qc, 4.0, 0.2, excitation=rl.HarmonicRoad(0.1))
    with pytest.raises(ParameterTypeError, match="excitation"):
        rl.periodic_response(qc, 4.0, excitation=0.2)


def test_model_type():
    with pytest.raises(ParameterTypeError, match="model"):
        rl.periodic_response("bifurcation-quarter-car", 4.0, 0.2)


def test_sweep_values_empty_and_bad(qc):
    with pytest.raises(ParameterError, match=r"values = \[\]: give at least one"):
        rl.sweep_response(qc, "excitation.frequency_hz", [], amplitude=0.2)
    with pytest.raises(ParameterError, match=r"values\[1\] = -1.0: must be finite and > 0 \(Hz\)"):
        rl.sweep_response(qc, "excitation.frequency_hz", [2.0, -1.0], amplitude=0.2)
    with pytest.raises(ParameterError, match=r"values\[0\] = -0.1.*>= 0 \(m\)"):
        rl.sweep_response(qc, "excitation.amplitude", [-0.1], frequency_hz=4.0)
    with pytest.raises(ParameterError, match=r"values\[0\] = nan: must be finite"):
        rl.sweep_response(qc, "excitation.frequency_hz", [np.nan], amplitude=0.2)


def test_sweep_unknown_parameter(qc):
    with pytest.raises(UnknownParameterError, match="'tyre.q'.*has no parameter 'q'"):
        rl.sweep_response(qc, "tyre.q", [1.0], amplitude=0.2, frequency_hz=4.0)
    with pytest.raises(UnknownParameterError, match="'tire'"):
        rl.sweep_response(qc, "tire.c", [1.0], amplitude=0.2, frequency_hz=4.0)
    with pytest.raises(UnknownParameterError, match="excitation parameters are"):
        rl.sweep_response(qc, "excitation.speed", [1.0], amplitude=0.2, frequency_hz=4.0)
    with pytest.raises(ParameterTypeError, match="parameter = 3"):
        rl.sweep_response(qc, 3, [1.0], amplitude=0.2, frequency_hz=4.0)


def test_sweep_model_parameter_value_checked(qc):
    with pytest.raises(ParameterError, match=r"body.mass = -1.0"):
        rl.sweep_response(qc, "body.mass", [250.0, -1.0], amplitude=0.2, frequency_hz=4.0)


def test_sweep_fixed_settings(qc):
    with pytest.raises(ParameterError, match="frequency_hz = 4.0: the frequency is the swept"):
        rl.sweep_response(qc, "excitation.frequency_hz", F, amplitude=0.2, frequency_hz=4.0)
    with pytest.raises(ParameterTypeError, match="frequency_hz = None"):
        rl.sweep_response(qc, "tyre.c", [100.0], amplitude=0.2)
    with pytest.raises(ParameterError, match="amplitude = 0.2: the amplitude is the swept"):
        rl.sweep_response(qc, "excitation.amplitude", [0.1], amplitude=0.2, frequency_hz=4.0)
    with pytest.raises(ParameterError, match="direction = 'up'"):
        rl.sweep_response(qc, "excitation.frequency_hz", F, amplitude=0.2, direction="up")
    with pytest.raises(ParameterError, match="workers = 3"):
        rl.sweep_response(qc, "excitation.frequency_hz", F, amplitude=0.2, workers=3)
    with pytest.raises(ParameterError, match="initial_state"):
        rl.sweep_response(qc, "excitation.frequency_hz", F, amplitude=0.2,
                          initial_state={"x": 1.0})  # fmt: skip


def test_basins_grid_checks(qc):
    with pytest.raises(ParameterError, match="expected exactly two state names"):
        rl.basins(qc, 4.0, 0.2, grid={"body.z": [0.0]})
    with pytest.raises(ParameterError, match=r"grid\['body.w'\].*no state"):
        rl.basins(qc, 4.0, 0.2, grid={"body.z": [0.0], "body.w": [0.0]})
    with pytest.raises(ParameterError, match=r"grid\['body.z'\] = \[\]"):
        rl.basins(qc, 4.0, 0.2, grid={"body.z": [], "body.z_dot": [0.0]})
    with pytest.raises(ParameterTypeError, match="grid = "):
        rl.basins(qc, 4.0, 0.2, grid=[1, 2])


def test_regime_map_checks(qc):
    from ridelab.nonlinear import regime_map

    with pytest.raises(ParameterTypeError, match="exactly two parameter"):
        regime_map(qc, {"excitation.frequency_hz": F}, amplitude=0.2)
    with pytest.raises(ParameterError, match="quantities"):
        regime_map(qc, {"excitation.frequency_hz": F, "excitation.amplitude": [0.1]},
                   quantities=["nope"])  # fmt: skip
    with pytest.raises(ParameterError, match=r"values = \[\]"):
        regime_map(qc, {"excitation.frequency_hz": F, "excitation.amplitude": []})
