"""``ridelab road``: generate road profiles and estimate the PSD / ISO class of a profile."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from ridelab.cli._common import HELP_MARKUP, RidelabGroup, guarded, info
from ridelab.cli._force import Force, forcing
from ridelab.guards import check_cost

app = typer.Typer(
    help="Road profiles: synthesize an ISO 8608 road, or estimate the PSD and class of one.",
    no_args_is_help=True,
    cls=RidelabGroup,
    rich_markup_mode=HELP_MARKUP,
)


def _csv_in(out: Path, stem: str) -> Path:
    """The CSV to write for ``-o OUT``: ``OUT/<stem>.csv`` (``-o`` is a folder). An ``OUT``
    ending in ``.csv`` is the older file form, still accepted with a warning."""
    if out.suffix.lower() == ".csv":
        typer.secho(
            f"warning: -o {out} names a file; -o/--out is an output folder in every command "
            f"(writing {out} as asked; use -o {out.parent} next time)",
            fg=typer.colors.YELLOW,
            err=True,
        )
        return out
    return out / f"{stem}.csv"


def _figure(profile, n, gd, target=None, title="", *, png: Path) -> Path:
    import matplotlib
    import numpy as np

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7), constrained_layout=True)
    ax1.plot(profile.x, 1e3 * profile.z, lw=0.6)
    ax1.set_xlabel("distance x [m]")
    ax1.set_ylabel("elevation z [mm]")
    ax1.set_title(title)
    keep = n > 0
    ax2.loglog(n[keep], gd[keep], lw=0.8, label="Welch estimate")
    if target is not None:
        nt = np.geomspace(target.n_min, target.n_max, 200)
        label = f"target: Gd(0.1) = {target.gd_n0:.3g} m³, w = {target.w:g}"
        ax2.loglog(nt, target.psd(nt), "k--", lw=1.2, label=label)
        ax2.set_ylim(bottom=1e-3 * float(target.psd(target.n_max)))
    ax2.set_xlabel("spatial frequency n [cycles/m]")
    ax2.set_ylabel("PSD Gd(n) [m³ = m²/(cycle/m)]")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=8)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


#: bytes per profile sample of a synthesis: distance and elevation, the complex spectrum and
#: the FFT's work array, the CSV text and the Welch segments (about 12 float64)
PROFILE_BYTES_PER_SAMPLE = 96.0


@app.command()
@guarded
def generate(
    road_class: Annotated[str, typer.Option("--class", help="ISO 8608 class A-H.")] = "C",
    length: Annotated[float, typer.Option(help="Profile length, m.")] = 1000.0,
    dx: Annotated[float, typer.Option(help="Sample spacing, m.")] = 0.05,
    seed: Annotated[int, typer.Option(help="Random seed (numpy SeedSequence).")] = 1,
    bound: Annotated[str, typer.Option(help="Class value: mean, lower or upper.")] = "mean",
    method: Annotated[
        str, typer.Option("--synthesis", help="Synthesis: ifft or harmonic.")
    ] = "ifft",
    out: Annotated[
        Path, typer.Option("-o", "--out", help="Output folder (writes road.csv, road.png).")
    ] = Path("out/road"),
    png: Annotated[Path | None, typer.Option(help="Figure (default: the CSV with .png).")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    force: Force = False,
) -> None:
    """Synthesize an ISO 8608 profile: road.csv (distance_m, elevation_m) and road.png.

    The figure shows the profile and its Welch PSD against the target.
    """
    import numpy as np

    import ridelab.road as road_mod

    # bound and method: the option's text, checked by iso8608 and synthesize (a RoadError)
    road = road_mod.iso8608(road_class, bound=bound)  # type: ignore[arg-type]
    with forcing(force):
        if length > 0 and dx > 0:  # the synthesis names bad values; this is only the size
            n_samples = length / dx
            check_cost(f"road generate: {n_samples:.3g} samples ({length:g} m at dx = {dx:g} m)",
                       PROFILE_BYTES_PER_SAMPLE * n_samples,
                       detail="a shorter --length or a coarser --dx")  # fmt: skip
        prof = road_mod.synthesize(road, length, dx, seed=seed,
                                   method=method)  # type: ignore[arg-type]
    csv = _csv_in(out, "road")
    csv.parent.mkdir(parents=True, exist_ok=True)
    prof.to_csv(csv)
    n, gd = road_mod.welch_psd(prof)
    png = png or csv.with_suffix(".png")
    _figure(prof, n, gd, road, title=f"ISO 8608 class {road.road_class}, seed {seed}", png=png)
    if as_json:
        typer.echo(json.dumps({"csv": str(csv), "figure": str(png), "samples": int(prof.x.size),
                               "length_m": prof.length, "rms_m": float(np.std(prof.z)),
                               "target_rms_m": road.rms(), "seed": seed}, indent=2))
        return
    info(
        f"wrote {csv} ({prof.x.size} samples, {prof.length:g} m, rms {1e3 * np.std(prof.z):.3f}"
        f" mm; target rms {1e3 * road.rms():.3f} mm) and {png}"
    )


def _read_profile(path: Path):
    """The profile in a CSV file; a content error names the file."""
    import ridelab.road as road_mod
    from ridelab.errors import RidelabError, RoadError

    try:
        return road_mod.read_profile_csv(path)
    except RidelabError as exc:
        raise RoadError(f"profile {str(path)!r}: {exc}") from exc


@app.command()
@guarded
def psd(
    profile_csv: Annotated[Path, typer.Argument(help="CSV of distance (m), elevation (m).")],
    segment_length: Annotated[float | None, typer.Option(help="Welch segment length, m.")] = None,
    out: Annotated[
        Path | None,
        typer.Option("-o", "--out", help="Output folder (default: the profile's folder)."),
    ] = None,
    png: Annotated[
        Path | None, typer.Option(help="Figure (default: OUT/<profile>_psd.png).")
    ] = None,
    csv_out: Annotated[
        Path | None, typer.Option("--csv", help="Write the PSD table (n, Gd) here.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
) -> None:
    """Estimate the PSD (scipy.signal.welch) and the ISO 8608 class of a measured profile."""
    import numpy as np

    import ridelab.road as road_mod

    prof = _read_profile(profile_csv)
    n, gd = road_mod.welch_psd(prof, segment_length=segment_length)
    est = road_mod.estimate_class((n, gd))
    fitted = road_mod.iso8608(gd_n0=est.gd_n0, n_min=est.n_min, n_max=est.n_max)
    folder = profile_csv.parent if out is None else out
    folder.mkdir(parents=True, exist_ok=True)
    png = png or folder / f"{profile_csv.stem}_psd.png"
    _figure(prof, n, gd, fitted, title=f"{profile_csv.name}: ISO class {est.road_class}", png=png)
    if csv_out is not None:
        np.savetxt(
            csv_out,
            np.column_stack([n, gd]),
            delimiter=",",
            header="n_cycles_per_m,gd_m3",
            comments="",
            fmt="%.10g",
        )
    summary = {
        "profile": str(profile_csv),
        "samples": int(prof.x.size),
        "length_m": prof.length,
        "rms_m": float(np.std(prof.z)),
        "iso8608_class": est.road_class,
        "gd_n0_m3": est.gd_n0,
        "n0_cycles_per_m": est.n0,
        "w": est.w,
        "fit_band_cycles_per_m": [est.n_min, est.n_max],
        "figure": str(png),
    }
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
    else:
        typer.echo(
            f"ISO 8608 class {est.road_class}: Gd(0.1) = {est.gd_n0:.4g} m^3 (w = 2, fitted over "
            f"{est.n_min:g}-{est.n_max:g} cycles/m); rms {1e3 * summary['rms_m']:.3f} mm; "
            f"figure {png}"
        )
