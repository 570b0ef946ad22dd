"""ridelab.nonlinear — periodic excitations (:mod:`ridelab.nonlinear.forcing`), harmonic balance,
shooting and continuation of periodic orbits (DESIGN.md §1)."""

from ridelab.nonlinear.continuation import StepControl as StepControl
from ridelab.nonlinear.continuation import continuation as continuation
from ridelab.nonlinear.continuation import switch_branch as switch_branch
from ridelab.nonlinear.harmonic_balance import harmonic_balance as harmonic_balance
from ridelab.nonlinear.harmonic_balance import harmonic_convergence as harmonic_convergence
from ridelab.nonlinear.shooting import shooting as shooting
