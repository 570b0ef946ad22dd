"""One progress protocol for every long analysis.

Every entry point that can run for long takes ``progress=``:

- ``None`` or ``False`` (the default): silent — the library prints nothing;
- ``True``: a bar in a terminal or a notebook (rich), plain ``progress: ...`` lines on stderr
  every 10 % or 5 s otherwise (logs, pipes, CI);
- a callable: it receives one :class:`ProgressEvent` per step of the work, whatever the
  analysis (a Monte Carlo chunk, a sweep value, a continuation step).

An analysis reports through a :class:`Reporter`::

    with reporter(progress, "sweep_response", total=len(values), unit="values") as report:
        for i, v in enumerate(values):
            ...
            report(i + 1, label=f"frequency_hz = {v:g}")

Recipe for a new long analysis: accept ``progress: Progress = None``, open
``reporter(progress, "<function name>", total=..., unit=...)`` around the loop, and call it
after each finished step with ``done`` (same unit as ``total``) and a short ``label``. The
analysis never tests what ``progress`` is.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TextIO, TypeAlias

from ridelab.errors import ParameterTypeError

__all__ = ["ProgressEvent", "Progress", "Reporter", "reporter", "PlainLines"]


@dataclass(frozen=True)
class ProgressEvent:
    """One step of a long analysis.

    Attributes
    ----------
    task : str
        The analysis reporting, e.g. ``"monte_carlo"``, ``"sweep_response"``.
    done : float
        Work done so far, in ``unit`` (realizations, values, ...; for a continuation the
        parameter distance covered).
    total : float or None
        The whole work in the same unit; None where it is not known in advance.
    unit : str
        What ``done`` and ``total`` count.
    label : str
        What was just finished, for display (may be empty).
    elapsed_s : float
        Seconds since the analysis started reporting.
    """

    task: str
    done: float
    total: float | None
    unit: str = ""
    label: str = ""
    elapsed_s: float = 0.0

    @property
    def fraction(self) -> float | None:
        """``done / total`` in [0, 1], or None without a total."""
        if self.total is None:
            return None
        if self.total <= 0:
            return 1.0
        return min(max(self.done / self.total, 0.0), 1.0)


#: what ``progress=`` accepts
Progress: TypeAlias = bool | Callable[[ProgressEvent], object] | None


class PlainLines:
    """Progress as plain lines on a stream (stderr by default): one line each time another
    ``step`` of the work is done or ``interval_s`` has passed, and at the end."""

    def __init__(self, *, interval_s: float = 5.0, step: float = 0.1,
                 stream: TextIO | None = None) -> None:  # fmt: skip
        self.interval_s = interval_s
        self.step = step
        self.stream = stream
        self._last = time.monotonic()
        self._next = step

    def __call__(self, event: ProgressEvent) -> None:
        now = time.monotonic()
        fraction = event.fraction
        finished = fraction is not None and fraction >= 1.0
        due = fraction is not None and fraction >= self._next
        if not (due or finished or now - self._last >= self.interval_s):
            return
        if fraction is not None:
            while self._next <= fraction:
                self._next += self.step
        self._last = now
        if event.total is None:
            amount = f"{event.done:g} {event.unit}".rstrip()
        else:
            amount = f"{event.done:g}/{event.total:g} {event.unit} ({100 * (fraction or 0):.0f} %)"
        tail = f"; {event.label}" if event.label else ""
        stream = self.stream or sys.stderr
        print(f"progress: {event.task}: {amount}, {event.elapsed_s:.0f} s elapsed{tail}",
              file=stream, flush=True)  # fmt: skip


def _interactive() -> bool:
    """A terminal on stderr, or a Jupyter kernel."""
    try:
        if sys.stderr.isatty():
            return True
    except (AttributeError, ValueError):  # a closed or replaced stream
        return False
    # a running Jupyter kernel, not merely an imported ipykernel (a test suite, a script)
    ipython = sys.modules.get("IPython")
    shell = ipython.get_ipython() if ipython is not None else None
    return type(shell).__name__ == "ZMQInteractiveShell"


class Reporter:
    """Sends :class:`ProgressEvent` s of one analysis to what ``progress=`` asked for.

    Use :func:`reporter` to make one; call it with ``done`` (and optionally ``label``) after
    each step; it is a context manager that closes a bar it opened. A reporter of
    ``progress=None`` costs one attribute test per call.
    """

    def __init__(self, progress: Progress, task: str, *, total: float | None = None,
                 unit: str = "") -> None:  # fmt: skip
        if progress is not None and not isinstance(progress, bool) and not callable(progress):
            raise ParameterTypeError(
                f"progress = {progress!r} ({type(progress).__name__}): expected None, a bool "
                "or a callable taking one ridelab.progress.ProgressEvent"
            )
        self.task = task
        self.total = total
        self.unit = unit
        self._start = time.monotonic()
        self._bar: Any = None  # a rich Progress, imported when first drawn
        self._bar_task: Any = None
        self._sink: Callable[[ProgressEvent], object] | None
        if progress is None or progress is False:
            self._sink = None
        elif progress is True:
            self._sink = self._draw if _interactive() else PlainLines()
        else:
            self._sink = progress

    @property
    def active(self) -> bool:
        """Whether anything listens (the analysis may skip work done only for display)."""
        return self._sink is not None

    def __call__(self, done: float, *, label: str = "", total: float | None = None) -> None:
        if self._sink is None:
            return
        if total is not None:
            self.total = total
        self._sink(ProgressEvent(self.task, done, self.total, self.unit, label,
                                 time.monotonic() - self._start))  # fmt: skip

    def _draw(self, event: ProgressEvent) -> None:
        if self._bar is None:
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(transient=True)
            self._bar.start()
            self._bar_task = self._bar.add_task(event.task, total=event.total)
        self._bar.update(self._bar_task, completed=event.done, total=event.total,
                         description=event.label or event.task)  # fmt: skip

    def close(self) -> None:
        """Stop a bar this reporter drew (idempotent)."""
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

    def __enter__(self) -> Reporter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def reporter(progress: Progress, task: str, *, total: float | None = None,
             unit: str = "") -> Reporter:  # fmt: skip
    """A :class:`Reporter` for ``progress=`` of the analysis ``task``.

    Parameters
    ----------
    progress : None, bool or callable
        What the user passed: None/False silent, True a bar or plain lines, a callable that
        takes one :class:`ProgressEvent`.
    task : str
        The analysis' name (its function name).
    total : float, optional
        The whole work in ``unit``; None when unknown.
    unit : str
        What the counts count ("realizations", "values", ...).

    Raises
    ------
    ParameterTypeError
        ``progress`` is none of these.

    Examples
    --------
    >>> events = []
    >>> with reporter(events.append, "demo", total=4, unit="steps") as report:
    ...     for i in range(4):
    ...         report(i + 1, label=f"step {i}")
    >>> events[-1].done, events[-1].total, events[-1].fraction
    (4, 4, 1.0)
    """
    return Reporter(progress, task, total=total, unit=unit)
