"""Where the assembly's pieces used to live: the names stay importable from here.

The model's seam is layered without a circle: :mod:`~ridelab.model.vehicle` (the model and
:func:`resolve_port`) → :mod:`~ridelab.model.geometry` (every port resolved once) →
:mod:`~ridelab.model.equilibrium` (the static equilibrium and the origin reference) and
:mod:`~ridelab.model.outputs` (the one output map) → :mod:`~ridelab.model.linear` (element
tangents to matrices) → :mod:`~ridelab.model.system` (:func:`assemble`,
:class:`AssembledSystem`, :class:`LinearSystem`). Nothing in ``ridelab.model`` imports this
module.
"""

from __future__ import annotations

from ridelab.model.equilibrium import Equilibrium, static_equilibrium
from ridelab.model.geometry import wheel_offsets
from ridelab.model.linear import reduce_conserved_states
from ridelab.model.system import LinearSystem, linearize
from ridelab.model.vehicle import resolve_port

__all__ = [
    "resolve_port",
    "Equilibrium",
    "static_equilibrium",
    "LinearSystem",
    "linearize",
    "reduce_conserved_states",
    "wheel_offsets",
]
