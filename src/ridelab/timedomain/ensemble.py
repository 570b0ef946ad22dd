"""``monte_carlo``: ensembles of road realizations (seeded synthesis or given profiles) with
any integrator strategy — the compiled parallel RK4 ensemble by default.

The run is split along its seams: :mod:`ridelab.timedomain.plan` checks the arguments and
derives the sizes, :mod:`ridelab.timedomain.chunks` takes chunks of realizations from their
roads to their statistics, :mod:`ridelab.timedomain.statistics` turns those into the
:class:`~ridelab.results.MonteCarloResult`; with ``scheduler=`` the chunks run on a Dask
cluster, with ``workers=`` on a local process pool (:mod:`ridelab.timedomain.distributed`).

Statistics of the kept record ``t >= discard`` (:mod:`ridelab.timedomain.statistics`):
ensemble RMS ``sqrt(mean MS_i)`` with the Student interval ``sqrt(mean MS ± t_q·s/√n)`` over
the realizations' mean squares ``MS_i``; PSDs the mean of the realizations' Welch estimates
with the same interval per frequency; ``weighted_rms`` ISO 2631-1 Wk applied causally to each
kept record; ``mean``/``std`` over every kept sample (``rms² = mean² + std²``). How the
chunks run: :mod:`ridelab.timedomain.chunks`.

>>> import ridelab as rl
>>> car, road = rl.preset("elantra-quarter-car"), rl.road.iso8608("C")
>>> mc = rl.monte_carlo(car, road, speed=20.0, n=4, duration=4.0, dt=1e-3, seed=1,
...                     psd_outputs=[], integrator=rl.RK4(), fade=2.0)
>>> lo, hi = mc.rms_ci["body_acc"]
>>> bool(lo < mc.rms["body_acc"] < hi)
True
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from contextlib import nullcontext

from ridelab.integrators.strategies import Integrator, reject_retired
from ridelab.model.vehicle import VehicleModel
from ridelab.progress import Progress, reporter
from ridelab.results.timedomain import MonteCarloResult
from ridelab.timedomain.chunks import (
    WELCH_BLOCK_BYTES,
    numba_threads,
    one_numba_thread,
    ordered_map,
    run_chunk,
    threadsafe_numba,
    welch,
)
from ridelab.timedomain.distributed import check_workers, run_distributed
from ridelab.timedomain.plan import (
    DEFAULT_CHUNK,
    MAX_CHUNK_BYTES,
    MAX_PROFILE_SAMPLES,
    MAX_STATE_STEPS,
    make_plan,
    transient_time,
)
from ridelab.timedomain.statistics import merge_chunks

__all__ = ["monte_carlo", "transient_time", "welch", "DEFAULT_CHUNK", "MAX_CHUNK_BYTES",
           "MAX_PROFILE_SAMPLES", "MAX_STATE_STEPS", "WELCH_BLOCK_BYTES"]  # fmt: skip


_PLAN_ARGS = ("model", "road", "speed", "n", "duration", "dt", "seed", "outputs", "psd_outputs",
              "discard", "dx", "segment", "confidence", "chunk", "coherence", "integrator",
              "profiles", "fade", "divergence_limit", "raise_on_failure")  # fmt: skip


def monte_carlo(
    model: VehicleModel,
    road=None,
    *,
    speed: float,
    n: int | None = None,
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
    integrator: Integrator | None = None,
    profiles: Callable | Sequence | None = None,
    fade: float | None = None,
    divergence_limit: float = 1e3,
    raise_on_failure: bool = True,
    progress: Progress = None,
    force: bool = False,
    scheduler=None,
    workers: int | None = None,
    **retired,
) -> MonteCarloResult:
    """Ensemble statistics over ``n`` seeded realizations of a spectral road.

    Parameters
    ----------
    model : VehicleModel
        Any assembled model; each run starts at rest in its static equilibrium.
    road : SpectralRoad, optional
        Road PSD (``rl.road.iso8608("C")``, ``two_slope``, ``tabulated``…) whose realizations
        are synthesized; with ``profiles`` it may be None (it then only sets ``band_hz``).
    speed : float
        Vehicle speed, m/s (> 0).
    n : int
        Number of realizations (>= 2; with a sequence of ``profiles``, default its length).
    duration, dt : float
        Length of each run and output interval (the step of RK4), s.
    seed : int, SeedSequence or None
        Root seed. Realization ``i`` uses child ``i`` of ``SeedSequence(seed).spawn(n)`` (for
        its synthesis, or passed to a ``profiles`` callable), so results do not depend on the
        chunking or the number of threads.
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
    integrator : Integrator, optional
        Default ``rl.RK4()``: stepping at ``dt``, the realizations run in lock-step in the
        compiled parallel ensemble; any other (``rl.Dopri5(...)``, ``rl.Newmark(...)``,
        ``rl.ScipyIVP(...)``, RK4 with a finer step) runs them one by one, same statistics.
    profiles : callable or sequence, optional
        The profile source instead of synthesis from ``road``
        (:mod:`ridelab.timedomain.sources`): a callable ``profiles(seed) -> Profile |
        TrackPair`` of realization ``i``'s child seed, or a sequence (measured profiles;
        realization ``i`` runs on ``profiles[i]``). Each starts with its last wheel on its
        first sample (as :func:`ridelab.simulate`).
    fade : float, optional
        Fade every realization's profile in over its first ``fade`` metres (half-cosine,
        :func:`ridelab.timedomain.sources.faded`), so the start at rest in the static
        equilibrium meets no step in elevation or slope (default: not faded).
    divergence_limit : float
        As in :func:`ridelab.simulate`.
    raise_on_failure : bool
        Raise :class:`~ridelab.errors.DivergenceError` on the first diverged realization
        (default); False excludes them and counts them in ``failed``.
    progress : None, bool or callable
        The one protocol of :mod:`ridelab.progress`: None/False silent, True a bar (terminal,
        notebook) or plain lines, a callable receiving a
        :class:`~ridelab.progress.ProgressEvent` (task ``"monte_carlo"``, unit
        ``"realizations"``) after each chunk.
    force : bool
        Run a request estimated to take hours or exhaust memory (profiles of more than
        2e7 samples, more than 5e10 state-steps, chunks over 4 GiB) instead of refusing it
        with the estimate.
    scheduler : str, dask.distributed.Client or Dask cluster, optional
        Run the chunks on a Dask cluster (an address ``"tcp://HOST:8786"``, a ``Client``, left
        open, or a cluster; ``pip install ridelab[dask]``), bitwise the local result. Tasks
        travel pickled: connect only to your own scheduler (docs: "Running on a cluster").
    workers : int, optional
        Run the chunks on a local pool of this many processes (at most one per chunk), each on
        ``cpus // workers`` numba threads, bitwise the local result. Not with ``scheduler``.

    Returns
    -------
    MonteCarloResult
        ``.rms[name]``, ``.rms_ci[name]``, ``.psd[name]``, ``.psd_ci[name]``, ``.f`` (Hz).

    Notes
    -----
    The statistics: :mod:`ridelab.timedomain.ensemble`. The keywords ``method=``, ``rtol=``,
    ``atol=``, ``max_steps=`` were removed (they raise, naming the integrator).
    """
    reject_retired("monte_carlo", retired)
    workers = check_workers(workers, scheduler)
    threads = numba_threads()
    given = locals()
    args = {k: given[k] for k in _PLAN_ARGS}  # the arguments of make_plan
    plan = make_plan(**args, force=force, threads=threads)
    with reporter(progress, "monte_carlo", total=plan.n, unit="realizations") as report:
        return _execute(plan, args, threads, report, scheduler, workers)


def _execute(plan, args: dict, threads: int, report, scheduler, workers) -> MonteCarloResult:
    """The result of ``plan``: its chunks here, on a Dask cluster or on a local pool
    (:mod:`ridelab.timedomain.distributed`)."""
    if scheduler is None and (workers or 1) <= 1:
        return _run(plan, threads, report)
    results = run_distributed(plan, dict(args, n=plan.n, seed=None), scheduler, report,
                              workers=workers)  # fmt: skip
    return merge_chunks(plan, results)  # the client's plan: its seed, its sizes


def _run(plan, threads: int, report) -> MonteCarloResult:
    """Run the chunks of ``plan`` and sum them in chunk order (so the results do not depend
    on the threads)."""
    n = plan.n
    # chunks side by side on threads, where numba's threading layer allows calls from several
    # threads at once (omp, tbb); else one chunk at a time, each using every thread; the
    # stepwise integrators run their chunks one at a time
    pooled = plan.compiled and threads > 1 and threadsafe_numba()
    workers = 1 if pooled else threads
    buffers = threading.local()  # each thread's output buffer, reused by its chunks

    def chunk(c0: int):
        with one_numba_thread() if pooled else nullcontext():
            return run_chunk(plan, range(c0, min(n, c0 + plan.chunk)), workers=workers,
                             buffers=buffers)  # fmt: skip

    with ordered_map(chunk, range(0, n, plan.chunk), threads if pooled else 1) as results:
        return merge_chunks(plan, results, report)
