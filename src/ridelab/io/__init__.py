"""ridelab.io — scenario files (TOML) and resumable scenario runs."""
