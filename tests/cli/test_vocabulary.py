"""One vocabulary across the commands (issue 21, item 3): every command's ``--help`` is
walked and its options checked against the shared names; the old spellings still run, hidden,
with one deprecation line."""

from __future__ import annotations

import re

import pytest
import typer
from typer.testing import CliRunner

from ridelab.cli.main import app

runner = CliRunner()
QC = "elantra-quarter-car"

#: commands that print and write no files: no -o (validate's -o is only the folder `run`
#: would use; road psd writes beside its profile unless -o is given)
NO_OUTPUT = {("presets",), ("modes",), ("schema",), ("kernel",), ("validate",), ("road", "psd")}
#: the old spellings, each now a hidden alias
RETIRED = ("--n", "--fmax", "--fmin")
#: the commands whose work is spread over processes, with the options that spread it (the
#: library call behind each accepts them: run_scenario, regime_map, monte_carlo,
#: pareto_front — the last a local pool only)
PARALLEL = {
    ("run",): {"--workers", "--scheduler"},
    ("regime-map",): {"--workers", "--scheduler"},
    ("simulate",): {"--workers", "--scheduler"},
    ("optimize",): {"--workers"},
}


def _commands(group=None, prefix=()):
    group = group or typer.main.get_command(app)
    ctx = typer.Context(group)
    for name in group.list_commands(ctx):
        cmd = group.get_command(ctx, name)
        if hasattr(cmd, "list_commands"):
            yield from _commands(cmd, (*prefix, name))
        else:
            yield (*prefix, name), cmd


COMMANDS = dict(_commands())


def _help_options(path) -> dict[str, str]:
    """Option name -> its help line, as ``ridelab PATH --help`` prints them."""
    res = runner.invoke(app, [*path, "--help"], terminal_width=200)
    assert res.exit_code == 0, res.output
    options = {}
    for line in res.output.splitlines():
        m = re.match(r"\s+((?:-[\w-]+(?:, )?)+)(.*)", line)
        if m:
            for name in m.group(1).split(", "):
                options[name.strip()] = m.group(2)
    return options


@pytest.mark.parametrize("path", list(COMMANDS), ids=" ".join)
def test_shared_option_names(path):
    options = _help_options(path)
    where = " ".join(path)
    for old in RETIRED:
        assert old not in options, f"{where}: {old} is retired (--n-f, --n-runs, --f-max)"
    # one meaning per name: --integrator, --solver (HB or shooting), --synthesis (roads)
    assert "--method" not in options, f"{where}: --method is ambiguous"
    assert "--json" in options, f"{where}: no --json"
    assert "--quiet" in options and "-q" in options, f"{where}: no --quiet"
    if path not in NO_OUTPUT:
        assert "-o" in options, f"{where}: no -o"
        assert "[default:" in options["-o"] and "required" not in options["-o"], where
        out = next(p for p in COMMANDS[path].params if "-o" in p.opts)
        assert out.default is not None, where
    speed = next((p for p in COMMANDS[path].params if "--speed" in p.opts), None)
    if speed is not None:
        assert speed.default == 20.0, f"{where}: --speed defaults to {speed.default}, not 20"


def test_parallel_commands_take_workers_and_scheduler():
    found = {}
    for path in COMMANDS:
        options = _help_options(path)
        spread = {k for k in ("--workers", "--scheduler") if k in options}
        if spread:
            found[path] = spread
        if "--workers" in options:  # one meaning: local processes, a count
            assert "processes" in options["--workers"], path
            assert options["--workers"].strip().startswith("<int"), path
            param = next(p for p in COMMANDS[path].params if "--workers" in p.opts)
            assert param.default is None, path  # default: this process
        if "--scheduler" in options:
            assert "tcp://HOST:PORT" in options["--scheduler"], path
    assert found == PARALLEL


