"""The core commands: presets, modes, frf, demo — and a fast --help."""

from __future__ import annotations

import json
import subprocess
import sys

from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()


def test_presets_lists_every_preset():
    import ridelab as rl

    res = runner.invoke(app, ["presets", "--json"])
    assert res.exit_code == 0, res.output
    assert set(json.loads(res.output)) == set(rl.presets())


def test_modes_json_matches_the_library():
    res = runner.invoke(app, ["modes", "bifurcation-quarter-car", "--about", "origin", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.output)
    assert data["about"] == "origin"
    assert [round(x, 4) for x in data["undamped_frequencies_hz"]] == [4.0132, 25.2471]


def test_modes_with_override_and_errors():
    res = runner.invoke(app, ["modes", "elantra-quarter-car", "--set", "body.mass=-1"])
    assert res.exit_code == 2 and "body.mass" in res.output and "> 0" in res.output
    res = runner.invoke(app, ["modes", "no-such-car"])
    assert res.exit_code == 2 and "available presets" in res.output


def test_frf_writes_csv_and_png(tmp_path):
    res = runner.invoke(app, ["frf", "elantra-quarter-car", "-o", str(tmp_path), "--n-f", "50"])
    assert res.exit_code == 0, res.output
    import pandas as pd

    df = pd.read_csv(tmp_path / "frf.csv")
    assert len(df) == 50 and "|H| body_acc/road [m/s^2/m]" in df.columns
    assert (tmp_path / "frf.png").stat().st_size > 10_000


def test_help_is_fast_and_imports_no_heavy_module():
    code = (
        "import sys; from ridelab.cli.main import app\n"
        "try:\n    app(['--help'])\nexcept SystemExit:\n    pass\n"
        "heavy=[m for m in ('numpy','scipy','numba','matplotlib','pandas','xarray','rich')"
        " if m in sys.modules]\n"
        "print(heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "[]"
    assert "Commands:" in out.stdout  # the help itself was printed
