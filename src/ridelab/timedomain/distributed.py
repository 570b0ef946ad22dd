"""One :func:`ridelab.monte_carlo` ensemble spread over a Dask cluster (``scheduler=``) or a
local process pool (``workers=``).

The ensemble's chunks (:mod:`ridelab.timedomain.chunks`) become tasks of
:func:`ridelab.sweep.execute`: each task carries the run's arguments (the model, the road, the
sizes the client derived) and the child seeds of its realizations; a worker rebuilds the plan
(once per run and process), runs the chunk on its own cores and sends back the chunk's
statistics and Welch sums. The client sums them in chunk order (:func:`~ridelab.timedomain.
statistics.merge_chunks`), as a local run does, so the result is bitwise the local one: every
realization is seeded by its own child of ``SeedSequence(seed)`` and a chunk's numbers do not
depend on the threads that computed it.

What moves over the network: the pickled tasks (model, road or given profiles, seeds) and
the chunk results (a few numbers per realization and output, one PSD sum per chunk). Dask's
protocol trusts its peers: connect only to your own scheduler (docs: "Running on a cluster").

A local pool (``workers=N``, :func:`ridelab.sweep.executor_for`) takes the same path: the
same tasks, each worker process running its chunks on ``cpus // N`` numba threads (at least
one), so the pool does not oversubscribe the machine. Its workers are forked while no
compiled parallel kernel has run in this process; once one has run on GNU OpenMP (numba's
``omp`` layer, which aborts a forked child), they start from a fork server instead (a fresh
interpreter that loads the kernels from the disk cache: about a second more per worker), so
a script that runs a pool guards its entry point (``if __name__ == "__main__":``), as for any
pool whose workers start fresh.
"""

from __future__ import annotations

import os
import threading
import uuid
from collections.abc import Iterator, Sequence
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, replace
from numbers import Integral
from typing import Any

from ridelab.errors import ParameterError, excerpt, parameter_error
from ridelab.timedomain.chunks import ChunkResult, numba_threads, run_chunk, threadsafe_numba

__all__ = ["ChunkTask", "check_workers", "chunk_tasks", "pool_threads", "remote_chunk",
           "run_distributed"]  # fmt: skip

#: the plans a worker process rebuilt, by run token (the newest few runs)
_PLANS: dict[str, Any] = {}
_PLANS_KEPT = 4
_PLANS_LOCK = threading.Lock()
#: one chunk at a time in a worker process whose numba threading layer cannot run parallel
#: kernels from several threads at once (workqueue)
_KERNEL_LOCK = threading.Lock()


@dataclass(frozen=True)
class _Window:
    """The child seeds of realizations ``start, start + 1, …`` (indexed by realization)."""

    start: int
    items: tuple

    def __getitem__(self, i: int):
        return self.items[i - self.start]


@dataclass(frozen=True)
class ChunkTask:
    """One chunk of a distributed ensemble: the run's token and :func:`make_plan` keywords,
    the chunk's first realization ``c0``, its realizations' child seeds and the numba
    threads to run it on (None: the worker's setting)."""

    token: str
    args: dict
    c0: int
    seeds: tuple
    threads: int | None = None


def chunk_tasks(plan, args: dict, threads: int | None = None) -> list[ChunkTask]:
    """The tasks of ``plan``'s chunks, in chunk order; ``args`` are the keywords of
    :func:`ridelab.timedomain.plan.make_plan` the plan was made from (the transient to
    discard is pinned to the client's, so a worker's LAPACK cannot round it differently);
    ``threads`` the numba threads of each chunk (None: the worker's own count)."""
    token = uuid.uuid4().hex
    args = dict(args, discard=plan.keep_from * plan.dt, force=True, threads=1)
    tasks = []
    for c0 in range(0, plan.n, plan.chunk):
        c1 = min(plan.n, c0 + plan.chunk)
        tasks.append(ChunkTask(token, args, c0, tuple(plan.children[c0:c1]), threads))
    return tasks


def check_workers(workers: Any, scheduler: Any = None) -> int | None:
    """``workers`` checked: None, or an integer >= 1 (bool refused), as an ``int``; not
    given together with a ``scheduler``.

    Raises
    ------
    ParameterError
        Naming ``workers`` (and ``scheduler``), the value and the rule.
    """
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, Integral) or workers < 1:
        raise parameter_error("workers", workers, "must be None or an integer >= 1 (the "
                              "number of local worker processes)")  # fmt: skip
    if scheduler is not None:
        raise ParameterError(f"workers = {workers!r} and scheduler = {excerpt(scheduler)}: "
                             "give one of them (a local process pool or a Dask cluster), "
                             "not both")  # fmt: skip
    return int(workers)


