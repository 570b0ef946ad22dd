"""``ridelab validate`` reports what ``ridelab run`` would only find mid-run, all at once.

The original failure: unknown output names, infinite/NaN speeds or frequencies and the
Lyapunov method on a road it does not support passed ``validate`` and failed in ``run``.
"""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()

BAD = """
speeds = [20.0, inf]
[vehicle]
preset = "seed000-calibrated-half-car"
[road]
two_slope = "B"
[frf]
fmax = nan
[random]
method = "lyapunov"
outputs = ["body_acc_front", "body_acc_nose"]
[equivalent_linearization]
outputs = ["sws"]
[simulate]
n = 2
outputs = ["dtl_front", "pitch_rate"]
"""


@pytest.mark.parametrize("command", ["validate", "run"])
def test_every_problem_is_reported_at_once_with_its_key_path(tmp_path, command):
    path = tmp_path / "bad.toml"
    path.write_text(BAD)
    args = [command, str(path)] + (["-o", str(tmp_path / "out")] if command == "run" else [])
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = res.output
    assert "6 problem(s)" in lines
    assert "speeds.1: Input should be a finite number (got inf)" in lines
    assert "frf.fmax: Input should be a finite number (got nan)" in lines
    assert "random.outputs.1: output 'body_acc_nose' is not defined" in lines
    assert "equivalent_linearization.outputs.0: output 'sws' is not defined" in lines
    assert "simulate.outputs.1: output 'pitch_rate' is not defined" in lines
    assert "random.method: 'lyapunov' supports ISO 8608 roads with w = 2 only" in lines
    assert "two_slope = 'B'" in lines
    assert not (tmp_path / "out").exists()  # run stops before any task


def test_lyapunov_needs_w_equal_two_and_no_white_noise_feedthrough(tmp_path):
    path = tmp_path / "w.toml"
    base = 'speeds = [20.0]\n[vehicle]\npreset = "elantra-quarter-car"\n[random]\n'
    path.write_text(base + 'method = "lyapunov"\n[road]\ngd_n0 = 1e-4\nw = 2.5\n')
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and "random.method" in res.output and "w = 2.5" in res.output
    path.write_text(base + 'method = "lyapunov"\n[road]\niso8608 = "C"\n')
    res = runner.invoke(app, ["validate", str(path)])  # tyre damping: dtl is white noise
    assert res.exit_code == 2 and "random: outputs ['wheel_acc', 'dtl']" in res.output
    path.write_text(
        base + 'method = "lyapunov"\nn = 200\noutputs = ["body_acc", "sws"]\n'
        '[road]\niso8608 = "C"\n'
    )
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["run", str(path), "-o", str(tmp_path / "out")])
    assert res.exit_code == 0, res.output
