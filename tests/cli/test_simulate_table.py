"""A ``[simulate]`` table that is accepted is run; no accepted table is ignored.

The original failure: ``[simulate]`` validated, ran nothing and the run exited 0.
"""

from __future__ import annotations

import json
import tomllib
import typing

import pandas as pd
import pytest
from pydantic import BaseModel
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app
from ridelab.io.run import OWN_COMMAND, TASKS, run_scenario
from ridelab.io.scenario import ANALYSES, INPUT_TABLES, Scenario, parse_scenario

runner = CliRunner()

SIMULATE = """
speeds = [20.0]
[vehicle]
preset = "elantra-quarter-car"
[road]
iso8608 = "C"
[simulate]
n = 3
duration = 3.0
dt = 2e-3
seed = 7
outputs = ["body_acc", "sws"]
[simulate.bump]
height = 0.05
start = 0.5
duration = 0.2
"""


def test_simulate_runs_monte_carlo_and_the_bump(tmp_path):
    path = tmp_path / "sim.toml"
    path.write_text(SIMULATE)
    res = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out"), "--json"])
    assert res.exit_code == 0, res.output
    task = json.loads(res.stdout)["results"]["simulate"]["20.0"]
    mc, bump = task["monte_carlo"], task["bump"]
    # independent: the library calls with the same model, road and settings
    car = rl.preset("elantra-quarter-car")
    ref = rl.monte_carlo(
        car,
        rl.road.iso8608("C"),
        speed=20.0,
        n=3,
        duration=3.0,
        dt=2e-3,
        seed=7,
        outputs=["body_acc", "sws"],
    )
    assert mc["rms"]["sws"] == pytest.approx(ref.rms["sws"], rel=1e-12)
    assert mc["rms_ci"]["body_acc"] == pytest.approx(list(ref.rms_ci["body_acc"]), rel=1e-12)
    assert mc["weighted_rms_m_s2"]["body_acc"] == pytest.approx(ref.weighted_rms["body_acc"])
    assert mc["units"] == {"body_acc": "m/s^2", "sws": "m"} and mc["n"] == 3
    sim = rl.simulate(
        car,
        rl.road.bump(0.05, start=0.5, duration=0.2),
        speed=20.0,
        duration=3.0,
        dt=2e-3,
        outputs=["body_acc", "sws"],
    )
    assert bump["metrics"]["sws"]["max"] == pytest.approx(sim.metrics()["sws"]["max"])
    folder = tmp_path / "out" / "simulate" / "000_v20.0"
    psd = pd.read_csv(folder / "monte_carlo_psd.csv")
    assert {"f [Hz]", "sws PSD [(m)^2/Hz]", "sws PSD lower [(m)^2/Hz]"} <= set(psd.columns)
    assert (psd["sws PSD lower [(m)^2/Hz]"] <= psd["sws PSD [(m)^2/Hz]"]).all()
    assert pd.read_csv(folder / "monte_carlo.csv").set_index("output").loc["sws", "unit"] == "m"
    assert "body_acc [m/s^2]" in pd.read_csv(folder / "bump.csv").columns
    for png in ("monte_carlo_psd.png", "bump.png"):
        assert (folder / png).read_bytes()[:4] == b"\x89PNG"


def _tables() -> dict[str, type[BaseModel]]:
    """Every table (sub-model field) of the Scenario schema."""
    out = {}
    for name, field in Scenario.model_fields.items():
        for cls in (field.annotation, *typing.get_args(field.annotation)):
            if isinstance(cls, type) and issubclass(cls, BaseModel):
                out[name] = cls
    return out


EVERY_TABLE = """
speeds = [20.0]
[vehicle]
preset = "elantra-quarter-car"
[road]
iso8608 = "C"
[modes]
[frf]
n = 20
[random]
n = 50
outputs = ["sws"]
[equivalent_linearization]
n = 50
outputs = ["sws"]
[simulate]
n = 2
duration = 3.0
dt = 2e-3
outputs = ["sws"]
[simulate.bump]
height = 0.02
[control]
weights = { body_acc = 1.0, sws = 1e4 }
n = 50
[control.monte_carlo]
n = 2
duration = 2.0
dt = 2e-3
[control.bump]
time = 1.0
[periodic]
frequency = 2.0
amplitude = 0.01
transient_periods = 10
record_periods = 10
outputs = ["sws"]
[frequency_sweep]
start = 1.0
stop = 2.0
n_values = 2
amplitude = 0.01
transient_periods = 10
record_periods = 10
outputs = ["sws"]
[hbm]
start = 1.0
stop = 1.5
harmonics = 2
sweep_points = 0
outputs = ["sws"]
[sweep]
parameters = { "tyre.c" = [100.0, 200.0] }
"""


def test_every_table_the_schema_accepts_is_run(tmp_path):
    tables = _tables()
    # [optimize] runs with its own command (tests/optimization/test_cli_optimize.py)
    assert set(tables) == set(ANALYSES) | set(INPUT_TABLES) | set(OWN_COMMAND), \
        "a table is neither run nor input"
    assert tuple(TASKS) == ANALYSES, "an analysis table has no task"
    data = tomllib.loads(EVERY_TABLE)
    assert set(tables) - set(OWN_COMMAND) <= set(data), "EVERY_TABLE must use every table"
    summary = run_scenario(parse_scenario(data), tmp_path)
    assert set(summary["results"]) == set(ANALYSES)
    for name in ANALYSES:
        points = summary["results"][name]["20.0"]
        assert set(points) == {"tyre.c=100.0", "tyre.c=200.0"}, name  # [sweep] is used
        assert all(points.values()), name
    sim = summary["results"]["simulate"]["20.0"]["tyre.c=200.0"]
    assert {"monte_carlo", "bump"} <= set(sim)  # both parts of [simulate]
    assert summary["complete"] and summary["total"] == 2 * len(ANALYSES)
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "sweep.nc", engine="scipy")
    for name in ("random", "equivalent_linearization", "simulate"):
        var = ds[f"{name}.rms.sws"]
        assert var.dims == ("speed", "tyre.c") and var.attrs["units"] == "m", name
        assert var.notnull().all(), name
    var = ds["control.rms.active.sws"]
    assert var.dims == ("speed", "tyre.c") and var.attrs["units"] == "m"


def test_simulate_needs_something_to_run():
    with pytest.raises(ValueError, match="nothing to run"):
        parse_scenario(
            {"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"}, "simulate": {"n": 0}}
        )
    # a bump alone needs no road
    sc = parse_scenario(
        {
            "speeds": [20.0],
            "vehicle": {"preset": "elantra-quarter-car"},
            "simulate": {"n": 0, "duration": 1.0, "bump": {"height": 0.02}},
        }
    )
    assert sc.analyses() == ["simulate"]


def test_the_bump_integrators_are_the_ones_simulate_documents():
    """The schema lists ``rl.simulate``'s methods (an enum in ``ridelab schema``) rather than
    importing them from a module that is being renamed; this keeps the two lists equal."""
    import importlib

    from ridelab.io.scenario import Integrator

    defining = importlib.import_module(rl.simulate.__module__)
    assert set(typing.get_args(Integrator)) == set(defining.METHODS)
