"""``spectrum`` through an app built here (``reproduce``: tests/studies/)."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from _reproduce_app import reproduce_app

_app = reproduce_app


def test_spectrum_any_preset(tmp_path):
    out = tmp_path / "sp"
    r = CliRunner().invoke(
        _app(),
        [
            "spectrum",
            "elantra-quarter-car",
            "--road",
            "C",
            "--speed",
            "20",
            "-o",
            str(out),
            "--n-f",
            "800",
            "--json",
        ],
    )
    assert r.exit_code == 0, r.output
    s = json.loads(r.output)
    assert s["model"] == "elantra-quarter-car" and s["rms"]["body_acc"] > 0
    for name in ("psd.csv", "rms.csv", "spectrum.png", "summary.json", "report.html"):
        assert (out / name).exists()


def test_spectrum_equivalent_and_numeric_road(tmp_path):
    r = CliRunner().invoke(
        _app(),
        [
            "spectrum",
            "seed000-calibrated-half-car",
            "--road",
            "5.07e-4",
            "--equivalent",
            "-o",
            str(tmp_path),
            "--n-f",
            "800",
        ],
    )
    assert r.exit_code == 0, r.output
    assert json.loads((tmp_path / "summary.json").read_text())["converged"] is True


def test_spectrum_errors(tmp_path):
    runner = CliRunner()
    r = runner.invoke(_app(), ["spectrum", "no-such-car", "-o", str(tmp_path)])
    assert r.exit_code == 2 and "no-such-car" in r.output
    r = runner.invoke(
        _app(), ["spectrum", "elantra-quarter-car", "--speed", "0", "-o", str(tmp_path)]
    )
    assert r.exit_code == 2 and "speed" in r.output
    r = runner.invoke(_app(), ["spectrum", "bifurcation-quarter-car", "-o", str(tmp_path)])
    assert r.exit_code == 2 and "stable" in r.output
