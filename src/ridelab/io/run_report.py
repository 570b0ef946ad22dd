"""The report of a scenario run (``report.html``) and the metadata of its ``sweep.nc``.

:func:`write_run_report` writes one self-contained HTML page into the run's folder: the model
(preset, options, overrides), the road, the speeds, the ridelab version and the date; one
figure per headline metric (the RMS of each output of each analysis against the swept
parameter, one line per speed; against the speed when nothing is swept), embedded as PNG; the
table of every task's headline numbers (4 significant digits); and links to each task's files.
It is written atomically (:mod:`ridelab.io.files`) as the run goes (:class:`ReportWriter`:
after a finished task at most every :data:`REFRESH_S` seconds, and when the run completes,
is interrupted or stops on an error), marked partial ("k of n tasks done, run in progress"
or "interrupted") until the run completes; a partial report has the table and the files but
no figures (milliseconds to write), the complete one draws them. A resumed run replaces it.
"""

from __future__ import annotations

import base64
import datetime as dt
import html
import io
import json
import time
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from ridelab.io.files import write_text_atomic

__all__ = [
    "write_run_report",
    "ReportWriter",
    "RUN_STATES",
    "REFRESH_S",
    "parameter_units",
    "sweep_attributes",
    "headline_numbers",
]

#: the states of a run a report says: complete, or partial and why
RUN_STATES = ("complete", "in progress", "interrupted", "stopped by an error")
#: the shortest time between two refreshes of a running run's report, s
REFRESH_S = 2.0

#: the scalar metrics a report plots and tabulates, with their unit (None: the output's own)
HEADLINE_METRICS = {"rms": None, "weighted_rms_m_s2": "m/s^2", "dtl_ratio": "1"}
#: the headline metrics drawn for the periodic tables (the others are in the table and in
#: ``sweep.nc``): one figure per metric and unit is drawn, and each costs a fraction of a second
PLOTTED = {"periodic": ("amplitude",), "frequency_sweep": ("peak_equivalent_rms",),
           "hbm": ("peak_equivalent_rms",)}  # fmt: skip
