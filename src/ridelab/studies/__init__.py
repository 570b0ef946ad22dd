"""ridelab.studies — one module per seed paper, the computations behind ``ridelab reproduce``
(edge layer: may import every analysis and the figures)."""

from ridelab.studies.seed002 import Seed002Study, run_seed002, write_seed002

__all__ = ["Seed002Study", "run_seed002", "write_seed002"]
