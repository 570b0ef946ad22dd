"""``ridelab reproduce`` through an app built here: seed 000's options, every study's
command, ``all`` with its index page, and the error style."""

from __future__ import annotations

import json
import re

import typer
from typer.testing import CliRunner

from _reproduce_app import reproduce_app
from ridelab.cli.reproduce import register

_app = reproduce_app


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
    assert "Table 3" in report and "Why Tables 3" in report
    assert report.count("data:image/png;base64,") == 3
    assert not [c for c in re.findall(r"<td>([^<]*)</td>", report) if c.lower() == "nan"]
    assert "Table 2" in r.output


def test_register_reuses_an_existing_reproduce_group():
    app = typer.Typer()
    group = typer.Typer()

    @group.command("seed-002")
    def s2() -> None:
        """other study"""

    app.add_typer(group, name="reproduce")
    register(app)
    names = [c.name for c in group.registered_commands]
    assert names == ["seed-002", "seed-000", "seed-001", "seed-003", "seed-004", "all"]


def test_reproduce_lists_every_study():
    r = CliRunner().invoke(_app(), ["reproduce", "--help"])
    assert r.exit_code == 0
    for name in ("seed-000", "seed-001", "seed-003", "seed-004", "all"):
        assert name in r.output


def test_reproduce_unwritable_output_is_one_error_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for cmd in ("seed-004", "all"):
        r = CliRunner().invoke(_app(), ["reproduce", cmd, "-o", str(blocker / "out"), "--quick"])
        assert r.exit_code == 2, r.output
        assert r.output.startswith("error:") and "Traceback" not in r.output


def test_reproduce_all_reports_a_failing_study(tmp_path, monkeypatch):
    """One study's failure is on the index page; the others are written; exit code 2."""
    from ridelab.studies import index

    entry = index.StudyEntry("seed-004", "seed004", "t")

    def broken(**kw):
        raise ValueError("seed 004 broke")

    import ridelab.studies.seed004 as s4

    monkeypatch.setattr(index, "available_studies", lambda: [entry])
    monkeypatch.setattr(s4, "run_seed004", broken)
    r = CliRunner().invoke(_app(), ["reproduce", "all", "-o", str(tmp_path), "--quick"])
    assert r.exit_code == 2 and "seed-004 failed" in r.output
    assert "seed 004 broke" in (tmp_path / "index.html").read_text(encoding="utf-8")
