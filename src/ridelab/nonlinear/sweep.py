"""Sweeps of the periodic steady state with the state carried: :func:`sweep_response`.

Each value starts from the final state of the previous one (a brute-force numerical
continuation that follows one stable branch until it ends, then jumps); forward runs the values
in the order given, backward in reverse, both at the same time on two threads (the compiled
kernels release the GIL). A value whose motion diverges is a regime, not a crash: it is
recorded as ``"diverged"`` (NaN fields) and the next value restarts from its static
equilibrium, which the branch's ``restarted`` and ``failures`` say.
"""

from __future__ import annotations

import functools
import queue
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import ParameterError, ParameterTypeError, UnknownParameterError
from ridelab.guards import check_cost, periodic_bytes, sweep_bytes
from ridelab.model.params import parameter_fields
from ridelab.model.system import assemble, check_model
from ridelab.model.vehicle import VehicleModel
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad, excitation_of, period_samples
from ridelab.nonlinear.periodic import Problem, check_steps, steady_state
from ridelab.options import PeriodicOptions, moved_keywords, options_of
from ridelab.progress import Progress, Reporter, reporter
from ridelab.results.periodic import Jump, SweepBranch, SweepResult
from ridelab.results.quasi_periodic import second_frequency

__all__ = ["sweep_response", "Setting", "settings_of", "run_branch", "find_jumps",
           "find_hysteresis", "EXCITATION_PARAMETERS"]  # fmt: skip

#: the excitation parameters a sweep can vary (besides any model parameter path)
EXCITATION_PARAMETERS = ("excitation.frequency_hz", "excitation.amplitude", "excitation.phase")

DIRECTIONS = ("forward", "backward", "both")


@dataclass(frozen=True)
class Setting:
    """How to build the model, excitation and frequency of each value of a sweep."""

    model: VehicleModel
    parameter: str
    unit: str
    values: np.ndarray
    excitation: HarmonicRoad | HarmonicForce
    frequency_hz: float | None
    speed: float

    def at(self, i: int):
        """``(system, excitation, frequency)`` of value ``i``."""
        v = float(self.values[i])
        exc, f, model = self.excitation, self.frequency_hz, self.model
        if self.parameter == "excitation.frequency_hz":
            f = v
        elif self.parameter == "excitation.amplitude":
            exc = (HarmonicRoad(v, exc.phase) if isinstance(exc, HarmonicRoad)
                   else HarmonicForce(exc.port, v, exc.phase))  # fmt: skip
        elif self.parameter == "excitation.phase":
            exc = (HarmonicRoad(exc.amplitude, v) if isinstance(exc, HarmonicRoad)
                   else HarmonicForce(exc.port, exc.amplitude_n, v))  # fmt: skip
        else:
            model = model.replace({self.parameter: v})
        return assemble(model, speed=self.speed, require_stable=False), exc, f


def _model_parameter_unit(model, path: str) -> str:
    model.get(path)  # UnknownParameterError naming the known parameters
    owner, pname = path.split(".", 1)
    parts = {p.name: p for p in (*model.bodies, *model.elements)}
    fields = parameter_fields(parts[owner])
    return fields[pname].metadata["unit"] if pname in fields else "-"


