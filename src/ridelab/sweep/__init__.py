"""ridelab.sweep — see DESIGN.md §1."""
