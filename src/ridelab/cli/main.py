"""The ``ridelab`` command (Typer). Heavy modules are imported inside the commands so that
``ridelab --help`` stays fast.

Conventions shared by every command: ``-o/--out`` is an output folder; ``--set PATH=VALUE``
overrides a preset's parameter wherever a preset is named; ``--json`` prints machine-readable
output on stdout; errors are one ``error: ...`` line on stderr with exit code 2
(:func:`ridelab.cli._common.guarded`), interrupts exit with 130.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

from ridelab.cli._common import (
    HELP_MARKUP,
    RidelabCommand,
    RidelabGroup,
    configure_logging,
    fail,
    guarded,
    hint_tangent,
    info,
    is_quiet,
    model_from_cli,
    parameter_table,
    progress_reporter,
    set_quiet,
)

SCHEMA_HINT = "The file format: `ridelab schema` (JSON schema), examples/*.toml, README."


class _MainGroup(RidelabGroup):
    order = (
        "presets",
        "modes",
        "frf",
        "spectrum",
        "simulate",
        "road",
        "validate",
        "schema",
        "run",
        "periodic",
        "sweep",
        "regime-map",
        "basins",
        "hbm",
        "backbone",
        "qp",
        "control",
        "reproduce",
        "kernel",
        "demo",
    )


app = typer.Typer(
    help="ridelab — ride dynamics of road vehicles with nonlinear suspensions.",
    no_args_is_help=True,
    add_completion=True,
    cls=_MainGroup,
    rich_markup_mode=HELP_MARKUP,
)


def _show_version(value: bool) -> None:
    if value:
        from ridelab import __version__

        typer.echo(f"ridelab {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    ctx: typer.Context,
    version: bool = typer.Option(
        False, "--version", callback=_show_version, is_eager=True, help="Print the version."
    ),
    quiet: bool = typer.Option(
        False, "--quiet", "-q", help="No progress and no information lines (errors still)."
    ),
) -> None:
    """ridelab — ride dynamics of road vehicles with nonlinear suspensions.

    Shared options: -o/--out (default out/COMMAND), --json, --quiet, --speed (20 m/s),
    --n-f (frequencies), --n-runs (realizations), --f-min/--f-max, --integrator,
    --workers/--scheduler; the older spellings (--n, --fmax, --method) still work, with a
    deprecation line. Shell completion: --install-completion / --show-completion.
    """
    set_quiet(quiet)
    configure_logging()  # the 'ridelab' logger's notices on stderr (none with --quiet)
    ctx.call_on_close(lambda: set_quiet(False))  # one command's --quiet ends with it


def _register_subcommands() -> None:
    """Attach the commands that live in their own modules (each imports lazily)."""
    from ridelab.cli import control, frontier, hbm, kernel, nonlinear, reproduce, road, simulate

    app.add_typer(road.app, name="road", help="Road profiles: generate, estimate PSD and class.")
    simulate.register(app)
    nonlinear.register(app)
    reproduce.register(app)
    hbm.register(app)
    kernel.register(app)
    control.register(app)
    frontier.register(app)
    __import__("ridelab.cli.optimize", fromlist=["register"]).register(app)
    __import__("ridelab.cli.maps", fromlist=["register"]).register(app)


_register_subcommands()


def _preset_entry(name: str, *, parameters: bool, overrides: list[str]) -> dict:
    from ridelab.model.presets import preset_doc

    model = model_from_cli(name, overrides)
    entry: dict = {"dofs": list(model.dof_names), "doc": preset_doc(name)}
    if parameters:
        entry["parameters"] = parameter_table(model)
    return entry


def _echo_parameters(rows: list[dict]) -> None:
    width = max(len(r["path"]) for r in rows)
    for r in rows:
        v = r["value"]
        value = f"{v:.6g}" if isinstance(v, float) else str(v).lower()
        typer.echo(f"  {r['path']:{width}s}  {value:>12s}  {r['unit']:10s}  {r['doc']}")


@app.command("presets")
@guarded
def presets_cmd(
    preset: str = typer.Argument(None, help="Show only this preset."),
    parameters: bool = typer.Option(
        False, "--parameters", help="List the preset's parameter paths, values and units."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
    details: bool = typer.Option(False, "--details", help="Show each preset's documentation."),
    set_: list[str] = typer.Option(
        [], "--set", help="Parameter override PATH=VALUE (with PRESET)."
    ),
) -> None:
    """List the built-in vehicle presets, or one preset's parameters (for --set).

    `ridelab presets PRESET --parameters` lists every parameter path (`element.parameter`)
    with its value and SI unit: the names `--set` and scenario `[vehicle.set]` accept.
    """
    import ridelab as rl

    if (parameters or set_) and preset is None:
        option = "--parameters" if parameters else "--set"
        fail(f"{option} applies to one preset: give PRESET (see `ridelab presets`)")
    names = rl.presets() if preset is None else [preset]
    entries = {n: _preset_entry(n, parameters=parameters, overrides=set_) for n in names}
    if as_json:
        typer.echo(json.dumps(entries, indent=2))
        return
    for n, entry in entries.items():
        typer.echo(f"{n:40s} {entry['doc'].splitlines()[0]}")
        if details:
            typer.echo(entry["doc"] + "\n")
        if parameters:
            _echo_parameters(entry["parameters"])


@app.command("modes")
@guarded
def modes_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    about: str = typer.Option("equilibrium", help="'equilibrium' (gravity) or 'origin'."),
    speed: float = typer.Option(
        20.0, help="Vehicle speed, m/s (20 in every command); speed-dependent tyres."
    ),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
) -> None:
    """Natural frequencies, damping ratios and mode shapes of a preset."""
    import ridelab as rl

    model = model_from_cli(preset, set_)
    m = rl.modes(model, speed=speed, about=about)
    hint_tangent(preset, set_, speed=speed, remedy="`ridelab spectrum --equivalent` or "
                 "`ridelab periodic` see the nonlinear element")  # fmt: skip
    if as_json:
        typer.echo(json.dumps(m.summary(), indent=2))
        return
    typer.echo(f"{model.name}: modes about the {m.about} (speed {m.speed:g} m/s)")
    typer.echo(
        "undamped natural frequencies [Hz]: " + ", ".join(f"{x:.4f}" for x in m.frequencies_hz)
    )
    for fn, fd, z in zip(
        m.natural_frequencies_hz, m.damped_frequencies_hz, m.damping_ratios, strict=True
    ):
        typer.echo(f"  damped mode: natural {fn:8.4f} Hz, damped {fd:8.4f} Hz, zeta {z:7.4f}")
    for tyre, load in m.static_tyre_loads.items():
        typer.echo(f"  static load of {tyre}: {load:.1f} N")
    typer.echo(m.to_dataframe().to_string(float_format=lambda x: f"{x: .4f}"))


@app.command("frf", cls=RidelabCommand)
@guarded
def frf_cmd(
    preset: str = typer.Argument(..., help="Preset name."),
    out: Path = typer.Option(Path("out/frf"), "-o", "--out", help="Output folder."),
    fmin: float = typer.Option(0.1, "--f-min", help="Lowest frequency, Hz."),
    fmax: float = typer.Option(50.0, "--f-max", help="Highest frequency, Hz."),
    n: int = typer.Option(1000, "--n-f", min=2, help="Number of frequencies."),
    speed: float = typer.Option(20.0, help="Vehicle speed, m/s (20 in every command)."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print the files written as JSON."),
) -> None:
    """FRFs of the standard outputs: CSV (magnitude and phase) and a PNG of |H|."""
    model = model_from_cli(preset, set_)
    from ridelab.io.export import write_frf

    path = write_frf(model, out, fmin=fmin, fmax=fmax, n=n, speed=speed)
    hint_tangent(preset, set_, speed=speed, remedy="`ridelab spectrum --equivalent` (the "
                 "equivalent linearization) or `ridelab sweep`/`hbm` see the nonlinear "
                 "element")  # fmt: skip
    if as_json:
        typer.echo(json.dumps({"model": model.name, "csv": str(path), "f_min_hz": fmin,
                               "f_max_hz": fmax, "n_f": n, "speed_m_s": speed}, indent=2))
    else:
        info(f"wrote {path}")


@app.command("demo")
@guarded
def demo_cmd(
    out: Path = typer.Option(Path("out/demo"), "-o", "--out", help="Output folder."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
) -> None:
    """The built-in study: seed 000 reproduced, modes and FRFs of every preset.

    Writes summary.json with every scalar result, report.html and the figures.
    """
    from ridelab.cli.demo import run_demo

    quiet = as_json or is_quiet()
    summary = run_demo(out, echo=(lambda line: None) if quiet else typer.echo)
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=float))
    else:
        info(f"wrote {out / 'summary.json'} ({len(summary['presets'])} presets)")


#: the ``--allow-scheduler`` option of ``validate`` and ``run``
ALLOW_SCHEDULER_HELP = (
    "Use the Dask scheduler that the scenario's [sweep] scheduler names (or set "
    "RIDELAB_ALLOW_SCHEDULER=1). Dask exchanges pickles: allow only a scheduler you trust."
)


@app.command("validate", epilog=SCHEMA_HINT)
@guarded
def validate_cmd(
    scenario: Path = typer.Argument(..., help="Scenario TOML file (format: `ridelab schema`)."),
    out: Path = typer.Option(
        None, "-o", "--out", help="The output folder `run` would use (its file name limit)."
    ),
    allow_scheduler: bool = typer.Option(False, "--allow-scheduler", help=ALLOW_SCHEDULER_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print the verdict as JSON."),
) -> None:
    """Check a scenario file as `ridelab run` would; list every problem with its key path.

    Makes every check `run` makes before and when its tasks start: the schema (unknown keys,
    types, ranges, finite numbers, distinct speeds and sweep values), what needs the preset
    and the road (parameter paths and values, output names, the road each method needs),
    and at every speed and sweep point the model's assembly, the Monte Carlo settings and
    cost guard, the bump's time step; the scheduler address and whether it is allowed; the
    task folder names' length.
    """
    from ridelab.io.run import check_run
    from ridelab.io.scenario import load_scenario

    sc = load_scenario(scenario)
    check_run(sc, out, allow_scheduler=allow_scheduler or None, source=str(scenario))
    if as_json:
        typer.echo(json.dumps({"scenario": str(scenario), "valid": True,
                               "preset": sc.vehicle.preset, "speeds_m_s": sc.speeds,
                               "analyses": sc.analyses(),
                               "optimize": sc.optimize is not None}, indent=2))  # fmt: skip
        return
    info(
        f"{scenario}: valid ({sc.vehicle.preset}, speeds {sc.speeds} m/s, analyses {sc.analyses()}"
        + (", [optimize] for `ridelab optimize`" if sc.optimize is not None else "") + ")"
    )


@app.command("schema")
@guarded
def schema_cmd(
    as_json: bool = typer.Option(True, "--json", hidden=False,
                                 help="Print JSON (the only form; accepted for uniformity)."),
) -> None:
    """Print the JSON schema of scenario files (`ridelab validate`, `ridelab run`)."""
    from ridelab.io.scenario import scenario_schema

    typer.echo(json.dumps(scenario_schema(), indent=2))


def _warn(message: str) -> None:
    typer.secho(f"warning: {message}", fg=typer.colors.YELLOW, err=True)


@app.command("run", epilog=SCHEMA_HINT)
@guarded
def run_cmd(
    scenario: Path = typer.Argument(..., help="Scenario TOML file (format: `ridelab schema`)."),
    out: Path = typer.Option(Path("out/run"), "-o", "--out", help="Output folder."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
    workers: int = typer.Option(None, help="Local worker processes for the tasks."),
    scheduler: str = typer.Option(None, help="Dask scheduler address, tcp://HOST:PORT."),
    allow_scheduler: bool = typer.Option(False, "--allow-scheduler", help=ALLOW_SCHEDULER_HELP),
) -> None:
    """Run a scenario: summary.json, CSV tables and PNG figures per task; resumable.

    One task per analysis, speed and sweep point, each written when it finishes (sweep.nc for
    sweeps); report.html is refreshed as tasks finish, marked partial until the run
    completes. Rerun the same command after an interruption (Ctrl-C, SIGTERM: exit code 130,
    partial summary.json and report.html) and it resumes where it stopped.
    """
    from ridelab.io.run import run_scenario
    from ridelab.io.scenario import load_scenario

    sc = load_scenario(scenario)
    with progress_reporter("tasks", enabled=not as_json) as progress:
        summary = run_scenario(
            sc, out, progress=progress, workers=workers, scheduler=scheduler,
            allow_scheduler=allow_scheduler or None, warn=_warn,
        )  # fmt: skip
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        info(f"wrote {out / 'summary.json'} ({summary['total']} tasks)")


def main() -> None:  # pragma: no cover - console entry point
    """The console entry point: the app, then stdout flushed here, so that a reader that went
    away (``ridelab ... | head``) ends the command quietly (exit 141), not with a message."""
    from ridelab.cli._common import quiet_broken_pipe

    try:
        app()
    except SystemExit:
        try:
            sys.stdout.flush()
        except BrokenPipeError:
            try:
                quiet_broken_pipe()
            except typer.Exit as done:
                sys.exit(done.exit_code)
        raise


if __name__ == "__main__":  # pragma: no cover
    app()
