"""ridelab.cli — see DESIGN.md §1."""
