"""ridelab.road — see DESIGN.md §1."""
