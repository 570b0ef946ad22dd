"""``ridelab road`` commands, run against the Typer app directly."""

import json

import numpy as np
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.road import app

runner = CliRunner()


def test_generate_and_psd(tmp_path):
    out = tmp_path / "road.csv"
    res = runner.invoke(
        app,
        [
            "generate",
            "--class",
            "C",
            "--length",
            "1000",
            "--dx",
            "0.05",
            "--seed",
            "1",
            "-o",
            str(out),
        ],
    )
    assert res.exit_code == 0, res.output
    assert out.is_file() and (tmp_path / "road.png").stat().st_size > 10_000
    prof = rl.road.read_profile_csv(out)
    ref = rl.road.synthesize(rl.road.iso8608("C"), 1000.0, 0.05, seed=1)
    np.testing.assert_allclose(prof.z, ref.z, rtol=1e-10, atol=1e-15)
    assert out.read_text().startswith("distance_m,elevation_m")

    res = runner.invoke(app, ["psd", str(out), "--json", "--csv", str(tmp_path / "psd.csv")])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output)
    assert summary["iso8608_class"] == "C"
    assert 128e-6 <= summary["gd_n0_m3"] < 512e-6
    assert (tmp_path / "road_psd.png").is_file() and (tmp_path / "psd.csv").is_file()
    res = runner.invoke(app, ["psd", str(out)])
    assert res.exit_code == 0 and "ISO 8608 class C" in res.output


def test_cli_errors(tmp_path):
    res = runner.invoke(app, ["generate", "--class", "Q", "-o", str(tmp_path / "r.csv")])
    assert res.exit_code == 2 and "road_class = 'Q'" in res.output
    res = runner.invoke(app, ["generate", "--length", "-1", "-o", str(tmp_path / "r.csv")])
    assert res.exit_code == 2 and "length = -1.0" in res.output
    bad = tmp_path / "bad.csv"
    bad.write_text("distance_m,elevation_m\n0,0\n2,0\n1,0\n")
    res = runner.invoke(app, ["psd", str(bad)])
    assert res.exit_code == 2 and "strictly increasing" in res.output
