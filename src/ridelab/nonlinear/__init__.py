"""ridelab.nonlinear — periodic excitations of the nonlinear analyses
(:mod:`ridelab.nonlinear.forcing`)."""
