"""``ridelab regime-map`` and ``ridelab basins``: the steady-state regime over a grid of one
or two parameters (:func:`ridelab.nonlinear.regime_map`) and the basins of attraction over a
grid of initial states (:func:`ridelab.basins`); each writes a NetCDF file, a PNG and
``summary.json``. Wire them with ``register(app)``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ridelab.cli._common import guarded, info, is_quiet, model_from_cli, output_folder
from ridelab.cli._force import Force, forcing

__all__ = ["register", "parse_axis", "regime_map_cmd", "basins_cmd"]


def parse_axis(text: str, option: str) -> tuple[str, object]:
    """``NAME=START:STOP:N`` -> ``(NAME, numpy.linspace(START, STOP, N))``; an error names
    the option, the text and the form."""
    import numpy as np

    from ridelab.errors import ParameterError

    name, sep, spec = text.partition("=")
    parts = spec.split(":")
    try:
        if not sep or not name.strip() or len(parts) != 3:
            raise ValueError
        start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise ParameterError(
            f"{option} {text!r}: expected NAME=START:STOP:N, e.g. excitation.frequency_hz=1:3:5"
        ) from None
    if n < 1 or not (np.isfinite(start) and np.isfinite(stop)):
        raise ParameterError(f"{option} {text!r}: N must be >= 1 and START, STOP finite")
    return name.strip(), np.linspace(start, stop, n)


def _save(fig, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)


def _write(result, out: Path, stem: str) -> dict[str, Path]:
    import matplotlib

    matplotlib.use("Agg")
    from ridelab.studies.report import jsonable

    output_folder(out)
    paths = {"netcdf": out / f"{stem}.nc", "figure": out / f"{stem}.png",
             "summary": out / "summary.json"}  # fmt: skip
    result.to_xarray().to_netcdf(paths["netcdf"], engine="scipy")
    _save(result.plot(), paths["figure"])
    paths["summary"].write_text(json.dumps(jsonable(result.summary()), indent=2),
                                encoding="utf-8")  # fmt: skip
    return paths


def _options(transient: int, record: int, steps: int) -> dict:
    return {"transient_periods": transient, "record_periods": record, "steps_per_period": steps}


Opt = typer.Option
Transient = Annotated[int, Opt(help="Transient periods per point.")]
Record = Annotated[int, Opt(help="Recorded periods per point.")]
Steps = Annotated[int, Opt(help="RK4 steps per period.")]
Speed = Annotated[float, Opt(help="Vehicle speed, m/s (wheel delays; 20 everywhere).")]
SetOpt = Annotated[list[str] | None, Opt("--set", help="Parameter override PATH=VALUE.")]
Json = Annotated[bool, Opt("--json", help="Print summary.json.")]


def regime_map_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    axis: Annotated[
        list[str],
        Opt("--axis", help="NAME=START:STOP:N, twice (rows, columns): excitation.frequency_hz, "
            "excitation.amplitude or a model path (tyre.c)."),
    ],
    amplitude: Annotated[float | None, Opt(help="Road amplitude, m.")] = None,
    frequency: Annotated[float | None, Opt(help="Forcing frequency, Hz.")] = None,
    direction: Annotated[str, Opt(help="forward, backward or both.")] = "forward",
    out: Annotated[Path, Opt("-o", "--out", help="Output folder.")] = Path("out/regime-map"),
    speed: Speed = 20.0,
    transient: Transient = 100,
    record: Record = 50,
    steps: Steps = 200,
    workers: Annotated[int | None, Opt(help="Local worker processes.")] = None,
    scheduler: Annotated[str | None, Opt(help="Dask scheduler address tcp://HOST:PORT.")] = None,
    set_: SetOpt = None,
    as_json: Json = False,
    force: Force = False,
) -> None:
    """Regime map: the steady-state regime over a grid of two parameters.

    Writes regime_map.nc, regime_map.png and summary.json (rl.nonlinear.regime_map)."""
    import ridelab as rl

    model = model_from_cli(preset, set_ or [])
    parameters = dict(parse_axis(a, "--axis") for a in axis)
    with forcing(force):
        res = rl.nonlinear.regime_map(
            model, parameters, amplitude=amplitude, frequency_hz=frequency,
            direction=direction, speed=speed, options=_options(transient, record, steps),
            workers=workers, scheduler=scheduler, progress=not (as_json or is_quiet()),
        )  # fmt: skip
    paths = _write(res, out, "regime_map")
    if as_json:
        typer.echo(paths["summary"].read_text(encoding="utf-8"))
    else:
        info(f"wrote {out}")


def basins_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    frequency: Annotated[float, Opt(help="Forcing frequency, Hz.")],
    grid: Annotated[
        list[str],
        Opt("--grid", help="STATE=START:STOP:N, twice: initial states, e.g. body.z=-0.1:0.1:9."),
    ],
    amplitude: Annotated[float | None, Opt(help="Road amplitude, m.")] = None,
    out: Annotated[Path, Opt("-o", "--out", help="Output folder.")] = Path("out/basins"),
    speed: Speed = 20.0,
    transient: Transient = 100,
    record: Record = 50,
    steps: Steps = 200,
    set_: SetOpt = None,
    as_json: Json = False,
    force: Force = False,
) -> None:
    """Basins of attraction over a grid of initial states (rl.basins).

    Writes basins.nc, basins.png and summary.json."""
    import ridelab as rl

    model = model_from_cli(preset, set_ or [])
    states = dict(parse_axis(g, "--grid") for g in grid)
    with forcing(force):
        res = rl.basins(model, frequency, amplitude, grid=states, speed=speed,
                        options=_options(transient, record, steps), force=force)  # fmt: skip
    paths = _write(res, out, "basins")
    if as_json:
        typer.echo(paths["summary"].read_text(encoding="utf-8"))
    else:
        info(f"wrote {out}")


def register(app: typer.Typer) -> None:
    """Add ``regime-map`` and ``basins`` to a Typer app."""
    app.command("regime-map")(guarded(regime_map_cmd))
    app.command("basins")(guarded(basins_cmd))
