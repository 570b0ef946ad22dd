"""Basins of attraction and regime maps."""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import ridelab as rl
from ridelab.nonlinear import regime_map
from ridelab.options import PeriodicOptions


@pytest.fixture(scope="module")
def wells(holmes_wells, push):
    """x'' + 0.25x' − x + x³ = 0.1 cos(1.4 t): a small period-1 orbit in each well."""
    g = np.linspace(-1.8, 1.8, 13)
    return rl.basins(holmes_wells, 1.4 / (2 * np.pi), excitation=push(0.1),
                     grid={"mass.z": g, "mass.z_dot": g},
                     options=PeriodicOptions(transient_periods=80, record_periods=16,
                                             steps_per_period=100))  # fmt: skip


def test_two_wells_two_period_one_attractors(wells):
    assert len(wells.attractors) == 2
    assert all(a.regime == "period-1" and a.period == 1 for a in wells.attractors)
    centres = sorted(float(a.points[0, 0]) for a in wells.attractors)
    assert centres[0] < -0.5 and centres[1] > 0.5  # one in each well
    assert all(a.lle < 0 for a in wells.attractors)
    fractions = sum(a.fraction for a in wells.attractors) + wells.diverged_fraction
    assert fractions == pytest.approx(1.0)
    # a start at the bottom of a well stays in it
    lab = wells.labels
    left = [a.label for a in wells.attractors if a.points[0, 0] < 0][0]
    i = int(np.argmin(np.abs(wells.grid[0] + 1.0)))
    j = int(np.argmin(np.abs(wells.grid[1])))
    assert lab[i, j] == left


def test_basins_protocol(wells):
    ds = wells.to_xarray()
    assert ds["labels"].dims == ("mass.z", "mass.z_dot")
    s = wells.summary()
    json.dumps(s)
    assert len(s["attractors"]) == 2
    fig = wells.plot()
    assert fig.axes
    matplotlib.pyplot.close("all")


def test_seed002_basin_at_4_hz_is_one_orbit_or_escape(qc):
    g = np.linspace(-1.0, 1.0, 5)
    bs = rl.basins(qc, 4.0, 0.2, grid={"body.z": g, "body.z_dot": 8 * g},
                   options=PeriodicOptions(transient_periods=60, record_periods=8))  # fmt: skip
    assert [a.regime for a in bs.attractors] == ["period-1"]
    assert 0 < bs.diverged_fraction < 0.5
    assert bs.labels[2, 2] == 0  # the static equilibrium reaches the orbit


def test_regime_map_resumes_from_its_store(qc, tmp_path):
    kw = dict(direction="both", options={"transient_periods": 40, "record_periods": 10})
    params = {"excitation.frequency_hz": [2.5, 4.0], "excitation.amplitude": [0.1, 0.2]}
    events = []
    seen = lambda: [(e.done, e.total) for e in events]  # noqa: E731
    rm = regime_map(qc, params, store=tmp_path, progress=events.append, **kw)
    assert seen()[0] == (0, 2) and seen()[-1] == (2, 2)
    assert {e.task for e in events} == {"regime_map"} and events[-1].unit == "rows"
    assert rm.regime_code.shape == (2, 2, 2)
    assert rm.regime()[0, 1] == "period-1" and rm.regime("backward")[0, 0] == "quasi-periodic"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["row_0000.npz", "row_0001.npz"]
    events.clear()
    again = regime_map(qc, params, store=tmp_path, progress=events.append, **kw)
    assert seen() == [(2, 2)]  # nothing recomputed
    assert "loaded from" in events[0].label
    np.testing.assert_array_equal(again.regime_code, rm.regime_code)
    # a different task is recomputed, not loaded
    other = regime_map(qc, params, store=tmp_path, direction="both",
                       options=PeriodicOptions(transient_periods=40, record_periods=12))
    assert other.regime_code.shape == (2, 2, 2)
    ds = rm.to_xarray()
    assert ds["regime_code"].dims == ("direction", "y", "x")
    json.dumps(rm.summary())
    assert rm.plot().axes and rm.plot("body.z").axes
    matplotlib.pyplot.close("all")


def test_regime_map_model_parameter_rows_on_a_process_pool(qc):
    params = {"excitation.frequency_hz": [3.0, 6.0], "tyre.c": [0.0, 400.0]}
    kw = dict(amplitude=0.2,
              options=PeriodicOptions(transient_periods=30, record_periods=6, lyapunov=False))
    seq = regime_map(qc, params, **kw)
    par = regime_map(qc, params, workers=2, **kw)
    np.testing.assert_array_equal(seq.regime_code, par.regime_code)
    np.testing.assert_allclose(seq.equivalent_rms["body.z"], par.equivalent_rms["body.z"])
    assert seq.y_unit.startswith("N")
