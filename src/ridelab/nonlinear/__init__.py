"""ridelab.nonlinear — see DESIGN.md §1."""
