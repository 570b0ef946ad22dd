"""The docstring examples of the periodic-forcing modules run."""

import doctest
import importlib

import pytest

MODULES = ["ridelab.nonlinear.periodic", "ridelab.nonlinear.sweep", "ridelab.nonlinear.lyapunov",
           "ridelab.nonlinear.exponents",
           "ridelab.nonlinear.basins"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
