"""Run independent tasks on a ``concurrent.futures.Executor``.

Sequential by default, a local process pool with ``workers=N``, or a Dask cluster with
``scheduler="tcp://HOST:PORT"`` (``dask.distributed.Client.get_executor()``). Results are
handed to ``on_done`` as each task finishes, so the caller can write them at once and an
interrupted sweep resumes where it stopped.

Interrupts (Ctrl-C, or SIGTERM inside :func:`sigterm_as_interrupt`) cancel the queued tasks and
terminate the pool's worker processes before ``KeyboardInterrupt`` propagates: no worker
outlives the run, and none keeps writing results after it.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from typing import Any

from ridelab.errors import ParameterError

__all__ = ["executor_for", "execute", "sigterm_as_interrupt"]

#: seconds a terminated worker gets to exit before it is killed
_JOIN_TIMEOUT_S = 5.0


def _check_workers(workers) -> None:
    if workers is not None and (
        isinstance(workers, bool)
        or not isinstance(workers, int | float)
        or int(workers) != workers
        or workers < 1
    ):
        raise ParameterError(f"workers = {workers!r}: must be a positive integer")


def _worker_init() -> None:
    """Pool-worker start-up: Ctrl-C reaches the whole process group, but only the parent
    decides what an interrupt means; SIGTERM keeps its default (terminate at once)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _terminate(pool: ProcessPoolExecutor) -> None:
    """Cancel what is queued and end the pool's worker processes now (not after their task)."""
    # ProcessPoolExecutor.terminate_workers() exists from Python 3.14 on; before, the worker
    # processes are only reachable through the private ``_processes`` mapping.
    if hasattr(pool, "terminate_workers"):  # pragma: no cover - Python >= 3.14
        pool.terminate_workers()
        return
    mapping = getattr(pool, "_processes", None) or {}  # filled in place as workers start
    manager = getattr(pool, "_executor_manager_thread", None)
    pool.shutdown(wait=False, cancel_futures=True)
    ended: set[int] = set()
    for _ in range(4):  # a worker may still be starting: look again until none is new
        new = [p for pid, p in list(mapping.items()) if pid not in ended]
        if not new:
            break
        for proc in new:
            if proc.is_alive():
                proc.terminate()
        for proc in new:
            proc.join(_JOIN_TIMEOUT_S)
            if proc.is_alive():  # pragma: no cover - a worker ignoring SIGTERM
                proc.kill()
                proc.join()
            ended.add(proc.pid)
    # the pool's manager thread also reaps the workers it sees die: until it is done, a reaped
    # worker can still look alive to this thread (waitpid then fails and is read as "running")
    if manager is not None and manager is not threading.current_thread():
        manager.join(_JOIN_TIMEOUT_S)


@contextmanager
def _local_pool(workers: int) -> Iterator[ProcessPoolExecutor]:
    pool = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init)
    try:
        yield pool
        pool.shutdown(wait=True)
    except BaseException:  # an interrupt included, also one during the shutdown
        _terminate(pool)
        raise


@contextmanager
def _dask_executor(scheduler: str) -> Iterator[Executor]:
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

    Notes
    -----
    If the block raises (an interrupt included), a local pool's queued tasks are cancelled and
    its workers terminated before the exception propagates; otherwise the pool is shut down
    after its tasks.
    """
    _check_workers(workers)
    if scheduler is not None:
        with _dask_executor(scheduler) as ex:
            yield ex
    elif workers and workers > 1:
        with _local_pool(int(workers)) as pool:
            yield pool
    else:
        yield None


def _cancel(futures) -> None:
    for fut in futures:
        fut.cancel()


def _collect(
    futures: dict[Future, int], results: list[Any], on_done: Callable[[int, Any], None] | None
) -> None:
    error: BaseException | None = None
    for fut in as_completed(futures):
        i = futures[fut]
        try:
            results[i] = fut.result()
        except Exception as exc:  # noqa: BLE001 - re-raised below, after the others
            error = error or exc
            continue
        if on_done:
            on_done(i, results[i])
    if error is not None:
        raise error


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
    finished have been handed to ``on_done``. A ``KeyboardInterrupt`` cancels every task not
    yet started and propagates at once.
    """
    results: list[Any] = [None] * len(tasks)
    if executor is None:
        for i, task in enumerate(tasks):
            results[i] = func(task)
            if on_done:
                on_done(i, results[i])
        return results
    futures: dict[Future, int] = {}
    try:
        for i, task in enumerate(tasks):
            futures[executor.submit(func, task)] = i
        _collect(futures, results, on_done)
    except KeyboardInterrupt:
        _cancel(futures)
        raise
    return results


def _raise_interrupt(signum, frame) -> None:
    raise KeyboardInterrupt(f"terminated by signal {signal.Signals(signum).name}")


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises ``KeyboardInterrupt`` like Ctrl-C does, so that the
    same clean-up runs (queued tasks cancelled, workers terminated, partial results kept).

    Only the main thread can install signal handlers; elsewhere the block runs unchanged.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
