"""The road docstring examples run, and importing ridelab.road stays light."""

import doctest
import importlib
import subprocess
import sys

import pytest

MODULES = [
    "ridelab.road.base",
    "ridelab.road.spectral",
    "ridelab.road.synthesis",
    "ridelab.road.deterministic",
    "ridelab.road.inputs",
    "ridelab.road.measured",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_import_is_light():
    code = (
        "import sys, ridelab.road, ridelab.cli.road; "
        "print(sorted(m for m in ('scipy', 'matplotlib', 'pandas') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
