"""``ridelab simulate``: time histories of a preset on a random road or a bump, or a Monte
Carlo ensemble; CSV, PNG and ``summary.json``. Wire it with ``register(app)``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from ridelab.cli._common import guarded, model_from_cli
from ridelab.cli._force import Force, forcing
from ridelab.io.files import write_json_atomic

__all__ = ["register", "simulate_cmd", "run_simulation"]


def _plot(sim, names, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = sim.plot(names)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _bump(model, height, start, width, *, duration, speed):
    """The (1−cos) bump, refused when no wheel meets it during the run (it gave zeros)."""
    import ridelab as rl
    from ridelab.model.assembly import wheel_offsets
    from ridelab.road.deterministic import check_event_in_run

    exc = rl.road.bump(height, start=start, duration=width)
    check_event_in_run(exc, duration=duration, speed=speed, wheel_offsets=wheel_offsets(model))
    return exc


def _check_count(n) -> None:
    """``--n``: an int >= 1 (``--n 0`` and ``--n -5`` ran one simulation)."""
    from ridelab.errors import ParameterTypeError, parameter_error

    if isinstance(n, bool) or not isinstance(n, int):
        raise ParameterTypeError(f"--n {n!r} ({type(n).__name__}): expected an int >= 1")
    if n < 1:
        raise parameter_error("--n", n, "must be an int >= 1 (1: one simulation, > 1: a Monte "
                              "Carlo ensemble of that many realizations)")  # fmt: skip


def run_simulation(
    model,
    out: Path,
    *,
    road_class: str = "C",
    speed: float = 20.0,
    duration: float = 20.0,
    dt: float = 1e-3,
    method: str = "rk4",
    seed: int = 1,
    bump: float | None = None,
    bump_start: float = 0.5,
    bump_duration: float = 0.25,
    discard: float | None = None,
    n: int = 1,
    outputs: list[str] | None = None,
    progress=None,
) -> dict:
    """Run one simulation (or an ensemble when ``n > 1``) and write its files into ``out``.

    ``method`` names the integrator (:func:`ridelab.integrators.by_name`: ``"rk4"``,
    ``"dopri5"``, ``"newmark"``, ``"scipy-<method>"``), with its default settings; the ensemble
    integrates the realizations with it too. ``progress`` is the one protocol of
    :mod:`ridelab.progress` (None/False, True: a bar or plain lines, a callable of
    :class:`~ridelab.progress.ProgressEvent`).

    Files: ``timeseries.csv`` (t [s] and every output with its unit), ``time_histories.png``,
    ``summary.json``; for ensembles ``ensemble_rms.csv``, ``ensemble_psd.csv`` and
    ``ensemble_psd.png``. Returns the summary dict.
    """
    import numpy as np

    import ridelab as rl
    from ridelab.integrators import by_name
    from ridelab.io.export import ensemble_tables, save_csv, save_figure
    from ridelab.model.assembly import wheel_offsets
    from ridelab.progress import reporter

    _check_count(n)
    integrator = by_name(method)

    out.mkdir(parents=True, exist_ok=True)
    summary: dict = {
        "model": model.name,
        "speed_m_s": speed,
        "duration_s": duration,
        "dt_s": dt,
        "method": method,
    }
    if n > 1:
        if bump is not None:
            from ridelab.errors import ParameterError

            raise ParameterError(
                f"--n {n} with --bump {bump!r}: an ensemble needs a random road; drop --bump "
                "or use --n 1"
            )
        road = rl.road.iso8608(road_class)
        mc = rl.monte_carlo(
            model,
            road,
            speed=speed,
            n=n,
            duration=duration,
            dt=dt,
            seed=seed,
            outputs=outputs,
            discard=discard,
            integrator=integrator,
            progress=progress,
        )
        summary.update(
            {
                "excitation": f"ISO 8608 class {road_class}, {n} realizations",
                "seed": seed,
                "ensemble": mc.summary(),
            }
        )
        stats, psd = ensemble_tables(mc)
        save_csv(stats, out / "ensemble_rms.csv", index=False)
        save_csv(psd, out / "ensemble_psd.csv", index=False)
        import matplotlib

        matplotlib.use("Agg")
        fig = mc.plot()
        save_figure(fig, out / "ensemble_psd.png")
    else:
        exc: Any
        if bump is not None:
            exc = _bump(model, bump, bump_start, bump_duration, duration=duration, speed=speed)
            summary["excitation"] = (
                f"(1-cos) bump {bump:g} m, {bump_start:g}-{bump_start + bump_duration:g} s "
                "(rear wheels delayed by wheelbase/speed)"
            )
        else:
            road = rl.road.iso8608(road_class)
            length = float(np.max(wheel_offsets(model))) + speed * duration + 1.0
            length = max(length, 1.0 / road.n_min + 1.0)
            dx = min(0.05, 1.0 / (2 * road.n_max))
            exc = rl.road.synthesize(road, length=length, dx=dx, seed=seed)
            summary["excitation"] = f"ISO 8608 class {road_class} profile, seed {seed}"
            summary["seed"] = seed
        with reporter(progress, "simulate", total=1, unit="simulations") as report:
            report(0, label=model.name)
            sim = rl.simulate(model, exc, speed=speed, duration=duration, dt=dt,
                              integrator=integrator, outputs=outputs)  # fmt: skip
            report(1, label=model.name)
        if discard is None:
            discard = 0.0 if bump is not None else min(2.0, 0.25 * duration)
        summary["discard_s"] = discard
        summary["metrics"] = sim.metrics(discard=discard)
        summary["integrator"] = dict(sim.stats)
        summary["static_tyre_loads_N"] = dict(sim.static_loads)
        sim.to_dataframe().to_csv(out / "timeseries.csv")
        names = [k for k in sim.outputs if not k.startswith("tyre_force")]
        _plot(sim, names, out / "time_histories.png")
    write_json_atomic(out / "summary.json", summary)
    return summary


def _signals(values: list[str] | None) -> list[str] | None:
    """``--signal a --signal b,c`` -> ``["a", "b", "c"]``; None for the default (all)."""
    names = [n.strip() for v in values or [] for n in v.split(",") if n.strip()]
    return names or None


@guarded
def simulate_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")],
    road: Annotated[str, typer.Option("--road", help="ISO 8608 road class A-H.")] = "C",
    speed: Annotated[float, typer.Option(help="Vehicle speed, m/s.")] = 20.0,
    duration: Annotated[float, typer.Option(help="Simulated time, s.")] = 20.0,
    dt: Annotated[float, typer.Option(help="Step / output interval, s.")] = 1e-3,
    method: Annotated[
        str, typer.Option(help="rk4, dopri5, newmark or scipy-RK45/Radau/...")
    ] = "rk4",
    seed: Annotated[int, typer.Option(help="Road seed (numpy SeedSequence).")] = 1,
    bump: Annotated[
        float | None, typer.Option(help="Run a (1-cos) bump of this height, m, instead.")
    ] = None,
    bump_start: Annotated[float, typer.Option(help="Bump start, s.")] = 0.5,
    bump_duration: Annotated[float, typer.Option(help="Bump duration, s.")] = 0.25,
    n: Annotated[int, typer.Option("--n", help="Realizations (> 1: Monte Carlo).")] = 1,
    discard: Annotated[
        float | None, typer.Option(help="Start transient left out of the metrics, s.")
    ] = None,
    signal: Annotated[
        list[str] | None,
        typer.Option(
            "--signal",
            "--outputs",
            help="Output signal to record, e.g. body_acc_front (repeatable or comma-separated;"
            " default all).",
        ),
    ] = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="Override PATH=VALUE.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    force: Force = False,
) -> None:
    """Simulate a preset on an ISO 8608 road or a bump, or run a Monte Carlo ensemble.

    Writes timeseries.csv, time_histories.png and summary.json (RMS, ranges, ISO 2631 a_w,
    dynamic load ratio); with --n > 1 the ensemble's RMS with confidence intervals and its
    PSDs.
    """
    model = model_from_cli(preset, set_ or [])
    kw: dict[str, Any] = dict(
        road_class=road,
        speed=speed,
        duration=duration,
        dt=dt,
        method=method,
        seed=seed,
        bump=bump,
        bump_start=bump_start,
        bump_duration=bump_duration,
        discard=discard,
        n=n,
        outputs=_signals(signal),
    )
    with forcing(force):
        summary = run_simulation(model, out, progress=not as_json, **kw)
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=float))
    else:
        typer.echo(f"wrote {out / 'summary.json'}")


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to a Typer app."""
    app.command("simulate")(simulate_cmd)
