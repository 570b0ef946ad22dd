"""ridelab.comfort — see DESIGN.md §1."""
