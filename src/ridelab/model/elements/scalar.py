"""Scalar helpers that compiled laws share (a law written once, called by several laws).

A compiled law (:mod:`ridelab.model.elements.registry`) is a plain function that numba
compiles; a plain function it calls would stop numba ("untyped global name"). A helper
decorated with :func:`scalar_helper` is called like the plain function from Python and is
compiled as an inlined numba function when a compiled law that calls it is compiled. The model
layer imports numba only then (never at import time).

Laws run on arrays too (the elements' vectorized reference laws evaluate them on whole arrays),
so they never branch on their inputs: :func:`select`, :func:`minimum` and :func:`maximum` are
the branches, ``numpy.where``/``numpy.minimum``/``numpy.maximum`` from Python and the scalar
conditional expression, ``min`` and ``max`` once compiled (the same values). A branch on a
parameter (``if n == 1.0``) is fine: parameters are scalars.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["ScalarHelper", "scalar_helper", "law_source", "select", "minimum", "maximum"]


class ScalarHelper:
    """A scalar function that compiled laws may call (see the module docstring).

    Parameters
    ----------
    func : callable
        The plain Python function (its source is the one definition).
    compiled : callable or None
        The scalar function numba compiles in its place; None = ``func``. Only for the
        branch helpers, whose array form (``numpy.where``) and scalar form (a conditional
        expression) give the same values.
    """

    def __init__(self, func: Callable, compiled: Callable | None = None) -> None:
        self.py_func = func
        self.compiled_func = func if compiled is None else compiled
        self._dispatcher: Any = None
        functools.update_wrapper(self, func)

    def __call__(self, *args):
        return self.py_func(*args)

    @property
    def _numba_type_(self):
        """numba's type of the helper: read by numba when it types a law calling it."""
        if self._dispatcher is None:
            from numba import njit

            self._dispatcher = njit(inline="always", error_model="numpy", nogil=True)(
                self.compiled_func
            )
        return self._dispatcher._numba_type_


def scalar_helper(func: Callable | None = None, *, compiled: Callable | None = None):
    """Decorator: make ``func`` callable from compiled laws (:class:`ScalarHelper`);
    ``@scalar_helper(compiled=f)`` gives the scalar form numba compiles."""
    if func is None:
        return lambda f: ScalarHelper(f, compiled)
    return ScalarHelper(func, compiled)


def _select(cond, a, b):
    return a if cond else b


def _minimum(a, b):
    return min(a, b)


def _maximum(a, b):
    return max(a, b)


@scalar_helper(compiled=_select)
def select(cond, a, b):
    """``a`` where ``cond`` else ``b`` (a conditional expression once compiled)."""
    return np.where(cond, a, b)


@scalar_helper(compiled=_minimum)
def minimum(a, b):
    """The smaller of ``a`` and ``b``, elementwise (``min`` once compiled)."""
    return np.minimum(a, b)


@scalar_helper(compiled=_maximum)
def maximum(a, b):
    """The larger of ``a`` and ``b``, elementwise (``max`` once compiled)."""
    return np.maximum(a, b)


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
                visit(obj.compiled_func)

    visit(law)
    return "".join(inspect.getsource(fn) for fn in seen)
