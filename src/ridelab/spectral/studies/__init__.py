"""Reproductions of the seed papers' random-vibration studies (pure computation)."""

from ridelab.spectral.studies.seed000 import Seed000Study, run_seed000

__all__ = ["Seed000Study", "run_seed000"]
