"""A ``--set`` that the linear tangent ignores gets one hint line (issue 21, item 3).

The oracle: the library's numbers without the change are the command's numbers with it
(``rl.modes`` of the unchanged preset), which is what makes the hint true; a change the tangent
sees (``body.mass``) moves the frequencies and gets no hint."""

from __future__ import annotations

import json

import numpy as np
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli._common import tangent_ignored
from ridelab.cli.main import app

runner = CliRunner()
HC = "seed000-calibrated-half-car"


def test_alpha_is_ignored_by_the_tangent_and_hinted():
    res = runner.invoke(app, ["modes", HC, "--set", "front_suspension.alpha=0.7", "--json"])
    assert res.exit_code == 0, res.output
    hints = [x for x in res.stderr.splitlines() if x.startswith("hint:")]
    assert len(hints) == 1 and "front_suspension.alpha" in hints[0] and "equivalent" in hints[0]
    same = rl.modes(rl.preset(HC), speed=20.0).natural_frequencies_hz
    np.testing.assert_array_equal(json.loads(res.stdout)["natural_frequencies_hz"], same)


def test_a_parameter_the_tangent_sees_gets_no_hint():
    res = runner.invoke(app, ["modes", HC, "--set", "body.mass=700", "--json"])
    assert res.exit_code == 0, res.output
    assert "hint:" not in res.stderr
    moved = json.loads(res.stdout)["natural_frequencies_hz"]
    assert not np.allclose(moved, rl.modes(rl.preset(HC), speed=20.0).natural_frequencies_hz)
    assert tangent_ignored(HC, ["body.mass=700", "rear_suspension.alpha=0.5"], speed=20.0) == [
        "rear_suspension.alpha"
    ]
    res = runner.invoke(app, ["modes", HC, "--set", "front_suspension.alpha=0.7", "-q"])
    assert res.exit_code == 0 and "hint:" not in res.stderr
