"""``ridelab reproduce seed-000|seed-001|seed-003|seed-004|all`` and ``ridelab spectrum PRESET``.

The lead wires :func:`register` into the ``ridelab`` command.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated

import typer

from ridelab.cli._common import (
    HELP_MARKUP,
    USER_ERRORS,
    RidelabGroup,
    StageProgress,
    describe_error,
    guarded,
    hint_tangent,
    is_quiet,
    model_from_cli,
    output_folder,
)
from ridelab.io.files import write_text_atomic

__all__ = ["register", "write_seed000", "write_spectrum", "reproduce_all"]


def write_seed000(study, outdir: Path) -> dict[str, Path]:
    """Write the seed-000 study (:func:`ridelab.studies.seed000.write_seed000`):
    ``table1.csv`` … ``table5.csv``, ``history_alpha_*.csv``, the figures (PNG),
    ``summary.json`` and ``report.html``."""
    from ridelab.studies.seed000 import write_seed000 as write

    return write(study, Path(outdir))


def _road(spec: str):
    import ridelab as rl

    try:
        gd = float(spec)
    except ValueError:
        return rl.road.iso8608(spec)
    return rl.road.iso8608(gd_n0=gd)


def write_spectrum(res, outdir: Path, *, extra: dict | None = None) -> dict[str, Path]:
    """Write ``psd.csv``, ``rms.csv``, ``spectrum.png``, ``summary.json`` and ``report.html``
    of a random response."""
    import html

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    import pandas as pd

    from ridelab.plot.psd import plot_psd

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    paths = {"psd": outdir / "psd.csv", "rms": outdir / "rms.csv"}
    res.to_dataframe().to_csv(paths["psd"], index=False)
    wk = res.weighted_rms
    rows = [
        {
            "output": o,
            "unit": res.units[o],
            "rms": res.rms[o],
            "weighted_rms_Wk [m/s^2]": wk.get(o),
            "peak_frequency [Hz]": res.peak_frequency[o],
            "dtl_ratio [-]": res.dtl_ratio.get(o),
            "liftoff_probability [-]": res.liftoff_probability.get(o),
        }
        for o in res.outputs
    ]
    table = pd.DataFrame(rows)
    table.to_csv(paths["rms"], index=False)
    fig = plot_psd(res)
    paths["figure"] = outdir / "spectrum.png"
    fig.savefig(paths["figure"], dpi=100)
    plt.close(fig)
    summary = res.summary()
    if extra:
        summary.update(extra)
    from ridelab.studies.report import jsonable

    paths["summary"] = write_text_atomic(
        outdir / "summary.json", json.dumps(jsonable(summary), indent=2)
    )
    paths["report"] = outdir / "report.html"
    paths["report"].write_text(
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>ridelab spectrum</title>"
        "</head><body>"
        f"<h1>{html.escape(res.model_name)} at {res.speed:g} m/s</h1>"
        f"<p>{html.escape(str(res.info.get('road', '')))}; method {res.method}; frequency "
        f"grid {res.f[0]:g}–{res.f[-1]:g} Hz ({res.f.size} points): every RMS is the "
        "integral of the one-sided PSD over this band.</p>"
        "<p>Columns: <b>rms</b> root mean square of the output (deviation from static "
        "equilibrium) in its unit; <b>weighted_rms_Wk</b> ISO 2631-1 Wk-weighted RMS a_w "
        "(vertical accelerations only); <b>peak_frequency</b> frequency of the PSD maximum; "
        "<b>dtl_ratio</b> RMS dynamic tyre load over the static load; "
        "<b>liftoff_probability</b> Gaussian probability that the tyre load falls below "
        "zero. – : not defined for that output.</p>"
        + table.to_html(index=False, float_format=lambda x: f"{x:.4g}", na_rep="–")
        + "<figure><img src='spectrum.png' style='max-width:100%'><figcaption>One-sided "
        "PSD of every output (unit²/Hz) against frequency (Hz).</figcaption></figure>"
        "</body></html>",
        encoding="utf-8",
    )
    return paths


def _reproduce_group(app: typer.Typer) -> typer.Typer:
    for info in app.registered_groups:
        if info.name == "reproduce" and info.typer_instance is not None:
            return info.typer_instance
    group = typer.Typer(
        help="Re-create a seed paper's tables and figures.",
        no_args_is_help=True,
        cls=RidelabGroup,
        rich_markup_mode=HELP_MARKUP,
    )
    app.add_typer(group, name="reproduce")
    return group


def register(app: typer.Typer) -> None:
    """Add ``reproduce seed-000`` and ``spectrum`` to a Typer app."""
    group = _reproduce_group(app)

    @group.command("seed-000")
    @guarded
    def seed_000(
        out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
            "out/seed-000"
        ),
        preset: Annotated[
            str, typer.Option(help="seed000-calibrated-half-car or ford-granada-half-car.")
        ] = "seed000-calibrated-half-car",
        n_f: Annotated[int, typer.Option(min=2, help="Points of the 0.05-80 Hz grid.")] = 8000,
        quick: Annotated[
            bool, typer.Option(help="Short Monte Carlo checks and 3000 points (a smoke test).")
        ] = False,
        json_out: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    ) -> None:
        """Seed 000: Tables 1-5 beside the paper's values, Figures 2-3, report.html."""
        from ridelab.studies.seed000 import run_seed000

        _check_seed000_preset(preset)
        output_folder(out)
        from ridelab.studies.seed000 import ALPHAS, SPEEDS

        # one stage per speed (PEM), per alpha (EL) and the second-method checks
        step = None if json_out else StageProgress(len(SPEEDS) + len(ALPHAS) + 1)
        study = run_seed000(preset, n_f=n_f, callback=step, quick=quick)
        paths = write_seed000(study, out)
        if json_out:
            typer.echo(paths["summary"].read_text(encoding="utf-8"))
        else:
            d = study.summary()["max_abs_rel_diff"]
            typer.echo(
                f"seed 000 ({preset}) written to {out}: max |diff| Table 1 "
                f"{100 * d['table1_pem']:.2f} %, Table 2 {100 * d['table2']:.2f} %, "
                f"Table 5-linear {100 * d['table5_linear']:.2f} % (Tables 3-5: see report.html)"
            )

    for entry in _own_studies():
        group.command(entry.name)(_study_command(entry))

    @group.command("all")
    @guarded
    def all_(
        out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
            "out/reproduce"
        ),
        quick: Annotated[
            bool, typer.Option(help="Short settings for a smoke test (not a reproduction).")
        ] = False,
        json_out: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    ) -> None:
        """Every seed study into OUT/seed-00N/ and an index page OUT/index.html."""
        output_folder(out)
        paths = reproduce_all(out, quick=quick, progress=not json_out)
        if json_out:
            typer.echo(paths["summary"].read_text(encoding="utf-8"))
        else:
            typer.echo(f"every study written to {out}; open {paths['index']}")

    @app.command("spectrum")
    @guarded
    def spectrum(
        preset: Annotated[str, typer.Argument(help="Preset name (ridelab presets).")],
        road: Annotated[
            str, typer.Option(help="ISO 8608 class A-H, or Gd(n0) in m^3 (e.g. 5.07e-4).")
        ] = "C",
        speed: Annotated[
            float, typer.Option(help="Vehicle speed, m/s (20 in every command).")
        ] = 20.0,
        f_max: Annotated[float, typer.Option(help="Highest frequency, Hz.")] = 80.0,
        n_f: Annotated[
            int, typer.Option(min=2, help="Frequency points (0.05 Hz to f_max).")
        ] = 4000,
        equivalent: Annotated[
            bool, typer.Option(help="Equivalent linearization of the nonlinear elements.")
        ] = False,
        set_: Annotated[
            list[str] | None, typer.Option("--set", help="Parameter override PATH=VALUE.")
        ] = None,
        out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
            "out/spectrum"
        ),
        json_out: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    ) -> None:
        """Random response of any preset on an ISO 8608 road: PSDs, RMS, a_w, lift-off."""
        import numpy as np

        import ridelab as rl

        model = model_from_cli(preset, set_)
        rd = _road(road)
        output_folder(out)
        f = np.linspace(0.05, f_max, n_f)
        extra = {"road": repr(rd)}
        if equivalent:
            el = rl.equivalent_linearization(model, rd, speed=speed, f=f)
            res = el.response
            extra.update(converged=el.converged, iterations=el.iterations)
        else:
            res = rl.random_response(model, rd, speed=speed, f=f)
            hint_tangent(preset, set_, speed=speed, remedy="--equivalent runs the equivalent "
                         "linearization, which does see it (or a scenario's "
                         "[equivalent_linearization] table)")  # fmt: skip
        paths = write_spectrum(res, out, extra=extra)
        if json_out:
            typer.echo(paths["summary"].read_text(encoding="utf-8"))
        else:
            typer.echo(f"{preset} at {speed:g} m/s on {rd!r}: written to {out}")
            for o, v in res.rms.items():
                typer.echo(f"  rms {o}: {v:.4g} {res.units[o]}")


