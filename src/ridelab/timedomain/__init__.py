"""ridelab.timedomain — time integration of assembled models.

- :func:`simulate`: one run driven by a road input, with an integrator strategy
  (:class:`RK4`, :class:`Dopri5`, :class:`Newmark`, :class:`ScipyIVP`) and any initial state;
- :func:`monte_carlo`: ensembles of seeded road realizations (or given profiles,
  ``profiles=``) with any integrator (the compiled parallel RK4 by default), RMS and Welch
  PSDs with confidence intervals (:mod:`ridelab.timedomain.statistics`);
- :func:`time_metrics`: RMS, ranges, ISO 2631 a_w / VDV, dynamic-load ratio, seed 003 indices.

The integrator strategies are defined in :mod:`ridelab.integrators` (below the analyses) and
re-exported here.
"""

from ridelab.comfort.simulation import time_metrics
from ridelab.integrators import (
    METHODS,
    RK4,
    RK4_STABILITY,
    Dopri5,
    Integrator,
    Newmark,
    ScipyIVP,
)
from ridelab.results.timedomain import MonteCarloResult, SimulationResult
from ridelab.timedomain.ensemble import monte_carlo, transient_time
from ridelab.timedomain.simulate import simulate

__all__ = [
    "METHODS",
    "RK4_STABILITY",
    "Integrator",
    "RK4",
    "Dopri5",
    "Newmark",
    "ScipyIVP",
    "MonteCarloResult",
    "SimulationResult",
    "monte_carlo",
    "simulate",
    "time_metrics",
    "transient_time",
]
