"""2-D regime maps (e.g. frequency × amplitude, seed 002's figures): :func:`regime_map`.

Each row is a sweep along the first parameter at one value of the second, with the state
carried along the row (:func:`ridelab.nonlinear.sweep.run_branch`); rows are independent tasks
run by :func:`ridelab.sweep.execute` — sequentially, on a local process pool (``workers``) or
a Dask cluster (``scheduler``) — and, with ``store``, each finished row is written at once so
an interrupted map resumes where it stopped.
"""

from __future__ import annotations

import hashlib
import pickle
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import cast

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError
from ridelab.nonlinear.classify import regime_code
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.periodic import check_steps
from ridelab.nonlinear.sweep import DIRECTIONS, Setting, run_branch, settings_of
from ridelab.options import PeriodicOptions, moved_keywords, options_of
from ridelab.progress import Progress, reporter
from ridelab.results.periodic import RegimeMapResult
from ridelab.results.regime_map import check_curves
from ridelab.sweep import execute, executor_for

__all__ = ["regime_map"]


def _x_setting(system, exc, f, xp: str, xv, speed: float) -> Setting:
    """The sweep along a row: parameter ``xp`` over ``xv`` with the row's excitation ``exc``
    and frequency ``f``."""
    road = isinstance(exc, HarmonicRoad)
    return settings_of(
        system.model, xp, xv,
        amplitude=exc.amplitude if road and xp != "excitation.amplitude" else None,
        frequency_hz=None if xp == "excitation.frequency_hz" else f,
        excitation=None if road else exc, phase=exc.phase if road else 0.0, speed=speed,
    )  # fmt: skip


def _row(task: dict) -> dict:
    """One row of a map (a top-level function: picklable for process pools and Dask)."""
    ys: Setting = task["y_setting"]
    system, exc, f = ys.at(task["j"])
    xs = _x_setting(system, exc, f, task["x_parameter"], task["x_values"], ys.speed)
    opt = PeriodicOptions(**task["options"])
    n = xs.values.size
    q_index = task["q_index"]
    out: dict[str, list] = {"regime_code": [], "lle": [], "equivalent_rms": [], "mean": []}
    for d in task["directions"]:
        order = list(range(n)) if d == "forward" else list(range(n))[::-1]
        rows = run_branch(xs, order, task["initial_state"], opt, task["outputs"])
        out["regime_code"].append([regime_code(r) for r in rows.regime])
        out["lle"].append(rows.lle)
        out["equivalent_rms"].append(rows.stats[0][q_index])
        out["mean"].append(rows.stats[1][q_index])
    return {k: np.asarray(v) for k, v in out.items()}


def _described(exc, xp: str, yp: str) -> str:
    mapped = {xp, yp}
    if "excitation.amplitude" in mapped or "excitation.frequency_hz" in mapped:
        kind = "harmonic road at every wheel" if isinstance(exc, HarmonicRoad) else (
            f"harmonic force at {exc.port}")  # fmt: skip
        fixed = []
        if "excitation.amplitude" not in mapped:
            fixed.append(exc.describe())
        return f"{kind}; {xp} × {yp}" + (f"; {fixed[0]}" if fixed else "")
    return f"{exc.describe()}; {xp} × {yp}"


def _key(task: dict) -> str:
    """The store key of a row: a hash of its task (every value in it pickles the same in every
    process: the options as a plain dict)."""
    return hashlib.sha1(pickle.dumps({k: v for k, v in task.items()}, protocol=4)).hexdigest()


def _settings(model, xp: str, xv, yp: str, yv, *, amplitude, frequency_hz, excitation, phase,
              speed, steps: int) -> tuple[Setting, Setting]:  # fmt: skip
    """The row setting (``yp`` over ``yv``, carrying the fixed excitation) and the sweep of the
    first row; every cell checked (the x values and RK4 stability)."""
    freq = "excitation.frequency_hz"
    if xp == freq and frequency_hz is not None:
        raise ParameterError(
            f"frequency_hz = {frequency_hz!r}: the frequency is a mapped parameter; leave it None"
        )
    if xp == "excitation.amplitude" and amplitude is not None:
        raise ParameterError(
            f"amplitude = {amplitude!r}: the amplitude is a mapped parameter; leave it None"
        )
    y_amplitude = amplitude
    if xp == "excitation.amplitude" and excitation is None:
        y_amplitude = 0.0  # replaced along each row
    ys = settings_of(model, yp, yv, amplitude=y_amplitude, excitation=excitation, phase=phase,
                     frequency_hz=1.0 if xp == freq else frequency_hz,
                     speed=speed)  # fmt: skip
    sys0, exc0, f0 = ys.at(0)
    xs0 = _x_setting(sys0, exc0, f0, xp, xv, ys.speed)
    for j in range(ys.values.size):  # RK4 stable in every cell
        sys_j, exc_j, f_j = ys.at(j)
        xs_j = _x_setting(sys_j, exc_j, f_j, xp, xv, ys.speed)
        for i in range(xs_j.values.size):
            sys_ij, _, f_ij = xs_j.at(i)
            check_steps(sys_ij, f_ij, steps)
    return ys, xs0


