"""``ridelab simulate`` through an app created here (the lead wires ``register``)."""

from __future__ import annotations

import json

import pandas as pd
import typer
from typer.testing import CliRunner

from ridelab.cli.simulate import register

runner = CliRunner()


def _app():
    app = typer.Typer()
    register(app)

    @app.command("noop")
    def noop() -> None:  # a second command keeps Typer in multi-command mode
        """Nothing."""

    return app


def test_random_road_run_writes_csv_png_summary(tmp_path):
    res = runner.invoke(
        _app(),
        [
            "simulate",
            "seed000-calibrated-half-car",
            "--road",
            "C",
            "--speed",
            "20",
            "--duration",
            "3",
            "-o",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["model"] == "seed000-calibrated-half-car"
    assert s["metrics"]["body_acc_front"]["unit"] == "m/s^2"
    assert s["metrics"]["body_acc_front"]["weighted_rms_wk"] > 0
    assert 0 < s["metrics"]["dtl_front"]["dynamic_load_ratio"] < 1
    df = pd.read_csv(tmp_path / "timeseries.csv")
    assert df.columns[0] == "t [s]" and "body_acc_front [m/s^2]" in df.columns
    assert len(df) == 3001
    assert (tmp_path / "time_histories.png").stat().st_size > 10_000


def test_bump_run_and_json(tmp_path):
    res = runner.invoke(
        _app(),
        [
            "simulate",
            "hnes-half-vehicle",
            "--bump",
            "0.11",
            "--speed",
            "20",
            "--duration",
            "2",
            "--json",
            "-o",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    s = json.loads(res.output)
    assert "bump 0.11 m" in s["excitation"]
    assert s["metrics"]["body_acc_seat"]["max"] > 0


def test_ensemble_and_errors(tmp_path):
    res = runner.invoke(
        _app(),
        [
            "simulate",
            "elantra-quarter-car",
            "--n",
            "3",
            "--duration",
            "3",
            "--dt",
            "0.002",
            "-o",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["ensemble"]["n"] == 3
    assert (tmp_path / "ensemble_psd.png").is_file()
    bad = runner.invoke(
        _app(), ["simulate", "elantra-quarter-car", "--dt", "0", "-o", str(tmp_path)]
    )
    assert bad.exit_code == 2
    assert "dt" in bad.output
    bad = runner.invoke(_app(), ["simulate", "nope", "-o", str(tmp_path)])
    assert bad.exit_code == 2 and "available presets" in bad.output
