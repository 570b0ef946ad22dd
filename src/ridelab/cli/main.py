"""The ``ridelab`` command (Typer). Heavy modules are imported inside the commands so that
``ridelab --help`` stays fast."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from ridelab.cli._common import fail, model_from_cli

app = typer.Typer(
    help="ridelab — ride dynamics of road vehicles with nonlinear suspensions.",
    no_args_is_help=True,
    add_completion=False,
)


def _register_subcommands() -> None:
    """Attach the commands that live in their own modules (each imports lazily)."""
    from ridelab.cli import nonlinear, reproduce, road, simulate

    app.add_typer(road.app, name="road", help="Road profiles: generate, estimate PSD and class.")
    simulate.register(app)
    nonlinear.register(app)
    reproduce.register(app)


_register_subcommands()


@app.command("presets")
def presets_cmd(
    as_json: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
    details: bool = typer.Option(False, "--details", help="Show each preset's documentation."),
) -> None:
    """List the built-in vehicle presets."""
    import ridelab as rl
    from ridelab.model.presets import preset_doc

    names = rl.presets()
    if as_json:
        out = {n: {"dofs": list(rl.preset(n).dof_names), "doc": preset_doc(n)} for n in names}
        typer.echo(json.dumps(out, indent=2))
        return
    for n in names:
        first = preset_doc(n).splitlines()[0]
        typer.echo(f"{n:40s} {first}")
        if details:
            typer.echo(preset_doc(n) + "\n")


@app.command("modes")
def modes_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    about: str = typer.Option("equilibrium", help="'equilibrium' (gravity) or 'origin'."),
    speed: float = typer.Option(0.0, help="Vehicle speed, m/s (speed-dependent tyres)."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print machine-readable JSON."),
) -> None:
    """Natural frequencies, damping ratios and mode shapes of a preset."""
    import ridelab as rl

    try:
        model = model_from_cli(preset, set_)
        m = rl.modes(model, speed=speed, about=about)
    except Exception as exc:  # noqa: BLE001 - every ridelab error is shown the same way
        fail(exc)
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


@app.command("frf")
def frf_cmd(
    preset: str = typer.Argument(..., help="Preset name."),
    out: Path = typer.Option(..., "-o", "--out", help="Output directory."),
    fmin: float = typer.Option(0.1, help="Lowest frequency, Hz."),
    fmax: float = typer.Option(50.0, help="Highest frequency, Hz."),
    n: int = typer.Option(1000, help="Number of frequencies."),
    speed: float = typer.Option(0.0, help="Vehicle speed, m/s."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
) -> None:
    """FRFs of the standard outputs: CSV (magnitude and phase) and a PNG of |H|."""
    try:
        model = model_from_cli(preset, set_)
        path = write_frf(model, out, fmin=fmin, fmax=fmax, n=n, speed=speed)
    except Exception as exc:  # noqa: BLE001
        fail(exc)
    typer.echo(f"wrote {path}")


def write_frf(model, out: Path, *, fmin=0.1, fmax=50.0, n=1000, speed=0.0) -> Path:
    """Write ``frf.csv`` and ``frf.png`` of a model into ``out``; returns the CSV path."""
    import numpy as np

    import ridelab as rl

    out.mkdir(parents=True, exist_ok=True)
    f = np.geomspace(fmin, fmax, n)
    res = rl.frequency_response(model, f, speed=speed)
    csv = out / "frf.csv"
    res.to_dataframe().to_csv(csv, index=False)
    fig = res.plot()
    fig.savefig(out / "frf.png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return csv


@app.command("demo")
def demo_cmd(
    out: Path = typer.Option(Path("out/demo"), "-o", "--out", help="Output directory."),
) -> None:
    """The built-in study: modes and FRFs of every seed preset (plus the studies of the
    random-vibration and time-domain modules where installed), with summary.json."""
    from ridelab.cli.demo import run_demo

    try:
        summary = run_demo(out, echo=typer.echo)
    except Exception as exc:  # noqa: BLE001
        fail(exc)
    typer.echo(f"wrote {out / 'summary.json'} ({len(summary['presets'])} presets)")


@app.command("validate")
def validate_cmd(
    scenario: Path = typer.Argument(..., help="Scenario TOML file."),
) -> None:
    """Check a scenario file; list every problem with its key path."""
    from ridelab.io.scenario import load_scenario

    try:
        sc = load_scenario(scenario)
    except Exception as exc:  # noqa: BLE001
        fail(exc)
    analyses = [
        k
        for k in ("modes", "frf", "random", "equivalent_linearization", "simulate")
        if getattr(sc, k) is not None
    ]
    typer.echo(
        f"{scenario}: valid ({sc.vehicle.preset}, speeds {sc.speeds} m/s, analyses {analyses})"
    )


@app.command("run")
def run_cmd(
    scenario: Path = typer.Argument(..., help="Scenario TOML file."),
    out: Path = typer.Option(..., "-o", "--out", help="Output directory."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
    workers: int = typer.Option(None, help="Local worker processes for the tasks."),
    scheduler: str = typer.Option(None, help="Dask scheduler address, tcp://HOST:PORT."),
) -> None:
    """Run a scenario: summary.json, CSV tables and PNG figures per analysis, speed and sweep
    point (sweep.nc for sweeps). An interrupted run resumes where it stopped."""
    import sys

    from ridelab.io.run import run_scenario
    from ridelab.io.scenario import load_scenario

    try:
        sc = load_scenario(scenario)
        if sys.stderr.isatty() and not as_json:
            from rich.progress import Progress

            with Progress(transient=True) as bar:
                task = bar.add_task("running", total=None)

                def progress(label, done, total):
                    bar.update(task, completed=done, total=total, description=label)

                summary = run_scenario(
                    sc, out, progress=progress, workers=workers, scheduler=scheduler
                )
        else:
            summary = run_scenario(sc, out, workers=workers, scheduler=scheduler)
    except Exception as exc:  # noqa: BLE001
        fail(exc)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        typer.echo(f"wrote {out / 'summary.json'}")


def main() -> None:  # pragma: no cover - console entry point
    app()


if __name__ == "__main__":  # pragma: no cover
    app()
