"""``ridelab hbm``: the harmonic-balance branch of a preset over a parameter range, with its
stability, bifurcations and the time-domain sweep drawn over it; CSV, NetCDF, PNG and
``summary.json``. Wire it with ``register(app)``."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from ridelab.cli._common import guarded, model_from_cli, output_folder, progress_reporter
from ridelab.cli._force import Force, forcing
from ridelab.progress import Progress, ProgressEvent

__all__ = ["register", "hbm_cmd", "run_hbm"]


def run_hbm(
    model,
    out: Path,
    *,
    start: float,
    stop: float,
    parameter: str = "excitation.frequency_hz",
    amplitude: float | None = 0.01,
    frequency_hz: float | None = None,
    harmonics: int = 16,
    method: str = "harmonic-balance",
    speed: float = 0.0,
    sweep_points: int = 0,
    outputs: list[str] | None = None,
    progress: Progress = None,
    track: str | None = None,
    amplitude_range: tuple[float, float] | None = None,
) -> dict:
    """Continue the branch and write ``branch.csv``, ``branch.nc``, ``branch.png`` (with the
    sweep overlay when ``sweep_points > 0``), ``bifurcations.csv`` and ``summary.json`` into
    ``out``; returns the summary. ``progress`` is :func:`ridelab.continuation`'s
    (:mod:`ridelab.progress`). ``track="fold"`` continues every fold in the road amplitude
    towards the far end of ``amplitude_range`` (m): ``fold_curve_<k>.nc``/``.png``, their
    cusps in the summary (:func:`ridelab.cli.frontier.write_fold_curves`)."""
    import numpy as np

    import ridelab as rl
    from ridelab.io.run_periodic import sweep_overlay, write_branch

    if method == "harmonic-balance":  # one orbit's Newton solve, before anything is allocated
        from ridelab.nonlinear.hb_options import HBOptions
        from ridelab.options import options_of

        options_of(HBOptions, None).check_cost(rl.assemble(model, speed=speed).n_x, harmonics,
                                               what="hbm")  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    br = rl.continuation(model, parameter, start, stop, amplitude=amplitude,
                         frequency_hz=frequency_hz, harmonics=harmonics, method=method,
                         speed=speed, progress=progress)  # fmt: skip
    overlay, note = None, "no sweep requested"
    if sweep_points > 0:
        values = np.linspace(min(start, stop), max(start, stop), sweep_points)
        overlay, note = sweep_overlay(model, parameter, values, amplitude=amplitude,
                                      speed=speed, frequency_hz=frequency_hz)  # fmt: skip
    summary = write_branch(br, out, overlay=overlay, note=note, outputs=outputs)
    if track is not None:
        from ridelab.cli.frontier import write_fold_curves
        from ridelab.errors import parameter_error

        if track != "fold":
            raise parameter_error("track", track, "must be 'fold' (curves of the folds)")
        if amplitude_range is None or amplitude is None:
            raise parameter_error("amplitude_range", amplitude_range,
                                  "--track fold needs --amplitude-range A0 A1 (m) and a road "
                                  "amplitude")  # fmt: skip
        curves = write_fold_curves(br, out, amplitude=float(amplitude),
                                   amplitude_range=amplitude_range)  # fmt: skip
        summary["fold_curves"] = curves
        summary["files"] += [f"fold_curve_{k}.{e}" for k in range(len(curves))
                             for e in ("nc", "png")]  # fmt: skip
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def hbm_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    out: Path = typer.Option(Path("out/hbm"), "-o", "--out", help="Output folder."),
    start: float = typer.Option(1.0, "--from", help="Start of the parameter range."),
    stop: float = typer.Option(20.0, "--to", help="End of the parameter range."),
    parameter: str = typer.Option(
        "excitation.frequency_hz", help="Continuation parameter (or a model path)."
    ),
    amplitude: float = typer.Option(0.01, help="Road amplitude, m."),
    frequency: float = typer.Option(None, help="Forcing frequency, Hz (non-frequency runs)."),
    harmonics: int = typer.Option(16, help="Harmonics H of the orbit frequency."),
    method: str = typer.Option("harmonic-balance", "--solver",
                               help="'harmonic-balance' or 'shooting'."),
    speed: float = typer.Option(20.0, help="Vehicle speed, m/s (wheel delays; 20 everywhere)."),
    sweep: int = typer.Option(141, help="Points of the time-domain sweep overlay (0: none)."),
    track: str = typer.Option(None, help="'fold': continue each fold in the road amplitude."),
    amplitude_range: tuple[float, float] | None = typer.Option(
        None, help="Amplitude range A0 A1 of the fold curves, m."
    ),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
    force: Force = False,
) -> None:
    """Harmonic-balance continuation of a periodic orbit: stability and bifurcations.

    Floquet/Hill stability, folds, period doublings and Neimark-Sacker points; writes CSV,
    NetCDF and a PNG of the branch with the forward/backward time-domain sweep over it."""
    model = model_from_cli(preset, set_)
    output_folder(out)
    with forcing(force), progress_reporter("of the parameter range",
                                           enabled=not as_json) as report:

        def progress(event: ProgressEvent) -> None:
            if report is not None:
                report(event.label, round(1000 * (event.fraction or 0.0)), 1000)

        summary = run_hbm(model, out, start=start, stop=stop, parameter=parameter,
                          amplitude=amplitude, frequency_hz=frequency, harmonics=harmonics,
                          method=method, speed=speed, sweep_points=sweep,
                          progress=progress, track=track,
                          amplitude_range=amplitude_range)  # fmt: skip
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    typer.echo(
        f"{summary['model']}: {summary['points']} points, {summary['stable_points']} stable, "
        f"termination: {summary['termination']}"
    )
    for b in summary["bifurcations"]:
        typer.echo(f"  {b['kind']} at {b['value']:.8g} {summary['parameter_unit']}")
    for k, c in enumerate(summary.get("fold_curves", [])):
        points = ", ".join(f"{p['kind']} at A = {p['excitation.amplitude']:.6g} m"
                           for p in c.get("special_points", [])) or "no special point"
        typer.echo(f"  fold curve {k}: {points}")
    typer.echo(f"overlay: {summary['overlay']}")
    typer.echo(f"wrote {out / 'summary.json'}")


def register(app: typer.Typer) -> None:
    """Add ``hbm`` to a Typer app."""
    app.command("hbm")(guarded(hbm_cmd))
