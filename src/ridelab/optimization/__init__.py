"""ridelab.optimization — design layer: exact sensitivities and gradient-based optimization.

- :func:`sensitivity` (:mod:`~ridelab.optimization.sensitivity`): RMS values of
  random-response outputs and their gradients in any parameter paths, by the adjoint Lyapunov
  equation or the adjoint of the pseudo-excitation sum (ISO 2631-1 Wk-weighted RMS too);
- :func:`optimize` (:mod:`~ridelab.optimization.optimum`): constrained minimization of such
  a metric over parameter paths with those exact gradients (:func:`scipy.optimize.minimize`);
- :func:`pareto` (:mod:`~ridelab.optimization.pareto`): the Pareto front of two such metrics
  by an ε-constraint scan of :func:`optimize` (optionally on a process pool), or by pymoo's
  NSGA-II for discrete or non-smooth designs (:mod:`~ridelab.optimization.nsga`);
- :func:`verify_optimum` (``Optimum.verify``, :mod:`~ridelab.optimization.verify`): a Monte
  Carlo of an optimum with each metric's interval beside its prediction.

``optimize`` and ``pareto`` take one road and speed or a weighted set of them (``cases=``,
:mod:`~ridelab.optimization._metrics`), pick the route per road (PEM unless the road's
shaping filter is exact) and journal their design evaluations where asked
(:class:`Journal`, :class:`JournalFolder`: resumable runs, ``ridelab optimize``).

``sensitivity(..., method="el")`` differentiates the equivalent-linearization fixed point
(:mod:`~ridelab.optimization.el_sensitivity`).

All three are also top-level names: ``rl.sensitivity(...)``, ``rl.optimize(...)``,
``rl.pareto(...)``.
"""

from ridelab.optimization.journal import Journal, JournalFolder
from ridelab.optimization.optimum import Optimum, optimize
from ridelab.optimization.pareto import ParetoFront, pareto
from ridelab.optimization.sensitivity import Sensitivity, sensitivity
from ridelab.optimization.verify import Verification, verify_optimum

__all__ = [
    "sensitivity",
    "Sensitivity",
    "optimize",
    "Optimum",
    "pareto",
    "ParetoFront",
    "verify_optimum",
    "Verification",
    "Journal",
    "JournalFolder",
]
