"""Run a scenario: every (analysis, speed, parameter point) task writes its result as it
finishes, so an interrupted run resumes where it stopped; tasks run sequentially, on a local
process pool or on a Dask cluster (:mod:`ridelab.sweep`)."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ridelab.io.scenario import Scenario, parse_scenario
from ridelab.sweep import execute, executor_for, parameter_grid

__all__ = ["run_scenario", "results_to_xarray"]


def _fingerprint(sc: Scenario) -> str:
    return hashlib.sha256(sc.model_dump_json().encode()).hexdigest()[:16]


def _grid(spec) -> np.ndarray:
    return np.geomspace(spec.fmin, spec.fmax, spec.n)


def _modes(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    m = rl.modes(model, speed=speed, about=sc.modes.about)
    m.to_dataframe().to_csv(out / "modes.csv")
    return m.summary()


def _frf(sc, model, speed, out: Path) -> dict:
    import matplotlib.pyplot as plt

    import ridelab as rl

    res = rl.frequency_response(model, _grid(sc.frf), speed=speed)
    res.to_dataframe().to_csv(out / "frf.csv", index=False)
    fig = res.plot()
    fig.savefig(out / "frf.png", dpi=110)
    plt.close(fig)
    return {"csv": "frf.csv", "figure": "frf.png", "outputs": list(res.outputs)}


def _random_summary(res) -> dict:
    return {
        "rms": {k: float(v) for k, v in res.rms.items()},
        "weighted_rms_m_s2": {k: float(v) for k, v in res.weighted_rms.items()},
        "peak_frequency_hz": {k: float(v) for k, v in res.peak_frequency.items()},
        "dtl_to_static_ratio": {k: float(v) for k, v in res.dtl_ratio.items()},
        "liftoff_probability": {k: float(v) for k, v in res.liftoff_probability.items()},
        "units": dict(res.units),
    }


def _write_random(res, out: Path, stem: str) -> None:
    import matplotlib.pyplot as plt

    from ridelab.plot.psd import plot_psd

    res.to_dataframe().to_csv(out / f"{stem}.csv", index=False)
    fig = plot_psd(res)
    fig.savefig(out / f"{stem}.png", dpi=110)
    plt.close(fig)


def _random(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    spec = sc.random
    res = rl.random_response(
        model, sc.road.build(), speed=speed, f=_grid(spec), outputs=spec.outputs, method=spec.method
    )
    _write_random(res, out, "random")
    return {"method": spec.method, **_random_summary(res)}


def _equivalent_linearization(sc, model, speed, out: Path) -> dict:
    import ridelab as rl

    spec = sc.equivalent_linearization
    el = rl.equivalent_linearization(
        model,
        sc.road.build(),
        speed=speed,
        f=_grid(spec),
        tol=spec.tol,
        relaxation=spec.relaxation,
        max_iter=spec.max_iter,
    )
    _write_random(el.response, out, "equivalent_linearization")
    return {
        "converged": bool(el.converged),
        "iterations": int(el.iterations),
        **_random_summary(el.response),
    }


TASKS: dict[str, Callable] = {
    "modes": _modes,
    "frf": _frf,
    "random": _random,
    "equivalent_linearization": _equivalent_linearization,
}


def _label(point: dict) -> str:
    return ",".join(
        f"{k}={v:g}" if not isinstance(v, bool) else f"{k}={v}" for k, v in point.items()
    )


def _task_dir(out: Path, name: str, speed: float, point: dict) -> Path:
    d = out / name / f"v{speed:g}"
    return d / _label(point).replace("/", "_") if point else d


def _run_task(args) -> dict:
    """One task, in a worker: rebuild the scenario from JSON (picklable), run, write."""
    data, fingerprint, name, speed, point, task_dir = args
    sc = parse_scenario(data)
    model = sc.vehicle.build()
    if point:
        model = model.replace(point)
    task_dir = Path(task_dir)
    task_dir.mkdir(parents=True, exist_ok=True)
    result = TASKS[name](sc, model, speed, task_dir)
    (task_dir / "result.json").write_text(
        json.dumps({"fingerprint": fingerprint, "point": point, "result": result}, indent=2)
    )
    return result


def run_scenario(
    sc: Scenario,
    out: str | Path,
    *,
    progress: Callable[[str, int, int], None] | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
) -> dict:
    """Run every analysis of a scenario at every speed (and sweep point) into ``out``.

    Each task writes ``out/<analysis>/v<speed>[/<point>]/result.json`` when it finishes; a task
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
        Local worker processes or a Dask scheduler address; default: the scenario's
        ``[sweep]`` settings, else sequential.

    Returns
    -------
    dict
        The summary written to ``out/summary.json``; sweeps also write ``sweep.nc``
        (:func:`results_to_xarray`).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fp = _fingerprint(sc)
    data = sc.model_dump(mode="json")
    points = parameter_grid(sc.sweep.parameters) if sc.sweep else [{}]
    names = [n for n in TASKS if getattr(sc, n) is not None]
    tasks = [(n, v, p) for n in names for v in sc.speeds for p in points]
    results: dict[int, dict] = {}
    todo = []
    for i, (name, speed, point) in enumerate(tasks):
        done = _task_dir(out, name, speed, point) / "result.json"
        if done.exists():
            stored = json.loads(done.read_text())
            if stored.get("fingerprint") == fp:
                results[i] = stored["result"]
                continue
        todo.append(i)
    n_done = len(results)
    if progress and n_done:
        progress(f"{n_done} tasks already done", n_done, len(tasks))

    def on_done(j, result):
        nonlocal n_done
        i = todo[j]
        results[i] = result
        n_done += 1
        if progress:
            name, speed, point = tasks[i]
            progress(f"{name} @ {speed:g} m/s {_label(point)}".strip(), n_done, len(tasks))

    args = [(data, fp, *tasks[i], str(_task_dir(out, *tasks[i]))) for i in todo]
    workers = workers if workers is not None else (sc.sweep.workers if sc.sweep else None)
    scheduler = scheduler or (sc.sweep.scheduler if sc.sweep else None)
    with executor_for(workers, scheduler) as executor:
        execute(_run_task, args, executor=executor, on_done=on_done)

    summary: dict = {"scenario": data, "fingerprint": fp, "results": {}}
    for i, (name, speed, point) in enumerate(tasks):
        slot = summary["results"].setdefault(name, {}).setdefault(f"{speed:g}", {})
        if point:
            slot[_label(point)] = results[i]
        else:
            summary["results"][name][f"{speed:g}"] = results[i]
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if sc.sweep:
        results_to_xarray(sc, [(tasks[i], results[i]) for i in range(len(tasks))]).to_netcdf(
            out / "sweep.nc", engine="scipy"
        )
    return summary


