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

import ctypes
import multiprocessing
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any

from ridelab.errors import ParameterError, WorkerDiedError, excerpt
from ridelab.guards import useful_workers

__all__ = [
    "check_scheduler_address",
    "executor_for",
    "execute",
    "sigterm_as_interrupt",
]

#: seconds a terminated worker gets to exit before it is killed
_JOIN_TIMEOUT_S = 5.0
#: seconds between two looks of a worker's watchdog at its parent
_WATCH_INTERVAL_S = 0.2
#: ``prctl`` option: the signal a process gets when its parent dies (Linux)
_PR_SET_PDEATHSIG = 1
#: worker side: where a worker reports ``(task index, pid)`` as it starts a task
_started_queue: Any = None


def _check_workers(workers) -> None:
    if workers is not None and (
        isinstance(workers, bool)
        or not isinstance(workers, int | float)
        or int(workers) != workers
        or workers < 1
    ):
        raise ParameterError(f"workers = {workers!r}: must be a positive integer")


def _worker_init(parent: int, started: Any = None) -> None:
    """Pool-worker start-up: Ctrl-C reaches the whole process group, but only the parent
    decides what an interrupt means; SIGTERM keeps its default (terminate at once). The
    worker dies with its parent (:func:`_die_with_parent`), even after a ``kill -9``."""
    global _started_queue
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _started_queue = started
    _die_with_parent(parent)


