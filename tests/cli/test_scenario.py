"""Scenario files: strict validation with key paths, a run that writes as it goes and resumes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app
from ridelab.errors import ScenarioError
from ridelab.io.scenario import load_scenario, parse_scenario

runner = CliRunner()

SCENARIO = """
name = "test"
speeds = [20.0]
[vehicle]
preset = "seed000-calibrated-half-car"
[vehicle.set]
"front_suspension.c" = 1400.0
[road]
gd_n0 = 5.07e-4
[modes]
about = "origin"
[frf]
n = 40
[random]
n = 300
"""


def test_every_problem_is_reported_with_its_key_path():
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            {
                "speeds": [20.0, -3.0],
                "vehicle": {"preset": "seed000-calibrated-half-car", "colour": "red"},
                "frf": {"fmin": 5.0, "fmax": 1.0},
            }
        )
    msg = str(info.value)
    assert "3 problem(s)" in msg
    assert "speeds.1" in msg and "vehicle.colour" in msg and "fmax = 1.0 must be > fmin" in msg


def test_model_errors_are_reported_by_section():
    with pytest.raises(ScenarioError) as info:
        parse_scenario(
            {
                "speeds": [20.0],
                "vehicle": {"preset": "ford-granada-half-car", "set": {"body.mass": -1.0}},
                "road": {"iso8608": "Q"},
            }
        )
    msg = str(info.value)
    assert 'vehicle.set."body.mass": body.mass = -1.0' in msg and "road:" in msg and "'Q'" in msg


def test_analyses_needing_a_road_say_so():
    with pytest.raises(ScenarioError, match="need a \\[road\\] table"):
        parse_scenario(
            {"speeds": [20.0], "vehicle": {"preset": "elantra-quarter-car"}, "random": {}}
        )


def test_run_writes_results_and_resumes(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    res = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out"), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output)
    got = summary["results"]["random"]["20.0"]["rms"]["sws_front"]
    # independent: the library call with the same model, road and grid
    sc = load_scenario(path)
    f = np.geomspace(0.05, 80.0, 300)
    ref = rl.random_response(sc.vehicle.build(), sc.road.build(), speed=20.0, f=f)
    assert got == pytest.approx(ref.rms["sws_front"], rel=1e-12)
    assert summary["complete"] is True and summary["done"] == summary["total"] == 3
    assert (tmp_path / "out" / "frf" / "000_v20.0" / "frf.png").exists()
    # resume: a second run reuses the stored task results
    stamp = (tmp_path / "out" / "random" / "000_v20.0" / "result.json").stat().st_mtime_ns
    res2 = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert res2.exit_code == 0, res2.output
    assert (tmp_path / "out" / "random" / "000_v20.0" / "result.json").stat().st_mtime_ns == stamp


def test_validate_command(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('speeds = [20.0]\n[vehicle]\npreset = "nope"\n')
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and "available presets" in res.output
    example = Path(__file__).resolve().parents[2] / "examples" / "seed000-linear.toml"
    res = runner.invoke(app, ["validate", str(example)])
    assert res.exit_code == 0, res.output


SWEEP = """
speeds = [15.0, 20.0]
[vehicle]
preset = "seed000-calibrated-half-car"
[road]
iso8608 = "C"
[random]
n = 200
outputs = ["body_acc_front", "sws_front"]
[sweep]
parameters = { "front_suspension.c" = [1000.0, 1500.0, 2000.0] }
"""


def test_sweep_on_a_process_pool_equals_sequential_and_is_labelled(tmp_path):
    from ridelab.io.run import run_scenario

    sc = parse_scenario(__import__("tomllib").loads(SWEEP))
    seq = run_scenario(sc, tmp_path / "seq")
    par = run_scenario(sc, tmp_path / "par", workers=2)
    assert seq["results"] == par["results"]
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "par" / "sweep.nc", engine="scipy")
    var = ds["random.rms.sws_front"]
    assert var.dims == ("speed", "front_suspension.c") and var.attrs["units"] == "m"
    # independent point check: the library call at one grid point
    car = sc.vehicle.build().replace({"front_suspension.c": 2000.0})
    ref = rl.random_response(car, sc.road.build(), speed=15.0, f=np.geomspace(0.05, 80, 200))
    assert float(var.sel(speed=15.0, **{"front_suspension.c": 2000.0})) == pytest.approx(
        ref.rms["sws_front"], rel=1e-12
    )
    # more damping, less suspension travel at both speeds
    assert np.all(np.diff(var.values, axis=1) < 0)
