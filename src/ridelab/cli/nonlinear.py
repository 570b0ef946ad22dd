"""``ridelab periodic`` and ``ridelab sweep``: a harmonic steady state of a preset and sweeps
of it with the state carried (NetCDF, CSV, PNG, ``summary.json``). Wire them with
``register(app)``."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ridelab.cli._common import RidelabCommand, guarded, model_from_cli, output_folder
from ridelab.cli._force import Force, forcing

if TYPE_CHECKING:
    from ridelab.io.run_periodic import check_periodic_cost, write_periodic, write_sweep

__all__ = ["register", "parse_initial", "write_periodic", "write_sweep", "check_periodic_cost"]

#: the writers and the cost guard live in :mod:`ridelab.io.run_periodic` (shared with the
#: scenario tables); imported on first use, so that ``ridelab --help`` imports no numpy
_MOVED = ("write_periodic", "write_sweep", "check_periodic_cost")


def __getattr__(name: str):
    if name in _MOVED:
        from ridelab.io import run_periodic

        return getattr(run_periodic, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def parse_initial(spec: str | None) -> dict[str, float] | None:
    """``"body.z=-0.47,body.z_dot=-2.29"`` as ``{"body.z": -0.47, "body.z_dot": -2.29}``."""
    if not spec:
        return None
    out = {}
    for item in spec.split(","):
        if "=" not in item:
            raise ValueError(f"--initial {item!r}: expected STATE=VALUE, e.g. body.z=-0.47")
        name, value = item.split("=", 1)
        try:
            out[name.strip()] = float(value)
        except ValueError:
            raise ValueError(f"--initial {item!r}: {value!r} is not a number") from None
    return out


Initial = Annotated[
    str | None,
    typer.Option("--initial", help="Initial state STATE=VALUE,... (e.g. body.z=-0.47,body.z_dot="
                 "-2.29); the other states at the static equilibrium."),
]  # fmt: skip
Set = Annotated[list[str] | None, typer.Option("--set", help="Parameter override PATH=VALUE.")]


def periodic_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    frequency: Annotated[float, typer.Option("--frequency", help="Forcing frequency, Hz.")],
    amplitude: Annotated[float, typer.Option("--amplitude", help="Road amplitude, m.")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
        "out/periodic"
    ),
    initial: Initial = None,
    speed: Annotated[
        float, typer.Option(help="Vehicle speed, m/s (wheel delays; 20 everywhere).")
    ] = 20.0,
    transient: Annotated[int, typer.Option(help="Transient periods.")] = 300,
    record: Annotated[int, typer.Option(help="Recorded periods.")] = 100,
    steps: Annotated[int, typer.Option(help="RK4 steps per period.")] = 200,
    set_: Set = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    force: Force = False,
) -> None:
    """Harmonic steady state of a preset: regime, Poincaré section, LLE, harmonics.

    Writes summary.json, poincare.csv, timeseries.csv, harmonics.csv and periodic.png."""
    import ridelab as rl

    model = model_from_cli(preset, set_ or [])
    output_folder(out)
    opts = {"transient_periods": transient, "record_periods": record, "steps_per_period": steps}
    with forcing(force):
        from ridelab.io.run_periodic import check_periodic_cost, write_periodic
        from ridelab.options import PeriodicOptions, options_of

        check_periodic_cost(model, speed, options_of(PeriodicOptions, opts))
        pr = rl.periodic_response(model, frequency, amplitude,
                                  initial_state=parse_initial(initial), speed=speed,
                                  options=opts)  # fmt: skip
    paths = write_periodic(pr, out)
    if as_json:
        typer.echo(paths["summary"].read_text(encoding="utf-8"))
        return
    first = pr.state_names[0]
    typer.echo(
        f"{model.name} at {frequency:g} Hz, A = {amplitude:g} m: {pr.regime}, LLE {pr.lle:.4g} "
        f"1/s [{pr.lle_ci[0]:.4g}, {pr.lle_ci[1]:.4g}]; {first}: equivalent rms "
        f"{pr.equivalent_rms[first]:.4g}, mean {pr.mean[first]:.4g} {pr.units[first]}"
    )
    typer.echo(f"wrote {out}")


def sweep_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    parameter: Annotated[str, typer.Option(help="excitation.frequency_hz, excitation.amplitude "
                                                "or a model path (tyre.c).")],  # fmt: skip
    start: Annotated[float, typer.Option("--from", help="First value.")],
    stop: Annotated[float, typer.Option("--to", help="Last value.")],
    n: Annotated[int, typer.Option("--n-values", help="Number of values.")] = 141,
    amplitude: Annotated[float | None, typer.Option(help="Road amplitude, m.")] = None,
    frequency: Annotated[float | None, typer.Option(help="Forcing frequency, Hz.")] = None,
    direction: Annotated[str, typer.Option(help="forward, backward or both.")] = "forward",
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path("out/sweep"),
    initial: Initial = None,
    speed: Annotated[float, typer.Option(help="Vehicle speed, m/s (20 in every command).")] = 20.0,
    transient: Annotated[int, typer.Option(help="Transient periods per value.")] = 300,
    record: Annotated[int, typer.Option(help="Recorded periods per value.")] = 100,
    steps: Annotated[int, typer.Option(help="RK4 steps per period.")] = 200,
    set_: Set = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    force: Force = False,
) -> None:
    """Sweep a harmonic steady state with the state carried: jumps, hysteresis, regimes.

    Forward, backward or both; writes sweep.nc, sweep.csv, bifurcation.png, amplitude.png and
    summary.json."""
    import numpy as np

    import ridelab as rl

    if n < 1:
        raise rl.errors.ParameterError(f"--n-values {n}: must be >= 1")
    model = model_from_cli(preset, set_ or [])
    output_folder(out)
    opts = {"transient_periods": transient, "record_periods": record, "steps_per_period": steps}
    values = np.linspace(start, stop, n)
    # a bar on a terminal, plain progress lines on stderr otherwise; none with --json
    with forcing(force):
        sw = rl.sweep_response(model, parameter, values, amplitude=amplitude,
                               frequency_hz=frequency, direction=direction,
                               initial_state=parse_initial(initial), speed=speed, options=opts,
                               progress=not as_json)  # fmt: skip
    from ridelab.io.run_periodic import write_sweep

    paths = write_sweep(sw, out)
    if as_json:
        typer.echo(paths["summary"].read_text(encoding="utf-8"))
        return
    for b in sw.branches:
        regimes = sw.summary()[b.direction]["regimes"]
        typer.echo(f"{b.direction}: " + ", ".join(f"{k} x{v}" for k, v in regimes.items()))
    first = sw.state_names[0]
    for j in sw.jumps:
        if j.quantity == first:
            typer.echo(f"  jump ({j.direction}, {j.measure} {first}): {j.value_before:g} -> "
                       f"{j.value_after:g}: {j.before:.4g} -> {j.after:.4g}")  # fmt: skip
    for lo, hi in sw.hysteresis:
        typer.echo(f"  hysteresis: {lo:g} … {hi:g}")
    typer.echo(f"wrote {out}")


def seed002_cmd(
    output: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
        "out/seed-002"
    ),
    quick: Annotated[bool, typer.Option(help="Coarse grids, short runs (a smoke test).")] = False,
    json_out: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
) -> None:
    """Seed 002: bifurcation analysis of a quarter car, claim by claim.

    Natural frequencies, bifurcation diagrams and frequency responses 2-16 Hz, the
    harmonic-balance branch, the paper's two 4 Hz initial states, amplitude and tyre-damping
    studies, the regime map, basins, and a claims table (summary.json, CSV, PNG, report.html;
    about a minute)."""
    import matplotlib

    matplotlib.use("Agg")
    from ridelab.studies.seed002 import run_seed002, write_seed002

    output_folder(output)
    if sys.stderr.isatty() and not json_out:
        from rich.console import Console

        with Console(stderr=True).status("seed 002") as status:
            study = run_seed002(quick=quick,
                                progress=lambda label: status.update(f"seed 002: {label}"))
    elif json_out:
        study = run_seed002(quick=quick)
    else:
        study = run_seed002(quick=quick,
                            progress=lambda label: typer.echo(f"seed 002: {label}", err=True))
    paths = write_seed002(study, output)
    if json_out:
        typer.echo(paths["summary"].read_text(encoding="utf-8"))
        return
    counts: dict[str, int] = {}
    for c in study.claims:
        counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
    typer.echo(f"seed 002 written to {output}: claims " +
               ", ".join(f"{k} {v}" for k, v in counts.items()) + " (see report.html)")


def register(app: typer.Typer) -> None:
    """Add the ``periodic`` and ``sweep`` commands and ``reproduce seed-002`` (in the
    ``reproduce`` group, created here or reused) to a Typer app."""
    from ridelab.cli.reproduce import _reproduce_group

    app.command("periodic")(guarded(periodic_cmd))
    app.command("sweep", cls=RidelabCommand)(guarded(sweep_cmd))
    _reproduce_group(app).command("seed-002")(guarded(seed002_cmd))
