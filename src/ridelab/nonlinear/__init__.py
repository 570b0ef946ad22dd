"""ridelab.nonlinear — periodic forcing: steady states, sweeps with the state carried, Poincaré
sections, regime classification, Lyapunov exponents of forced systems, regime maps and basins;
harmonic balance, shooting and pseudo-arclength continuation of periodic orbits with their
Floquet stability and bifurcations."""

from ridelab.nonlinear.basins import basins
from ridelab.nonlinear.classify import classify
from ridelab.nonlinear.continuation import continuation, switch_branch
from ridelab.nonlinear.curves import BifurcationCurve, SpecialPoint, continue_bifurcation
from ridelab.nonlinear.forcing import HarmonicForce, HarmonicRoad
from ridelab.nonlinear.harmonic_balance import harmonic_balance, harmonic_convergence
from ridelab.nonlinear.hb_options import ContinuationOptions, HBOptions, StepControl
from ridelab.nonlinear.lyapunov import lyapunov_spectrum
from ridelab.nonlinear.modes import backbone
from ridelab.nonlinear.periodic import PeriodicOptions, periodic_response
from ridelab.nonlinear.quasi_periodic import (
    QuasiPeriodicOptions,
    quasi_periodic,
    quasi_periodic_convergence,
)
from ridelab.nonlinear.regime_map import regime_map
from ridelab.nonlinear.shooting import shooting
from ridelab.nonlinear.sweep import sweep_response
from ridelab.nonlinear.torus_continuation import continue_torus
from ridelab.nonlinear.torus_stability import torus_stability

__all__ = [
    "periodic_response",
    "sweep_response",
    "regime_map",
    "basins",
    "lyapunov_spectrum",
    "backbone",
    "classify",
    "PeriodicOptions",
    "HarmonicRoad",
    "HarmonicForce",
    "harmonic_balance",
    "harmonic_convergence",
    "quasi_periodic", "quasi_periodic_convergence", "QuasiPeriodicOptions",
    "continue_torus", "torus_stability",
    "shooting",
    "continuation",
    "switch_branch",
    "StepControl",
    "HBOptions",
    "ContinuationOptions",
    "continue_bifurcation",
    "BifurcationCurve",
    "SpecialPoint",
]