def results_to_xarray(sc: Scenario, items):
    """Scalar results of the random-response tasks as one ``xarray.Dataset`` with dimensions
    ``speed`` (m/s) and one per swept parameter; variables ``<metric>.<output>`` (e.g.
    ``rms.sws_front`` in m)."""
    import xarray as xr

    params = list(sc.sweep.parameters) if sc.sweep else []
    coords = {"speed": list(sc.speeds), **{p: list(v) for p, v in sc.sweep.parameters.items()}}
    shape = tuple(len(c) for c in coords.values())
    data: dict[str, np.ndarray] = {}
    units: dict[str, str] = {}
    for (name, speed, point), result in items:
        if name not in ("random", "equivalent_linearization"):
            continue
        idx = (sc.speeds.index(speed), *(sc.sweep.parameters[p].index(point[p]) for p in params))
        for metric in ("rms", "weighted_rms_m_s2", "dtl_to_static_ratio"):
            for out_name, value in result.get(metric, {}).items():
                key = f"{name}.{metric}.{out_name}"
                arr = data.setdefault(key, np.full(shape, np.nan))
                arr[idx] = value
                units[key] = (
                    result["units"].get(out_name, "")
                    if metric == "rms"
                    else ("m/s^2" if metric.startswith("weighted") else "-")
                )
    ds = xr.Dataset(
        {k: (tuple(coords), v, {"units": units[k]}) for k, v in data.items()},
        coords=coords,
    )
    ds["speed"].attrs["units"] = "m/s"
    return ds
