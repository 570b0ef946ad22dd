"""ridelab.optimize — design layer: exact sensitivities and gradient-based optimization.

- :func:`sensitivity` (:mod:`~ridelab.optimize.sensitivity`): RMS values of random-response
  outputs and their gradients in any parameter paths, by the adjoint Lyapunov equation or the
  adjoint of the pseudo-excitation sum (ISO 2631-1 Wk-weighted RMS too);
- :func:`optimize` (:mod:`~ridelab.optimize.optimum`): constrained minimization of such a
  metric over parameter paths with those exact gradients (:func:`scipy.optimize.minimize`).

``rl.optimize`` names both this package and the function: the package is callable, and
calling it calls :func:`ridelab.optimize.optimum.optimize` (``rl.optimize(model, road, ...)``),
while ``rl.optimize.sensitivity`` and the other names stay reachable on it.
"""

import sys as _sys
import types as _types

from ridelab.optimize.optimum import Optimum
from ridelab.optimize.optimum import optimize as _optimize
from ridelab.optimize.sensitivity import Sensitivity, sensitivity

__all__ = ["sensitivity", "Sensitivity", "optimize", "Optimum"]


class _CallableModule(_types.ModuleType):
    """``ridelab.optimize`` is both this package and the function :func:`optimize`: once the
    package is imported it is what ``rl.optimize`` names, so calling it calls the function."""

    def __call__(self, *args, **kwargs):
        return _optimize(*args, **kwargs)

    __call__.__doc__ = _optimize.__doc__


_sys.modules[__name__].__class__ = _CallableModule
#: the package itself, callable: ``rl.optimize`` is the same object whichever way it is reached
optimize = _sys.modules[__name__]
