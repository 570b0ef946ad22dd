"""The periodic analyses of a scenario run (``[periodic]``, ``[frequency_sweep]``, ``[hbm]``,
:mod:`ridelab.io.scenario_periodic`) and their files, shared with ``ridelab periodic``,
``ridelab sweep`` and ``ridelab hbm``.

Each task calls the library as the CLI command does (the same defaults), writes the
command's files into its task folder (atomically, :mod:`ridelab.io.files`) and returns the
library's summary with the files and a ``"headline"`` list: the scalars ``sweep.nc`` and
``report.html`` collect, one row ``{"metric", "quantity", "value", "unit"}`` each (the
equivalent RMS and the half peak-to-peak amplitude of each output; the LLE; the peak of
each output over a sweep or a branch and where it is; the number of jumps, hysteresis
intervals, folds and bifurcations).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ridelab.guards import check_cost, periodic_bytes
from ridelab.io.export import save_csv, save_figure
from ridelab.io.files import atomic_path, jsonable, write_text_atomic

__all__ = [
    "PERIODIC_TASKS",
    "check_periodic_cost",
    "start_problems",
    "sweep_overlay",
    "write_branch",
    "write_periodic",
    "write_sweep",
]

def _task_errors() -> tuple[type[BaseException], ...]:
    """What a task's start raises for a bad model or setting."""
    from ridelab.errors import RidelabError

    return (RidelabError, TypeError, ValueError, ArithmeticError)


def _write_json(data: Any, path: Path) -> None:
    write_text_atomic(path, json.dumps(jsonable(data), indent=2))


