"""Cost guards: every analysis estimates its memory (and, where it can, its run time) before
it allocates, and refuses a request above the limit with the estimate in the message.

A neutral module below the analyses (it imports nothing of ridelab's but :mod:`ridelab.errors`).

- :func:`check_cost` is the one refusal: a :class:`~ridelab.errors.CostError` naming the
  analysis, the estimate, the limit and the three ways to run it anyway — ``force=True`` (Python),
  ``--force`` (command line), ``force = true`` (scenario section) — or the environment variables
  that raise the limits.
- The memory limit is ``RIDELAB_MEMORY_LIMIT`` (bytes, or with a suffix ``K``, ``M``, ``G``,
  ``T``: powers of 1024), by default :data:`MEMORY_FRACTION` of the physical memory; the time
  limit is ``RIDELAB_TIME_LIMIT`` (s), by default :data:`DEFAULT_TIME_LIMIT`.
- :func:`allow_costly` lifts the guards for the code inside it (what ``--force`` and
  ``force = true`` do for analyses that take no ``force`` keyword themselves).
- :func:`useful_workers` caps a worker count at the number that can do any work.
- The ``*_bytes`` and ``*_cost`` helpers are the estimates of each analysis (bytes of the arrays
  that scale with the request; seconds from a conservative operation rate).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import re
import warnings
from collections.abc import Iterator

from ridelab.errors import CostError, ParameterError

__all__ = [
    "MEMORY_FRACTION",
    "DEFAULT_TIME_LIMIT",
    "FLOP_RATE",
    "memory_limit",
    "time_limit",
    "physical_memory",
    "allow_costly",
    "forced",
    "check_cost",
    "allowed_cost_note",
    "useful_workers",
    "basins_bytes",
    "periodic_bytes",
    "sweep_bytes",
    "frequency_response_bytes",
    "harmonic_balance_cost",
    "monte_carlo_bytes",
]

#: share of the physical memory an analysis may ask for without ``force``
MEMORY_FRACTION = 0.25
#: default run-time limit of one analysis, s (RIDELAB_TIME_LIMIT overrides it)
DEFAULT_TIME_LIMIT = 1800.0
#: operations per second assumed by the run-time estimates (one core, conservative), 1/s
FLOP_RATE = 2e9
#: worker processes per CPU that can still do useful work (hyper-threads, I/O waits)
WORKERS_PER_CPU = 2

_FORCED: contextvars.ContextVar[bool] = contextvars.ContextVar("ridelab_forced", default=False)
_SUFFIX = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
_HOW = ("pass force=True (Python, or run it inside ridelab.guards.allow_costly()), --force "
        "(command line) or force = true (the scenario section) to run it anyway")  # fmt: skip


def physical_memory() -> float:
    """The machine's physical memory, bytes (8 GiB where the system does not say)."""
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - non-POSIX
        return 8.0 * 2**30


def _env_amount(name: str, *, suffixes: bool) -> float | None:
    text = os.environ.get(name, "").strip()
    if not text:
        return None
    pattern = r"(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?)\s*([KMGT]?)(?:i?B)?" if suffixes else \
        r"(\d+(?:\.\d*)?(?:[eE][+-]?\d+)?)()"  # fmt: skip
    m = re.fullmatch(pattern, text, flags=re.IGNORECASE)
    value = float(m.group(1)) * _SUFFIX[m.group(2).upper()] if m else 0.0
    if not m or not value > 0 or value == float("inf"):
        form = "bytes, e.g. 4G or 4294967296" if suffixes else "seconds, e.g. 600"
        raise ParameterError(f"{name} = {text[:40]!r}: must be a positive amount of {form}")
    return value


def memory_limit() -> float:
    """Bytes an analysis may allocate without ``force``: ``RIDELAB_MEMORY_LIMIT`` (``4G``,
    ``512M``, ``1e9``), else :data:`MEMORY_FRACTION` of :func:`physical_memory`."""
    value = _env_amount("RIDELAB_MEMORY_LIMIT", suffixes=True)
    return MEMORY_FRACTION * physical_memory() if value is None else value


def time_limit() -> float:
    """Seconds an analysis may be estimated to run without ``force``: ``RIDELAB_TIME_LIMIT``,
    else :data:`DEFAULT_TIME_LIMIT`."""
    value = _env_amount("RIDELAB_TIME_LIMIT", suffixes=False)
    return DEFAULT_TIME_LIMIT if value is None else value


