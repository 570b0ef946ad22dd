"""``ridelab backbone`` and ``ridelab qp``: a mode's backbone (nonlinear normal mode) and a
quasi-periodic orbit (two-frequency harmonic balance, optionally continued over the forcing
frequency: ``--continue START STOP``), with NetCDF, CSV, PNG and ``summary.json``; and the
fold curves of ``ridelab hbm --track fold`` (:func:`write_fold_curves`). Wire the commands
with ``register(app)``."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from ridelab.cli._common import guarded, model_from_cli, output_folder
from ridelab.cli._force import Force, forcing

__all__ = ["register", "backbone_cmd", "qp_cmd", "write_fold_curves"]


def _figure(result, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = result.plot()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_fold_curves(branch, out: Path, *, amplitude: float,
                      amplitude_range: tuple[float, float]) -> list[dict]:  # fmt: skip
    """Continue every fold of ``branch`` (at the road ``amplitude``, m) in the road amplitude
    towards the far end of ``amplitude_range`` (m), and write ``fold_curve_<k>.nc`` and
    ``.png``; returns each curve's summary (its special points: cusps, extrema)."""
    import ridelab as rl

    a0, a1 = amplitude_range
    stop = a0 if abs(a0 - amplitude) > abs(a1 - amplitude) else a1
    rows = []
    for k, fold in enumerate(b for b in branch.bifurcations if b.kind == "fold"):
        curve = rl.nonlinear.continue_bifurcation(fold, "excitation.amplitude", amplitude, stop)
        curve.to_xarray().to_netcdf(out / f"fold_curve_{k}.nc")
        _figure(curve, out / f"fold_curve_{k}.png")
        rows.append(curve.summary())
    return rows


def backbone_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    out: Path = typer.Option(Path("out/backbone"), "-o", "--out", help="Output folder."),
    mode: int = typer.Option(0, help="Linear mode (0: the lowest)."),
    start: float = typer.Option(None, "--from", help="Smallest amplitude, m (or rad)."),
    stop: float = typer.Option(..., "--to", help="Largest amplitude of the leading DOF, m."),
    harmonics: int = typer.Option(16, help="Harmonics H of the orbit."),
    damped: bool = typer.Option(False, help="Keep the damping (extended periodic motion)."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
    force: Force = False,
) -> None:
    """Backbone of a mode: the undamped free periodic orbits continued in amplitude.

    Writes backbone.nc, backbone.png (frequency against amplitude) and summary.json."""
    import ridelab as rl

    model = model_from_cli(preset, set_)
    output_folder(out)
    with forcing(force):
        bb = rl.nonlinear.backbone(model, mode=mode, start=start, stop=stop,
                                   harmonics=harmonics, damped=damped)  # fmt: skip
    bb.to_xarray().to_netcdf(out / "backbone.nc")
    _figure(bb, out / "backbone.png")
    summary = bb.summary()
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=str))
        return
    f = bb.frequency_hz
    typer.echo(f"{preset}: mode {mode}, {len(f)} orbits, {f[0]:.6g} Hz at {bb.amplitude[0]:.4g} "
               f"to {f[-1]:.6g} Hz at {bb.amplitude[-1]:.4g}")  # fmt: skip
    typer.echo(f"wrote {out / 'summary.json'}")


def qp_cmd(
    preset: str = typer.Argument(..., help="Preset name (see `ridelab presets`)."),
    out: Path = typer.Option(Path("out/qp"), "-o", "--out", help="Output folder."),
    frequency: float | None = typer.Option(
        None, help="Forcing frequency, Hz (default START of --continue)."),
    amplitude: float = typer.Option(..., help="Road amplitude, m."),
    h1: int = typer.Option(4, help="Harmonics of the forcing frequency."),
    h2: int = typer.Option(4, help="Harmonics of the self-excited frequency."),
    speed: float = typer.Option(20.0, help="Vehicle speed, m/s (20 in every command)."),
    continue_: tuple[float, float] | None = typer.Option(
        None, "--continue", help="START STOP: continue the torus over the forcing frequency "
        "(Hz) from START, where it is solved, towards STOP."),
    set_: list[str] = typer.Option([], "--set", help="Parameter override PATH=VALUE."),
    as_json: bool = typer.Option(False, "--json", help="Print summary.json on stdout."),
    force: Force = False,
) -> None:  # fmt: skip
    """Quasi-periodic orbit by two-frequency harmonic balance, optionally continued.

    The second frequency is solved for; --continue follows the torus over the forcing
    frequency.

    Writes torus.nc, torus.png (time series and line spectrum) and summary.json; with
    --continue also torus_branch.nc and torus_branch.png (f2 and the amplitude along the
    branch), the branch's summary under "branch"."""
    import ridelab as rl

    if frequency is None and continue_ is None:
        raise typer.BadParameter("give --frequency (Hz) or --continue START STOP",
                                 param_hint="--frequency")  # fmt: skip
    if continue_ is not None and frequency is not None and frequency != continue_[0]:
        raise typer.BadParameter(
            f"--frequency = {frequency!r} differs from START = {continue_[0]!r} of --continue "
            "(the torus is solved at START)", param_hint="--frequency")  # fmt: skip
    f = continue_[0] if continue_ is not None else frequency
    model = model_from_cli(preset, set_)
    output_folder(out)
    with forcing(force):
        qp = rl.nonlinear.quasi_periodic(model, f, amplitude, harmonics=(h1, h2),
                                         speed=speed)  # fmt: skip
    qp.to_xarray().to_netcdf(out / "torus.nc")
    _figure(qp, out / "torus.png")
    summary = qp.summary()
    tb = None
    if continue_ is not None:
        with forcing(force):
            tb = rl.nonlinear.continue_torus(qp, continue_[1])
        tb.to_xarray().to_netcdf(out / "torus_branch.nc")
        _figure(tb, out / "torus_branch.png")
        summary["branch"] = tb.summary()
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    if as_json:
        typer.echo(json.dumps(summary, indent=2, default=str))
        return
    f1, f2 = qp.frequencies_hz
    typer.echo(f"{preset}: torus at f1 = {f1:.6g} Hz, f2 = {f2:.8g} Hz, residual "
               f"{qp.residual:.3g}, defect {qp.defect:.3g}")  # fmt: skip
    if tb is not None:
        typer.echo(f"torus branch: {len(tb)} points, {tb.message}")
    typer.echo(f"wrote {out / 'summary.json'}")


def register(app: typer.Typer) -> None:
    """Add ``backbone`` and ``qp`` to a Typer app."""
    app.command("backbone")(guarded(backbone_cmd))
    app.command("qp")(guarded(qp_cmd))
