"""ridelab.spectral — see DESIGN.md §1."""
