"""``monte_carlo``: ensembles of seeded road realizations on the compiled parallel RK4."""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Sequence
from contextlib import contextmanager, nullcontext

import numpy as np

from ridelab import validation as V
from ridelab.errors import DivergenceError, ParameterError, ParameterTypeError, parameter_error
from ridelab.model.system import AssembledSystem, assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.results.timedomain import MonteCarloResult
from ridelab.timedomain.excitation import check_time_grid
from ridelab.timedomain.integrators import RK4, failure

__all__ = ["monte_carlo", "transient_time"]


def transient_time(
    model: VehicleModel | AssembledSystem, *, speed: float, duration: float
) -> float:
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


def _count(name: str, value, minimum: int = 1) -> int:
    return V.integer(name, value, minimum)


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
    psd_outputs: Sequence[str] | None = None,
    discard: float | None = None,
    dx: float | None = None,
    segment: float | None = None,
    confidence: float = 0.99,
    chunk: int | None = None,
    coherence=None,
    divergence_limit: float = 1e3,
    raise_on_failure: bool = True,
    progress: Callable[[int, int], None] | None = None,
    force: bool = False,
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
    psd_outputs : sequence of str, optional
        The outputs whose ensemble Welch PSDs are estimated (default: every output; ``[]``
        for statistics only). Each PSD costs about as much as integrating its output, so a
        study of many RMS values names the few PSDs it plots.
    discard : float, optional
        Start transient removed from every run, s (default :func:`transient_time`).
    dx : float, optional
        Profile spacing, m (default ``min(speed·dt/2, 1/(2 n_max))``).
    segment : float, optional
        Welch segment length, s (default ``min(10 s, kept record / 2)``, Hann, 50 % overlap).
    confidence : float
        Level of the confidence intervals, in (0, 1).
    chunk : int, optional
        Realizations generated, integrated and transformed together by one thread (memory
        bound; default 4); the threads run chunks side by side.
    coherence : float or callable, optional
        Left/right coherence for models with two tracks (as ``rl.road.synthesize_tracks``).
    divergence_limit : float
        As in :func:`ridelab.simulate`.
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.DivergenceError` on the first diverged realization
        (default); False excludes them and counts them in ``failed``.
    progress : callable, optional
        ``progress(done, total)`` after each chunk of realizations (the CLI draws a progress
        bar with it; a long run reports every few seconds).
    force : bool
        Run a request estimated to take hours or exhaust memory (profiles of more than
        2e7 samples, more than 5e10 state-steps, chunks over 4 GiB) instead of refusing it
        with the estimate.

    Returns
    -------
    MonteCarloResult
        ``.rms[name]``, ``.rms_ci[name]``, ``.psd[name]``, ``.psd_ci[name]``, ``.f`` (Hz).

    Notes
    -----
    Each realization is one profile from ``rl.road.synthesize`` (IFFT, random phases; one
    batched inverse FFT per chunk) long enough for the run, read by every wheel at its delay
    inside the compiled RK4, which also accumulates each output's mean, mean square and
    ISO-weighted mean square; every thread takes whole chunks from their roads to their Welch
    PSDs, so no serial phase stands between the parallel ones. Statistics of
    the kept record ``t >= discard``: the mean square ``MS_i`` of each realization; the
    ensemble RMS is ``sqrt(mean MS_i)`` and its interval ``sqrt(mean MS ± t_q·s/√n)`` with
    ``s`` the sample standard deviation of ``MS_i`` and ``t_q`` the Student quantile at
    ``(1 + confidence)/2`` (central limit over independent realizations). PSDs: the mean of
    the per-realization Welch estimates with the same Student interval per frequency.
    ``weighted_rms``: ISO 2631-1 Wk (second-order sections of
    :meth:`ridelab.comfort.Weighting.digital`) applied causally to each kept record inside the
    loop (its own start-up transient included, small against records of several seconds).
    ``mean`` and ``std``: of each output over every kept sample of the good realizations
    (``rms² = mean² + std²``). RK4 only: the fixed step keeps realizations in lock-step.
    """
    from scipy import fft, stats

    from ridelab.comfort import weighting
    from ridelab.kernels import ProfileRoad
    from ridelab.road import SpectralRoad
    from ridelab.road.synthesis import synthesize_many

    if not isinstance(road, SpectralRoad):
        raise ParameterTypeError(
            f"road = {V.short(road)!r} ({type(road).__name__}): expected a spectral road "
            "(rl.road.iso8608('C'), two_slope, tabulated); for one profile use rl.simulate"
        )
    n = _count("n", n, 2)
    duration, dt, n_steps = check_time_grid(duration, dt)
    speed = V.real("speed", speed, "m/s: a road ensemble needs motion", "positive")
    V.real("confidence", confidence, "", "open_unit_interval")
    V.real("divergence_limit", divergence_limit, "", "positive")
    seq = V.seed_sequence("seed", seed)
    system = assemble(model, speed=speed)
    RK4(dt).check_step(system, dt)
    outputs = list(system.outputs(outputs))
    if psd_outputs is None:
        psd_names = list(outputs)
    else:
        empty = not isinstance(psd_outputs, str) and len(psd_outputs) == 0
        asked = () if empty else system.outputs(psd_outputs)
        psd_names = [o for o in outputs if o in asked]
        missing = [o for o in asked if o not in outputs]
        if missing:
            raise parameter_error("psd_outputs", list(psd_outputs),
                                  f"{', '.join(missing)} not among the outputs")  # fmt: skip
    psd_idx = np.array([outputs.index(o) for o in psd_names], dtype=np.int64)
    om = system.output_map(outputs)
    units = dict(om.units)
    if discard is None:
        discard = transient_time(system, speed=speed, duration=duration)
    V.real("discard", discard, "s", "nonnegative")
    if discard >= duration:
        raise parameter_error("discard", discard, f"must be in [0, {duration!r}) s")
    keep_from = int(math.ceil(discard / dt - 1e-9))
    n_keep = n_steps + 1 - keep_from
    if n_keep < 16:
        raise parameter_error("discard", discard, "leaves fewer than 16 samples; run longer")
    dx_max = 1.0 / (2.0 * road.n_max)
    dx = min(0.5 * speed * dt, dx_max) if dx is None else V.real("dx", dx, "m", "positive")
    if segment is None:
        nper = min(int(round(10.0 / dt)), n_keep // 2)
    else:
        nper = int(round(V.real("segment", segment, "s", "positive") / dt))
        if not 8 <= nper <= n_keep:
            raise parameter_error(
                "segment", segment, f"must span 8 samples to the kept record ({n_keep * dt} s)"
            )
    start = float(np.max(system.offsets, initial=0.0))
    length = max(start + speed * duration + 2 * dx, 1.0 / road.n_min)
    n_samples = math.ceil(length / dx)
    if n_samples <= MAX_PROFILE_SAMPLES or force:  # a refused size is not rounded (it may overflow)
        n_samples = fft.next_fast_len(int(n_samples), real=True)
    length = n_samples * dx  # FFT-friendly size
    two_tracks = bool(np.any(system.tracks != 0))
    threads = _threads()
    chunk = _count("chunk", chunk) if chunk is not None else DEFAULT_CHUNK
    _check_cost(n, n_steps, n_samples, len(outputs), n_keep, min(chunk, n) * threads, system,
                force, dx=dx)  # fmt: skip
    children = seq.spawn(n)
    fs = 1.0 / dt
    acc = [
        i for i, o in enumerate(outputs) if om.kinds[o] == "acceleration" and units[o] == "m/s^2"
    ]
    sos = weighting("Wk").digital(fs)
    grid = ProfileRoad(
        Z=np.zeros((1, 1)),
        x0=0.0,
        dx=float(dx),
        start=start,
        speed=speed,
        offsets=np.ascontiguousarray(system.offsets, dtype=float),
        tracks=np.asarray(system.tracks, dtype=np.int64),
    )
    x0 = system.initial_state()
    local = threading.local()  # each thread's output buffer, reused by its chunks

    # chunks side by side on threads, where numba's threading layer allows calls from several
    # threads at once (omp, tbb); else one chunk at a time, each using every thread
    pooled = threads > 1 and _threadsafe_numba()
    workers = 1 if pooled else threads

    def run_chunk(c0: int):
        """One chunk from its seeds to its PSD sums (on the calling thread alone when
        pooled)."""
        idx = range(c0, min(n, c0 + chunk))
        with _one_numba_thread() if pooled else nullcontext():
            Z = synthesize_many(road, length, dx, [children[i] for i in idx],
                                two_tracks=two_tracks, coherence=coherence,
                                workers=workers)  # fmt: skip
            if getattr(local, "Y", None) is None:
                local.Y = np.empty((min(chunk, n), psd_idx.size, n_keep))
            # statistics of every output; histories (Y) of the PSD outputs only
            status, failed, Y, st = system.kernel.ensemble(
                x0, dt, n_steps, keep_from, Z, grid, outputs=outputs, weighting=sos,
                weighted=acc, keep=psd_idx, limit=float(divergence_limit), out=local.Y,
            )  # fmt: skip
            good_k = status == 0
            f, p = welch(Y if good_k.all() else Y[good_k], fs, nper, workers=workers)
        return idx, status, failed, st, f, p.sum(axis=0), (p * p).sum(axis=0)

    stats_all = np.zeros((n, len(outputs), 3))
    ok = np.ones(n, dtype=bool)
    psd_sum: np.ndarray | None = None
    psd_sq: np.ndarray | None = None
    f = np.zeros(0)
    # chunks run side by side, each on one thread from its road to its PSD (no serial phase
    # between them); they are summed in chunk order, so results do not depend on the threads
    with _ordered_map(run_chunk, range(0, n, chunk), threads if pooled else 1) as results:
        for idx, status, failed, st, f_chunk, p_sum, p_sq in results:
            f = f_chunk
            for k, i in enumerate(idx):
                if status[k] != 0:
                    if raise_on_failure:
                        err = failure(system, int(status[k]), (failed[k] + 1) * dt,
                                      np.full(system.n_x, np.nan), "monte_carlo rk4",
                                      divergence_limit)  # fmt: skip
                        raise type(err)(f"realization {i}: {err}") from None
                    ok[i] = False
            stats_all[idx.start : idx.stop] = st
            psd_sum = p_sum if psd_sum is None else psd_sum + p_sum
            psd_sq = p_sq if psd_sq is None else psd_sq + p_sq
            if progress is not None:
                progress(idx.stop, n)
    good = int(ok.sum())
    if good < 2:
        raise DivergenceError(
            f"monte_carlo: only {good} of {n} realizations finished (the others diverged); "
            "the model is unstable on this road"
        )
    assert psd_sum is not None and psd_sq is not None  # n >= 1: one chunk at least
    tm, ms_ok, wms = stats_all[ok, :, 0], stats_all[ok, :, 1], stats_all[ok, :, 2]
    q = float(stats.t.ppf(0.5 * (1 + confidence), good - 1))
    mean = ms_ok.mean(axis=0)
    ymean = tm.mean(axis=0)
    half = q * ms_ok.std(axis=0, ddof=1) / math.sqrt(good)
    pm = psd_sum / good
    pvar = np.maximum(psd_sq / good - pm * pm, 0.0) * good / (good - 1)
    phalf = q * np.sqrt(pvar / good)
    return MonteCarloResult(
        n=good,
        outputs=tuple(outputs),
        mean={o: float(ymean[j]) for j, o in enumerate(outputs)},
        std={o: float(np.sqrt(max(mean[j] - ymean[j] ** 2, 0.0))) for j, o in enumerate(outputs)},
        rms={o: float(np.sqrt(mean[j])) for j, o in enumerate(outputs)},
        rms_ci={
            o: (float(np.sqrt(max(mean[j] - half[j], 0.0))), float(np.sqrt(mean[j] + half[j])))
            for j, o in enumerate(outputs)
        },
        rms_samples={o: np.sqrt(ms_ok[:, j]) for j, o in enumerate(outputs)},
        weighted_rms={outputs[j]: float(np.sqrt(np.mean(wms[:, j]))) for j in acc},
        f=f,
        psd={o: pm[j] for j, o in enumerate(psd_names)},
        psd_ci={
            o: np.column_stack([np.maximum(pm[j] - phalf[j], 0.0), pm[j] + phalf[j]])
            for j, o in enumerate(psd_names)
        },
        units=units,
        confidence=float(confidence),
        discard=keep_from * dt,
        duration=duration,
        dt=dt,
        speed=speed,
        seed=seed,
        failed=n - good,
        model_name=system.model.name,
        band_hz=(road.n_min * speed, road.n_max * speed),
    )


def welch(y: np.ndarray, fs: float, nperseg: int, *, workers: int = 1):
    """One-sided Welch PSD along the last axis, as ``scipy.signal.welch(y, fs,
    nperseg=nperseg)`` (periodic Hann window, 50 % overlap, constant detrend, density
    scaling, mean over segments), with every segment of every record in one batched real FFT
    on ``workers`` threads.

    Parameters
    ----------
    y : ndarray, shape (..., n)
        Records sampled at ``fs``, signal unit.
    fs : float
        Sampling rate, Hz.
    nperseg : int
        Segment length, samples.
    workers : int
        Threads of the FFT.

    Returns
    -------
    f : ndarray, shape (nperseg // 2 + 1,)
        Frequencies, Hz.
    psd : ndarray, shape (..., nperseg // 2 + 1)
        One-sided PSD, unit²/Hz.
    """
    from scipy import fft, signal

    from ridelab.kernels.spectra import detrended_segments, mean_power

    y = np.asarray(y, dtype=float)
    lead, n = y.shape[:-1], y.shape[-1]
    step = nperseg - nperseg // 2
    n_seg = (n - nperseg) // step + 1
    win = signal.get_window("hann", nperseg)
    scale = 1.0 / (fs * float(win @ win))
    records = np.ascontiguousarray(y.reshape(-1, n))
    n_rec = records.shape[0]
    p = np.empty((n_rec, nperseg // 2 + 1))
    # blocks of records whose segments stay in cache (~1 MB), one reused buffer: a batch of
    # all records at once spends as long faulting in fresh pages as transforming them
    block = max(workers, min(n_rec, WELCH_BLOCK_BYTES // (8 * n_seg * nperseg)))
    seg = np.empty((min(block, n_rec), n_seg, nperseg))
    for r0 in range(0, n_rec, block):
        r1 = min(n_rec, r0 + block)
        s = seg[: r1 - r0]
        detrended_segments(records[r0:r1], nperseg, step, win, s)
        spec = fft.rfft(s, axis=-1, workers=workers)
        mean_power(spec, scale, p[r0:r1])
    p[:, 1 : (nperseg + 1) // 2] *= 2.0  # one-sided: DC (and Nyquist for even n) once
    return fft.rfftfreq(nperseg, 1.0 / fs), p.reshape(*lead, p.shape[1])  # (no -1: 0 records)


#: segment bytes :func:`welch` transforms at once
WELCH_BLOCK_BYTES = 2**20


#: the largest work a call does without ``force=True``: profile samples per realization,
#: state-steps in all, bytes of one chunk's arrays
MAX_PROFILE_SAMPLES = 20_000_000
MAX_STATE_STEPS = 5e10
MAX_CHUNK_BYTES = 4 * 2**30


def _check_cost(n, n_steps, n_samples, n_out, n_keep, chunk, system, force, *, dx) -> None:
    """Refuse (unless ``force``) a request that would take hours or exhaust memory, with the
    estimate in the message."""
    work = float(n) * n_steps * system.n_x
    chunk_bytes = 8.0 * min(chunk, n) * (n_samples * (2 + 2) + n_out * n_keep)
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
    if problems and not force:
        raise ParameterError(
            "monte_carlo: refused, the request is too large — " + "; ".join(problems)
            + "; pass force=True to run it anyway"
        )


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())


#: realizations of one chunk (one thread's unit of work) when ``chunk`` is not given
DEFAULT_CHUNK = 4


def _threadsafe_numba() -> bool:
    """Whether numba's threading layer accepts parallel kernels launched from several threads
    at once (omp and tbb do; workqueue, the fallback without either, aborts)."""
    import numba

    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel kernel has run in this process yet: run a tiny one
        from ridelab.kernels.spectra import mean_power

        mean_power(np.zeros((1, 1, 1), complex), 1.0, np.zeros((1, 1)))
        layer = numba.threading_layer()
    return layer in ("omp", "tbb")


@contextmanager
def _one_numba_thread():
    """Run the compiled kernels called inside on the calling thread alone (numba's thread
    count is per thread): the chunks are what runs in parallel."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)


@contextmanager
def _ordered_map(fn, items, threads: int):
    """``fn`` over ``items`` on ``threads`` threads (in this thread when 1), results in the
    order of ``items``, at most two per thread in flight; leaving the block early (an
    exception, an interrupt) cancels what has not started."""
    if threads <= 1:
        yield map(fn, items)
        return
    from collections import deque
    from concurrent.futures import ThreadPoolExecutor

    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="ridelab-mc")
    pending: deque = deque()

    def results():
        it = iter(items)
        for item in it:
            pending.append(pool.submit(fn, item))
            if len(pending) >= 2 * threads:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()

    try:
        yield results()
    finally:
        for fut in pending:
            fut.cancel()
        pool.shutdown(wait=True)