def _die_with_parent(parent: int) -> None:
    """End this process when ``parent`` (the pid of the process that owns the pool) dies.

    On Linux the kernel sends SIGKILL at once (``prctl(PR_SET_PDEATHSIG)``); everywhere a
    daemon thread also looks every :data:`_WATCH_INTERVAL_S` s whether this process was
    re-parented (its parent died: the parent pid changes) or ``parent`` is gone, and then
    leaves with ``os._exit`` (no clean-up: the parent's results are what counts)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no usable libc
            pass
    ppid = os.getppid()
    if not _parent_alive(parent, ppid):  # died before the signal was armed
        os._exit(1)
    threading.Thread(
        target=_watch_parent, args=(parent, ppid), daemon=True, name="ridelab-watchdog"
    ).start()


def _parent_alive(parent: int, ppid: int) -> bool:
    if os.getppid() != ppid or os.getppid() == 1:
        return False
    if parent == ppid:
        return True
    try:  # a fork server in between: look at the owner itself
        os.kill(parent, 0)
    except ProcessLookupError:
        return False
    except OSError:  # pragma: no cover - exists, not ours to signal
        return True
    return True


def _watch_parent(parent: int, ppid: int) -> None:
    while _parent_alive(parent, ppid):
        time.sleep(_WATCH_INTERVAL_S)
    os._exit(1)


def _tracked(func: Callable[[Any], Any], index: int, task: Any) -> Any:
    """``func(task)`` in a pool worker, first reporting that task ``index`` started here."""
    if _started_queue is not None:
        _started_queue.put((index, os.getpid()))
    return func(task)


def pool_start_method() -> str | None:
    """How a local pool's workers must start: None (this platform's default) where that is
    safe, else ``"forkserver"`` (``"spawn"`` without it): once numba's parallel kernels have run
    in this process on a threading layer other than tbb, a forked child that runs one aborts
    ("fork() called from a process already using GNU OpenMP"). Workers started fresh need the
    tasks' functions importable (module level) and a script's ``if __name__ == "__main__":``
    guard, as any such pool does."""
    default = multiprocessing.get_start_method(allow_none=True)  # None: not fixed yet
    if (default or multiprocessing.get_all_start_methods()[0]) != "fork":
        return None
    numba = sys.modules.get("numba")
    if numba is None:  # numba not even imported: no parallel kernel has run
        return None
    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel kernel has run in this process: forking is safe
        return None
    if layer == "tbb":
        return None
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


class _Pool(ProcessPoolExecutor):
    """A local process pool whose workers die with this process and report which task each
    one started (so that a worker killed by a signal can be named by its task); its workers
    start as :func:`pool_start_method` says."""

    def __init__(self, workers: int):
        context = multiprocessing.get_context(pool_start_method())
        self.started = context.SimpleQueue()
        self.spawned: dict[int, Any] = {}
        super().__init__(
            max_workers=workers,
            mp_context=context,
            initializer=_worker_init,
            initargs=(os.getpid(), self.started),
        )

    def _spawn_process(self):  # CPython's hook (3.9+): keep every worker, to read exit codes
        super()._spawn_process()  # type: ignore[misc]
        self.spawned.update(getattr(self, "_processes", None) or {})

    def killed_pids(self) -> set[int]:
        """The workers that ended by a signal other than the SIGTERM of a pool clean-up."""
        killed = set()
        for pid, proc in list(self.spawned.items()):
            proc.join(_JOIN_TIMEOUT_S)
            if proc.exitcode not in (None, 0, -signal.SIGTERM):
                killed.add(pid)
        return killed

    def started_tasks(self) -> dict[int, int]:
        """``{task index: worker pid}`` of every task a worker reported starting so far."""
        found: dict[int, int] = {}
        try:
            while not self.started.empty():
                index, pid = self.started.get()
                found[index] = pid
        except (OSError, EOFError, ValueError):  # pragma: no cover - a half-written report
            pass
        return found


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
    pool = _Pool(workers)
    try:
        yield pool
        pool.shutdown(wait=True)
    except BaseException:  # an interrupt included, also one during the shutdown
        _terminate(pool)
        raise


#: the transports of a Dask scheduler address (``distributed.comm``)
_SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
#: an in-process scheduler (``LocalCluster(processes=False)``): no network at all
_INPROC = re.compile(r"inproc://[A-Za-z0-9_.:/\[\]-]{1,300}")
_LABEL = r"[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?"
_HOST = re.compile(rf"\[[0-9A-Fa-f:.]+\]|{_LABEL}(?:\.{_LABEL})*")


def check_scheduler_address(address: Any, *, name: str = "scheduler") -> str:
    """Check the syntax of a Dask scheduler address and return it.

    Parameters
    ----------
    address : str
        ``SCHEME://HOST[:PORT]``: ``SCHEME`` one of tcp, tls, ws, wss, ucx; ``HOST`` a host
        name, an IPv4 address or ``[IPv6]`` (at most 253 characters); ``PORT`` 1-65535
        (Dask's default 8786 if left out). ``inproc://...`` (a cluster in this process,
        ``LocalCluster(processes=False)``) is accepted too.
    name : str
        How the message names the setting (e.g. ``"sweep.scheduler"``).

    Returns
    -------
    str
        The address, unchanged.

    Raises
    ------
    ParameterError
        Naming the setting, an excerpt of the value and the rule.

    Examples
    --------
    >>> check_scheduler_address("tcp://10.0.0.5:8786")
    'tcp://10.0.0.5:8786'
    """
    rule = (
        "must be a Dask scheduler address SCHEME://HOST[:PORT] (SCHEME tcp, tls, ws, wss or "
        "ucx; PORT 1-65535), e.g. tcp://10.0.0.5:8786"
    )
    if not isinstance(address, str):
        raise ParameterError(f"{name} = {excerpt(address)}: {rule}")
    if _INPROC.fullmatch(address):
        return address
    scheme, sep, rest = address.partition("://")
    host, port = rest, ""
    if rest.count(":") == 1 or (rest.startswith("[") and "]:" in rest):
        host, _, port = rest.rpartition(":")
    ok = (
        sep == "://"
        and scheme in _SCHEMES
        and len(host) <= 253
        and _HOST.fullmatch(host) is not None
        and (not port or (port.isdigit() and len(port) <= 5 and 1 <= int(port) <= 65535))
        and not rest.endswith(":")
    )
    if not ok:
        raise ParameterError(f"{name} = {excerpt(address)}: {rule}")
    return address


@contextmanager
def _dask_executor(scheduler: Any) -> Iterator[Executor]:
    """An executor on a Dask cluster: ``scheduler`` is an address (a client is connected and
    closed here), a ``dask.distributed.Client`` (used as it is, left open) or a cluster
    object such as ``LocalCluster`` (a client is connected to it and closed here)."""
    if hasattr(scheduler, "get_executor"):  # a Client: the caller's, left open
        yield scheduler.get_executor()
        return
    if isinstance(scheduler, str):
        check_scheduler_address(scheduler)
    elif not hasattr(scheduler, "scheduler_address"):
        raise ParameterError(
            f"scheduler = {excerpt(scheduler)}: must be an address tcp://HOST:PORT, a "
            "dask.distributed.Client or a Dask cluster object"
        )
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
def executor_for(workers: int | None = None, scheduler: Any = None, *,
                 tasks: int | None = None):
    """Context manager yielding the executor to use, or None for sequential execution.

    Parameters
    ----------
    workers : int, optional
        Number of local worker processes (> 0); None or 1 runs in this process. The workers
        die with this process, even after a ``kill -9`` of it.
    scheduler : str, dask.distributed.Client or Dask cluster, optional
        Address of a Dask scheduler, e.g. ``"tcp://10.0.0.5:8786"`` (checked by
        :func:`check_scheduler_address`), a connected ``Client`` (used, not closed) or a
        cluster object such as ``LocalCluster``; needs ``pip install ridelab[dask]``. Dask
        exchanges pickles: connect only to a scheduler you trust (docs: "Sweeps").
    tasks : int, optional
        The number of tasks to run: a local pool starts at most as many workers as are
        useful (:func:`ridelab.guards.useful_workers`, a warning when it cuts ``workers``).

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
        if tasks is not None:
            workers = useful_workers(int(workers), tasks)
        with _local_pool(int(workers)) as pool:
            yield pool
    else:
        yield None


