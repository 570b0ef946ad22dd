"""ridelab — ride dynamics of road vehicles with nonlinear suspensions.

The public API is re-exported here. Heavy modules are imported lazily on first
attribute access so that ``import ridelab`` and ``ridelab --help`` stay fast.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it (imported on first use)
_LAZY = {
    "VehicleModel": "ridelab.model",
    "assemble": "ridelab.model",
    "AssembledSystem": "ridelab.model",
    "preset": "ridelab.model.presets",
    "presets": "ridelab.model.presets",
    "modes": "ridelab.spectral.linear",
    "frequency_response": "ridelab.spectral.linear",
    "random_response": "ridelab.spectral",
    "equivalent_linearization": "ridelab.spectral",
    "simulate": "ridelab.timedomain",
    "monte_carlo": "ridelab.timedomain",
    "RK4": "ridelab.timedomain",
    "Dopri5": "ridelab.timedomain",
    "Newmark": "ridelab.timedomain",
    "ScipyIVP": "ridelab.timedomain",
    "harmonic_balance": "ridelab.nonlinear.harmonic_balance",
    "continuation": "ridelab.nonlinear.continuation",
    "PeriodicOrbit": "ridelab.results.orbit",
    "Branch": "ridelab.results.orbit",
    "periodic_response": "ridelab.nonlinear",
    "sweep_response": "ridelab.nonlinear",
    "basins": "ridelab.nonlinear",
    "HarmonicRoad": "ridelab.nonlinear",
    "HarmonicForce": "ridelab.nonlinear",
    "sensitivity": "ridelab.optimization",
    "optimize": "ridelab.optimization",
    "pareto": "ridelab.optimization",
}
_SUBPACKAGES = {
    "model",
    "road",
    "kernels",
    "spectral",
    "timedomain",
    "comfort",
    "results",
    "errors",
    "validation",
    "options",
    "progress",
    "crosscheck",
    "control",
    "integrators",
    "intervals",
    "nonlinear",
    "sweep",
    "optimization",
    "io",
    "guards",
}

__all__ = sorted([*_LAZY, *_SUBPACKAGES, "__version__"])


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    if name in _SUBPACKAGES:
        return importlib.import_module(f"ridelab.{name}")
    raise AttributeError(f"module 'ridelab' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__