def _quantities(system, names, quantities) -> list[str]:
    allq = (*names, *system.state_names)
    if quantities is None:
        quantities = system.state_names
    if isinstance(quantities, str):
        quantities = [quantities]
    for q in quantities:
        if q not in allq:
            raise ParameterError(
                f"quantities: {q!r} is neither an output nor a state of {system.model.name!r} "
                f"(outputs: {', '.join(names)}; states: {', '.join(system.state_names)})"
            )
    return list(quantities)


def _run_rows(tasks: list[dict], store, workers, scheduler, report) -> list[dict]:
    """Every row: loaded from ``store`` where it holds the same task, else computed (and
    written there as soon as it is done)."""
    results: list[dict | None] = [None] * len(tasks)
    folder = None if store is None else Path(store)
    keys = [_key(t) for t in tasks]
    todo = list(range(len(tasks)))
    if folder is not None:
        folder.mkdir(parents=True, exist_ok=True)
        todo = []
        for j, key in enumerate(keys):
            path = folder / f"row_{j:04d}.npz"
            if path.exists():
                with np.load(path, allow_pickle=False) as z:
                    if str(z["key"]) == key:
                        results[j] = {k: z[k] for k in z.files if k != "key"}
                        continue
            todo.append(j)
    done = len(tasks) - len(todo)
    report(done, label=f"{done} rows loaded from {folder}" if done else "")

    def on_done(i: int, res: dict) -> None:
        nonlocal done
        j = todo[i]
        results[j] = res
        if folder is not None:
            np.savez(folder / f"row_{j:04d}.npz", key=np.array(keys[j]), **res)
        done += 1
        report(done, label=f"row {j}")

    with executor_for(workers, scheduler, tasks=len(todo)) as ex:
        execute(_row, [tasks[j] for j in todo], executor=ex, on_done=on_done)
    return cast(list[dict], results)  # execute ran every task not loaded: each row is set


