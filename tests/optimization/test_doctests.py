"""The docstring examples of the optimize layer run."""

import doctest
import importlib

import pytest

MODULES = ["ridelab.optimization.sensitivity", "ridelab.optimization.optimum",
           "ridelab.optimization.pareto"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
