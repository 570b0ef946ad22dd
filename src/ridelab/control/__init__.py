"""Control designed on the model: state feedback of its actuators.

A controller is part of the model: :meth:`StateFeedback.apply` returns the closed-loop
:class:`~ridelab.model.VehicleModel` every analysis takes, and :meth:`StateFeedback.clipped`
its semi-active (clipped-optimal) realization; :func:`tradeoff` sets passive, semi-active and
active designs against each other (comfort, working space, dynamic tyre load).
"""

from ridelab.control.lqr import Preview, PreviewFeedback, StateFeedback, design_matrices, lqr
from ridelab.control.tradeoff import Active, Passive, SemiActive, Tradeoff, tradeoff

__all__ = [
    "StateFeedback",
    "PreviewFeedback",
    "Preview",
    "lqr",
    "design_matrices",
    "tradeoff",
    "Tradeoff",
    "Passive",
    "Active",
    "SemiActive",
]
