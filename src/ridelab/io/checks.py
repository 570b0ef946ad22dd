"""What ``ridelab run`` checks before its tasks start, shared with ``ridelab validate``.

:func:`ridelab.io.scenario.parse_scenario` checks the file (schema, parameter paths, outputs,
roads). The checks here are those a task would otherwise make when it starts, at every speed
and sweep point: the model assembles there (static equilibrium, finite matrices: a 1e300
parameter fails here), the linearization is stable where a stationary response is asked
for and the FRFs are finite, the Monte Carlo ensemble passes its argument checks and cost guard
(``n >= 2``, a step the fastest mode allows, the size refused without ``force``), the bump run
has a valid time grid and a stable step, the periodic tables' forcing, RK4 steps and cost
guards (:func:`ridelab.io.run_periodic.start_problems`); and the run's execution settings:
a Dask scheduler named by a scenario file is used only when the user allows it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

from ridelab.errors import RidelabError, excerpt

__all__ = ["ALLOW_SCHEDULER_ENV", "scheduler_allowed", "scheduler_problems", "task_problems"]

#: environment variable that allows a scheduler named by a scenario file (``1``)
ALLOW_SCHEDULER_ENV = "RIDELAB_ALLOW_SCHEDULER"

#: what a task's start raises for a bad model or setting
_TASK_ERRORS = (RidelabError, TypeError, ValueError, ArithmeticError)


def scheduler_allowed(allow: bool | None = None) -> bool:
    """Whether a scenario file may choose the Dask scheduler: ``allow`` when given (the
    ``--allow-scheduler`` flag), else the environment variable ``RIDELAB_ALLOW_SCHEDULER``
    (``1``, ``true``, ``yes`` or ``on``).

    Parameters
    ----------
    allow : bool, optional
        The user's explicit choice; None: the environment decides.
    """
    if allow:
        return True
    return os.environ.get(ALLOW_SCHEDULER_ENV, "").strip().lower() in ("1", "true", "yes", "on")


def scheduler_problems(sc, scheduler: Any = None, allow: bool | None = None) -> list[str]:
    """A scheduler named by the scenario's ``[sweep]`` but not allowed by the user (a
    scheduler passed by the caller is the caller's own choice), and a bad address."""
    from ridelab.sweep.runner import check_scheduler_address

    if scheduler is not None:
        if not isinstance(scheduler, str):
            return []  # a Client or cluster object of the Python caller
        try:
            check_scheduler_address(scheduler, name="--scheduler")
        except RidelabError as exc:
            return [f"  {exc}"]
        return []
    named = sc.sweep.scheduler if sc.sweep else None
    if named is None or scheduler_allowed(allow):
        return []
    return [
        f"  sweep.scheduler: the scenario file names the Dask scheduler {excerpt(named)}; "
        "ridelab connects to a scheduler from a scenario file only when you allow it "
        f"(ridelab run --allow-scheduler, or {ALLOW_SCHEDULER_ENV}=1): Dask's protocol "
        "exchanges pickles, so the scheduler and its workers can run any code as you"
    ]


def _where(speed: float, point: dict) -> str:
    text = f"at {speed:g} m/s"
    if point:
        text += ", sweep point " + ", ".join(f"{k} = {v!r}" for k, v in point.items())
    return excerpt(text, 160).strip("'\"")


def _simulate_problems(sc, model, speed: float, system) -> Iterator[str]:
    spec = sc.simulate
    if spec.n > 0 and not (sc.road is not None and sc.road.is_profile):  # a profile: once
        from ridelab.timedomain.chunks import numba_threads
        from ridelab.timedomain.plan import make_plan

        try:
            make_plan(
                model, sc.road.build(), speed=speed, n=spec.n, duration=spec.duration,
                dt=spec.dt, seed=spec.seed, outputs=spec.outputs, psd_outputs=None,
                discard=spec.discard, dx=None, segment=None, confidence=spec.confidence,
                chunk=None, coherence=None, integrator=None, profiles=None, fade=None,
                divergence_limit=1e3, raise_on_failure=True, force=spec.force,
                threads=numba_threads(),
            )  # fmt: skip
        except _TASK_ERRORS as exc:
            yield f"simulate (Monte Carlo): {exc}"
    if spec.bump is not None:
        from ridelab.integrators import by_name
        from ridelab.integrators.excitation import check_time_grid

        try:
            check_time_grid(spec.duration, spec.dt)
            by_name(spec.bump.method).check_step(system, spec.dt)
        except _TASK_ERRORS as exc:
            yield f"simulate.bump: {exc}"


