"""``ridelab qp --continue START STOP``: the torus branch written to NetCDF/PNG equals the
library's rl.nonlinear.continue_torus."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app

QC = "bifurcation-quarter-car"


def test_qp_continue_writes_the_branch(tmp_path):
    res = CliRunner().invoke(app, ["qp", QC, "-o", str(tmp_path), "--amplitude", "0.01",
                                   "--continue", "3.5", "3.6"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "torus branch:" in res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["branch"]["termination"] == "reached stop"
    assert s["branch"]["end"] == pytest.approx(3.6, abs=1e-12)
    ds = xr.open_dataset(tmp_path / "torus_branch.nc", engine="scipy")
    assert (tmp_path / "torus_branch.png").stat().st_size > 1000
    qp = rl.nonlinear.quasi_periodic(rl.preset(QC), 3.5, 0.01, harmonics=(4, 4))
    tb = rl.nonlinear.continue_torus(qp, 3.6)
    np.testing.assert_allclose(ds["second_frequency_hz"].values, tb.second_frequency_hz,
                               rtol=1e-12)  # fmt: skip
    assert ds.attrs["termination"] == "reached stop"
    ds.close()


def test_qp_continue_start_must_match_the_frequency(tmp_path):
    res = CliRunner().invoke(app, ["qp", QC, "-o", str(tmp_path), "--amplitude", "0.01",
                                   "--frequency", "3.4", "--continue", "3.5", "3.6"])  # fmt: skip
    assert res.exit_code != 0 and "START" in res.output
