"""`ridelab simulate --n-runs N --workers K`: the ensemble's chunks on a local process pool
write the very files of the run in one process (the library's equality, bitwise, is checked
in tests/timedomain/test_monte_carlo_workers.py); the option is checked before anything runs."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()
QC = "elantra-quarter-car"
#: two chunks of the default 4 realizations: one for each of two workers
RUN = ["simulate", QC, "--n-runs", "8", "--duration", "3", "--seed", "11", "--json"]


def test_workers_write_the_same_ensemble_as_one_process(tmp_path):
    one = runner.invoke(app, [*RUN, "-o", str(tmp_path / "one")])
    two = runner.invoke(app, [*RUN, "--workers", "2", "-o", str(tmp_path / "two")])
    assert one.exit_code == 0, one.output
    assert two.exit_code == 0, two.output
    assert "capped" not in two.output  # both workers had a chunk
    for name in ("ensemble_rms.csv", "ensemble_psd.csv"):
        a = (tmp_path / "one" / name).read_text()
        assert a == (tmp_path / "two" / name).read_text(), name
    rms = (tmp_path / "one" / "ensemble_rms.csv").read_text().splitlines()
    assert len(rms) > 2  # a header and one row per output
    ens = json.loads((tmp_path / "two" / "summary.json").read_text())["ensemble"]
    assert ens == json.loads((tmp_path / "one" / "summary.json").read_text())["ensemble"]


@pytest.mark.parametrize(
    ("extra", "expect"),
    [
        (["--workers", "2"], "--n-runs > 1"),  # a single run has nothing to spread
        (["--n-runs", "4", "--workers", "0"], "--workers"),
        (["--n-runs", "4", "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"],
         "--scheduler"),
    ],
)
def test_bad_workers_are_one_line_before_anything_runs(tmp_path, extra, expect):
    res = runner.invoke(app, ["simulate", QC, *extra, "-o", str(tmp_path)])
    assert res.exit_code == 2, res.output
    assert expect in res.output and "--workers" in res.output and "Traceback" not in res.output
    assert not (tmp_path / "summary.json").exists()
