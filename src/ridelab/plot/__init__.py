"""ridelab.plot — see DESIGN.md §1."""
