"""``ridelab regime-map`` and ``ridelab basins`` against the library calls they wrap: the
NetCDF files equal ``to_xarray()`` of ``rl.nonlinear.regime_map`` / ``rl.basins`` run with the
same settings (the summaries too)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app

runner = CliRunner()
NLQC = "bifurcation-quarter-car"
OPTS = {"transient_periods": 20, "record_periods": 8, "steps_per_period": 200}
FLAGS = ["--transient", "20", "--record", "8", "--steps", "200", "--json", "-q"]


def _equal(path, ds: xr.Dataset) -> None:
    got = xr.load_dataset(path, engine="scipy")
    assert set(got.data_vars) == set(ds.data_vars)
    for name in ds.data_vars:
        np.testing.assert_array_equal(got[name].values, ds[name].values, err_msg=name)


def test_regime_map_equals_the_library(tmp_path):
    res = runner.invoke(app, ["regime-map", NLQC, "--axis", "excitation.frequency_hz=3:5:2",
                              "--axis", "excitation.amplitude=0.1:0.2:2", "-o", str(tmp_path),
                              *FLAGS])  # fmt: skip
    assert res.exit_code == 0, res.output
    lib = rl.nonlinear.regime_map(
        rl.preset(NLQC), {"excitation.frequency_hz": np.linspace(3, 5, 2),
                          "excitation.amplitude": np.linspace(0.1, 0.2, 2)},
        speed=20.0, options=OPTS,
    )  # fmt: skip
    _equal(tmp_path / "regime_map.nc", lib.to_xarray())
    assert json.loads(res.stdout)["x_range"] == [3.0, 5.0, 2]
    assert (tmp_path / "regime_map.png").stat().st_size > 1000


def test_basins_equals_the_library(tmp_path):
    res = runner.invoke(app, ["basins", NLQC, "--frequency", "4", "--amplitude", "0.2",
                              "--grid", "body.z=-0.5:0.5:3", "--grid", "body.z_dot=-2:2:2",
                              "-o", str(tmp_path), *FLAGS])  # fmt: skip
    assert res.exit_code == 0, res.output
    lib = rl.basins(rl.preset(NLQC), 4.0, 0.2, grid={"body.z": np.linspace(-0.5, 0.5, 3),
                    "body.z_dot": np.linspace(-2, 2, 2)}, speed=20.0, options=OPTS)  # fmt: skip
    _equal(tmp_path / "basins.nc", lib.to_xarray())
    summary = json.loads(res.stdout)
    assert [a["fraction"] for a in summary["attractors"]] == pytest.approx(
        [a["fraction"] for a in lib.summary()["attractors"]], abs=0)


@pytest.mark.parametrize("bad", ["body.z", "body.z=0:1", "=0:1:3", "body.z=a:1:3", "body.z=0:1:0"])
def test_bad_axis_names_the_option(tmp_path, bad):
    res = runner.invoke(app, ["basins", NLQC, "--frequency", "4", "--amplitude", "0.2",
                              "--grid", bad, "--grid", "body.z_dot=-2:2:2", "-o", str(tmp_path)])
    assert res.exit_code == 2 and "--grid" in res.output and "START:STOP:N" in res.output or (
        res.exit_code == 2 and "N must be" in res.output), res.output
