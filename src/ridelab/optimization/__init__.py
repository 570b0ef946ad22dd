"""ridelab.optimization — design layer: exact sensitivities and gradient-based optimization.

- :func:`sensitivity` (:mod:`~ridelab.optimization.sensitivity`): RMS values of
  random-response outputs and their gradients in any parameter paths, by the adjoint Lyapunov
  equation or the adjoint of the pseudo-excitation sum (ISO 2631-1 Wk-weighted RMS too);
- :func:`optimize` (:mod:`~ridelab.optimization.optimum`): constrained minimization of such
  a metric over parameter paths with those exact gradients (:func:`scipy.optimize.minimize`).

Both are also top-level names: ``rl.sensitivity(...)``, ``rl.optimize(...)``.
"""

from ridelab.optimization.optimum import Optimum, optimize
from ridelab.optimization.sensitivity import Sensitivity, sensitivity

__all__ = ["sensitivity", "Sensitivity", "optimize", "Optimum"]
