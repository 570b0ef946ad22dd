"""Control designed on the model: state feedback of its actuators.

A controller is part of the model: :meth:`StateFeedback.apply` returns the closed-loop
:class:`~ridelab.model.VehicleModel` every analysis takes, and :meth:`StateFeedback.clipped`
its semi-active (clipped-optimal) realization.
"""

from ridelab.control.lqr import Preview, PreviewFeedback, StateFeedback, design_matrices, lqr

__all__ = ["StateFeedback", "lqr", "design_matrices"]
__all__ += ["Preview", "PreviewFeedback"]
