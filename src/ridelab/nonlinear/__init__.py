"""ridelab.nonlinear — periodic forcing: steady states, sweeps with the state carried, Poincaré
sections, regime classification, Lyapunov exponents of forced systems, regime maps and basins
(DESIGN §4). Harmonic balance and continuation live beside them."""

from ridelab.nonlinear.basins import basins
from ridelab.nonlinear.classify import classify
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.lyapunov import lyapunov_spectrum
from ridelab.nonlinear.periodic import PeriodicOptions, periodic_response
from ridelab.nonlinear.regime_map import regime_map
from ridelab.nonlinear.sweep import sweep_response

__all__ = [
    "periodic_response",
    "sweep_response",
    "regime_map",
    "basins",
    "lyapunov_spectrum",
    "classify",
    "PeriodicOptions",
    "HarmonicRoad",
    "HarmonicForce",
]