def _cancel(futures) -> None:
    for fut in futures:
        fut.cancel()


def _collect(
    futures: dict[Future, int], results: list[Any], on_done: Callable[[int, Any], None] | None
) -> set[int]:
    """Hand each result to ``on_done`` as it comes; re-raise the first task error after the
    others; return the indices of the tasks lost to a broken pool (a worker died)."""
    error: BaseException | None = None
    broken: set[int] = set()
    for fut in as_completed(futures):
        i = futures[fut]
        try:
            results[i] = fut.result()
        except BrokenProcessPool:
            broken.add(i)
            continue
        except Exception as exc:  # noqa: BLE001 - re-raised below, after the others
            error = error or exc
            continue
        if on_done:
            on_done(i, results[i])
    if error is not None:
        raise error
    return broken


def _worker_died(
    executor: Executor, broken: set[int], n_done: int, describe: Callable[[int], str]
) -> WorkerDiedError:
    """One line for a pool broken by a dead worker, naming the task(s) it was running."""
    started, killed = {}, set()
    if isinstance(executor, _Pool):
        started, killed = executor.started_tasks(), executor.killed_pids()
    running = sorted(i for i in started if i in broken) or sorted(broken)
    running = [i for i in running if started.get(i) in killed] or running
    names = [describe(i) for i in running[:3]]
    more = f" and {len(running) - 3} more" if len(running) > 3 else ""
    which = names[0] if len(names) == 1 else "one of: " + "; ".join(names) + more
    err = WorkerDiedError(
        f"a worker process died abruptly (killed by a signal such as SIGKILL, or by the "
        f"out-of-memory killer) while running {which}; {n_done} finished tasks are kept, "
        "rerun to resume"
    )
    err.tasks = tuple(running)
    return err


def execute(
    func: Callable[[Any], Any],
    tasks: Sequence[Any],
    *,
    executor: Executor | None = None,
    on_done: Callable[[int, Any], None] | None = None,
    describe: Callable[[int], str] | None = None,
) -> list[Any]:
    """Run ``func(task)`` for every task; results in task order.

    ``on_done(index, result)`` is called in this process as each task finishes (in completion
    order with an executor). ``func`` and the tasks must be picklable for a process pool or a
    cluster. The first exception raised by a task is re-raised after the tasks already
    finished have been handed to ``on_done``. A ``KeyboardInterrupt`` cancels every task not
    yet started and propagates at once.

    Raises
    ------
    WorkerDiedError
        When a worker process of a local pool died (SIGKILL, the out-of-memory killer): one
        line naming the task it ran (``describe(index)``, default ``"task <index>"``), after
        every task finished before has been handed to ``on_done``.
    """
    results: list[Any] = [None] * len(tasks)
    if executor is None:
        for i, task in enumerate(tasks):
            results[i] = func(task)
            if on_done:
                on_done(i, results[i])
        return results
    futures: dict[Future, int] = {}
    n_done = 0

    def done(i: int, result: Any) -> None:
        nonlocal n_done
        n_done += 1
        if on_done:
            on_done(i, result)

    try:
        for i, task in enumerate(tasks):
            if isinstance(executor, _Pool):
                futures[executor.submit(_tracked, func, i, task)] = i
            else:
                futures[executor.submit(func, task)] = i
        broken = _collect(futures, results, done)
    except BrokenProcessPool:  # the pool broke while tasks were being submitted
        broken = {i for f, i in futures.items() if not f.done() or f.exception() is not None}
        broken |= set(range(len(futures), len(tasks)))
    except KeyboardInterrupt:
        _cancel(futures)
        raise
    if broken:
        raise _worker_died(executor, broken, n_done, describe or (lambda i: f"task {i}"))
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
