"""Shared models of the periodic-forcing tests."""

from __future__ import annotations

import numpy as np
import pytest

import ridelab as rl
from ridelab.model import at
from ridelab.model.builders import forced_oscillator

COS = np.pi / 2


@pytest.fixture(scope="session")
def qc():
    """Seed 002's quarter car (cH = 100 N·s/m)."""
    return rl.preset("bifurcation-quarter-car")


@pytest.fixture(scope="session")
def linear_sdof():
    """x'' + 0.2 x' + x = F(t), m = 1 kg, k = 1 N/m, c = 0.2 N·s/m."""
    return forced_oscillator("linear-sdof", mass=1.0, k1=1.0, k3=0.0, c=0.2)


@pytest.fixture(scope="session")
def holmes_wells():
    """x'' + 0.25 x' − x + x³ = F(t): two wells at x = ±1."""
    return forced_oscillator("holmes-wells", mass=1.0, k1=-1.0, k3=1.0, c=0.25)


@pytest.fixture(scope="session")
def push():
    return lambda amplitude, phase=COS: rl.HarmonicForce(at("mass"), amplitude, phase)
