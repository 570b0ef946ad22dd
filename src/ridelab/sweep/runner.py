"""Run independent tasks on a ``concurrent.futures.Executor``.

Sequential by default, a local process pool with ``workers=N``, or a Dask cluster with
``scheduler="tcp://HOST:PORT"`` (``dask.distributed.Client.get_executor()``). Results are
handed to ``on_done`` as each task finishes, so the caller can write them at once and an
interrupted sweep resumes where it stopped.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from typing import Any

from ridelab.errors import ParameterError

__all__ = ["executor_for", "execute"]


@contextmanager
def executor_for(workers: int | None = None, scheduler: str | None = None):
    """Context manager yielding the executor to use, or None for sequential execution.

    Parameters
    ----------
    workers : int, optional
        Number of local worker processes (> 0); None or 1 runs in this process.
    scheduler : str, optional
        Address of a Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"``; needs
        ``pip install ridelab[dask]``.
    """
    if workers is not None and (
        isinstance(workers, bool) or int(workers) != workers or workers < 1
    ):
        raise ParameterError(f"workers = {workers!r}: must be a positive integer")
    if scheduler is not None:
        try:
            from dask.distributed import Client
        except ImportError as exc:  # pragma: no cover - depends on the extra
            raise ImportError(
                "a Dask scheduler needs dask.distributed: pip install 'ridelab[dask]'"
            ) from exc
        client = Client(scheduler)
        try:
            yield client.get_executor()
        finally:
            client.close()
    elif workers and workers > 1:
        with ProcessPoolExecutor(max_workers=int(workers)) as pool:
            yield pool
    else:
        yield None


def execute(
    func: Callable[[Any], Any],
    tasks: Sequence[Any],
    *,
    executor: Executor | None = None,
    on_done: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """Run ``func(task)`` for every task; results in task order.

    ``on_done(index, result)`` is called in this process as each task finishes (in completion
    order with an executor). ``func`` and the tasks must be picklable for a process pool or a
    cluster. The first exception raised by a task is re-raised after the tasks already
    finished have been handed to ``on_done``.
    """
    results: list[Any] = [None] * len(tasks)
    if executor is None:
        for i, task in enumerate(tasks):
            results[i] = func(task)
            if on_done:
                on_done(i, results[i])
        return results
    futures = {executor.submit(func, task): i for i, task in enumerate(tasks)}
    error: BaseException | None = None
    for fut in as_completed(futures):
        i = futures[fut]
        try:
            results[i] = fut.result()
        except BaseException as exc:  # noqa: BLE001 - re-raised below, after the others
            error = error or exc
            continue
        if on_done:
            on_done(i, results[i])
    if error is not None:
        raise error
    return results
