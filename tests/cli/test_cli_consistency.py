"""One command line: ``-o/--out`` is a folder everywhere, ``--set`` wherever a preset is
named, ``--version``, clean help, ``presets --parameters``, ``schema``, the sweep example and
plain progress lines when stderr is not a terminal.

``reproduce seed-000 --preset`` is the one exception to ``--set``: the study builds the preset
itself for every alpha of its tables (``run_seed000(preset_name)``), so overrides cannot reach
it without a change to the study.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pandas as pd
import pytest
import typer
from typer.testing import CliRunner

import ridelab as rl
from ridelab.cli._common import PlainProgress
from ridelab.cli.main import _MainGroup, app
from ridelab.io.scenario import load_scenario

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
QC = "elantra-quarter-car"


def _commands(group=None, prefix=()):
    """``(path, click command)`` of every leaf command of the ``ridelab`` app."""
    group = group or typer.main.get_command(app)
    ctx = typer.Context(group)
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        if hasattr(cmd, "list_commands"):
            yield from _commands(cmd, (*prefix, name))
        else:
            yield (*prefix, name), cmd


COMMANDS = dict(_commands())


def test_o_is_an_output_folder_in_every_command():
    with_o = {}
    for path, cmd in COMMANDS.items():
        for p in cmd.params:
            assert "--output" not in p.opts, f"{' '.join(path)}: --output is ambiguous"
            if "-o" in p.opts:
                with_o[path] = p
    assert {("frf",), ("spectrum",), ("simulate",), ("run",), ("demo",)} <= set(with_o)
    assert {("road", "generate"), ("road", "psd"), ("reproduce", "seed-000")} <= set(with_o)
    for path, p in with_o.items():
        assert p.opts == ["-o", "--out"], path
        assert "folder" in p.help.lower(), path


def test_every_command_naming_a_preset_takes_set():
    for path, cmd in COMMANDS.items():
        names = {p.name for p in cmd.params}
        if "preset" in names and path != ("reproduce", "seed-000"):  # see the docstring
            assert "set_" in names, f"{' '.join(path)} names a preset but has no --set"


def test_spectrum_set_changes_the_model(tmp_path):
    import numpy as np

    args = ["spectrum", QC, "--n-f", "200", "--json", "-o", str(tmp_path)]
    res = runner.invoke(app, [*args, "--set", "suspension.k1=8000", "--set", "body.mass=300"])
    assert res.exit_code == 0, res.output
    car = rl.preset(QC)
    soft = car.replace({"suspension.k1": 8000.0, "body.mass": 300.0})
    f = np.linspace(0.05, 80.0, 200)
    ref = rl.random_response(soft, rl.road.iso8608("C"), speed=20.0, f=f)
    base = rl.random_response(car, rl.road.iso8608("C"), speed=20.0, f=f)
    got = json.loads(res.stdout)["rms"]["body_acc"]
    assert got == pytest.approx(ref.rms["body_acc"], rel=1e-12)
    assert got != pytest.approx(base.rms["body_acc"], rel=1e-3)


@pytest.mark.parametrize(
    ("text", "expected"), [("true", True), ("1", True), ("FALSE", False), ("0", False)]
)
def test_switches_accept_true_false_one_zero(text, expected):
    from ridelab.cli._common import model_from_cli

    assert model_from_cli(QC, [f"tyre.lift_off={text}"]).get("tyre.lift_off") is expected
    res = runner.invoke(app, ["modes", QC, "--set", f"tyre.lift_off={text}", "--json"])
    assert res.exit_code == 0, res.output


def test_simulate_signal_selects_the_outputs(tmp_path):
    res = runner.invoke(
        app,
        [
            "simulate",
            QC,
            "--bump",
            "0.05",
            "--duration",
            "1",
            "--signal",
            "sws,dtl",
            "--json",
            "-o",
            str(tmp_path),
        ],
    )
    assert res.exit_code == 0, res.output
    assert set(json.loads(res.stdout)["metrics"]) == {"sws", "dtl"}


def test_version():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout.strip() == f"ridelab {rl.__version__}"


@pytest.mark.parametrize("path", [(), *COMMANDS], ids=lambda p: " ".join(p) or "ridelab")
def test_help_has_no_bool_placeholder(path):
    res = runner.invoke(app, [*path, "--help"], terminal_width=100)
    assert res.exit_code == 0, res.output
    assert "<bool>" not in res.output


def test_commands_are_listed_in_order_with_one_line_summaries():
    res = runner.invoke(app, ["--help"], terminal_width=200)
    lines = res.output.splitlines()
    rows = [line.split(maxsplit=1) for line in lines[lines.index("Commands:") + 1 :]]
    listed = [row[0] for row in rows if row and row[0] in _MainGroup.order]
    assert listed == list(_MainGroup.order)
    summaries = {row[0]: row[1] for row in rows if len(row) == 2}
    assert not any(s.endswith("...") for s in summaries.values())  # whole, not cut
    for path, cmd in COMMANDS.items():
        first = (cmd.help or "").strip().split("\n\n")[0]
        assert first and "\n" not in first, f"{' '.join(path)}: summary broken over lines"


def test_presets_parameters_lists_paths_units_and_values():
    res = runner.invoke(app, ["presets", QC, "--parameters", "--json"])
    assert res.exit_code == 0, res.output
    rows = {r["path"]: r for r in json.loads(res.stdout)[QC]["parameters"]}
    assert rows.keys() == rl.preset(QC).parameters().keys()
    assert rows["body.mass"]["unit"] == "kg" and rows["body.mass"]["value"] == pytest.approx(
        rl.preset(QC).get("body.mass")
    )
    assert rows["tyre.lift_off"]["unit"] == "true/false"
    text = runner.invoke(app, ["presets", QC, "--parameters", "--set", "body.mass=250"]).stdout
    assert any(line.split()[:3] == ["body.mass", "250", "kg"] for line in text.splitlines())


def test_schema_command_and_help_pointing_to_it():
    res = runner.invoke(app, ["schema"])
    schema = json.loads(res.stdout)
    assert {"speeds", "vehicle", "simulate", "sweep"} <= set(schema["properties"])
    for command in ("validate", "run"):
        assert "ridelab schema" in runner.invoke(app, [command, "--help"]).output


def test_the_sweep_example_validates_and_runs(tmp_path):
    example = ROOT / "examples" / "sweep.toml"
    res = runner.invoke(app, ["validate", str(example)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["run", str(example), "-o", str(tmp_path)])
    assert res.exit_code == 0, res.output
    # stderr is not a terminal here: plain progress lines instead of a bar
    assert "progress: 8/8 tasks (100 %)" in res.stderr
    sc = load_scenario(example)
    assert len(list(tmp_path.rglob("result.json"))) == 8 == len(sc.speeds) * 4
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "sweep.nc", engine="scipy")
    assert ds["random.rms.sws_front"].dims == ("speed", "front_suspension.c", "rear_suspension.c")
    readme = (ROOT / "README.md").read_text()
    assert "examples/sweep.toml" in readme and "[sweep]" in readme
    assert tomllib.loads(example.read_text())["sweep"]["parameters"]


def test_plain_progress_prints_every_tenth_or_every_interval():
    lines: list[str] = []
    report = PlainProgress("tasks", echo=lines.append)
    for done in range(1, 101):
        report(f"task {done}", done, 100)
    assert len(lines) == 10 and lines[-1].startswith("progress: 100/100 tasks (100 %)")
    timed: list[str] = []
    slow = PlainProgress("tasks", interval_s=0.0, echo=timed.append)
    for done in range(1, 4):
        slow("t", done, 1000)
    assert len(timed) == 3  # time-driven lines even when little is done


def test_road_generate_and_psd_write_into_the_out_folder(tmp_path):
    res = runner.invoke(app, ["road", "generate", "--length", "200", "-o", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "r" / "road.csv").is_file() and (tmp_path / "r" / "road.png").is_file()
    res = runner.invoke(
        app, ["road", "psd", str(tmp_path / "r" / "road.csv"), "-o", str(tmp_path / "p")]
    )
    assert res.exit_code == 0, res.output
    assert (tmp_path / "p" / "road_psd.png").is_file()
    legacy = runner.invoke(
        app, ["road", "generate", "--length", "200", "-o", str(tmp_path / "old.csv")]
    )
    assert legacy.exit_code == 0 and "-o/--out is an output folder" in legacy.stderr
    assert len(pd.read_csv(tmp_path / "old.csv")) > 100


def test_the_readme_scenario_block_is_a_valid_scenario():
    from ridelab.io.scenario import parse_scenario

    readme = (ROOT / "README.md").read_text()
    block = readme.split("```toml\n", 1)[1].split("```", 1)[0]
    sc = parse_scenario(tomllib.loads(block), source="README")
    assert sc.analyses() == ["modes", "frf", "random", "equivalent_linearization", "simulate"]
    assert sc.simulate.bump is not None and len(sc.sweep.parameters) == 2
