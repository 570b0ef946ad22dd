"""``ridelab simulate``: time histories of a preset on a random road, a measured road (a CSV
or OpenCRG file: ``--profile``) or a bump, or a Monte Carlo ensemble; CSV, PNG and
``summary.json``. Wire it with ``register(app)``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from ridelab.cli._common import RidelabCommand, guarded, info, is_quiet, model_from_cli
from ridelab.cli._force import Force, forcing
from ridelab.io.files import write_json_atomic

__all__ = ["register", "simulate_cmd", "run_simulation", "parse_lanes", "profile_road",
           "profile_task"]

#: the speed of every command whose result depends on it, m/s (``--speed``)
DEFAULT_SPEED = 20.0


def parse_lanes(text: str | None) -> float | tuple[float, float] | None:
    """``--lanes V`` or ``--lanes VL,VR`` (m, positive to the left) as read_profile takes it."""
    from ridelab.errors import ParameterError

    if text is None:
        return None
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise ParameterError(
            f"--lanes {text!r}: expected one lateral offset V or two VL,VR in m (e.g. "
            "0.75,-0.75)"
        ) from None
    if len(values) == 1:
        return values[0]
    if len(values) == 2:
        return (values[0], values[1])
    raise ParameterError(f"--lanes {text!r}: expected one or two offsets (m), got {len(values)}")


def profile_road(path: Path, lanes=None):
    """The measured road of ``--profile`` (:func:`ridelab.road.read_profile`); an error names
    the option and the file."""
    import ridelab as rl
    from ridelab.errors import RidelabError, RoadError

    try:
        return rl.road.read_profile(path, lanes=lanes)
    except RidelabError as exc:
        given = "" if lanes is None else f" --lanes {lanes}"
        raise RoadError(f"--profile {str(path)!r}{given}: {exc}") from exc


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
    """``--n-runs``: an int >= 1 (``--n-runs 0`` and ``-5`` ran one simulation)."""
    from ridelab.errors import ParameterTypeError, parameter_error

    if isinstance(n, bool) or not isinstance(n, int):
        raise ParameterTypeError(f"--n-runs {n!r} ({type(n).__name__}): expected an int >= 1")
    if n < 1:
        raise parameter_error("--n-runs", n, "must be an int >= 1 (1: one simulation, > 1: a Monte "
                              "Carlo ensemble of that many realizations)")  # fmt: skip


def run_simulation(
    model,
    out: Path,
    *,
    road_class: str | None = None,
    speed: float = DEFAULT_SPEED,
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
    profile: Path | None = None,
    lanes: float | tuple[float, float] | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
) -> dict:
    """Run one simulation (or an ensemble when ``n > 1``) and write its files into ``out``.

    ``method`` names the integrator (:func:`ridelab.integrators.by_name`: ``"rk4"``,
    ``"dopri5"``, ``"newmark"``, ``"scipy-<method>"``), with its default settings; the ensemble
    integrates the realizations with it too. ``profile`` (with ``lanes`` for ``.crg``) is a
    measured road (:func:`ridelab.road.read_profile`), run once: it excludes ``road_class``
    and ``bump``, and ``n > 1`` is refused (a measured road has no realizations to draw).
    ``scheduler`` (a Dask address) spreads an ensemble's chunks over its workers, with the
    local run's results (:func:`ridelab.monte_carlo`); ``workers`` runs them on a local pool
    of that many processes instead (same results). ``progress`` is the one protocol of
    :mod:`ridelab.progress` (None/False, True: a bar or plain lines, a callable of
    :class:`~ridelab.progress.ProgressEvent`).

    Files: ``timeseries.csv`` (t [s] and every output with its unit), ``time_histories.png``,
    ``summary.json``; for ensembles ``ensemble_rms.csv``, ``ensemble_psd.csv`` and
    ``ensemble_psd.png``. Returns the summary dict.
    """

    import ridelab as rl
    from ridelab.integrators import by_name
    from ridelab.io.export import ensemble_tables, save_csv, save_figure
    from ridelab.progress import reporter

    _check_count(n)
    integrator = by_name(method)
    _exclusive(profile, lanes, road_class, bump, n)
    road_class = road_class or "C"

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
                f"--n-runs {n} with --bump {bump!r}: an ensemble needs a random road; drop "
                "--bump or use --n-runs 1"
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
            scheduler=scheduler,
            workers=workers,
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
        exc, described = _excitation(model, profile, lanes, bump, (bump_start, bump_duration),
                                     road_class, seed, speed=speed, duration=duration)  # fmt: skip
        summary.update(described)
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


def profile_task(spec, road_spec, model, speed: float, out: Path) -> dict:
    """The ``[simulate]`` task of a scenario whose ``[road]`` is a ``profile``: the measured
    road driven once (``rl.simulate`` with ``spec``'s duration, dt, outputs and discard);
    writes ``profile.csv`` and ``profile.png`` into ``out`` and returns the task's dict.
    For :func:`ridelab.io.run.run_scenario`, in place of the Monte Carlo of a spectral road."""
    import ridelab as rl
    from ridelab.io.export import save_csv, save_figure

    sim = rl.simulate(model, road_spec.build(), speed=speed, duration=spec.duration,
                      dt=spec.dt, outputs=spec.outputs)  # fmt: skip
    discard = spec.discard if spec.discard is not None else min(2.0, 0.25 * spec.duration)
    names = [k for k in sim.outputs if not k.startswith("tyre_force")] or list(sim.outputs)
    metrics = sim.metrics(discard=discard)
    return {
        "excitation": f"measured road {road_spec.profile!r}",
        "discard_s": discard,
        # the scalar blocks of a Monte Carlo summary (one run: no intervals), for the tables
        "units": {k: m["unit"] for k, m in metrics.items()},
        "rms": {k: m["rms"] for k, m in metrics.items()},
        "weighted_rms_m_s2": {k: m["weighted_rms_wk"] for k, m in metrics.items()
                              if "weighted_rms_wk" in m},  # fmt: skip
        "metrics": metrics,
        "csv": save_csv(sim.to_dataframe(), out / "profile.csv"),
        "figure": save_figure(sim.plot(names), out / "profile.png"),
    }


def _excitation(model, profile, lanes, bump, bump_times, road_class, seed, *, speed,
                duration) -> tuple[Any, dict]:
    """The input of one run (a measured road, a bump or a synthesized ISO 8608 profile) and
    its summary entries."""
    import numpy as np

    import ridelab as rl
    from ridelab.model.assembly import wheel_offsets

    if profile is not None:
        at = "" if lanes is None else f" at lanes {lanes} m"
        return profile_road(profile, lanes), {"excitation": f"measured road {str(profile)!r}{at}"}
    if bump is not None:
        start, width = bump_times
        exc = _bump(model, bump, start, width, duration=duration, speed=speed)
        return exc, {"excitation": f"(1-cos) bump {bump:g} m, {start:g}-{start + width:g} s "
                     "(rear wheels delayed by wheelbase/speed)"}  # fmt: skip
    road = rl.road.iso8608(road_class)
    length = float(np.max(wheel_offsets(model))) + speed * duration + 1.0
    length = max(length, 1.0 / road.n_min + 1.0)
    dx = min(0.05, 1.0 / (2 * road.n_max))
    exc = rl.road.synthesize(road, length=length, dx=dx, seed=seed)
    return exc, {"excitation": f"ISO 8608 class {road_class} profile, seed {seed}", "seed": seed}


def _exclusive(profile, lanes, road_class, bump, n) -> None:
    """``--profile`` is a road of its own: not with ``--road`` or ``--bump``, run once."""
    from ridelab.errors import ParameterError

    if profile is None:
        if lanes is not None:
            raise ParameterError(f"--lanes {lanes}: applies to --profile FILE.crg only")
        return
    for name, value in (("--road", road_class), ("--bump", bump)):
        if value is not None:
            raise ParameterError(
                f"--profile {str(profile)!r} with {name} {value!r}: give one road, a measured "
                f"profile (--profile) or a spectral/deterministic one ({name})"
            )
    if n > 1:
        raise ParameterError(
            f"--profile {str(profile)!r} with --n-runs {n}: a measured road is one road, run "
            "once; drop --n-runs (a Monte Carlo ensemble needs --road CLASS)"
        )


def _signals(values: list[str] | None) -> list[str] | None:
    """``--signal a --signal b,c`` -> ``["a", "b", "c"]``; None for the default (all)."""
    names = [n.strip() for v in values or [] for n in v.split(",") if n.strip()]
    return names or None


@guarded
def simulate_cmd(
    preset: Annotated[str, typer.Argument(help="Preset name (see `ridelab presets`).")],
    out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
        "out/simulate"
    ),
    road: Annotated[
        str | None, typer.Option("--road", help="ISO 8608 road class A-H (default C).")
    ] = None,
    profile: Annotated[
        Path | None,
        typer.Option(
            "--profile",
            help="Measured road instead of --road: a CSV (distance,elevation: one track; "
            "distance,left,right: two; as `ridelab road generate` writes) or an OpenCRG .crg "
            "file; run once.",
        ),
    ] = None,
    lanes: Annotated[
        str | None,
        typer.Option("--lanes", help="Lateral offsets of the tracks in a .crg, m: V or VL,VR."),
    ] = None,
    speed: Annotated[
        float, typer.Option(help="Vehicle speed, m/s (20 in every command).")
    ] = DEFAULT_SPEED,
    duration: Annotated[float, typer.Option(help="Simulated time, s.")] = 20.0,
    dt: Annotated[float, typer.Option(help="Step / output interval, s.")] = 1e-3,
    integrator: Annotated[
        str, typer.Option("--integrator", help="rk4, dopri5, newmark or scipy-RK45/Radau/...")
    ] = "rk4",
    seed: Annotated[int, typer.Option(help="Road seed (numpy SeedSequence).")] = 1,
    bump: Annotated[
        float | None, typer.Option(help="Run a (1-cos) bump of this height, m, instead.")
    ] = None,
    bump_start: Annotated[float, typer.Option(help="Bump start, s.")] = 0.5,
    bump_duration: Annotated[float, typer.Option(help="Bump duration, s.")] = 0.25,
    n: Annotated[
        int, typer.Option("--n-runs", help="Road realizations (> 1: Monte Carlo).")
    ] = 1,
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
    scheduler: Annotated[
        str | None,
        typer.Option(help="Dask scheduler address tcp://HOST:PORT for a Monte Carlo "
                     "(--n-runs > 1): its chunks run on the workers, results as run here."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(min=1, help="Local worker processes for a Monte Carlo (--n-runs > 1; "
                     "one per 4 realizations at most), each on cores/N numba threads; "
                     "results as run in one process."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    force: Force = False,
) -> None:
    """Simulate a preset on an ISO 8608 road, a measured road or a bump, or a Monte Carlo.

    Writes timeseries.csv, time_histories.png and summary.json (RMS, ranges, ISO 2631 a_w,
    dynamic load ratio); with --n-runs > 1 the ensemble's RMS with confidence intervals and
    its PSDs. --profile FILE drives the measured road in FILE once (CSV or .crg with --lanes).
    """
    if scheduler is not None:
        from ridelab.sweep.runner import check_scheduler_address

        check_scheduler_address(scheduler, name="--scheduler")
    for hint, value in (("--scheduler", scheduler), ("--workers", workers)):
        if value is not None and n <= 1:
            raise typer.BadParameter("applies to a Monte Carlo ensemble (--n-runs > 1)",
                                     param_hint=hint)  # fmt: skip
    if scheduler is not None and workers is not None:
        raise typer.BadParameter(f"with --scheduler {scheduler}: give one, a local pool "
                                 "(--workers) or a Dask cluster (--scheduler)",
                                 param_hint="--workers")  # fmt: skip
    model = model_from_cli(preset, set_ or [])
    kw: dict[str, Any] = dict(
        road_class=road,
        speed=speed,
        duration=duration,
        dt=dt,
        method=integrator,
        seed=seed,
        bump=bump,
        bump_start=bump_start,
        bump_duration=bump_duration,
        discard=discard,
        n=n,
        outputs=_signals(signal),
        profile=profile,
        lanes=parse_lanes(lanes),
        scheduler=scheduler,
        workers=workers,
    )
    with forcing(force):
        summary = run_simulation(model, out, progress=not (as_json or is_quiet()), **kw)
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=float))
    else:
        info(f"wrote {out / 'summary.json'}")


def register(app: typer.Typer) -> None:
    """Add the ``simulate`` command to a Typer app."""
    app.command("simulate", cls=RidelabCommand)(simulate_cmd)
