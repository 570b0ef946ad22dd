"""``reproduce seed-000`` and ``spectrum`` through an app built here (the lead wires main)."""

from __future__ import annotations

import json

import typer
from typer.testing import CliRunner

from ridelab.cli.reproduce import register


def _app():
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """test app"""

    register(app)
    return app


def test_reproduce_seed000(tmp_path):
    out = tmp_path / "s0"
    r = CliRunner().invoke(_app(), ["reproduce", "seed-000", "-o", str(out), "--n-f", "3000"])
    assert r.exit_code == 0, r.output
    for name in ("table1", "table2", "table3", "table4", "table5"):
        assert (out / f"{name}.csv").stat().st_size > 100
    for png in ("figure2.png", "figure3.png", "convergence.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    assert (out / "history_alpha_0.7.csv").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["max_abs_rel_diff"]["table2"] < 0.02
    report = (out / "report.html").read_text()
    assert "Table 3" in report and "figure2.png" in report and "Why Tables 3" in report
    assert "Table 2" in r.output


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


def test_register_reuses_an_existing_reproduce_group():
    app = typer.Typer()
    group = typer.Typer()

    @group.command("seed-002")
    def s2() -> None:
        """other study"""

    app.add_typer(group, name="reproduce")
    register(app)
    names = [c.name for c in group.registered_commands]
    assert names == ["seed-002", "seed-000"]
