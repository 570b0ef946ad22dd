"""Frozen, labelled results of the periodic-forcing analyses, one module per result family:
one steady state (:mod:`~ridelab.results.steady_state`), sweeps with their jumps and
hysteresis (:mod:`~ridelab.results.sweep`), regime maps (:mod:`~ridelab.results.regime_map`)
and basins of attraction (:mod:`~ridelab.results.basins`), with the regime names, codes and
colours they share (:mod:`~ridelab.results.regimes`). Re-exported here and from
:mod:`ridelab.results`.

Statistics (``harmonics``, ``equivalent_rms``, ``mean``, ``min``, ``max``) are keyed by output
name *and* by state name (``"body_disp"`` and ``"body.z"``): outputs are deviations from the
static equilibrium, states are in the model's own coordinates (gravity included, as seed 002
writes ``x2``).
"""

from __future__ import annotations

from ridelab.results.basins import Attractor, BasinsResult
from ridelab.results.regime_map import RegimeMapResult
from ridelab.results.regimes import REGIME_CODES, REGIME_COLORS, regime_code, regime_name
from ridelab.results.steady_state import PeriodicResult
from ridelab.results.sweep import Jump, SweepBranch, SweepResult

__all__ = ["PeriodicResult", "SweepBranch", "SweepResult", "Jump", "RegimeMapResult",
           "BasinsResult", "Attractor", "REGIME_COLORS", "REGIME_CODES", "regime_code",
           "regime_name"]  # fmt: skip
