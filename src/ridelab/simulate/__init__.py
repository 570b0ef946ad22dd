"""ridelab.simulate — see DESIGN.md §1."""