def _check_seed000_preset(name: str) -> None:
    """Seed 000 varies the Bouc-Wen ``alpha`` option of a half-car preset: reject others up
    front, naming the option and the presets that have it."""
    import ridelab as rl
    from ridelab.errors import ParameterError

    try:
        rl.preset(name, alpha=1.0)
    except TypeError:
        raise ParameterError(
            f"--preset {name!r}: seed 000 needs a half car with Bouc-Wen suspensions and an "
            "'alpha' option: seed000-calibrated-half-car or ford-granada-half-car"
        ) from None


#: studies with their own command here (seed 000 has its options above; seed 002 registers
#: its command where it is built)
_OWN = ("seed-001", "seed-003", "seed-004")


def _own_studies():
    from ridelab.studies.index import STUDIES

    return [e for e in STUDIES if e.name in _OWN]


def _study_command(entry):
    """A ``reproduce seed-00N`` command for a study of :mod:`ridelab.studies.index`."""

    @guarded
    def command(
        out: Annotated[Path, typer.Option("-o", "--out", help="Output folder.")] = Path(
            f"out/{entry.name}"
        ),
        quick: Annotated[
            bool, typer.Option(help="Short settings for a smoke test (not a reproduction).")
        ] = False,
        json_out: Annotated[bool, typer.Option("--json", help="Print summary.json.")] = False,
    ) -> None:
        import matplotlib

        from ridelab.studies.index import run_study

        matplotlib.use("Agg", force=False)
        output_folder(out)
        step = None if json_out else StageProgress()
        res = run_study(entry, out, quick=quick, progress=step)
        paths = res["paths"]
        if json_out:
            typer.echo(paths["summary"].read_text(encoding="utf-8"))
            return
        s = json.loads(paths["summary"].read_text(encoding="utf-8"))
        counts = ", ".join(f"{v} {k}" for k, v in s.get("claims_count", {}).items())
        agree = sum(bool(c["agrees"]) for c in s.get("checks", []))
        typer.echo(
            f"{entry.name} written to {out} in {res['seconds']:.0f} s: claims {counts}; "
            f"second-method checks {agree} of {len(s.get('checks', []))} agree "
            "(see report.html)"
        )

    command.__doc__ = f"{entry.title.split(':')[0]} (report.html, summary.json, CSV, PNG)."
    command.__name__ = entry.key
    return command


