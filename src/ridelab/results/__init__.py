"""ridelab.results — the result protocol (:class:`Result`) and every analysis's result."""

from ridelab.results.base import SUMMARY_KEYS, Result
from ridelab.results.basins import Attractor, BasinsResult
from ridelab.results.linear import FrequencyResponse, ModesResult
from ridelab.results.orbit import Bifurcation, Branch, PeriodicOrbit
from ridelab.results.random import EquivalentLinearization, RandomResponse
from ridelab.results.regime_map import RegimeMapResult
from ridelab.results.steady_state import PeriodicResult
from ridelab.results.sweep import Jump, SweepBranch, SweepResult
from ridelab.results.timedomain import MonteCarloResult, SimulationResult

__all__ = [
    "Result",
    "SUMMARY_KEYS",
    "ModesResult",
    "FrequencyResponse",
    "RandomResponse",
    "EquivalentLinearization",
    "SimulationResult",
    "MonteCarloResult",
    "PeriodicOrbit",
    "Branch",
    "Bifurcation",
    "PeriodicResult",
    "SweepResult",
    "SweepBranch",
    "Jump",
    "RegimeMapResult",
    "BasinsResult",
    "Attractor",
]
