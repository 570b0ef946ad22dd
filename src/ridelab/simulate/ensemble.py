"""``monte_carlo``: ensembles of seeded road realizations on the compiled parallel RK4."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ridelab.errors import DivergenceError, ParameterTypeError, parameter_error
from ridelab.model.vehicle import VehicleModel
from ridelab.simulate import _kernels as K
from ridelab.simulate._system import build_arrays, check_time_grid, output_map, sample_road
from ridelab.simulate.core import _diverged, _speed, check_dt
from ridelab.simulate.result import MonteCarloResult

__all__ = ["monte_carlo", "transient_time"]


def transient_time(model: VehicleModel, *, speed: float, duration: float) -> float:
    """The default transient discarded by :func:`monte_carlo`, s.

    ``5/σ_min`` — five time constants of the slowest decaying mode of the model linearized
    about its static equilibrium (``σ_min`` the smallest ``−Re λ > 0``; eigenvalues within
    ``1e-9·|λ|max`` of zero, the eliminated integrators, are ignored) — so the start transient
    has decayed to ``e⁻⁵ < 1 %`` in amplitude; capped at half the duration.
    """
    from ridelab.model.assembly import linearize

    A, _ = linearize(model, speed=speed).state_space()
    lam = np.linalg.eigvals(A) if A.size else np.zeros(0)
    if lam.size == 0:
        return 0.0
    big = float(np.max(np.abs(lam)))
    sig = -lam.real[-lam.real > 1e-9 * max(big, 1.0)]
    if sig.size == 0:
        return 0.5 * duration
    return float(min(5.0 / sig.min(), 0.5 * duration))


def _seed_sequence(seed) -> np.random.SeedSequence:
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if seed is None or (isinstance(seed, int | np.integer) and not isinstance(seed, bool)):
        return np.random.SeedSequence(seed)
    raise ParameterTypeError(
        f"seed = {seed!r} ({type(seed).__name__}): expected an int, a numpy SeedSequence or None"
    )


def _count(name: str, value, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise parameter_error(name, value, f"must be an int >= {minimum}")
    return int(value)


def monte_carlo(
    model: VehicleModel,
    road,
    *,
    speed: float,
    n: int,
    duration: float,
    dt: float,
    seed=None,
    outputs: Sequence[str] | None = None,
    discard: float | None = None,
    dx: float | None = None,
    segment: float | None = None,
    confidence: float = 0.99,
    chunk: int | None = None,
    coherence=None,
    divergence_limit: float = 1e3,
    raise_on_failure: bool = True,
    progress: Callable[[int, int], None] | None = None,
) -> MonteCarloResult:
    """Ensemble statistics over ``n`` seeded realizations of a spectral road.

    Parameters
    ----------
    model : VehicleModel
        Any assembled model; each run starts at rest in its static equilibrium.
    road : SpectralRoad
        Road PSD (``rl.road.iso8608("C")``, ``two_slope``, ``tabulated``…).
    speed : float
        Vehicle speed, m/s (> 0).
    n : int
        Number of realizations.
    duration, dt : float
        Length of each run and RK4 step, s.
    seed : int, SeedSequence or None
        Root seed. Realization ``i`` uses child ``i`` of ``SeedSequence(seed).spawn(n)``, so
        results do not depend on the chunking or the number of threads.
    outputs : sequence of str, optional
        Output names (default all).
    discard : float, optional
        Start transient removed from every run, s (default :func:`transient_time`).
    dx : float, optional
        Profile spacing, m (default ``min(speed·dt/2, 1/(2 n_max))``).
    segment : float, optional
        Welch segment length, s (default ``min(10 s, kept record / 2)``, Hann, 50 % overlap).
    confidence : float
        Level of the confidence intervals, in (0, 1).
    chunk : int, optional
        Realizations generated and integrated together (memory bound; default 8 per thread).
    coherence : float or callable, optional
        Left/right coherence for models with two tracks (as ``rl.road.synthesize_tracks``).
    divergence_limit : float
        As in :func:`ridelab.simulate`.
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.DivergenceError` on the first diverged realization
        (default); False excludes them and counts them in ``failed``.
    progress : callable, optional
        ``progress(done, total)`` after each chunk (the CLI draws a progress bar with it).

    Returns
    -------
    MonteCarloResult
        ``.rms[name]``, ``.rms_ci[name]``, ``.psd[name]``, ``.psd_ci[name]``, ``.f`` (Hz).

    Notes
    -----
    Each realization is one profile from ``rl.road.synthesize`` (IFFT, random phases) long
    enough for the run, read by every wheel at its delay, integrated by the compiled RK4;
    realizations run in a numba ``prange`` loop, one chunk of roads at a time. Statistics of
    the kept record ``t >= discard``: the mean square ``MS_i`` of each realization; the
    ensemble RMS is ``sqrt(mean MS_i)`` and its interval ``sqrt(mean MS ± t_q·s/√n)`` with
    ``s`` the sample standard deviation of ``MS_i`` and ``t_q`` the Student quantile at
    ``(1 + confidence)/2`` (central limit over independent realizations). PSDs: the mean of
    the per-realization Welch estimates with the same Student interval per frequency.
    ``weighted_rms``: ISO 2631-1 Wk applied causally to each kept record (its own start-up
    transient included, small against records of several seconds). RK4 only: the fixed step
    keeps realizations in lock-step.
    """
    from scipy import signal, stats

    from ridelab.comfort import weighted_rms
    from ridelab.road import SpectralRoad, synthesize, synthesize_tracks

    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {road!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608('C'), two_slope, tabulated); for one profile use rl.simulate"
        )
    n = _count("n", n, 2)
    duration, dt, n_steps = check_time_grid(duration, dt)
    speed = _speed(speed)
    if speed <= 0:
        raise parameter_error("speed", speed, "must be > 0 (m/s) for a road ensemble")
    if not (isinstance(confidence, float | int) and 0 < confidence < 1):
        raise parameter_error("confidence", confidence, "must lie in (0, 1)")
    arrays = build_arrays(model, speed=speed)
    check_dt(model, dt, "rk4", speed)
    outputs = list(model.output_names if outputs is None else outputs)
    S, y0, units = output_map(model, arrays, outputs)
    if discard is None:
        discard = transient_time(model, speed=speed, duration=duration)
    if not (isinstance(discard, int | float) and 0 <= discard < duration):
        raise parameter_error("discard", discard, f"must be in [0, {duration!r}) s")
    keep_from = int(math.ceil(discard / dt - 1e-9))
    n_keep = n_steps + 1 - keep_from
    if n_keep < 16:
        raise parameter_error("discard", discard, "leaves fewer than 16 samples; run longer")
    dx_max = 1.0 / (2.0 * road.n_max)
    dx = min(0.5 * speed * dt, dx_max) if dx is None else float(dx)
    if segment is None:
        nper = min(int(round(10.0 / dt)), n_keep // 2)
    else:
        nper = int(round(float(segment) / dt))
        if not 8 <= nper <= n_keep:
            raise parameter_error(
                "segment", segment, f"must span 8 samples to the kept record ({n_keep * dt} s)"
            )
    offsets = arrays.offsets
    start = float(np.max(offsets, initial=0.0))
    from scipy.fft import next_fast_len

    length = max(start + speed * duration + 2 * dx, 1.0 / road.n_min)
    length = next_fast_len(int(math.ceil(length / dx)), real=True) * dx  # FFT-friendly size
    two_tracks = bool(np.any(arrays.tracks != 0))
    threads = _threads()
    chunk = _count("chunk", chunk) if chunk is not None else 8 * threads
    children = _seed_sequence(seed).spawn(n)
    t_nodes = 0.5 * dt * np.arange(2 * n_steps + 1)
    fs = 1.0 / dt
    ms = np.zeros((n, len(outputs)))
    wms = np.full((n, len(outputs)), np.nan)
    acc = [i for i, o in enumerate(outputs) if units[o] == "m/s^2"]
    psd_sum = psd_sq = None
    f = np.zeros(0)
    ok = np.ones(n, dtype=bool)
    args = arrays.kernel_args()
    for c0 in range(0, n, chunk):
        idx = range(c0, min(n, c0 + chunk))
        m = len(idx)
        R = np.empty((m, t_nodes.size, len(arrays.road_names)))
        RD = np.empty_like(R)
        for k, i in enumerate(idx):
            if two_tracks:
                prof = synthesize_tracks(road, length, dx, coherence=coherence, seed=children[i])
            else:
                prof = synthesize(road, length, dx, seed=children[i])
            R[k], RD[k] = sample_road(prof, arrays, t_nodes, speed=speed, start=start)
        Y = np.empty((m, n_keep, len(outputs)))
        status = np.zeros(m, dtype=np.int64)
        failed = np.zeros(m, dtype=np.int64)
        K.mc_rk4(
            arrays.x0,
            dt,
            n_steps,
            keep_from,
            R,
            RD,
            *args,
            arrays.fs,
            S,
            y0,
            float(divergence_limit),
            Y,
            status,
            failed,
        )
        for k, i in enumerate(idx):
            if status[k] != K.OK:
                if raise_on_failure:
                    err = _diverged(
                        arrays,
                        int(status[k]),
                        (failed[k] + 1) * dt,
                        np.full(arrays.x0.size, np.nan),
                        "monte_carlo rk4",
                        divergence_limit,
                    )
                    raise type(err)(f"realization {i}: {err}") from None
                ok[i] = False
                Y[k] = 0.0
        good_k = np.array([ok[i] for i in idx])
        sl = slice(c0, c0 + m)
        ms[sl] = np.mean(Y * Y, axis=1)
        if acc:
            ya = Y[:, :, acc].transpose(1, 0, 2).reshape(n_keep, m * len(acc))
            wa = np.asarray(weighted_rms(ya, fs, "Wk")).reshape(m, len(acc))
            wms[sl][:, acc] = wa**2
        f, p = signal.welch(Y, fs=fs, nperseg=nper, axis=1)
        p = p[good_k]
        if psd_sum is None:
            psd_sum = np.zeros(p.shape[1:])
            psd_sq = np.zeros(p.shape[1:])
        psd_sum += p.sum(axis=0)
        psd_sq += (p * p).sum(axis=0)
        if progress is not None:
            progress(min(n, c0 + chunk), n)
    good = int(ok.sum())
    if good < 2:
        raise DivergenceError(
            f"monte_carlo: only {good} of {n} realizations finished (the others diverged); "
            "the model is unstable on this road"
        )
    ms_ok = ms[ok]
    q = float(stats.t.ppf(0.5 * (1 + confidence), good - 1))
    mean = ms_ok.mean(axis=0)
    half = q * ms_ok.std(axis=0, ddof=1) / math.sqrt(good)
    pm = psd_sum / good
    pvar = np.maximum(psd_sq / good - pm * pm, 0.0) * good / (good - 1)
    phalf = q * np.sqrt(pvar / good)
    return MonteCarloResult(
        n=good,
        rms={o: float(np.sqrt(mean[j])) for j, o in enumerate(outputs)},
        rms_ci={
            o: (float(np.sqrt(max(mean[j] - half[j], 0.0))), float(np.sqrt(mean[j] + half[j])))
            for j, o in enumerate(outputs)
        },
        rms_samples={o: np.sqrt(ms_ok[:, j]) for j, o in enumerate(outputs)},
        weighted_rms={outputs[j]: float(np.sqrt(np.nanmean(wms[ok, j]))) for j in acc},
        f=f,
        psd={o: pm[:, j] for j, o in enumerate(outputs)},
        psd_ci={
            o: np.column_stack([np.maximum(pm[:, j] - phalf[:, j], 0.0), pm[:, j] + phalf[:, j]])
            for j, o in enumerate(outputs)
        },
        units=units,
        confidence=float(confidence),
        discard=keep_from * dt,
        duration=duration,
        dt=dt,
        speed=speed,
        seed=seed,
        failed=n - good,
        model_name=model.name,
    )


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())
