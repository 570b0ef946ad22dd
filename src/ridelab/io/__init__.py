"""ridelab.io — scenario files (TOML), resumable scenario runs and FMI co-simulation export
(:func:`export_fmu`, optional extra ``fmi``)."""

from __future__ import annotations

from typing import Any

__all__ = ["export_fmu"]


def __getattr__(name: str) -> Any:
    # imported when first used: ``ridelab --help`` imports this package and must stay light
    if name == "export_fmu":
        from ridelab.io.fmu import export_fmu

        return export_fmu
    raise AttributeError(f"module 'ridelab.io' has no attribute {name!r}")
