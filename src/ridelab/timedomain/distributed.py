"""One :func:`ridelab.monte_carlo` ensemble spread over a Dask cluster (``scheduler=``).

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
"""

from __future__ import annotations

import threading
import uuid
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

from ridelab.timedomain.chunks import ChunkResult, numba_threads, run_chunk, threadsafe_numba

__all__ = ["ChunkTask", "chunk_tasks", "remote_chunk", "run_distributed"]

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
    the chunk's first realization ``c0`` and its realizations' child seeds."""

    token: str
    args: dict
    c0: int
    seeds: tuple


def chunk_tasks(plan, args: dict) -> list[ChunkTask]:
    """The tasks of ``plan``'s chunks, in chunk order; ``args`` are the keywords of
    :func:`ridelab.timedomain.plan.make_plan` the plan was made from (the transient to
    discard is pinned to the client's, so a worker's LAPACK cannot round it differently)."""
    token = uuid.uuid4().hex
    args = dict(args, discard=plan.keep_from * plan.dt, force=True, threads=1)
    tasks = []
    for c0 in range(0, plan.n, plan.chunk):
        c1 = min(plan.n, c0 + plan.chunk)
        tasks.append(ChunkTask(token, args, c0, tuple(plan.children[c0:c1])))
    return tasks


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
    if threadsafe_numba():
        return run_chunk(plan, idx, workers=numba_threads(), buffers=buffers)
    with _KERNEL_LOCK:
        return run_chunk(plan, idx, workers=numba_threads(), buffers=buffers)


def run_distributed(plan, args: dict, scheduler, report) -> Sequence[ChunkResult]:
    """The chunk results of ``plan`` computed on the Dask cluster ``scheduler`` (an address,
    a ``Client`` or a cluster object), in chunk order; ``report(done, label=)`` after each
    chunk that comes back."""
    from ridelab.sweep import execute, executor_for

    tasks = chunk_tasks(plan, args)
    done = 0

    def on_done(i: int, res: ChunkResult) -> None:
        nonlocal done
        done += len(res.idx)
        report(done, label=f"{done} of {plan.n} realizations")

    with executor_for(None, scheduler, tasks=len(tasks)) as ex:
        return execute(remote_chunk, tasks, executor=ex, on_done=on_done,
                       describe=lambda i: f"realizations {tasks[i].c0}.."
                                          f"{tasks[i].c0 + len(tasks[i].seeds) - 1}")  # fmt: skip