def _numba_max() -> int:
    """numba's ``NUMBA_NUM_THREADS``: the most threads ``numba.set_num_threads`` accepts."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


def pool_threads(workers: int, *, cpus: int | None = None) -> int:
    """The numba threads of each of ``workers`` local processes: ``cpus // workers`` (the CPUs
    this process may run on by default), at least 1, at most numba's ``NUMBA_NUM_THREADS``."""
    if cpus is None:
        try:
            cpus = len(os.sched_getaffinity(0))
        except AttributeError:  # pragma: no cover - not Linux
            cpus = os.cpu_count() or 1
    return max(1, min(int(cpus) // max(1, int(workers)), _numba_max()))


@contextmanager
def _numba_threads(threads: int | None) -> Iterator[None]:
    """The compiled kernels called inside on ``threads`` numba threads (None: unchanged)."""
    if threads is None:
        yield
        return
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(max(1, min(int(threads), _numba_max())))
    try:
        yield
    finally:
        numba.set_num_threads(before)


def _worker_plan(task: ChunkTask):
    from ridelab.timedomain.plan import make_plan

    with _PLANS_LOCK:
        plan = _PLANS.get(task.token)
        if plan is None:
            plan = make_plan(**task.args)
            while len(_PLANS) >= _PLANS_KEPT:
                _PLANS.pop(next(iter(_PLANS)))
            _PLANS[task.token] = plan
    return plan


def remote_chunk(task: ChunkTask) -> ChunkResult:
    """Run one chunk where the task lands (a Dask worker): the plan rebuilt from the task's
    arguments, the realizations seeded by the task's child seeds."""
    base = _worker_plan(task)
    plan = replace(base, children=_Window(task.c0, task.seeds))
    idx = range(task.c0, task.c0 + len(task.seeds))
    buffers = threading.local()
    lock = nullcontext() if threadsafe_numba() else _KERNEL_LOCK
    with _numba_threads(task.threads), lock:
        return run_chunk(plan, idx, workers=numba_threads(), buffers=buffers)


@contextmanager
def _local_pool(workers: int, tasks: int) -> Iterator[Any]:
    """:func:`ridelab.sweep.executor_for`'s local pool of ``workers`` processes (its workers
    die with this process; an interrupt terminates them; they start from a fork server once
    numba's OpenMP layer has run here: :func:`ridelab.sweep.runner.pool_start_method`)."""
    from ridelab.sweep import executor_for

    with executor_for(workers, None, tasks=tasks) as ex:
        yield ex


def _check_picklable(task: ChunkTask, workers: int) -> None:
    """A task reaches a pool's worker processes pickled (the standard pickle, unlike Dask's
    cloudpickle): a lambda or a function defined inside another cannot travel."""
    import pickle

    try:
        pickle.dumps(task)
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise ParameterError(
            f"workers = {workers}: the run's arguments must be picklable to reach the worker "
            f"processes ({exc}); define a profiles= callable at module level, not as a "
            "lambda or inside a function, or run without workers"
        ) from None


def run_distributed(plan, args: dict, scheduler, report, *,
                    workers: int | None = None) -> Sequence[ChunkResult]:  # fmt: skip
    """The chunk results of ``plan`` computed on the Dask cluster ``scheduler`` (an address,
    a ``Client`` or a cluster object) or, with ``workers``, on a local pool of that many
    processes (each on :func:`pool_threads` numba threads), in chunk order;
    ``report(done, label=)`` after each chunk that comes back."""
    from ridelab.sweep import execute, executor_for

    threads = None
    if workers is not None:
        from ridelab.guards import useful_workers

        workers = useful_workers(workers, -(-plan.n // plan.chunk))  # warns where it cuts
        threads = pool_threads(workers)
    tasks = chunk_tasks(plan, args, threads)
    done = 0

    def on_done(i: int, res: ChunkResult) -> None:
        nonlocal done
        done += len(res.idx)
        report(done, label=f"{done} of {plan.n} realizations")

    if workers is not None and workers > 1:
        _check_picklable(tasks[0], workers)
        pool = _local_pool(workers, len(tasks))
    else:
        pool = executor_for(None, scheduler, tasks=len(tasks))
    with pool as ex:
        return execute(remote_chunk, tasks, executor=ex, on_done=on_done,
                       describe=lambda i: f"realizations {tasks[i].c0}.."
                                          f"{tasks[i].c0 + len(tasks[i].seeds) - 1}")  # fmt: skip