def settings_of(model, parameter, values, *, amplitude, frequency_hz, excitation, phase,
                speed) -> Setting:  # fmt: skip
    """Validate a sweep's parameter, values and fixed excitation (every value checked)."""
    check_model(model)
    speed = V.real("speed", speed, "m/s", "nonnegative")
    if not isinstance(parameter, str):
        raise ParameterTypeError(
            f"parameter = {V.short(parameter)!r} ({type(parameter).__name__}): expected a "
            f"parameter path: {', '.join(EXCITATION_PARAMETERS)} or 'element.parameter'"
        )
    vals = V.real_array("values", values, ndim=1)
    if vals.size == 0:
        raise ParameterError("values = []: give at least one parameter value")
    if excitation is not None and amplitude is not None:
        raise ParameterError(
            f"amplitude = {amplitude!r} and excitation = {excitation!r}: give one of them"
        )
    if parameter == "excitation.amplitude":
        if amplitude is not None:
            raise ParameterError(
                f"amplitude = {amplitude!r}: the amplitude is the swept parameter; leave it None"
            )
        exc = excitation_of(excitation, 0.0)
        unit = "N" if isinstance(exc, HarmonicForce) else "m"
        for i, v in enumerate(vals):
            V.real(f"values[{i}]", float(v), unit, "nonnegative")
    else:
        if excitation is None and amplitude is not None:
            amplitude = V.real("amplitude", amplitude, "m", "nonnegative")
        exc = excitation_of(excitation, amplitude)
    if excitation is None:
        assert isinstance(exc, HarmonicRoad)  # excitation_of(None, amplitude) is a road
        exc = HarmonicRoad(exc.amplitude, V.real("phase", phase, "rad"))
    elif phase != 0.0:
        raise ParameterError(f"phase = {phase!r} with excitation given: put it in the excitation")
    if parameter == "excitation.frequency_hz":
        if frequency_hz is not None:
            raise ParameterError(
                f"frequency_hz = {frequency_hz!r}: the frequency is the swept parameter; leave "
                "it None"
            )
        unit = "Hz"
        for i, v in enumerate(vals):
            V.real(f"values[{i}]", float(v), "Hz", "positive")
        f = None
    else:
        if frequency_hz is None:
            raise ParameterTypeError(
                f"frequency_hz = None: give the forcing frequency (Hz) of a {parameter!r} sweep"
            )
        f = V.real("frequency_hz", frequency_hz, "Hz", "positive")
        if parameter == "excitation.phase":
            unit = "rad"
        elif parameter.startswith("excitation.") and parameter != "excitation.amplitude":
            raise UnknownParameterError(
                f"parameter {parameter!r}: the excitation parameters are "
                f"{', '.join(EXCITATION_PARAMETERS)}"
            )
        elif parameter != "excitation.amplitude":
            unit = _model_parameter_unit(model, parameter)
            for v in vals:
                model.replace({parameter: float(v)})  # validated: names the path and rule
    return Setting(model, parameter, unit, vals, exc, f, speed)


@dataclass
class _Rows:
    """Per-value fields of a branch, filled in sweep order."""

    n: int
    n_rec: int
    n_x: int
    n_q: int
    n_h: int

    def __post_init__(self) -> None:
        n = self.n
        self.regime = ["diverged"] * n
        self.period = np.zeros(n, np.int64)
        self.poincare = np.full((n, self.n_rec, self.n_x), np.nan)
        self.lle = np.full(n, np.nan)
        self.lle_ci = np.full((n, 2), np.nan)
        self.hf = np.full((n, self.n_h + 1), np.nan)
        self.harm = np.full((self.n_q, n, self.n_h + 1), np.nan)
        self.stats = np.full((4, self.n_q, n), np.nan)
        self.final = np.full((n, self.n_x), np.nan)
        self.restarted = np.zeros(n, bool)
        self.notes = [""] * n
        self.line_fraction = np.full(n, np.nan)
        self.second_frequency: list[float | None] = [None] * n
        self.failures: list[str] = []


def run_branch(setting: Setting, order: Sequence[int], initial_state, opt: PeriodicOptions,
               outputs, *, tick: Callable[[int], None] | None = None) -> _Rows:  # fmt: skip
    """Run the values in ``order``, each from the previous final state; ``tick(i)`` after
    value ``i``."""
    sys0, _, _ = setting.at(order[0])
    names = sys0.outputs(outputs)
    x = sys0.initial_state(initial_state)
    nq = len(names) + sys0.n_x
    rows = _Rows(len(setting.values), opt.record_periods, sys0.n_x, nq, opt.n_harmonics)
    restart = False
    for i in order:
        system, exc, f = setting.at(i)
        if x is None:
            x = system.x_static.copy()
        samples = period_samples(system, exc, f, opt.steps_per_period)
        prob = Problem(system, exc, f, np.asarray(x, float), opt, names, samples)
        ss = steady_state(prob)
        rows.restarted[i] = restart
        if ss.ok:
            rows.regime[i] = ss.regime
            rows.period[i] = ss.period
            rows.poincare[i] = ss.sections
            rows.lle[i] = ss.lle
            rows.lle_ci[i] = ss.lle_ci
            rows.hf[i] = f / max(ss.period, 1) * np.arange(opt.n_harmonics + 1)
            rows.harm[:, i] = ss.harmonics
            rows.stats[:, :, i] = (ss.equivalent_rms, ss.mean, ss.minimum, ss.maximum)
            rows.final[i] = ss.x_last
            rows.notes[i] = "; ".join(ss.notes)
            rows.line_fraction[i] = ss.line_fraction
            rows.second_frequency[i] = _second_frequency(ss, f, opt)
            x, restart = ss.x_last, False
        else:
            err = prob.failure(ss.status, ss.failed_period, ss.x_last)
            rows.failures.append(
                f"{setting.parameter} = {setting.values[i]:g}: {err}; the next value restarts "
                "from the static equilibrium"
            )
            x, restart = None, True
        if tick is not None:
            tick(i)
    return rows


