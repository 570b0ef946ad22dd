"""Run a scenario: every (analysis, speed, parameter point) task writes its result as it
finishes, so an interrupted run resumes where it stopped; tasks run sequentially, on a local
process pool or on a Dask cluster (:mod:`ridelab.sweep`).

Every file is written atomically (:mod:`ridelab.io.files`): a full disk or a kill leaves the
previous file or none, never a truncated one. A task result that cannot be read back anyway
(written by an older version, edited by hand) is moved aside as ``result.json.corrupt-N`` with a
warning naming it, and the task runs again.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ridelab.errors import ScenarioError, excerpt
from ridelab.guards import allow_costly
from ridelab.io.checks import scheduler_problems, task_problems
from ridelab.io.export import ensemble_tables, save_csv, save_figure
from ridelab.io.files import atomic_path, move_aside, remove_temporaries, write_json_atomic
from ridelab.io.run_periodic import PERIODIC_TASKS
from ridelab.io.scenario import ANALYSES, Scenario
from ridelab.options import IterationOptions, LyapunovOptions
from ridelab.sweep import execute, executor_for, parameter_grid, sigterm_as_interrupt

__all__ = ["run_scenario", "run_problems", "results_to_xarray", "TASKS", "Task"]


#: scenario settings that say how a run executes, not what it computes: changing them keeps
#: the finished tasks (``name`` at the top level; the rest in ``[sweep]``)
EXECUTION_ONLY = {"": ("name", "output"), "sweep": ("workers", "scheduler")}
#: layout version of ``result.json``: a file of another version is computed again
RESULT_SCHEMA = 2


def _fingerprint(sc: Scenario) -> str:
    """A hash of what the scenario computes: every setting but :data:`EXECUTION_ONLY`."""
    data = sc.model_dump(mode="json")
    for table, keys in EXECUTION_ONLY.items():
        block = data if not table else data.get(table)
        if isinstance(block, dict):
            for key in keys:
                block.pop(key, None)
    text = json.dumps(data, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _digest(result: Any) -> str:
    """A hash of a task's result as stored (JSON): a result edited or emptied by hand no
    longer matches it."""
    text = json.dumps(result, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# --- the analyses: one function per scenario table -----------------------------------------
def _modes(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    m = rl.modes(model, speed=speed, about=sc.modes.about)
    save_csv(m.to_dataframe(), out / "modes.csv")
    return m.summary()


def _frf(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    res = rl.frequency_response(model, sc.frf.values(), speed=speed)
    return {
        "csv": save_csv(res.to_dataframe(), out / "frf.csv", index=False),
        "figure": save_figure(res.plot(), out / "frf.png"),
        "outputs": list(res.outputs),
    }


def _spec_kwargs(spec, *names: str) -> dict:
    """The scenario-table fields ``names`` as keyword arguments of the library call."""
    return {name: getattr(spec, name) for name in names}


def _on_road(analysis: str, sc, model, speed: float, **kw):
    """``rl.<analysis>(model, <the scenario's spectral road>, speed=speed, **kw)``."""
    import ridelab as rl

    return getattr(rl, analysis)(model, sc.road.build(), speed=speed, **kw)


def _write_random(res, out: Path, stem: str) -> None:
    from ridelab.plot.psd import plot_psd

    save_csv(res.to_dataframe(), out / f"{stem}.csv", index=False)
    save_figure(plot_psd(res), out / f"{stem}.png")


def _random(sc, model, speed, out: Path) -> dict:
    spec = sc.random
    kw = _spec_kwargs(spec, "outputs", "method")
    if spec.method == "lyapunov":
        kw["options"] = LyapunovOptions(**_spec_kwargs(spec, *LyapunovOptions.model_fields))
    res = _on_road("random_response", sc, model, speed, f=spec.values(), **kw)
    _write_random(res, out, "random")
    return res.summary()


def _equivalent_linearization(sc, model, speed, out: Path) -> dict:
    spec = sc.equivalent_linearization
    options = IterationOptions(**_spec_kwargs(spec, *IterationOptions.model_fields))
    el = _on_road("equivalent_linearization", sc, model, speed, f=spec.values(),
                  outputs=spec.outputs, options=options)  # fmt: skip
    _write_random(el.response, out, "equivalent_linearization")
    return el.summary()


def _monte_carlo(sc, model, speed, out: Path) -> dict:
    spec = sc.simulate
    kw = _spec_kwargs(spec, "n", "duration", "dt", "seed", "outputs", "discard", "confidence")
    mc = _on_road("monte_carlo", sc, model, speed, **kw)
    fig = mc.plot()
    fig.suptitle(
        f"{model.name} at {speed:g} m/s: mean Welch PSD of {mc.n} road realizations, "
        f"{100 * mc.confidence:g} % confidence band",
        fontsize=9,
    )
    stats, psd = ensemble_tables(mc)
    return {
        **mc.summary(),
        "seed": spec.seed,
        "csv": save_csv(stats, out / "monte_carlo.csv", index=False),
        "psd_csv": save_csv(psd, out / "monte_carlo_psd.csv", index=False),
        "figure": save_figure(fig, out / "monte_carlo_psd.png"),
    }


def _bump(sc, model, speed, out: Path) -> dict:
    import ridelab as rl
    from ridelab.integrators import by_name

    spec, bump = sc.simulate, sc.simulate.bump
    sim = rl.simulate(
        model,
        bump.build(),
        speed=speed,
        duration=spec.duration,
        dt=spec.dt,
        integrator=by_name(bump.method),
        outputs=spec.outputs,
    )
    names = [k for k in sim.outputs if not k.startswith("tyre_force")] or list(sim.outputs)
    return {
        "excitation": f"(1-cos) bump {bump.height:g} m from {bump.start:g} s for "
        f"{bump.duration:g} s (rear wheels delayed by wheelbase/speed)",
        "method": bump.method,
        "metrics": sim.metrics(discard=0.0),
        "csv": save_csv(sim.to_dataframe(), out / "bump.csv"),
        "figure": save_figure(sim.plot(names), out / "bump.png"),
    }


def _simulate(sc, model, speed, out: Path) -> dict:
    spec = sc.simulate
    result: dict = {"duration_s": spec.duration, "dt_s": spec.dt}
    if spec.n > 0 and sc.road is not None and sc.road.is_profile:  # a measured road, once
        from ridelab.cli.simulate import profile_task

        result["profile"] = profile_task(spec, sc.road, model, speed, out)
    elif spec.n > 0:
        result["monte_carlo"] = _monte_carlo(sc, model, speed, out)
    if spec.bump is not None:
        result["bump"] = _bump(sc, model, speed, out)
    return result


def _control(sc, model, speed, out: Path) -> dict:
    """``[control]``: the run of ``ridelab control`` (:func:`ridelab.cli.control.run_control`)
    in the task folder; the result keeps the design's scalars, the RMS and the files."""
    from ridelab.cli.control import run_control

    spec = sc.control
    summary = run_control(model, out, speed=speed, weights=spec.weights,
                          force_weights=spec.force_weight, road=sc.road.build(),
                          **spec.settings())  # fmt: skip
    design = summary["control"]
    keep = (
        "rms",
        "units",
        "rms_methods",
        "semi_active",
        "frequency_grid_hz",
        "notes",
        "files",
        "checks_agree",
    )
    return {
        "cost": design["cost"],
        "K": design["K"],
        "state_names": design["state_names"],
        "input_names": design["input_names"],
        "poles_real": design["poles_real"],
        "poles_imag": design["poles_imag"],
        **{k: summary[k] for k in keep if k in summary},
    }


#: the task of each analysis table, in :data:`ridelab.io.scenario.ANALYSES` order
TASKS: dict[str, Callable[[Scenario, Any, float, Path], dict]] = {
    "modes": _modes,
    "frf": _frf,
    "random": _random,
    "equivalent_linearization": _equivalent_linearization,
    "simulate": _simulate,
    "control": _control,
    **PERIODIC_TASKS,  # periodic, frequency_sweep, hbm (ridelab.io.run_periodic)
}


# --- tasks and their folders ---------------------------------------------------------------
def _text(value) -> str:
    """Full-precision text of a speed or parameter value (``repr``: round-trips exactly)."""
    return repr(value) if isinstance(value, bool) else repr(float(value))


def point_label(point: dict) -> str:
    """``"front_suspension.c=1500.0,body.mass=700.0"``: full precision, unique per point."""
    return ",".join(f"{k}={_text(v)}" for k, v in point.items())


@dataclass(frozen=True)
class Task:
    """One analysis at one speed (index ``i_speed``) and sweep point (index ``i_point``)."""

    name: str
    i_speed: int
    speed: float
    i_point: int
    point: dict

    def folder(self, out: Path, n_speeds: int, n_points: int) -> Path:
        """``out/<analysis>/<i>_v<speed>[/<j>_<point>]``: the index makes it unique, the
        full-precision label readable."""
        d = out / self.name / f"{self.i_speed:0{_width(n_speeds)}d}_v{_text(self.speed)}"
        if not self.point:
            return d
        label = point_label(self.point).replace("/", "_")
        return d / f"{self.i_point:0{_width(n_points)}d}_{label}"

    def describe(self) -> str:
        text = f"{self.name} @ {self.speed:g} m/s"
        return f"{text} {point_label(self.point)}" if self.point else text


def _width(n: int) -> int:
    return max(3, len(str(n - 1)))


def _points(sc: Scenario) -> list[dict]:
    return parameter_grid(sc.sweep.parameters) if sc.sweep else [{}]


def _tasks(sc: Scenario, points: list[dict]) -> list[Task]:
    return [
        Task(name, i, float(v), j, p)
        for name in sc.analyses()
        for i, v in enumerate(sc.speeds)
        for j, p in enumerate(points)
    ]


def _run_task(args) -> dict:
    """One task, in a worker: rebuild the scenario from JSON (picklable), run, write."""
    data, fingerprint, task, task_dir = args
    sc = Scenario.model_validate(data)  # checked by parse_scenario already
    model = sc.vehicle.build()
    if task.point:
        model = model.replace(task.point)
    task_dir = Path(task_dir)
    task_dir.mkdir(parents=True, exist_ok=True)
    # a table's `force = true` lifts the cost guards of its analyses (ridelab.guards)
    with allow_costly(bool(getattr(getattr(sc, task.name, None), "force", False))):
        result = TASKS[task.name](sc, model, task.speed, task_dir)
    result = json.loads(json.dumps(result, default=float))  # exactly what is stored
    write_json_atomic(
        task_dir / "result.json",
        {
            "schema": RESULT_SCHEMA,
            "fingerprint": fingerprint,
            "task": task.name,
            "speed": task.speed,
            "point": task.point,
            "digest": _digest(result),
            "result": result,
        },
    )
    return result


# --- the checks before the tasks (shared with ``ridelab validate``) ----------------------
#: the longest file name most file systems take (bytes), where the system does not say
_NAME_MAX = 255


def _name_max(out: Path | None) -> int:
    """The longest file name in ``out`` (or the nearest folder above it that exists)."""
    folder = Path(out).absolute() if out is not None else Path.cwd()
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    try:
        return int(os.statvfs(folder).f_namemax) or _NAME_MAX
    except (OSError, AttributeError, ValueError):  # no statvfs (Windows)
        return _NAME_MAX


def _folder_problems(sc: Scenario, out: Path | None) -> list[str]:
    """Task folder names longer than the file system allows (a sweep of long labels)."""
    limit = _name_max(out)
    points = _points(sc)
    base = Path(out) if out is not None else Path("out")
    for task in _tasks(sc, points):
        folder = task.folder(base, len(sc.speeds), len(points))
        for part in folder.relative_to(base).parts:
            size = len(os.fsencode(part))
            if size > limit:
                return [
                    f"  sweep.parameters: the task folder name {excerpt(part)} is {size} bytes, "
                    f"more than the file system's limit of {limit}: sweep fewer or shorter "
                    "parameter paths at once"
                ]
    return []


#: tables that their own command runs, not ``ridelab run``
OWN_COMMAND = {"optimize": "ridelab optimize"}


def _own_command_problems(sc: Scenario) -> list[str]:
    """A scenario whose only tables run with their own command gives ``ridelab run``
    nothing to do: say which command runs them rather than writing an empty summary."""
    own = [t for t in OWN_COMMAND if getattr(sc, t, None) is not None]
    if own and not sc.analyses():
        return [f"[{t}]: runs with `{OWN_COMMAND[t]} FILE`; `ridelab run` runs the analysis "
                f"tables ({', '.join(ANALYSES)}), and this scenario has none" for t in own]
    return []


def run_problems(
    sc: Scenario,
    out: str | Path | None = None,
    *,
    scheduler: Any = None,
    allow_scheduler: bool | None = None,
) -> list[str]:
    """Every problem :func:`run_scenario` finds before or when its tasks start (one line
    each): a scheduler named by the scenario but not allowed, a bad scheduler address, task
    folder names the file system refuses, and each task's start at every speed and sweep
    point (:func:`ridelab.io.checks.task_problems`). ``ridelab validate`` reports the same.

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    out : path, optional
        The output folder (its file system's name limit); default the working folder's.
    scheduler, allow_scheduler : optional
        As for :func:`run_scenario`.
    """
    out = Path(out) if out is not None else None
    return [
        *scheduler_problems(sc, scheduler, allow_scheduler),
        *_folder_problems(sc, out),
        *task_problems(sc),
    ]


def check_run(
    sc: Scenario, out=None, *, scheduler=None, allow_scheduler=None, source: str | None = None
) -> None:
    """Raise :class:`~ridelab.errors.ScenarioError` listing :func:`run_problems`, if any
    (headed by ``source``, e.g. the file name; default the scenario's name)."""
    problems = run_problems(sc, out, scheduler=scheduler, allow_scheduler=allow_scheduler)
    if problems:
        from ridelab.io.scenario import MAX_PROBLEMS

        lines = problems[:MAX_PROBLEMS]
        if len(problems) > MAX_PROBLEMS:
            lines.append(f"  … and {len(problems) - MAX_PROBLEMS:,} more")
        where = source or f"scenario {excerpt(sc.name)}"
        raise ScenarioError("\n".join([f"{where}: {len(problems):,} problem(s)", *lines]))


# --- resume --------------------------------------------------------------------------------
def _check_shape(stored: Any) -> None:
    if not isinstance(stored, dict):
        raise ValueError(f"expected a JSON object, got {type(stored).__name__}")
    for key, kind in (("fingerprint", str), ("point", dict), ("result", dict)):
        if not isinstance(stored.get(key), kind):
            raise ValueError(f"key {key!r} missing or not a {kind.__name__}")


def _non_finite(value: Any, where: str = "result") -> str | None:
    """The key path of the first NaN or infinite number in a stored result, else None
    (iterative: a result nested thousands deep cannot exhaust the stack)."""
    todo = [(where, value)]
    while todo:
        path, item = todo.pop()
        if isinstance(item, dict):
            todo.extend((f"{path}.{k}", v) for k, v in item.items())
        elif isinstance(item, list):
            todo.extend((f"{path}.{i}", v) for i, v in enumerate(item))
        elif isinstance(item, float) and not np.isfinite(item):
            return path
    return None


def _mismatch(stored: dict, task: Task) -> str | None:
    """Why a stored result of this scenario is not the result of ``task`` (None: it is)."""
    if stored.get("schema") != RESULT_SCHEMA:
        return f"written by another version of ridelab (layout {stored.get('schema')!r})"
    if stored.get("task") != task.name:
        return f"the result of {excerpt(stored.get('task'))}, not of {task.name}"
    speed = stored.get("speed")
    if isinstance(speed, bool) or not isinstance(speed, int | float) or speed != task.speed:
        return f"the result at speed {excerpt(speed)} m/s, not {task.speed!r} m/s"
    point = stored["point"]
    if (
        not all(isinstance(v, int | float) for v in point.values())
        or point_label(point) != point_label(task.point)
    ):
        return f"the result at {excerpt(point)}, not at {task.point}"
    result = stored["result"]
    if not result:
        return "an empty result"
    if stored.get("digest") != _digest(result):
        return "its content does not match its digest (edited or damaged)"
    where = _non_finite(result)
    if where is not None:
        return f"a non-finite number at {where}"
    return None


def _stored_result(
    path: Path,
    fingerprint: str,
    warn: Callable[[str], None],
    task: Task | None = None,
    other: list[Path] | None = None,
) -> dict | None:
    """The result stored for this scenario and ``task`` at ``path``; None when the task must
    run: no file, another scenario's result, or a file that is damaged or is not this
    task's result (moved aside with a warning naming it). A result of other settings is
    added to ``other``."""
    if path.parent.is_dir():
        remove_temporaries(path.parent)
    if not path.exists():
        return None
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
        _check_shape(stored)
    except (OSError, ValueError, RecursionError) as exc:  # JSON, UTF-8, shape, nesting
        reason = "nested too deeply" if isinstance(exc, RecursionError) else excerpt(str(exc))
        aside = move_aside(path)
        warn(f"{path}: unreadable task result ({reason}); moved to {aside.name}, the task "
             "runs again")  # fmt: skip
        return None
    if stored["fingerprint"] != fingerprint:
        if other is not None:
            other.append(path)
        return None
    why = _mismatch(stored, task) if task is not None else None
    if why is not None:
        aside = move_aside(path)
        warn(f"{path}: not this task's result ({why}); moved to {aside.name}, the task runs "
             "again")  # fmt: skip
        return None
    return stored["result"]


def _stored_results(
    folders: list[Path], indices, fingerprint: str, warn, tasks: list[Task] | None = None
) -> dict[int, dict]:
    """The stored results of the tasks ``indices`` (see :func:`_stored_result`); one warning
    counts the results of other settings, which are computed again."""
    found: dict[int, dict] = {}
    other: list[Path] = []
    for i in indices:
        task = tasks[i] if tasks is not None else None
        stored = _stored_result(folders[i] / "result.json", fingerprint, warn, task, other)
        if stored is not None:
            found[i] = stored
    if other:
        warn(
            f"{len(other)} finished task result(s) are for other settings (e.g. {other[0]}): "
            "the scenario changed what it computes, so they are computed again and replaced"
        )
    return found


def _warn(message: str) -> None:
    warnings.warn(message, RuntimeWarning, stacklevel=3)


# --- the summary ---------------------------------------------------------------------------
def _summary(sc, fp, tasks: list[Task], results: dict[int, dict]) -> dict:
    summary: dict = {
        "scenario": sc.model_dump(mode="json"),
        "fingerprint": fp,
        "complete": len(results) == len(tasks),
        "done": len(results),
        "total": len(tasks),
        "results": {},
    }
    for i, task in enumerate(tasks):
        if i not in results:
            continue
        slot = summary["results"].setdefault(task.name, {})
        if task.point:
            slot.setdefault(_text(task.speed), {})[point_label(task.point)] = results[i]
        else:
            slot[_text(task.speed)] = results[i]
    return summary


def _interrupted(done: int, total: int) -> KeyboardInterrupt:
    return KeyboardInterrupt(
        f"interrupted: {done} of {total} tasks done, rerun the same command to resume"
    )


def run_scenario(
    sc: Scenario,
    out: str | Path,
    *,
    progress: Callable[[str, int, int], None] | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    allow_scheduler: bool | None = None,
    warn: Callable[[str], None] | None = None,
) -> dict:
    """Run every analysis of a scenario at every speed (and sweep point) into ``out``.

    Each task writes ``out/<analysis>/<i>_v<speed>[/<j>_<point>]/result.json`` (indices and
    full-precision labels, so distinct values never share a folder) when it finishes; a task
    whose result exists for the same scenario fingerprint is not run again (resume).

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    out : path
        Output directory; ``summary.json`` collects every scalar result.
    progress : callable, optional
        ``progress(task_label, done, total)`` after each task (the CLI draws a bar with it).
    workers, scheduler : optional
        Local worker processes, or a Dask scheduler: an address ``tcp://HOST:PORT``, a
        ``dask.distributed.Client`` (used, left open) or a cluster object; default: the
        scenario's ``[sweep]`` settings, else sequential.
    allow_scheduler : bool, optional
        Allow the scheduler that the scenario's ``[sweep] scheduler`` names (default: only
        with the environment variable ``RIDELAB_ALLOW_SCHEDULER=1``): Dask's protocol
        exchanges pickles, so a scenario file must not choose a network peer on its own.
    warn : callable, optional
        ``warn(message)`` for a damaged task result moved aside (default
        :func:`warnings.warn`, ``RuntimeWarning``).

    Returns
    -------
    dict
        The summary written to ``out/summary.json`` (``"complete": true``); sweeps also write
        ``sweep.nc`` (:func:`results_to_xarray`). ``report.html``
        (:mod:`ridelab.io.run_report`) is written as the run goes: after finished tasks (at
        most every few seconds), marked partial until the run completes, and on an
        interrupt or an error.

    Raises
    ------
    ScenarioError
        Before anything is written, listing :func:`run_problems` (what ``ridelab validate``
        reports too).
    WorkerDiedError
        A worker process was killed (SIGKILL, the out-of-memory killer): one line naming its
        task, after the partial summary is written; the finished results are kept.
    KeyboardInterrupt
        On Ctrl-C or SIGTERM: queued tasks are cancelled, worker processes terminated, and a
        partial ``summary.json`` (``"complete": false``, ``done``, ``total``) is written
        before it propagates with the message ``interrupted: N of M tasks done, ...``. A
        task's exception likewise propagates after the partial summary is written.
    """
    out = Path(out)
    own = _own_command_problems(sc)
    if own:
        raise ScenarioError(f"scenario {excerpt(sc.name)}: " + "; ".join(own))
    check_run(sc, out, scheduler=scheduler, allow_scheduler=allow_scheduler)
    out.mkdir(parents=True, exist_ok=True)
    remove_temporaries(out)
    fp = _fingerprint(sc)
    data = sc.model_dump(mode="json")
    points = _points(sc)
    tasks = _tasks(sc, points)
    folders = [t.folder(out, len(sc.speeds), len(points)) for t in tasks]
    warn = warn or _warn
    results = _stored_results(folders, range(len(tasks)), fp, warn, tasks)
    todo = [i for i in range(len(tasks)) if i not in results]
    if progress and results:
        progress(f"{len(results)} tasks already done", len(results), len(tasks))
    report = _report_writer(sc, out, fp, tasks, folders)
    _try_report(report.refresh, results, warn)  # a readable page from the start

    def on_done(j: int, result: dict) -> None:
        results[todo[j]] = result
        _try_report(report.refresh, results, warn)
        if progress:
            progress(tasks[todo[j]].describe(), len(results), len(tasks))

    args = [(data, fp, tasks[i], str(folders[i])) for i in todo]
    workers = workers if workers is not None else (sc.sweep.workers if sc.sweep else None)
    if scheduler is None and sc.sweep is not None:
        scheduler = sc.sweep.scheduler  # allowed by check_run
    try:
        with sigterm_as_interrupt(), executor_for(workers, scheduler, tasks=len(args)) as executor:
            execute(
                _run_task, args, executor=executor, on_done=on_done,
                describe=lambda j: tasks[todo[j]].describe(),
            )
    except BaseException as exc:  # an interrupt, or a task's error
        # results the workers wrote but this process had not yet received count as done
        results.update(_stored_results(folders, set(todo) - set(results), fp, warn, tasks))
        write_json_atomic(out / "summary.json", _summary(sc, fp, tasks, results))
        state = "interrupted" if isinstance(exc, KeyboardInterrupt) else "stopped by an error"
        _try_report(lambda r: report.write(r, state), results, warn)
        if isinstance(exc, KeyboardInterrupt):
            raise _interrupted(len(results), len(tasks)) from None
        raise
    return _write_complete(sc, out, fp, tasks, results, folders)


def _report_writer(sc: Scenario, out: Path, fp: str, tasks: list[Task], folders: list[Path]):
    from ridelab.io.run_report import ReportWriter

    return ReportWriter(sc, out, fp, tasks, folders)


def _try_report(write: Callable[[dict], Any], results: dict, warn) -> None:
    """Write a partial report; a failure (a figure that cannot be drawn) is a warning, not
    the end of the run or the hiding of its interrupt."""
    try:
        write(dict(results))
    except Exception as exc:  # noqa: BLE001 - the report must not stop the run
        warn(f"report.html not refreshed: {type(exc).__name__}: {excerpt(str(exc))}")


def _write_complete(
    sc: Scenario, out: Path, fp: str, tasks: list[Task], results: dict, folders: list[Path]
) -> dict:
    """``summary.json`` of a complete run, ``sweep.nc`` for a sweep, and ``report.html``
    (:func:`ridelab.io.run_report.write_run_report`); all atomic, so a resumed run that
    completes replaces them."""
    from ridelab.io.run_report import write_run_report

    summary = _summary(sc, fp, tasks, results)
    write_json_atomic(out / "summary.json", summary)
    if sc.sweep:
        ds = results_to_xarray(sc, [(tasks[i], results[i]) for i in range(len(tasks))])
        with atomic_path(out / "sweep.nc") as tmp:
            ds.to_netcdf(tmp, engine="scipy")
    write_run_report(sc, out, fp, tasks, results, folders, state="complete")
    return summary


# --- sweeps as one labelled Dataset --------------------------------------------------------
#: the scalar metrics a sweep collects, with their unit (None: the output's own unit)
_METRIC_UNITS = {"rms": None, "weighted_rms_m_s2": "m/s^2", "dtl_ratio": "1"}


def _scalars(name: str, result: dict) -> Iterator[tuple[str, float, str]]:
    """``(variable, value, unit)`` of the scalar results of one task."""
    if name == "control":  # control.rms.<case>.<output>, cases passive/semi-active/active
        units = result.get("units", {})
        for case, values in result.get("rms", {}).items():
            for out_name, value in values.items():
                yield f"control.rms.{case}.{out_name}", value, units.get(out_name, "")
        return
    if isinstance(result.get("headline"), list):  # the periodic tables (io.run_periodic)
        for row in result["headline"]:
            key = ".".join(p for p in (name, row["metric"], row["quantity"]) if p)
            yield key, row["value"], row["unit"]
        return
    if name in ("random", "equivalent_linearization"):
        block = result
    elif name == "simulate":
        block = result.get("monte_carlo") or result.get("profile", {})
    else:
        return
    units = block.get("units", {})
    for metric, unit in _METRIC_UNITS.items():
        for out_name, value in block.get(metric, {}).items():
            yield f"{name}.{metric}.{out_name}", value, unit or units.get(out_name, "")


def results_to_xarray(sc: Scenario, items):
    """Scalar results of the random-response and Monte Carlo tasks as one
    ``xarray.Dataset`` with dimensions ``speed`` (m/s) and one per swept parameter (with its
    unit from the model's parameter metadata); variables ``<analysis>.<metric>.<output>``
    (e.g. ``random.rms.sws_front`` in m), ``control.rms.<case>.<output>`` for
    ``[control]`` (cases ``passive``, ``semi-active``, ``active``), and the periodic tables'
    headline scalars (:mod:`ridelab.io.run_periodic`): ``periodic.amplitude.<output>``,
    ``periodic.lle`` (1/s), ``frequency_sweep.peak_equivalent_rms.<output>``,
    ``frequency_sweep.jumps.<output>``, ``hbm.folds``, ... Units follow CF (``"1"``
    for dimensionless); the global attributes name the model, preset, overrides, road,
    scenario, ridelab version and creation time
    (:func:`ridelab.io.run_report.sweep_attributes`).

    Parameters
    ----------
    sc : Scenario
        The scenario (its speeds and sweep values are the coordinates).
    items : iterable of (Task, dict)
        Each task with its result.
    """
    import xarray as xr

    sweep = sc.sweep.parameters if sc.sweep else {}
    coords = {"speed": list(sc.speeds), **{p: list(v) for p, v in sweep.items()}}
    shape = tuple(len(c) for c in coords.values())
    data: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    n_values = [len(v) for v in sweep.values()]
    for task, result in items:
        # parameter_grid is row-major over the parameters in order: unravel the point index
        idx = (task.i_speed, *np.unravel_index(task.i_point, n_values))
        for key, value, unit in _scalars(task.name, result):
            data.setdefault(key, np.full(shape, np.nan))[idx] = value
            units[key] = unit
    ds = xr.Dataset(
        {k: (tuple(coords), v, {"units": units[k]}) for k, v in data.items()},
        coords=coords,
    )
    from ridelab.io.run_report import annotate_sweep

    return annotate_sweep(ds, sc)