#: the largest FRF magnitude a task accepts (any output, SI units): a car's FRFs stay far
#: below it, a 1e300 parameter far above; the figure's log axis cannot show it either
_LARGEST_FRF = 1e100

#: the analyses that need a stationary random response (an asymptotically stable system)
_STATIONARY = ("random", "equivalent_linearization", "control")


def _linear_problems(sc, model, speed: float, system) -> Iterator[str]:
    """The linearization about the static equilibrium exists; stable where a stationary
    response is asked for; finite FRFs on the ``[frf]`` grid (what the figure plots)."""
    import numpy as np

    try:
        lin = system.linear()
        if any(getattr(sc, k) is not None for k in _STATIONARY):
            from ridelab.spectral.response import check_stable

            A, _ = lin.state_space()
            check_stable(np.linalg.eigvals(A) if A.size else np.zeros(0), model.name)
    except _TASK_ERRORS as exc:
        yield _message(exc)
        return
    if sc.frf is not None:
        import ridelab as rl

        try:
            res = rl.frequency_response(model, sc.frf.values(), speed=speed)
        except _TASK_ERRORS as exc:
            yield f"frf: {_message(exc)}"
            return
        peak = float(np.max(np.abs(res.H), initial=0.0))
        if not np.isfinite(peak) or peak > _LARGEST_FRF:
            yield (
                f"frf: the frequency responses reach |H| = {peak:.3g} on the grid (more than "
                f"{_LARGEST_FRF:.0e} in SI units: neither physical nor plottable); a parameter "
                "is too large or too small to compute with (e.g. 1e300)"
            )


def task_problems(sc) -> list[str]:
    """The problems each task would meet when it starts, at every speed and sweep point
    (see the module docstring); one line each, ``<where>: <message>``."""
    from ridelab.model import assemble
    from ridelab.sweep import parameter_grid

    problems: list[str] = []
    base = sc.vehicle.build()
    for point in parameter_grid(sc.sweep.parameters) if sc.sweep else [{}]:
        try:
            model = base.replace(point) if point else base
        except _TASK_ERRORS as exc:
            problems.append(f"  {_where(sc.speeds[0], point)}: {exc}")
            continue
        for speed in sc.speeds:
            try:
                system = assemble(model, speed=speed)
            except _TASK_ERRORS as exc:
                problems.append(f"  {_where(speed, point)}: {_message(exc)}")
                continue
            problems.extend(
                f"  {_where(speed, point)}: {p}" for p in _linear_problems(sc, model, speed, system)
            )
            if sc.simulate is not None:
                problems.extend(
                    f"  {_where(speed, point)}: {p}"
                    for p in _simulate_problems(sc, model, speed, system)
                )
            problems.extend(_periodic_problems(sc, model, speed, point, system))
    return problems


def _periodic_problems(sc, model, speed: float, point: dict, system) -> Iterator[str]:
    """The periodic tables' start (:func:`ridelab.io.run_periodic.start_problems`)."""
    if not any(getattr(sc, t, None) is not None for t in ("periodic", "frequency_sweep", "hbm")):
        return
    from ridelab.io.run_periodic import start_problems

    for p in start_problems(sc, model, speed, system):
        yield f"  {_where(speed, point)}: {p}"


def _message(exc: BaseException) -> str:
    """An error's message; for arithmetic errors (which name nothing) what they mean."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    if isinstance(exc, ArithmeticError):
        return (
            f"the model cannot be assembled ({type(exc).__name__}: {text}): a parameter is "
            "too large or too small to compute with (e.g. 1e300)"
        )
    return text