@moved_keywords(PeriodicOptions)
def regime_map(
    model,
    parameters: Mapping[str, Sequence[float] | np.ndarray],
    *,
    amplitude: float | None = None,
    frequency_hz: float | None = None,
    excitation: HarmonicRoad | HarmonicForce | None = None,
    direction: str = "forward",
    phase: float = 0.0,
    speed: float = 0.0,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    quantities: Sequence[str] | None = None,
    options: PeriodicOptions | Mapping | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    store: str | Path | None = None,
    curves=None,
    progress: Progress = None,
) -> RegimeMapResult:
    """The regime over a grid of two parameters, each row a sweep along the first with the
    state carried.

    Parameters
    ----------
    model : VehicleModel
        The model.
    parameters : mapping of str to array_like
        Exactly two parameters (as ``parameter`` of :func:`~ridelab.sweep_response`) and their
        values: the first is swept along each row, the second sets the rows, e.g.
        ``{"excitation.frequency_hz": np.linspace(2, 16, 57),
        "excitation.amplitude": np.linspace(0.02, 0.3, 15)}``.
    amplitude : float, optional
        Road amplitude, m (unless swept or ``excitation`` is given).
    frequency_hz : float, optional
        Forcing frequency, Hz (unless swept).
    excitation : HarmonicRoad or HarmonicForce, optional
        The fixed excitation, as in :func:`~ridelab.sweep_response`.
    direction : {"forward", "backward", "both"}
        Direction of each row's sweep.
    phase : float
        Road phase at the first wheel, rad.
    speed : float
        Vehicle speed, m/s (>= 0; sets the wheel delays).
    initial_state : mapping or array_like, optional
        The start of every row, as in :func:`~ridelab.sweep_response`.
    quantities : sequence of str, optional
        Outputs or states whose equivalent RMS and mean are kept (default the states).
    options : PeriodicOptions or dict, optional
        The numerical settings of every cell (:class:`~ridelab.options.PeriodicOptions`, as in
        :func:`~ridelab.periodic_response`; ``n_harmonics`` is not used); a dict changes
        fields of the default.
    workers : int, optional
        Local worker processes (rows in parallel); None or 1 runs here.
    scheduler : str, optional
        Dask scheduler address ``tcp://HOST:PORT`` (``pip install ridelab[dask]``).
    store : path, optional
        Folder where every finished row is written (``row_<j>.npz``); rows found there with
        the same task are loaded instead of recomputed (an interrupted map resumes).
    curves : BifurcationCurve or sequence of them, optional
        Bifurcation curves (:func:`~ridelab.nonlinear.continue_bifurcation`) continued in the
        map's two parameters (either order), stored on the result and drawn over its cells by
        ``plot()`` with their cusps and other codimension-2 points; checked before any row
        is computed.
    progress : None, bool or callable
        ``True`` a bar or plain lines, a callable one :class:`~ridelab.progress.ProgressEvent`
        per finished row (first the rows loaded from ``store``; :mod:`ridelab.progress`).

    Returns
    -------
    RegimeMapResult
        ``.regime_code`` (direction, y, x), ``.regime()``, ``.lle``, ``.equivalent_rms[q]``,
        ``.mean[q]``, ``.curves``, ``.to_xarray()``, ``.plot(curves=...)``.

    Raises
    ------
    ParameterError
        A curve whose parameters are not the map's two (naming both), a mapped parameter
        also given as ``amplitude`` or ``frequency_hz``, an unknown quantity.
    ParameterTypeError
        ``parameters`` not a mapping of two paths, ``curves`` not curves.
    """
    if not isinstance(parameters, Mapping) or len(parameters) != 2:
        raise ParameterTypeError(
            f"parameters = {V.short(parameters)!r}: expected a mapping of exactly two parameter "
            "paths to value arrays (the first swept along each row)"
        )
    (xp, xv), (yp, yv) = parameters.items()
    if xp == yp:  # pragma: no cover - a mapping cannot repeat a key
        raise ParameterError("parameters: the two paths must differ")
    direction = V.choice("direction", direction, DIRECTIONS)
    curves = tuple(check_curves(curves, xp, yp))
    dirs = ("forward", "backward") if direction == "both" else (direction,)
    # the map keeps no harmonics: one is enough
    opt = options_of(PeriodicOptions, options).model_copy(update={"n_harmonics": 1})
    ys, xs0 = _settings(model, xp, xv, yp, yv, amplitude=amplitude, frequency_hz=frequency_hz,
                        excitation=excitation, phase=phase, speed=speed,
                        steps=opt.steps_per_period)  # fmt: skip
    sys0, exc0, _ = ys.at(0)
    names = sys0.outputs(None)
    sys0.initial_state(initial_state)
    allq = (*names, *sys0.state_names)
    quantities = _quantities(sys0, names, quantities)
    tasks = [{"y_setting": ys, "j": j, "x_parameter": xp, "x_values": xs0.values,
              "options": opt.model_dump(), "directions": dirs, "initial_state": initial_state,
              "outputs": names, "q_index": [allq.index(q) for q in quantities]}
             for j in range(ys.values.size)]  # fmt: skip
    with reporter(progress, "regime_map", total=len(tasks), unit="rows") as report:
        rows = _run_rows(tasks, store, workers, scheduler, report)
    stack = lambda k: np.stack([r[k] for r in rows], axis=1)  # noqa: E731 (dir, y, ...)
    eq, mean = stack("equivalent_rms"), stack("mean")
    units = {**dict(sys0.output_map(names).units),
             **dict(zip(sys0.state_names, sys0.state_units, strict=True))}  # fmt: skip
    return RegimeMapResult(
        x_parameter=xp, y_parameter=yp, x_unit=xs0.unit, y_unit=ys.unit, x=xs0.values,
        y=ys.values, directions=dirs, regime_code=stack("regime_code"), lle=stack("lle"),
        equivalent_rms={q: eq[:, :, i] for i, q in enumerate(quantities)},
        mean={q: mean[:, :, i] for i, q in enumerate(quantities)}, outputs=names,
        state_names=sys0.state_names, units={q: units[q] for q in allq}, model_name=sys0.model.name,
        excitation=_described(exc0, xp, yp), curves=curves,
    )  # fmt: skip