def _folder(out: Path, **files: str) -> dict[str, Path]:
    """Create ``out`` and select matplotlib's headless backend (unless one is chosen); the
    paths in ``out`` of ``files`` (key = file name)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    out.mkdir(parents=True, exist_ok=True)
    return {k: out / name for k, name in files.items()}


# --- the files of each command -------------------------------------------------------------
def write_periodic(pr, out: Path) -> dict[str, Path]:
    """``summary.json``, ``poincare.csv``, ``timeseries.csv``, ``harmonics.csv`` and
    ``periodic.png`` of a :class:`~ridelab.results.periodic.PeriodicResult` (each atomic).

    Parameters
    ----------
    pr : PeriodicResult
        The steady state (:func:`ridelab.periodic_response`).
    out : Path
        The folder (created).

    Returns
    -------
    dict
        ``{"summary", "poincare", "timeseries", "harmonics", "figure"}`` to each path.
    """
    import pandas as pd

    paths = _folder(out, summary="summary.json", poincare="poincare.csv",
                    timeseries="timeseries.csv", harmonics="harmonics.csv",
                    figure="periodic.png")  # fmt: skip
    _write_json(pr.summary(), paths["summary"])
    cols = [f"{n} [{u}]" for n, u in zip(pr.state_names, pr.state_units, strict=True)]
    save_csv(pd.DataFrame(pr.poincare, columns=cols).rename_axis("period"), paths["poincare"])
    save_csv(pr.to_dataframe(), paths["timeseries"], index=False)
    h = {"f [Hz]": pr.harmonic_frequencies_hz}
    h.update({f"{q} [{pr.units[q]}]": pr.harmonics[q] for q in pr.quantities})
    save_csv(pd.DataFrame(h), paths["harmonics"], index=False)
    save_figure(pr.plot(pr.state_names[: max(1, len(pr.state_names) // 2)][:2]), paths["figure"])
    return paths


def write_sweep(sw, out: Path) -> dict[str, Path]:
    """``sweep.nc`` (the labelled Dataset), ``sweep.csv``, ``bifurcation.png``,
    ``amplitude.png`` and ``summary.json`` of a :class:`~ridelab.results.periodic.SweepResult`
    (each atomic).

    Parameters
    ----------
    sw : SweepResult
        The sweep (:func:`ridelab.sweep_response`).
    out : Path
        The folder (created).

    Returns
    -------
    dict
        ``{"netcdf", "csv", "bifurcation", "amplitude", "summary"}`` to each path.
    """
    paths = _folder(out, netcdf="sweep.nc", csv="sweep.csv", bifurcation="bifurcation.png",
                    amplitude="amplitude.png", summary="summary.json")  # fmt: skip
    with atomic_path(paths["netcdf"]) as tmp:
        sw.to_xarray().to_netcdf(tmp, engine="scipy")
    save_csv(sw.to_dataframe(), paths["csv"], index=False)
    n_dof = len(sw.state_names) // 2 if len(sw.state_names) >= 2 else 1
    dofs = list(sw.state_names[: min(n_dof, 2)])
    save_figure(sw.plot(dofs, kind="bifurcation"), paths["bifurcation"])
    save_figure(sw.plot(dofs, kind="amplitude"), paths["amplitude"])
    _write_json(sw.summary(), paths["summary"])
    return paths


def sweep_overlay(model, parameter: str, values, *, amplitude, speed: float,
                  frequency_hz: float | None = None):  # fmt: skip
    """The forward and backward time-domain sweep (:func:`ridelab.sweep_response`) drawn
    over a harmonic-balance branch, and a note saying what it is.

    Parameters
    ----------
    model : VehicleModel
        The model.
    parameter : str
        The branch's parameter.
    values : array_like
        The sweep's values, the parameter's unit.
    amplitude : float or None
        Road amplitude, m (None where it is the parameter).
    speed : float
        Vehicle speed, m/s.
    frequency_hz : float, optional
        The forcing frequency, Hz, where it is not the parameter.
    """
    import ridelab as rl

    sweep = rl.sweep_response(model, parameter, values, amplitude=amplitude,
                              frequency_hz=frequency_hz, speed=speed, direction="both")
    return sweep, "forward and backward sweep_response"


def write_branch(br, out: Path, *, overlay=None, note: str = "no sweep requested",
                 outputs: list[str] | None = None) -> dict:  # fmt: skip
    """``branch.csv``, ``branch.nc``, ``bifurcations.csv`` and ``branch.png`` (the sweep
    ``overlay`` drawn over it) of a continuation :class:`~ridelab.results.orbit.Branch`
    (each atomic); returns its summary with ``"overlay"`` (``note``) and ``"files"``.

    Parameters
    ----------
    br : Branch
        The branch (:func:`ridelab.continuation`).
    out : Path
        The folder (created).
    overlay : SweepResult, optional
        A time-domain sweep drawn over the branch.
    note : str
        What the overlay is (or why there is none).
    outputs : list of str, optional
        The first one is plotted below the first state.
    """
    import pandas as pd

    _folder(out)
    save_csv(br.to_dataframe(), out / "branch.csv")
    with atomic_path(out / "branch.nc") as tmp:
        br.to_xarray().to_netcdf(tmp)
    rows = [{"kind": b.kind, f"value [{br.parameter_unit}]": b.value,
             "critical_real": b.critical.real, "critical_imag": b.critical.imag,
             "located_by": b.located_by, "converged": b.converged}
            for b in br.bifurcations]  # fmt: skip
    save_csv(pd.DataFrame(rows), out / "bifurcations.csv", index=False)
    names = [br.state_names[0]] + ([outputs[0]] if outputs else [])
    save_figure(br.plot(names, overlay=overlay), out / "branch.png")
    summary = br.summary()
    summary["overlay"] = note
    summary["files"] = ["branch.csv", "branch.nc", "branch.png", "bifurcations.csv"]
    return summary


def check_periodic_cost(model, speed: float, opt) -> None:
    """Refuse (outside ``--force`` / ``force = true``) a periodic response whose record
    exceeds the memory limit: the states and every output over ``record_periods ×
    samples_per_period`` samples (:func:`ridelab.guards.periodic_bytes`).

    Parameters
    ----------
    model : VehicleModel
        The model.
    speed : float
        Vehicle speed, m/s.
    opt : PeriodicOptions
        The numerical settings.
    """
    import ridelab as rl

    system = rl.assemble(model, speed=speed)
    n_q = len(system.model.outputs) + system.n_x
    check_cost(f"periodic_response: {opt.record_periods} recorded periods of "
               f"{opt.recorded_per_period} samples",
               periodic_bytes(opt.record_periods, opt.recorded_per_period, n_q, system.n_x),
               detail="fewer --record periods or --steps")  # fmt: skip


# --- headline scalars ----------------------------------------------------------------------
def _row(metric: str, quantity: str, value: float, unit: str) -> dict:
    return {"metric": metric, "quantity": quantity, "value": float(value), "unit": unit}


def _peaks(outputs, units, curves: Callable[[str], Iterator[tuple[np.ndarray, np.ndarray]]],
           parameter_unit: str) -> Iterator[dict]:  # fmt: skip
    """The largest equivalent RMS of each output over ``curves(q)`` (values, RMS pairs) and
    the parameter value where it is."""
    for q in outputs:
        best, at = -np.inf, np.nan
        for values, rms in curves(q):
            finite = np.isfinite(rms)
            if finite.any():
                k = int(np.argmax(np.where(finite, rms, -np.inf)))
                if rms[k] > best:
                    best, at = float(rms[k]), float(values[k])
        if np.isfinite(best):
            yield _row("peak_equivalent_rms", q, best, units[q])
            yield _row("peak_at", q, at, parameter_unit)


def _periodic_headline(pr) -> list[dict]:
    rows = [_row("lle", "", pr.lle, "1/s"), _row("period", "", pr.period, "1")]
    for q in pr.outputs:
        rows.append(_row("equivalent_rms", q, pr.equivalent_rms[q], pr.units[q]))
        rows.append(_row("amplitude", q, (pr.max[q] - pr.min[q]) / 2, pr.units[q]))
    return [r for r in rows if math.isfinite(r["value"])]


def _sweep_headline(sw) -> list[dict]:
    def curves(q):
        for b in sw.branches:
            yield b.values, np.asarray(b.equivalent_rms[q], dtype=float)

    rows = list(_peaks(sw.outputs, sw.units, curves, sw.parameter_unit))
    rows += [_row("jumps", q, sum(j.quantity == q for j in sw.jumps), "1") for q in sw.outputs]
    rows.append(_row("hysteresis_intervals", "", len(sw.hysteresis), "1"))
    return rows


def _branch_headline(br) -> list[dict]:
    ok = np.asarray(br.converged, dtype=bool)

    def curves(q):
        yield np.asarray(br.values)[ok], np.asarray(br.equivalent_rms[q], dtype=float)[ok]

    rows = list(_peaks(br.outputs, br.units, curves, br.parameter_unit))
    rows.append(_row("folds", "", len(br.folds()), "1"))
    rows.append(_row("bifurcations", "", len(br.bifurcations), "1"))
    stable = np.asarray(br.stable, dtype=bool)
    rows.append(_row("stable_fraction", "", stable.mean() if stable.size else 0.0, "1"))
    return rows


# --- the tasks -----------------------------------------------------------------------------
def _periodic(sc, model, speed: float, out: Path) -> dict:
    import ridelab as rl
    from ridelab.options import PeriodicOptions, options_of

    spec = sc.periodic
    check_periodic_cost(model, speed, options_of(PeriodicOptions, spec.options()))
    pr = rl.periodic_response(model, spec.frequency, spec.amplitude, speed=speed,
                              initial_state=spec.initial, outputs=spec.outputs,
                              options=spec.options())  # fmt: skip
    paths = write_periodic(pr, out)
    return {**jsonable(pr.summary()), "files": [p.name for p in paths.values()],
            "headline": _periodic_headline(pr)}  # fmt: skip


def _frequency_sweep(sc, model, speed: float, out: Path) -> dict:
    import ridelab as rl
    from ridelab.guards import forced

    spec = sc.frequency_sweep
    sw = rl.sweep_response(model, spec.parameter, spec.values(), amplitude=spec.amplitude,
                           frequency_hz=spec.frequency, direction=spec.direction,
                           initial_state=spec.initial, speed=speed, outputs=spec.outputs,
                           options=spec.options(), jump_threshold=spec.jump_threshold,
                           hysteresis_tol=spec.hysteresis_tol,
                           force=spec.force or forced())  # fmt: skip
    paths = write_sweep(sw, out)
    return {**jsonable(sw.summary()), "files": [p.name for p in paths.values()],
            "headline": _sweep_headline(sw)}  # fmt: skip


def _hbm(sc, model, speed: float, out: Path) -> dict:
    import ridelab as rl

    spec = sc.hbm
    amplitude = None if spec.parameter == "excitation.amplitude" else spec.amplitude
    br = rl.continuation(model, spec.parameter, spec.start, spec.stop, amplitude=amplitude,
                         frequency_hz=spec.frequency, harmonics=spec.harmonics,
                         method=spec.solver, speed=speed, outputs=spec.outputs)  # fmt: skip
    overlay, note = None, "no sweep requested"
    if spec.sweep_points > 0:
        values = np.linspace(min(spec.start, spec.stop), max(spec.start, spec.stop),
                             spec.sweep_points)  # fmt: skip
        overlay, note = sweep_overlay(model, spec.parameter, values, amplitude=amplitude,
                                      speed=speed, frequency_hz=spec.frequency)  # fmt: skip
    summary = write_branch(br, out, overlay=overlay, note=note, outputs=spec.outputs)
    _write_json(summary, out / "summary.json")
    summary["files"] = [*summary["files"], "summary.json"]
    return {**jsonable(summary), "headline": _branch_headline(br)}


#: the task of each periodic table (:data:`ridelab.io.scenario_periodic.PERIODIC_TABLES`)
PERIODIC_TASKS: dict[str, Callable[[Any, Any, float, Path], dict]] = {
    "periodic": _periodic,
    "frequency_sweep": _frequency_sweep,
    "hbm": _hbm,
}


# --- the checks at each speed and sweep point ----------------------------------------------
def _periodic_start(spec, model, speed: float, system) -> None:
    from ridelab.nonlinear.periodic import prepare
    from ridelab.options import PeriodicOptions, options_of

    opt = options_of(PeriodicOptions, spec.options())
    prepare(model, spec.frequency, spec.amplitude, speed=speed, initial_state=spec.initial,
            outputs=spec.outputs, options=opt, system=system)  # fmt: skip
    check_periodic_cost(model, speed, opt)


def _sweep_start(spec, model, speed: float, system) -> None:
    from ridelab.nonlinear.periodic import check_steps
    from ridelab.nonlinear.sweep import _check_sweep_cost, settings_of
    from ridelab.options import PeriodicOptions, options_of

    opt = options_of(PeriodicOptions, spec.options())
    setting = settings_of(model, spec.parameter, spec.values(), amplitude=spec.amplitude,
                          frequency_hz=spec.frequency, excitation=None, phase=0.0,
                          speed=speed)  # fmt: skip
    sys0, _, _ = setting.at(0)
    names = sys0.outputs(spec.outputs)
    sys0.initial_state(spec.initial)
    runs = 2 if spec.direction == "both" else 1
    _check_sweep_cost(setting.values.size, runs, opt, sys0.n_x, len(names) + sys0.n_x,
                      spec.force)  # fmt: skip
    if spec.parameter == "excitation.frequency_hz":  # the highest frequency needs most steps
        check_steps(system, float(np.max(setting.values)), opt.steps_per_period)
    else:
        for i in range(setting.values.size):
            system_i, _, f_i = setting.at(i)
            check_steps(system_i, f_i, opt.steps_per_period)


def _hbm_start(spec, model, speed: float, system) -> None:
    if spec.solver == "harmonic-balance":
        from ridelab.nonlinear.hb_options import HBOptions
        from ridelab.options import options_of

        options_of(HBOptions, None).check_cost(system.n_x, spec.harmonics, what="hbm")
    system.outputs(spec.outputs)


_STARTS = {"periodic": _periodic_start, "frequency_sweep": _sweep_start, "hbm": _hbm_start}


def start_problems(sc, model, speed: float, system) -> Iterator[str]:
    """What each periodic task of ``sc`` would meet when it starts at this speed (and sweep
    point): the forcing and the initial state, RK4 stable at every frequency
    (``steps_per_period``), and the cost guards of the CLI commands (lifted by the table's
    ``force = true``); one ``"<table>: <message>"`` line each.

    Parameters
    ----------
    sc : Scenario
        The validated scenario.
    model : VehicleModel
        The vehicle at this sweep point.
    speed : float
        Vehicle speed, m/s.
    system : AssembledSystem
        ``model`` assembled at ``speed``.
    """
    from ridelab.guards import allow_costly

    for table, start in _STARTS.items():
        spec = getattr(sc, table, None)
        if spec is None:
            continue
        try:
            with allow_costly(bool(spec.force)):
                start(spec, model, speed, system)
        except _task_errors() as exc:
            yield f"{table}: {' '.join(str(exc).split())}"