@contextlib.contextmanager
def allow_costly(enabled: bool = True) -> Iterator[None]:
    """Lift the cost guards inside the block (what ``--force`` and ``force = true`` do).

    Parameters
    ----------
    enabled : bool
        Whether to lift them (False: the block runs guarded, as outside).
    """
    token = _FORCED.set(bool(enabled) or _FORCED.get())
    try:
        yield
    finally:
        _FORCED.reset(token)


def forced() -> bool:
    """Whether the code runs inside :func:`allow_costly`."""
    return _FORCED.get()


def _gib(b: float) -> str:
    return f"{b / 2**30:.3g} GiB"


def allowed_cost_note() -> str:
    """How to run a refused request anyway (the end of every refusal)."""
    return _HOW


def check_cost(what: str, bytes_needed: float, seconds_estimate: float | None = None, *,
               force: bool = False, limit: float | None = None,
               seconds_limit: float | None = None, detail: str = "") -> None:  # fmt: skip
    """Refuse a request whose estimate exceeds the limits, before anything is allocated.

    Parameters
    ----------
    what : str
        The analysis and the argument that sets the size, e.g. ``"basins: a 2000 × 2000 grid"``.
    bytes_needed : float
        Estimated peak memory of the arrays that scale with the request, bytes.
    seconds_estimate : float, optional
        Estimated run time, s (None: not estimated).
    force : bool
        Run whatever the estimate (also implied inside :func:`allow_costly`).
    limit : float, optional
        Memory limit, bytes (default :func:`memory_limit`).
    seconds_limit : float, optional
        Run-time limit, s (default :func:`time_limit`).
    detail : str
        How to make the request smaller, appended to the message.

    Raises
    ------
    CostError
        An estimate is above its limit and ``force`` is not given; the message has the
        estimate, the limit and how to raise it.
    """
    if force or forced():
        return
    problems = []
    mem = memory_limit() if limit is None else float(limit)
    if bytes_needed > mem:
        problems.append(
            f"needs about {_gib(bytes_needed)} of memory (limit {_gib(mem)}: "
            "RIDELAB_MEMORY_LIMIT, default a quarter of the physical memory)"
        )
    if seconds_estimate is not None:
        tmax = time_limit() if seconds_limit is None else float(seconds_limit)
        if seconds_estimate > tmax:
            problems.append(
                f"would run about {seconds_estimate:.3g} s (limit {tmax:g} s: "
                "RIDELAB_TIME_LIMIT)"
            )
    if problems:
        tail = f"; {detail}" if detail else ""
        raise CostError(f"{what}: refused, it {' and '.join(problems)}{tail}; {_HOW}")


def useful_workers(requested: int | None, tasks: int, *, cpus: int | None = None) -> int:
    """The number of workers worth starting: ``min(requested, tasks, WORKERS_PER_CPU × cpus)``,
    at least 1, with a :class:`RuntimeWarning` when ``requested`` is cut.

    Parameters
    ----------
    requested : int or None
        Workers asked for (None: one per CPU).
    tasks : int
        Tasks to run (a worker beyond that many would idle).
    cpus : int, optional
        CPUs available (default those this process may run on).
    """
    if cpus is None:
        try:
            cpus = len(os.sched_getaffinity(0))
        except AttributeError:  # pragma: no cover - not Linux
            cpus = os.cpu_count() or 1
    cap = max(1, min(int(tasks), WORKERS_PER_CPU * max(int(cpus), 1)))
    if requested is None:
        return max(1, min(int(tasks), int(cpus)))
    if requested > cap:
        why = (f"there are {tasks} tasks" if tasks <= WORKERS_PER_CPU * cpus
               else f"{cpus} CPUs run at most {WORKERS_PER_CPU * cpus} useful workers")  # fmt: skip
        warnings.warn(f"workers = {requested}: capped at {cap} ({why})", RuntimeWarning,
                      stacklevel=2)  # fmt: skip
        return cap
    return max(1, int(requested))


# --- the estimates of the analyses ---------------------------------------------------------


def basins_bytes(n_points: int, n_x: int, record_periods: int) -> float:
    """Peak memory of :func:`ridelab.basins`, bytes: the initial states and the sections
    ``(n_points, record_periods, n_x)`` of the batch with their normalized and selected copies
    (four in all; measured with tracemalloc: 5.4 MB for 30 × 30 points of 64 periods of the
    bifurcation quarter car, estimated 7.4 MB), and the labels."""
    return 8.0 * n_points * (2 * n_x + 4 * record_periods * n_x + 2)


