"""``ridelab periodic`` and ``ridelab sweep``."""

from __future__ import annotations

import json

import pandas as pd
import xarray as xr
from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()
QC = "bifurcation-quarter-car"


def test_periodic_writes_its_files(tmp_path):
    res = runner.invoke(app, ["periodic", QC, "--frequency", "4", "--amplitude", "0.2",
                              "--initial", "body.z=-0.4737,body.z_dot=-2.2901", "--transient",
                              "60", "--record", "10", "-o", str(tmp_path)])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "period-1" in res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["regime"] == "period-1" and s["frequency_hz"] == 4.0
    assert len(pd.read_csv(tmp_path / "poincare.csv")) == 10
    assert "body.z [m]" in pd.read_csv(tmp_path / "timeseries.csv").columns
    assert (tmp_path / "periodic.png").stat().st_size > 1000
    assert (tmp_path / "harmonics.csv").exists()


def test_sweep_writes_netcdf_csv_png(tmp_path):
    res = runner.invoke(app, ["sweep", QC, "--parameter", "excitation.frequency_hz", "--from",
                              "3", "--to", "4", "--n", "3", "--amplitude", "0.2", "--direction",
                              "both", "--transient", "40", "--record", "8", "-o",
                              str(tmp_path)])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "forward:" in res.output and "backward:" in res.output
    ds = xr.open_dataset(tmp_path / "sweep.nc", engine="scipy")
    assert dict(ds.sizes)["direction"] == 2 and dict(ds.sizes)["value"] == 3
    ds.close()
    assert len(pd.read_csv(tmp_path / "sweep.csv")) == 6
    for f in ("bifurcation.png", "amplitude.png", "summary.json"):
        assert (tmp_path / f).stat().st_size > 100


def test_bad_input_is_one_error_line(tmp_path):
    res = runner.invoke(app, ["sweep", QC, "--parameter", "tyre.q", "--from", "1", "--to", "2",
                              "--frequency", "4", "--amplitude", "0.2", "-o",
                              str(tmp_path)])  # fmt: skip
    assert res.exit_code == 2 and "tyre.q" in res.output
    res = runner.invoke(app, ["periodic", QC, "--frequency", "-4", "--amplitude", "0.2", "-o",
                              str(tmp_path)])  # fmt: skip
    assert res.exit_code == 2 and "frequency_hz = -4.0" in res.output
    res = runner.invoke(app, ["periodic", QC, "--frequency", "4", "--amplitude", "0.2",
                              "--initial", "body.z", "-o", str(tmp_path)])  # fmt: skip
    assert res.exit_code == 2 and "STATE=VALUE" in res.output