def test_every_leaf_command_is_walked():
    names = {" ".join(p) for p in COMMANDS}
    assert {"frf", "simulate", "validate", "demo", "run", "control", "road generate",
            "regime-map", "basins"} <= names  # fmt: skip


def test_shell_completion_and_global_quiet():
    options = _help_options(())
    assert {"--install-completion", "--show-completion", "--quiet"} <= set(options)


def test_old_spellings_still_work_with_one_deprecation_line(tmp_path):
    new = runner.invoke(app, ["frf", QC, "--n-f", "20", "--f-max", "10", "-o", str(tmp_path / "a"),
                              "--json"])  # fmt: skip
    old = runner.invoke(app, ["frf", QC, "--n", "20", "--fmax=10", "-o", str(tmp_path / "b"),
                              "--json"])  # fmt: skip
    assert new.exit_code == 0 and old.exit_code == 0, old.output
    assert "deprecated" not in new.stderr
    lines = [x for x in old.stderr.splitlines() if "deprecated" in x]
    assert len(lines) == 2 and "--n-f" in lines[0] and "--f-max" in lines[1]
    a = (tmp_path / "a" / "frf.csv").read_text()
    assert a == (tmp_path / "b" / "frf.csv").read_text() and len(a.splitlines()) == 21
    # --quiet suppresses the deprecation and the "wrote" lines
    res = runner.invoke(app, ["frf", QC, "--n", "20", "-o", str(tmp_path / "c"), "--quiet"])
    assert res.exit_code == 0 and res.stdout == "" and res.stderr == ""
    # a subcommand's old spelling too (road generate --method is --synthesis)
    res = runner.invoke(app, ["road", "generate", "--length", "100", "--method", "harmonic",
                              "-o", str(tmp_path / "r"), "--json"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert "`ridelab road generate --method` is deprecated: use --synthesis" in res.stderr


def test_reproduce_stages_are_counted_with_the_time_elapsed():
    from ridelab.cli._common import StageProgress

    lines: list[str] = []
    step = StageProgress(3, echo=lines.append)
    for msg in ("linear PEM at 15 m/s", "linear PEM at 20 m/s", "checks"):
        step(msg)
    assert [x.split(" (")[0] for x in lines] == [f"progress: stage {k} of 3" for k in (1, 2, 3)]
    assert all(re.search(r"\(\d+ s elapsed\): ", x) for x in lines) and lines[2].endswith("checks")
    lines.clear()
    from ridelab.cli._common import set_quiet

    set_quiet(True)
    try:
        step("silent")
    finally:
        set_quiet(False)
    assert lines == [] and step.done == 4


def test_old_spellings_in_an_app_of_ones_own():
    """``register(app)`` on a plain Typer app keeps the aliases (the command's own class)."""
    from ridelab.cli.simulate import register

    own = typer.Typer()
    register(own)
    res = runner.invoke(own, [QC, "--n", "0", "--method", "rk4", "-q"])  # one command: no name
    assert res.exit_code == 2 and "--n-runs = 0: must be an int >= 1" in res.output


def test_the_ridelab_logger_shows_on_stderr_unless_quiet(tmp_path):
    import logging

    from ridelab.cli._common import configure_logging

    configure_logging()
    log = logging.getLogger("ridelab")
    res = runner.invoke(app, ["presets"])  # the callback configures it too: still one handler
    assert res.exit_code == 0
    assert sum(type(h).__name__ == "_CliLogHandler" for h in log.handlers) == 1
    lines: list[str] = []
    import ridelab.cli._common as common

    original = common.typer.echo
    common.typer.echo = lambda msg, err=False: lines.append(msg)  # type: ignore[assignment]
    try:
        log.info("compiling the time-domain kernels (about 4 s, once)")
        common.set_quiet(True)
        log.info("left out")
        log.warning("kept")
    finally:
        common.set_quiet(False)
        common.typer.echo = original
    assert lines == ["info: compiling the time-domain kernels (about 4 s, once)",
                     "warning: kept"]  # fmt: skip
