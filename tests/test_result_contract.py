"""Every analysis result passes one contract (the result protocol of ``ridelab.results``):
labelled outputs with units, ``to_xarray`` as the canonical form, ``to_dataframe`` derived,
a JSON summary in one vocabulary, ``plot -> Figure`` without touching the backend, a notebook
table, immutability."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping

import matplotlib
import numpy as np
import pandas as pd
import pytest
import xarray as xr

import ridelab as rl
from ridelab.errors import UnknownOutputError
from ridelab.options import PeriodicOptions
from ridelab.results import SUMMARY_KEYS, Result

CAR = rl.preset("seed000-calibrated-half-car", alpha=0.8)
QC = rl.preset("elantra-quarter-car")
NLQC = rl.preset("bifurcation-quarter-car")
ROAD = rl.road.iso8608("C", n_min=0.01, n_max=10.0)
F = np.linspace(0.1, 30.0, 300)


def _analyses():
    bump = rl.road.bump(0.05, start=0.1, duration=0.1)
    return {
        "modes": lambda: rl.modes(CAR),
        "frequency_response": lambda: rl.frequency_response(QC, F),
        "random_response/pem": lambda: rl.random_response(CAR, ROAD, speed=20.0, f=F),
        "random_response/lyapunov": lambda: rl.random_response(
            QC, rl.road.iso8608("C"), speed=20.0, f=F, method="lyapunov",
            outputs=["body_acc", "sws"],
        ),
        "equivalent_linearization": lambda: rl.equivalent_linearization(
            CAR, ROAD, speed=20.0, f=F
        ),
        "simulation": lambda: rl.simulate(CAR, bump, speed=20.0, duration=0.5, dt=1e-3),
        "monte_carlo": lambda: rl.monte_carlo(
            QC, ROAD, speed=20.0, n=4, duration=4.0, dt=2e-3, seed=1
        ),
        "periodic_response": lambda: rl.periodic_response(
            NLQC, 3.0, 0.2, options=PeriodicOptions(transient_periods=40, record_periods=16)
        ),
        "sweep_response": lambda: rl.sweep_response(
            NLQC, "excitation.frequency_hz", np.linspace(3.0, 5.0, 3), amplitude=0.2,
            direction="both", options=PeriodicOptions(transient_periods=30, record_periods=8),
        ),
        "basins": lambda: rl.basins(
            NLQC, 4.0, 0.2, grid={"body.z": np.linspace(-0.5, 0.5, 3),
                                  "body.z_dot": np.linspace(-2.0, 2.0, 3)},
            options={"transient_periods": 20, "record_periods": 8},
        ),
        "harmonic_balance": lambda: rl.harmonic_balance(NLQC, 3.0, amplitude=0.2, harmonics=8),
        "continuation": lambda: rl.continuation(
            NLQC, "excitation.frequency_hz", 3.5, 5.0, amplitude=0.2, harmonics=8
        ),
    }


@pytest.fixture(scope="module")
def results():
    return {name: fn() for name, fn in _analyses().items()}


@pytest.fixture(params=list(_analyses()))
def result(request, results):
    return results[request.param]


def test_is_a_result_with_labelled_outputs(result):
    assert isinstance(result, Result)
    assert isinstance(result.outputs, tuple) and all(isinstance(o, str) for o in result.outputs)
    assert isinstance(result.units, Mapping)
    for o in result.outputs:
        assert o in result.units


def test_to_xarray_is_canonical_and_to_dataframe_derived(result):
    ds = result.to_xarray()
    assert isinstance(ds, xr.Dataset)
    for name in ds.data_vars:
        # a stack of several quantities (a periodic orbit's states) describes its units
        assert "units" in ds[name].attrs or "units_description" in ds[name].attrs, name
    for coord in ds.coords:
        if ds[coord].dtype.kind == "f":
            assert "units" in ds[coord].attrs, coord
    df = result.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) > 0
    assert any("[" in str(c) for c in df.columns)


def test_summary_is_json_in_one_vocabulary(result):
    s = result.summary()
    json.dumps(s)
    assert s["analysis"] == result.analysis
    assert s["outputs"] == list(result.outputs)
    assert "model" in s
    # the periodic analyses report the states beside the outputs
    quantities = set(result.outputs) | set(getattr(result, "state_names", ()))
    for key in ("mean", "std", "rms", "weighted_rms_m_s2", "peak_frequency_hz", "dtl_ratio",
                "equivalent_rms"):
        if key in s:
            assert set(s[key]) <= quantities, key
            assert all(np.isfinite(v) for v in s[key].values()), key
    unknown_per_output = {
        k for k, v in s.items() if isinstance(v, dict) and set(v) in (set(result.outputs),
                                                                       quantities)
    } - set(SUMMARY_KEYS)
    # per-output dictionaries use the shared vocabulary
    assert unknown_per_output <= {"rms_ci", "peak"}, unknown_per_output


def test_plot_returns_a_figure_and_never_switches_the_backend(result):
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    backend = matplotlib.get_backend()
    fig = result.plot()
    assert isinstance(fig, Figure)
    plt.close(fig)
    if result.outputs:
        fig = result.plot(outputs=[result.outputs[0]])
        assert isinstance(fig, Figure)
        plt.close(fig)
        with pytest.raises(UnknownOutputError, match="nope"):
            result.plot(outputs=["nope"])
    assert matplotlib.get_backend() == backend


def test_repr_html_is_a_table_without_nan(result):
    text = result._repr_html_()
    assert "<table>" in text and "nan" not in text.lower()


def test_results_are_frozen(result):
    field = dataclasses.fields(result)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(result, field, None)


def test_to_mat_round_trips_the_arrays_and_the_summary(result, tmp_path):
    from scipy.io import loadmat

    path = result.to_mat(tmp_path / "result.mat")
    mat = loadmat(path, simplify_cells=True)
    ds = result.to_xarray()
    name = next(iter(ds.data_vars))
    key = name.replace(".", "_")
    np.testing.assert_allclose(np.squeeze(mat[key]), np.squeeze(ds[name].values))
    assert mat["summary"]["analysis"] == result.analysis


def test_repr_is_one_line_and_names_the_result(result):
    text = repr(result)
    assert "\n" not in text and len(text) <= 200, text
    assert text.startswith(type(result).__name__ + "(")
    assert "array(" not in text


def test_every_to_xarray_is_quantified_by_pint(result):
    pint_xarray = pytest.importorskip("pint_xarray")  # noqa: F841
    ds = result.to_xarray()
    for var in (*ds.coords.values(), *ds.data_vars.values()):
        assert var.attrs.get("units") != "-", var.name
    quantified = ds.pint.quantify()
    name = next(iter(ds.data_vars))
    assert str(quantified[name].pint.units) != "" or ds[name].attrs.get("units") in ("1",)


def test_repr_html_holds_the_key_numbers(results):
    modes = results["modes"]
    html = modes._repr_html_()
    for f, z in zip(modes.natural_frequencies_hz, modes.damping_ratios, strict=True):
        assert f"{f:.4g}" in html and f"{z:.4g}" in html
    frf = results["frequency_response"]
    mag = np.abs(frf.H[:, 0, 0])
    html = frf._repr_html_()
    assert f"{mag.max():.4g}" in html and f"{frf.f[np.argmax(mag)]:.4g}" in html
    basins = results["basins"]
    html = basins._repr_html_()
    for t in basins.attractors:
        assert f"{t.fraction:.4g}" in html


def test_plot_under_the_inline_backend_leaves_no_open_pyplot_figure(results, monkeypatch):
    import matplotlib.pyplot as plt

    import ridelab.results.base as base

    plt.close("all")
    monkeypatch.setattr(base, "_inline_backend", lambda: True)
    fig = results["modes"].plot()
    # the notebook shows the returned figure once; pyplot holds none to show a second time
    assert plt.get_fignums() == [] and fig.axes
    monkeypatch.setattr(base, "_inline_backend", lambda: False)
    fig = results["modes"].plot()
    assert plt.get_fignums() == [fig.number]
    plt.close("all")
