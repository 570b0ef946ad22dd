"""Task folders are unique per task; duplicate speeds or sweep values are rejected.

The original failure: folder names kept 6 significant digits, so speeds or sweep values that
agree to 6 digits shared a folder (6 tasks produced 2 result files).
"""

from __future__ import annotations

import json

import pytest

from ridelab.errors import ScenarioError
from ridelab.io.run import run_scenario
from ridelab.io.scenario import parse_scenario


def _scenario(speeds, damping):
    return {
        "speeds": speeds,
        "vehicle": {"preset": "elantra-quarter-car"},
        "modes": {},
        "sweep": {"parameters": {"suspension_damper.c1": damping}},
    }


def test_values_equal_to_six_digits_get_their_own_folders_and_results(tmp_path):
    speeds = [20.0, 20.0000001]
    damping = [1385.4, 1385.40001, 1385.400001]  # three distinct values, one "%g" text
    sc = parse_scenario(_scenario(speeds, damping))
    summary = run_scenario(sc, tmp_path)
    results = sorted(tmp_path.rglob("result.json"))
    assert len(results) == 6
    assert {r.parent.parent.name for r in results} == {"000_v20.0", "001_v20.0000001"}
    assert (tmp_path / "modes" / "000_v20.0" / "002_suspension_damper.c1=1385.400001").is_dir()
    stored = {json.loads(r.read_text())["point"]["suspension_damper.c1"] for r in results}
    assert stored == set(damping)
    assert set(summary["results"]["modes"]) == {"20.0", "20.0000001"}
    assert len(summary["results"]["modes"]["20.0000001"]) == 3
    # resume: the same scenario finds every task done
    stamps = [r.stat().st_mtime_ns for r in results]
    run_scenario(sc, tmp_path)
    assert [r.stat().st_mtime_ns for r in results] == stamps


@pytest.mark.parametrize(
    ("speeds", "damping", "path"),
    [
        ([20.0, 15.0, 20.0], [1000.0], "speeds.2 repeats speeds.0"),
        ([20.0], [1000.0, 2000.0, 1000.0], 'sweep.parameters."suspension_damper.c1".2 repeats'),
    ],
)
def test_duplicates_are_rejected_naming_the_key_path(speeds, damping, path):
    with pytest.raises(ScenarioError, match="give each value once") as info:
        parse_scenario(_scenario(speeds, damping))
    assert path in str(info.value)
