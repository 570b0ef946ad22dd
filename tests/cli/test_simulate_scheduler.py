"""`ridelab simulate --scheduler`: checked before anything runs (the ensemble on a cluster is
checked bitwise against the local run in tests/timedomain/test_monte_carlo_dask.py)."""

from __future__ import annotations

from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()


def test_a_bad_scheduler_address_is_one_line(tmp_path):
    res = runner.invoke(app, ["simulate", "elantra-quarter-car", "--n-runs", "3",
                              "--scheduler", "ftp://nowhere", "-o", str(tmp_path)])
    assert res.exit_code == 2 and "--scheduler" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "summary.json").exists()


def test_a_scheduler_needs_an_ensemble(tmp_path):
    res = runner.invoke(app, ["simulate", "elantra-quarter-car", "--scheduler",
                              "tcp://127.0.0.1:8786", "-o", str(tmp_path)])
    assert res.exit_code == 2 and "--n-runs > 1" in res.output
