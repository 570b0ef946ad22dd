"""``ridelab hbm --track fold``, ``ridelab backbone`` and ``ridelab qp``: the files, and the
numbers equal to the library called directly."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli.main import app

QC = "bifurcation-quarter-car"


def _run(args):
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    return res


def test_hbm_track_fold_writes_the_fold_curves_and_their_cusp(tmp_path):
    _run(["hbm", QC, "-o", str(tmp_path), "--from", "2.5", "--to", "4.0", "--amplitude",
          "0.2", "--harmonics", "8", "--sweep", "0", "--track", "fold",
          "--amplitude-range", "0.02", "0.2"])  # fmt: skip
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["fold_curves"] and (tmp_path / "fold_curve_0.nc").stat().st_size > 100
    assert (tmp_path / "fold_curve_0.png").stat().st_size > 1000
    cusps = [p for c in s["fold_curves"] for p in c["special_points"] if p["kind"] == "cusp"]
    br = rl.continuation(rl.preset(QC), "excitation.frequency_hz", 2.5, 4.0, amplitude=0.2,
                         harmonics=8)  # fmt: skip
    fold = next(b for b in br.bifurcations if b.kind == "fold")
    ref = rl.nonlinear.continue_bifurcation(fold, "excitation.amplitude", 0.2, 0.02)
    ref_cusp = next(p for p in ref.special_points if p.kind == "cusp")
    assert cusps[0]["excitation.amplitude"] == pytest.approx(
        ref_cusp.values["excitation.amplitude"], rel=1e-9
    )


def test_hbm_track_needs_a_range(tmp_path):
    res = CliRunner().invoke(app, ["hbm", QC, "-o", str(tmp_path), "--from", "2.5", "--to",
                                   "3.0", "--sweep", "0", "--harmonics", "4", "--track",
                                   "fold"])  # fmt: skip
    assert res.exit_code == 2 and "amplitude_range" in res.output


def test_backbone_command_equals_the_library(tmp_path):
    _run(["backbone", QC, "-o", str(tmp_path), "--to", "0.05", "--harmonics", "8"])
    s = json.loads((tmp_path / "summary.json").read_text())
    assert (tmp_path / "backbone.nc").stat().st_size > 100
    bb = rl.nonlinear.backbone(rl.preset(QC), mode=0, stop=0.05, harmonics=8)
    assert json.dumps(s, default=str) == json.dumps(bb.summary(), default=str)


def test_qp_command_equals_the_library(tmp_path):
    _run(["qp", QC, "-o", str(tmp_path), "--frequency", "3.5", "--amplitude", "0.01"])
    s = json.loads((tmp_path / "summary.json").read_text())
    assert (tmp_path / "torus.nc").stat().st_size > 100
    qp = rl.nonlinear.quasi_periodic(rl.preset(QC), 3.5, 0.01, harmonics=(4, 4))
    got = [s["frequency_hz"], s["second_frequency_hz"]]
    np.testing.assert_allclose(got, qp.frequencies_hz, rtol=1e-12)
