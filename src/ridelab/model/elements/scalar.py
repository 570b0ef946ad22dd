"""Scalar helpers that compiled laws share (a law written once, called by several laws).

A compiled law (:mod:`ridelab.model.elements.registry`) is a plain function that numba
compiles; a plain function it calls would stop numba ("untyped global name"). A helper
decorated with :func:`scalar_helper` is called like the plain function from Python (on scalars
or, where it has no branch on its inputs, on arrays) and is compiled as an inlined numba
function when a compiled law that calls it is compiled. The model layer imports numba only
then (never at import time).
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

__all__ = ["ScalarHelper", "scalar_helper", "law_source"]


class ScalarHelper:
    """A scalar function that compiled laws may call (see the module docstring).

    Parameters
    ----------
    func : callable
        The plain Python function (its source is the one definition).
    """

    def __init__(self, func: Callable) -> None:
        self.py_func = func
        self._dispatcher: Any = None
        functools.update_wrapper(self, func)

    def __call__(self, *args):
        return self.py_func(*args)

    @property
    def _numba_type_(self):
        """numba's type of the helper: read by numba when it types a law calling it."""
        if self._dispatcher is None:
            from numba import njit

            self._dispatcher = njit(inline="always", error_model="numpy", nogil=True)(self.py_func)
        return self._dispatcher._numba_type_


def scalar_helper(func: Callable) -> ScalarHelper:
    """Decorator: make ``func`` callable from compiled laws (:class:`ScalarHelper`)."""
    return ScalarHelper(func)


def law_source(law: Callable) -> str:
    """Source of a compiled law and of every :class:`ScalarHelper` it calls (recursively):
    what the kernels' cache key must hash so that a change to a shared helper recompiles."""
    seen: list[Callable] = []

    def visit(fn: Callable) -> None:
        if fn in seen:
            return
        seen.append(fn)
        glb = getattr(fn, "__globals__", {})
        for name in fn.__code__.co_names:
            obj = glb.get(name)
            if isinstance(obj, ScalarHelper):
                visit(obj.py_func)

    visit(law)
    return "".join(inspect.getsource(fn) for fn in seen)