def periodic_bytes(n_periods_recorded: int, samples_per_period: int, n_quantities: int,
                   n_x: int) -> float:  # fmt: skip
    """Peak memory of one periodic steady state, bytes: the recorded history of the states
    and the outputs (``record_periods × samples_per_period`` samples each), its quantity-major
    copy, the tangent history and the spectra (four copies in all; measured with tracemalloc:
    10.6 MB for 200 periods of 200 samples of the bifurcation quarter car, estimated 17 MB)."""
    samples = float(n_periods_recorded) * samples_per_period
    return 8.0 * samples * (4 * n_quantities + 2 * n_x)


def sweep_bytes(n_values: int, record_periods: int, n_x: int, n_quantities: int,
                n_harmonics: int, directions: int = 1) -> float:  # fmt: skip
    """Memory of the per-value fields of :func:`ridelab.sweep_response`, bytes: the Poincaré
    sections ``(n_values, record_periods, n_x)``, the harmonics and statistics of every
    quantity, per direction (and the result's copy of them)."""
    per_value = record_periods * n_x + n_quantities * (n_harmonics + 1 + 4) + 2 * n_x + 8
    return 2 * 8.0 * directions * n_values * per_value


def frequency_response_bytes(n_f: int, n_x: int, n_outputs: int, n_inputs: int,
                             n_excitations: int | None = None) -> float:  # fmt: skip
    """Peak memory of a pseudo-excitation (PEM) response on ``n_f`` frequencies, bytes: the
    complex pseudo-excitations ``(n_f, m, 2 n_inputs)`` (``m`` of them: 1 for one track, else
    at most ``n_inputs``), the modal responses and their work arrays ``(n_f·m, n_x)``, the
    pseudo-responses and PSDs of the outputs (measured with tracemalloc: 6.1 MB for 20 000
    frequencies of a quarter car, estimated 12 MB)."""
    m = max(n_inputs if n_excitations is None else n_excitations, 1)
    per_f = m * (2 * n_inputs + 3 * n_x + 2 * n_outputs) * 16 + 8 * n_outputs * 4
    return float(n_f) * per_f


def harmonic_balance_cost(n_x: int, harmonics: int, n_time: int, max_iter: int,
                          points: int = 1) -> tuple[float, float]:  # fmt: skip
    """``(bytes, seconds)`` of harmonic balance with ``H`` harmonics.

    Memory: the Jacobian of the ``n = (2H + 1)·n_x`` Fourier unknowns with its LU and assembly
    copies (six in all: measured with tracemalloc 10.9 MB at H = 64 on the bifurcation quarter
    car, estimated 13 MB), the AFT samples ``N × n_x`` of the state and its Jacobian
    ``N × n_x²``. Time: ``max_iter`` Newton iterations of an LU (``2n³/3`` operations) and a
    Jacobian assembly (``4 N n_x n``) per orbit, over ``points`` orbits, at :data:`FLOP_RATE`
    (an upper bound: 1.4 s estimated for 0.9 s measured at H = 64, 87 s for 20 s at H = 256).
    """
    n = (2.0 * harmonics + 1.0) * n_x
    nbytes = 8.0 * (6 * n * n + 4 * n_time * n_x * n_x + 4 * n_time * n_x)
    ops = max_iter * points * (2.0 / 3.0 * n**3 + 4.0 * n_time * n_x * n)
    return nbytes, ops / FLOP_RATE


#: Python objects per realization of a Monte Carlo run: its SeedSequence (~400 bytes measured
#: with tracemalloc, numpy 2), the row of its statistics and their copies in the result
SEED_BYTES = 420.0


def monte_carlo_bytes(n: int, n_outputs: int, chunk_bytes: float) -> float:
    """Peak memory of :func:`ridelab.monte_carlo`, bytes: every array that scales with the
    realizations — their seed sequences, the per-realization statistics ``(n, n_out, 3)``, the
    failure flags, and the result's samples (good-realization copies of the statistics, RMS and
    mean samples, the interval work arrays: twelve floats per output) — plus the chunks in
    flight (``chunk_bytes``)."""
    return float(n) * (SEED_BYTES + 1 + 8.0 * 12 * n_outputs) + chunk_bytes