def _second_frequency(ss, f: float, opt: PeriodicOptions) -> float | None:
    """The second base frequency of a quasi-periodic steady state, Hz, named from its record
    as :attr:`ridelab.results.PeriodicResult.second_frequency_hz` names it; None for every
    other regime (or a record with no line off the harmonics)."""
    if ss.regime != "quasi-periodic" or ss.X.shape[0] < 8:
        return None
    t = np.arange(ss.X.shape[0]) / (f * opt.recorded_per_period)
    f2 = second_frequency(t, ss.X, f)[0]
    return float(f2) if np.isfinite(f2) else None


#: a mean that varies by less than this fraction of the quantity's largest equivalent RMS is
#: not examined for jumps or hysteresis (the mean of a rate is zero up to record noise)
MEAN_SIGNIFICANCE = 0.01


def _significant_mean(mean: np.ndarray, eq_rms: np.ndarray) -> bool:
    rng = float(np.nanmax(mean) - np.nanmin(mean))
    return rng >= MEAN_SIGNIFICANCE * float(np.nanmax(eq_rms))


def find_jumps(direction: str, values: np.ndarray, order: Sequence[int] | np.ndarray, quantities,
               measures: Mapping[str, Mapping[str, np.ndarray]], *,
               threshold: float) -> list[Jump]:  # fmt: skip
    """Jumps of one branch: a step ``Δ`` between values adjacent in sweep order (both
    converged) with ``|Δ| >= threshold·range`` of the measure on the branch and at least three
    times each neighbouring step (a mean only where it varies by at least
    :data:`MEAN_SIGNIFICANCE` of the quantity's largest equivalent RMS)."""
    out: list[Jump] = []
    order = np.asarray(order)
    for m, per_q in measures.items():
        for q in quantities:
            y = np.asarray(per_q[q])[order]
            if np.isfinite(y).sum() < 2:
                continue
            if m == "mean" and not _significant_mean(y, measures["equivalent_rms"][q]):
                continue
            rng = float(np.nanmax(y) - np.nanmin(y))
            if not rng > 1e-12 * max(float(np.nanmax(np.abs(y))), 1e-300):
                continue
            d = np.diff(y)
            ad = np.where(np.isfinite(d), np.abs(d), 0.0)
            for i in np.flatnonzero(np.isfinite(d)):
                left = ad[i - 1] if i > 0 else 0.0
                right = ad[i + 1] if i + 1 < ad.size else 0.0
                if ad[i] >= threshold * rng and ad[i] >= 3.0 * max(left, right):
                    out.append(Jump(direction, q, m, float(values[order[i]]),
                                    float(values[order[i + 1]]), float(y[i]), float(y[i + 1]),
                                    float(ad[i] / rng)))  # fmt: skip
    return out


