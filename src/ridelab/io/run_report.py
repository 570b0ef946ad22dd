"""The report of a scenario run (``report.html``) and the metadata of its ``sweep.nc``.

:func:`write_run_report` writes one self-contained HTML page into the run's folder: the model
(preset, options, overrides), the road, the speeds, the ridelab version and the date; one
figure per headline metric (the RMS of each output of each analysis against the swept
parameter, one line per speed; against the speed when nothing is swept), embedded as PNG; the
table of every task's headline numbers (4 significant digits); and links to each task's files.
It is written atomically (:mod:`ridelab.io.files`) when a run completes, so a resumed run
replaces it.
"""

from __future__ import annotations

import base64
import datetime as dt
import html
import io
import json
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from ridelab.io.files import write_text_atomic

__all__ = ["write_run_report", "parameter_units", "sweep_attributes", "headline_numbers"]

#: the scalar metrics a report plots and tabulates, with their unit (None: the output's own)
HEADLINE_METRICS = {"rms": None, "weighted_rms_m_s2": "m/s^2", "dtl_ratio": "1"}
#: words for the analyses in figure titles
ANALYSIS_WORDS = {
    "random": "random response (PEM)",
    "equivalent_linearization": "equivalent linearization",
    "simulate": "Monte Carlo simulation",
    "control": "control",
}
#: words for the metrics in axis labels
METRIC_WORDS = {
    "rms": "RMS",
    "weighted_rms_m_s2": "ISO 2631 weighted RMS acceleration",
    "dtl_ratio": "RMS dynamic tyre load / static load",
}


def cf_unit(unit: str | None) -> str:
    """A unit as CF writes it: ``"1"`` for dimensionless (ridelab's ``"-"``)."""
    return "1" if unit in (None, "", "-") else str(unit)


def parameter_units(model, paths: Iterable[str]) -> dict[str, str]:
    """The unit of each parameter path (``"front_suspension.c"`` → ``"N*s/m"``) from the
    model's parameter metadata (:func:`ridelab.model.params.parameter_fields`); ``"1"`` for
    a dimensionless parameter or a switch (CF convention)."""
    from ridelab.model.params import parameter_fields

    parts = {p.name: p for p in (*model.bodies, *model.elements)}
    units: dict[str, str] = {}
    for path in paths:
        owner, _, name = path.partition(".")
        part = parts.get(owner)
        field = parameter_fields(part).get(name) if part is not None else None
        units[path] = cf_unit(field.metadata["unit"] if field is not None else None)
    return units


def parameter_label(model, path: str, unit: str) -> str:
    """An axis label in words: the parameter's description, its path and unit
    (``"damping coefficient, front_suspension.c (N*s/m)"``)."""
    from ridelab.model.params import parameter_fields

    parts = {p.name: p for p in (*model.bodies, *model.elements)}
    owner, _, name = path.partition(".")
    field = parameter_fields(parts[owner]).get(name) if owner in parts else None
    doc = str(field.metadata.get("doc", "")).strip() if field is not None else ""
    return f"{doc}, {path} ({unit})" if doc else f"{path} ({unit})"


def _version() -> str:
    import ridelab

    return str(getattr(ridelab, "__version__", "unknown"))


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="seconds")


def _road_text(sc) -> str:
    if sc.road is None:
        return "none (no analysis on a road)"
    fields = sc.road.model_dump(mode="json", exclude_none=True)
    return ", ".join(f"{k} = {v}" for k, v in fields.items())


def sweep_attributes(sc, created: str | None = None) -> dict[str, str]:
    """Global attributes of ``sweep.nc``: model, preset, options, overrides, road, scenario
    name, ridelab version, creation time (ISO 8601, UTC) and the CF ``Conventions``."""
    return {
        "Conventions": "CF-1.8",
        "title": f"ridelab sweep: {sc.name}",
        "scenario": sc.name,
        "model": sc.vehicle.build().name,
        "preset": sc.vehicle.preset,
        "preset_options": json.dumps(sc.vehicle.options, sort_keys=True, default=str),
        "overrides": json.dumps(sc.vehicle.set, sort_keys=True, default=str),
        "road": _road_text(sc),
        "speeds_m_s": json.dumps(list(sc.speeds)),
        "ridelab_version": _version(),
        "created": created or _now(),
        "source": "ridelab run",
    }


