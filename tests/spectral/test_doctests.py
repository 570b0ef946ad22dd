"""The docstring examples of the random-vibration modules run."""

import doctest
import importlib

import pytest

MODULES = [
    "ridelab.spectral.roads",
    "ridelab.spectral.response",
    "ridelab.spectral.linearization",
    "ridelab.spectral.pem",
    "ridelab.spectral.lyapunov",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