def find_hysteresis(fw: SweepBranch, bw: SweepBranch, *, tol: float) -> list[tuple[float, float]]:
    """Value intervals (in the order given) where the two branches disagree: one diverged and
    not the other, two periodic orbits of different periods, or an equivalent RMS or a
    (significant) mean apart by more than ``tol`` of its range over both branches. Where both
    motions are non-periodic only the equivalent RMS is compared: the mean of a finite record
    of a torus or a chaotic attractor depends on where on it the record starts."""
    n = fw.values.size
    bad = np.zeros(n, bool)
    div_f, div_b = fw.diverged, bw.diverged
    bad |= div_f != div_b
    both = ~div_f & ~div_b
    bad |= both & (fw.period > 0) & (bw.period > 0) & (fw.period != bw.period)
    some_periodic = both & ((fw.period > 0) | (bw.period > 0))
    for q in fw.quantities:
        eq = np.concatenate([fw.equivalent_rms[q], bw.equivalent_rms[q]])
        if not np.any(np.isfinite(eq)):
            continue
        for m in ("equivalent_rms", "mean"):
            a, b = getattr(fw, m)[q], getattr(bw, m)[q]
            both_ab = np.concatenate([a, b])
            if m == "mean" and not _significant_mean(both_ab, eq):
                continue
            rng = float(np.nanmax(both_ab) - np.nanmin(both_ab))
            if rng > 0:
                where = both if m == "equivalent_rms" else some_periodic
                with np.errstate(invalid="ignore"):
                    bad |= where & (np.abs(a - b) > tol * rng)
    out = []
    i = 0
    while i < n:
        if bad[i]:
            j = i
            while j + 1 < n and bad[j + 1]:
                j += 1
            out.append((float(fw.values[i]), float(fw.values[j])))
            i = j + 1
        else:
            i += 1
    return out


def _branch(direction, setting, order, rows: _Rows, names, state_names, jump_threshold):
    quantities = (*names, *state_names)
    per = {m: dict(zip(quantities, rows.stats[j], strict=True))
           for j, m in enumerate(("equivalent_rms", "mean", "min", "max"))}  # fmt: skip
    jumps = find_jumps(direction, setting.values, order, quantities,
                       {m: per[m] for m in ("equivalent_rms", "mean")},
                       threshold=jump_threshold)  # fmt: skip
    return SweepBranch(
        direction=direction, parameter=setting.parameter, values=setting.values,
        regime=tuple(rows.regime), period=rows.period, poincare=rows.poincare, lle=rows.lle,
        lle_ci=rows.lle_ci, harmonic_frequencies_hz=rows.hf,
        harmonics=dict(zip(quantities, rows.harm, strict=True)),
        equivalent_rms=per["equivalent_rms"], mean=per["mean"], min=per["min"],
        max=per["max"], final_state=rows.final, restarted=rows.restarted,
        failures=tuple(rows.failures), notes=tuple(rows.notes),
        line_fraction=rows.line_fraction, jumps=tuple(jumps), state_names=state_names,
        quantities=quantities, second_frequency_hz=tuple(rows.second_frequency),
    )  # fmt: skip


def _orders(n: int) -> dict[str, list[int]]:
    return {"forward": list(range(n)), "backward": list(range(n))[::-1]}


def _put(events: queue.Queue[tuple[str, int]], direction: str, i: int) -> None:
    events.put((direction, i))


def _run(setting: Setting, run: Sequence[str], initial_state, opt: PeriodicOptions, names,
         workers: int, report: Reporter) -> dict[str, _Rows]:  # fmt: skip
    """The branches of ``run``: side by side on two threads (``workers == 2``, the compiled
    kernels release the GIL) or one after the other; ``report`` after every value, always
    from the calling thread."""
    orders = _orders(setting.values.size)
    done = 0

    def reported(direction: str, i: int) -> None:
        nonlocal done
        done += 1
        report(done, label=f"{direction}: {setting.parameter} = {setting.values[i]:g}")

    if len(run) == 2 and workers == 2:
        events: queue.Queue[tuple[str, int]] = queue.Queue()
        with ThreadPoolExecutor(max_workers=2, thread_name_prefix="ridelab-sweep") as pool:
            futs = {d: pool.submit(run_branch, setting, orders[d], initial_state, opt, names,
                                   tick=functools.partial(_put, events, d))
                    for d in run}  # fmt: skip
            while not all(f.done() for f in futs.values()) or not events.empty():
                try:
                    d, i = events.get(timeout=0.05)
                except queue.Empty:
                    continue
                reported(d, i)
            return {d: fut.result() for d, fut in futs.items()}
    return {d: run_branch(setting, orders[d], initial_state, opt, names,
                          tick=functools.partial(reported, d)) for d in run}  # fmt: skip


