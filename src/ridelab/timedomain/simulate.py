"""``simulate``: time integration of any assembled model driven by a road input."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ridelab import validation as V
from ridelab.integrators.excitation import check_time_grid, default_start
from ridelab.integrators.strategies import METHODS, Integrator, as_integrator, reject_retired
from ridelab.model.system import assemble
from ridelab.model.vehicle import VehicleModel
from ridelab.results.timedomain import SimulationResult

__all__ = ["simulate", "METHODS"]

#: output interval of adaptive integrators when ``dt`` is not given, s
DEFAULT_OUTPUT_INTERVAL = 1e-3


def simulate(
    model: VehicleModel,
    excitation,
    *,
    speed: float,
    duration: float,
    dt: float | None = None,
    integrator: Integrator | None = None,
    initial_state: Mapping[str, float] | Sequence[float] | None = None,
    outputs: Sequence[str] | None = None,
    start: float | None = None,
    divergence_limit: float = 1e3,
    **retired,
) -> SimulationResult:
    """Integrate a vehicle model driven by a road input.

    Parameters
    ----------
    model : VehicleModel
        Any model (``rl.preset(...)`` or built from elements); it starts at rest in its static
        equilibrium on a flat road unless ``initial_state`` says otherwise.
    excitation : RoadInput or TrackPair
        A road profile (``rl.road.synthesize``, ``rl.road.measured``/``read_profile_csv``),
        a deterministic input (``rl.road.bump``, ``harmonic``, ``step``, ``pothole``,
        ``from_arrays``) or a :class:`~ridelab.road.TrackPair` (wheels pick their ``track``).
        Every wheel reads it at its own delay ``x_j / speed``.
    speed : float
        Vehicle speed, m/s (> 0 for distance-domain inputs or several wheels).
    duration : float
        Simulated time, s (> 0, a whole number of output intervals).
    dt : float, optional
        Output interval, s; also the step of ``RK4``/``Newmark`` unless the integrator has its
        own. Default: the integrator's step, else 1 ms.
    integrator : Integrator, optional
        The integrator strategy (default ``rl.RK4()``, compiled fixed step): ``rl.RK4(dt)``,
        ``rl.Dopri5(rtol, atol, max_steps)`` (compiled adaptive Dormand–Prince 5(4) whose steps
        end on every road node), ``rl.Newmark(dt, tol)`` (compiled implicit average
        acceleration, seed 003's scheme) or ``rl.ScipyIVP(method, rtol, atol)``
        (``scipy.integrate.solve_ivp`` on the elements' Python laws — the independent
        cross-check, slow). The keywords ``method=``, ``rtol=``, ``atol=`` and ``max_steps=``
        were removed (they raise, naming the object to pass).
    initial_state : mapping or array_like, optional
        ``{state_name: value}`` (others keep the static equilibrium) or a full state vector in
        the order of ``result.state_names``; displacements in the model's own coordinates
        (gravity included). Default: at rest in the static equilibrium.
    outputs : sequence of str, optional
        Output names (default: all outputs of the model).
    start : float, optional
        Distance of the first wheel at t = 0 for distance-domain inputs, m (default: for a
        profile, its start plus the largest wheel offset, so every wheel starts on it; 0
        otherwise).
    divergence_limit : float
        Largest accepted modulus of any state (m, rad, m/s, …); beyond it the run stops with
        :class:`~ridelab.errors.DivergenceError`.

    Returns
    -------
    SimulationResult
        ``.t`` (s), ``.outputs`` (names; ``result[name]`` the history), ``.states`` with
        ``.state_names``, ``.road``, ``.forces``, ``.to_xarray()``, ``.plot()``,
        ``.metrics()``; ``.method`` the integrator's name.

    Raises
    ------
    ParameterError
        Non-positive ``duration`` or ``dt``, ``dt`` too large for the model's fastest mode,
        a profile shorter than the run, an unknown state name.
    ParameterTypeError
        ``integrator`` is not an integrator object; a removed keyword (``method=``...).
    DivergenceError
        The state became non-finite or exceeded ``divergence_limit`` (message and the
        attributes ``t`` and ``state`` say when and where).

    Notes
    -----
    Equations: ``M(q) q̈ = −Σ_e g_e f_e(δ_e, δ̇_e, z_e) + F_g``, ``ż_e = φ_e(δ_e, δ̇_e, z_e)``,
    ``δ_e = g_e·q + h_e·r(t)``. Road samples are taken on the grid ``k·h`` (``h`` half the
    step) at each wheel's delay; between samples the adaptive methods use the cubic Hermite
    interpolant of the samples and their rates, so all methods integrate the same input. The
    default start is the static equilibrium of the flat road; a road that does not start at
    zero under the wheels gives a start transient (discard it in statistics).

    Examples
    --------
    >>> import ridelab as rl
    >>> car = rl.preset("seed000-calibrated-half-car", alpha=0.7)
    >>> bump = rl.road.bump(0.05, start=0.1, duration=0.1)
    >>> sim = rl.simulate(car, bump, speed=20.0, duration=1.0, dt=1e-3)
    >>> sim.t.shape, float(abs(sim["body_acc_front"]).max()) > 0
    ((1001,), True)
    """
    reject_retired("simulate", retired)
    integrator = as_integrator(integrator)
    V.real("divergence_limit", divergence_limit, "", "positive")
    if dt is None:
        own = getattr(integrator, "dt", None)
        dt = own if own is not None else DEFAULT_OUTPUT_INTERVAL
    duration, dt, n_out = check_time_grid(duration, dt)
    system = assemble(model, speed=speed)
    integrator.check_step(system, dt)
    names = system.outputs(outputs)
    if start is None:
        start = default_start(excitation, system)
    t = np.arange(n_out + 1, dtype=float)
    t *= dt  # as dt * arange (exact integers), without a second array of n_out + 1
    traj = integrator.run(system, excitation, t, initial_state, outputs=names,
                          limit=float(divergence_limit), start=float(start))  # fmt: skip
    return _result(system, traj, t, names, integrator.name, dt)


def _result(system, traj, t, names, method: str, dt: float) -> SimulationResult:
    """The :class:`SimulationResult` of a trajectory on the output grid ``t``."""
    om = system.output_map(names)
    return SimulationResult(
        t=t,
        output_values=traj.Y,
        outputs=names,
        states=traj.X,
        state_names=system.state_names,
        state_units=system.state_units,
        road=traj.road,
        road_names=system.road_names,
        forces=traj.F,
        element_names=system.element_names,
        units=dict(om.units),
        static_loads=dict(system.equilibrium.tyre_loads),
        method=method,
        stats=traj.stats,
        model_name=system.model.name,
        speed=system.speed,
        dt=dt,
        output_elements=dict(om.elements),
        output_kinds=dict(om.kinds),
    )