def headline_numbers(name: str, result: dict) -> Iterator[tuple[str, str, str, float, str]]:
    """``(analysis, metric, output, value, unit)`` of a task's headline numbers (the RMS and
    its relatives of each output; the RMS of each controlled case for ``[control]``)."""
    if name == "control":
        units = result.get("units", {})
        for case, values in result.get("rms", {}).items():
            for out_name, value in values.items():
                yield name, f"rms ({case})", out_name, value, cf_unit(units.get(out_name))
        return
    if name in ("random", "equivalent_linearization"):
        block = result
    elif name == "simulate":
        block = result.get("monte_carlo", {})
    else:
        return
    units = block.get("units", {})
    for metric, unit in HEADLINE_METRICS.items():
        for out_name, value in block.get(metric, {}).items():
            yield name, metric, out_name, value, unit or cf_unit(units.get(out_name))


def _fmt(value: Any) -> str:
    """4 significant digits (``repr`` of anything that is not a number)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    return f"{value:.4g}"


def _figure_png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _x_axis(sc, units: dict[str, str]) -> tuple[str, str]:
    """(the swept quantity on the x axis, its label in words with unit)."""
    if sc.sweep:
        path = next(iter(sc.sweep.parameters))
        return path, parameter_label(sc.vehicle.build(), path, units.get(path, "1"))
    return "speed", "vehicle speed (m/s)"


def _panels(sc, tasks, results, units) -> list[tuple[str, str]]:
    """One figure per (analysis, metric): each output against the swept quantity, one line
    per speed (and per value of the other swept parameters). ``[(title, png base64)]``."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    xkey, xlabel = _x_axis(sc, units)
    series: dict[tuple[str, str, str], dict[tuple[str, str], list[tuple[float, float]]]] = {}
    for i, task in enumerate(tasks):
        if i not in results:
            continue
        x = float(task.point[xkey]) if xkey != "speed" else task.speed
        rest = {k: v for k, v in task.point.items() if k != xkey}
        line = f"{task.speed:g} m/s" if xkey != "speed" else ""
        line = ", ".join([s for s in [line, *(f"{k} = {v:g}" for k, v in rest.items())] if s])
        for analysis, metric, out_name, value, unit in headline_numbers(task.name, results[i]):
            key = (analysis, metric, unit)  # one unit per axis
            series.setdefault(key, {}).setdefault((out_name, line), []).append((x, value))
    figures = []
    for (analysis, metric, unit), lines in series.items():
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        for (out_name, line), pts in lines.items():
            pts.sort()
            xs, ys = zip(*pts, strict=True)
            label = f"{out_name} at {line}" if line else out_name
            ax.plot(xs, ys, marker="o", label=label)
        head, _, case = metric.partition(" ")  # control: "rms (passive)"
        words = " ".join([METRIC_WORDS.get(head, head), case]).strip()
        title = f"{ANALYSIS_WORDS.get(analysis, analysis)}: {words} of the outputs in {unit}"
        ax.set_title(title, fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(f"{words} ({unit})")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        figures.append((title, _figure_png(fig)))
    return figures


def _task_files(folder: Path, out: Path) -> list[str]:
    if not folder.is_dir():
        return []
    return sorted(
        str(p.relative_to(out))
        for p in folder.iterdir()
        if p.is_file() and not p.name.startswith(".")
    )


_STYLE = (
    "body{font-family:sans-serif;max-width:70em;margin:1em auto;padding:0 1em}"
    "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;padding:2px 6px}"
    "td.num{text-align:right;font-family:monospace}img{max-width:100%}"
)


def _e(x: Any) -> str:
    return html.escape(str(x))


def _header(sc, created: str, fp: str) -> list[str]:
    overrides = ", ".join(f"{k} = {v!r}" for k, v in sc.vehicle.set.items()) or "none"
    options = ", ".join(f"{k} = {v!r}" for k, v in sc.vehicle.options.items()) or "none"
    sweep = (
        "; ".join(f"{k}: {', '.join(f'{v:g}' for v in vals)}"
                  for k, vals in sc.sweep.parameters.items())  # fmt: skip
        if sc.sweep
        else "nothing swept"
    )
    rows = [
        ("scenario", sc.name),
        ("model (preset)", f"{sc.vehicle.build().name} ({sc.vehicle.preset})"),
        ("preset options", options),
        ("parameter overrides", overrides),
        ("road", _road_text(sc)),
        ("speeds", ", ".join(f"{v:g}" for v in sc.speeds) + " m/s"),
        ("swept parameters", sweep),
        ("analyses", ", ".join(sc.analyses())),
        ("ridelab version", _version()),
        ("date", created),
        ("scenario fingerprint", fp),
    ]
    return [
        "<table>",
        *(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows),
        "</table>",
    ]


def _table(tasks, results, folders, out: Path) -> list[str]:
    lines = [
        "<table><tr><th>task</th><th>speed (m/s)</th><th>sweep point</th><th>analysis</th>"
        "<th>metric</th><th>output</th><th>value</th><th>unit</th></tr>"
    ]
    for i, task in enumerate(tasks):
        if i not in results:
            continue
        point = ", ".join(f"{k} = {v:g}" for k, v in task.point.items()) or "-"
        link = _e(str(folders[i].relative_to(out)))
        for analysis, metric, out_name, value, unit in headline_numbers(task.name, results[i]):
            lines.append(
                f"<tr><td><a href='{link}/'>{i}</a></td><td class='num'>{task.speed:g}</td>"
                f"<td>{_e(point)}</td><td>{_e(analysis)}</td><td>{_e(metric)}</td>"
                f"<td>{_e(out_name)}</td><td class='num'>{_fmt(value)}</td><td>{_e(unit)}</td>"
                "</tr>"
            )
    return [*lines, "</table>"]


def _files(tasks, results, folders, out: Path) -> list[str]:
    lines = ["<ul>"]
    for i, task in enumerate(tasks):
        links = [
            f"<a href='{_e(f)}'>{_e(Path(f).name)}</a>" for f in _task_files(folders[i], out)
        ]
        state = "" if i in results else " (not done)"
        lines.append(f"<li>{_e(task.describe())}{state}: {', '.join(links) or 'no files'}</li>")
    return [*lines, "</ul>"]


def write_run_report(sc, out: str | Path, fp: str, tasks, results: dict, folders) -> Path:
    """Write ``out/report.html`` for a run (atomically).

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    out : path
        The run's folder.
    fp : str
        The scenario fingerprint.
    tasks : list of Task
        Every task of the run (:class:`ridelab.io.run.Task`).
    results : dict
        Task index to its stored result.
    folders : list of Path
        Each task's folder.

    Returns
    -------
    Path
        ``out/report.html``.
    """
    out = Path(out)
    created = _now()
    model = sc.vehicle.build()
    units = parameter_units(model, sc.sweep.parameters if sc.sweep else ())
    body = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>ridelab run: {_e(sc.name)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>ridelab run: {_e(sc.name)}</h1>",
        f"<p>{len(results)} of {len(tasks)} tasks done. Files: "
        "<a href='summary.json'>summary.json</a>"
        + (", <a href='sweep.nc'>sweep.nc</a>" if sc.sweep else "") + ".</p>",
        *_header(sc, created, fp),
        "<h2>Headline metrics</h2>",
    ]
    figures = _panels(sc, tasks, results, units)
    if not figures:
        body.append("<p>No analysis of this scenario has scalar headline metrics (RMS).</p>")
    for title, png in figures:
        body.append(f"<figure><img alt='{_e(title)}' src='data:image/png;base64,{png}'>"
                    f"<figcaption>{_e(title)}</figcaption></figure>")  # fmt: skip
    body += ["<h2>Every task's headline numbers</h2>", *_table(tasks, results, folders, out)]
    body += ["<h2>Files of each task</h2>", *_files(tasks, results, folders, out)]
    body.append("</body></html>")
    return write_text_atomic(out / "report.html", "\n".join(body) + "\n")


def annotate_sweep(ds, sc, created: str | None = None):
    """Units on every swept coordinate and the global attributes
    (:func:`sweep_attributes`) of a sweep Dataset; returns it."""
    sweep = sc.sweep.parameters if sc.sweep else {}
    units = parameter_units(sc.vehicle.build(), sweep)
    for path, unit in units.items():
        ds[path].attrs.update({"units": unit, "long_name": f"swept parameter {path}"})
    ds["speed"].attrs.update({"units": "m/s", "long_name": "vehicle speed"})
    for name in ds.data_vars:
        unit = ds[name].attrs.get("units")
        ds[name].attrs["units"] = cf_unit(unit)
    ds.attrs.update(sweep_attributes(sc, created))
    return ds
