"""Scenario files are bounded before they are parsed (issue 24 items 2 and 13).

The original failures: TOML nested 1,000 deep gave a ``RecursionError`` traceback; a 200 KB
dotted key or ``/dev/zero`` as the scenario exhausted memory; a 50 MB key put 52.8 MB on
stderr and 10⁶ bad speeds printed a million lines.
"""

from __future__ import annotations

import os
import random
import tomllib

import pytest
from typer.testing import CliRunner

from ridelab.cli.main import app
from ridelab.errors import ScenarioError
from ridelab.io.scenario import MAX_NESTING, MAX_SCENARIO_BYTES, load_scenario, nesting_depth

runner = CliRunner()
GOOD = 'speeds = [15.0]\n[vehicle]\npreset = "elantra-quarter-car"\n[modes]\n'


def _depth(value) -> int:
    """The nesting of parsed TOML (tables and arrays), counted independently."""
    if isinstance(value, dict):
        return 1 + max((_depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return 1 + max((_depth(v) for v in value), default=0)
    return 0


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 1000 + "]" * 1000,
        "a = " + "{b = " * 1000 + "1" + "}" * 1000,
        ".".join(["k"] * 100_000) + " = 1",
        "[" + ".".join(["t"] * 5000) + "]\nx = 1",
    ],
    ids=["arrays", "inline-tables", "dotted-key-200KB", "table-header"],
)
def test_deep_nesting_is_refused_before_parsing(tmp_path, text):
    path = tmp_path / "deep.toml"
    path.write_text(GOOD + text)
    with pytest.raises(ScenarioError, match=f"at most {MAX_NESTING} are allowed"):
        load_scenario(path)
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and len(res.output) < 600 and "Traceback" not in res.output


def test_the_depth_bound_is_never_below_the_parsed_depth():
    """Random TOML documents: ``nesting_depth`` >= the depth tomllib builds (an upper bound
    that never lets a deeper file through), and equal for these plain shapes."""
    rng = random.Random(24)
    for _ in range(300):
        d1, d2, d3 = rng.randint(1, 4), rng.randint(0, 4), rng.randint(0, 3)
        header = ".".join(f"t{i}" for i in range(d1))
        key = ".".join(f"k{i}" for i in range(d2 + 1))
        value = "[" * d3 + "1.5" + "]" * d3
        quoted = rng.choice(["", ' # [[[ in a comment', '\ns = "[{{ in a string"'])
        text = f"[{header}]\n{key} = {value}{quoted}\n"
        assert nesting_depth(text) >= _depth(tomllib.loads(text)), text
        assert nesting_depth(text) == d1 + d2 + 1 + d3, text


def test_large_and_special_files_are_refused(tmp_path):
    big = tmp_path / "big.toml"
    big.write_text(GOOD + "# " + "x" * MAX_SCENARIO_BYTES + "\n")
    with pytest.raises(ScenarioError, match="larger than 1,048,576 bytes"):
        load_scenario(big)
    if os.path.exists("/dev/zero"):
        with pytest.raises(ScenarioError, match="not a regular file"):
            load_scenario("/dev/zero")
    with pytest.raises(ScenarioError, match="is a folder|not a regular file"):
        load_scenario(tmp_path)


def test_a_huge_key_and_many_bad_values_give_a_short_error(tmp_path):
    path = tmp_path / "noisy.toml"
    key = "k" * 900_000
    path.write_text(GOOD + f'[vehicle.set]\n"{key}" = 1.0\n')
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and len(res.output) < 2000, len(res.output)
    speeds = ", ".join(["-1.0"] * 150_000)
    path.write_text(GOOD.replace("speeds = [15.0]", f"speeds = [{speeds}]"))
    res = runner.invoke(app, ["validate", str(path)])
    assert res.exit_code == 2 and len(res.output.splitlines()) <= 25, res.output[-500:]
    assert "150,000 problem(s)" in res.output and "… and 149,980 more" in res.output
