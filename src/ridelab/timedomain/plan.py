"""The plan of a :func:`ridelab.monte_carlo` run: every argument checked, every size derived,
the cost estimated — before any realization is integrated."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ridelab import validation as V
from ridelab.errors import CostError, ParameterError, ParameterTypeError, RoadError, parameter_error
from ridelab.guards import allowed_cost_note, forced, memory_limit, monte_carlo_bytes
from ridelab.integrators.excitation import check_time_grid
from ridelab.integrators.strategies import RK4, Integrator, as_integrator
from ridelab.model.system import AssembledSystem, assemble

__all__ = ["EnsemblePlan", "make_plan", "transient_time", "MAX_PROFILE_SAMPLES",
           "MAX_STATE_STEPS", "MAX_CHUNK_BYTES", "DEFAULT_CHUNK"]  # fmt: skip

#: the largest work a call does without ``force=True``: profile samples per realization,
#: state-steps in all, bytes of one chunk's arrays
MAX_PROFILE_SAMPLES = 20_000_000
MAX_STATE_STEPS = 5e10
MAX_CHUNK_BYTES = 4 * 2**30
#: realizations of one chunk (one thread's unit of work) when ``chunk`` is not given
DEFAULT_CHUNK = 4


def transient_time(model, *, speed: float, duration: float) -> float:
    """The default transient discarded by :func:`monte_carlo`, s.

    ``5/σ_min`` — five time constants of the slowest decaying mode of the model linearized
    about its static equilibrium (``σ_min`` the smallest ``−Re λ > 0``; eigenvalues within
    ``1e-9·|λ|max`` of zero, the eliminated integrators, are ignored) — so the start transient
    has decayed to ``e⁻⁵ < 1 %`` in amplitude; capped at half the duration.

    Parameters
    ----------
    model : VehicleModel or AssembledSystem
        The model (assembled at ``speed``), or an assembled system (used as it is).
    speed : float
        Vehicle speed, m/s (ignored for an assembled system).
    duration : float
        Simulated duration, s (the transient is at most half of it).
    """
    system = model if isinstance(model, AssembledSystem) else assemble(model, speed=speed)
    A, _ = system.linear().state_space()
    lam = np.linalg.eigvals(A) if A.size else np.zeros(0)
    if lam.size == 0:
        return 0.0
    big = float(np.max(np.abs(lam)))
    sig = -lam.real[-lam.real > 1e-9 * max(big, 1.0)]
    if sig.size == 0:
        return 0.5 * duration
    return float(min(5.0 / sig.min(), 0.5 * duration))


@dataclass(frozen=True)
class EnsemblePlan:
    """What a Monte Carlo run will do (sizes in samples; times in s).

    ``compiled`` says whether the realizations run in lock-step in the compiled parallel
    RK4 ensemble (the integrator is RK4 with its step equal to ``dt``); otherwise they run one
    by one through ``integrator.run``. ``source`` gives each realization's profile
    (:mod:`ridelab.timedomain.sources`).
    """

    system: AssembledSystem
    road: object
    source: object
    integrator: Integrator
    compiled: bool
    n: int
    children: list
    outputs: list
    psd_names: list
    psd_idx: np.ndarray
    units: dict
    acc: list
    sos: np.ndarray
    duration: float
    dt: float
    n_steps: int
    keep_from: int
    n_keep: int
    nper: int
    speed: float
    seed: object
    confidence: float
    limit: float
    raise_on_failure: bool
    chunk: int


def _psd_names(system, outputs, psd_outputs) -> list:
    if psd_outputs is None:
        return list(outputs)
    empty = not isinstance(psd_outputs, str) and len(psd_outputs) == 0
    asked = () if empty else system.outputs(psd_outputs)
    missing = [o for o in asked if o not in outputs]
    if missing:
        raise parameter_error("psd_outputs", list(psd_outputs),
                              f"{', '.join(missing)} not among the outputs")  # fmt: skip
    return [o for o in outputs if o in asked]


def _records(duration, dt, n_steps, discard, segment, system, speed) -> tuple[int, int, int]:
    """``(keep_from, n_keep, nper)``: the first kept step, the kept samples, the Welch
    segment."""
    if discard is None:
        discard = transient_time(system, speed=speed, duration=duration)
    V.real("discard", discard, "s", "nonnegative")
    if discard >= duration:
        raise parameter_error("discard", discard, f"must be in [0, {duration!r}) s")
    keep_from = int(math.ceil(discard / dt - 1e-9))
    n_keep = n_steps + 1 - keep_from
    if n_keep < 16:
        raise parameter_error("discard", discard, "leaves fewer than 16 samples; run longer")
    if segment is None:
        return keep_from, n_keep, min(int(round(10.0 / dt)), n_keep // 2)
    nper = int(round(V.real("segment", segment, "s", "positive") / dt))
    if not 8 <= nper <= n_keep:
        raise parameter_error(
            "segment", segment, f"must span 8 samples to the kept record ({n_keep * dt} s)"
        )
    return keep_from, n_keep, nper


def make_plan(model, road, *, speed, n, duration, dt, seed, outputs, psd_outputs, discard, dx,
              segment, confidence, chunk, coherence, integrator, profiles, fade,
              divergence_limit, raise_on_failure, force, threads: int) -> EnsemblePlan:  # fmt: skip
    """Check the arguments of :func:`ridelab.monte_carlo` and derive its plan."""
    from scipy import fft

    from ridelab.comfort import weighting
    from ridelab.road import SpectralRoad
    from ridelab.timedomain.sources import Given, Synthesized, profile_source

    if profiles is None and not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {V.short(road)!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608('C'), two_slope, tabulated), or profiles= (a callable of the "
            "seed or a sequence of profiles); for one profile use rl.simulate"
        )
    if profiles is not None and road is not None and not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {V.short(road)!r} ({type(road).__name__}): expected None or the spectral "
            "road the profiles realize (it sets the PSD figure's band)"
        )
    if fade is not None:
        fade = V.real("fade", fade, "m", "positive")
    integrator = as_integrator(integrator)
    source: Given | Synthesized | None = None
    if profiles is not None:
        source, n = profile_source(profiles, None if n is None else V.integer("n", n, 2), fade)
    n = V.integer("n", n, 2)
    duration, dt, n_steps = check_time_grid(duration, dt)
    speed = V.real("speed", speed, "m/s: a road ensemble needs motion", "positive")
    V.real("confidence", confidence, "", "open_unit_interval")
    V.real("divergence_limit", divergence_limit, "", "positive")
    seq = V.seed_sequence("seed", seed)
    system = assemble(model, speed=speed)
    integrator.check_step(system, dt)
    outputs = list(system.outputs(outputs))
    psd_names = _psd_names(system, outputs, psd_outputs)
    om = system.output_map(outputs)
    units = dict(om.units)
    keep_from, n_keep, nper = _records(duration, dt, n_steps, discard, segment, system, speed)
    chunk = V.integer("chunk", chunk, 1) if chunk is not None else DEFAULT_CHUNK
    n_samples = 0
    if profiles is None:
        n_lo, n_hi = float(road.n_min), float(road.n_max)
        if not (n_lo > 0.0 and np.isfinite(n_hi) and n_hi > n_lo):
            raise RoadError(
                f"road = {road!r}: its band [n_min, n_max] = [{n_lo:g}, {n_hi:g}] cycles/m is "
                "not finite, so no profile can be synthesized from it (a profile is "
                "1/n_min long at spacing 1/(2·n_max)); give a band-limited road "
                "(rl.road.iso8608(..., n_min=, n_max=)) or profiles="
            )
        dx_max = 1.0 / (2.0 * road.n_max)
        dx = min(0.5 * speed * dt, dx_max) if dx is None else V.real("dx", dx, "m", "positive")
        start = float(np.max(system.offsets, initial=0.0))
        length = max(start + speed * duration + 2 * dx, 1.0 / road.n_min)
        n_samples = math.ceil(length / dx)
        if n_samples <= MAX_PROFILE_SAMPLES or force:  # a refused size is not rounded
            n_samples = fft.next_fast_len(int(n_samples), real=True)  # FFT-friendly size
        source = Synthesized(road, float(dx), int(n_samples),
                             two_tracks=bool(np.any(system.tracks != 0)), coherence=coherence,
                             fade=fade)  # fmt: skip
    elif dx is not None or coherence is not None:
        raise ParameterError("dx, coherence: they shape the synthesized profiles; with "
                             "profiles= the profiles are given (drop them)")  # fmt: skip
    _check_cost(n, n_steps, n_samples, len(outputs), n_keep, min(chunk, n) * threads, system,
                force, dx=dx or 0.0)  # fmt: skip
    acc = [i for i, o in enumerate(outputs)
           if om.kinds[o] == "acceleration" and units[o] == "m/s^2"]  # fmt: skip
    compiled = isinstance(integrator, RK4) and integrator.step(dt) == dt
    return EnsemblePlan(
        system=system, road=road, source=source, integrator=integrator, compiled=compiled,
        n=n, children=seq.spawn(n), outputs=outputs, psd_names=psd_names,
        psd_idx=np.array([outputs.index(o) for o in psd_names], dtype=np.int64), units=units,
        acc=acc, sos=weighting("Wk").digital(1.0 / dt), duration=duration, dt=dt,
        n_steps=n_steps, keep_from=keep_from, n_keep=n_keep, nper=nper, speed=speed,
        seed=seed, confidence=float(confidence), limit=float(divergence_limit),
        raise_on_failure=raise_on_failure, chunk=chunk,
    )  # fmt: skip


def _check_cost(n, n_steps, n_samples, n_out, n_keep, chunk, system, force, *, dx) -> None:
    """Refuse (unless ``force``) a request that would take hours or exhaust memory, with the
    estimate in the message: the memory counts every array that scales with ``n`` (seed
    sequences, per-realization statistics and the result's samples,
    :func:`ridelab.guards.monte_carlo_bytes`) besides the chunks in flight."""
    if force or forced():
        return
    work = float(n) * n_steps * system.n_x
    chunk_bytes = 8.0 * min(chunk, n) * (n_samples * (2 + 2) + n_out * n_keep)
    total = monte_carlo_bytes(n, n_out, chunk_bytes)
    limit = memory_limit()
    problems = []
    if n_samples > MAX_PROFILE_SAMPLES:
        problems.append(
            f"each realization needs a profile of {n_samples:.3g} samples (> "
            f"{MAX_PROFILE_SAMPLES:.0e}; {n_samples * dx:.3g} m at dx = {dx:.3g} m): a very low "
            "speed needs a fine dx, a very high one a long road — check the speed, or pass a "
            "coarser dx or a shorter duration"
        )
    if work > MAX_STATE_STEPS:
        problems.append(
            f"{n} realizations × {n_steps} steps × {system.n_x} states = {work:.3g} state-steps "
            f"(> {MAX_STATE_STEPS:.0e}, hours of computing): fewer realizations or a shorter run"
        )
    if chunk_bytes > MAX_CHUNK_BYTES:
        problems.append(
            f"one chunk of {min(chunk, n)} realizations needs {chunk_bytes / 2**30:.3g} GiB: "
            "pass a smaller chunk"
        )
    if total > limit:
        problems.append(
            f"{n} realizations need about {total / 2**30:.3g} GiB in all (their seeds and "
            f"statistics {(total - chunk_bytes) / 2**30:.3g} GiB, the chunks in flight "
            f"{chunk_bytes / 2**30:.3g} GiB; limit {limit / 2**30:.3g} GiB: "
            "RIDELAB_MEMORY_LIMIT): fewer realizations"
        )
    if problems:
        raise CostError(
            "monte_carlo: refused, the request is too large — " + "; ".join(problems)
            + "; " + allowed_cost_note()
        )