def _result(setting: Setting, sys0, exc0, rows: dict[str, _Rows], names,
            opt: PeriodicOptions, *, jump_threshold: float,
            hysteresis_tol: float) -> SweepResult:  # fmt: skip
    """The :class:`SweepResult` of the branches' rows (``sys0``, ``exc0``: the system and the
    excitation at the first value): jumps, hysteresis, units, settings."""
    orders = _orders(setting.values.size)
    branches = {d: _branch(d, setting, orders[d], r, names, sys0.state_names, jump_threshold)
                for d, r in rows.items()}  # fmt: skip
    fw, bw = branches.get("forward"), branches.get("backward")
    hyst = find_hysteresis(fw, bw, tol=hysteresis_tol) if fw is not None and bw is not None else []
    jumps = tuple(j for b in (fw, bw) if b is not None for j in b.jumps)
    om = sys0.output_map(names)
    units = {**dict(om.units), **dict(zip(sys0.state_names, sys0.state_units, strict=True))}
    fixed = {}
    if setting.frequency_hz is not None:
        fixed["frequency_hz"] = setting.frequency_hz
    if setting.parameter != "excitation.amplitude":
        key = "amplitude_m" if isinstance(exc0, HarmonicRoad) else "amplitude_n"
        fixed[key] = exc0.amplitude if isinstance(exc0, HarmonicRoad) else exc0.amplitude_n
    return SweepResult(
        parameter=setting.parameter, parameter_unit=setting.unit, values=setting.values,
        forward=fw, backward=bw, jumps=jumps, hysteresis=tuple(hyst), outputs=names,
        state_names=sys0.state_names, units=units, model_name=sys0.model.name,
        speed=sys0.speed, excitation=exc0.describe(), fixed=fixed,
        options={"transient_periods": opt.transient_periods,
                 "record_periods": opt.record_periods,
                 "steps_per_period": opt.steps_per_period,
                 "samples_per_period": opt.recorded_per_period, "lyapunov": opt.lyapunov,
                 "jump_threshold": jump_threshold, "hysteresis_tol": hysteresis_tol},
    )  # fmt: skip


def _check_sweep_cost(n: int, directions: int, opt: PeriodicOptions, n_x: int, n_q: int,
                      force: bool) -> None:  # fmt: skip
    """Refuse (unless ``force``) a sweep whose fields and records exceed the memory limit."""
    rows = sweep_bytes(n, opt.record_periods, n_x, n_q, opt.n_harmonics, directions)
    record = directions * periodic_bytes(opt.record_periods, opt.recorded_per_period, n_q, n_x)
    check_cost(f"sweep_response: {n} values × {directions} direction(s), {opt.record_periods} "
               f"recorded periods of {opt.recorded_per_period} samples", rows + record,
               force=force, detail="fewer values, fewer record_periods or samples_per_period")