def _study_progress(progress, name: str, k: int, n: int, start: float):
    """The progress of study ``k`` of ``n``: counted stage lines (``progress`` True), a
    callable's messages prefixed by the study's name, or None."""
    if progress is True:  # counted lines: study k of n, its stages, the time elapsed
        say = StageProgress(prefix=f"study {k} of {n} ({name}), ")
        say.start = start
        if not is_quiet():
            typer.echo(f"progress: study {k} of {n} ({name}) starting, "
                       f"{time.monotonic() - start:.0f} s elapsed", err=True)  # fmt: skip
        return say
    if progress:
        progress(f"{name}: starting")
        return lambda msg: progress(f"{name}: {msg}")
    return None


def reproduce_all(out: Path, *, quick: bool = False, progress=None) -> dict[str, Path]:
    """Run every available study (:func:`ridelab.studies.index.available_studies`) into
    ``out/<study>/`` and write ``out/index.html`` and ``out/summary.json``.

    ``progress``: None, True (counted lines on stderr: study k of n, its stages, the time
    elapsed) or a callable of one message.

    A study that fails is reported on the index page with its error (the others still run);
    the command then exits with an error after writing the index.
    """
    import matplotlib

    from ridelab.studies.index import available_studies, run_study, write_index

    matplotlib.use("Agg", force=False)
    out = Path(out)
    done: dict[str, dict] = {}
    failed = []
    entries = available_studies()
    start = time.monotonic()
    for k, entry in enumerate(entries, 1):
        say = _study_progress(progress, entry.name, k, len(entries), start)
        try:
            done[entry.name] = run_study(entry, out / entry.name, quick=quick, progress=say)
        except USER_ERRORS as exc:  # one study's failure does not hide the others
            done[entry.name] = {"error": describe_error(exc)}
            failed.append(entry.name)
    paths = write_index(out, done, quick=quick)
    if failed:
        from ridelab.errors import RidelabError

        raise RidelabError(
            f"reproduce all: {', '.join(failed)} failed (see {paths['index']}); the other "
            "studies were written"
        )
    return paths
