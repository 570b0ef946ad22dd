"""ridelab.io — see DESIGN.md §1."""
