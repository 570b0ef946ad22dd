"""ridelab.io — scenario files (TOML), resumable scenario runs and FMI co-simulation export
(:func:`export_fmu`, optional extra ``fmi``)."""

from ridelab.io.fmu import export_fmu

__all__ = ["export_fmu"]
