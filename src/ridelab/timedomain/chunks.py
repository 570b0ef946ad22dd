"""The chunks of a :func:`ridelab.monte_carlo` run: a few realizations taken from their roads
to their statistics and Welch PSD sums by one thread, and the machinery that runs chunks side
by side.

Two ways through a chunk:

- :func:`compiled_chunk` — the compiled parallel RK4 ensemble kernel reads every realization's
  profile itself and accumulates each output's mean, mean square and ISO-weighted mean square
  in the loop (the integrator is RK4 stepping at ``dt``; the profiles share one grid);
- :func:`stepwise_chunk` — realization by realization through ``integrator.run`` (Dopri5,
  Newmark, ScipyIVP, RK4 with a finer step, or profiles on different grids), the same
  statistics computed from the output histories.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from ridelab.errors import DivergenceError, IntegrationError
from ridelab.integrators.excitation import default_start, profile_road
from ridelab.integrators.strategies import failure

__all__ = ["ChunkResult", "run_chunk", "compiled_chunk", "stepwise_chunk", "welch",
           "ordered_map", "one_numba_thread", "threadsafe_numba", "numba_threads"]  # fmt: skip

#: segment bytes :func:`welch` transforms at once
WELCH_BLOCK_BYTES = 2**20


@dataclass(frozen=True)
class ChunkResult:
    """What one chunk of realizations ``idx`` gives: per realization a status (0 good) and
    the error of a failed one, statistics (m, n_out, 3: time mean, mean square, weighted mean
    square), and the sums over its good realizations of the Welch PSDs and of their squares."""

    idx: range
    status: np.ndarray
    errors: list
    stats: np.ndarray
    f: np.ndarray
    psd_sum: np.ndarray
    psd_sq: np.ndarray


def run_chunk(plan, idx: range, *, workers: int, buffers) -> ChunkResult:
    """Chunk ``idx`` by the compiled ensemble when the plan allows it, else stepwise."""
    if plan.compiled:
        res = compiled_chunk(plan, idx, workers=workers, buffers=buffers)
        if res is not None:
            return res
    return stepwise_chunk(plan, idx, workers=workers)


def _grid_of(plan, idx: range, workers: int):
    """``(Z, grid)`` of a chunk for the ensemble kernel, or None when its profiles cannot be
    read by it (not profiles on one uniform grid, or a grid that differs in the chunk)."""
    from ridelab.kernels import ProfileRoad
    from ridelab.timedomain.sources import Synthesized

    system, src = plan.system, plan.source
    if isinstance(src, Synthesized):
        Z = src.batch([plan.children[i] for i in idx], workers=workers)
        grid = ProfileRoad(
            Z=np.zeros((1, 1)), x0=0.0, dx=src.dx, start=float(np.max(system.offsets, initial=0.0)),
            speed=plan.speed, offsets=np.ascontiguousarray(system.offsets, dtype=float),
            tracks=np.asarray(system.tracks, dtype=np.int64),
        )  # fmt: skip
        return Z, grid
    t_end = plan.n_steps * plan.dt
    roads: list = []
    for i in idx:
        p = src.profile(i, plan.children[i])
        r = profile_road(p, system, t_end, 0.5 * plan.dt, speed=plan.speed,
                         start=default_start(p, system))  # fmt: skip
        if r is None or (roads and not _same_grid(r, roads[0])):
            return None
        roads.append(r)
    return np.stack([r.Z for r in roads]), roads[0]


def _same_grid(a, b) -> bool:
    return (a.Z.shape == b.Z.shape and a.x0 == b.x0 and a.dx == b.dx and a.start == b.start
            and np.array_equal(a.tracks, b.tracks))  # fmt: skip


def compiled_chunk(plan, idx: range, *, workers: int, buffers) -> ChunkResult | None:
    """Chunk ``idx`` in the compiled parallel RK4 ensemble (None when its profiles cannot be
    read by the kernel); ``buffers`` (a ``threading.local``) keeps each thread's output
    buffer for its next chunk."""
    got = _grid_of(plan, idx, workers)
    if got is None:
        return None
    Z, grid = got
    system = plan.system
    if getattr(buffers, "Y", None) is None:
        buffers.Y = np.empty((min(plan.chunk, plan.n), plan.psd_idx.size, plan.n_keep))
    # statistics of every output; histories (Y) of the PSD outputs only
    status, failed, Y, st = system.kernel.ensemble(
        system.initial_state(), plan.dt, plan.n_steps, plan.keep_from, Z, grid,
        outputs=plan.outputs, weighting=plan.sos, weighted=plan.acc, keep=plan.psd_idx,
        limit=plan.limit, out=buffers.Y,
    )  # fmt: skip
    errors = [
        None if s == 0 else failure(system, int(s), (k + 1) * plan.dt, np.full(system.n_x, np.nan),
                                    "monte_carlo rk4", plan.limit)
        for s, k in zip(status, failed, strict=True)
    ]  # fmt: skip
    good = status == 0
    f, p = welch(Y if good.all() else Y[good], 1.0 / plan.dt, plan.nper, workers=workers)
    return ChunkResult(idx, status, errors, st, f, p.sum(axis=0), (p * p).sum(axis=0))


def stepwise_chunk(plan, idx: range, *, workers: int) -> ChunkResult:
    """Chunk ``idx`` realization by realization through ``plan.integrator.run``."""
    from scipy.signal import sosfilt

    system, m = plan.system, len(idx)
    t = plan.dt * np.arange(plan.n_steps + 1)
    st = np.full((m, len(plan.outputs), 3), np.nan)
    Y = np.empty((m, plan.psd_idx.size, plan.n_keep))
    status = np.zeros(m, dtype=np.int64)
    errors: list = [None] * m
    for k, i in enumerate(idx):
        prof = plan.source.profile(i, plan.children[i])
        try:
            traj = plan.integrator.run(system, prof, t, None, outputs=plan.outputs,
                                       limit=plan.limit, start=default_start(prof, system))
        except (DivergenceError, IntegrationError) as err:
            status[k], errors[k] = 1, err
            continue
        y = traj.Y[:, plan.keep_from :]
        st[k, :, 0] = y.mean(axis=1)
        st[k, :, 1] = np.mean(y**2, axis=1)
        if plan.acc:
            st[k, plan.acc, 2] = np.mean(sosfilt(plan.sos, y[plan.acc], axis=-1) ** 2, axis=1)
        Y[k] = y[plan.psd_idx]
    good = status == 0
    f, p = welch(Y[good], 1.0 / plan.dt, plan.nper, workers=workers)
    return ChunkResult(idx, status, errors, st, f, p.sum(axis=0), (p * p).sum(axis=0))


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


# ---------------------------------------------------------------------- chunks side by side
def numba_threads() -> int:
    import numba

    return int(numba.get_num_threads())


def threadsafe_numba() -> bool:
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
def one_numba_thread():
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
def ordered_map(fn, items, threads: int):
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
