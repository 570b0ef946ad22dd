"""ridelab.nonlinear — see DESIGN.md §1."""

from ridelab.nonlinear.continuation import StepControl, continuation, switch_branch
from ridelab.nonlinear.harmonic_balance import harmonic_balance
from ridelab.nonlinear.shooting import shooting
