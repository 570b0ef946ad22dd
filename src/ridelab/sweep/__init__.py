"""ridelab.sweep — parameter grids and the executor-based runner (local pool, Dask cluster)."""

from ridelab.sweep.grid import parameter_grid
from ridelab.sweep.runner import execute, executor_for, sigterm_as_interrupt

__all__ = ["execute", "executor_for", "parameter_grid", "sigterm_as_interrupt"]