#: words for the analyses in figure titles
ANALYSIS_WORDS = {
    "random": "random response (PEM)",
    "equivalent_linearization": "equivalent linearization",
    "simulate": "Monte Carlo simulation",
    "control": "control",
    "periodic": "periodic steady state",
    "frequency_sweep": "frequency sweep (state carried)",
    "hbm": "harmonic-balance continuation",
}
#: words for the metrics in axis labels
METRIC_WORDS = {
    "rms": "RMS",
    "weighted_rms_m_s2": "ISO 2631 weighted RMS acceleration",
    "dtl_ratio": "RMS dynamic tyre load / static load",
    "equivalent_rms": "equivalent RMS",
    "amplitude": "half peak-to-peak amplitude",
    "lle": "largest Lyapunov exponent",
    "period": "period (forcing periods, 0: not periodic)",
    "peak_equivalent_rms": "peak equivalent RMS",
    "peak_at": "parameter at the peak",
    "jumps": "jumps",
    "hysteresis_intervals": "hysteresis intervals",
    "folds": "folds",
    "bifurcations": "bifurcations",
    "stable_fraction": "stable fraction of the points",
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
    its relatives of each output; the RMS of each controlled case for ``[control]``; the
    ``"headline"`` rows of the periodic tables, :mod:`ridelab.io.run_periodic`, with output
    ``"-"`` for a scalar of the whole run)."""
    if isinstance(result.get("headline"), list):
        for row in result["headline"]:
            yield (name, row["metric"], row["quantity"] or "-", row["value"],
                   cf_unit(row["unit"]))  # fmt: skip
        return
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
            if metric not in PLOTTED.get(analysis, (metric,)):
                continue  # in the table and sweep.nc only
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
        state, cls = ("", "done") if i in results else (" (not done)", "todo")
        lines.append(f"<li class='{cls}'>{_e(task.describe())}{state}: "
                     f"{', '.join(links) or 'no files'}</li>")
    return [*lines, "</ul>"]


def _state_line(state: str, done: int, total: int) -> str:
    if state == "complete":
        return f"<p class='state complete'>Run complete: {done} of {total} tasks done.</p>"
    more = {"in progress": "run in progress (this page is refreshed as tasks finish)",
            "interrupted": "run interrupted (rerun the same command to resume)",
            "stopped by an error": "run stopped by an error (fix it and rerun to resume)"}
    return (f"<p class='state partial'><b>Partial report:</b> {done} of {total} tasks done, "
            f"{more[state]}.</p>")  # fmt: skip


def write_run_report(sc, out: str | Path, fp: str, tasks, results: dict, folders, *,
                     state: str = "complete") -> Path:  # fmt: skip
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
    state : str
        One of :data:`RUN_STATES`: ``"complete"``, or a partial report's reason (``"in
        progress"``, ``"interrupted"``, ``"stopped by an error"``). A partial report has the
        table and the files but no figures (cheap to write after every task).

    Returns
    -------
    Path
        ``out/report.html``.
    """
    if state not in RUN_STATES:
        from ridelab.errors import parameter_error

        raise parameter_error("state", state, f"must be one of {RUN_STATES}")
    out = Path(out)
    created = _now()
    model = sc.vehicle.build()
    units = parameter_units(model, sc.sweep.parameters if sc.sweep else ())
    body = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<meta name='ridelab-run-state' content='{_e(state)}'>",
        f"<title>ridelab run: {_e(sc.name)}{'' if state == 'complete' else ' (partial)'}"
        f"</title><style>{_STYLE}</style></head><body>",
        f"<h1>ridelab run: {_e(sc.name)}</h1>",
        _state_line(state, len(results), len(tasks)),
        "<p>Files: "
        "<a href='summary.json'>summary.json</a>"
        + (", <a href='sweep.nc'>sweep.nc</a>" if sc.sweep else "") + ".</p>",
        *_header(sc, created, fp),
        "<h2>Headline metrics</h2>",
    ]
    figures = _panels(sc, tasks, results, units) if state == "complete" else []
    if state != "complete":
        body.append("<p>The figures are drawn when the run completes; the table below has "
                    "the headline numbers of every finished task.</p>")  # fmt: skip
    elif not figures:
        body.append("<p>No analysis of this scenario has scalar headline metrics (RMS).</p>")
    for title, png in figures:
        body.append(f"<figure><img alt='{_e(title)}' src='data:image/png;base64,{png}'>"
                    f"<figcaption>{_e(title)}</figcaption></figure>")  # fmt: skip
    body += ["<h2>Every task's headline numbers</h2>", *_table(tasks, results, folders, out)]
    body += ["<h2>Files of each task</h2>", *_files(tasks, results, folders, out)]
    body.append("</body></html>")
    return write_text_atomic(out / "report.html", "\n".join(body) + "\n")


class ReportWriter:
    """Writes a run's ``report.html`` as its tasks finish: :meth:`refresh` after each task
    (at most every ``interval`` seconds: each write draws every figure again), :meth:`write`
    at the end, on an interrupt or an error.

    Parameters
    ----------
    sc, out, fp, tasks, folders
        As for :func:`write_run_report`.
    interval : float
        The shortest time between two refreshes, s (default :data:`REFRESH_S`).
    clock : callable
        Monotonic time in s (default :func:`time.monotonic`).
    """

    def __init__(self, sc, out: Path, fp: str, tasks, folders, *, interval: float = REFRESH_S,
                 clock: Callable[[], float] = time.monotonic) -> None:  # fmt: skip
        self._args = (sc, Path(out), fp, tasks)
        self._folders = folders
        self._interval = float(interval)
        self._clock = clock
        self._last: float | None = None
        self._shown = 0
        self.writes = 0

    def write(self, results: dict, state: str) -> Path:
        """Write the report now, for the tasks in ``results``, in ``state``
        (:data:`RUN_STATES`)."""
        sc, out, fp, tasks = self._args
        path = write_run_report(sc, out, fp, tasks, results, self._folders, state=state)
        self._last = self._clock()
        self._shown = len(results)
        self.writes += 1
        return path

    def refresh(self, results: dict) -> bool:
        """Write a partial report ("in progress") unless one was written less than
        ``interval`` seconds ago (the first finished task is always shown at once); whether
        it wrote."""
        first = self._shown == 0 and len(results) > 0
        recent = self._last is not None and self._clock() - self._last < self._interval
        if recent and not first:
            return False
        self.write(results, "in progress")
        return True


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
