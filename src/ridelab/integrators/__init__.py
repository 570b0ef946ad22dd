"""ridelab.integrators — the integrator strategies every time-domain entry point takes.

A layer between the seam and the analyses: it reads an assembled system (its right-hand side
and compiled kernel, ``ridelab.model``/``ridelab.kernels``) and road inputs (``ridelab.road``)
and imports no analysis, so ``timedomain`` (``simulate``, ``monte_carlo``) and ``nonlinear``
(the RK4 bound of the periodic steady states) share one definition of each integrator.

- :class:`RK4` (compiled fixed step; owns the stability bound :attr:`RK4.STABILITY`),
  :class:`Dopri5` (compiled adaptive), :class:`Newmark` (compiled implicit),
  :class:`ScipyIVP` (``solve_ivp`` on the Python laws);
- :func:`by_name`: the integrator a scenario file or the command line names (:data:`METHODS`);
- :mod:`ridelab.integrators.excitation`: road inputs sampled on the integrators' time grid.

Recipe for a new integrator: copy :class:`Dopri5` in ``strategies.py`` (a frozen dataclass of
its options, validated in ``__post_init__``; ``name``; ``step(dt_out)``; ``run(...)`` returning a
:class:`Trajectory`), add its name to :data:`METHODS` and :func:`by_name`, export it here and
from :mod:`ridelab.timedomain`.
"""

from ridelab.integrators.strategies import (
    METHODS,
    RK4,
    RK4_STABILITY,
    Dopri5,
    Integrator,
    Newmark,
    ScipyIVP,
    Trajectory,
    as_integrator,
    by_name,
    reject_retired,
)

__all__ = ["METHODS", "RK4", "RK4_STABILITY", "Dopri5", "Integrator", "Newmark", "ScipyIVP",
           "Trajectory", "as_integrator", "by_name", "reject_retired"]  # fmt: skip