@moved_keywords(PeriodicOptions)
def sweep_response(
    model,
    parameter: str,
    values,
    *,
    amplitude: float | None = None,
    frequency_hz: float | None = None,
    excitation: HarmonicRoad | HarmonicForce | None = None,
    direction: str = "forward",
    phase: float = 0.0,
    speed: float = 0.0,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    outputs: Sequence[str] | None = None,
    options: PeriodicOptions | Mapping | None = None,
    jump_threshold: float = 0.1,
    hysteresis_tol: float = 0.02,
    workers: int | None = None,
    progress: Progress = None,
    force: bool = False,
) -> SweepResult:
    """Sweep the periodic steady state over one parameter with the state carried from value to
    value, forward, backward or both; jumps and hysteresis detected.

    Parameters
    ----------
    model : VehicleModel
        The model.
    parameter : str
        ``"excitation.frequency_hz"`` (Hz), ``"excitation.amplitude"`` (m of road, or N of a
        :class:`HarmonicForce`), ``"excitation.phase"`` (rad) or any model parameter path
        (``"tyre.c"``, SI units).
    values : array_like, shape (n_v,)
        The parameter values, in forward order (at least one).
    amplitude : float, optional
        Road amplitude, m, when it is not the swept parameter (or give ``excitation``).
    frequency_hz : float, optional
        Forcing frequency, Hz, when it is not the swept parameter.
    excitation : HarmonicRoad or HarmonicForce, optional
        The forcing instead of ``amplitude`` (its amplitude/phase replaced when swept).
    direction : {"forward", "backward", "both"}
        Forward runs ``values`` in order, backward in reverse; ``"both"`` runs the two at the
        same time.
    phase : float
        Road phase at the first wheel, rad (with ``amplitude``).
    speed : float
        Vehicle speed, m/s (>= 0; sets the wheel delays).
    initial_state : mapping or array_like, optional
        As in :func:`~ridelab.periodic_response`: the start of the first value of each branch
        (default its static equilibrium).
    outputs : sequence of str, optional
        Outputs recorded and analysed at every value, as in :func:`~ridelab.periodic_response`.
    options : PeriodicOptions or dict, optional
        The numerical settings of every value (:class:`~ridelab.options.PeriodicOptions`, as
        in :func:`~ridelab.periodic_response`); a dict changes fields of the default.
    jump_threshold : float
        Smallest step of an equivalent RMS or mean, relative to its range on the branch, that
        counts as a jump when it is also three times each neighbouring step, -.
    hysteresis_tol : float
        Relative disagreement (of the range) between the two directions that counts as
        hysteresis, -.
    workers : int, optional
        Threads for ``direction="both"``: 2 (default) runs the branches side by side, 1 one
        after the other. 2-D maps over a process pool or a Dask cluster:
        :func:`ridelab.nonlinear.regime_map`.
    progress : None, bool or callable
        ``True`` a bar or plain lines, a callable one :class:`~ridelab.progress.ProgressEvent`
        per finished value (in the calling thread; :mod:`ridelab.progress`).
    force : bool
        Run even when the estimated memory (the fields of every value and the records of the
        values in flight, :func:`ridelab.guards.sweep_bytes`) exceeds the limit
        (:func:`ridelab.guards.check_cost`).

    Returns
    -------
    SweepResult
        ``.forward`` / ``.backward`` (:class:`~ridelab.results.periodic.SweepBranch` or
        None): ``.values``, ``.regime``, ``.period``, ``.poincare``, ``.lle``, ``.lle_ci``,
        ``.harmonics[q]``, ``.equivalent_rms[q]``, ``.mean[q]``, ``.min[q]``, ``.max[q]``,
        ``.final_state``, ``.restarted``, ``.failures``, ``.jumps``,
        ``.second_frequency_hz`` (Hz at each quasi-periodic value, None elsewhere); ``.jumps``,
        ``.hysteresis``, ``.to_xarray()``, ``.plot(kind="bifurcation"|"amplitude")``.

    Raises
    ------
    ParameterError, ParameterTypeError, UnknownParameterError
        Empty values, a frequency <= 0, an amplitude < 0, an unknown parameter path or state
        name, too few ``steps_per_period`` for RK4 at some value, a keyword that moved into
        ``options``, …

    Examples
    --------
    >>> import numpy as np, ridelab as rl
    >>> qc = rl.preset("bifurcation-quarter-car")
    >>> sw = rl.sweep_response(qc, "excitation.frequency_hz", np.linspace(3.0, 3.4, 5),
    ...                        amplitude=0.2, direction="both",
    ...                        options={"transient_periods": 100, "record_periods": 40})
    >>> sw.forward.regime[-1], len(sw.hysteresis)
    ('period-1', 0)
    """
    opt = options_of(PeriodicOptions, options)
    direction = V.choice("direction", direction, DIRECTIONS)
    jump_threshold = V.real("jump_threshold", jump_threshold, "-", "positive")
    hysteresis_tol = V.real("hysteresis_tol", hysteresis_tol, "-", "positive")
    workers = 2 if workers is None else V.integer("workers", workers, 1, 2)
    setting = settings_of(model, parameter, values, amplitude=amplitude,
                          frequency_hz=frequency_hz, excitation=excitation, phase=phase,
                          speed=speed)  # fmt: skip
    n = setting.values.size
    sys0, exc0, _ = setting.at(0)
    names = sys0.outputs(outputs)
    sys0.initial_state(initial_state)  # unknown state names fail before any work
    run = ["forward", "backward"] if direction == "both" else [direction]
    _check_sweep_cost(n, len(run), opt, sys0.n_x, len(names) + sys0.n_x, force)
    for i in range(n):  # RK4 stable at every value
        system_i, _, f_i = setting.at(i)
        check_steps(system_i, f_i, opt.steps_per_period)
    with reporter(progress, "sweep_response", total=n * len(run), unit="values") as report:
        rows = _run(setting, run, initial_state, opt, names, workers, report)
    return _result(setting, sys0, exc0, rows, names, opt, jump_threshold=jump_threshold,
                   hysteresis_tol=hysteresis_tol)  # fmt: skip
