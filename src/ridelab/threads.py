"""Thread limits shared by the analyses (a neutral module below them).

The frequency-domain and harmonic-balance solves work on small matrices (a few to a few hundred
rows) for which threaded BLAS is slower than one thread and competes with numba's threads;
:func:`one_blas_thread` limits BLAS for the duration of one analysis (threadpoolctl).
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator
from typing import ParamSpec, TypeVar

__all__ = ["one_blas_thread", "with_one_blas_thread"]

_P = ParamSpec("_P")
_R = TypeVar("_R")


@functools.lru_cache(maxsize=1)
def _controller():
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return None
    return ThreadpoolController()


_LIMITED = threading.local()


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Context manager limiting BLAS to one thread (no-op without threadpoolctl).

    The library scan of threadpoolctl is done once per process (cached controller); nested
    uses inside an active limit cost nothing (the equivalent linearization holds one limit
    over all its iterations).
    """
    ctl = _controller()
    depth: int = getattr(_LIMITED, "depth", 0)
    if ctl is None or depth > 0:
        _LIMITED.depth = depth + 1
        try:
            yield
        finally:
            _LIMITED.depth -= 1
        return
    with ctl.limit(limits=1, user_api="blas"):
        _LIMITED.depth = 1
        try:
            yield
        finally:
            _LIMITED.depth = 0


def with_one_blas_thread(fn: Callable[_P, _R]) -> Callable[_P, _R]:
    """Decorator: run ``fn`` inside :func:`one_blas_thread`."""

    @functools.wraps(fn)
    def wrapper(*args: _P.args, **kwargs: _P.kwargs) -> _R:
        with one_blas_thread():
            return fn(*args, **kwargs)

    return wrapper
