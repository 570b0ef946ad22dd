"""ridelab.optimize — design layer: exact sensitivities and gradient-based optimization.

- :func:`sensitivity` (:mod:`~ridelab.optimize.sensitivity`): RMS values of random-response
  outputs and their gradients in any parameter paths, by the adjoint Lyapunov equation or the
  adjoint of the pseudo-excitation sum (ISO 2631-1 Wk-weighted RMS too);
- :func:`optimize` (:mod:`~ridelab.optimize.optimum`): constrained minimization of such a
  metric over parameter paths with those exact gradients (:func:`scipy.optimize.minimize`).
"""

import sys as _sys
import types as _types

from ridelab.optimize.optimum import Optimum, optimize
from ridelab.optimize.sensitivity import Sensitivity, sensitivity

__all__ = ["sensitivity", "Sensitivity", "optimize", "Optimum"]


class _CallableModule(_types.ModuleType):
    """``ridelab.optimize`` is both this package and the function :func:`optimize`: once the
    package is imported it is what ``rl.optimize`` names, so calling it calls the function."""

    def __call__(self, *args, **kwargs):
        return optimize(*args, **kwargs)


_sys.modules[__name__].__class__ = _CallableModule
