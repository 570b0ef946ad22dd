"""ridelab.model — see DESIGN.md §1."""
