"""ridelab.simulate — time integration of assembled models (DESIGN §4).

- :func:`simulate`: compiled fixed-step RK4 (default), compiled adaptive Dormand–Prince 5(4),
  or ``scipy.integrate.solve_ivp`` on the elements' python force laws (independent check);
- :func:`monte_carlo`: ensembles of seeded road realizations, compiled parallel loop, RMS and
  Welch PSDs with confidence intervals;
- :func:`time_metrics`: RMS, ranges, ISO 2631 a_w / VDV, dynamic-load ratio, seed 003 indices;
- control elements (type codes 8+): :class:`SemiActiveDamper` (skyhook / groundhook),
  :class:`PIDActuator`, :class:`SemiActiveMRDamper` (clipped-optimal MR damper).
"""

from ridelab.model.elements.control import PIDActuator, SemiActiveDamper, SemiActiveMRDamper
from ridelab.simulate.core import METHODS, simulate
from ridelab.simulate.ensemble import monte_carlo
from ridelab.simulate.metrics import time_metrics
from ridelab.simulate.result import MonteCarloResult, SimulationResult

__all__ = [
    "METHODS",
    "MonteCarloResult",
    "PIDActuator",
    "SemiActiveDamper",
    "SemiActiveMRDamper",
    "SimulationResult",
    "monte_carlo",
    "simulate",
    "time_metrics",
]


def _make_callable() -> None:
    """``ridelab.simulate`` is both this subpackage and the function (DESIGN §7 writes
    ``rl.simulate(...)``). Importing the subpackage binds the *module* to ``ridelab.simulate``,
    shadowing the lazy function export, so the module itself forwards calls to
    :func:`simulate`."""
    import sys
    import types

    class _CallableModule(types.ModuleType):
        def __call__(self, *args, **kwargs):
            return simulate(*args, **kwargs)

    sys.modules[__name__].__class__ = _CallableModule


_make_callable()
