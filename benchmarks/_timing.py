"""Timing helper of the benchmarks: ratios from interleaved rounds.

Timing one function for all its rounds and then the other lets a drift of the machine (clock,
a neighbour's load, the allocator's state) land on one side of the ratio; alternating the
functions round by round exposes both to the same conditions.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def interleaved_rounds(fns: dict[str, Callable[[], object]], rounds: int,
                       warmup: int = 2) -> dict[str, list[float]]:  # fmt: skip
    """``{name: [seconds of each timed round]}``, the functions called in turn in every round
    (after ``warmup`` untimed rounds): the per-round times, for a quantity fitted round by
    round (a scaling exponent) and its range over the rounds."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for r in range(warmup + rounds):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            if r >= warmup:
                times[name].append(time.perf_counter() - t0)
    return times


def interleaved(fns: dict[str, Callable[[], object]], rounds: int, warmup: int = 2):
    """``{name: (min, median)}`` seconds of each function, the functions called in turn in
    every round (after ``warmup`` untimed rounds)."""
    times = interleaved_rounds(fns, rounds, warmup)
    return {name: (float(np.min(t)), float(np.median(t))) for name, t in times.items()}
